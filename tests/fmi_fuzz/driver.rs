//! What the FMI 2.0 fuzzer (`tests/fmi_fuzz/`) and the FMI 3.0 fuzzer (`tests/fmi3_fuzz/`)
//! share: the configuration from the environment, the worker threads and their sequences,
//! shrinking a failing sequence (delta debugging), the report. Each fuzzer supplies its
//! loaded FMU, its operations, their executor with the oracles, and its generator
//! ([`Fuzzed`]).

use super::rng::{derive, Rng};
use std::collections::BTreeSet;
use std::sync::Mutex;
use std::time::{Duration, Instant};

const DEFAULT_SEED: u64 = 20_261_217;
const DEFAULT_CALLS: u64 = 100_000;
/// Distinct failures collected per FMU before the run stops.
const MAX_FAILURES: usize = 8;
const SHRINK_BUDGET: Duration = Duration::from_secs(20);

/// A violated oracle: which, in which function, and what happened.
#[derive(Debug, Clone)]
pub struct Failure {
    pub oracle: &'static str,
    pub function: &'static str,
    pub detail: String,
}

impl Failure {
    /// Failures with the same signature are the same finding (for shrinking and reporting).
    pub fn signature(&self) -> String {
        format!("{} ({})", self.oracle, self.function)
    }
}

/// An operation's outcome: its value, or the first violated oracle.
pub type R<T = ()> = Result<T, Failure>;

/// The failure of `oracle` in `function`.
pub fn fail<T>(oracle: &'static str, function: &'static str, detail: String) -> R<T> {
    Err(Failure {
        oracle,
        function,
        detail,
    })
}

/// Calls per (function, status, state before the call).
pub type Stats = std::collections::BTreeMap<(&'static str, i32, &'static str), u64>;

/// The executor of one sequence: makes the calls of each operation and checks the oracles.
pub trait Sequence {
    type Op;
    fn run(&mut self, op: &Self::Op) -> Result<(), Failure>;
    /// The end of a sequence: frees what is left, through the checked path.
    fn finish(&mut self) -> Result<(), Failure>;
    fn take_trace(&mut self) -> Vec<String>;
    fn calls(&self) -> u64;
    fn take_stats(&mut self) -> Option<Stats>;
}

/// One fuzzer: an FMU as it sees it, its operations, executor and generator.
pub trait Fuzzed: Sync {
    type Op: Clone;
    type Exec<'a>: Sequence<Op = Self::Op>
    where
        Self: 'a;
    /// The test binary (for the line that reproduces a failure).
    const TEST: &'static str;
    fn id(&self) -> &str;
    /// A fresh executor: `trace` records a line per call (for the report), `echo` prints
    /// them as they are made, `stats` counts calls.
    fn exec(&self, trace: bool, echo: bool, stats: bool) -> Self::Exec<'_>;
    fn next_op(ex: &Self::Exec<'_>, rng: &mut Rng) -> Self::Op;
    /// Simpler variants of one operation, most reducing first.
    fn simplifications(op: &Self::Op) -> Vec<Self::Op>;
    fn status_name(status: i32) -> String;
}

pub struct Config {
    pub calls: u64,
    pub seed: u64,
    pub fmu: Option<String>,
    pub episode: Option<u64>,
    pub trace: bool,
    pub stats: bool,
    pub threads: u64,
}

fn env_u64(name: &str) -> Option<u64> {
    let text = std::env::var(name).ok()?;
    let t = text.trim().replace('_', "");
    let parsed = match t.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16).ok(),
        None => t.parse::<u64>().ok().or_else(|| {
            // 1e7 and the like.
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x >= 0.0)
                .map(|x| x as u64)
        }),
    };
    Some(parsed.unwrap_or_else(|| panic!("{name}={text:?} is not a number")))
}

fn flag(name: &str) -> bool {
    std::env::var(name).is_ok_and(|v| v != "0" && !v.is_empty())
}

pub fn config() -> Config {
    Config {
        calls: env_u64("FUZZ_CALLS").unwrap_or(DEFAULT_CALLS),
        seed: env_u64("FUZZ_SEED").unwrap_or(DEFAULT_SEED),
        fmu: std::env::var("FUZZ_FMU").ok().filter(|s| !s.is_empty()),
        episode: env_u64("FUZZ_EPISODE"),
        trace: flag("FUZZ_TRACE"),
        stats: flag("FUZZ_STATS"),
        threads: env_u64("FUZZ_THREADS").unwrap_or(2).max(1),
    }
}

