//! What the identification estimates and how it is tuned: the parameters with their
//! internal coordinates, prior spreads and boxes, and the estimator's configuration.

use super::MAX_PARAMETERS;
use crate::online::sensors::{in_range, SensorSuiteSpec};
use crate::online::OnlineError;
use crate::terramechanics::{ClosedForm, Soil, Wheel, WheelSoilModel};
use serde::{Deserialize, Serialize};

/// A soil parameter the estimator can identify.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TerrainParameter {
    /// cohesion c (Pa); internal coordinate c/1000
    Cohesion,
    /// friction angle φ (rad); internal coordinate tan φ
    FrictionAngle,
    /// shear deformation modulus K (m); internal coordinate ln K
    ShearDeformationModulus,
    /// closed-form pressure–sinkage coefficient Ks (Pa/m^N); internal coordinate the log
    /// pressure at the reference sinkage, ln(Ks·z_ref^N)
    SinkageModulus,
    /// closed-form sinkage exponent N (–); internal coordinate N
    SinkageExponent,
}

impl TerrainParameter {
    pub const ALL: [TerrainParameter; 5] = [
        TerrainParameter::Cohesion,
        TerrainParameter::FrictionAngle,
        TerrainParameter::ShearDeformationModulus,
        TerrainParameter::SinkageModulus,
        TerrainParameter::SinkageExponent,
    ];

    pub fn name(self) -> &'static str {
        match self {
            TerrainParameter::Cohesion => "cohesion",
            TerrainParameter::FrictionAngle => "friction_angle",
            TerrainParameter::ShearDeformationModulus => "shear_deformation_modulus",
            TerrainParameter::SinkageModulus => "sinkage_modulus",
            TerrainParameter::SinkageExponent => "sinkage_exponent",
        }
    }

    /// The physical value in the soil.
    pub fn of(self, soil: &Soil) -> f64 {
        match self {
            TerrainParameter::Cohesion => soil.cohesion,
            TerrainParameter::FrictionAngle => soil.friction_angle,
            TerrainParameter::ShearDeformationModulus => soil.shear_deformation_modulus,
            TerrainParameter::SinkageModulus => soil.sinkage_modulus,
            TerrainParameter::SinkageExponent => soil.sinkage_exponent,
        }
    }

    /// The estimator's internal coordinate of a physical value (see the variants).
    pub fn to_internal(self, v: f64) -> f64 {
        match self {
            TerrainParameter::Cohesion => v / 1000.0,
            TerrainParameter::FrictionAngle => v.tan(),
            TerrainParameter::ShearDeformationModulus | TerrainParameter::SinkageModulus => v.ln(),
            TerrainParameter::SinkageExponent => v,
        }
    }

    pub(super) fn physical_of(self, x: f64) -> f64 {
        match self {
            TerrainParameter::Cohesion => x * 1000.0,
            TerrainParameter::FrictionAngle => x.atan(),
            TerrainParameter::ShearDeformationModulus | TerrainParameter::SinkageModulus => x.exp(),
            TerrainParameter::SinkageExponent => x,
        }
    }

    pub(super) fn set(self, soil: &mut Soil, v: f64) {
        match self {
            TerrainParameter::Cohesion => soil.cohesion = v,
            TerrainParameter::FrictionAngle => soil.friction_angle = v,
            TerrainParameter::ShearDeformationModulus => soil.shear_deformation_modulus = v,
            TerrainParameter::SinkageModulus => soil.sinkage_modulus = v,
            TerrainParameter::SinkageExponent => soil.sinkage_exponent = v,
        }
    }
}

/// The prior spread and the physical box of one estimated parameter (physical units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    pub parameter: TerrainParameter,
    /// prior standard deviation in the internal coordinate (kPa, tan φ, ln K,
    /// ln(Ks·z_ref^N), N)
    pub prior_std: f64,
    /// the box the estimate is projected into (physical units)
    pub min: f64,
    pub max: f64,
}

impl ParameterSpec {
    /// Default spreads (a soil of unknown class) and boxes (every library soil inside,
    /// with margin): c 0–20 kPa ±3 kPa, φ 5–50° ±0.25 in tan φ, K 1–100 mm ±×2,
    /// Ks 1e3–1e9 ±×4.5, N 0.3–1.8 ±0.3.
    pub fn default_for(parameter: TerrainParameter) -> Self {
        let (prior_std, min, max) = match parameter {
            TerrainParameter::Cohesion => (3.0, 0.0, 20e3),
            TerrainParameter::FrictionAngle => (0.25, 5f64.to_radians(), 50f64.to_radians()),
            TerrainParameter::ShearDeformationModulus => (0.7, 1e-3, 0.1),
            TerrainParameter::SinkageModulus => (1.5, 1e3, 1e9),
            TerrainParameter::SinkageExponent => (0.3, 0.3, 1.8),
        };
        ParameterSpec {
            parameter,
            prior_std,
            min,
            max,
        }
    }
}

