//! The online stage in the direct engine's closed loop: the controller driven from sensors
//! through the observer, the three setpoint modes, and their refusals. Truth here is the
//! run itself (the simulated slip, soil and optimum), not the estimator's own output.

use terrafmu::sim::online::{OnlineSpec, SetpointMode, OPTIMUM_TOLERANCE};
use terrafmu::sim::{Run, Scenario, System};

fn scenario(name: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"));
    Scenario::from_file(&path).unwrap()
}

fn online(mut sc: Scenario, mode: SetpointMode, seed: u64) -> Scenario {
    let spec = sc.online.get_or_insert_with(OnlineSpec::default);
    spec.setpoint = mode;
    spec.sensors.seed = seed;
    sc
}

fn run(sc: &Scenario) -> Run {
    System::new(sc, true).unwrap().run(|_| {}).unwrap()
}

/// The slip the controller regulates comes from the sensors: its estimate follows the
/// simulated slip (RMS below 0.02 after settling), every online figure is finite, and the
/// run still holds the setpoint it is given.
#[test]
fn the_fused_slip_drives_the_loop_and_tracks_the_true_slip() {
    let sc = online(scenario("soil_change"), SetpointMode::Fixed, 3);
    let r = run(&sc);
    let o = r.summary.online.as_ref().unwrap();
    assert!(o.slip_estimate_rms < 0.02, "{o:?}");
    assert!(!r.summary.stalled && r.summary.immobilised_at.is_none());
    assert!(r.summary.mean_slip_error < 0.02, "{:?}", r.summary);
    for s in &r.samples {
        let x = s.online.unwrap();
        for v in x
            .estimated_slip
            .iter()
            .chain(&x.slip_std)
            .chain(&x.estimated_speed)
            .chain(&x.slip_setpoint)
            .chain(&x.friction_angle)
            .chain(&x.shear_deformation_modulus)
            .chain(&x.optimum_slip)
        {
            assert!(v.is_finite(), "t = {}: {x:?}", s.time);
        }
    }
    // fixed: the held optimum is the offline one throughout
    let offline = System::new(&scenario("soil_change"), true)
        .unwrap()
        .slip_setpoint();
    assert!(r
        .samples
        .iter()
        .all(|s| s.online.unwrap().optimum_slip.iter().all(|&x| x == offline)));
}

/// The oracle knows the soil under each wheel: its held optimum reaches the true soil's
/// within the tolerance after each change, at the adaptive setpoint's rate limit (0.05/s
/// over Δs* = 0.049: about 1 s), and stays there.
#[test]
fn the_oracle_follows_the_true_optimum_after_the_soil_change() {
    let r = run(&online(scenario("soil_change"), SetpointMode::Oracle, 1));
    let o = r.summary.online.as_ref().unwrap();
    let t = o.convergence_time.expect("the oracle converges");
    assert!(t > 0.5 && t < 2.0, "{t}");
    let last = r.samples.last().unwrap().online.unwrap();
    for i in 0..4 {
        assert!(
            (last.optimum_slip[i] - last.true_optimum_slip[i]).abs() <= OPTIMUM_TOLERANCE,
            "{last:?}"
        );
    }
    // lete-sand → dry-sand: the true optimum rises (s* 0.100 → 0.149, docs/control.md)
    let first = r.samples[1].online.unwrap();
    assert!(last.true_optimum_slip[0] > first.true_optimum_slip[0] + 0.03);
}

/// Adaptation moves the held optimum from the offline soil's towards the soil under the
/// wheels, never past the hysteresis of the wrong side: after the change the adaptive
/// optimum error is smaller than the fixed setpoint's in most seeds.
#[test]
fn the_adaptive_optimum_moves_towards_the_new_soil() {
    let mut better = 0;
    for seed in 1..=4 {
        let error = |mode| {
            let r = run(&online(scenario("soil_change"), mode, seed));
            let o = r.samples.last().unwrap().online.unwrap();
            (0..4)
                .map(|i| (o.optimum_slip[i] - o.true_optimum_slip[i]).abs())
                .sum::<f64>()
                / 4.0
        };
        if error(SetpointMode::Adaptive) < error(SetpointMode::Fixed) {
            better += 1;
        }
    }
    assert!(better >= 3, "adaptive better in {better} of 4 seeds");
}

/// On the marginal 15° climb the rover keeps climbing in every mode: at a few cm/s the
/// slip estimate's error is a few hundredths, which the loop must not chase into a stall.
#[test]
fn the_slope_ramp_is_climbed_from_sensors() {
    for mode in [
        SetpointMode::Fixed,
        SetpointMode::Adaptive,
        SetpointMode::Oracle,
    ] {
        let r = run(&online(scenario("slope_ramp"), mode, 2));
        assert!(
            !r.summary.stalled && r.summary.distance > 4.0,
            "{mode:?}: {:?}",
            r.summary
        );
    }
}

/// The same seed gives the same run bit for bit; another seed another one.
#[test]
fn runs_are_fixed_by_the_seed() {
    let a = run(&online(scenario("trap"), SetpointMode::Adaptive, 5));
    let b = run(&online(scenario("trap"), SetpointMode::Adaptive, 5));
    let c = run(&online(scenario("trap"), SetpointMode::Adaptive, 6));
    assert_eq!(a.samples, b.samples);
    assert_ne!(a.samples, c.samples);
}

/// What an online scenario cannot do is refused by name.
#[test]
fn online_scenarios_refuse_what_they_cannot_do() {
    // adaptive needs a rule to solve on the identified soil
    let mut sc = online(scenario("flat"), SetpointMode::Adaptive, 1);
    sc.setpoint = toml::from_str("source = \"at_slip\"\nslip = 0.1").unwrap();
    let e = System::new(&sc, true).err().unwrap().to_string();
    assert!(e.contains("needs a setpoint rule"), "{e}");
    // the FMU system has no sensor models
    let sc = online(scenario("flat"), SetpointMode::Fixed, 1);
    let e = terrafmu::sim::system_ssp::system_of(&sc, true)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("direct engine"), "{e}");
    // the table's keys are checked
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/flat.toml"),
    )
    .unwrap()
        + "\n[online]\nsetpoint = \"clairvoyant\"\n";
    let e = toml::from_str::<Scenario>(&text).err().unwrap().to_string();
    assert!(e.contains("clairvoyant"), "{e}");
}

/// `prior_soil`: the soil assumed offline gives the fixed setpoint (its optimum by the
/// scenario's rule) and the identification's starting point.
#[test]
fn the_prior_soil_sets_the_fixed_setpoint() {
    let mut sc = online(scenario("soil_change"), SetpointMode::Fixed, 1);
    sc.online.as_mut().unwrap().prior_soil =
        Some(terrafmu::sim::SoilSpec::Named("dry-sand".into()));
    sc.duration = 2.0;
    let r = run(&sc);
    let dry = terrafmu::terramechanics::SoilLibrary::builtin()
        .get("dry-sand")
        .unwrap();
    let expected = terrafmu::online::adaptive::optimum(
        &sc.wheel,
        &dry,
        sc.nominal_load(),
        terrafmu::online::Objective::MaxTractiveEfficiency { max_slip: 0.4 },
    )
    .unwrap()
    .slip;
    let held = r.samples.last().unwrap().online.unwrap().optimum_slip;
    assert!(held.iter().all(|&s| s == expected), "{held:?} {expected}");
    let first = r.samples[0].online.unwrap();
    assert!((first.friction_angle[0] - dry.friction_angle).abs() < 1e-12);
}
