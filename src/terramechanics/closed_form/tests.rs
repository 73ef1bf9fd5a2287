use super::*;
use crate::terramechanics::WheelSoilState;
use approx::assert_relative_eq;

/// A sand-like test soil with every coefficient inside docs/physics.md §5's sanity ranges.
pub(crate) fn test_soil() -> Soil {
    Soil {
        cohesion: 800.0,
        friction_angle: 32f64.to_radians(),
        shear_deformation_modulus: 0.012,
        sinkage_modulus: 1.2e6,
        sinkage_exponent: 1.0,
        cohesive_modulus: 1.0e4,
        frictional_modulus: 1.14e6,
        bekker_exponent: 1.0,
        max_stress_angle_coefficient: 0.4,
        max_stress_angle_slip_coefficient: 0.3,
        exit_angle_coefficient: 0.1,
        lug_slip_start: 0.1,
        lug_slip_end: 0.5,
    }
}

/// Composite Simpson on [a, b] with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn abc_equal_quadrature_of_linearised_profiles() {
    for &(t1, c3, k) in &[
        (0.5, 0.1, 0.4),
        (0.3, 0.0, 0.7),
        (1.2, 0.2, 0.3),
        (0.05, 0.05, 0.5),
    ] {
        let (t2, tm) = (c3 * t1, k * t1);
        // normalised linear profile: 0 at θ2, 1 at θm, 0 at θ1
        let prof = |t: f64| {
            if t < tm {
                (t - t2) / (tm - t2)
            } else {
                (t1 - t) / (t1 - tm)
            }
        };
        let n = 2000;
        let qa =
            simpson(|t| prof(t) * t.cos(), t2, tm, n) + simpson(|t| prof(t) * t.cos(), tm, t1, n);
        let qb =
            simpson(|t| prof(t) * t.sin(), t2, tm, n) + simpson(|t| prof(t) * t.sin(), tm, t1, n);
        let qc = simpson(prof, t2, tm, n) + simpson(prof, tm, t1, n);
        let (a, b, c) = profile_integrals(t1, t2, tm);
        assert_relative_eq!(a, qa, max_relative = 1e-11);
        assert_relative_eq!(b, qb, max_relative = 1e-11);
        assert_relative_eq!(c, qc, max_relative = 1e-11);
        // and the printed Eqs. 31–32 (direct divided differences)
        let pa = (tm.cos() - t2.cos()) / (tm - t2) + (tm.cos() - t1.cos()) / (t1 - tm);
        let pb = (tm.sin() - t2.sin()) / (tm - t2) + (tm.sin() - t1.sin()) / (t1 - tm);
        assert_relative_eq!(a, pa, max_relative = 1e-11);
        assert_relative_eq!(b, pb, max_relative = 1e-11);
    }
}

#[test]
fn degenerate_angles_give_the_limits_not_nan() {
    // θm = θ2 and θm = θ1: the divided differences become −sin θm / cos θm.
    let (a, b, _) = profile_integrals(0.6, 0.3, 0.3);
    let direct_a = (0.3f64.cos() - 0.6f64.cos()) / 0.3 - 0.3f64.sin();
    assert_relative_eq!(a, direct_a, max_relative = 1e-14);
    assert!(b.is_finite());
    let (a, b, _) = profile_integrals(0.6, 0.1, 0.6);
    assert_relative_eq!(
        a,
        (0.6f64.cos() - 0.1f64.cos()) / 0.5 + 0.6f64.sin(),
        max_relative = 1e-14
    );
    assert!(b.is_finite());
    // soil whose c1 + c2·s exceeds 1 at high slip: θm clamps to θ1, σm = 0, finite
    let mut soil = test_soil();
    soil.max_stress_angle_coefficient = 0.5;
    soil.max_stress_angle_slip_coefficient = 0.6;
    let st = ClosedForm
        .at_entry_angle(&Wheel::default(), &soil, 0.5, 1.0)
        .unwrap();
    assert_eq!(st.max_stress_angle, st.entry_angle);
    assert_eq!(st.max_normal_stress, 0.0);
    // coefficient below c3 at strong braking: θm clamps to θ2
    soil.max_stress_angle_coefficient = 0.15;
    let st = ClosedForm
        .at_entry_angle(&Wheel::default(), &soil, 0.5, -1.0)
        .unwrap();
    assert_relative_eq!(st.max_stress_angle, st.exit_angle, max_relative = 1e-15);
}

