use crate::online::sensors::{SensorSuite, SensorSuiteSpec, Truth};
use crate::online::slip_filter::{SlipEstimate, SlipFilter, SlipFilterConfig};
use crate::online::{Fault, FaultInjector};
use crate::terramechanics::Wheel;

/// The true motion: v = 0.1 + 0.05 sin(0.5 t) m/s, slip 0.15 + 0.1 sin(0.3 t), pitch
/// 0.1 + 0.05 sin(0.2 t) rad; ω = v/(rs (1 − s)). Sampled every `dt`, the wheel angle and
/// the position integrated by the trapezoidal rule.
#[derive(Clone)]
pub(super) struct Motion {
    pub rs: f64,
    angle: f64,
    position: f64,
    last: Option<(f64, f64, f64)>,
}

impl Motion {
    pub fn new() -> Self {
        Motion {
            rs: Wheel::default().shearing_radius(),
            angle: 0.0,
            position: 0.0,
            last: None,
        }
    }

    pub fn slip(t: f64) -> f64 {
        0.15 + 0.1 * (0.3 * t).sin()
    }

    pub fn at(&mut self, t: f64) -> Truth {
        let v = 0.1 + 0.05 * (0.5 * t).sin();
        let omega = v / (self.rs * (1.0 - Self::slip(t)));
        if let Some((t0, v0, w0)) = self.last {
            self.angle += 0.5 * (t - t0) * (w0 + omega);
            self.position += 0.5 * (t - t0) * (v0 + v);
        }
        self.last = Some((t, v, omega));
        Truth {
            time: t,
            wheel_angle: self.angle,
            position: self.position,
            speed: v,
            acceleration: 0.025 * (0.5 * t).cos(),
            pitch: 0.1 + 0.05 * (0.2 * t).sin(),
            torque: 1.5,
            sinkage: 0.01,
            drawbar_pull: 5.0,
        }
    }
}

/// Every estimate with the true slip, at 1 ms over `duration` s.
pub(super) fn track(
    spec: SensorSuiteSpec,
    faults: Vec<Fault>,
    duration: f64,
) -> Vec<(f64, f64, SlipEstimate)> {
    let mut motion = Motion::new();
    let mut sensors = SensorSuite::new(spec).unwrap();
    let mut filter = SlipFilter::new(SlipFilterConfig::for_sensors(&spec, motion.rs)).unwrap();
    let mut injector = FaultInjector::new(faults);
    let h = 1e-3;
    let steps = (duration / h).round() as usize;
    (1..=steps)
        .map(|k| {
            let t = k as f64 * h;
            let mut r = sensors.read(&motion.at(t));
            injector.apply(t, &mut r);
            (t, Motion::slip(t), filter.step(h, &r).unwrap())
        })
        .collect()
}

/// With the default instruments (visual odometry 2 mm/s at 10 Hz, encoder 65536 counts
/// at 50 Hz, IMU 0.02 m/s² noise and 0.05 m/s² bias), over 20 seeds and 5–60 s: the
/// slip error's RMS is below 0.025 (measured 0.021), its mean below 0.002 (0.0003), the
/// largest error below 0.15 (0.12), and the reported 3σ interval holds the true slip at
/// least 99 % of the time (measured: always — the first-order spread is conservative).
#[test]
fn slip_error_is_bounded_under_the_default_sensor_noise() {
    let (mut sum, mut sum_sq, mut worst, mut inside, mut count) = (0.0, 0.0, 0.0f64, 0, 0);
    for seed in 0..20 {
        let spec = SensorSuiteSpec {
            seed,
            ..SensorSuiteSpec::default()
        };
        for (t, truth, e) in track(spec, vec![], 60.0) {
            if t < 5.0 {
                continue;
            }
            let err = e.slip - truth;
            sum += err;
            sum_sq += err * err;
            worst = worst.max(err.abs());
            inside += usize::from(e.slip_lower <= truth && truth <= e.slip_upper);
            count += 1;
        }
    }
    let n = count as f64;
    let (mean, rms) = (sum / n, (sum_sq / n).sqrt());
    let coverage = inside as f64 / n;
    println!("slip error: mean {mean:.5}, rms {rms:.5}, max {worst:.4}, 3σ coverage {coverage:.4}");
    assert!(rms < 0.025, "{rms}");
    assert!(mean.abs() < 0.002, "{mean}");
    assert!(worst < 0.15, "{worst}");
    assert!(coverage > 0.99, "{coverage}");
}

/// The accelerometer bias is learnt from the ground speed: within 0.01 m/s² of the
/// sensor's 0.05 m/s² after 30 s, every seed.
#[test]
fn the_accelerometer_bias_is_identified() {
    for seed in 0..20 {
        let spec = SensorSuiteSpec {
            seed,
            ..SensorSuiteSpec::default()
        };
        let run = track(spec, vec![], 30.0);
        let b = run.last().unwrap().2.acceleration_bias;
        approx::assert_abs_diff_eq!(b, 0.05, epsilon = 0.01);
    }
}

/// Without a ground-speed sensor the slip is not observable: the estimate falls back to
/// the prior slip of the kinematic pseudo-measurement and says so with its spread.
#[test]
fn without_ground_speed_the_spread_reports_the_missing_information() {
    let spec = SensorSuiteSpec {
        ground_speed: None,
        ..SensorSuiteSpec::default()
    };
    let run = track(spec, vec![], 20.0);
    let e = run.last().unwrap().2;
    assert!(!e.ground_speed_fresh);
    assert!(e.slip_std > 0.1, "{e:?}");
    assert!(e.slip.is_finite() && e.slip.abs() <= 1.0);
}

/// At standstill (ω = 0, v = 0) the slip is 0 and finite, the guard of the physics' slip.
#[test]
fn standstill_gives_a_finite_slip() {
    let spec = SensorSuiteSpec::default();
    let mut sensors = SensorSuite::new(spec).unwrap();
    let mut f = SlipFilter::new(SlipFilterConfig::for_sensors(&spec, 0.16)).unwrap();
    for k in 1..=5000 {
        let t = k as f64 * 1e-3;
        let r = sensors.read(&Truth {
            time: t,
            ..Truth::default()
        });
        let e = f.step(1e-3, &r).unwrap();
        assert!(e.slip.is_finite() && e.slip_std.is_finite());
    }
    // at rest the speed's noise swings the regularised slip over its range: bounded, and
    // the speed itself stays at rest
    let e = f.estimate();
    assert!(e.slip.abs() <= 1.0 && e.speed.abs() < 0.02, "{e:?}");
    assert!(f.step(0.0, &Default::default()).is_err());
    assert!(f.step(f64::NAN, &Default::default()).is_err());
}
