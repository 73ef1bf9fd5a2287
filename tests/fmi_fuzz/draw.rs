//! Drawing arguments, shared by both fuzzers' generators (`tests/fmi_fuzz/gen.rs`,
//! `tests/fmi3_fuzz/gen.rs`): instance names, experiments, log categories, value references
//! and values of every kind inside and outside the declared ranges, communication points and
//! step sizes, FMU-state slots. Each binary's `abi` and `exec` give the `Loaded`, `Var`,
//! `Value` and `Inst` these read (the same fields in both).

use super::abi::{Loaded, Ty, Value, Var};
use super::args::*;
use super::exec::{Exec, Inst};
use super::model::St;
use super::rng::Rng;

/// What the next operation of a sequence is about.
pub enum Next<K> {
    /// An instance into this empty slot.
    Instantiate(u8),
    /// A call on NULL or on memory that is no instance, or an instance-free function.
    Stray,
    /// A call of this kind on the live instance in this slot.
    Call(u8, K),
}

/// The next operation's target and kind: mostly a call on a live instance, drawn with the
/// weights of its state (`weights`) and now and then any kind (`all`); new instances into
/// empty slots, and a few stray calls.
pub fn next<K: Copy + 'static>(
    ex: &Exec,
    rng: &mut Rng,
    all: &[K],
    weights: impl Fn(St) -> &'static [(K, u32)],
) -> Next<K> {
    let live: Vec<usize> = (0..INSTANCE_SLOTS)
        .filter(|&s| ex.inst_view(s).is_some_and(|i| i.st != St::Fatal))
        .collect();
    let empty: Vec<usize> = (0..INSTANCE_SLOTS)
        .filter(|&s| ex.inst_view(s).is_none())
        .collect();
    if !empty.is_empty() && (live.is_empty() || rng.chance(0.02)) {
        if rng.chance(0.95) {
            return Next::Instantiate(*rng.pick(&empty) as u8);
        }
        return Next::Stray;
    }
    if live.is_empty() || rng.chance(0.01) {
        return Next::Stray;
    }
    let slot = *rng.pick(&live);
    let inst = ex.inst_view(slot).expect("live");
    let kind = if rng.chance(0.04) {
        *rng.pick(all)
    } else {
        let w = weights(inst.st);
        let ws: Vec<u32> = w.iter().map(|x| x.1).collect();
        w[rng.weighted(&ws)].0
    };
    Next::Call(slot as u8, kind)
}

/// An instance name: mostly plain, sometimes empty, blank, NULL, long or odd.
pub fn instance_name(slot: u8, rng: &mut Rng) -> NameArg {
    match rng.weighted(&[88, 3, 2, 2, 5]) {
        0 => NameArg::Plain(format!("fuzz{slot}")),
        1 => NameArg::Plain(String::new()),
        2 => NameArg::Plain(" \t ".into()),
        3 => NameArg::Null,
        _ => NameArg::Plain(
            rng.pick(&["a%sb%n%d", "ünï ∑ name", "x/y\\z", "n\u{7f}"])
                .to_string()
                .repeat(1 + rng.below(3) * 400),
        ),
    }
}

/// Start and stop time of an experiment: mostly valid, sometimes not finite or reversed.
pub fn start_and_stop(rng: &mut Rng) -> (f64, f64) {
    let start = match rng.weighted(&[80, 10, 5, 5]) {
        0 => 0.0,
        1 => rng.range(-10.0, 10.0),
        2 => 1e9,
        _ => *rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
    };
    let stop = if rng.chance(0.9) {
        start + *rng.pick(&[0.05, 0.5, 1.0, 10.0, 1000.0])
    } else {
        *rng.pick(&[start - 1.0, f64::NAN, f64::INFINITY])
    };
    (start, stop)
}

/// Whether a tolerance is defined (mostly 0 or 1, now and then another true value) and
/// the tolerance: mostly valid, sometimes zero, negative or not finite.
pub fn tolerance(rng: &mut Rng) -> (u8, f64) {
    let defined = match rng.weighted(&[70, 28, 2]) {
        0 => 0,
        1 => 1,
        _ => 3,
    };
    let tol = if rng.chance(0.85) {
        *rng.pick(&[1e-6, 1e-4, 0.1])
    } else {
        *rng.pick(&[0.0, -1e-6, f64::NAN, f64::INFINITY])
    };
    (defined, tol)
}