/// One generated sequence: its operations, its first failure (with the index of the
/// failing operation) and the number of calls made.
fn generated<F: Fuzzed>(
    fmu: &F,
    seed: u64,
    cfg: &Config,
    stats: &mut Stats,
) -> (Vec<F::Op>, Option<(usize, Failure)>, u64) {
    let mut rng = Rng::new(seed);
    let len = 10 + rng.below(400);
    let mut ex = fmu.exec(false, cfg.trace, cfg.stats);
    let mut ops = Vec::with_capacity(len);
    let mut failure = None;
    for _ in 0..len {
        let op = F::next_op(&ex, &mut rng);
        ops.push(op.clone());
        if let Err(f) = ex.run(&op) {
            failure = Some((ops.len() - 1, f));
            break;
        }
    }
    if failure.is_none() {
        failure = ex.finish().err().map(|f| (ops.len(), f));
    }
    for (k, n) in ex.take_stats().unwrap_or_default() {
        *stats.entry(k).or_default() += n;
    }
    let calls = ex.calls();
    (ops, failure, calls)
}

/// The first failure of `ops` run from scratch (and the end-of-sequence cleanup): the index
/// of the failing operation (`ops.len()` for the cleanup) and the failure; the trace of the
/// calls made when `trace` is set.
pub fn run_ops<F: Fuzzed>(
    fmu: &F,
    ops: &[F::Op],
    trace: bool,
) -> (Option<(usize, Failure)>, Vec<String>) {
    let mut ex = fmu.exec(trace, false, false);
    let mut first = None;
    for (k, op) in ops.iter().enumerate() {
        if let Err(f) = ex.run(op) {
            first = Some((k, f));
            break;
        }
    }
    if first.is_none() {
        if let Err(f) = ex.finish() {
            first = Some((ops.len(), f));
        }
    }
    let lines = ex.take_trace();
    (first, lines)
}

pub struct Shrunk<Op> {
    pub ops: Vec<Op>,
    pub runs: usize,
    /// Whether the unshrunk sequence failed again the same way when re-run.
    pub reproduced: bool,
}

/// Delta debugging: drop chunks of operations (halves, quarters, … single operations),
/// re-run from fresh instances, keep the shorter sequence whenever it still fails with the
/// same signature; then make single operations simpler.
pub fn shrink<F: Fuzzed>(
    fmu: &F,
    ops: Vec<F::Op>,
    signature: &str,
    budget: Duration,
) -> Shrunk<F::Op> {
    let start = Instant::now();
    let runs = std::cell::Cell::new(0usize);
    let fails = |cand: &[F::Op]| -> Option<usize> {
        runs.set(runs.get() + 1);
        match run_ops(fmu, cand, false).0 {
            Some((k, f)) if f.signature() == signature => Some(k),
            _ => None,
        }
    };
    let mut cur = ops;
    let Some(k) = fails(&cur) else {
        return Shrunk {
            ops: cur,
            runs: runs.get(),
            reproduced: false,
        };
    };
    // Nothing after the failing operation matters.
    cur.truncate(k + 1);
    let mut n = 2usize;
    while cur.len() >= 2 && start.elapsed() < budget {
        let chunk = cur.len().div_ceil(n);
        let mut reduced = false;
        let mut i = 0;
        while i < cur.len() && start.elapsed() < budget {
            let mut cand = cur[..i].to_vec();
            cand.extend_from_slice(&cur[(i + chunk).min(cur.len())..]);
            if let Some(k) = fails(&cand) {
                cand.truncate(k + 1);
                cur = cand;
                reduced = true;
                break;
            }
            i += chunk;
        }
        if reduced {
            n = n.saturating_sub(1).max(2);
        } else if chunk == 1 {
            break;
        } else {
            n = (n * 2).min(cur.len());
        }
    }
    let mut changed = true;
    while changed && start.elapsed() < budget {
        changed = false;
        for i in 0..cur.len() {
            for simpler in F::simplifications(&cur[i]) {
                let mut cand = cur.clone();
                cand[i] = simpler;
                if let Some(k) = fails(&cand) {
                    cand.truncate(k + 1);
                    cur = cand;
                    changed = true;
                    break;
                }
            }
            if changed || start.elapsed() >= budget {
                break;
            }
        }
    }
    Shrunk {
        ops: cur,
        runs: runs.get(),
        reproduced: true,
    }
}

/// The same list without element `k`, for every `k` (first halves, for long lists).
pub fn fewer<T: Clone>(items: &[T]) -> Vec<Vec<T>> {
    let n = items.len();
    let mut out = Vec::new();
    if n >= 4 {
        out.push(items[..n / 2].to_vec());
        out.push(items[n / 2..].to_vec());
    }
    if n >= 2 {
        out.extend((0..n).map(|k| [&items[..k], &items[k + 1..]].concat()));
    }
    out
}

