//! The Probe test FMUs, compiled with the system C compiler (`$CC`, else `cc`) and packed
//! into an `.fmu` in a fresh directory: Probe (FMI 2.0, `probe.c` + `modelDescription.xml`)
//! and Probe3 (FMI 3.0, `probe3.c` + `modelDescription3.xml`). Tests may edit the model
//! description before packing (to declare other capabilities or deliberately invalid
//! attributes).
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SOURCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/probe_fmu/probe.c");
pub const MODEL_DESCRIPTION: &str = include_str!("modelDescription.xml");
const SOURCE3: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/probe_fmu/probe3.c");
pub const MODEL_DESCRIPTION3: &str = include_str!("modelDescription3.xml");

/// A built Probe FMU; the directory (and the archive in it) lives as long as this value.
pub struct Probe {
    pub dir: tempfile::TempDir,
    pub fmu: PathBuf,
}

impl Probe {
    /// A file path in the probe's directory.
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// Writes `text` to `name` in the probe's directory and returns its path.
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.file(name);
        std::fs::write(&p, text).unwrap();
        p
    }
}

/// The Probe FMU with its model description as shipped.
pub fn build() -> Probe {
    build_with(MODEL_DESCRIPTION)
}

/// The Probe FMU with the given model description.
pub fn build_with(model_description: &str) -> Probe {
    compile_and_pack("Probe", SOURCE, model_description, "binaries/linux64")
}

/// The Probe3 FMU (FMI 3.0) with its model description as shipped.
pub fn build3() -> Probe {
    build3_with(MODEL_DESCRIPTION3)
}

/// The Probe3 FMU with the given model description.
pub fn build3_with(model_description: &str) -> Probe {
    compile_and_pack(
        "Probe3",
        SOURCE3,
        model_description,
        "binaries/x86_64-linux",
    )
}

fn compile_and_pack(id: &str, source: &str, model_description: &str, folder: &str) -> Probe {
    let dir = tempfile::tempdir().unwrap();
    let so = dir.path().join(format!("{id}.so"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&cc)
        .args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&so)
        .arg(source)
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {cc:?}: {e}"));
    assert!(
        out.status.success(),
        "{cc} failed on {source}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fmu = dir.path().join(format!("{id}.fmu"));
    pack(&fmu, model_description, &format!("{folder}/{id}.so"), &so);
    Probe { dir, fmu }
}

fn pack(fmu: &Path, model_description: &str, entry: &str, so: &Path) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(fmu).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(model_description.as_bytes()).unwrap();
    zip.start_file(entry, opts).unwrap();
    zip.write_all(&std::fs::read(so).unwrap()).unwrap();
    zip.finish().unwrap();
}

/// One `ssd:Connection`: (start element, start connector, end element, end connector).
pub type Con<'a> = (&'a str, &'a str, &'a str, &'a str);

/// One inline parameter: (name, SSV type, value).
pub type Param<'a> = (&'a str, &'a str, &'a str);

/// One component: (name, FMU source, parameters).
pub type Comp<'a> = (&'a str, &'a str, &'a [Param<'a>]);

/// A `SystemStructure.ssd` of components (name, FMU source, inline parameters as
/// (name, SSV type, value)) and connections, with the given default stop time and step.
pub fn ssd(components: &[Comp], connections: &[Con], stop: f64, step: f64) -> String {
    let mut s = String::from(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="probes"
  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
  xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">
  <ssd:System name="probes"><ssd:Elements>
"#,
    );
    for (name, source, params) in components {
        s += &format!(
            "<ssd:Component name=\"{name}\" source=\"{source}\" type=\"application/x-fmu-sharedlibrary\">"
        );
        if !params.is_empty() {
            s += "<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version=\"1.0\" name=\"p\"><ssv:Parameters>";
            for (p, ty, v) in *params {
                s += &format!(
                    "<ssv:Parameter name=\"{p}\"><ssv:{ty} value=\"{v}\"/></ssv:Parameter>"
                );
            }
            s += "</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>";
        }
        s += "</ssd:Component>\n";
    }
    s += "</ssd:Elements><ssd:Connections>\n";
    for (a, b, c, d) in connections {
        s += &format!(
            "<ssd:Connection startElement=\"{a}\" startConnector=\"{b}\" endElement=\"{c}\" endConnector=\"{d}\"/>\n"
        );
    }
    s += &format!(
        r#"</ssd:Connections></ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop:?}"><ssd:Annotations>
    <ssc:Annotation type="com.opensimulationplatform"><osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{step:?}"/></osp:Algorithm></ssc:Annotation>
  </ssd:Annotations></ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"#
    );
    s
}

/// Runs the built `terrafmu` with these arguments.
pub fn terrafmu<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    Command::new(env!("CARGO_BIN_EXE_terrafmu"))
        .args(args)
        .output()
        .expect("run terrafmu")
}

/// stderr as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts the command failed the way every CLI error does: exit code 1 and one line
/// `terrafmu: error: …` on stderr. Returns that line.
pub fn assert_cli_error(out: &Output) -> String {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "exit code; stderr: {err}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("terrafmu: "))
        .collect();
    assert_eq!(lines.len(), 1, "one error line expected: {err}");
    assert!(lines[0].starts_with("terrafmu: error: "), "{err}");
    lines[0].to_string()
}

/// Asserts success and returns stderr.
pub fn assert_ok(out: &Output) -> String {
    let err = stderr(out);
    assert!(out.status.success(), "exit {:?}: {err}", out.status.code());
    err
}

/// A CSV file as a header and rows of text cells.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(str::to_string).collect())
        .collect();
    (header, rows)
}

/// The column `name` of a CSV read with [`read_csv`].
pub fn column(csv: &(Vec<String>, Vec<Vec<String>>), name: &str) -> Vec<String> {
    let j = csv
        .0
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name:?} in {:?}", csv.0));
    csv.1.iter().map(|r| r[j].clone()).collect()
}

/// The column `name` parsed as numbers.
pub fn numbers(csv: &(Vec<String>, Vec<Vec<String>>), name: &str) -> Vec<f64> {
    column(csv, name)
        .iter()
        .map(|c| {
            c.parse()
                .unwrap_or_else(|_| panic!("{name}: {c:?} is not a number"))
        })
        .collect()
}

/// Runs the built `terrafmu` with these arguments, killing it (and failing the test) if it
/// is still running after `seconds`.
pub fn terrafmu_within<I, S>(seconds: u64, args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let mut child = Command::new(env!("CARGO_BIN_EXE_terrafmu"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run terrafmu");
    let started = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed().as_secs() > seconds {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("terrafmu still running after {seconds} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

/// A row sink that keeps the column names, takes `limit` rows and then refuses ("full").
pub struct Refusing {
    pub columns: Vec<String>,
    pub rows: usize,
    pub limit: usize,
}

impl Refusing {
    pub fn new(limit: usize) -> Self {
        Refusing {
            columns: Vec::new(),
            rows: 0,
            limit,
        }
    }
}

impl terrafmu::master::RowSink for Refusing {
    fn columns(&mut self, names: &[String]) -> Result<(), terrafmu::master::MasterError> {
        self.columns = names.to_vec();
        Ok(())
    }

    fn row(
        &mut self,
        _time: f64,
        _values: &[terrafmu::master::Value],
    ) -> Result<(), terrafmu::master::MasterError> {
        if self.rows == self.limit {
            return Err(terrafmu::master::MasterError::Csv("full".into()));
        }
        self.rows += 1;
        Ok(())
    }
}
