//! The generator: the next operation, drawn with weights that depend on the model state of
//! the instance it goes to (mostly calls that are legal there, so that sequences get deep,
//! with a share of calls that are illegal or have bad arguments), arguments from the
//! modelDescription (valid and invalid value references, values inside and outside the
//! declared ranges, NaN and infinities).

use super::abi::{Loaded, Ty, Var};
use super::draw::*;
use super::exec::{Exec, Inst};
use super::model::{settable, St};
use super::ops::*;
use super::rng::Rng;
use terrafmu::master::model_description::Causality;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Setup,
    Enter,
    Exit,
    Terminate,
    Reset,
    Free,
    Cancel,
    DebugLog,
    GetValues,
    SetValues,
    SetInputs,
    DoStep,
    GetState,
    SetState,
    FreeState,
    StateSize,
    Serialize,
    Deserialize,
    Directional,
    InputDerivatives,
    OutputDerivatives,
    Status,
    Replay,
}

const ALL_KINDS: [Kind; 23] = [
    Kind::Setup,
    Kind::Enter,
    Kind::Exit,
    Kind::Terminate,
    Kind::Reset,
    Kind::Free,
    Kind::Cancel,
    Kind::DebugLog,
    Kind::GetValues,
    Kind::SetValues,
    Kind::SetInputs,
    Kind::DoStep,
    Kind::GetState,
    Kind::SetState,
    Kind::FreeState,
    Kind::StateSize,
    Kind::Serialize,
    Kind::Deserialize,
    Kind::Directional,
    Kind::InputDerivatives,
    Kind::OutputDerivatives,
    Kind::Status,
    Kind::Replay,
];

/// Weights per state: (kind, weight).
fn weights(st: St) -> &'static [(Kind, u32)] {
    use Kind::*;
    match st {
        St::Instantiated => &[
            (Setup, 20),
            (SetValues, 25),
            (SetInputs, 5),
            (Enter, 25),
            (DebugLog, 4),
            (GetState, 4),
            (SetState, 2),
            (Serialize, 2),
            (Deserialize, 2),
            (Free, 2),
            (Reset, 2),
        ],
        St::InitializationMode => &[
            (SetValues, 25),
            (SetInputs, 10),
            (GetValues, 20),
            (Exit, 30),
            (Directional, 3),
            (GetState, 3),
            (SetState, 2),
            (DebugLog, 1),
        ],
        St::StepComplete => &[
            (SetInputs, 25),
            (DoStep, 35),
            (GetValues, 15),
            (GetState, 4),
            (SetState, 3),
            (Serialize, 3),
            (Deserialize, 3),
            (FreeState, 2),
            (StateSize, 1),
            (Replay, 3),
            (Terminate, 1),
            (Reset, 1),
            (Directional, 4),
            (Status, 4),
            (SetValues, 2),
            (DebugLog, 1),
            (InputDerivatives, 1),
            (OutputDerivatives, 1),
            (Free, 1),
        ],
        St::StepFailed => &[
            (GetValues, 15),
            (SetState, 20),
            (Reset, 15),
            (Terminate, 8),
            (Status, 8),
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
            (Status, 8),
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
            (Status, 3),
            (DebugLog, 2),
        ],
        St::StepInProgress | St::StepCanceled | St::Fatal => &[(Free, 1)],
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
        0 => Op::GetTypesPlatform,
        1 => Op::GetVersion,
        k => {
            let who = if k == 2 { Who::Null } else { Who::Garbage };
            build(*rng.pick(&ALL_KINDS), ex, who, None, rng)
        }
    }
}

pub fn instantiate(slot: u8, rng: &mut Rng) -> Op {
    let name = instance_name(slot, rng);
    let guid = match rng.weighted(&[93, 3, 3, 1]) {
        0 => GuidArg::Own,
        1 => GuidArg::Foreign(rng.below(8) as u8),
        2 => GuidArg::Altered(rng.below(4) as u8),
        _ => GuidArg::Null,
    };
    let fmu_type = match rng.weighted(&[96, 2, 2]) {
        0 => 1,
        1 => 0,
        _ => *rng.pick(&[2, -1, 99]),
    };
    let res = match rng.weighted(&[80, 4, 4, 5, 3, 4]) {
        0 => ResArg::Valid,
        1 => ResArg::Localhost,
        2 => ResArg::SingleSlash,
        3 => ResArg::Null,
        4 => ResArg::Missing,
        _ => ResArg::Bad(rng.below(4) as u8),
    };
    let cb = match rng.weighted(&[92, 5, 3]) {
        0 => CbArg::Logger,
        1 => CbArg::NoLogger,
        _ => CbArg::Null,
    };
    Op::Instantiate(NewInstance {
        slot,
        name,
        guid,
        fmu_type,
        res,
        cb,
        visible: i32::from(rng.chance(0.1)),
        logging_on: match rng.weighted(&[50, 40, 10]) {
            0 => 0,
            1 => 1,
            _ => 7,
        },
    })
}

