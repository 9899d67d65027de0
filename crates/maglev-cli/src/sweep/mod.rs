//! `maglev sweep`: run a grid of scenarios in parallel and tabulate every run's summary;
//! `maglev sweep merge`: join the partial tables of `--shard` runs.
//!
//! The table is written in grid order whatever the thread count: every run is single-threaded
//! and deterministic, finished rows are appended to a scratch file in the order they complete,
//! and the table is written from it in grid order at the end. No run's time series stays in
//! memory: per run only its row's offset in the scratch file is kept while the runs go, and, for
//! a complete table, the report's few figures (status, reason, varied values, key metrics).
//!
//! | module | holds |
//! |---|---|
//! | `args` | the command lines of `sweep` and `sweep merge` |
//! | `grid` | `--vary` specs, the grid in row-major order, `--shard I/N` |
//! | `run` | `maglev sweep`: running the grid on a thread pool into a scratch file |
//! | `stats` | `--stats KEY`: mean, standard deviation, 95th percentile and mean PSD over one key |
//! | `merge` | `maglev sweep merge`: checking and joining shards |
//! | `finish` | writing the table, plots, page and `sweep.json`; the printed summary |
//! | `meta` | `sweep.json` and the scenario and grid fingerprints |
//! | `table` | rows and columns of `sweep.csv`: flattened summaries, column order, CSV lines |
//! | `parquet` | `sweep.parquet` with typed columns |
//! | [`points`] | the grid, one point's row and the table, for callers that schedule the runs (the Python package) |
//! | `study` | key metrics, worst point, resonance speeds, sweep plots and `sweep.html` |

mod args;
mod finish;
mod grid;
mod merge;
mod meta;
mod parquet;
pub mod points;
mod run;
mod stats;
mod study;
mod table;

pub use args::{Format, MergeArgs, SweepAction, SweepArgs};
pub(crate) use grid::{first_overlap, float_literal, Grid};
/// A `--vary KEY=SPEC` axis and its values, as `maglev stability --vary` reads them too.
pub use grid::{Axis, Value as AxisValue};
pub use merge::merge;
pub(crate) use meta::FORMAT;
pub use run::sweep;
pub(crate) use run::{reason_of, thread_count};
pub(crate) use stats::{describe, percentile};
pub(crate) use table::{csv_line, one_line};
