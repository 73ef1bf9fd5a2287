//! The estimators' state serialized mid-run and read back continues bit for bit, and the
//! sample clock of pre-formed measurements keeps the instants a sensor suite samples at.

use super::identification::{detuned, nominal_load};
use super::slip::Motion;
use crate::online::observer::{ObserverConfig, WheelObserver};
use crate::online::sensors::{GroundSpeedSpec, SampleClock, SensorSuite, SensorSuiteSpec};
use crate::online::{Objective, Readings};
use crate::terramechanics::{ClosedForm, SoilLibrary, Wheel, WheelSoilModel};

/// Observer and sensors on the slip test's motion over lete-sand, for `steps` of 1 ms from
/// step `from`; each observation as JSON (exact: the shortest form that reads back the same
/// bits, -0 apart from 0).
fn drive(
    observer: &mut WheelObserver,
    sensors: &mut SensorSuite,
    motion: &mut Motion,
    from: usize,
    steps: usize,
) -> Vec<String> {
    let wheel = Wheel::default();
    let soil = SoilLibrary::builtin().get("lete-sand").unwrap();
    let load = nominal_load();
    (from..from + steps)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let mut truth = motion.at(t);
            let q = ClosedForm
                .at_load(&wheel, &soil, load, Motion::slip(t))
                .unwrap();
            (truth.torque, truth.drawbar_pull, truth.sinkage) =
                (q.torque, q.drawbar_pull, q.sinkage);
            let r = sensors.read(&truth);
            serde_json::to_string(observer.step(1e-3, &r, load).unwrap()).unwrap()
        })
        .collect()
}

#[test]
fn a_serialized_observer_continues_bit_for_bit() {
    let spec = SensorSuiteSpec::default();
    let wheel = Wheel::default();
    let soil = SoilLibrary::builtin().get("lete-sand").unwrap();
    let objective = Objective::MaxTractiveEfficiency { max_slip: 0.4 };
    let config =
        ObserverConfig::for_sensors(&spec, wheel, detuned(&soil), nominal_load(), objective);
    let initial = config.prior_optimum().unwrap();
    let mut observer = WheelObserver::new(config, initial).unwrap();
    // straight after construction the state holds infinities ("never seen")
    let fresh: WheelObserver =
        serde_json::from_str(&serde_json::to_string(&observer).unwrap()).unwrap();
    assert_eq!(fresh, observer);
    let mut sensors = SensorSuite::new(spec).unwrap();
    let mut motion = Motion::new();
    drive(&mut observer, &mut sensors, &mut motion, 1, 3000);
    let text = serde_json::to_string(&observer).unwrap();
    let (mut s2, mut m2) = (sensors.clone(), motion.clone());
    let first = drive(&mut observer, &mut sensors, &mut motion, 3001, 3000);
    let mut back: WheelObserver = serde_json::from_str(&text).unwrap();
    let second = drive(&mut back, &mut s2, &mut m2, 3001, 3000);
    assert_eq!(first, second);
    // the run moved the estimate: the comparison is not of a chain at rest
    assert_ne!(first.first(), first.last());
}

#[test]
fn the_sample_clock_samples_where_the_suite_does() {
    let mut spec = SensorSuiteSpec {
        sinkage: None,
        ..SensorSuiteSpec::default()
    };
    spec.imu.pitch.rate = 30.0;
    spec.ground_speed = Some(GroundSpeedSpec::FifthWheel {
        radius: 0.05,
        counts_per_revolution: 1024,
        rate: 20.0,
    });
    let mut suite = SensorSuite::new(spec).unwrap();
    let mut clock = SampleClock::new(&spec);
    let all = Readings {
        wheel_speed: Some(1.0),
        torque: Some(2.0),
        specific_force: Some(3.0),
        pitch: Some(4.0),
        ground_speed: Some(5.0),
        sinkage: Some(6.0),
        drawbar_pull: Some(7.0),
    };
    let mut motion = Motion::new();
    let mut counts = [0usize; 7];
    for k in 0..5000 {
        // steps of 0.7 ms: not a divisor of any period
        let t = k as f64 * 7e-4;
        let suite_r = suite.read(&motion.at(t));
        let ours = clock.sample(t, &all);
        let pairs = [
            (suite_r.wheel_speed, ours.wheel_speed),
            (suite_r.torque, ours.torque),
            (suite_r.specific_force, ours.specific_force),
            (suite_r.pitch, ours.pitch),
            (suite_r.ground_speed, ours.ground_speed),
            (suite_r.sinkage, ours.sinkage),
            (suite_r.drawbar_pull, ours.drawbar_pull),
        ];
        for (i, (a, b)) in pairs.into_iter().enumerate() {
            // the encoders give no rate on their first sample, the clock's value is there
            if k > 0 || !matches!(i, 0 | 4) {
                assert_eq!(a.is_some(), b.is_some(), "channel {i} at t = {t}");
            }
            counts[i] += usize::from(b.is_some());
        }
    }
    // 3.5 s: 50, 100, 100, 30, 20 Hz, no sinkage sensor, 100 Hz pull
    assert_eq!(counts, [175, 350, 350, 105, 70, 0, 350]);
}