#[test]
fn small_and_large_angle_forms_agree_at_the_switch() {
    // a lugged wheel whose θ1' crosses SMALL_ANGLE: θ1* = acos(Rj cos(0.2)/r)
    let wheel = Wheel {
        lug_height: 0.0005,
        ..Wheel::default()
    };
    let soil = test_soil();
    for &s in &[-0.5, 0.0, 0.05] {
        let rj = lug_shearing_radius(&wheel, &soil, s);
        let t = (rj * SMALL_ANGLE.cos() / wheel.radius).acos();
        let below = evaluate(&wheel, &soil, t * (1.0 - 1e-13), s);
        let above = evaluate(&wheel, &soil, t * (1.0 + 1e-13), s);
        for (x, y) in [
            (below.load, above.load),
            (below.torque, above.torque),
            (below.drawbar_pull, above.drawbar_pull),
        ] {
            assert_relative_eq!(x, y, max_relative = 1e-11, epsilon = 1e-12);
        }
    }
}

#[test]
fn printed_forms_of_eqs_21_to_23_agree() {
    let wheel = Wheel::default();
    let soil = test_soil();
    let (r, b, rs) = (wheel.radius, wheel.width, wheel.shearing_radius());
    let tan_phi = soil.friction_angle.tan();
    for &t1 in &[0.1, 0.3, 0.55, 0.9] {
        for &s in &[0.0, 0.05, 0.2, 0.45, 0.8, 1.0] {
            let q = ClosedForm.at_entry_angle(&wheel, &soil, t1, s).unwrap();
            let (a, bb, c) = profile_integrals(t1, q.exit_angle, q.max_stress_angle);
            let sm = q.max_normal_stress;
            // D recovered from τm = (c + σm tan φ) D
            let d = q.max_shear_stress / (soil.cohesion + sm * tan_phi);
            let w_printed = r * b * a * sm + bb * q.torque / (rs * c);
            let t_printed = rs * rs * c * d * (b * soil.cohesion + q.load * tan_phi / (r * a))
                / (1.0 + rs * bb * d * tan_phi / (r * a));
            let dp_printed = (a * a + bb * bb) / (rs * a * c) * q.torque - bb / a * q.load;
            assert_relative_eq!(q.load, w_printed, max_relative = 1e-12);
            assert_relative_eq!(q.torque, t_printed, max_relative = 1e-12);
            assert_relative_eq!(
                q.drawbar_pull,
                dp_printed,
                max_relative = 1e-12,
                epsilon = 1e-12 * q.load
            );
        }
    }
}

/// `st` (a load-driven result) against a fresh angle-driven evaluation `back` at its
/// θ1: every field within 1e-12 of its scale (load for forces, load·r for torque, the
/// field itself for sinkage and stresses, 1 for the ratios). The solver may take its
/// last step by extrapolation (solve.rs), whose remainder bound is ~1e-16 of the
/// scale; what remains is the evaluations' own rounding (≤ 1.5e-13 measured).
pub(crate) fn assert_state_near(st: &WheelSoilState, back: &WheelSoilState, r: f64) {
    let load = back.load.abs();
    let fields = [
        ("load", st.load, back.load, load),
        ("torque", st.torque, back.torque, load * r),
        ("drawbar_pull", st.drawbar_pull, back.drawbar_pull, load),
        ("sinkage", st.sinkage, back.sinkage, back.sinkage.abs()),
        (
            "max_normal_stress",
            st.max_normal_stress,
            back.max_normal_stress,
            back.max_normal_stress.abs(),
        ),
        (
            "max_shear_stress",
            st.max_shear_stress,
            back.max_shear_stress,
            back.max_shear_stress.abs(),
        ),
        (
            "tractive_efficiency",
            st.tractive_efficiency,
            back.tractive_efficiency,
            1.0,
        ),
        (
            "dynamic_traction_ratio",
            st.dynamic_traction_ratio,
            back.dynamic_traction_ratio,
            1.0,
        ),
        (
            "tractive_coefficient",
            st.tractive_coefficient,
            back.tractive_coefficient,
            1.0,
        ),
    ];
    for (name, a, b, scale) in fields {
        assert!(
            (a - b).abs() <= 1e-12 * scale,
            "{name}: {a:e} vs fresh {b:e}"
        );
    }
    assert_eq!(
        (
            st.entry_angle,
            st.exit_angle,
            st.max_stress_angle,
            st.slip,
            st.slip_phase
        ),
        (
            back.entry_angle,
            back.exit_angle,
            back.max_stress_angle,
            back.slip,
            back.slip_phase
        )
    );
}

