//! The `terrafmu` command line: argument parsing and printing only. Each subcommand lives in
//! its own file and calls into the library.

mod batch;
mod cosim;
pub mod identify;
mod online;
pub mod optimize;
mod run;
pub mod sweep;
mod system;
pub mod wheel;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "terrafmu",
    version,
    about = "Wheel–soil traction physics, FMUs and offline tools"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Rover + wheels + traction controllers on a scenario: CSV, PNG plot, summary
    Run(run::RunArgs),
    /// Many runs of one scenario with some numbers replaced: JSON lines in, summaries out, the FMUs loaded once
    Batch(batch::BatchArgs),
    /// SSP systems of our FMUs: export a scenario, run a system in our master
    System(system::SystemCmd),
    /// Fixed-step co-simulation of an FMI 2.0 or 3.0 CS FMU with CSV inputs and outputs
    Cosim(cosim::CosimArgs),
    /// One wheel–soil evaluation (load- or angle-driven)
    Wheel(wheel::WheelCmd),
    /// The paper's Figs. 5–11: curves over slip 0 → 1 as CSV + PNG
    Sweep(sweep::SweepCmd),
    /// Fit the closed form's soil parameters to measured rows (bounded least squares)
    Identify(identify::IdentifyArgs),
    /// Multiobjective wheel design by NSGA-II over the closed form (or a test problem)
    Optimize(optimize::OptimizeArgs),
    /// The online stage's study: scenarios × setpoint fixed / adaptive / oracle × noise seeds, figures and plots
    Online(online::OnlineArgs),
}

/// The command tree as parsed: every value-taking option accepts negative numbers
/// (`--x -3` as well as `--x=-3`), and a missing subcommand is an error (one line) rather
/// than a help page on stderr.
fn command() -> clap::Command {
    fn adjust(cmd: clap::Command) -> clap::Command {
        let cmd = cmd.mut_args(|a| {
            if a.get_action().takes_values() {
                a.allow_negative_numbers(true)
            } else {
                a
            }
        });
        let cmd = if cmd.has_subcommands() {
            cmd.arg_required_else_help(false)
        } else {
            cmd
        };
        cmd.mut_subcommands(adjust)
    }
    adjust(Cli::command())
}

/// The subcommand path named on the command line, e.g. `terrafmu system run`.
fn command_path(cmd: &clap::Command, args: &[std::ffi::OsString]) -> String {
    let mut path = vec![cmd.get_name().to_string()];
    let mut at = cmd;
    for a in args {
        let Some(sub) = a.to_str().and_then(|a| at.find_subcommand(a)) else {
            continue;
        };
        path.push(sub.get_name().to_string());
        at = sub;
        if !at.has_subcommands() {
            break;
        }
    }
    path.join(" ")
}

/// A clap error as one line (without the `terrafmu: error: ` prefix): the message with its
/// continuation lines joined, clap's tips in parentheses, and where the usage is.
fn clap_error_line(e: &clap::Error, path: &str) -> String {
    let text = e.render().to_string();
    let mut message: Vec<&str> = Vec::new();
    let mut tips: Vec<&str> = Vec::new();
    let mut in_usage = false;
    for line in text.lines().map(str::trim) {
        if line.is_empty() {
            in_usage = false;
        } else if line.starts_with("Usage:") {
            in_usage = true;
        } else if let Some(tip) = line.strip_prefix("tip:") {
            tips.push(tip.trim());
        } else if !in_usage && !line.starts_with("For more information") {
            message.push(line.strip_prefix("error:").map_or(line, str::trim));
        }
    }
    let mut out = match message.split_first() {
        Some((first, [])) => first.to_string(),
        Some((first, rest)) => format!("{first} {}", rest.join(", ")),
        None => format!("{:?}", e.kind()),
    };
    if !tips.is_empty() {
        out.push_str(&format!(" ({})", tips.join("; ")));
    }
    out.push_str(&format!("; see '{path} --help'"));
    out
}

/// A message as one line: a multi-line one (a TOML parser's, with its source excerpt) keeps
/// its text lines joined by "; " and drops the excerpt (`  |`, `2 | name = 3`, `  |   ^`).
fn one_line(msg: &str) -> String {
    let excerpt = |l: &str| {
        l.starts_with('|')
            || l.split_once(" |")
                .is_some_and(|(n, _)| n.chars().all(|c| c.is_ascii_digit()))
    };
    msg.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !excerpt(l))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Entry point of the binary: errors become one line `terrafmu: error: …` on stderr and
/// exit code 1 (clap's usage errors too: its default is several lines and code 2);
/// `--help` and `--version` print as usual and exit 0.
pub fn main() -> ExitCode {
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let cmd = command();
    let parsed = cmd
        .clone()
        .try_get_matches_from(&args)
        .and_then(|mut m| Cli::from_arg_matches_mut(&mut m));
    let cli = match parsed {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            let path = command_path(&cmd, args.get(1..).unwrap_or_default());
            eprintln!("terrafmu: error: {}", clap_error_line(&e, &path));
            return ExitCode::FAILURE;
        }
    };
    let result: Result<(), String> = match cli.command {
        Command::Wheel(cmd) => wheel::run(cmd),
        Command::Sweep(cmd) => sweep::run(cmd),
        Command::Run(args) => run::run(args),
        Command::Batch(args) => batch::run(args),
        Command::System(cmd) => system::run(cmd),
        Command::Cosim(args) => cosim::run(args),
        Command::Identify(a) => identify::run(a),
        Command::Optimize(a) => optimize::run_cli(a),
        Command::Online(a) => online::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("terrafmu: error: {}", one_line(&msg));
            ExitCode::FAILURE
        }
    }
}
