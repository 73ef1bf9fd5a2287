//! Sensor models of a wheeled rover: what each instrument reports of the true motion, with
//! white noise, a constant bias, quantisation and its own sample rate, seeded.
//!
//! Each channel samples at its own rate (a sample is due when the caller's time reaches
//! the next multiple of the period) and holds nothing between samples: a [`Readings`]
//! field is `Some` only on the step a new sample arrived. Encoders are modelled by their
//! counts (angle quantisation), not by a noisy speed: ω is the count difference over the
//! sample interval, as a rover's motor controller computes it.

use super::noise::NoiseSource;
use super::OnlineError;
use crate::terramechanics::range::check;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Standard gravity (m/s²), what an accelerometer's specific force contains.
pub const GRAVITY: f64 = 9.80665;

/// One sampled analogue channel, in the unit of the quantity it measures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// sample rate (Hz)
    pub rate: f64,
    /// standard deviation of the white noise per sample (channel unit)
    #[serde(default)]
    pub noise: f64,
    /// constant offset added to every sample (channel unit)
    #[serde(default)]
    pub bias: f64,
    /// quantisation step (channel unit); 0 = not quantised
    #[serde(default)]
    pub resolution: f64,
}

impl ChannelSpec {
    /// Checks, naming the field as `{path}.rate` etc.
    pub fn validate(&self, path: &str) -> Result<(), OnlineError> {
        in_range(path, "rate", self.rate, 1e-3, 1e5, "[0.001, 1e5] Hz")?;
        in_range(path, "noise", self.noise, 0.0, 1e9, "[0, 1e9]")?;
        in_range(path, "bias", self.bias, -1e9, 1e9, "[-1e9, 1e9]")?;
        in_range(path, "resolution", self.resolution, 0.0, 1e9, "[0, 1e9]")
    }

    /// Variance of one sample about truth + bias: white noise and the uniform
    /// quantisation error q²/12.
    pub fn variance(&self) -> f64 {
        self.noise * self.noise + self.resolution * self.resolution / 12.0
    }
}

/// `{path}.{field}` finite and in [lo, hi] (the physics' range check, with the field
/// named by its configuration path).
pub(crate) fn in_range(
    path: &str,
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
    range: &'static str,
) -> Result<(), OnlineError> {
    check("", value, lo, hi, range).map_err(|e| OnlineError::InvalidParameter {
        field: format!("{path}.{field}"),
        value: e.value,
        range: e.range,
    })
}

/// An incremental encoder on the driven wheel (counts through the gearbox).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderSpec {
    /// counts per wheel revolution (–)
    pub counts_per_revolution: u32,
    /// rate at which ω is formed from the counts (Hz)
    pub rate: f64,
}

/// The motor-current sensor, read as wheel torque T = kt·i.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorCurrentSpec {
    /// torque constant at the wheel, gearbox included (N·m/A)
    pub torque_constant: f64,
    /// the current channel (A)
    pub current: ChannelSpec,
}

/// The IMU: longitudinal specific force and pitch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuSpec {
    /// specific force along the chassis' longitudinal axis, a + g·sin(pitch) (m/s²)
    pub acceleration: ChannelSpec,
    /// pitch, nose up positive (rad)
    pub pitch: ChannelSpec,
}

/// A sensor of the chassis' speed over ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum GroundSpeedSpec {
    /// visual odometry: the speed (m/s) with noise, bias and quantisation
    Visual {
        rate: f64,
        #[serde(default)]
        noise: f64,
        #[serde(default)]
        bias: f64,
        #[serde(default)]
        resolution: f64,
    },
    /// an undriven, slip-free fifth wheel of radius `radius` (m) with an encoder of
    /// `counts_per_revolution`, read at `rate` (Hz)
    FifthWheel {
        radius: f64,
        counts_per_revolution: u32,
        rate: f64,
    },
}

