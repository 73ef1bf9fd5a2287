//! SSP 1.0 system structure (`SystemStructure.ssd`): components, connectors, connections,
//! parameter values. Read from an `.ssp` archive, a directory holding `SystemStructure.ssd`,
//! or the `.ssd` file itself; component `source`s are resolved relative to that root.
//!
//! Supported subset (what the systems of this crate and most tools write): one `ssd:System`
//! of `ssd:Component`s of type `application/x-fmu-sharedlibrary` (no nested systems),
//! inline `ssd:ParameterBindings` (`ssv:ParameterSet` of `ssv:Real|Integer|Boolean|String`
//! values; external `.ssv` sources are refused with a clear error), `ssd:Connection`s
//! between component connectors, `ssd:DefaultExperiment` with the OSP annotation
//! `osp:FixedStepAlgorithm baseStepSize` that libcosim also reads.

use super::{MasterError, Value};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One FMU instance of the system.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    pub name: String,
    /// path of the FMU, resolved against the SSP root
    pub source: PathBuf,
    /// start values to set before initialization, in file order
    pub parameters: Vec<(String, Value)>,
}

/// `startElement.startConnector → endElement.endConnector`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    pub start_element: String,
    pub start_connector: String,
    pub end_element: String,
    pub end_connector: String,
}

/// A parsed system.
#[derive(Debug, Clone)]
pub struct SystemStructure {
    pub name: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    /// the directory sources were resolved against (kept alive for an unpacked archive)
    pub root: PathBuf,
    _unpacked: Option<std::sync::Arc<tempfile::TempDir>>,
}

fn err(m: impl Into<String>) -> MasterError {
    MasterError::ModelDescription(format!("SSP: {}", m.into()))
}

fn attrs(e: &BytesStart) -> Result<BTreeMap<String, String>, MasterError> {
    let mut m = BTreeMap::new();
    for a in e.attributes() {
        let a = a.map_err(|x| err(x.to_string()))?;
        let key = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
        let value = a
            .unescape_value()
            .map_err(|x| err(x.to_string()))?
            .into_owned();
        m.insert(key, value);
    }
    Ok(m)
}

fn local(e: &BytesStart) -> String {
    String::from_utf8_lossy(e.local_name().as_ref()).into_owned()
}

