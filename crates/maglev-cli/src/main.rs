//! `maglev`: maglev vehicle / flexible guideway dynamic interaction.
//!
//! Exit codes: 0 success; 1 the simulation ran but failed physically (gap closed, levitation
//! lost, current limit, divergence); 2 bad input or usage.

use maglev_cli::{check, commands, scenario, ScenarioArgs};

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

const EXIT_CODES: &str = "Exit codes: 0 success; 1 the simulation ran but failed physically (gap closed, levitation lost, current limit, divergence); 2 bad input or usage.";

#[derive(Parser)]
#[command(name = "maglev", version, about = "Maglev vehicle / flexible guideway dynamic interaction simulator", after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate the scenario; write timeseries.csv and summary.json into --out.
    #[command(after_help = EXIT_CODES)]
    Run {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Output folder (default: a folder named after the scenario).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Replace an existing output folder even if it does not hold a previous result.
        #[arg(long)]
        force: bool,
        /// Run even if the linearised levitation loop is unstable (for instability studies).
        #[arg(long)]
        allow_unstable: bool,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
    },
    /// Natural frequencies of the guideway (and of the vehicle, for a maglev).
    #[command(after_help = EXIT_CODES)]
    Modes {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Also write the guideway mode shapes to this CSV file.
        #[arg(long, value_name = "FILE")]
        shapes: Option<PathBuf>,
    },
    /// Validate a scenario without running it; print the derived figures (masses, static loads,
    /// levitation stiffness and damping, natural frequencies, time step against them, stability),
    /// the defaults filled in and the warnings. Exit 0 if valid (even with warnings), 2 if not.
    #[command(after_help = EXIT_CODES)]
    Check {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Print JSON instead of text (also for an invalid scenario: `"valid": false`).
        #[arg(long)]
        json: bool,
        /// Accept an unstable linearised levitation loop (as `run --allow-unstable` does).
        #[arg(long)]
        allow_unstable: bool,
    },
    /// Print the scenario key reference (Markdown).
    Keys,
}

fn main() -> ExitCode {
    // Like other Unix tools, end quietly when the reader of stdout goes away (`maglev modes | head`)
    // instead of panicking on a failed print.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scenario,
            out,
            force,
            allow_unstable,
            quiet,
        } => commands::run(&scenario, out, force, allow_unstable, quiet),
        Command::Modes {
            scenario,
            json,
            shapes,
        } => commands::modes(&scenario, json, shapes),
        Command::Check {
            scenario,
            json,
            allow_unstable,
        } => check::check(&scenario, json, allow_unstable),
        Command::Keys => {
            print!("{}", scenario::keys_markdown());
            Ok(commands::Outcome::Ok)
        }
    };
    match result {
        Ok(commands::Outcome::Ok) => ExitCode::SUCCESS,
        Ok(commands::Outcome::PhysicalFailure) => ExitCode::from(1),
        Err(e) => {
            let msg = format!("{e:#}");
            eprintln!("error: {}", msg.trim_end());
            ExitCode::from(2)
        }
    }
}
