//! The FMI 3.0 generator: the next operation, drawn with weights that depend on the model
//! state of the instance it goes to (mostly calls legal there, so that sequences get deep,
//! with a share of illegal calls and bad arguments), arguments from the modelDescription
//! (`tests/fmi_fuzz/draw.rs`, shared with the FMI 2.0 fuzzer).

use super::abi::{Loaded, Ty, Var};
use super::draw::*;
use super::exec::{Exec, Inst};
use super::model::{settable, St};
use super::ops::*;
use super::rng::Rng;
use terrafmu::master::model_description::Causality;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Enter,
    Exit,
    Terminate,
    Reset,
    Free,
    DebugLog,
    Refused,
    Untyped,
    GetValues,
    SetValues,
    SetInputs,
    DoStep,
    GetState,
    SetState,
    FreeState,
    Serialize,
    Deserialize,
    Derivative,
    Replay,
}

const ALL_KINDS: [Kind; 19] = [
    Kind::Enter,
    Kind::Exit,
    Kind::Terminate,
    Kind::Reset,
    Kind::Free,
    Kind::DebugLog,
    Kind::Refused,
    Kind::Untyped,
    Kind::GetValues,
    Kind::SetValues,
    Kind::SetInputs,
    Kind::DoStep,
    Kind::GetState,
    Kind::SetState,
    Kind::FreeState,
    Kind::Serialize,
    Kind::Deserialize,
    Kind::Derivative,
    Kind::Replay,
];

/// Weights per state: (kind, weight).
fn weights(st: St) -> &'static [(Kind, u32)] {
    use Kind::*;
    match st {
        St::Instantiated => &[
            (SetValues, 25),
            (SetInputs, 5),
            (Enter, 45),
            (DebugLog, 4),
            (GetState, 4),
            (SetState, 2),
            (Serialize, 2),
            (Deserialize, 2),
            (Untyped, 1),
            (Free, 2),
            (Reset, 2),
        ],
        St::InitializationMode => &[
            (SetValues, 25),
            (SetInputs, 10),
            (GetValues, 20),
            (Exit, 30),
            (Derivative, 3),
            (GetState, 3),
            (SetState, 2),
            (Untyped, 1),
            (DebugLog, 1),
        ],
        St::StepMode => &[
            (SetInputs, 25),
            (DoStep, 35),
            (GetValues, 15),
            (GetState, 4),
            (SetState, 3),
            (Serialize, 3),
            (Deserialize, 3),
            (FreeState, 2),
            (Replay, 3),
            (Terminate, 1),
            (Reset, 1),
            (Derivative, 5),
            (SetValues, 2),
            (Refused, 2),
            (Untyped, 1),
            (DebugLog, 1),
            (Free, 1),
        ],
        St::StepDiscarded => &[
            (GetValues, 15),
            (SetState, 20),
            (Reset, 15),
            (Terminate, 8),
            (Free, 4),
            (GetState, 4),
            (Serialize, 3),
            (DoStep, 3),
            (SetInputs, 3),
        ],
        St::Terminated => &[
            (GetValues, 15),
            (Reset, 30),
            (Free, 15),
            (GetState, 5),
            (SetState, 8),
            (Serialize, 2),
            (DoStep, 2),
        ],
        St::Error => &[
            (Reset, 30),
            (SetState, 20),
            (GetValues, 15),
            (Free, 10),
            (GetState, 5),
            (Serialize, 3),
            (Deserialize, 3),
            (DoStep, 3),
            (Refused, 2),
            (DebugLog, 2),
        ],
        St::Fatal => &[(Free, 1)],
    }
}

/// The next operation of a sequence.
pub fn next_op(ex: &Exec, rng: &mut Rng) -> Op {
    match next(ex, rng, &ALL_KINDS, weights) {
        Next::Instantiate(slot) => instantiate(slot, rng),
        Next::Stray => stray(ex, rng),
        Next::Call(slot, kind) => {
            let inst = ex.inst_view(slot as usize);
            build(kind, ex, Who::Slot(slot), inst, rng)
        }
    }
}

/// A call on NULL or on memory that is no instance, or one of the instance-free functions.
fn stray(ex: &Exec, rng: &mut Rng) -> Op {
    match rng.below(4) {
        0 => Op::GetVersion,
        1 => Op::InstantiateOther {
            scheduled: rng.chance(0.5),
        },
        k => {
            let who = if k == 2 { Who::Null } else { Who::Garbage };
            build(*rng.pick(&ALL_KINDS), ex, who, None, rng)
        }
    }
}