#[test]
fn extrapolated_last_step_agrees_with_a_fresh_evaluation() {
    // warm-started solves along drifting inputs on every library soil, both models:
    // the state equals the model evaluated at the returned θ1 to rounding, and the
    // load matches to the solver tolerance; some results must differ bitwise from the
    // fresh evaluation, or this test would not see the extrapolation at all
    let wheel = Wheel::default();
    let lib = crate::terramechanics::SoilLibrary::builtin();
    let models: [&dyn WheelSoilModel; 2] = [&ClosedForm, &crate::terramechanics::Integral];
    for (m, model) in models.into_iter().enumerate() {
        let (mut extrapolated, mut total) = (0, 0);
        for name in lib.names() {
            let soil = lib.get(name).unwrap();
            for &s0 in &[-0.3, 0.05, 0.2, 0.5, 0.8] {
                let mut guess = None;
                for k in 0..[200, 40][m] {
                    let t = k as f64 * 0.01 * [1.0, 5.0][m];
                    let (load, s) = (60.0 + 20.0 * t.sin(), s0 + 0.01 * t.cos());
                    let st = match m {
                        0 => ClosedForm.at_load_from(&wheel, &soil, load, s, guess),
                        _ => model.at_load(&wheel, &soil, load, s),
                    };
                    let Ok(st) = st else { continue };
                    guess = Some(st.entry_angle);
                    let back = model
                        .at_entry_angle(&wheel, &soil, st.entry_angle, s)
                        .unwrap();
                    assert!((back.load - load).abs() <= 1e-10, "{name} s {s} step {k}");
                    assert_state_near(&st, &back, wheel.radius);
                    total += 1;
                    extrapolated += (st != back) as usize;
                }
            }
        }
        assert!(total > 1000 / (1 + 4 * m), "model {m}: {total} solves");
        assert!(extrapolated > 0, "model {m}: no result was extrapolated");
    }
}

#[test]
fn load_driven_matches_load_to_1e_9_newton() {
    let wheel = Wheel::default();
    let soil = test_soil();
    for &load in &[0.5, 5.0, 35.0, 80.0, 150.0, 1000.0] {
        for &s in &[-1.0, -0.3, 0.0, 0.1, 0.2, 0.35, 0.6, 1.0] {
            let st = ClosedForm.at_load(&wheel, &soil, load, s).unwrap();
            let back = ClosedForm
                .at_entry_angle(&wheel, &soil, st.entry_angle, s)
                .unwrap();
            assert!(
                (back.load - load).abs() <= 1e-9,
                "load {load} s {s}: {}",
                back.load
            );
            assert!((st.load - load).abs() <= 1e-9);
            assert_state_near(&st, &back, wheel.radius);
        }
    }
}

#[test]
fn load_beyond_bearing_capacity_is_immobilised() {
    let wheel = Wheel::default();
    let soil = test_soil();
    let max = ClosedForm
        .at_entry_angle(&wheel, &soil, MAX_ENTRY_ANGLE, 0.3)
        .unwrap()
        .load;
    match ClosedForm.at_load(&wheel, &soil, 1.01 * max, 0.3) {
        Err(TerraError::Immobilised { load, max_load }) => {
            assert_eq!(load, 1.01 * max);
            assert_relative_eq!(max_load, max, max_relative = 1e-12);
        }
        other => panic!("expected Immobilised, got {other:?}"),
    }
    assert!(ClosedForm.at_load(&wheel, &soil, 0.99 * max, 0.3).is_ok());
}

