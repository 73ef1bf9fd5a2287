use super::identification::{config, nominal_load};
use crate::online::adaptive::{optimum, AdaptiveSetpoint, AdaptiveSetpointConfig, Objective};
use crate::online::terrain::TerrainEstimator;
use crate::online::OnlineError;
use crate::terramechanics::{ClosedForm, SoilLibrary, Wheel, WheelSoilModel};

/// The max-TE optimum against a brute-force grid of 2001 slips on every library soil: the
/// same slip within 1e-3 and a TE at least the grid's best (to 1e-8).
#[test]
fn the_max_te_optimum_is_the_brute_force_maximum() {
    let wheel = Wheel::default();
    let load = nominal_load();
    let lib = SoilLibrary::builtin();
    for name in lib.names() {
        let soil = lib.get(name).unwrap();
        let sp = optimum(
            &wheel,
            &soil,
            load,
            Objective::MaxTractiveEfficiency { max_slip: 0.4 },
        )
        .unwrap();
        let (mut best_s, mut best_te) = (0.0, f64::NEG_INFINITY);
        for k in 0..=2000 {
            let s = 0.02 + 0.38 * k as f64 / 2000.0;
            let te = ClosedForm
                .at_load(&wheel, &soil, load, s)
                .unwrap()
                .tractive_efficiency;
            if te > best_te {
                (best_s, best_te) = (s, te);
            }
        }
        approx::assert_abs_diff_eq!(sp.slip, best_s, epsilon = 1e-3);
        // 1e-8: the search stops 1e-7 short of a maximum at the bound (snow's TE rises to 0.4)
        assert!(
            sp.tractive_efficiency >= best_te - 1e-8,
            "{name}: {sp:?}, grid {best_s} {best_te}"
        );
        let q = ClosedForm.at_load(&wheel, &soil, load, sp.slip).unwrap();
        approx::assert_relative_eq!(sp.torque, q.torque, max_relative = 1e-12);
        approx::assert_relative_eq!(sp.drawbar_pull, q.drawbar_pull, max_relative = 1e-12);
    }
}

/// The required-DTR optimum is the least slip meeting the requirement: met at s*, not
/// 1e-6 below it.
#[test]
fn the_required_traction_ratio_optimum_is_the_least_slip_meeting_it() {
    let wheel = Wheel::default();
    let soil = SoilLibrary::builtin().get("lete-sand").unwrap();
    let need = 0.2;
    let objective = Objective::RequiredTractionRatio {
        dynamic_traction_ratio: need,
        max_slip: 0.6,
    };
    let sp = optimum(&wheel, &soil, nominal_load(), objective).unwrap();
    assert!(sp.dynamic_traction_ratio >= need);
    let below = ClosedForm
        .at_load(&wheel, &soil, nominal_load(), sp.slip - 1e-6)
        .unwrap();
    assert!(below.dynamic_traction_ratio < need, "{sp:?}");
    let bad = Objective::MaxTractiveEfficiency { max_slip: 2.0 };
    assert!(matches!(
        optimum(&wheel, &soil, nominal_load(), bad),
        Err(OnlineError::InvalidParameter { .. })
    ));
}

/// From lete-sand's optimum to dry-sand's (s* 0.100 → 0.149 in the scenarios): adopted
/// once the estimate is confident, the held slip moving at most 0.05/s and reaching the
/// target; a change inside the hysteresis band is not adopted; an unconfident or
/// re-learning estimate is not used.
#[test]
fn the_setpoint_follows_the_soil_with_rate_limit_and_hysteresis() {
    let wheel = Wheel::default();
    let load = nominal_load();
    let lib = SoilLibrary::builtin();
    let (lete, dry) = (lib.get("lete-sand").unwrap(), lib.get("dry-sand").unwrap());
    let objective = Objective::MaxTractiveEfficiency { max_slip: 0.4 };
    let cfg = AdaptiveSetpointConfig::new(wheel, load, objective);
    let start = optimum(&wheel, &lete, load, objective).unwrap();
    let mut a = AdaptiveSetpoint::new(cfg, start).unwrap();
    let fresh = TerrainEstimator::new(config(dry)).unwrap().estimate();
    // the prior's spread: the optima of its sigma soils are far apart, not confident
    assert_eq!(fresh.largest_std_ratio, 1.0);
    a.update(1.0, &fresh);
    assert_eq!((a.adoptions(), a.setpoint()), (0, start));
    assert!(a.spread() > 0.05 && !a.settled(), "{}", a.spread());
    // a tight covariance: sigma soils a hair either side of the estimate
    let nudge = |f: f64| crate::terramechanics::Soil {
        friction_angle: dry.friction_angle * f,
        ..dry
    };
    let confident = crate::online::TerrainEstimate {
        largest_std_ratio: 0.1,
        relearning: false,
        sigma_soils: vec![(nudge(1.0 + 1e-4), nudge(1.0 - 1e-4))],
        ..fresh.clone()
    };
    let relearning = crate::online::TerrainEstimate {
        relearning: true,
        ..confident.clone()
    };
    a.update(1.0, &relearning);
    assert_eq!(a.adoptions(), 0);
    let target = optimum(&wheel, &dry, load, objective).unwrap();
    let dt = 0.01;
    let mut last = a.setpoint().slip;
    for _ in 0..500 {
        let s = a.update(dt, &confident).slip;
        assert!(
            (s - last).abs() <= cfg.slip_rate * dt * (1.0 + 1e-9),
            "{s} {last}"
        );
        last = s;
    }
    assert_eq!(a.adoptions(), 1);
    // the estimate's soil is dry-sand through the internal coordinates (tan, ln): equal
    // to rounding
    let same = |x: &crate::control::Setpoint, y: &crate::control::Setpoint| {
        approx::relative_eq!(x.slip, y.slip, max_relative = 1e-9)
            && approx::relative_eq!(x.torque, y.torque, max_relative = 1e-9)
            && approx::relative_eq!(x.drawbar_pull, y.drawbar_pull, max_relative = 1e-9)
    };
    assert!(same(&a.setpoint(), &target), "{:?}", a.setpoint());
    let target = a.setpoint();
    // inside the band: ignored
    let nearby = crate::online::TerrainEstimate {
        soil: crate::terramechanics::Soil {
            cohesion: dry.cohesion * 1.001,
            ..dry
        },
        ..confident
    };
    for _ in 0..100 {
        a.update(dt, &nearby);
    }
    assert_eq!((a.adoptions(), a.setpoint()), (1, target));
}
