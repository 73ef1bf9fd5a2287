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
        for (segments, degrees) in targets(&tree, scenario, path).map_err(err)? {
            let (leaf, in_degrees) =
                leaf(&mut tree, &segments).map_err(|m| err(format!("{path}: {m}")))?;
            let x = if degrees || in_degrees {
                x.to_radians()
            } else {
                *x
            };
            *leaf = match leaf {
                Value::Float(_) => Value::Float(x),
                Value::Integer(_) if x.fract() == 0.0 && x.abs() < 9.0e15 => {
                    Value::Integer(x as i64)
                }
                Value::Integer(_) => return Err(err(format!("{path}: {x} is not a whole number"))),
                _ => unreachable!("`leaf` gives numbers only"),
            };
        }
    }
    let mut out: Scenario = tree
        .try_into()
        .map_err(|e: toml::de::Error| err(e.to_string()))?;
    out.base_dir = scenario.base_dir.clone();
    out.validate()?;
    Ok(out)
}

/// The scenario's current value at each path, in the paths' units (for `soil.FIELD`, the
/// first patch's): what a campaign checks its paths with before it runs.
pub fn current_values(scenario: &Scenario, paths: &[String]) -> Result<Vec<f64>, SimError> {
    let err = |m: String| SimError::Scenario(format!("{}: {m}", scenario.name));
    let mut tree = Value::try_from(scenario).map_err(|e| err(e.to_string()))?;
    let mut values = Vec::with_capacity(paths.len());
    for path in paths {
        let mut first = None;
        for (segments, degrees) in targets(&tree, scenario, path).map_err(err)? {
            let (leaf, in_degrees) =
                leaf(&mut tree, &segments).map_err(|m| err(format!("{path}: {m}")))?;
            let x = leaf.as_float().or(leaf.as_integer().map(|i| i as f64));
            let x = x.expect("`leaf` gives numbers only");
            first.get_or_insert(if degrees || in_degrees {
                x.to_degrees()
            } else {
                x
            });
        }
        values.push(first.ok_or_else(|| err(format!("{path}: no terrain patch")))?);
    }
    Ok(values)
}

/// The tree paths a campaign path stands for, each with whether its value is in degrees.
fn targets(
    tree: &Value,
    scenario: &Scenario,
    path: &str,
) -> Result<Vec<(Vec<String>, bool)>, String> {
    let strings = |s: &[&str]| s.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    Ok(if path == "grade_deg" {
        let points = tree
            .get("rover")
            .and_then(|r| r.get("grade"))
            .and_then(|g| g.get("points"))
            .and_then(Value::as_array)
            .map_or(0, Vec::len);
        let last = points
            .checked_sub(1)
            .ok_or("grade_deg: the grade profile has no points")?;
        vec![(
            strings(&["rover", "grade", "points", &last.to_string(), "1"]),
            true,
        )]
    } else if let Some(field) = path.strip_prefix("soil.") {
        (0..scenario.terrain.len())
            .map(|i| (strings(&["terrain", &i.to_string(), "soil", field]), false))
            .collect()
    } else {
        vec![(path.split('.').map(String::from).collect(), false)]
    })
}

/// The number at `path` in `tree`, and whether the path gives it in degrees (an angle's
/// name + `_deg`); a library soil on the way is made explicit first.
fn leaf<'a>(tree: &'a mut Value, path: &[String]) -> Result<(&'a mut Value, bool), String> {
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
    let (last, degrees) = match last.strip_suffix("_deg") {
        Some(stem) if child(node, last).is_none() && child(node, stem).is_some() => (stem, true),
        _ => (last.as_str(), false),
    };
    let leaf = child(node, last).ok_or_else(|| format!("no {:?}", path.join(".")))?;
    match leaf {
        Value::Float(_) | Value::Integer(_) => Ok((leaf, degrees)),
        other => Err(format!("is a {}, not a number", other.type_str())),
    }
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
    fn current_values_are_read_in_the_paths_units() {
        let s = slope_ramp();
        let paths = [
            "rover.mass",
            "soil.friction_angle_deg",
            "grade_deg",
            "record_every",
        ];
        let paths: Vec<String> = paths.iter().map(|p| p.to_string()).collect();
        let v = current_values(&s, &paths).unwrap();
        let lete = resolve_soil(&s.terrain[0].soil).unwrap();
        let grade = s.rover.grade.points.last().unwrap().1.to_degrees();
        assert_eq!(
            v,
            [s.rover.mass, lete.friction_angle.to_degrees(), grade, 20.0]
        );
        approx::assert_relative_eq!(grade, 15.0, max_relative = 1e-12);
        let e = current_values(&s, &["wheel.radiuss".to_string()]).unwrap_err();
        assert!(e.to_string().contains("no \"wheel.radiuss\""), "{e}");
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