/// Every instrument of one wheel's estimator. Absent optional sensors are not fitted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSuiteSpec {
    /// seed of every channel's noise (each channel draws its own stream of it)
    pub seed: u64,
    pub encoder: EncoderSpec,
    pub motor_current: MotorCurrentSpec,
    pub imu: ImuSpec,
    #[serde(default)]
    pub ground_speed: Option<GroundSpeedSpec>,
    /// sinkage z (m), e.g. a laser range finder to the soil beside the wheel
    #[serde(default)]
    pub sinkage: Option<ChannelSpec>,
    /// drawbar pull DP (N) from a force/torque sensor at the wheel mount
    #[serde(default)]
    pub drawbar_pull: Option<ChannelSpec>,
}

impl Default for SensorSuiteSpec {
    /// A small planetary-rover wheel's instruments: a motor encoder of 256 lines ×4
    /// through a 64:1 gearbox, the motor current at 100 Hz, a MEMS IMU (0.02 m/s² and
    /// 0.2° noise, 0.05 m/s² bias), visual odometry at 10 Hz (2 mm/s, 2 % of a 0.1 m/s drive), a sinkage range
    /// finder (1 mm) and a wheel-mount force sensor (0.2 N).
    fn default() -> Self {
        SensorSuiteSpec {
            seed: 1,
            encoder: EncoderSpec {
                counts_per_revolution: 65_536,
                rate: 50.0,
            },
            motor_current: MotorCurrentSpec {
                torque_constant: 0.1,
                current: ChannelSpec {
                    rate: 100.0,
                    noise: 0.2,
                    bias: 0.0,
                    resolution: 0.01,
                },
            },
            imu: ImuSpec {
                acceleration: ChannelSpec {
                    rate: 100.0,
                    noise: 0.02,
                    bias: 0.05,
                    resolution: 0.0,
                },
                pitch: ChannelSpec {
                    rate: 100.0,
                    noise: 0.2f64.to_radians(),
                    bias: 0.0,
                    resolution: 0.0,
                },
            },
            ground_speed: Some(GroundSpeedSpec::Visual {
                rate: 10.0,
                noise: 0.002,
                bias: 0.0,
                resolution: 0.0,
            }),
            sinkage: Some(ChannelSpec {
                rate: 10.0,
                noise: 1e-3,
                bias: 0.0,
                resolution: 0.0,
            }),
            drawbar_pull: Some(ChannelSpec {
                rate: 100.0,
                noise: 0.2,
                bias: 0.0,
                resolution: 0.0,
            }),
        }
    }
}

impl SensorSuiteSpec {
    /// Parse the TOML form (the fields of this struct), validated.
    pub fn from_toml_str(text: &str) -> Result<Self, OnlineError> {
        let spec: SensorSuiteSpec =
            toml::from_str(text).map_err(|e| OnlineError::Parse(e.to_string()))?;
        spec.validate()?;
        Ok(spec)
    }

    /// Every field in its range; the error names it by its TOML path.
    pub fn validate(&self) -> Result<(), OnlineError> {
        counts("sensors.encoder", self.encoder.counts_per_revolution)?;
        in_range(
            "sensors.encoder",
            "rate",
            self.encoder.rate,
            1e-3,
            1e5,
            "[0.001, 1e5] Hz",
        )?;
        in_range(
            "sensors.motor_current",
            "torque_constant",
            self.motor_current.torque_constant,
            1e-6,
            1e4,
            "[1e-6, 1e4] N·m/A",
        )?;
        self.motor_current
            .current
            .validate("sensors.motor_current.current")?;
        self.imu.acceleration.validate("sensors.imu.acceleration")?;
        self.imu.pitch.validate("sensors.imu.pitch")?;
        match self.ground_speed {
            Some(GroundSpeedSpec::Visual { .. }) => self
                .ground_speed_channel()
                .expect("visual")
                .validate("sensors.ground_speed")?,
            Some(GroundSpeedSpec::FifthWheel {
                radius,
                counts_per_revolution,
                rate,
            }) => {
                in_range(
                    "sensors.ground_speed",
                    "radius",
                    radius,
                    1e-3,
                    10.0,
                    "[0.001, 10] m",
                )?;
                counts("sensors.ground_speed", counts_per_revolution)?;
                in_range(
                    "sensors.ground_speed",
                    "rate",
                    rate,
                    1e-3,
                    1e5,
                    "[0.001, 1e5] Hz",
                )?;
            }
            None => {}
        }
        if let Some(c) = &self.sinkage {
            c.validate("sensors.sinkage")?;
        }
        if let Some(c) = &self.drawbar_pull {
            c.validate("sensors.drawbar_pull")?;
        }
        Ok(())
    }

