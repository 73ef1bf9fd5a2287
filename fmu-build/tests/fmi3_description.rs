//! The FMI 3.0 modelDescription.xml of every FMU, as fmu-build writes it, says what the
//! FMI 2.0 one says: every variable's name, value reference, causality, variability,
//! initial, start, min, max, unit, display unit and declared type (a Float64's unit and
//! display unit are those of its Float64Type), the unit definitions,
//! every output and initial unknown with its dependencies (indices in FMI 2, value
//! references in FMI 3), the token and the capability flags. The two cannot drift: the
//! FMI 3 XML is never written by hand, and this reads both back.

use fmu_build::fmi3::{model_description, parse, Element};
use std::collections::BTreeMap;

fn fmi2_xmls() -> Vec<(String, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .join("modelDescription");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .map(|p| {
            (
                p.file_stem().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    assert_eq!(out.len(), 6);
    out
}

type Fields = BTreeMap<&'static str, String>;

/// The fields of one variable both standards share, by value reference.
fn fields(name: &str, vr: &str, holder: &Element, ty: &str, typed: &Element) -> (u32, Fields) {
    let mut f = Fields::new();
    f.insert("name", name.to_string());
    f.insert("type", ty.to_string());
    for k in ["causality", "variability", "initial", "description"] {
        f.insert(k, holder.attr(k).unwrap_or("").to_string());
    }
    for k in [
        "unit",
        "displayUnit",
        "min",
        "max",
        "declaredType",
        "nominal",
    ] {
        f.insert(k, typed.attr(k).unwrap_or("").to_string());
    }
    (vr.parse().unwrap(), f)
}

fn fmi2_variables(md: &Element) -> BTreeMap<u32, Fields> {
    md.child("ModelVariables")
        .unwrap()
        .all("ScalarVariable")
        .map(|v| {
            let ty = &v.children[0];
            let name = match ty.name.as_str() {
                "Real" => "Float64",
                "Integer" => "Int32",
                t => t,
            };
            let (vr, mut f) = fields(
                v.attr("name").unwrap(),
                v.attr("valueReference").unwrap(),
                v,
                name,
                ty,
            );
            f.insert("start", ty.attr("start").unwrap_or("").to_string());
            (vr, f)
        })
        .collect()
}

/// The Float64Types by name. Each carries a unit (and display unit) only: the conversion
/// declares every Real with a unit as one, and nothing else.
fn float_types(md: &Element) -> BTreeMap<String, &Element> {
    let types: BTreeMap<String, &Element> = md
        .child("TypeDefinitions")
        .into_iter()
        .flat_map(|t| t.all("Float64Type"))
        .map(|t| (t.attr("name").unwrap().to_string(), t))
        .collect();
    for (name, t) in &types {
        let keys: Vec<&str> = t.attrs.iter().map(|(k, _)| k.as_str()).collect();
        assert!(
            t.attr("unit").is_some()
                && keys
                    .iter()
                    .all(|k| ["name", "unit", "displayUnit"].contains(k)),
            "Float64Type {name}: {keys:?}"
        );
    }
    types
}

fn fmi3_variables(md: &Element) -> BTreeMap<u32, Fields> {
    let types = float_types(md);
    md.child("ModelVariables")
        .unwrap()
        .children
        .iter()
        .filter(|v| v.attr("causality") != Some("independent"))
        .map(|v| {
            let (vr, mut f) = fields(
                v.attr("name").unwrap(),
                v.attr("valueReference").unwrap(),
                v,
                &v.name,
                v,
            );
            if v.name == "Float64" {
                assert!(v.attr("unit").is_none() && v.attr("displayUnit").is_none());
                if let Some(t) = v.attr("declaredType") {
                    let t = types.get(t).unwrap_or_else(|| panic!("no Float64Type {t}"));
                    f.insert("unit", t.attr("unit").unwrap().to_string());
                    f.insert(
                        "displayUnit",
                        t.attr("displayUnit").unwrap_or("").to_string(),
                    );
                    f.insert("declaredType", String::new());
                }
            }
            let start = match v.name.as_str() {
                "String" => v.child("Start").and_then(|s| s.attr("value")),
                _ => v.attr("start"),
            };
            f.insert("start", start.unwrap_or("").to_string());
            (vr, f)
        })
        .collect()
}

type Structure = Vec<(String, String, Option<String>)>;

fn fmi2_structure(md: &Element) -> Structure {
    let vars: Vec<&str> = md
        .child("ModelVariables")
        .unwrap()
        .all("ScalarVariable")
        .map(|v| v.attr("valueReference").unwrap())
        .collect();
    let vr = |i: &str| vars[i.parse::<usize>().unwrap() - 1].to_string();
    let ms = md.child("ModelStructure").unwrap();
    let mut out = Structure::new();
    for (list, tag) in [("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")] {
        for u in ms.child(list).iter().flat_map(|l| l.all("Unknown")) {
            let deps = u
                .attr("dependencies")
                .map(|d| d.split_whitespace().map(vr).collect::<Vec<_>>().join(" "));
            out.push((tag.to_string(), vr(u.attr("index").unwrap()), deps));
        }
    }
    out
}

fn fmi3_structure(md: &Element) -> Structure {
    md.child("ModelStructure")
        .unwrap()
        .children
        .iter()
        .map(|u| {
            (
                u.name.clone(),
                u.attr("valueReference").unwrap().to_string(),
                u.attr("dependencies").map(str::to_owned),
            )
        })
        .collect()
}

#[test]
fn every_fmi3_description_says_what_its_fmi2_description_says() {
    for (id, xml2) in fmi2_xmls() {
        let xml3 = model_description(&xml2).unwrap();
        let (md2, md3) = (parse(&xml2).unwrap(), parse(&xml3).unwrap());
        assert_eq!(md3.attr("fmiVersion"), Some("3.0"));
        assert_eq!(md3.attr("instantiationToken"), md2.attr("guid"), "{id}");
        assert_eq!(md3.attr("modelName"), md2.attr("modelName"), "{id}");
        let (v2, v3) = (fmi2_variables(&md2), fmi3_variables(&md3));
        assert_eq!(v2, v3, "{id}: variables");
        // The independent variable FMI 3 requires sits after every other value reference.
        let time: Vec<&Element> = md3
            .child("ModelVariables")
            .unwrap()
            .children
            .iter()
            .filter(|v| v.attr("causality") == Some("independent"))
            .collect();
        assert_eq!(time.len(), 1, "{id}");
        let time_vr: u32 = time[0].attr("valueReference").unwrap().parse().unwrap();
        assert_eq!(time_vr, v2.keys().max().unwrap() + 1, "{id}");
        assert_eq!(
            fmi2_structure(&md2),
            fmi3_structure(&md3),
            "{id}: ModelStructure"
        );
        let units = |md: &Element| format!("{:?}", md.child("UnitDefinitions"));
        assert_eq!(units(&md2), units(&md3), "{id}: UnitDefinitions");
        let (cs2, cs3) = (
            md2.child("CoSimulation").unwrap(),
            md3.child("CoSimulation").unwrap(),
        );
        for (k2, k3) in [
            ("modelIdentifier", "modelIdentifier"),
            ("canGetAndSetFMUstate", "canGetAndSetFMUState"),
            ("canSerializeFMUstate", "canSerializeFMUState"),
            (
                "providesDirectionalDerivative",
                "providesDirectionalDerivatives",
            ),
            (
                "providesDirectionalDerivative",
                "providesAdjointDerivatives",
            ),
            (
                "canHandleVariableCommunicationStepSize",
                "canHandleVariableCommunicationStepSize",
            ),
        ] {
            assert_eq!(cs2.attr(k2), cs3.attr(k3), "{id}: {k3}");
        }
        assert_eq!(cs3.attr("hasEventMode"), Some("false"));
        let items = |md: &Element, outer: &str| -> Vec<String> {
            md.child("TypeDefinitions")
                .into_iter()
                .flat_map(|t| t.children.iter())
                .flat_map(|t| {
                    let list = if outer.is_empty() {
                        Some(t)
                    } else {
                        t.child(outer)
                    };
                    list.into_iter()
                        .flat_map(|l| l.all("Item"))
                        .map(|i| format!("{:?}", i.attrs))
                })
                .collect()
        };
        assert_eq!(
            items(&md2, "Enumeration"),
            items(&md3, ""),
            "{id}: enumeration items"
        );
        // The same source gives the same bytes.
        assert_eq!(model_description(&xml2).unwrap(), xml3);
    }
}
