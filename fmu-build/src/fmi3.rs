//! The FMI 3.0 modelDescription.xml of an FMU, written from its FMI 2.0 one: the FMI 2 XML
//! stays the single source of truth, and this conversion is the only way an FMI 3 XML comes
//! into being (fmu-build/tests/fmi3_description.rs checks the two cannot drift).
//!
//! Real → Float64, Integer → Int32, Enumeration (an Int64 in FMI 3) → Enumeration with its
//! type as an EnumerationType, Boolean and String alike (a String start becomes a `<Start>`
//! element); the GUID becomes the instantiationToken; units, log categories and the
//! default experiment are copied; a Real's unit and display unit move to a Float64Type of
//! that pair (named after it: `N`, `m in mm`), which the Float64 names as its declaredType
//! (valid FMI 3, and the form that importers with a strict schema of the variable element
//! read: fmi-sim's refuses `unit` on a Float64); ModelStructure's Unknowns become Output and
//! InitialUnknown elements whose dependencies are value references instead of 1-based
//! indices; the capability flags take their FMI 3 names (providesAdjointDerivatives follows
//! providesDirectionalDerivative: both come from the same partial derivatives), and FMI 3
//! gets the independent variable `time` it requires, at the value reference after the
//! highest one.

use quick_xml::escape::escape;
use quick_xml::events::Event;
use quick_xml::Reader;
use std::fmt::Write as _;

/// One element of the FMI 2 XML: name, attributes in document order, children.
#[derive(Debug, Clone, Default)]
pub struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Element>,
}

impl Element {
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }
    pub fn all<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

/// The element tree of an XML document (comments and text dropped).
pub fn parse(xml: &str) -> Result<Element, String> {
    let mut r = Reader::from_str(xml);
    let mut stack = vec![Element::default()];
    loop {
        let ev = r.read_event().map_err(|e| e.to_string())?;
        let (e, empty) = match &ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                let done = stack.pop().ok_or("unbalanced XML")?;
                stack
                    .last_mut()
                    .ok_or("unbalanced XML")?
                    .children
                    .push(done);
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let mut el = Element {
            name: String::from_utf8_lossy(e.name().as_ref()).into_owned(),
            ..Element::default()
        };
        for a in e.attributes() {
            let a = a.map_err(|e| e.to_string())?;
            el.attrs.push((
                String::from_utf8_lossy(a.key.as_ref()).into_owned(),
                a.unescape_value().map_err(|e| e.to_string())?.into_owned(),
            ));
        }
        if empty {
            stack.last_mut().unwrap().children.push(el);
        } else {
            stack.push(el);
        }
    }
    let mut root = stack.pop().ok_or("empty XML")?;
    root.children
        .pop()
        .ok_or_else(|| "no root element".to_string())
}

/// `<name a="v" …` for the given attributes, values escaped.
fn open(out: &mut String, indent: &str, name: &str, attrs: &[(&str, &str)]) {
    write!(out, "{indent}<{name}").unwrap();
    for (k, v) in attrs {
        write!(out, " {k}=\"{}\"", escape(*v)).unwrap();
    }
}

/// The attributes of `e` named in `keys` that it has, in that order, renamed by `rename`.
fn pick<'a>(e: &'a Element, keys: &[&'a str]) -> Vec<(&'a str, &'a str)> {
    keys.iter()
        .filter_map(|k| e.attr(k).map(|v| (*k, v)))
        .collect()
}

/// The Float64Type a Real with a unit is declared as: named after its unit and display unit.
fn unit_type_name(real: &Element) -> Option<String> {
    let unit = real.attr("unit")?;
    Some(match real.attr("displayUnit") {
        Some(d) => format!("{unit} in {d}"),
        None => unit.to_string(),
    })
}

/// The Float64Types of the Reals' (unit, display unit) pairs, in order of first use:
/// (name, unit, display unit).
fn unit_types(vars: &[&Element]) -> Result<Vec<(String, String, Option<String>)>, String> {
    let mut types: Vec<(String, String, Option<String>)> = Vec::new();
    for v in vars {
        let Some(real) = v.child("Real") else {
            continue;
        };
        let Some(name) = unit_type_name(real) else {
            continue;
        };
        if real.attr("declaredType").is_some() {
            return Err(format!(
                "{:?}: a Real with both a unit and a declaredType is not converted",
                v.attr("name")
            ));
        }
        if !types.iter().any(|t| t.0 == name) {
            let unit = real.attr("unit").unwrap_or_default().to_string();
            types.push((name, unit, real.attr("displayUnit").map(str::to_owned)));
        }
    }
    Ok(types)
}