    /// The visual ground-speed sensor as a channel (None for a fifth wheel or none).
    fn ground_speed_channel(&self) -> Option<ChannelSpec> {
        match self.ground_speed {
            Some(GroundSpeedSpec::Visual {
                rate,
                noise,
                bias,
                resolution,
            }) => Some(ChannelSpec {
                rate,
                noise,
                bias,
                resolution,
            }),
            _ => None,
        }
    }

    /// Variance of one ω sample (rad²/s²): two count quantisations of q = 2π/N each
    /// (q²/12 apiece) over the sample interval.
    pub fn wheel_speed_variance(&self) -> f64 {
        let q = TAU / f64::from(self.encoder.counts_per_revolution) * self.encoder.rate;
        q * q / 6.0
    }

    /// Variance of one torque sample (N²·m²).
    pub fn torque_variance(&self) -> f64 {
        let kt = self.motor_current.torque_constant;
        kt * kt * self.motor_current.current.variance()
    }

    /// Variance of one ground-speed sample (m²/s²), None when none is fitted.
    pub fn ground_speed_variance(&self) -> Option<f64> {
        match self.ground_speed? {
            GroundSpeedSpec::Visual { .. } => Some(self.ground_speed_channel()?.variance()),
            GroundSpeedSpec::FifthWheel {
                radius,
                counts_per_revolution,
                rate,
            } => {
                let q = TAU * radius / f64::from(counts_per_revolution) * rate;
                Some(q * q / 6.0)
            }
        }
    }
}

fn counts(path: &str, n: u32) -> Result<(), OnlineError> {
    if n >= 4 {
        Ok(())
    } else {
        Err(OnlineError::InvalidParameter {
            field: format!("{path}.counts_per_revolution"),
            value: f64::from(n),
            range: "[4, 2^32) counts",
        })
    }
}

/// The true motion at one instant, what the sensors look at. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Truth {
    /// time (s)
    pub time: f64,
    /// the driven wheel's cumulative angle (rad)
    pub wheel_angle: f64,
    /// the chassis' distance travelled (m)
    pub position: f64,
    /// chassis speed over ground (m/s)
    pub speed: f64,
    /// chassis acceleration along its path (m/s²)
    pub acceleration: f64,
    /// chassis pitch, nose up positive (rad)
    pub pitch: f64,
    /// wheel torque (N·m)
    pub torque: f64,
    /// sinkage (m)
    pub sinkage: f64,
    /// drawbar pull (N)
    pub drawbar_pull: f64,
}

/// What arrived on one step: a field is `Some` only when its channel sampled.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Readings {
    /// wheel speed ω from the encoder (rad/s)
    pub wheel_speed: Option<f64>,
    /// wheel torque from the motor current (N·m)
    pub torque: Option<f64>,
    /// longitudinal specific force (m/s²)
    pub specific_force: Option<f64>,
    /// pitch (rad)
    pub pitch: Option<f64>,
    /// speed over ground (m/s)
    pub ground_speed: Option<f64>,
    /// sinkage (m)
    pub sinkage: Option<f64>,
    /// drawbar pull (N)
    pub drawbar_pull: Option<f64>,
}

/// When a channel samples: at t0, t0 + 1/rate, …; a caller stepping coarser than the
/// period gets one sample per step (late samples are not queued).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Clock {
    period: f64,
    next_due: Option<f64>,
}

