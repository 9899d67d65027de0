//! `maglev`: maglev vehicle / flexible guideway dynamic interaction.
//!
//! Exit codes: 0 success; 1 the simulation ran but failed physically (gap closed, levitation
//! lost, current limit, divergence); 2 bad input or usage; 3 `maglev ride --fail-on-criterion`
//! and a ride criterion failed; 130 / 143 stopped by SIGINT / SIGTERM (the unfinished output
//! folder removed, see `output::Staging`).

use maglev_cli::outcome::{Format, Outcome};
use maglev_cli::{
    calibrate, check, commands, optimize, profile_cmd, ride, scenario, stability_cmd, sweep, ScenarioArgs,
};

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

const SWEEP_EXIT_CODES: &str = "Exit codes: 0 the table is complete (runs that failed physically or were invalid are rows with their status and reason); 2 bad input or usage; 130 / 143 stopped by SIGINT / SIGTERM (the unfinished output removed).";
const RUN_EXIT_CODES: &str = "Exit codes: 0 success; 1 the simulation ran but failed physically (gap closed, levitation lost, current limit, divergence); 2 bad input or usage; 130 / 143 stopped by SIGINT / SIGTERM (the unfinished output removed).";
const RIDE_EXIT_CODES: &str = "Exit codes: 0 success; 2 bad input or usage; 3 with --fail-on-criterion, the 0.05 g peak or a PSD criterion failed.";
const INSPECT_EXIT_CODES: &str = "Exit codes: 0 success (the scenario is valid, even with warnings); 2 bad input or usage (an invalid scenario, or an unstable levitation loop without --allow-unstable for check).";
const STABILITY_EXIT_CODES: &str = "Exit codes: 0 the analysis is complete, whatever its verdict (stable, marginal or unstable: see the output); 2 bad input or usage (nothing written); 130 / 143 stopped by SIGINT / SIGTERM (the unfinished output removed).";
const OPTIMIZE_EXIT_CODES: &str = "Exit codes: 0 a feasible best point was found (evaluations whose runs failed are infeasible rows); 1 no evaluation was feasible (the least infeasible point is reported and written); 2 bad input or usage (nothing written); 130 / 143 stopped by SIGINT / SIGTERM (the unfinished output removed).";
const PROFILE_EXIT_CODES: &str = "Exit codes: 0 success; 2 bad input or usage; 130 / 143 stopped by SIGINT / SIGTERM (the unfinished output removed).";
const CALIBRATE_EXIT_CODES: &str = "Exit codes: 0 the fit is done (converged or not: see the output); 2 bad input or usage, or a point that could not be evaluated (nothing written); 130 / 143 stopped by SIGINT / SIGTERM (the unfinished output removed).";
const EXIT_CODES: &str = "Exit codes: 0 success; 1 the simulation ran but failed physically (gap closed, levitation lost, current limit, divergence); 2 bad input or usage; 3 `maglev ride --fail-on-criterion` and the 0.05 g peak or a PSD criterion failed; 130 / 143 stopped by SIGINT / SIGTERM (the unfinished output removed).";