#[test]
fn bad_inputs_are_invalid_parameter() {
    let wheel = Wheel::default();
    let soil = test_soil();
    let bad = |r: Result<WheelSoilState, TerraError>, f: &str| match r {
        Err(TerraError::InvalidParameter { field, .. }) => assert_eq!(field, f),
        other => panic!("expected InvalidParameter({f}), got {other:?}"),
    };
    bad(ClosedForm.at_load(&wheel, &soil, -1.0, 0.2), "load");
    bad(ClosedForm.at_load(&wheel, &soil, f64::NAN, 0.2), "load");
    bad(
        ClosedForm.at_load(&wheel, &soil, f64::INFINITY, 0.2),
        "load",
    );
    bad(ClosedForm.at_load(&wheel, &soil, 50.0, 1.5), "slip");
    bad(ClosedForm.at_load(&wheel, &soil, 50.0, -1.01), "slip");
    bad(ClosedForm.at_load(&wheel, &soil, 50.0, f64::NAN), "slip");
    bad(
        ClosedForm.at_entry_angle(&wheel, &soil, 0.0, 0.2),
        "entry_angle",
    );
    bad(
        ClosedForm.at_entry_angle(&wheel, &soil, 1.6, 0.2),
        "entry_angle",
    );
    let mut w = wheel;
    w.radius = f64::NAN;
    bad(ClosedForm.at_load(&w, &soil, 50.0, 0.2), "radius");
    let mut s2 = soil;
    s2.shear_deformation_modulus = -0.01;
    bad(
        ClosedForm.at_load(&wheel, &s2, 50.0, 0.2),
        "shear_deformation_modulus",
    );
    // zero load: no contact, every quantity zero, not NaN
    let st = ClosedForm.at_load(&wheel, &soil, 0.0, 0.2).unwrap();
    assert_eq!(
        (st.entry_angle, st.torque, st.tractive_efficiency),
        (0.0, 0.0, 0.0)
    );
}

#[test]
fn tractive_efficiency_is_zero_without_driving_torque() {
    // braking: τm < 0 ⇒ T < 0 ⇒ TE, PE reported as 0 (no power input)
    let st = ClosedForm
        .at_load(&Wheel::default(), &test_soil(), 80.0, -0.5)
        .unwrap();
    assert!(st.torque < 0.0);
    assert_eq!(st.tractive_efficiency, 0.0);
    assert_eq!(st.pull_efficiency, 0.0);
    assert!(st.drawbar_pull < 0.0);
}

#[test]
fn sensitivities_match_central_differences() {
    let wheel = Wheel::default();
    let soil = test_soil();
    // slips away from the kinks at sj1 = 0.1 and sj2 = 0.5
    for &(load, s) in &[
        (35.0, 0.05),
        (80.0, 0.2),
        (150.0, 0.3),
        (80.0, 0.7),
        (60.0, -0.4),
    ] {
        let (st, d_load, d_slip) = ClosedForm
            .load_driven_with_sensitivities(&wheel, &soil, load, s)
            .unwrap();
        assert_eq!(st, ClosedForm.at_load(&wheel, &soil, load, s).unwrap());
        let f = |w: f64, s: f64| ClosedForm.at_load(&wheel, &soil, w, s).unwrap();
        let (hw, hs) = (1e-4 * load, 1e-6);
        let fd_w = |g: fn(&WheelSoilState) -> f64| {
            (g(&f(load + hw, s)) - g(&f(load - hw, s))) / (2.0 * hw)
        };
        let fd_s = |g: fn(&WheelSoilState) -> f64| {
            (g(&f(load, s + hs)) - g(&f(load, s - hs))) / (2.0 * hs)
        };
        type Getter = fn(&WheelSoilState) -> f64;
        let checks: [(Getter, f64, f64); 5] = [
            (|q| q.entry_angle, d_load.entry_angle, d_slip.entry_angle),
            (|q| q.torque, d_load.torque, d_slip.torque),
            (|q| q.drawbar_pull, d_load.drawbar_pull, d_slip.drawbar_pull),
            (|q| q.sinkage, d_load.sinkage, d_slip.sinkage),
            (
                |q| q.tractive_efficiency,
                d_load.tractive_efficiency,
                d_slip.tractive_efficiency,
            ),
        ];
        for (g, dw, ds) in checks {
            // central differences: truncation O(h²) + rounding O(ε/h) ⇒ ~1e-6 relative
            assert_relative_eq!(dw, fd_w(g), max_relative = 1e-5, epsilon = 1e-7);
            assert_relative_eq!(ds, fd_s(g), max_relative = 1e-5, epsilon = 1e-6);
        }
        assert_relative_eq!(d_load.load, 1.0, max_relative = 1e-12);
        assert!(d_slip.load.abs() < 1e-9);
    }
}