fn build(kind: Kind, ex: &Exec, who: Who, inst: Option<&Inst>, rng: &mut Rng) -> Op {
    let fmu = ex.fmu;
    let st = inst.map_or(St::Error, |i| i.st);
    match kind {
        Kind::Setup => setup(inst, who, rng),
        Kind::Enter => Op::EnterInit { who },
        Kind::Exit => Op::ExitInit { who },
        Kind::Terminate => Op::Terminate { who },
        Kind::Reset => Op::Reset { who },
        Kind::Free => Op::FreeInstance { who },
        Kind::Cancel => Op::CancelStep { who },
        Kind::DebugLog => debug_logging(fmu, who, rng),
        Kind::GetValues => {
            let ty = *rng.pick(&Ty::ALL);
            Op::Get {
                who,
                ty,
                vrs: vr_list(fmu, ty, rng, |_| true),
                null: (rng.chance(0.02), rng.chance(0.02)),
            }
        }
        Kind::SetValues => set_values(fmu, who, st, rng),
        Kind::SetInputs => {
            let inputs: Vec<&Var> = fmu
                .vars_of(Ty::Real)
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
                values: Values::Real(chosen.iter().map(|v| input_value(v, rng)).collect()),
                null: false,
            }
        }
        Kind::DoStep => do_step(inst, who, rng),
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
        Kind::StateSize => match state_ref(inst, rng) {
            Some(st) => Op::StateSize {
                who,
                st,
                null_size: rng.chance(0.05),
            },
            None => Op::GetState {
                who,
                into: dest(inst, rng),
            },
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
                return match state_ref(inst, rng) {
                    Some(st) => Op::Serialize {
                        who,
                        st,
                        buf: rng.below(BUFFER_SLOTS) as u8,
                        size: SizeArg::Exact,
                    },
                    None => Op::GetState {
                        who,
                        into: dest(inst, rng),
                    },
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
        Kind::Directional => {
            let is_out = |v: &Var| v.causality == Causality::Output;
            let is_in = |v: &Var| v.causality == Causality::Input;
            let unknowns = vr_list(fmu, Ty::Real, rng, is_out);
            let knowns = vr_list(fmu, Ty::Real, rng, is_in);
            let seeds = knowns
                .iter()
                .map(|_| match rng.weighted(&[90, 5, 5]) {
                    0 => rng.range(-2.0, 2.0),
                    1 => 0.0,
                    _ => *rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
                })
                .collect();
            Op::DirectionalDerivative {
                who,
                unknowns,
                knowns,
                seeds,
                null_out: rng.chance(0.03),
            }
        }
        Kind::InputDerivatives => {
            let vrs = vr_list(fmu, Ty::Real, rng, |v| v.causality == Causality::Input);
            Op::SetInputDerivatives {
                who,
                orders: vrs.iter().map(|_| 1 + rng.below(2) as i32).collect(),
                values: vrs.iter().map(|_| rng.range(-1.0, 1.0)).collect(),
                vrs,
            }
        }
        Kind::OutputDerivatives => {
            let vrs = vr_list(fmu, Ty::Real, rng, |v| v.causality == Causality::Output);
            Op::GetOutputDerivatives {
                who,
                orders: vrs.iter().map(|_| 1 + rng.below(2) as i32).collect(),
                vrs,
            }
        }
        Kind::Status => Op::Status {
            who,
            which: rng.below(5) as u8,
            kind: if rng.chance(0.85) {
                rng.below(4) as i32
            } else {
                *rng.pick(&[-1, 4, 1000, i32::MIN])
            },
            null_value: rng.chance(0.05),
        },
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

fn setup(inst: Option<&Inst>, who: Who, rng: &mut Rng) -> Op {
    let _ = inst;
    let (start, stop) = start_and_stop(rng);
    let (tol_defined, tol) = tolerance(rng);
    Op::SetupExperiment {
        who,
        args: Experiment {
            tol_defined: i32::from(tol_defined),
            tol,
            start,
            stop_defined: i32::from(rng.chance(0.5)),
            stop,
        },
    }
}

fn debug_logging(fmu: &Loaded, who: Who, rng: &mut Rng) -> Op {
    let cats = categories(fmu.categories.len(), rng);
    Op::SetDebugLogging {
        who,
        on: match rng.weighted(&[45, 50, 5]) {
            0 => 0,
            1 => 1,
            _ => 5,
        },
        cats,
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
        Ty::Real => Values::Real(
            vrs.iter()
                .map(|&r| fmu.var(r, ty).map_or(1.0, |v| real_value(v, rng)))
                .collect(),
        ),
        Ty::Integer => Values::Integer(
            vrs.iter()
                .map(|&r| fmu.var(r, ty).map_or(1, |v| integer_value(v, rng)))
                .collect(),
        ),
        Ty::Boolean => Values::Boolean(
            vrs.iter()
                .map(|_| match rng.weighted(&[45, 45, 10]) {
                    0 => 0,
                    1 => 1,
                    _ => *rng.pick(&[2, -1, 255]),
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
        null: rng.chance(0.02),
    }
}

fn do_step(inst: Option<&Inst>, who: Who, rng: &mut Rng) -> Op {
    let has_stop = inst.is_some_and(|i| i.clock.stop.is_some());
    let (t, h) = step_args(has_stop, rng);
    Op::DoStep {
        who,
        t,
        h,
        no_prior: match rng.weighted(&[50, 48, 2]) {
            0 => 0,
            1 => 1,
            _ => 9,
        },
    }
}