#[derive(Parser)]
#[command(name = "maglev", version, about = "Maglev vehicle / flexible guideway dynamic interaction simulator", after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate the scenario; write the time series, summary.json, psd.csv, figures (SVG, PNG)
    /// and report.html into --out.
    #[command(after_help = RUN_EXIT_CODES)]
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
        /// No progress bar (it is shown only when stderr is a terminal).
        #[arg(long)]
        quiet: bool,
        /// Time-series file format: timeseries.csv, timeseries.parquet or both.
        #[arg(long, value_enum, default_value = "csv")]
        format: Format,
    },
    /// Ride quality of an acceleration record (m/s2) in a CSV file: peak against 0.05 g, RMS,
    /// Welch PSD, ISO 2631-1 weighted RMS, Sperling index, PSD limit curves.
    #[command(after_help = RIDE_EXIT_CODES)]
    Ride(ride::RideArgs),
    /// Natural frequencies of the guideway (and of the vehicle, for a maglev).
    #[command(after_help = INSPECT_EXIT_CODES)]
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
    /// Run a grid of scenarios (--vary KEY=SPEC ...) in parallel; write sweep.csv, plots,
    /// sweep.html and sweep.json into --out. `maglev sweep merge DIR...` joins --shard tables.
    #[command(
        after_help = SWEEP_EXIT_CODES,
        args_conflicts_with_subcommands = true,
        subcommand_negates_reqs = true
    )]
    Sweep {
        #[command(subcommand)]
        action: Option<sweep::SweepAction>,
        #[command(flatten)]
        args: sweep::SweepArgs,
    },
    /// Search scenario parameters (--param KEY=LO:HI) for the least --objective metric,
    /// reduced over the --case runs, under --constraint limits; write optimize.csv, best.toml,
    /// the convergence figure, the start/ and best/ runs and optimize.html into --out.
    #[command(after_help = OPTIMIZE_EXIT_CODES)]
    Optimize(optimize::OptimizeArgs),
    /// Validate a scenario without running it; print the derived figures (masses, static loads,
    /// levitation stiffness and damping, natural frequencies, time step against them, stability),
    /// the defaults filled in and the warnings. Exit 0 if valid (even with warnings), 2 if not.
    #[command(after_help = INSPECT_EXIT_CODES)]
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
    /// Write the levitation surface a run would use into --out: profile.csv (position, left,
    /// right, slopes), the profile figure with the supports, and for a random irregularity its
    /// realised PSD against the target (profile_psd.csv and figure).
    #[command(after_help = PROFILE_EXIT_CODES)]
    Profile(profile_cmd::ProfileArgs),
    /// Linear stability of the vehicle levitated at rest: vehicle, coils, controllers (delays as
    /// Padé approximants) and the guideway modes linearised about the static equilibrium at a
    /// position; the least stable eigenvalues (growth rate, frequency, damping ratio, shares of
    /// vehicle, guideway and electrical states) and the verdict. Over --positions a map (CSV and
    /// figures) naming the worst position; with --vary a root locus.
    #[command(after_help = STABILITY_EXIT_CODES)]
    Stability(stability_cmd::StabilityArgs),
    /// Fit scenario values (--param KEY=LO:HI) to measured figures (--target NAME=VALUE[:WEIGHT]:
    /// vehicle and guideway modes, static figures, summary metrics) by least squares; write the
    /// fitted values, residuals, sensitivities and identifiability (calibrate.json), every
    /// evaluation (calibrate.csv) and the calibrated scenario (calibrated.toml) into --out.
    // The text is also the --help text, where `[:WEIGHT]` is literal, not a link.
    #[allow(rustdoc::broken_intra_doc_links)]
    #[command(after_help = CALIBRATE_EXIT_CODES)]
    Calibrate(calibrate::CalibrateArgs),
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
            format,
        } => commands::run(&scenario, out, force, allow_unstable, quiet, format),
        Command::Ride(args) => ride::ride(&args),
        Command::Modes {
            scenario,
            json,
            shapes,
        } => commands::modes(&scenario, json, shapes),
        Command::Sweep { action, args } => match action {
            Some(sweep::SweepAction::Merge(m)) => sweep::merge(&m),
            None => sweep::sweep(&args),
        },
        Command::Optimize(args) => optimize::optimize(&args),
        Command::Check {
            scenario,
            json,
            allow_unstable,
        } => check::check(&scenario, json, allow_unstable),
        Command::Profile(args) => profile_cmd::profile(&args),
        Command::Stability(args) => stability_cmd::stability(&args),
        Command::Calibrate(args) => calibrate::calibrate(&args),
        Command::Keys => {
            print!("{}", scenario::keys_markdown());
            Ok(Outcome::Ok)
        }
    };
    match result {
        Ok(Outcome::Ok) => ExitCode::SUCCESS,
        Ok(Outcome::PhysicalFailure) => ExitCode::from(1),
        Ok(Outcome::CriterionFailed) => ExitCode::from(ride::EXIT_CRITERION_FAILED),
        Err(e) => {
            let msg = format!("{e:#}");
            eprintln!("error: {}", msg.trim_end());
            ExitCode::from(2)
        }
    }
}