fn flag(rng: &mut Rng, p: f64) -> u8 {
    u8::from(rng.chance(p))
}

pub fn instantiate(slot: u8, rng: &mut Rng) -> Op {
    let name = instance_name(slot, rng);
    let token = match rng.weighted(&[93, 3, 3, 1]) {
        0 => TokenArg::Own,
        1 => TokenArg::Foreign(rng.below(8) as u8),
        2 => TokenArg::Altered(rng.below(4) as u8),
        _ => TokenArg::Null,
    };
    let res = match rng.weighted(&[85, 5, 6, 4]) {
        0 => ResArg::Valid,
        1 => ResArg::NoSeparator,
        2 => ResArg::Null,
        _ => ResArg::Missing,
    };
    Op::Instantiate(NewInstance {
        slot,
        name,
        token,
        res,
        visible: flag(rng, 0.1),
        logging_on: match rng.weighted(&[50, 45, 5]) {
            0 => 0,
            1 => 1,
            _ => 2,
        },
        event_mode_used: flag(rng, 0.03),
        early_return_allowed: flag(rng, 0.3),
        required: if rng.chance(0.03) {
            1 + rng.below(3) as u8
        } else {
            0
        },
        logger: rng.chance(0.93),
    })
}

fn build(kind: Kind, ex: &Exec, who: Who, inst: Option<&Inst>, rng: &mut Rng) -> Op {
    let fmu = ex.fmu;
    let st = inst.map_or(St::Error, |i| i.st);
    match kind {
        Kind::Enter => enter(who, rng),
        Kind::Exit => Op::ExitInit { who },
        Kind::Terminate => Op::Terminate { who },
        Kind::Reset => Op::Reset { who },
        Kind::Free => Op::FreeInstance { who },
        Kind::DebugLog => Op::SetDebugLogging {
            who,
            cats: categories(fmu.categories.len(), rng),
            on: flag(rng, 0.55),
        },
        Kind::Refused => Op::Refused {
            who,
            which: rng.below(256) as u8,
        },
        Kind::Untyped => Op::Untyped {
            who,
            which: rng.below(256) as u8,
            set: rng.chance(0.5),
            n: if rng.chance(0.5) {
                0
            } else {
                1 + rng.below(3) as u8
            },
        },
        Kind::GetValues => {
            let ty = *rng.pick(&Ty::ALL);
            Op::Get {
                who,
                ty,
                vrs: vr_list(fmu, ty, rng, |_| true),
                extra: extra(rng),
                null: (rng.chance(0.02), rng.chance(0.02)),
            }
        }
        Kind::SetValues => set_values(fmu, who, st, rng),
        Kind::SetInputs => {
            let inputs: Vec<&Var> = fmu
                .vars_of(Ty::Float64)
                .filter(|v| v.causality == Causality::Input)
                .collect();
            if inputs.is_empty() {
                return set_values(fmu, who, st, rng);
            }
            let chosen: Vec<&Var> = if rng.chance(0.6) {
                inputs
            } else {
                vec![*rng.pick(&inputs)]
            };
            Op::Set {
                who,
                vrs: chosen.iter().map(|v| v.vr).collect(),
                values: Values::Float64(chosen.iter().map(|v| input_value(v, rng)).collect()),
                extra: 0,
                null: false,
            }
        }
        Kind::DoStep => {
            let has_stop = inst.is_some_and(|i| i.clock.stop.is_some());
            let (t, h) = step_args(has_stop, rng);
            Op::DoStep {
                who,
                t,
                h,
                no_prior: flag(rng, 0.5),
                null_out: rng.chance(0.02),
            }
        }
        Kind::GetState => Op::GetState {
            who,
            into: dest(inst, rng),
        },
        Kind::SetState => match state_ref(inst, rng) {
            Some(st) => Op::SetState { who, st },
            None => Op::GetState {
                who,
                into: dest(inst, rng),
            },
        },
        Kind::FreeState => Op::FreeState {
            who,
            st: state_ref(inst, rng).unwrap_or(StRef::Null),
            null_arg: rng.chance(0.05),
        },
        Kind::Serialize => match state_ref(inst, rng) {
            Some(st) => Op::Serialize {
                who,
                st,
                buf: rng.below(BUFFER_SLOTS) as u8,
                size: match rng.weighted(&[80, 8, 8, 4]) {
                    0 => SizeArg::Exact,
                    1 => SizeArg::Larger(rng.below(64) as u8),
                    2 => SizeArg::Smaller(rng.below(64) as u8),
                    _ => SizeArg::NullBuffer,
                },
            },
            None => Op::GetState {
                who,
                into: dest(inst, rng),
            },
        },
        Kind::Deserialize => {
            let full: Vec<usize> = (0..BUFFER_SLOTS).filter(|&b| ex.has_buffer(b)).collect();
            if full.is_empty() {
                return Op::GetState {
                    who,
                    into: dest(inst, rng),
                };
            }
            Op::Deserialize {
                who,
                buf: *rng.pick(&full) as u8,
                corrupt: match rng.weighted(&[70, 8, 12, 5, 5]) {
                    0 => Corrupt::None,
                    1 => Corrupt::Truncate(rng.below(256) as u8),
                    2 => Corrupt::Flip(rng.next_u64() as u32),
                    3 => Corrupt::Append(rng.below(256) as u8),
                    _ => Corrupt::Empty,
                },
                into: dest(inst, rng),
            }
        }
        Kind::Derivative => {
            let is_out = |v: &Var| v.causality == Causality::Output;
            let is_in = |v: &Var| v.causality == Causality::Input;
            let unknowns = vr_list(fmu, Ty::Float64, rng, is_out);
            let knowns = vr_list(fmu, Ty::Float64, rng, is_in);
            let seeds = (0..unknowns.len().max(knowns.len()))
                .map(|_| match rng.weighted(&[90, 5, 5]) {
                    0 => rng.range(-2.0, 2.0),
                    1 => 0.0,
                    _ => *rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
                })
                .collect();
            Op::Derivative {
                who,
                adjoint: rng.chance(0.5),
                unknowns,
                knowns,
                seeds,
                bad_len: rng.chance(0.03),
            }
        }
        Kind::Replay => match who {
            Who::Slot(slot) => Op::Replay {
                slot,
                k: 1 + rng.below(6) as u8,
                seed: rng.next_u64(),
                mode: match rng.weighted(&[50, 30, 20]) {
                    0 => ReplayMode::Memory,
                    1 => ReplayMode::Serialized,
                    _ => ReplayMode::FreshInstance,
                },
            },
            _ => Op::GetVersion,
        },
    }
}

