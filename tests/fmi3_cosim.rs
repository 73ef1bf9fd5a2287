//! Every FMU through its FMI 3.0 functions, in-process, against the same FMU through FMI
//! 2.0: the same outputs bit for bit on the same inputs, directional and adjoint
//! derivatives equal to the FMI 2 ones and to central differences, FMU states that round
//! trip and refuse the other layer's bytes, the refusals of eventModeUsed, of a wrong
//! instantiationToken and of what Co-Simulation does not allow.
#![cfg(target_os = "linux")]

use terrafmu::fmi::description::{Causality, VarType, Variable};
use terrafmu::fmi2::exports as f2;
use terrafmu::fmi2::types::fmi2Status;
use terrafmu::fmi3::exports as f3;
use terrafmu::fmi3::testing::{cstr, Recorder};
use terrafmu::fmi3::types::{fmi3Instance, fmi3Status::*};
use terrafmu::fmus::REGISTRY;

fn resources() -> String {
    format!("{}/resources/", env!("CARGO_MANIFEST_DIR"))
}

struct Pair {
    c2: *mut std::ffi::c_void,
    c3: fmi3Instance,
    _rec2: Box<terrafmu::fmi2::testing::Recorder>,
    rec3: Box<Recorder>,
}

impl Drop for Pair {
    fn drop(&mut self) {
        unsafe {
            f2::fmi2FreeInstance(self.c2);
            f3::fmi3FreeInstance(self.c3);
        }
    }
}

fn pair(guid: &str) -> Pair {
    let rec2 = Box::new(terrafmu::fmi2::testing::Recorder::default());
    let rec3 = Box::new(Recorder::default());
    let uri = format!("file://{}/resources", env!("CARGO_MANIFEST_DIR"));
    let c2 = terrafmu::fmi2::testing::instantiate(REGISTRY, "two", guid, Some(&uri), &rec2, false);
    let c3 = terrafmu::fmi3::testing::instantiate(
        REGISTRY,
        "three",
        guid,
        Some(&resources()),
        &rec3,
        false,
    );
    assert!(!c2.is_null() && !c3.is_null(), "{:?}", rec3.messages());
    Pair {
        c2,
        c3,
        _rec2: rec2,
        rec3,
    }
}

/// Every readable variable of `vars` through both layers, as bit patterns.
unsafe fn read_both(p: &Pair, vars: &[&Variable]) -> (Vec<u64>, Vec<u64>) {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for v in vars {
        let r = v.value_reference;
        match v.var_type {
            VarType::Real => {
                let (mut x, mut y) = (0.0, 0.0);
                assert!(f2::fmi2GetReal(p.c2, &r, 1, &mut x) <= fmi2Status::fmi2Warning);
                assert!(f3::fmi3GetFloat64(p.c3, &r, 1, &mut y, 1) <= fmi3Warning);
                a.push(x.to_bits());
                b.push(y.to_bits());
            }
            VarType::Integer | VarType::Enumeration => {
                let mut x = 0;
                assert!(f2::fmi2GetInteger(p.c2, &r, 1, &mut x) <= fmi2Status::fmi2Warning);
                a.push(x as u64);
                if v.var_type == VarType::Integer {
                    let mut y = 0;
                    assert!(f3::fmi3GetInt32(p.c3, &r, 1, &mut y, 1) <= fmi3Warning);
                    b.push(y as u64);
                } else {
                    let mut y = 0i64;
                    assert!(f3::fmi3GetInt64(p.c3, &r, 1, &mut y, 1) <= fmi3Warning);
                    b.push(y as u64);
                }
            }
            VarType::Boolean => {
                let (mut x, mut y) = (0, 0u8);
                assert!(f2::fmi2GetBoolean(p.c2, &r, 1, &mut x) <= fmi2Status::fmi2Warning);
                assert!(f3::fmi3GetBoolean(p.c3, &r, 1, &mut y, 1) <= fmi3Warning);
                a.push(x as u64);
                b.push(y as u64);
            }
            VarType::String => {
                let (mut x, mut y) = (std::ptr::null(), std::ptr::null());
                assert!(f2::fmi2GetString(p.c2, &r, 1, &mut x) <= fmi2Status::fmi2Warning);
                assert!(f3::fmi3GetString(p.c3, &r, 1, &mut y, 1) <= fmi3Warning);
                let s = |p| std::ffi::CStr::from_ptr(p).to_bytes().len() as u64;
                assert_eq!(
                    std::ffi::CStr::from_ptr(x),
                    std::ffi::CStr::from_ptr(y),
                    "{}",
                    v.name
                );
                a.push(s(x));
                b.push(s(y));
            }
        }
    }
    (a, b)
}