fn report<F: Fuzzed>(
    fmu: &F,
    cfg: &Config,
    episode: u64,
    failure: &Failure,
    ops: Vec<F::Op>,
) -> String {
    let total = ops.len();
    let signature = failure.signature();
    let shrunk = shrink(fmu, ops, &signature, SHRINK_BUDGET);
    let (again, trace) = run_ops(fmu, &shrunk.ops, true);
    let mut text = format!(
        "\n{}: {}: {}\n  reproduce: FUZZ_SEED={} FUZZ_FMU={} FUZZ_EPISODE={episode} cargo test --release --test {} -- --nocapture\n",
        fmu.id(),
        signature,
        failure.detail,
        cfg.seed,
        fmu.id(),
        F::TEST
    );
    if !shrunk.reproduced {
        text.push_str("  (the sequence did not fail again when re-run from scratch: not shrunk)\n");
    }
    if let Some((_, f)) = &again {
        if f.detail != failure.detail {
            text.push_str(&format!("  in the minimal sequence: {}\n", f.detail));
        }
    }
    text.push_str(&format!(
        "  minimal call sequence ({} of {total} operations, {} re-runs; `->` the returned status):\n",
        shrunk.ops.len(),
        shrunk.runs
    ));
    for line in trace {
        text.push_str("    ");
        text.push_str(&line);
        text.push('\n');
    }
    text
}

/// What the threads of one FMU's run share.
#[derive(Default)]
struct Findings {
    seen: BTreeSet<String>,
    reports: Vec<String>,
    stats: Stats,
    calls: u64,
    sequences: u64,
}

/// The sequences of one thread: episodes `first`, `first + step`, … until `budget` calls.
fn worker<F: Fuzzed>(
    fmu: &F,
    cfg: &Config,
    first: u64,
    step: u64,
    budget: u64,
    out: &Mutex<Findings>,
) {
    let fmu_seed = derive(cfg.seed, fmu.id());
    let mut stats = Stats::new();
    let (mut calls, mut sequences) = (0u64, 0u64);
    let mut episode = first;
    loop {
        let seed = derive(fmu_seed, &episode.to_string());
        let (ops, failure, n) = generated(fmu, seed, cfg, &mut stats);
        calls += n;
        sequences += 1;
        if let Some((_, f)) = failure {
            let new = lock(out).seen.insert(f.signature());
            if new {
                let r = report(fmu, cfg, episode, &f, ops);
                eprintln!("{r}");
                lock(out).reports.push(r);
            }
        }
        episode += step;
        let full = lock(out).reports.len() >= MAX_FAILURES;
        if cfg.episode.is_some() || calls >= budget || full {
            break;
        }
    }
    let mut o = lock(out);
    o.calls += calls;
    o.sequences += sequences;
    for (k, n) in stats {
        *o.stats.entry(k).or_default() += n;
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Fuzzes the FMU `id` (loaded by `load` unless `FUZZ_FMU` names another one) and fails with
/// the reports of every distinct failure.
pub fn fuzz<F: Fuzzed>(id: &str, load: impl FnOnce(&str) -> F) {
    let cfg = config();
    if cfg.fmu.as_deref().is_some_and(|f| f != id) {
        eprintln!(
            "{}: {id}: skipped (FUZZ_FMU={})",
            F::TEST,
            cfg.fmu.as_deref().unwrap_or("")
        );
        return;
    }
    let fmu = load(id);
    let start = Instant::now();
    let out = Mutex::new(Findings::default());
    match cfg.episode {
        Some(e) => worker(&fmu, &cfg, e, 1, 0, &out),
        None => {
            // Instances of one library in several threads at once (docs/fmi.md: no global
            // mutable state); each thread's episodes and budget are fixed, so the run is
            // the same every time.
            let threads = cfg.threads;
            let budget = cfg.calls.div_ceil(threads);
            std::thread::scope(|s| {
                for k in 0..threads {
                    let (fmu, cfg, out) = (&fmu, &cfg, &out);
                    s.spawn(move || worker(fmu, cfg, k, threads, budget, out));
                }
            });
        }
    }
    let out = out.into_inner().unwrap_or_else(|e| e.into_inner());
    let secs = start.elapsed().as_secs_f64();
    if cfg.stats {
        eprintln!(
            "{}: {id}: calls per function, returned status and state before the call:",
            F::TEST
        );
        for ((f, status, state), n) in &out.stats {
            eprintln!("  {f:32} {:12} {state:20} {n:>9}", F::status_name(*status));
        }
    }
    eprintln!(
        "{}: {id}: {} calls in {} sequences, {secs:.2} s ({:.0} calls/s), seed {}",
        F::TEST,
        out.calls,
        out.sequences,
        out.calls as f64 / secs.max(1e-9),
        cfg.seed
    );
    assert!(
        out.reports.is_empty(),
        "{id}: {} distinct failures:\n{}",
        out.reports.len(),
        out.reports.join("\n")
    );
}