/// The categories of a SetDebugLogging over `n` declared ones.
pub fn categories(n: usize, rng: &mut Rng) -> CatsArg {
    let n = n.max(1);
    match rng.weighted(&[30, 62, 8]) {
        0 => CatsArg::All,
        1 => CatsArg::List(
            (0..1 + rng.below(3))
                .map(|_| match rng.weighted(&[90, 6, 4]) {
                    0 => Cat::Declared(rng.below(n) as u8),
                    1 => Cat::Unknown(rng.pick(&["logNonsense", "", "LOGALL"]).to_string()),
                    _ => Cat::Null,
                })
                .collect(),
        ),
        _ => CatsArg::NullArray(1 + rng.below(3) as u8),
    }
}

/// Value references for a get/set of `ty`: mostly variables that pass `prefer`, some other
/// variables of the type, some that are no variable of the type at all.
pub fn vr_list(fmu: &Loaded, ty: Ty, rng: &mut Rng, prefer: impl Fn(&Var) -> bool) -> Vec<u32> {
    let of_type: Vec<&Var> = fmu.vars_of(ty).collect();
    let preferred: Vec<&Var> = of_type.iter().copied().filter(|v| prefer(v)).collect();
    let n = match rng.weighted(&[70, 15, 5, 10]) {
        0 => 1,
        1 => 2 + rng.below(3),
        2 => 0,
        _ => preferred.len().max(1),
    };
    if n == preferred.len() && !preferred.is_empty() && rng.chance(0.8) {
        return preferred.iter().map(|v| v.vr).collect();
    }
    (0..n)
        .map(|_| match rng.weighted(&[85, 7, 4, 4]) {
            0 if !preferred.is_empty() => rng.pick(&preferred).vr,
            0 | 1 if !of_type.is_empty() => rng.pick(&of_type).vr,
            2 if !fmu.vars.is_empty() => rng.pick(&fmu.vars).vr,
            _ => {
                let any = rng.next_u64() as u32;
                *rng.pick(&[9999, u32::MAX, 12345, any])
            }
        })
        .collect()
}

pub fn start_of(v: &Var) -> f64 {
    match v.start {
        Some(Value::Real(x)) => x,
        Some(Value::Integer(x)) => f64::from(x),
        Some(Value::Int64(x)) => x as f64,
        _ => 0.0,
    }
}

/// A Real for any variable: near its start, inside or on the edge of [min, max], outside
/// it, extreme magnitudes, NaN and infinities.
pub fn real_value(v: &Var, rng: &mut Rng) -> f64 {
    let start = start_of(v);
    let (lo, hi) = (v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX));
    match rng.weighted(&[50, 20, 8, 8, 7, 7]) {
        0 => (start + (rng.unit() * 2.0 - 1.0) * start.abs().max(1.0) * 0.5).clamp(lo, hi),
        1 if v.min.is_some() && v.max.is_some() => rng.range(lo, hi),
        1 => (start * 10f64.powf(rng.range(-2.0, 2.0))).clamp(lo, hi),
        2 => *rng.pick(&[v.min.unwrap_or(0.0), v.max.unwrap_or(0.0)]),
        3 => match (v.min, v.max) {
            (Some(m), _) if rng.chance(0.5) => m - (1.0 + m.abs()) * rng.unit().max(1e-3),
            (_, Some(m)) => m + (1.0 + m.abs()) * rng.unit().max(1e-3),
            _ => 1e6 * start.signum(),
        },
        4 => *rng.pick(&[0.0, -0.0, 1e-300, 5e-324, -1e300, 1e300, f64::MAX, 1e-12]),
        _ => *rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
    }
}

/// A Real input: mostly near its start (deep, successful steps), sometimes at the edges
/// of what the physics accepts (zero, sign changes, large), sometimes anything.
pub fn input_value(v: &Var, rng: &mut Rng) -> f64 {
    let start = start_of(v);
    match rng.weighted(&[75, 12, 13]) {
        0 => start + (rng.unit() * 2.0 - 1.0) * start.abs().max(1.0) * 0.4,
        1 => {
            let scale = start.abs().max(1.0);
            *rng.pick(&[
                0.0,
                -start,
                -0.01 * scale,
                -scale,
                10.0 * scale,
                1e3 * scale,
            ])
        }
        _ => real_value(v, rng),
    }
}

pub fn integer_value(v: &Var, rng: &mut Rng) -> i32 {
    let start = start_of(v) as i32;
    if !v.items.is_empty() && rng.chance(0.7) {
        return *rng.pick(&v.items);
    }
    match rng.weighted(&[50, 15, 15, 8, 12]) {
        0 => start.saturating_add(rng.below(7) as i32 - 3),
        1 => v.min.map_or(0, |m| m as i32),
        2 => v
            .max
            .map_or(start.saturating_add(1), |m| (m as i32).saturating_add(1)),
        3 => v.min.map_or(-1, |m| (m as i32).saturating_sub(1)),
        _ => *rng.pick(&[0, -1, 1000, i32::MAX, i32::MIN]),
    }
}