/// The Real inputs driven over the run: start value times a factor that changes per step,
/// so the FMUs see varying inputs.
fn input_value(v: &Variable, step: usize) -> Option<f64> {
    let start = match v.start {
        terrafmu::fmi::description::Start::Real(x) => x,
        _ => return None,
    };
    Some(start * (1.0 + 0.01 * (step % 7) as f64))
}

#[test]
fn every_fmu_gives_the_same_outputs_through_fmi3_as_through_fmi2() {
    for e in REGISTRY {
        let d = e.description;
        let p = pair(d.guid);
        let vars: Vec<&Variable> = d.variables.iter().collect();
        let inputs: Vec<&Variable> = d
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input && v.var_type == VarType::Real)
            .collect();
        unsafe {
            assert_eq!(
                f2::fmi2SetupExperiment(p.c2, 0, 0.0, 0.0, 0, 0.0),
                fmi2Status::fmi2OK
            );
            assert_eq!(f2::fmi2EnterInitializationMode(p.c2), fmi2Status::fmi2OK);
            assert_eq!(
                f3::fmi3EnterInitializationMode(p.c3, 0, 0.0, 0.0, 0, 0.0),
                fmi3OK
            );
            let (a, b) = read_both(&p, &vars);
            assert_eq!(a, b, "{}: initialization mode", d.model_identifier);
            assert_eq!(f2::fmi2ExitInitializationMode(p.c2), fmi2Status::fmi2OK);
            assert_eq!(f3::fmi3ExitInitializationMode(p.c3), fmi3OK);
            let h = 1e-3;
            for step in 0..40 {
                for v in &inputs {
                    let Some(x) = input_value(v, step) else {
                        continue;
                    };
                    let r = v.value_reference;
                    let s2 = f2::fmi2SetReal(p.c2, &r, 1, &x);
                    let s3 = f3::fmi3SetFloat64(p.c3, &r, 1, &x, 1);
                    assert_eq!(
                        s2 as i32, s3 as i32,
                        "{} set {}",
                        d.model_identifier, v.name
                    );
                }
                let t = step as f64 * h;
                let s2 = f2::fmi2DoStep(p.c2, t, h, 1);
                let (mut event, mut term, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
                let s3 =
                    f3::fmi3DoStep(p.c3, t, h, 1, &mut event, &mut term, &mut early, &mut last);
                assert_eq!(s2 as i32, s3 as i32, "{} step {step}", d.model_identifier);
                assert_eq!((event, term, early), (0, 0, 0));
                assert!(s3 == fmi3OK || s3 == fmi3Warning, "{:?}", p.rec3.messages());
                assert_eq!(last, t + h);
                let (a, b) = read_both(&p, &vars);
                assert_eq!(a, b, "{} after step {step}", d.model_identifier);
            }
            assert_eq!(f3::fmi3Terminate(p.c3), fmi3OK);
        }
    }
}

/// The Jacobian of outputs by inputs through FMI 3's directional (one unit seed per
/// input) and adjoint (one unit seed per output) products and FMI 2's directional one.
unsafe fn jacobians(p: &Pair, outs: &[u32], ins: &[u32]) -> [Vec<f64>; 3] {
    let (no, ni) = (outs.len(), ins.len());
    let mut dir = vec![0.0; no * ni];
    let mut adj = vec![0.0; no * ni];
    let mut two = vec![0.0; no * ni];
    for j in 0..ni {
        let mut seed = vec![0.0; ni];
        seed[j] = 1.0;
        let mut col = vec![f64::NAN; no];
        let s = f3::fmi3GetDirectionalDerivative(
            p.c3,
            outs.as_ptr(),
            no,
            ins.as_ptr(),
            ni,
            seed.as_ptr(),
            ni,
            col.as_mut_ptr(),
            no,
        );
        assert_eq!(s, fmi3OK, "{:?}", p.rec3.messages());
        let mut col2 = vec![f64::NAN; no];
        let s2 = f2::fmi2GetDirectionalDerivative(
            p.c2,
            outs.as_ptr(),
            no,
            ins.as_ptr(),
            ni,
            seed.as_ptr(),
            col2.as_mut_ptr(),
        );
        assert_eq!(s2, fmi2Status::fmi2OK);
        for i in 0..no {
            dir[i * ni + j] = col[i];
            two[i * ni + j] = col2[i];
        }
    }
    for i in 0..no {
        let mut seed = vec![0.0; no];
        seed[i] = 1.0;
        let mut row = vec![f64::NAN; ni];
        let s = f3::fmi3GetAdjointDerivative(
            p.c3,
            outs.as_ptr(),
            no,
            ins.as_ptr(),
            ni,
            seed.as_ptr(),
            no,
            row.as_mut_ptr(),
            ni,
        );
        assert_eq!(s, fmi3OK, "{:?}", p.rec3.messages());
        adj[i * ni..(i + 1) * ni].copy_from_slice(&row);
    }
    [dir, adj, two]
}