impl Clock {
    fn new(rate: f64) -> Self {
        Clock {
            period: 1.0 / rate,
            next_due: None,
        }
    }

    fn due(&mut self, time: f64) -> bool {
        // a small tolerance: 1000 steps of 1 ms must hit a 10 Hz clock 100 times
        let slack = 1e-9 * self.period;
        match self.next_due {
            Some(t) if time + slack < t => false,
            Some(t) => {
                let mut next = t + self.period;
                if next <= time + slack {
                    next = time + self.period;
                }
                self.next_due = Some(next);
                true
            }
            None => {
                self.next_due = Some(time + self.period);
                true
            }
        }
    }
}

/// When each channel of a suite samples, without its sensor model: for measurements that
/// arrive already formed (an FMU's inputs), each kept only on the steps its channel is due,
/// by the clocks a [`SensorSuite`] of the same spec runs. A channel the spec does not fit
/// never samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleClock {
    wheel_speed: Clock,
    torque: Clock,
    specific_force: Clock,
    pitch: Clock,
    ground_speed: Option<Clock>,
    sinkage: Option<Clock>,
    drawbar_pull: Option<Clock>,
}

impl SampleClock {
    pub fn new(spec: &SensorSuiteSpec) -> Self {
        let ground_rate = match spec.ground_speed {
            Some(GroundSpeedSpec::Visual { rate, .. }) => Some(rate),
            Some(GroundSpeedSpec::FifthWheel { rate, .. }) => Some(rate),
            None => None,
        };
        SampleClock {
            wheel_speed: Clock::new(spec.encoder.rate),
            torque: Clock::new(spec.motor_current.current.rate),
            specific_force: Clock::new(spec.imu.acceleration.rate),
            pitch: Clock::new(spec.imu.pitch.rate),
            ground_speed: ground_rate.map(Clock::new),
            sinkage: spec.sinkage.map(|c| Clock::new(c.rate)),
            drawbar_pull: spec.drawbar_pull.map(|c| Clock::new(c.rate)),
        }
    }

    /// The values of `current` (each channel's latest measurement, None = none) whose
    /// channel is due at `time`.
    pub fn sample(&mut self, time: f64, current: &Readings) -> Readings {
        fn due(clock: Option<&mut Clock>, time: f64, x: Option<f64>) -> Option<f64> {
            let due = clock.is_some_and(|c| c.due(time));
            x.filter(|_| due)
        }
        Readings {
            wheel_speed: due(Some(&mut self.wheel_speed), time, current.wheel_speed),
            torque: due(Some(&mut self.torque), time, current.torque),
            specific_force: due(Some(&mut self.specific_force), time, current.specific_force),
            pitch: due(Some(&mut self.pitch), time, current.pitch),
            ground_speed: due(self.ground_speed.as_mut(), time, current.ground_speed),
            sinkage: due(self.sinkage.as_mut(), time, current.sinkage),
            drawbar_pull: due(self.drawbar_pull.as_mut(), time, current.drawbar_pull),
        }
    }
}

/// A sampled analogue channel.
#[derive(Debug, Clone)]
struct Analogue {
    spec: ChannelSpec,
    clock: Clock,
    noise: NoiseSource,
}

impl Analogue {
    fn new(spec: ChannelSpec, seed: u64, stream: u64) -> Self {
        Analogue {
            spec,
            clock: Clock::new(spec.rate),
            noise: NoiseSource::new(seed, stream),
        }
    }

    fn sample(&mut self, time: f64, truth: f64) -> Option<f64> {
        if !self.clock.due(time) {
            return None;
        }
        let s = &self.spec;
        let x = truth + s.bias + s.noise * self.noise.normal();
        Some(quantise(x, s.resolution))
    }
}

/// `x` rounded to the nearest multiple of `step` (unchanged for step 0).
pub fn quantise(x: f64, step: f64) -> f64 {
    if step > 0.0 {
        (x / step).round() * step
    } else {
        x
    }
}