pub fn string_value(fmu: &Loaded, v: Option<&Var>, rng: &mut Rng) -> Option<String> {
    let start = match v.and_then(|v| v.start.clone()) {
        Some(Value::String(s)) => s,
        _ => String::new(),
    };
    match rng.weighted(&[35, 30, 10, 20, 5]) {
        0 => Some(start),
        1 if !fmu.known_names.is_empty() => Some(rng.pick(&fmu.known_names).clone()),
        1 => Some(start),
        2 => Some(String::new()),
        3 => Some(
            rng.pick(&[
                "no-such-soil",
                "%s%d%n",
                "ünïcödé",
                "a\0b",
                "/nonexistent/setpoint.toml",
                "soils.toml",
                "  lete-sand  ",
            ])
            .repeat(if rng.chance(0.05) { 500 } else { 1 }),
        ),
        _ => None,
    }
}

/// The communication point and step size of a doStep: mostly the instance time and a
/// moderate step, sometimes drifted, arbitrary or non-finite, sometimes to or past the stop.
pub fn step_args(has_stop: bool, rng: &mut Rng) -> (TimeArg, StepArg) {
    let t = match rng.weighted(&[85, 5, 5, 5]) {
        0 => TimeArg::Now,
        1 => TimeArg::Drift(rng.range(-0.3, 0.3)),
        2 => {
            let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
            TimeArg::Drift(sign * rng.range(3.0, 1e6))
        }
        _ => TimeArg::Abs(*rng.pick(&[0.0, -1.0, 1e9, f64::NAN, f64::INFINITY])),
    };
    let h = match rng.weighted(&[
        78,
        8,
        6,
        2,
        if has_stop { 4 } else { 0 },
        if has_stop { 2 } else { 0 },
    ]) {
        0 => StepArg::Abs(*rng.pick(&[1e-3, 1e-2, 0.05, 0.1, 0.5])),
        1 => StepArg::Abs(*rng.pick(&[1.0, 10.0, 100.0])),
        2 => StepArg::Abs(*rng.pick(&[0.0, -0.1, f64::NAN, f64::INFINITY, 5e-324, 1e-12])),
        3 => StepArg::Abs(*rng.pick(&[1e6, 1e300])),
        4 => StepArg::ToStop,
        _ => StepArg::PastStop(rng.range(3.0, 100.0)),
    };
    (t, h)
}

pub fn occupied(inst: Option<&Inst>) -> Vec<u8> {
    (0..STATE_SLOTS)
        .filter(|&n| inst.is_some_and(|i| i.has_state(n)))
        .map(|n| n as u8)
        .collect()
}

/// Where a new FMU state goes: a free slot, over an existing state, or a NULL argument.
pub fn dest(inst: Option<&Inst>, rng: &mut Rng) -> Dest {
    let full = occupied(inst);
    let free: Vec<u8> = (0..STATE_SLOTS as u8)
        .filter(|n| !full.contains(n))
        .collect();
    match rng.weighted(&[65, 30, 5]) {
        0 if !free.is_empty() => Dest::New(*rng.pick(&free)),
        0 | 1 if !full.is_empty() => Dest::Overwrite(*rng.pick(&full)),
        0 | 1 => Dest::New(*rng.pick(&free)),
        _ => Dest::NullArg,
    }
}

/// An existing FMU state (None if there is none), now and then NULL or no state at all.
pub fn state_ref(inst: Option<&Inst>, rng: &mut Rng) -> Option<StRef> {
    let full = occupied(inst);
    match rng.weighted(&[90, 5, 5]) {
        0 if !full.is_empty() => Some(StRef::Slot(*rng.pick(&full))),
        0 => None,
        1 => Some(StRef::Null),
        _ => Some(StRef::Garbage),
    }
}

/// A Real input for replays: near its start value, inside [min, max] when declared.
pub fn replay_input(v: &Var, rng: &mut Rng) -> f64 {
    let start = match v.start {
        Some(Value::Real(s)) => s,
        _ => 0.0,
    };
    let x = start + (rng.unit() * 2.0 - 1.0) * start.abs().max(1.0) * 0.3;
    x.clamp(v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX))
}

/// A GUID or instantiationToken that is almost the FMU's: another case, a character
/// dropped, a space appended, or all zeros.
pub fn altered_id(id: &str, k: u8) -> String {
    match k % 4 {
        0 => id.to_uppercase().replace('{', "{ "),
        1 => id[..id.len().saturating_sub(2)].to_string() + "}",
        2 => format!("{id} "),
        _ => "{00000000-0000-0000-0000-000000000000}".into(),
    }
}
