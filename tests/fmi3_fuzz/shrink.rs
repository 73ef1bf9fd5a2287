//! Simpler variants of one FMI 3.0 operation, for the shrinking of `driver::shrink`.

use super::driver::fewer;
use super::ops::{NameArg, NewInstance, Op, Values};

/// Simpler variants of one operation, most reducing first.
pub fn simplifications(op: &Op) -> Vec<Op> {
    match op {
        Op::Set {
            who,
            vrs,
            values,
            extra,
            null,
        } => {
            let keep = |idx: &[usize]| -> Op {
                let pick = |v: &[u32]| idx.iter().map(|&i| v[i]).collect();
                fn sub<T: Clone>(x: &[T], idx: &[usize]) -> Vec<T> {
                    idx.iter().map(|&i| x[i].clone()).collect()
                }
                let values = match values {
                    Values::Float64(x) => Values::Float64(sub(x, idx)),
                    Values::Int32(x) => Values::Int32(sub(x, idx)),
                    Values::Int64(x) => Values::Int64(sub(x, idx)),
                    Values::Boolean(x) => Values::Boolean(sub(x, idx)),
                    Values::String(x) => Values::String(sub(x, idx)),
                };
                Op::Set {
                    who: *who,
                    vrs: pick(vrs),
                    values,
                    extra: *extra,
                    null: *null,
                }
            };
            let all: Vec<usize> = (0..vrs.len()).collect();
            fewer(&all).iter().map(|idx| keep(idx)).collect()
        }
        Op::Get {
            who,
            ty,
            vrs,
            extra,
            null,
        } => fewer(vrs)
            .into_iter()
            .map(|vrs| Op::Get {
                who: *who,
                ty: *ty,
                vrs,
                extra: *extra,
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