impl SystemStructure {
    /// Read from an `.ssp` archive, a directory with `SystemStructure.ssd`, or an `.ssd`.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, MasterError> {
        let path = path.as_ref();
        let io = |e: std::io::Error| MasterError::Io {
            path: path.display().to_string(),
            source: e,
        };
        if path.is_dir() {
            let ssd = path.join("SystemStructure.ssd");
            let text = std::fs::read_to_string(&ssd).map_err(|e| MasterError::Io {
                path: ssd.display().to_string(),
                source: e,
            })?;
            return Self::parse(&text, path, None);
        }
        if path.extension().is_some_and(|e| e == "ssd") {
            let text = std::fs::read_to_string(path).map_err(io)?;
            let root = path.parent().unwrap_or(Path::new(".")).to_path_buf();
            return Self::parse(&text, &root, None);
        }
        // An .ssp archive: unpack into a private directory that lives as long as `self`.
        let file = std::fs::File::open(path).map_err(io)?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| MasterError::Archive {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let dir = tempfile::tempdir().map_err(io)?;
        zip.extract(dir.path()).map_err(|e| MasterError::Archive {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let ssd = dir.path().join("SystemStructure.ssd");
        let text = std::fs::read_to_string(&ssd).map_err(|e| MasterError::Archive {
            path: path.display().to_string(),
            message: format!("no SystemStructure.ssd: {e}"),
        })?;
        let root = dir.path().to_path_buf();
        Self::parse(&text, &root, Some(std::sync::Arc::new(dir)))
    }

    fn parse(
        text: &str,
        root: &Path,
        unpacked: Option<std::sync::Arc<tempfile::TempDir>>,
    ) -> Result<Self, MasterError> {
        let mut reader = Reader::from_str(text);
        let mut sys = SystemStructure {
            name: String::new(),
            components: Vec::new(),
            connections: Vec::new(),
            start_time: 0.0,
            stop_time: None,
            step_size: None,
            root: root.to_path_buf(),
            _unpacked: unpacked,
        };
        let mut stack: Vec<String> = Vec::new();
        let mut param: Option<String> = None;
        let mut seen_system = false;
        loop {
            let ev = reader.read_event().map_err(|e| err(e.to_string()))?;
            let (e, empty) = match &ev {
                Event::Start(e) => (e.clone(), false),
                Event::Empty(e) => (e.clone(), true),
                Event::End(_) => {
                    if stack.pop().as_deref() == Some("Parameter") {
                        param = None;
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let tag = local(&e);
            let a = attrs(&e)?;
            let parent = stack.last().map(String::as_str).unwrap_or("");
            match (parent, tag.as_str()) {
                (_, "SystemStructureDescription") => {
                    sys.name = a.get("name").cloned().unwrap_or_default();
                    if a.get("version").is_some_and(|v| !v.starts_with('1')) {
                        return Err(err(format!("SSP version {} is not 1.x", a["version"])));
                    }
                }
                ("SystemStructureDescription", "System") => {
                    if seen_system {
                        return Err(err("more than one top-level System"));
                    }
                    seen_system = true;
                }
                ("Elements", "System") => return Err(err("nested systems are not supported")),
                ("Elements", "Component") => {
                    let name = a
                        .get("name")
                        .cloned()
                        .ok_or(err("Component without name"))?;
                    let source = a
                        .get("source")
                        .ok_or(err(format!("Component {name} without source")))?;
                    if let Some(t) = a.get("type") {
                        if t != "application/x-fmu-sharedlibrary" {
                            return Err(err(format!("Component {name}: type {t} is not an FMU")));
                        }
                    }
                    let rel = source.strip_prefix("file:").unwrap_or(source);
                    sys.components.push(Component {
                        name,
                        source: root.join(rel),
                        parameters: Vec::new(),
                    });
                }
                ("ParameterBindings", "ParameterBinding") => {
                    if let Some(src) = a.get("source") {
                        return Err(err(format!(
                            "external parameter source {src:?} is not supported (use inline ParameterValues)"
                        )));
                    }
                }
                ("Parameters", "Parameter") => {
                    param = Some(
                        a.get("name")
                            .cloned()
                            .ok_or(err("Parameter without name"))?,
                    );
                }
                ("Parameter", ty @ ("Real" | "Integer" | "Boolean" | "String")) => {
                    let name = param.clone().ok_or(err("value outside Parameter"))?;
                    let text = a
                        .get("value")
                        .ok_or(err(format!("Parameter {name} without value")))?;
                    let kind = match ty {
                        "Real" => super::VariableType::Real,
                        "Integer" => super::VariableType::Integer,
                        "Boolean" => super::VariableType::Boolean,
                        _ => super::VariableType::String,
                    };
                    let value = Value::parse(kind, text)
                        .map_err(|m| err(format!("Parameter {name}: {m}")))?;
                    sys.components
                        .last_mut()
                        .ok_or(err("Parameter outside a Component"))?
                        .parameters
                        .push((name, value));
                }
                ("Connections", "Connection") => {
                    let get = |k: &str| {
                        a.get(k)
                            .cloned()
                            .ok_or(err(format!("Connection without {k}")))
                    };
                    sys.connections.push(Connection {
                        start_element: get("startElement")?,
                        start_connector: get("startConnector")?,
                        end_element: get("endElement")?,
                        end_connector: get("endConnector")?,
                    });
                }
                ("SystemStructureDescription", "DefaultExperiment") => {
                    let num = |k: &str| -> Result<Option<f64>, MasterError> {
                        a.get(k)
                            .map(|v| v.parse().map_err(|_| err(format!("{k} = {v:?}"))))
                            .transpose()
                    };
                    sys.start_time = num("startTime")?.unwrap_or(0.0);
                    sys.stop_time = num("stopTime")?;
                }
                (_, "FixedStepAlgorithm") => {
                    if let Some(v) = a.get("baseStepSize") {
                        sys.step_size = Some(
                            v.parse()
                                .map_err(|_| err(format!("baseStepSize = {v:?}")))?,
                        );
                    }
                }
                _ => {}
            }
            if !empty {
                stack.push(tag);
            }
        }
        if !seen_system {
            return Err(err("no System element"));
        }
        let names: Vec<&str> = sys.components.iter().map(|c| c.name.as_str()).collect();
        for c in &sys.connections {
            for el in [&c.start_element, &c.end_element] {
                if !names.contains(&el.as_str()) {
                    return Err(err(format!("connection names unknown component {el:?}")));
                }
            }
        }
        Ok(sys)
    }
}

/// Minimal XML escaping for attribute values.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Name of the parameter set every component's inline binding carries.
pub const PARAMETER_SET: &str = "initial_values";

/// A component to write: name, source (relative to the SSP root), parameter values.
pub type ComponentSpec = (String, String, Vec<(String, Value)>);

/// Write a `SystemStructure.ssd` for components/connections (sources as given, relative to
/// the SSP root).
pub fn write_ssd(
    name: &str,
    components: &[ComponentSpec],
    connections: &[Connection],
    stop_time: f64,
    step_size: f64,
) -> String {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s.push_str(&format!(
        "<ssd:SystemStructureDescription version=\"1.0\" name=\"{}\"\n  xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\"\n  xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\"\n  xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\"\n  xmlns:osp=\"http://opensimulationplatform.com/SSP/OSPAnnotations\">\n",
        escape(name)
    ));
    s.push_str(&format!(
        "  <ssd:System name=\"{}\">\n    <ssd:Elements>\n",
        escape(name)
    ));
    for (cname, source, params) in components {
        s.push_str(&format!(
            "      <ssd:Component name=\"{}\" source=\"{}\" type=\"application/x-fmu-sharedlibrary\">\n",
            escape(cname),
            escape(source)
        ));
        // Connectors of this component, from the connections.
        let mut conns: Vec<(String, &str)> = Vec::new();
        for c in connections {
            if &c.start_element == cname && !conns.iter().any(|x| x.0 == c.start_connector) {
                conns.push((c.start_connector.clone(), "output"));
            }
            if &c.end_element == cname && !conns.iter().any(|x| x.0 == c.end_connector) {
                conns.push((c.end_connector.clone(), "input"));
            }
        }
        if !conns.is_empty() {
            s.push_str("        <ssd:Connectors>\n");
            for (n, kind) in conns {
                s.push_str(&format!(
                    "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:Real/></ssd:Connector>\n",
                    escape(&n)
                ));
            }
            s.push_str("        </ssd:Connectors>\n");
        }
        if !params.is_empty() {
            s.push_str("        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n");
            // One set name across components: ecos applies a named set (`init(parameter_set=…)`)
            // to every component; libcosim applies inline bindings regardless of the name.
            s.push_str(&format!(
                "              <ssv:ParameterSet version=\"1.0\" name=\"{PARAMETER_SET}\">\n                <ssv:Parameters>\n"
            ));
            for (pname, v) in params {
                let (ty, text) = match v {
                    Value::Real(x) => ("Real", format!("{x:?}")),
                    Value::Integer(x) => ("Integer", x.to_string()),
                    Value::Int64(x) => ("Integer", x.to_string()),
                    Value::Boolean(x) => ("Boolean", x.to_string()),
                    Value::String(x) => ("String", escape(x)),
                };
                s.push_str(&format!(
                    "                  <ssv:Parameter name=\"{}\"><ssv:{ty} value=\"{text}\"/></ssv:Parameter>\n",
                    escape(pname)
                ));
            }
            s.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n");
        }
        s.push_str("      </ssd:Component>\n");
    }
    s.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for c in connections {
        s.push_str(&format!(
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>\n",
            escape(&c.start_element),
            escape(&c.start_connector),
            escape(&c.end_element),
            escape(&c.end_connector)
        ));
    }
    s.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    s.push_str(&format!(
        "  <ssd:DefaultExperiment startTime=\"0\" stopTime=\"{stop_time:?}\">\n    <ssd:Annotations>\n      <ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize=\"{step_size:?}\"/></osp:Algorithm>\n      </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>\n"
    ));
    s.push_str("</ssd:SystemStructureDescription>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ssd_with(body: &str) -> String {
        format!(
            r#"<?xml version="1.0"?>
<ssd:SystemStructureDescription version="1.0" name="t" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
<ssd:System name="s">{body}</ssd:System></ssd:SystemStructureDescription>"#
        )
    }

    #[test]
    fn written_ssd_parses_back() {
        let comps = vec![
            (
                "a".to_string(),
                "resources/A.fmu".to_string(),
                vec![
                    ("x".to_string(), Value::Real(0.1)),
                    ("n".to_string(), Value::Integer(3)),
                    ("b".to_string(), Value::Boolean(true)),
                    ("s".to_string(), Value::String("lete-sand & <co>".into())),
                ],
            ),
            ("b".to_string(), "resources/B.fmu".to_string(), vec![]),
        ];
        let cons = vec![Connection {
            start_element: "a".into(),
            start_connector: "y".into(),
            end_element: "b".into(),
            end_connector: "u".into(),
        }];
        let text = write_ssd("sys", &comps, &cons, 2.5, 0.001);
        let sys = SystemStructure::parse(&text, Path::new("/root"), None).unwrap();
        assert_eq!(sys.name, "sys");
        assert_eq!(sys.components.len(), 2);
        assert_eq!(sys.components[0].source, Path::new("/root/resources/A.fmu"));
        assert_eq!(sys.components[0].parameters, comps[0].2);
        assert_eq!(sys.connections, cons);
        assert_eq!(sys.stop_time, Some(2.5));
        assert_eq!(sys.step_size, Some(0.001));
    }

    #[test]
    fn unsupported_or_broken_systems_are_refused() {
        let nested = ssd_with(r#"<ssd:Elements><ssd:System name="inner"/></ssd:Elements>"#);
        assert!(SystemStructure::parse(&nested, Path::new("."), None).is_err());
        let external = ssd_with(
            r#"<ssd:Elements><ssd:Component name="a" source="A.fmu"><ssd:ParameterBindings><ssd:ParameterBinding source="p.ssv"/></ssd:ParameterBindings></ssd:Component></ssd:Elements>"#,
        );
        let e = SystemStructure::parse(&external, Path::new("."), None).unwrap_err();
        assert!(e.to_string().contains("p.ssv"), "{e}");
        let dangling = ssd_with(
            r#"<ssd:Elements><ssd:Component name="a" source="A.fmu"/></ssd:Elements><ssd:Connections><ssd:Connection startElement="a" startConnector="y" endElement="ghost" endConnector="u"/></ssd:Connections>"#,
        );
        assert!(SystemStructure::parse(&dangling, Path::new("."), None).is_err());
        let bad_value = ssd_with(
            r#"<ssd:Elements><ssd:Component name="a" source="A.fmu"><ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet><ssv:Parameters><ssv:Parameter name="x"><ssv:Real value="abc"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings></ssd:Component></ssd:Elements>"#,
        );
        assert!(SystemStructure::parse(&bad_value, Path::new("."), None).is_err());
        assert!(SystemStructure::parse("<nothing/>", Path::new("."), None).is_err());
        assert!(SystemStructure::load("/nonexistent/x.ssp").is_err());
    }
}
