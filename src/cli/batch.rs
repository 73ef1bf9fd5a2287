//! `terrafmu batch`: many runs of one scenario, each with some of its numbers replaced, the
//! FMUs loaded once. Requests are JSON lines on stdin, one summary per line on stdout, in
//! the order read; the campaign tools drive it (docs/campaigns.md).

use super::run::{fmu_dir, scenario_from, summary_json, Engine};
use crate::sim::overrides::{current_values, with_overrides};
use crate::sim::system_ssp::FmuBatch;
use crate::sim::System;
use std::io::{BufRead, Write};
use std::path::PathBuf;

/// Run a scenario once per request line. A request is `{"sample": N, "set": {"PATH": x, …}}`
/// (paths as in the scenario file: `rover.mass`, `soil.cohesion`, `terrain.1.soil.cohesion`,
/// `grade_deg`, …); the answer `{"sample": N, "status": "ok", "summary": {…}}` (the summary
/// of `terrafmu run --json`) or `{"sample": N, "status": "failed", "reason": "…"}` when the
/// sample's scenario is invalid or its run fails. A line that is not a request ends the batch
/// with an error.
#[derive(clap::Args, Debug)]
pub struct BatchArgs {
    /// Scenario file (TOML, see scenarios/); default: the built-in slope ramp
    pub scenario: Option<PathBuf>,
    /// Run open loop (constant torque `open_loop_torque`) instead of with the controller
    #[arg(long)]
    pub open_loop: bool,
    /// `fmu`: our FMUs in our master; `direct`: the pure-Rust closed loop
    #[arg(long, value_enum, default_value_t = Engine::Fmu)]
    pub engine: Engine,
    /// Directory with the system's FMUs (engine fmu; default as for `terrafmu run`)
    #[arg(long)]
    pub fmus: Option<PathBuf>,
    /// Communication step h (s)
    #[arg(long)]
    pub step: Option<f64>,
    /// Run nothing: print the scenario's current value at each of these comma-separated
    /// paths as one JSON object (in the paths' units), or fail naming the first bad path
    #[arg(long, value_delimiter = ',')]
    pub check_paths: Option<Vec<String>>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Request {
    sample: u64,
    #[serde(default)]
    set: serde_json::Map<String, serde_json::Value>,
}

pub fn run(args: BatchArgs) -> Result<(), String> {
    let base = scenario_from(args.scenario.as_deref(), None, None, args.step)?;
    if let Some(paths) = &args.check_paths {
        let values = current_values(&base, paths).map_err(|e| e.to_string())?;
        let object: serde_json::Map<String, serde_json::Value> = paths
            .iter()
            .cloned()
            .zip(values.into_iter().map(Into::into))
            .collect();
        println!("{}", serde_json::Value::Object(object));
        return Ok(());
    }
    let controlled = !args.open_loop;
    let mut fmus = match args.engine {
        Engine::Fmu => Some(
            FmuBatch::new(&fmu_dir(args.fmus.as_deref())?, controlled)
                .map_err(|e| e.to_string())?,
        ),
        Engine::Direct => None,
    };
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    for (n, line) in stdin.lock().lines().enumerate() {
        let line = line.map_err(|e| format!("stdin: {e}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let req: Request = serde_json::from_str(&line)
            .map_err(|e| format!("stdin line {}: not a batch request: {e}", n + 1))?;
        let mut set = Vec::with_capacity(req.set.len());
        for (path, v) in &req.set {
            let x = v
                .as_f64()
                .ok_or_else(|| format!("stdin line {}: {path} = {v}: not a number", n + 1))?;
            set.push((path.clone(), x));
        }
        let outcome = with_overrides(&base, &set)
            .map_err(|e| e.to_string())
            .and_then(|scenario| {
                match fmus.as_mut() {
                    Some(batch) => batch.run(&scenario, |_| ()),
                    None => System::new(&scenario, controlled).and_then(|s| s.run(|_| ())),
                }
                .map_err(|e| e.to_string())
            });
        let answer = match outcome {
            Ok(run) => format!(
                "{{\"sample\":{},\"status\":\"ok\",\"summary\":{}}}",
                req.sample,
                summary_json(&run.summary)
            ),
            Err(reason) => serde_json::json!({
                "sample": req.sample, "status": "failed", "reason": reason
            })
            .to_string(),
        };
        writeln!(out, "{answer}")
            .and_then(|()| out.flush())
            .map_err(|e| format!("stdout: {e}"))?;
    }
    Ok(())
}