#[test]
fn directional_and_adjoint_derivatives_agree_with_fmi2_and_central_differences() {
    for e in REGISTRY
        .iter()
        .filter(|e| e.description.provides_directional_derivative)
    {
        let d = e.description;
        assert!(
            e.step_derivatives,
            "{}: the check below differences a step",
            d.model_identifier
        );
        let p = pair(d.guid);
        let real = |c: Causality| -> Vec<&Variable> {
            d.variables
                .iter()
                .filter(|v| v.causality == c && v.var_type == VarType::Real)
                .collect()
        };
        let (ins, outs) = (real(Causality::Input), real(Causality::Output));
        let in_vr: Vec<u32> = ins.iter().map(|v| v.value_reference).collect();
        let out_vr: Vec<u32> = outs.iter().map(|v| v.value_reference).collect();
        let u: Vec<f64> = ins.iter().map(|v| input_value(v, 3).unwrap()).collect();
        unsafe {
            f2::fmi2SetupExperiment(p.c2, 0, 0.0, 0.0, 0, 0.0);
            f2::fmi2EnterInitializationMode(p.c2);
            f2::fmi2ExitInitializationMode(p.c2);
            f3::fmi3EnterInitializationMode(p.c3, 0, 0.0, 0.0, 0, 0.0);
            assert_eq!(f3::fmi3ExitInitializationMode(p.c3), fmi3OK);
            let mut before = std::ptr::null_mut();
            assert_eq!(f3::fmi3GetFMUState(p.c3, &mut before), fmi3OK);
            // y(u) after one step from the saved state, through FMI 3.
            let step_at = |u: &[f64]| -> Vec<f64> {
                assert_eq!(f3::fmi3SetFMUState(p.c3, before), fmi3OK);
                f3::fmi3SetFloat64(p.c3, in_vr.as_ptr(), in_vr.len(), u.as_ptr(), u.len());
                f2::fmi2SetReal(p.c2, in_vr.as_ptr(), in_vr.len(), u.as_ptr());
                let (mut a, mut b, mut c, mut last) = (0, 0, 0, 0.0);
                let s = f3::fmi3DoStep(p.c3, 0.0, 1e-3, 1, &mut a, &mut b, &mut c, &mut last);
                assert_eq!(s, fmi3OK, "{:?}", p.rec3.messages());
                let mut y = vec![0.0; out_vr.len()];
                f3::fmi3GetFloat64(p.c3, out_vr.as_ptr(), y.len(), y.as_mut_ptr(), y.len());
                y
            };
            step_at(&u);
            assert_eq!(f2::fmi2DoStep(p.c2, 0.0, 1e-3, 1), fmi2Status::fmi2OK);
            let [dir, adj, two] = jacobians(&p, &out_vr, &in_vr);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&dir),
                bits(&adj),
                "{}: directional vs adjoint",
                d.model_identifier
            );
            assert_eq!(
                bits(&dir),
                bits(&two),
                "{}: FMI 3 vs FMI 2",
                d.model_identifier
            );
            for (j, v) in ins.iter().enumerate() {
                let h = 1e-6 * u[j].abs().max(1.0);
                let mut up = u.clone();
                up[j] += h;
                let mut dn = u.clone();
                dn[j] -= h;
                let (yp, yn) = (step_at(&up), step_at(&dn));
                for (i, w) in outs.iter().enumerate() {
                    let cd = (yp[i] - yn[i]) / (2.0 * h);
                    let exact = dir[i * in_vr.len() + j];
                    let scale = cd.abs().max(exact.abs()).max(1e-3);
                    assert!(
                        (cd - exact).abs() <= 1e-4 * scale,
                        "{}: d{}/d{}: exact {exact} vs central difference {cd}",
                        d.model_identifier,
                        w.name,
                        v.name
                    );
                }
            }
            assert_eq!(f3::fmi3FreeFMUState(p.c3, &mut before), fmi3OK);
        }
    }
}

