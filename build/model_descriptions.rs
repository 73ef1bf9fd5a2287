//! Generates `$OUT_DIR/model_descriptions.rs` from every `modelDescription/*.xml`: one module
//! per FMU (named after the snake-cased modelIdentifier) holding a
//! `crate::fmi::ModelDescription` static and one `vr::NAME` constant per variable. The XML is
//! the single source of truth; the Rust side cannot drift because it is derived from it.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Default)]
struct Var {
    name: String,
    vr: u32,
    ty: String,
    causality: String,
    variability: String,
    initial: Option<String>,
    start: Option<String>,
    unit: Option<String>,
    min: Option<String>,
    max: Option<String>,
    declared_type: Option<String>,
}

#[derive(Default)]
struct Md {
    model_name: String,
    model_identifier: String,
    guid: String,
    vars: Vec<Var>,
    outputs: Vec<(usize, Option<Vec<usize>>)>,
    initial_unknowns: Vec<(usize, Option<Vec<usize>>)>,
    categories: Vec<String>,
    enums: BTreeMap<String, Vec<i32>>,
    directional: bool,
    get_set_state: bool,
    serialize_state: bool,
}

fn attrs(e: &BytesStart) -> BTreeMap<String, String> {
    e.attributes()
        .map(|a| {
            let a = a.expect("malformed XML attribute");
            (
                String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                a.unescape_value()
                    .expect("bad attribute value")
                    .into_owned(),
            )
        })
        .collect()
}

fn parse(path: &Path) -> Md {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = Reader::from_str(&text);
    let mut md = Md::default();
    let mut stack: Vec<String> = Vec::new();
    let mut current_enum: Option<String> = None;
    loop {
        let ev = reader
            .read_event()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (e, empty) = match &ev {
            Event::Start(e) => (e.clone(), false),
            Event::Empty(e) => (e.clone(), true),
            Event::End(_) => {
                stack.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let tag = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
        let a = attrs(&e);
        let parent = stack.last().map(String::as_str).unwrap_or("");
        match (parent, tag.as_str()) {
            (_, "fmiModelDescription") => {
                md.model_name = a["modelName"].clone();
                md.guid = a["guid"].clone();
            }
            ("fmiModelDescription", "CoSimulation") => {
                md.model_identifier = a["modelIdentifier"].clone();
                let flag = |k: &str| a.get(k).map(|v| v == "true").unwrap_or(false);
                md.directional = flag("providesDirectionalDerivative");
                md.get_set_state = flag("canGetAndSetFMUstate");
                md.serialize_state = flag("canSerializeFMUstate");
                // What the export layer implements; an FMU claiming more would lie.
                for (key, required) in [
                    ("canInterpolateInputs", "false"),
                    ("canRunAsynchronuously", "false"),
                    ("maxOutputDerivativeOrder", "0"),
                    ("needsExecutionTool", "false"),
                ] {
                    let v = a.get(key).map(String::as_str);
                    assert!(
                        v.is_none() || v == Some(required),
                        "{}: {key}=\"{}\" but the export layer supports only \"{required}\"",
                        path.display(),
                        v.unwrap_or_default()
                    );
                }
            }
            ("Enumeration", "Item") => {
                let name = current_enum.clone().expect("Item outside SimpleType");
                md.enums
                    .entry(name)
                    .or_default()
                    .push(a["value"].parse().expect("Item value"));
            }
            ("TypeDefinitions", "SimpleType") => {
                current_enum = Some(a["name"].clone());
            }
            ("LogCategories", "Category") => md.categories.push(a["name"].clone()),
            ("ModelVariables", "ScalarVariable") => md.vars.push(Var {
                name: a["name"].clone(),
                vr: a["valueReference"].parse().expect("valueReference"),
                causality: a.get("causality").cloned().unwrap_or("local".into()),
                variability: a.get("variability").cloned().unwrap_or("continuous".into()),
                initial: a.get("initial").cloned(),
                ..Var::default()
            }),
            ("ScalarVariable", ty) => {
                let v = md.vars.last_mut().unwrap();
                v.ty = ty.to_string();
                v.start = a.get("start").cloned();
                v.unit = a.get("unit").cloned();
                v.min = a.get("min").cloned();
                v.max = a.get("max").cloned();
                v.declared_type = a.get("declaredType").cloned();
            }
            ("Outputs" | "InitialUnknowns", "Unknown") => {
                let index: usize = a["index"].parse().expect("Unknown index");
                let deps = a.get("dependencies").map(|d| {
                    d.split_whitespace()
                        .map(|x| x.parse().expect("dependency index"))
                        .collect()
                });
                if parent == "Outputs" {
                    md.outputs.push((index, deps));
                } else {
                    md.initial_unknowns.push((index, deps));
                }
            }
            _ => {}
        }
        if !empty {
            stack.push(tag);
        }
    }
    md
}

fn ident(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    if s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}

fn snake(name: &str) -> String {
    let mut s = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                s.push('_');
            }
            s.push(c.to_ascii_lowercase());
        } else {
            s.push(c);
        }
    }
    s
}

