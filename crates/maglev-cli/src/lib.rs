//! File formats and commands of the `maglev` CLI: scenario TOML, output files, subcommands.
//! The physics is in `maglev-core`; this crate only reads, writes and prints.
//!
//! Modules, from the leaves up (each uses only those above it):
//!
//! | module | holds |
//! |---|---|
//! | [`outcome`], [`input`], [`output`], [`parquet_file`], [`progress`] | how commands end; bounded reading; result folders and CSV/JSON; Parquet; progress bars |
//! | [`ride`] | ride settings and limit curves, acceleration records, `maglev ride` |
//! | [`scenario`] | scenario TOML to the library's input, and the key reference |
//! | [`limits`] | the estimate of a run's memory and output, and the refusal of what exceeds the limits |
//! | [`plots`], [`report`] | figures and `report.html` |
//! | [`commands`], [`check`], [`sweep`], [`optimize`], [`profile_cmd`], [`stability_cmd`] | `maglev run`, `modes`, `check`, `sweep`, `optimize`, `profile`, `stability` |
//! | [`calibrate`] | `maglev calibrate`: scenario values fitted to targets by least squares |

pub mod calibrate;
pub mod check;
pub mod commands;
pub mod input;
pub mod limits;
pub mod optimize;
pub mod outcome;
pub mod output;
pub mod parquet_file;
pub mod plots;
pub mod profile_cmd;
pub mod progress;
pub mod report;
pub mod ride;
pub mod scenario;
pub mod stability_cmd;
pub mod sweep;

use std::path::PathBuf;

/// Options that pick and override a scenario.
#[derive(clap::Args, Clone)]
pub struct ScenarioArgs {
    /// Scenario file (TOML); without it the built-in ODU scenario (scenarios/odu.toml) is used.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Override a scenario key: KEY.PATH=VALUE with VALUE a TOML literal (repeatable), e.g.
    /// --set 'guideway.spans=[27.0]' --set 'guideway.support="simply_supported"'; `[*]` sets
    /// every entry of an array: --set 'vehicle.springs[*].damping_ratio=0.05'.
    // The text is also the --help text, where `[*]` is literal, not a link.
    #[allow(rustdoc::broken_intra_doc_links)]
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}