/// Counts of an incremental encoder on a coordinate (an angle in rad, or a distance in m
/// with `per_count` the arc of one count), differentiated at the clock's rate.
#[derive(Debug, Clone)]
struct Counter {
    per_count: f64,
    clock: Clock,
    last: Option<(f64, f64)>,
}

impl Counter {
    fn new(per_count: f64, rate: f64) -> Self {
        Counter {
            per_count,
            clock: Clock::new(rate),
            last: None,
        }
    }

    /// The rate of the coordinate over the last interval; None on the first sample.
    fn sample(&mut self, time: f64, coordinate: f64) -> Option<f64> {
        if !self.clock.due(time) {
            return None;
        }
        let count = (coordinate / self.per_count).floor();
        let last = self.last.replace((time, count));
        let (t0, c0) = last?;
        let dt = time - t0;
        (dt > 0.0).then(|| (count - c0) * self.per_count / dt)
    }
}

/// The instruments of [`SensorSuiteSpec`], running.
#[derive(Debug, Clone)]
pub struct SensorSuite {
    spec: SensorSuiteSpec,
    encoder: Counter,
    current: Analogue,
    acceleration: Analogue,
    pitch: Analogue,
    visual: Option<Analogue>,
    fifth_wheel: Option<Counter>,
    sinkage: Option<Analogue>,
    drawbar_pull: Option<Analogue>,
}

impl SensorSuite {
    /// Validated instruments; each channel draws its own noise stream of the seed.
    pub fn new(spec: SensorSuiteSpec) -> Result<Self, OnlineError> {
        spec.validate()?;
        let seed = spec.seed;
        let encoder = Counter::new(
            TAU / f64::from(spec.encoder.counts_per_revolution),
            spec.encoder.rate,
        );
        let fifth_wheel = match spec.ground_speed {
            Some(GroundSpeedSpec::FifthWheel {
                radius,
                counts_per_revolution,
                rate,
            }) => Some(Counter::new(
                TAU * radius / f64::from(counts_per_revolution),
                rate,
            )),
            _ => None,
        };
        Ok(SensorSuite {
            spec,
            encoder,
            current: Analogue::new(spec.motor_current.current, seed, 1),
            acceleration: Analogue::new(spec.imu.acceleration, seed, 2),
            pitch: Analogue::new(spec.imu.pitch, seed, 3),
            visual: spec
                .ground_speed_channel()
                .map(|c| Analogue::new(c, seed, 4)),
            fifth_wheel,
            sinkage: spec.sinkage.map(|c| Analogue::new(c, seed, 5)),
            drawbar_pull: spec.drawbar_pull.map(|c| Analogue::new(c, seed, 6)),
        })
    }

    pub fn spec(&self) -> &SensorSuiteSpec {
        &self.spec
    }

    /// The samples due at `truth.time`.
    pub fn read(&mut self, truth: &Truth) -> Readings {
        let t = truth.time;
        let kt = self.spec.motor_current.torque_constant;
        let specific_force = truth.acceleration + GRAVITY * truth.pitch.sin();
        let ground_speed = match (&mut self.visual, &mut self.fifth_wheel) {
            (Some(v), _) => v.sample(t, truth.speed),
            (_, Some(w)) => w.sample(t, truth.position),
            _ => None,
        };
        Readings {
            wheel_speed: self.encoder.sample(t, truth.wheel_angle),
            torque: self.current.sample(t, truth.torque / kt).map(|i| i * kt),
            specific_force: self.acceleration.sample(t, specific_force),
            pitch: self.pitch.sample(t, truth.pitch),
            ground_speed,
            sinkage: self
                .sinkage
                .as_mut()
                .and_then(|c| c.sample(t, truth.sinkage)),
            drawbar_pull: self
                .drawbar_pull
                .as_mut()
                .and_then(|c| c.sample(t, truth.drawbar_pull)),
        }
    }
}
