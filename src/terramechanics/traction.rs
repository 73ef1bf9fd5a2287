//! The result type shared by every wheel–soil model, and the trait they implement.

use super::dual::Dual;
use super::real::Real;
use super::{Soil, TerraError, Wheel};
use serde::Serialize;

/// Slip phase after Ding et al. (2011), as quoted by Ani et al. (2013).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SlipPhase {
    /// s < 0: the wheel is braked (skidding).
    Braking,
    /// 0 ≤ s < 0.2: DP and T rise fast, TE peaks.
    Rising,
    /// 0.2 ≤ s < 0.6: DP and T rise slowly, TE falls fast.
    Transitional,
    /// 0.6 ≤ s: slip-sinkage, risk of immobilisation.
    HighSinkage,
}

impl SlipPhase {
    /// Phase boundaries of Ding et al.: rising below 0.2, transitional below 0.6.
    pub fn of_slip(slip: f64) -> Self {
        if slip < 0.0 {
            SlipPhase::Braking
        } else if slip < 0.2 {
            SlipPhase::Rising
        } else if slip < 0.6 {
            SlipPhase::Transitional
        } else {
            SlipPhase::HighSinkage
        }
    }

    /// Integer code used by the FMUs (`slip_phase` output).
    pub fn code(self) -> i32 {
        match self {
            SlipPhase::Braking => -1,
            SlipPhase::Rising => 0,
            SlipPhase::Transitional => 1,
            SlipPhase::HighSinkage => 2,
        }
    }
}

/// One evaluated wheel–soil contact: everything a user asks for, SI units, angles in rad.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WheelSoilState {
    /// slip ratio s (–)
    pub slip: f64,
    /// sinkage z (m)
    pub sinkage: f64,
    /// entry angle θ1 (rad)
    pub entry_angle: f64,
    /// exit angle θ2 (rad)
    pub exit_angle: f64,
    /// angle of maximum stress θm (rad)
    pub max_stress_angle: f64,
    /// maximum normal stress σm (Pa)
    pub max_normal_stress: f64,
    /// maximum shear stress τm (Pa)
    pub max_shear_stress: f64,
    /// vertical load W (N)
    pub load: f64,
    /// driving torque T (N·m)
    pub torque: f64,
    /// drawbar pull DP (N)
    pub drawbar_pull: f64,
    /// tractive efficiency TE (–)
    pub tractive_efficiency: f64,
    /// dynamic traction ratio DTR = DP/W (–)
    pub dynamic_traction_ratio: f64,
    /// drawbar pull coefficient PC = DP/W (–)
    pub pull_coefficient: f64,
    /// tractive coefficient TC = T/(W·rs) (–)
    pub tractive_coefficient: f64,
    /// drawbar pull efficiency PE = DP·rs/T (–)
    pub pull_efficiency: f64,
    /// slip phase
    pub slip_phase: SlipPhase,
}

/// A wheel–soil model, driven either by the entry angle or by the normal load.
pub trait WheelSoilModel {
    /// Angle-driven evaluation: entry angle θ1 (rad) and slip given, W follows.
    fn at_entry_angle(
        &self,
        wheel: &Wheel,
        soil: &Soil,
        entry_angle: f64,
        slip: f64,
    ) -> Result<WheelSoilState, TerraError>;

    /// Load-driven evaluation: normal load W (N) and slip given, θ1 is solved for.
    fn at_load(
        &self,
        wheel: &Wheel,
        soil: &Soil,
        load: f64,
        slip: f64,
    ) -> Result<WheelSoilState, TerraError>;
}

/// Every scalar of one evaluation, generic over the scalar type: on `f64` these are the
/// values, on a dual number value and derivative. With `f64` holding partial derivatives
/// it is a [`Sensitivity`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quantities<R> {
    pub slip: R,
    pub sinkage: R,
    pub entry_angle: R,
    pub exit_angle: R,
    pub max_stress_angle: R,
    pub max_normal_stress: R,
    pub max_shear_stress: R,
    pub load: R,
    pub torque: R,
    pub drawbar_pull: R,
    pub tractive_efficiency: R,
    pub dynamic_traction_ratio: R,
    pub pull_coefficient: R,
    pub tractive_coefficient: R,
    pub pull_efficiency: R,
}

/// Partial derivatives of every quantity of a [`WheelSoilState`] with respect to one input
/// (load or slip), field by field in the same units per unit of that input.
pub type Sensitivity = Quantities<f64>;

/// Torque below this fraction of W·rs counts as "no driving torque" (see
/// [`derived_metrics`]).
pub const TORQUE_FLOOR: f64 = 1e-12;