/// nValues − nValueReferences: mostly 0 (right), sometimes one more.
fn extra(rng: &mut Rng) -> u8 {
    u8::from(rng.chance(0.03))
}

fn enter(who: Who, rng: &mut Rng) -> Op {
    let (start, stop) = start_and_stop(rng);
    let (tol_defined, tol) = tolerance(rng);
    Op::EnterInit {
        who,
        args: Experiment {
            tol_defined,
            tol,
            start,
            stop_defined: flag(rng, 0.5),
            stop,
        },
    }
}

fn set_values(fmu: &Loaded, who: Who, st: St, rng: &mut Rng) -> Op {
    // Mostly a type that has variables settable in this state.
    let settable_types: Vec<Ty> = Ty::ALL
        .into_iter()
        .filter(|&ty| fmu.vars_of(ty).any(|v| settable(v, st)))
        .collect();
    let ty = if !settable_types.is_empty() && rng.chance(0.9) {
        *rng.pick(&settable_types)
    } else {
        *rng.pick(&Ty::ALL)
    };
    let prefer_settable = rng.chance(0.85);
    let vrs = vr_list(fmu, ty, rng, |v| !prefer_settable || settable(v, st));
    let values = match ty {
        Ty::Float64 => Values::Float64(
            vrs.iter()
                .map(|&r| fmu.var(r, ty).map_or(1.0, |v| real_value(v, rng)))
                .collect(),
        ),
        Ty::Int32 => Values::Int32(
            vrs.iter()
                .map(|&r| fmu.var(r, ty).map_or(1, |v| integer_value(v, rng)))
                .collect(),
        ),
        Ty::Int64 => Values::Int64(
            vrs.iter()
                .map(|&r| match fmu.var(r, ty) {
                    Some(v) if rng.chance(0.9) => i64::from(integer_value(v, rng)),
                    _ => *rng.pick(&[i64::MIN, i64::MAX, 1 << 40, -(1 << 33)]),
                })
                .collect(),
        ),
        Ty::Boolean => Values::Boolean(
            vrs.iter()
                .map(|_| match rng.weighted(&[45, 45, 10]) {
                    0 => 0,
                    1 => 1,
                    _ => *rng.pick(&[2, 255]),
                })
                .collect(),
        ),
        Ty::String => Values::String(
            vrs.iter()
                .map(|&r| string_value(fmu, fmu.var(r, ty), rng))
                .collect(),
        ),
    };
    Op::Set {
        who,
        vrs,
        values,
        extra: extra(rng),
        null: rng.chance(0.02),
    }
}