#[test]
fn fmu_states_round_trip_and_refuse_fmi2_bytes() {
    for e in REGISTRY.iter() {
        let d = e.description;
        let p = pair(d.guid);
        unsafe {
            f3::fmi3EnterInitializationMode(p.c3, 0, 0.0, 0.0, 0, 0.0);
            f3::fmi3ExitInitializationMode(p.c3);
            let mut s = std::ptr::null_mut();
            assert_eq!(f3::fmi3GetFMUState(p.c3, &mut s), fmi3OK);
            let mut n = 0;
            assert_eq!(f3::fmi3SerializedFMUStateSize(p.c3, s, &mut n), fmi3OK);
            let mut bytes = vec![0u8; n];
            assert_eq!(
                f3::fmi3SerializeFMUState(p.c3, s, bytes.as_mut_ptr(), n),
                fmi3OK
            );
            let mut back = std::ptr::null_mut();
            assert_eq!(
                f3::fmi3DeserializeFMUState(p.c3, bytes.as_ptr(), n, &mut back),
                fmi3OK
            );
            assert_eq!(f3::fmi3SetFMUState(p.c3, back), fmi3OK);
            // FMI 2 bytes of the same model carry the other layer's machine states.
            f2::fmi2SetupExperiment(p.c2, 0, 0.0, 0.0, 0, 0.0);
            f2::fmi2EnterInitializationMode(p.c2);
            f2::fmi2ExitInitializationMode(p.c2);
            let mut s2 = std::ptr::null_mut();
            f2::fmi2GetFMUstate(p.c2, &mut s2);
            let mut n2 = 0;
            f2::fmi2SerializedFMUstateSize(p.c2, s2, &mut n2);
            let mut b2 = vec![0i8; n2];
            f2::fmi2SerializeFMUstate(p.c2, s2, b2.as_mut_ptr(), n2);
            let mut other = std::ptr::null_mut();
            let st = f3::fmi3DeserializeFMUState(p.c3, b2.as_ptr() as *const u8, n2, &mut other);
            assert_eq!(st, fmi3Error, "{}", d.model_identifier);
            assert!(p.rec3.has(&["fmi3DeserializeFMUState"]));
        }
    }
}

#[test]
fn what_co_simulation_without_events_does_not_allow_is_refused_with_a_message() {
    let d = REGISTRY[0].description;
    let rec = Recorder::default();
    let (name, token, res) = (cstr("x"), cstr(d.guid), cstr(&resources()));
    let inst = |event_mode: u8, token: &std::ffi::CStr| unsafe {
        f3::instantiate_co_simulation(
            REGISTRY,
            f3::CoSimulationArgs {
                instance_name: name.as_ptr(),
                instantiation_token: token.as_ptr(),
                resource_path: res.as_ptr(),
                visible: 0,
                logging_on: 0,
                event_mode_used: event_mode,
                early_return_allowed: 1,
                required_intermediate_variables: std::ptr::null(),
                n_required_intermediate_variables: 0,
                instance_environment: &rec as *const Recorder as *mut _,
                log_message: Some(terrafmu::fmi3::testing::record),
                intermediate_update: None,
            },
        )
    };
    assert!(inst(1, &token).is_null());
    assert!(rec.has(&["eventModeUsed", "hasEventMode"]));
    assert!(inst(0, &cstr("{not-a-token}")).is_null());
    assert!(rec.has(&["unknown instantiationToken"]));
    let c = inst(0, &token);
    assert!(!c.is_null());
    unsafe {
        assert_eq!(f3::fmi3EnterStepMode(c), fmi3Error);
        assert!(rec.has(&["fmi3EnterStepMode", "illegal call sequence"]));
        assert_eq!(f3::fmi3Reset(c), fmi3OK);
        let mut x = 0.0f32;
        let vr = 0u32;
        f3::fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0);
        assert_eq!(f3::fmi3GetFloat32(c, &vr, 0, &mut x, 0), fmi3OK);
        assert_eq!(f3::fmi3GetFloat32(c, &vr, 1, &mut x, 1), fmi3Error);
        assert!(rec.has(&["fmi3GetFloat32", "no Float32 variables"]));
        assert_eq!(f3::fmi3Reset(c), fmi3OK);
        assert_eq!(f3::fmi3SetTime(c, 1.0), fmi3Error);
        assert!(rec.has(&["fmi3SetTime", "Co-Simulation only"]));
        assert_eq!(f3::fmi3Reset(c), fmi3OK);
        assert_eq!(f3::fmi3EnterConfigurationMode(c), fmi3Error);
        f3::fmi3FreeInstance(c);
    }
    let me = unsafe {
        f3::fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            res.as_ptr(),
            0,
            0,
            &rec as *const Recorder as *mut _,
            Some(terrafmu::fmi3::testing::record),
        )
    };
    assert!(me.is_null());
    assert!(rec.has(&["fmi3InstantiateModelExchange", "Co-Simulation only"]));
    assert!(rec
        .messages()
        .iter()
        .all(|r| r.status == fmi3Error || r.status == fmi3OK));
}