/// Fill in TE, DTR, PC, TC, PE from the forces (Eqs. 35–40), with stated choices where a
/// ratio is undefined, never NaN:
/// * TE = DP·rs·(1−s)/T and PE = DP·rs/T only while the wheel is driven (T > 1e-12·W·rs);
///   with no driving torque (braking, T ≤ 0, or zero contact) no power is put in and both
///   are reported as 0.
/// * DTR = PC = DP/W and TC = T/(W·rs) are 0 when W ≤ 0 (no contact).
#[allow(clippy::too_many_arguments)]
pub fn derived_metrics<R: Real>(
    slip: R,
    sinkage: R,
    entry_angle: R,
    exit_angle: R,
    max_stress_angle: R,
    max_normal_stress: R,
    max_shear_stress: R,
    load: R,
    torque: R,
    drawbar_pull: R,
    shearing_radius: f64,
) -> Quantities<R> {
    let rs = shearing_radius;
    let zero = R::cst(0.0);
    let driven = torque.value() > TORQUE_FLOOR * load.value().abs() * rs && torque.value() > 0.0;
    let (te, pe) = if driven {
        (
            drawbar_pull * (R::cst(1.0) - slip) * rs / torque,
            drawbar_pull * rs / torque,
        )
    } else {
        (zero, zero)
    };
    let (pc, tc) = if load.value() > 0.0 {
        (drawbar_pull / load, torque / (load * rs))
    } else {
        (zero, zero)
    };
    Quantities {
        slip,
        sinkage,
        entry_angle,
        exit_angle,
        max_stress_angle,
        max_normal_stress,
        max_shear_stress,
        load,
        torque,
        drawbar_pull,
        tractive_efficiency: te,
        dynamic_traction_ratio: pc,
        pull_coefficient: pc,
        tractive_coefficient: tc,
        pull_efficiency: pe,
    }
}

impl Quantities<f64> {
    /// The public result type (adds the slip phase).
    pub fn into_state(self) -> WheelSoilState {
        WheelSoilState {
            slip: self.slip,
            sinkage: self.sinkage,
            entry_angle: self.entry_angle,
            exit_angle: self.exit_angle,
            max_stress_angle: self.max_stress_angle,
            max_normal_stress: self.max_normal_stress,
            max_shear_stress: self.max_shear_stress,
            load: self.load,
            torque: self.torque,
            drawbar_pull: self.drawbar_pull,
            tractive_efficiency: self.tractive_efficiency,
            dynamic_traction_ratio: self.dynamic_traction_ratio,
            pull_coefficient: self.pull_coefficient,
            tractive_coefficient: self.tractive_coefficient,
            pull_efficiency: self.pull_efficiency,
            slip_phase: SlipPhase::of_slip(self.slip),
        }
    }

    /// Every field finite, or the name of the first that is not.
    #[inline]
    pub fn check_finite(&self) -> Result<(), TerraError> {
        // Fast path: x·0 is ±0 for finite x and NaN otherwise, so the sum is 0 exactly when
        // every field is finite; the loop below only runs to name the first that is not.
        // Summed as a tree: it is the last step of every call, so its latency shows.
        let zero = ((self.slip * 0.0 + self.sinkage * 0.0)
            + (self.entry_angle * 0.0 + self.exit_angle * 0.0))
            + ((self.max_stress_angle * 0.0 + self.max_normal_stress * 0.0)
                + (self.max_shear_stress * 0.0 + self.load * 0.0))
            + (((self.torque * 0.0 + self.drawbar_pull * 0.0)
                + (self.tractive_efficiency * 0.0 + self.dynamic_traction_ratio * 0.0))
                + ((self.pull_coefficient * 0.0 + self.tractive_coefficient * 0.0)
                    + self.pull_efficiency * 0.0));
        if zero == 0.0 {
            Ok(())
        } else {
            self.first_non_finite()
        }
    }

    /// The error naming the first non-finite field (out of line: never on the fast path).
    #[cold]
    #[inline(never)]
    fn first_non_finite(&self) -> Result<(), TerraError> {
        let fields = [
            ("slip", self.slip),
            ("sinkage", self.sinkage),
            ("entry_angle", self.entry_angle),
            ("exit_angle", self.exit_angle),
            ("max_stress_angle", self.max_stress_angle),
            ("max_normal_stress", self.max_normal_stress),
            ("max_shear_stress", self.max_shear_stress),
            ("load", self.load),
            ("torque", self.torque),
            ("drawbar_pull", self.drawbar_pull),
            ("tractive_efficiency", self.tractive_efficiency),
            ("dynamic_traction_ratio", self.dynamic_traction_ratio),
            ("pull_coefficient", self.pull_coefficient),
            ("tractive_coefficient", self.tractive_coefficient),
            ("pull_efficiency", self.pull_efficiency),
        ];
        for (quantity, v) in fields {
            if !v.is_finite() {
                return Err(TerraError::NonFinite { quantity });
            }
        }
        Ok(())
    }
}