fn camel(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
        .unwrap_or_default()
}

/// Applies the standard's default for `initial` (FMI 2.0 §2.2.7, table of combinations).
fn initial_of(v: &Var) -> &'static str {
    if let Some(i) = &v.initial {
        return match i.as_str() {
            "exact" => "Exact",
            "approx" => "Approx",
            "calculated" => "Calculated",
            other => panic!("{}: bad initial {other}", v.name),
        };
    }
    match (v.causality.as_str(), v.variability.as_str()) {
        ("parameter", _) => "Exact",
        ("calculatedParameter", _) => "Calculated",
        ("input", _) | ("independent", _) => "None",
        (_, "constant") => "Exact",
        ("output" | "local", _) => "Calculated",
        _ => "None",
    }
}

fn opt_f64(s: &Option<String>) -> String {
    match s {
        Some(x) => format!(
            "Some({:?}f64)",
            x.parse::<f64>().expect("numeric attribute")
        ),
        None => "None".into(),
    }
}

fn emit(md: &Md, out: &mut String) {
    let module = snake(&md.model_identifier);
    let vr_of = |index: usize| -> u32 {
        md.vars
            .get(index - 1)
            .unwrap_or_else(|| {
                panic!(
                    "{}: ModelStructure index {index} out of range",
                    md.model_identifier
                )
            })
            .vr
    };
    writeln!(
        out,
        "/// Generated from `modelDescription/{}.xml`.",
        md.model_identifier
    )
    .unwrap();
    writeln!(out, "pub mod {module} {{").unwrap();
    writeln!(out, "    use crate::fmi::description::*;").unwrap();
    writeln!(out, "    /// Value references by variable name.").unwrap();
    writeln!(out, "    pub mod vr {{").unwrap();
    for v in &md.vars {
        writeln!(out, "        pub const {}: u32 = {};", ident(&v.name), v.vr).unwrap();
    }
    writeln!(out, "    }}").unwrap();
    writeln!(out, "    pub static VARIABLES: &[Variable] = &[").unwrap();
    for v in &md.vars {
        let ty = if v.ty == "Enumeration" {
            "Enumeration"
        } else {
            v.ty.as_str()
        };
        let start = match (&v.start, ty) {
            (None, _) => "Start::None".to_string(),
            (Some(s), "Real") => format!(
                "Start::Real({:?}f64)",
                s.parse::<f64>().expect("Real start")
            ),
            (Some(s), "Integer" | "Enumeration") => {
                format!(
                    "Start::Integer({})",
                    s.parse::<i32>().expect("Integer start")
                )
            }
            (Some(s), "Boolean") => format!("Start::Boolean({})", s == "true" || s == "1"),
            (Some(s), "String") => format!("Start::String({s:?})"),
            (_, t) => panic!("{}: unsupported type {t}", v.name),
        };
        let enum_values = match (&v.declared_type, ty) {
            (Some(d), "Enumeration") => format!(
                "&{:?}",
                md.enums
                    .get(d)
                    .unwrap_or_else(|| panic!("{}: unknown declaredType {d}", v.name))
            ),
            _ => "&[]".into(),
        };
        let unit = match &v.unit {
            Some(u) => format!("Some({u:?})"),
            None => "None".into(),
        };
        writeln!(
            out,
            "        Variable {{ name: {:?}, value_reference: {}, var_type: VarType::{ty}, causality: Causality::{}, variability: Variability::{}, initial: Initial::{}, start: {start}, unit: {unit}, min: {}, max: {}, enumeration_values: {enum_values} }},",
            v.name,
            v.vr,
            camel(&v.causality),
            camel(&v.variability),
            initial_of(v),
            opt_f64(&v.min),
            opt_f64(&v.max),
        )
        .unwrap();
    }
    writeln!(out, "    ];").unwrap();
    for (label, list) in [
        ("OUTPUTS", &md.outputs),
        ("INITIAL_UNKNOWNS", &md.initial_unknowns),
    ] {
        writeln!(out, "    pub static {label}: &[Unknown] = &[").unwrap();
        for (index, deps) in list.iter() {
            let deps = match deps {
                Some(d) => format!(
                    "Some(&[{}])",
                    d.iter()
                        .map(|i| vr_of(*i).to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                None => "None".into(),
            };
            writeln!(
                out,
                "        Unknown {{ value_reference: {}, dependencies: {deps} }},",
                vr_of(*index)
            )
            .unwrap();
        }
        writeln!(out, "    ];").unwrap();
    }
    // Per access family (Real, Integer/Enumeration, Boolean, String): value reference →
    // position in VARIABLES + 1 (0 = none), so the layer finds a variable by indexing on
    // every get and set.
    let family = |ty: &str| match ty {
        "Real" => 0,
        "Integer" | "Enumeration" => 1,
        "Boolean" => 2,
        _ => 3,
    };
    let mut tables: [Vec<u16>; 4] = Default::default();
    for (i, v) in md.vars.iter().enumerate() {
        let t = &mut tables[family(&v.ty)];
        let at = v.vr as usize;
        assert!(
            at < 1 << 16,
            "{}: value reference {} too large for the index",
            v.name,
            v.vr
        );
        if t.len() <= at {
            t.resize(at + 1, 0);
        }
        t[at] = u16::try_from(i + 1).expect("fewer than 65535 variables");
    }
    writeln!(out, "    pub static BY_REFERENCE: [&[u16]; 4] = [").unwrap();
    for t in &tables {
        writeln!(
            out,
            "        &[{}],",
            t.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
        .unwrap();
    }
    writeln!(out, "    ];").unwrap();
    writeln!(
        out,
        "    pub static DESCRIPTION: ModelDescription = ModelDescription {{"
    )
    .unwrap();
    writeln!(out, "        model_name: {:?},", md.model_name).unwrap();
    writeln!(out, "        model_identifier: {:?},", md.model_identifier).unwrap();
    writeln!(out, "        guid: {:?},", md.guid).unwrap();
    writeln!(out, "        variables: VARIABLES,").unwrap();
    writeln!(out, "        by_reference: BY_REFERENCE,").unwrap();
    writeln!(out, "        outputs: OUTPUTS,").unwrap();
    writeln!(out, "        initial_unknowns: INITIAL_UNKNOWNS,").unwrap();
    writeln!(out, "        log_categories: &{:?},", md.categories).unwrap();
    writeln!(
        out,
        "        provides_directional_derivative: {},",
        md.directional
    )
    .unwrap();
    writeln!(
        out,
        "        can_get_and_set_fmu_state: {},",
        md.get_set_state
    )
    .unwrap();
    writeln!(
        out,
        "        can_serialize_fmu_state: {},",
        md.serialize_state
    )
    .unwrap();
    writeln!(out, "    }};").unwrap();
    writeln!(out, "}}").unwrap();
}

pub fn generate() {
    let dir = Path::new(&std::env::var("CARGO_MANIFEST_DIR").unwrap()).join("modelDescription");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("modelDescription/ directory")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    files.sort();
    let mut out = String::from("// @generated by build/model_descriptions.rs — do not edit.\n");
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
        let md = parse(f);
        let stem = f.file_stem().unwrap().to_string_lossy();
        assert_eq!(
            stem,
            md.model_identifier,
            "{}: file name must be the modelIdentifier",
            f.display()
        );
        assert!(
            md.categories.len() <= 64,
            "{}: at most 64 log categories (the logger keeps one bit each)",
            f.display()
        );
        emit(&md, &mut out);
    }
    let out_path = Path::new(&std::env::var("OUT_DIR").unwrap()).join("model_descriptions.rs");
    std::fs::write(out_path, out).unwrap();
}
