use super::*;

fn soil() -> Soil {
    Soil {
        cohesion: 800.0,
        friction_angle: 32f64.to_radians(),
        shear_deformation_modulus: 0.012,
        sinkage_modulus: 1.5e6,
        sinkage_exponent: 1.0,
        cohesive_modulus: 0.0,
        frictional_modulus: 1.5e6,
        bekker_exponent: 1.0,
        max_stress_angle_coefficient: 0.4,
        max_stress_angle_slip_coefficient: 0.3,
        exit_angle_coefficient: 0.05,
        lug_slip_start: 0.05,
        lug_slip_end: 0.5,
    }
}

#[test]
fn problem_file_builds_subsets_constraints_and_units() {
    let text = r#"
        objectives = ["drawbar_pull", "tractive_efficiency"]
        [variables]
        radius_m = [0.10, 0.16]
        entry_angle_deg = [30.0, 35.0]
        slip = 0.1
        [[linear_constraints]]
        coefficients = { radius_m = 1.0, entry_angle_deg = -0.001 }
        upper = 0.12
        [[output_constraints]]
        quantity = "load_n"
        min = 10.0
        max = 100.0
        [settings]
        population = 40
        seed = 9
    "#;
    let (p, s) = ProblemFile::parse(text)
        .unwrap()
        .build("t", soil())
        .unwrap();
    assert_eq!(p.free, vec![Variable::Radius, Variable::EntryAngle]);
    approx::assert_relative_eq!(p.upper()[1], 35f64.to_radians(), epsilon = 1e-15);
    assert_eq!(p.n_constr(), 3);
    assert_eq!((s.population, s.seed), (40, 9));
    // Constraint in file units: r − 0.001·θ_deg ≤ 0.12 at r = 0.16, θ = 30° → 0.13 > 0.12.
    let x = [0.16, 30f64.to_radians()];
    let (mut f, mut g) = ([0.0; 2], [0.0; 3]);
    p.evaluate(&x, &mut f, &mut g).unwrap();
    approx::assert_relative_eq!(g[0], 0.16 - 0.03 - 0.12, epsilon = 1e-12);
    let st = p.state(&p.full(&x)).unwrap();
    approx::assert_relative_eq!(f[0], -st.drawbar_pull);
    approx::assert_relative_eq!(g[1], 10.0 - st.load);
    approx::assert_relative_eq!(g[2], st.load - 100.0);
    approx::assert_relative_eq!(p.full(&x)[2], 0.1);
}

#[test]
fn bad_problem_files_are_errors() {
    for text in [
        "[variables]\nradius = [0.1, 0.2]",
        "objectives = [\"speed\"]\n[variables]\nslip = [0.0, 0.1]",
        "[variables]\nslip = [0.2, 0.1]",
        "[variables]\nslip = [0.0, 1.5]",
        "[variables]\nslip = 0.1",
        "preset = \"nope\"",
        "unknown_key = 1",
        "[variables]\nslip = [0.0, 0.1]\n[settings]\nsurvival = \"tournament\"",
    ] {
        let r = ProblemFile::parse(text).and_then(|f| f.build("t", soil()));
        assert!(r.is_err(), "{text}");
    }
}

#[test]
fn survival_setting_is_read_from_the_file() {
    let base = "[variables]\nslip = [0.0, 0.1]\n[settings]\n";
    for (v, expected) in [
        ("crowding", Survival::Crowding),
        ("iterative-crowding", Survival::IterativeCrowding),
    ] {
        let f = ProblemFile::parse(&format!("{base}survival = {v:?}")).unwrap();
        assert_eq!(f.build("t", soil()).unwrap().1.survival, expected);
    }
    let f = ProblemFile::parse(base).unwrap();
    assert_eq!(
        f.build("t", soil()).unwrap().1.survival,
        Survival::IterativeCrowding
    );
}

#[test]
fn presets_match_the_paper() {
    let b = Preset::Ani2013Run2.bounds();
    assert_eq!(b[&Variable::Slip], (0.15, 0.50));
    assert_eq!(Preset::Ani2013Run1.settings().generations, 115);
    assert_eq!(Preset::Ani2013Run1.settings().population, 100);
    for p in [Preset::Ani2013Run1, Preset::Ani2013Run2] {
        assert_eq!(p.settings().pareto_fraction, Some(0.55));
    }
}

#[test]
fn pareto_fraction_is_read_from_the_file() {
    let base = "[variables]\nslip = [0.0, 0.1]\n[settings]\n";
    let f = ProblemFile::parse(base).unwrap();
    assert_eq!(f.build("t", soil()).unwrap().1.pareto_fraction, None);
    let f = ProblemFile::parse(&format!("{base}pareto_fraction = 0.7")).unwrap();
    assert_eq!(f.build("t", soil()).unwrap().1.pareto_fraction, Some(0.7));
    // a preset's 0.55, overridden by the file
    let preset = "preset = \"ani2013-run1\"\n[settings]\n";
    let f = ProblemFile::parse(preset).unwrap();
    assert_eq!(f.build("t", soil()).unwrap().1.pareto_fraction, Some(0.55));
    let f = ProblemFile::parse(&format!("{preset}pareto_fraction = 1.0")).unwrap();
    assert_eq!(f.build("t", soil()).unwrap().1.pareto_fraction, Some(1.0));
    for bad in ["0.0", "-0.1", "1.5", "nan", "inf"] {
        let f = ProblemFile::parse(&format!("{base}pareto_fraction = {bad}")).unwrap();
        let e = f.build("t", soil()).unwrap_err().to_string();
        assert!(e.contains("settings.pareto_fraction"), "{bad}: {e}");
    }
}
