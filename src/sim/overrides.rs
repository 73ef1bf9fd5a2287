//! A scenario with some of its numbers replaced, each named by its dotted path in the
//! scenario file: `rover.mass`, `wheel.radius`, `setpoint.dynamic_traction_ratio`,
//! `terrain.1.soil.cohesion` (array entries by index), the campaign tools' way to vary one
//! scenario sample by sample. Two shorthands: `soil.FIELD` sets the field on every terrain
//! patch, and `grade_deg` the grade of the grade profile's last point, in degrees; any angle
//! (stored in radians) may be given in degrees as its name + `_deg`. A soil
//! given by library name becomes its explicit parameters when one of them is set. A path
//! must name a number the scenario has (its defaults included): a misspelt one is an error,
//! never a silently ignored value. The result is validated like a scenario file.

use super::scenario::resolve_soil;
use super::{Scenario, SimError, SoilSpec};
use toml::Value;

/// `scenario` with each (path, value) of `set` applied in order.
pub fn with_overrides(scenario: &Scenario, set: &[(String, f64)]) -> Result<Scenario, SimError> {
    let err = |m: String| SimError::Scenario(format!("{}: {m}", scenario.name));
    let mut tree = Value::try_from(scenario).map_err(|e| err(e.to_string()))?;
    for (path, x) in set {
        if !x.is_finite() {
            return Err(err(format!("{path} = {x}: not a finite number")));
        }
        let targets: Vec<(Vec<String>, f64)> = if path == "grade_deg" {
            let points = tree
                .get("rover")
                .and_then(|r| r.get("grade"))
                .and_then(|g| g.get("points"))
                .and_then(Value::as_array)
                .map_or(0, Vec::len);
            let last = points
                .checked_sub(1)
                .ok_or_else(|| err("grade_deg: the grade profile has no points".into()))?;
            let segments = ["rover", "grade", "points", &last.to_string(), "1"];
            vec![(segments.map(String::from).to_vec(), x.to_radians())]
        } else if let Some(field) = path.strip_prefix("soil.") {
            (0..scenario.terrain.len())
                .map(|i| {
                    let segments = ["terrain", &i.to_string(), "soil", field];
                    (segments.map(String::from).to_vec(), *x)
                })
                .collect()
        } else {
            vec![(path.split('.').map(String::from).collect(), *x)]
        };
        for (segments, value) in targets {
            set_number(&mut tree, &segments, value).map_err(|m| err(format!("{path}: {m}")))?;
        }
    }
    let mut out: Scenario = tree
        .try_into()
        .map_err(|e: toml::de::Error| err(e.to_string()))?;
    out.base_dir = scenario.base_dir.clone();
    out.validate()?;
    Ok(out)
}

/// Set the number at `path` in `tree`; a library soil on the way is made explicit first.
fn set_number(tree: &mut Value, path: &[String], x: f64) -> Result<(), String> {
    let (last, inner) = path.split_last().ok_or("empty path")?;
    let mut node = tree;
    for (depth, key) in inner.iter().enumerate() {
        node = child(node, key).ok_or_else(|| format!("no {:?}", path[..=depth].join(".")))?;
        if let Value::String(name) = node {
            let soil = resolve_soil(&SoilSpec::Named(name.clone())).map_err(|e| e.to_string())?;
            *node = Value::try_from(soil).map_err(|e| e.to_string())?;
        }
    }
    // An angle may be given in degrees under its name + `_deg` (the scenario stores radians).
    let (last, x) = match last.strip_suffix("_deg") {
        Some(stem) if child(node, last).is_none() && child(node, stem).is_some() => {
            (stem, x.to_radians())
        }
        _ => (last.as_str(), x),
    };
    let leaf = child(node, last).ok_or_else(|| format!("no {:?}", path.join(".")))?;
    *leaf = match leaf {
        Value::Float(_) => Value::Float(x),
        Value::Integer(_) if x.fract() == 0.0 && x.abs() < 9.0e15 => Value::Integer(x as i64),
        Value::Integer(_) => return Err(format!("{x} is not a whole number")),
        other => return Err(format!("is a {}, not a number", other.type_str())),
    };
    Ok(())
}

fn child<'a>(node: &'a mut Value, key: &str) -> Option<&'a mut Value> {
    match node {
        Value::Table(t) => t.get_mut(key),
        Value::Array(a) => key.parse::<usize>().ok().and_then(|i| a.get_mut(i)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scenario::resolve_soil;

    fn slope_ramp() -> Scenario {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/slope_ramp.toml");
        Scenario::from_file(std::path::Path::new(path)).unwrap()
    }

    fn set(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
        pairs.iter().map(|&(p, x)| (p.to_string(), x)).collect()
    }

    #[test]
    fn no_override_gives_the_same_scenario() {
        let s = slope_ramp();
        assert_eq!(with_overrides(&s, &[]).unwrap(), s);
    }

    #[test]
    fn paths_set_numbers_and_library_soils_become_explicit() {
        let s = slope_ramp();
        let o = with_overrides(
            &s,
            &set(&[
                ("rover.mass", 14.5),
                ("soil.cohesion", 1234.5),
                ("grade_deg", 10.0),
                ("record_every", 10.0),
                ("terrain.0.soil.friction_angle_deg", 30.0),
            ]),
        )
        .unwrap();
        assert_eq!(o.rover.mass, 14.5);
        assert_eq!(o.record_every, 10);
        let last = o.rover.grade.points.last().unwrap().1;
        assert_eq!(last, 10f64.to_radians());
        let SoilSpec::Explicit(soil) = &o.terrain[0].soil else {
            panic!("soil stays named")
        };
        let lete = resolve_soil(&s.terrain[0].soil).unwrap();
        assert_eq!(soil.cohesion, 1234.5);
        assert_eq!(soil.friction_angle, 30f64.to_radians());
        assert_eq!(soil.sinkage_modulus, lete.sinkage_modulus);
        assert_eq!(
            soil.shear_deformation_modulus,
            lete.shear_deformation_modulus
        );
    }

    #[test]
    fn bad_paths_and_values_are_clear_errors() {
        let s = slope_ramp();
        for (pairs, says) in [
            (set(&[("rover.mas", 1.0)]), "no \"rover.mas\""),
            (
                set(&[("soil.cohesio", 1.0)]),
                "no \"terrain.0.soil.cohesio\"",
            ),
            (set(&[("name", 1.0)]), "not a number"),
            (set(&[("record_every", 2.5)]), "not a whole number"),
            (set(&[("rover.mass", f64::NAN)]), "not a finite number"),
            (set(&[("duration", -1.0)]), "duration"),
            (set(&[("terrain.7.from", 1.0)]), "no \"terrain.7\""),
        ] {
            let e = with_overrides(&s, &pairs).unwrap_err().to_string();
            assert!(e.contains(says), "{pairs:?}: {e}");
        }
    }
}