/// The FMI 3.0 modelDescription.xml for the FMI 2.0 one.
pub fn model_description(fmi2_xml: &str) -> Result<String, String> {
    let md = parse(fmi2_xml)?;
    if md.name != "fmiModelDescription" || md.attr("fmiVersion") != Some("2.0") {
        return Err("not an FMI 2.0 modelDescription".into());
    }
    let cs = md.child("CoSimulation").ok_or("no CoSimulation element")?;
    let vars: Vec<&Element> = md
        .child("ModelVariables")
        .ok_or("no ModelVariables")?
        .all("ScalarVariable")
        .collect();
    let vr_of_index = |i: &str| -> Result<String, String> {
        let i: usize = i.parse().map_err(|_| format!("bad index {i:?}"))?;
        vars.get(i.wrapping_sub(1))
            .and_then(|v| v.attr("valueReference"))
            .map(str::to_owned)
            .ok_or_else(|| format!("ModelStructure index {i} out of range"))
    };
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut head = vec![("fmiVersion", "3.0")];
    head.extend(pick(&md, &["modelName"]));
    head.push((
        "instantiationToken",
        md.attr("guid").ok_or("no guid attribute")?,
    ));
    head.extend(pick(
        &md,
        &[
            "description",
            "author",
            "version",
            "copyright",
            "license",
            "generationTool",
            "variableNamingConvention",
        ],
    ));
    open(&mut out, "", "fmiModelDescription", &head);
    out.push_str(">\n\n");

    let flag = |k: &str| cs.attr(k).unwrap_or("false");
    let directional = flag("providesDirectionalDerivative");
    let mut co = pick(
        cs,
        &[
            "modelIdentifier",
            "needsExecutionTool",
            "canBeInstantiatedOnlyOncePerProcess",
        ],
    );
    co.extend([
        ("canGetAndSetFMUState", flag("canGetAndSetFMUstate")),
        ("canSerializeFMUState", flag("canSerializeFMUstate")),
        ("providesDirectionalDerivatives", directional),
        ("providesAdjointDerivatives", directional),
        (
            "canHandleVariableCommunicationStepSize",
            flag("canHandleVariableCommunicationStepSize"),
        ),
        (
            "maxOutputDerivativeOrder",
            cs.attr("maxOutputDerivativeOrder").unwrap_or("0"),
        ),
        ("hasEventMode", "false"),
        ("providesIntermediateUpdate", "false"),
        ("canReturnEarlyAfterIntermediateUpdate", "false"),
    ]);
    open(&mut out, "  ", "CoSimulation", &co);
    out.push_str("/>\n\n");

    if let Some(units) = md.child("UnitDefinitions") {
        out.push_str("  <UnitDefinitions>\n");
        for u in units.all("Unit") {
            open(&mut out, "    ", "Unit", &pick(u, &["name"]));
            out.push('>');
            for c in &u.children {
                let a: Vec<(&str, &str)> = c
                    .attrs
                    .iter()
                    .map(|(k, v)| (k.as_str(), v.as_str()))
                    .collect();
                open(&mut out, "", &c.name, &a);
                out.push_str("/>");
            }
            out.push_str("</Unit>\n");
        }
        out.push_str("  </UnitDefinitions>\n\n");
    }

    let unit_types = unit_types(&vars)?;
    let enumerations: Vec<&Element> = md
        .child("TypeDefinitions")
        .into_iter()
        .flat_map(|t| t.all("SimpleType"))
        .collect();
    if !unit_types.is_empty() || !enumerations.is_empty() {
        out.push_str("  <TypeDefinitions>\n");
        for (name, unit, display) in &unit_types {
            let mut a = vec![("name", name.as_str()), ("unit", unit.as_str())];
            if let Some(d) = display {
                a.push(("displayUnit", d.as_str()));
            }
            open(&mut out, "    ", "Float64Type", &a);
            out.push_str("/>\n");
        }
        for t in enumerations {
            let items = t.child("Enumeration").ok_or_else(|| {
                format!(
                    "SimpleType {:?}: only enumerations are converted",
                    t.attr("name")
                )
            })?;
            open(
                &mut out,
                "    ",
                "EnumerationType",
                &pick(t, &["name", "description"]),
            );
            out.push_str(">\n");
            for i in items.all("Item") {
                open(
                    &mut out,
                    "      ",
                    "Item",
                    &pick(i, &["name", "value", "description"]),
                );
                out.push_str("/>\n");
            }
            out.push_str("    </EnumerationType>\n");
        }
        out.push_str("  </TypeDefinitions>\n\n");
    }

    if let Some(cats) = md.child("LogCategories") {
        out.push_str("  <LogCategories>\n");
        for c in cats.all("Category") {
            let d = c.attr("description").map(|d| d.replace("fmi2", "fmi3"));
            let mut a = pick(c, &["name"]);
            if let Some(d) = &d {
                a.push(("description", d));
            }
            open(&mut out, "    ", "Category", &a);
            out.push_str("/>\n");
        }
        out.push_str("  </LogCategories>\n\n");
    }

    if let Some(de) = md.child("DefaultExperiment") {
        open(
            &mut out,
            "  ",
            "DefaultExperiment",
            &pick(de, &["startTime", "stopTime", "tolerance", "stepSize"]),
        );
        out.push_str("/>\n\n");
    }

    out.push_str("  <ModelVariables>\n");
    let mut max_vr = 0u64;
    for v in &vars {
        let vr = v
            .attr("valueReference")
            .ok_or("variable without valueReference")?;
        max_vr = max_vr.max(vr.parse().map_err(|_| format!("bad valueReference {vr}"))?);
        let ty = v
            .children
            .first()
            .ok_or_else(|| format!("{:?} has no type element", v.attr("name")))?;
        let name3 = match ty.name.as_str() {
            "Real" => "Float64",
            "Integer" => "Int32",
            "Enumeration" | "Boolean" | "String" => ty.name.as_str(),
            other => return Err(format!("unsupported type {other}")),
        };
        let mut a = pick(
            v,
            &[
                "name",
                "valueReference",
                "description",
                "causality",
                "variability",
                "initial",
            ],
        );
        let unit_type = (name3 == "Float64").then(|| unit_type_name(ty)).flatten();
        match &unit_type {
            Some(t) => a.push(("declaredType", t.as_str())),
            None => a.extend(pick(ty, &["declaredType"])),
        }
        a.extend(pick(
            ty,
            &["quantity", "relativeQuantity", "min", "max", "nominal"],
        ));
        let start = ty.attr("start");
        if name3 != "String" {
            if let Some(s) = start {
                a.push(("start", s));
            }
        }
        open(&mut out, "    ", name3, &a);
        match (name3, start) {
            ("String", Some(s)) => {
                out.push('>');
                open(&mut out, "", "Start", &[("value", s)]);
                out.push_str("/></String>\n");
            }
            _ => out.push_str("/>\n"),
        }
    }
    let time_vr = (max_vr + 1).to_string();
    open(
        &mut out,
        "    ",
        "Float64",
        &[
            ("name", "time"),
            ("valueReference", &time_vr),
            ("causality", "independent"),
            ("variability", "continuous"),
            ("description", "Simulation time"),
        ],
    );
    out.push_str("/>\n  </ModelVariables>\n\n  <ModelStructure>\n");
    let ms = md.child("ModelStructure").ok_or("no ModelStructure")?;
    for (list, tag) in [("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")] {
        for u in ms.child(list).iter().flat_map(|l| l.all("Unknown")) {
            let vr = vr_of_index(u.attr("index").ok_or("Unknown without index")?)?;
            let deps = match u.attr("dependencies") {
                Some(d) => Some(
                    d.split_whitespace()
                        .map(vr_of_index)
                        .collect::<Result<Vec<_>, _>>()?
                        .join(" "),
                ),
                None => None,
            };
            let mut a = vec![("valueReference", vr.as_str())];
            if let Some(d) = &deps {
                a.push(("dependencies", d));
                if let Some(k) = u.attr("dependenciesKind") {
                    a.push(("dependenciesKind", k));
                }
            }
            open(&mut out, "    ", tag, &a);
            out.push_str("/>\n");
        }
    }
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    Ok(out)
}
