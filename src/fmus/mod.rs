//! The FMUs of this binary: one file per FMU mapping its variables to the physics, and the
//! dispatch table `fmi2Instantiate` searches by GUID.
//!
//! Adding an FMU: write `modelDescription/<Id>.xml`, a file here implementing
//! `fmi::CoSimModel` with `DESCRIPTION = &generated::<id>::DESCRIPTION`, and one line in
//! `REGISTRY` (docs/architecture.md, "How to add an FMU"). The export layer learns of the
//! registry only through the `export_fmi2!` invocation below.

/// Tables generated from `modelDescription/*.xml` by the build script.
#[allow(clippy::all)]
pub mod generated {
    include!(concat!(env!("OUT_DIR"), "/model_descriptions.rs"));
}

/// The value references of a wheel FMU's soil_* parameters, in the order of
/// `terramechanics::soil::SOIL_FIELDS`, from its generated `vr` module (both wheel FMUs
/// name them alike; `fmus::tests` checks the order against each XML).
macro_rules! soil_vrs {
    ($vr:ident) => {
        [
            $vr::SOIL_COHESION,
            $vr::SOIL_FRICTION_ANGLE,
            $vr::SOIL_SHEAR_DEFORMATION_MODULUS,
            $vr::SOIL_SINKAGE_MODULUS,
            $vr::SOIL_SINKAGE_EXPONENT,
            $vr::SOIL_COHESIVE_MODULUS,
            $vr::SOIL_FRICTIONAL_MODULUS,
            $vr::SOIL_BEKKER_EXPONENT,
            $vr::SOIL_MAX_STRESS_ANGLE_COEFFICIENT,
            $vr::SOIL_MAX_STRESS_ANGLE_SLIP_COEFFICIENT,
            $vr::SOIL_EXIT_ANGLE_COEFFICIENT,
            $vr::SOIL_LUG_SLIP_START,
            $vr::SOIL_LUG_SLIP_END,
        ]
    };
}
pub(crate) use soil_vrs;

/// The file a String parameter `variable` names: an absolute path, or a name in the FMU's
/// `resources/`.
fn resource_path(
    resources: Option<&std::path::Path>,
    variable: &str,
    name: &str,
) -> Result<std::path::PathBuf, String> {
    let path = std::path::Path::new(name);
    if path.is_absolute() {
        return Ok(path.to_path_buf());
    }
    match resources {
        Some(dir) => Ok(dir.join(path)),
        None => Err(format!(
            "{variable} = '{name}' is a relative name but no fmuResourceLocation was given; give an absolute path"
        )),
    }
}

/// Reads a wheel FMU's `terrain_map` parameter: a name in the FMU's `resources/` or an
/// absolute path, with its soils from the FMU's library.
fn read_terrain_map(
    resources: Option<&std::path::Path>,
    name: &str,
    library: &crate::terramechanics::SoilLibrary,
) -> Result<crate::terramechanics::TerrainMap, String> {
    let path = resource_path(resources, "terrain_map", name)?;
    crate::terramechanics::TerrainMap::from_file(&path, library).map_err(|e| e.to_string())
}

/// A wheel FMU's `lug_count` Integer as the wheel's count.
fn lug_count(value: i32) -> Result<u32, String> {
    u32::try_from(value).map_err(|_| format!("lug_count = {value} is negative"))
}

/// The soil library of an FMU: its `resources/soils.toml`, or the one built into the binary
/// (with a warning) when the environment gave no resource location.
fn soil_library(
    resources: Option<&std::path::Path>,
    log: &crate::fmi::Logger,
) -> Result<crate::terramechanics::SoilLibrary, String> {
    use crate::terramechanics::SoilLibrary;
    match resources {
        Some(dir) => {
            SoilLibrary::from_file(dir.join(terra_wheel::SOIL_FILE)).map_err(|e| e.to_string())
        }
        None => {
            log.warning(
                "no fmuResourceLocation given: using the soil library built into the binary",
            );
            Ok(SoilLibrary::builtin())
        }
    }
}

pub mod driven_terra_wheel;
pub mod rover;
pub mod terra_wheel;
pub mod terrain_estimator;
pub mod traction_controller;
pub mod trivial;

use crate::fmi::FmuEntry;

/// The dispatch table: one row per FMU in this binary.
pub static REGISTRY: &[FmuEntry] = &[
    FmuEntry::of::<terra_wheel::TerraWheel>(),
    FmuEntry::of::<traction_controller::TractionControllerFmu>(),
    FmuEntry::of::<rover::RoverFmu>(),
    FmuEntry::of::<trivial::Trivial>(),
    FmuEntry::of::<driven_terra_wheel::DrivenTerraWheel>(),
    FmuEntry::of::<terrain_estimator::TerrainEstimatorFmu>(),
];

