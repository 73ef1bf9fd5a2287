//! Sensor faults drawn by proptest: whatever the faults, every estimator output is finite
//! and inside its stated bounds.

use super::identification::{detuned, nominal_load};
use super::slip::Motion;
use crate::online::adaptive::Objective;
use crate::online::observer::{ObserverConfig, WheelObserver};
use crate::online::sensors::{SensorSuite, SensorSuiteSpec};
use crate::online::{Fault, FaultInjector, FaultKind, Signal};
use crate::terramechanics::{ClosedForm, SoilLibrary, Wheel, WheelSoilModel};
use proptest::prelude::*;

fn fault() -> impl Strategy<Value = Fault> {
    let signal = prop::sample::select(Signal::ALL.to_vec());
    let kind = prop_oneof![
        Just(FaultKind::Dropout),
        Just(FaultKind::Stuck),
        Just(FaultKind::NonFinite),
        prop_oneof![-1e6..1e6f64, -10.0..10.0f64]
            .prop_map(|magnitude| FaultKind::Spike { magnitude }),
    ];
    (signal, kind, 0.0..6.0f64, 0.0..3.0f64).prop_map(|(signal, kind, start, length)| Fault {
        signal,
        kind,
        start,
        end: start + length,
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Up to six faults on any channels over 8 s of driving on lete-sand: the slip stays
    /// in [−1, 1] with its interval around it, speeds below the limit, the soil inside the
    /// box and valid for the model, the adaptive setpoint valid; nothing is NaN.
    #[test]
    fn no_fault_makes_an_output_non_finite_or_unbounded(
        faults in prop::collection::vec(fault(), 0..6),
        seed in 0u64..1000,
    ) {
        let spec = SensorSuiteSpec { seed, ..SensorSuiteSpec::default() };
        let wheel = Wheel::default();
        let soil = SoilLibrary::builtin().get("lete-sand").unwrap();
        let mut motion = Motion::new();
        let mut sensors = SensorSuite::new(spec).unwrap();
        let load = nominal_load();
        let objective = Objective::MaxTractiveEfficiency { max_slip: 0.4 };
        let config = ObserverConfig::for_sensors(&spec, wheel, detuned(&soil), load, objective);
        let boxes = config.terrain.parameters.clone();
        let speed_limit = config.slip_filter.speed_limit;
        let initial = config.prior_optimum().unwrap();
        let mut observer = WheelObserver::new(config, initial).unwrap();
        let mut injector = FaultInjector::new(faults);
        let h = 1e-3;
        for k in 1..=8000 {
            let t = k as f64 * h;
            let mut truth = motion.at(t);
            let q = ClosedForm.at_load(&wheel, &soil, load, Motion::slip(t)).unwrap();
            (truth.torque, truth.drawbar_pull, truth.sinkage) = (q.torque, q.drawbar_pull, q.sinkage);
            let mut r = sensors.read(&truth);
            injector.apply(t, &mut r);
            let o = observer.step(h, &r, load).unwrap();
            let e = o.slip;
            for v in [e.slip, e.slip_std, e.slip_lower, e.slip_upper, e.speed, e.speed_std, e.wheel_speed, e.acceleration_bias] {
                prop_assert!(v.is_finite(), "{e:?}");
            }
            prop_assert!(e.slip.abs() <= 1.0 && e.slip_lower <= e.slip && e.slip <= e.slip_upper);
            prop_assert!(e.speed.abs() <= speed_limit);
            let est = &o.terrain;
            prop_assert!(est.soil.validate().is_ok(), "{:?}", est.soil);
            for (spec, &(p, v, sd, lo, hi)) in boxes.iter().zip(&est.parameters) {
                prop_assert!(v.is_finite() && sd.is_finite() && lo.is_finite() && hi.is_finite());
                prop_assert!(spec.min <= v * (1.0 + 1e-12) && v <= spec.max * (1.0 + 1e-12), "{} {v}", p.name());
            }
            prop_assert!(o.setpoint.validate().is_ok(), "{:?}", o.setpoint);
        }
    }
}
