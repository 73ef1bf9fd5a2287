//! Simpler variants of one FMI 2.0 operation, for the shrinking of `driver::shrink`.

use super::driver::fewer;
use super::ops::{NameArg, NewInstance, Op, Values};

/// Simpler variants of one operation, most reducing first.
pub fn simplifications(op: &Op) -> Vec<Op> {
    match op {
        Op::Set {
            who,
            vrs,
            values,
            null,
        } => {
            let keep = |idx: &[usize]| -> Op {
                let pick = |v: &[u32]| idx.iter().map(|&i| v[i]).collect();
                let values = match values {
                    Values::Real(x) => Values::Real(idx.iter().map(|&i| x[i]).collect()),
                    Values::Integer(x) => Values::Integer(idx.iter().map(|&i| x[i]).collect()),
                    Values::Boolean(x) => Values::Boolean(idx.iter().map(|&i| x[i]).collect()),
                    Values::String(x) => {
                        Values::String(idx.iter().map(|&i| x[i].clone()).collect())
                    }
                };
                Op::Set {
                    who: *who,
                    vrs: pick(vrs),
                    values,
                    null: *null,
                }
            };
            let all: Vec<usize> = (0..vrs.len()).collect();
            fewer(&all).iter().map(|idx| keep(idx)).collect()
        }
        Op::Get { who, ty, vrs, null } => fewer(vrs)
            .into_iter()
            .map(|vrs| Op::Get {
                who: *who,
                ty: *ty,
                vrs,
                null: *null,
            })
            .collect(),
        Op::Instantiate(args) => {
            let plain = NameArg::Plain(format!("fuzz{}", args.slot));
            let mut out = Vec::new();
            if args.name != plain && matches!(&args.name, NameArg::Plain(t) if t.trim().len() > 1) {
                out.push(Op::Instantiate(NewInstance {
                    name: plain,
                    ..args.clone()
                }));
            }
            if args.logging_on != 0 {
                out.push(Op::Instantiate(NewInstance {
                    logging_on: 0,
                    ..args.clone()
                }));
            }
            out
        }
        Op::Replay {
            slot,
            k,
            seed,
            mode,
        } if *k > 1 => (1..*k)
            .map(|k| Op::Replay {
                slot: *slot,
                k,
                seed: *seed,
                mode: *mode,
            })
            .collect(),
        _ => Vec::new(),
    }
}
