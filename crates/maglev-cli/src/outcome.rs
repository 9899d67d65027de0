//! How a command ended, and which time-series files a run writes: shared by every command.

/// How a command ended when it did not fail on input.
pub enum Outcome {
    /// Success.
    Ok,
    /// The simulation ran but failed physically.
    PhysicalFailure,
    /// `maglev ride --fail-on-criterion`: a ride criterion failed.
    CriterionFailed,
}

/// Which time-series files `maglev run` writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// `timeseries.csv` only.
    #[default]
    Csv,
    /// `timeseries.parquet` only.
    Parquet,
    /// Both.
    Both,
}