crate::export_fmi2!(REGISTRY);
crate::export_fmi3!(REGISTRY);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::description::{Causality, VarType};
    use crate::fmi2::logger::REQUIRED_CATEGORIES;
    use std::collections::BTreeSet;

    #[test]
    fn registry_is_consistent_with_every_model_description() {
        let mut guids = BTreeSet::new();
        for e in REGISTRY {
            let d = e.description;
            assert!(guids.insert(d.guid), "duplicate GUID {}", d.guid);
            for c in REQUIRED_CATEGORIES {
                assert!(
                    d.log_categories.contains(&c),
                    "{}: category {c} missing",
                    d.model_identifier
                );
            }
            let mut seen = BTreeSet::new();
            for v in d.variables {
                assert!(
                    seen.insert((v.value_reference, v.var_type.access() as u8)),
                    "{}: vr {} reused",
                    d.model_identifier,
                    v.value_reference
                );
            }
            // Every output is listed in ModelStructure/Outputs and InitialUnknowns, and nothing else is.
            let outputs: BTreeSet<u32> = d
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Output)
                .map(|v| v.value_reference)
                .collect();
            let listed: BTreeSet<u32> = d.outputs.iter().map(|u| u.value_reference).collect();
            assert_eq!(
                outputs, listed,
                "{}: ModelStructure/Outputs",
                d.model_identifier
            );
            let initial: BTreeSet<u32> = d
                .initial_unknowns
                .iter()
                .map(|u| u.value_reference)
                .collect();
            assert!(
                outputs.is_subset(&initial),
                "{}: InitialUnknowns",
                d.model_identifier
            );
            // A model that gives the derivatives of its step has no direct feedthrough.
            if e.step_derivatives {
                for u in d.outputs {
                    assert_eq!(
                        u.dependencies,
                        Some(&[][..]),
                        "{}: output vr {} declares a direct dependency, but the model's outputs change only in doStep",
                        d.model_identifier,
                        u.value_reference
                    );
                }
            }
            // Output dependencies may only name inputs.
            for u in d.outputs {
                for dep in u.dependencies.unwrap_or(&[]) {
                    let var = d
                        .variables
                        .iter()
                        .find(|v| v.value_reference == *dep && v.var_type == VarType::Real)
                        .unwrap();
                    assert_eq!(
                        var.causality,
                        Causality::Input,
                        "{}: output {} depends on {}",
                        d.model_identifier,
                        u.value_reference,
                        var.name
                    );
                }
            }
        }
    }

    #[test]
    fn the_sorted_lookup_finds_what_a_linear_search_finds() {
        for e in REGISTRY {
            let d = e.description;
            let indexed: usize = d
                .by_reference
                .iter()
                .map(|t| t.iter().filter(|&&k| k > 0).count())
                .sum();
            assert_eq!(indexed, d.variables.len());
            for v in d.variables {
                let ty = v.var_type.access();
                let linear = d
                    .variables
                    .iter()
                    .find(|w| w.value_reference == v.value_reference && w.var_type.access() == ty);
                assert_eq!(d.variable(v.value_reference, ty), linear, "{}", v.name);
            }
            assert!(d.variable(u32::MAX, VarType::Real).is_none());
        }
    }

    #[test]
    fn every_registered_model_starts_at_its_xml_start_values() {
        use crate::fmi2::exports::start_matches;
        use crate::fmi2::Logger;
        let resources = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
        for e in REGISTRY {
            let d = e.description;
            let model = (e.instantiate)(Some(&resources), &Logger::silent(d.log_categories))
                .unwrap_or_else(|m| panic!("{}: {m}", d.model_identifier));
            for v in d.variables {
                let r = v.value_reference;
                let served = match v.var_type.access() {
                    VarType::Real => model.get_real(r).is_some(),
                    VarType::Integer => model.get_integer(r).is_some(),
                    VarType::Boolean => model.get_boolean(r).is_some(),
                    _ => model.get_string(r).is_some(),
                };
                assert!(
                    served,
                    "{}: {} is declared but not served",
                    d.model_identifier, v.name
                );
                assert!(
                    start_matches(v, model.as_ref()),
                    "{}: {} does not start at its XML start {:?}",
                    d.model_identifier,
                    v.name,
                    v.start
                );
            }
        }
    }
}

#[cfg(test)]
mod mapping_tests {
    //! Every variable of the Rover, TractionController, DrivenTerraWheel and TerrainEstimator
    //! descriptions is mapped by their
    //! Rust files: readable after instantiation, and every parameter and input settable to
    //! its start value (one definition — the XML — and the mapping agree).
    use crate::fmi2::description::{Causality, Start, VarType};
    use crate::fmi2::{CoSimModel, Logger, Outcome};

    fn check<M: CoSimModel>() {
        let d = M::DESCRIPTION;
        let log = Logger::silent(d.log_categories);
        let mut m = M::instantiate(None, &log).unwrap();
        for v in d.variables {
            let vr = v.value_reference;
            let readable = match v.var_type {
                VarType::Real => m.get_real(vr).is_some(),
                VarType::Integer | VarType::Enumeration => m.get_integer(vr).is_some(),
                VarType::Boolean => m.get_boolean(vr).is_some(),
                VarType::String => m.get_string(vr).is_some(),
            };
            assert!(readable, "{}: {} not readable", d.model_identifier, v.name);
            if matches!(v.causality, Causality::Parameter | Causality::Input) {
                let r = match v.start {
                    Start::Real(x) => m.set_real(vr, x),
                    Start::Integer(x) => m.set_integer(vr, x),
                    Start::Boolean(x) => m.set_boolean(vr, x),
                    Start::String(x) => m.set_string(vr, x),
                    Start::None => Ok(()),
                };
                assert!(
                    r.is_ok(),
                    "{}: {} not settable: {r:?}",
                    d.model_identifier,
                    v.name
                );
                if let Start::Real(x) = v.start {
                    assert_eq!(m.get_real(vr), Some(x), "{}", v.name);
                }
            }
        }
        assert_eq!(m.initialize(&log), Outcome::Ok);
        assert_eq!(m.do_step(0.0, 1e-3, &log), Outcome::Ok);
    }

    #[test]
    fn rover_controller_and_driven_wheel_map_every_variable() {
        check::<super::rover::RoverFmu>();
        check::<super::traction_controller::TractionControllerFmu>();
        check::<super::driven_terra_wheel::DrivenTerraWheel>();
        check::<super::terrain_estimator::TerrainEstimatorFmu>();
    }
}