/// Tuning of [`TerrainEstimator`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainEstimatorConfig {
    pub wheel: Wheel,
    /// the starting estimate, and the values of every field not estimated
    pub prior: Soil,
    /// what is estimated, in order
    pub parameters: Vec<ParameterSpec>,
    /// variances of one sample (N²·m², N², m²); a channel without one is not used
    pub torque_variance: Option<f64>,
    pub drawbar_pull_variance: Option<f64>,
    pub sinkage_variance: Option<f64>,
    /// memory τ of the exponential forgetting (s)
    pub memory: f64,
    /// the sinkage z_ref (m) at which Ks is parameterised by its pressure Ks·z_ref^N: near
    /// the sinkages seen, that pressure and N are nearly uncorrelated where Ks and N are not
    pub reference_sinkage: f64,
    /// largest change of one update, as a fraction of each parameter's prior standard
    /// deviation: a larger step scales the gain down (the covariance follows the gain
    /// actually used), so that a far prior is approached along the model, not thrown
    /// across the box by its first linearisation
    pub max_step: f64,
    /// slips outside [min_slip, max_slip] carry too little (or degenerate) information
    pub min_slip: f64,
    pub max_slip: f64,
    /// a channel with ν²/S above this is not used (16 = 4σ)
    pub outlier_gate: f64,
    /// the change detector: per-channel clip of ν²/S, drift and alarm threshold (–)
    pub change_clip: f64,
    pub change_drift: f64,
    pub change_threshold: f64,
    /// from the start and after an alarm the outlier gate stays open and the detector
    /// silent this long (s): while the estimate is being learnt, large innovations are the
    /// prior's error, not a new soil
    pub change_holdoff: f64,
}

impl TerrainEstimatorConfig {
    /// Estimate c, φ, K from the channels the sensors have, and Ks, N as well when
    /// sinkage is measured; the prior is the soil assumed offline.
    pub fn for_sensors(wheel: Wheel, prior: Soil, sensors: &SensorSuiteSpec) -> Self {
        let mut parameters: Vec<ParameterSpec> = TerrainParameter::ALL[..3]
            .iter()
            .map(|&p| ParameterSpec::default_for(p))
            .collect();
        if sensors.sinkage.is_some() {
            parameters.extend(
                TerrainParameter::ALL[3..]
                    .iter()
                    .map(|&p| ParameterSpec::default_for(p)),
            );
        }
        TerrainEstimatorConfig {
            wheel,
            prior,
            parameters,
            torque_variance: Some(sensors.torque_variance()),
            drawbar_pull_variance: sensors.drawbar_pull.map(|c| c.variance()),
            sinkage_variance: sensors.sinkage.map(|c| c.variance()),
            memory: 5.0,
            reference_sinkage: 0.01,
            max_step: 0.2,
            min_slip: 0.03,
            max_slip: 0.9,
            outlier_gate: 16.0,
            change_clip: 9.0,
            change_drift: 1.0,
            change_threshold: 300.0,
            change_holdoff: 2.0,
        }
    }

    pub fn validate(&self) -> Result<(), OnlineError> {
        let p = "terrain_estimator";
        ClosedForm.validate(&self.wheel, &self.prior)?;
        let n = self.parameters.len();
        if n == 0 || n > MAX_PARAMETERS {
            return Err(OnlineError::InvalidParameter {
                field: format!("{p}.parameters"),
                value: n as f64,
                range: "1 to 5 parameters",
            });
        }
        for (i, s) in self.parameters.iter().enumerate() {
            let name = s.parameter.name();
            if self.parameters[..i]
                .iter()
                .any(|o| o.parameter == s.parameter)
            {
                return Err(OnlineError::Parse(format!(
                    "{p}.parameters: {name} is listed twice"
                )));
            }
            let path = format!("{p}.parameters.{name}");
            in_range(
                &path,
                "prior_std",
                s.prior_std,
                1e-9,
                1e3,
                "[1e-9, 1e3] (internal unit)",
            )?;
            let mut lo = self.prior;
            s.parameter.set(&mut lo, s.min);
            let mut hi = self.prior;
            s.parameter.set(&mut hi, s.max);
            let positive = !matches!(
                s.parameter,
                TerrainParameter::ShearDeformationModulus | TerrainParameter::SinkageModulus
            ) || s.min > 0.0;
            if !(s.min < s.max && positive && lo.validate().is_ok() && hi.validate().is_ok()) {
                return Err(OnlineError::InvalidParameter {
                    field: format!("{path}.min"),
                    value: s.min,
                    range: "min < max, both inside the soil's physical range (Soil::validate)",
                });
            }
            let v = s.parameter.of(&self.prior);
            in_range(
                &path,
                "prior value",
                v,
                s.min,
                s.max,
                "[min, max] of the parameter",
            )?;
        }
        for (f, v) in [
            ("torque_variance", self.torque_variance),
            ("drawbar_pull_variance", self.drawbar_pull_variance),
            ("sinkage_variance", self.sinkage_variance),
        ] {
            if let Some(v) = v {
                in_range(p, f, v, 1e-20, 1e6, "[1e-20, 1e6]")?;
            }
        }
        in_range(p, "memory", self.memory, 1e-3, 1e9, "[0.001, 1e9] s")?;
        in_range(
            p,
            "reference_sinkage",
            self.reference_sinkage,
            1e-5,
            1.0,
            "[1e-5, 1] m",
        )?;
        in_range(p, "max_step", self.max_step, 1e-6, 1e6, "[1e-6, 1e6]")?;
        in_range(p, "min_slip", self.min_slip, 0.0, 0.99, "[0, 0.99]")?;
        in_range(
            p,
            "max_slip",
            self.max_slip,
            self.min_slip,
            0.99,
            "[min_slip, 0.99]",
        )?;
        in_range(p, "outlier_gate", self.outlier_gate, 1.0, 1e9, "[1, 1e9]")?;
        in_range(p, "change_clip", self.change_clip, 1.0, 1e9, "[1, 1e9]")?;
        in_range(p, "change_drift", self.change_drift, 0.0, 1e9, "[0, 1e9]")?;
        in_range(
            p,
            "change_threshold",
            self.change_threshold,
            1.0,
            1e12,
            "[1, 1e12]",
        )?;
        in_range(
            p,
            "change_holdoff",
            self.change_holdoff,
            0.0,
            1e6,
            "[0, 1e6] s",
        )
    }
}
