//! Each fuzzer as the driver runs it: the FMU as its `abi` loads it, the operations of its
//! `ops`, run by its `exec`, drawn by its `gen`, simplified by its `shrink`.

use super::driver::Fuzzed;
use super::{abi, exec, gen, model, ops, rng, shrink};

impl Fuzzed for abi::Loaded {
    type Op = ops::Op;
    type Exec<'a> = exec::Exec<'a>;
    const TEST: &'static str = model::VERSION.test;

    fn id(&self) -> &str {
        &self.id
    }

    fn exec(&self, trace: bool, echo: bool, stats: bool) -> exec::Exec<'_> {
        let ex = exec::Exec::new(self).with_echo(echo).with_stats(stats);
        if trace {
            ex.with_trace()
        } else {
            ex
        }
    }

    fn next_op(ex: &exec::Exec<'_>, rng: &mut rng::Rng) -> ops::Op {
        gen::next_op(ex, rng)
    }

    fn simplifications(op: &ops::Op) -> Vec<ops::Op> {
        shrink::simplifications(op)
    }

    fn status_name(status: i32) -> String {
        model::status_name(status)
    }
}
