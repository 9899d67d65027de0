//! The command lines of `maglev sweep` and `maglev sweep merge`.

use crate::ScenarioArgs;
use std::path::PathBuf;

/// Which table files a complete sweep writes.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `sweep.csv`.
    Csv,
    /// `sweep.parquet` (typed columns: numbers as doubles or 64-bit integers, booleans, text).
    Parquet,
    /// `sweep.csv` and `sweep.parquet`.
    Both,
}

/// Options of `maglev sweep`.
#[derive(clap::Args, Clone)]
pub struct SweepArgs {
    /// The scenario and its fixed overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Vary a scenario key (any key --set accepts): KEY=SPEC with SPEC a list of TOML values
    /// `a,b,c` or a range `start:stop:step` (stop included when on the grid). `[*]` in KEY
    /// stands for every entry of an array: 'vehicle.springs[*].damping_ratio=0.025,0.05'.
    /// Keys that move together go in one --vary, joined by `;`, with as many values each:
    /// 'motion.speed=10,20,40; run.duration=10,5.5,3.5' is 3 runs. Repeatable: the grid is the
    /// cartesian product of the --vary, the first varying slowest. The table has one column
    /// per key, named as given.
    // The text is also the --help text, where `[*]` is literal, not a link.
    #[allow(rustdoc::broken_intra_doc_links)]
    #[arg(long, value_name = "KEY=SPEC", required = true)]
    pub vary: Vec<String>,
    /// Output folder (default: `<scenario name>-sweep`, or `...-shard-I-of-N` with --shard).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace an existing output folder even if it does not hold a previous result.
    #[arg(long)]
    pub force: bool,
    /// Runs in parallel (default: RAYON_NUM_THREADS if set, else one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Also keep each run's timeseries.csv and summary.json in `runs/<run>/`.
    #[arg(long)]
    pub keep_series: bool,
    /// Run only the I-th (from 1) of N interleaved parts of the grid (the runs with
    /// run % N == I - 1) and write a partial table for `maglev sweep merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Table format of a complete sweep (a shard's partial table is always CSV).
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// Run grid points whose linearised levitation loop is unstable (otherwise they are
    /// `invalid` rows).
    #[arg(long)]
    pub allow_unstable: bool,
    /// Statistics over one varied key (a Monte Carlo over seeds): for every value of the other
    /// keys, the mean, standard deviation and 95th percentile of every summary metric over
    /// this key's values, and the mean body-acceleration PSD with its ride verdicts
    /// (stats.csv, stats_psd.csv, the page and sweep.json). KEY is a --vary key or its last
    /// part (`seed` for guideway.irregularity.seed). Not with --shard.
    #[arg(long, value_name = "KEY")]
    pub stats: Option<String>,
    /// No progress bar and no summary on stdout.
    #[arg(long)]
    pub quiet: bool,
}

/// Subcommands of `maglev sweep`.
#[derive(clap::Subcommand, Clone)]
pub enum SweepAction {
    /// Join the partial tables of `maglev sweep --shard I/N` into the table one machine would
    /// have written; checks that every run is there once and that all come from one grid.
    #[command(
        after_help = "Exit codes: 0 merged; 2 bad input (inputs from different scenarios or grids, missing or duplicated runs)."
    )]
    Merge(MergeArgs),
}

/// Options of `maglev sweep merge`.
#[derive(clap::Args, Clone)]
pub struct MergeArgs {
    /// Output folders of the shards.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Output folder (default: `<scenario name>-sweep`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace an existing output folder even if it does not hold a previous result.
    #[arg(long)]
    pub force: bool,
    /// Table format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// No summary on stdout.
    #[arg(long)]
    pub quiet: bool,
}