impl Quantities<Dual> {
    pub fn values(&self) -> Quantities<f64> {
        self.map(|d| d.re)
    }
    pub fn tangents(&self) -> Quantities<f64> {
        self.map(|d| d.eps)
    }
}

impl<R: Copy> Quantities<R> {
    /// Apply `f` to every field.
    pub fn map<S>(&self, f: impl Fn(R) -> S) -> Quantities<S> {
        Quantities {
            slip: f(self.slip),
            sinkage: f(self.sinkage),
            entry_angle: f(self.entry_angle),
            exit_angle: f(self.exit_angle),
            max_stress_angle: f(self.max_stress_angle),
            max_normal_stress: f(self.max_normal_stress),
            max_shear_stress: f(self.max_shear_stress),
            load: f(self.load),
            torque: f(self.torque),
            drawbar_pull: f(self.drawbar_pull),
            tractive_efficiency: f(self.tractive_efficiency),
            dynamic_traction_ratio: f(self.dynamic_traction_ratio),
            pull_coefficient: f(self.pull_coefficient),
            tractive_coefficient: f(self.tractive_coefficient),
            pull_efficiency: f(self.pull_efficiency),
        }
    }

    /// Combine two records field by field.
    pub fn zip<S: Copy, U>(&self, o: &Quantities<S>, f: impl Fn(R, S) -> U) -> Quantities<U> {
        Quantities {
            slip: f(self.slip, o.slip),
            sinkage: f(self.sinkage, o.sinkage),
            entry_angle: f(self.entry_angle, o.entry_angle),
            exit_angle: f(self.exit_angle, o.exit_angle),
            max_stress_angle: f(self.max_stress_angle, o.max_stress_angle),
            max_normal_stress: f(self.max_normal_stress, o.max_normal_stress),
            max_shear_stress: f(self.max_shear_stress, o.max_shear_stress),
            load: f(self.load, o.load),
            torque: f(self.torque, o.torque),
            drawbar_pull: f(self.drawbar_pull, o.drawbar_pull),
            tractive_efficiency: f(self.tractive_efficiency, o.tractive_efficiency),
            dynamic_traction_ratio: f(self.dynamic_traction_ratio, o.dynamic_traction_ratio),
            pull_coefficient: f(self.pull_coefficient, o.pull_coefficient),
            tractive_coefficient: f(self.tractive_coefficient, o.tractive_coefficient),
            pull_efficiency: f(self.pull_efficiency, o.pull_efficiency),
        }
    }
}

/// Slip range the models accept: driving 0 ≤ s ≤ 1 (published range) and braking
/// −1 ≤ s < 0 (a stated extension, see `docs/physics.md`).
pub const MIN_SLIP: f64 = -1.0;
pub const MAX_SLIP: f64 = 1.0;

pub(crate) fn check_slip(slip: f64) -> Result<(), TerraError> {
    super::wheel::check("slip", slip, MIN_SLIP, MAX_SLIP, "[-1, 1]")
}

pub(crate) fn check_load(load: f64) -> Result<(), TerraError> {
    super::wheel::check("load", load, 0.0, f64::MAX, "[0, inf) N")
}

pub(crate) fn check_entry_angle(entry_angle: f64) -> Result<(), TerraError> {
    if entry_angle.is_finite() && entry_angle > 0.0 && entry_angle <= super::solve::MAX_ENTRY_ANGLE
    {
        Ok(())
    } else {
        Err(TerraError::InvalidParameter {
            field: "entry_angle",
            value: entry_angle,
            range: "(0, pi/2] rad",
        })
    }
}

/// The state of a wheel that carries no load: no contact, every quantity zero.
pub fn no_contact(slip: f64) -> WheelSoilState {
    Quantities::splat(0.0).with_slip(slip).into_state()
}

impl Quantities<f64> {
    fn splat(v: f64) -> Self {
        Quantities {
            slip: v,
            sinkage: v,
            entry_angle: v,
            exit_angle: v,
            max_stress_angle: v,
            max_normal_stress: v,
            max_shear_stress: v,
            load: v,
            torque: v,
            drawbar_pull: v,
            tractive_efficiency: v,
            dynamic_traction_ratio: v,
            pull_coefficient: v,
            tractive_coefficient: v,
            pull_efficiency: v,
        }
    }
    fn with_slip(mut self, slip: f64) -> Self {
        self.slip = slip;
        self
    }
}
