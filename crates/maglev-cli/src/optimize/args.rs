//! The command line of `maglev optimize`.

use super::search::Method;
use crate::ScenarioArgs;
use std::path::PathBuf;

/// How a metric is reduced over the cases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Aggregate {
    /// The worst case: the largest value of the objective and of a `<=` constraint, the
    /// smallest of a `>=` constraint (the objective's smallest with --maximize).
    Worst,
    /// The mean over the cases.
    Mean,
    /// The P-th percentile on the bad side (linear interpolation between cases, as
    /// `maglev sweep --stats` takes its 95th): the P-th of the objective and of a `<=`
    /// constraint, the (100-P)-th of a `>=` constraint.
    Percentile(f64),
}

impl Aggregate {
    /// Parse `worst`, `mean` or `pNN` (0 < NN < 100, e.g. `p95`).
    pub fn parse(s: &str) -> anyhow::Result<Self> {
        let bad =
            || anyhow::anyhow!("--aggregate {s}: expected worst, mean or pNN with 0 < NN < 100 (e.g. p95)");
        Ok(match s.trim() {
            "worst" | "max" => Aggregate::Worst,
            "mean" => Aggregate::Mean,
            p => {
                let n: f64 = p.strip_prefix('p').ok_or_else(bad)?.parse().map_err(|_| bad())?;
                if !(n > 0.0 && n < 100.0) {
                    return Err(bad());
                }
                Aggregate::Percentile(n)
            }
        })
    }
}

/// Options of `maglev optimize`.
#[derive(clap::Args, Clone)]
pub struct OptimizeArgs {
    /// The scenario and its fixed overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// A parameter: KEY=LO:HI, or KEY=LO:HI:log to search it on a log scale (LO > 0). KEY is
    /// any numeric scenario key --set accepts, `[*]` for every entry of an array
    /// ('vehicle.springs[*].damping_ratio=0.01:0.3'); keys joined by `+` take one value
    /// together ('vehicle.springs[0].stiffness+vehicle.springs[1].stiffness=1e6:4e6').
    /// Repeatable. The search starts from the scenario's value (of the first key, the first
    /// entry of `[*]`), clamped to the bounds; from the middle of the range (geometric on a log
    /// scale) for a key the scenario leaves to its default.
    // The text is also the --help text, where `[*]` is literal, not a link.
    #[allow(rustdoc::broken_intra_doc_links)]
    #[arg(long, value_name = "KEY=LO:HI[:log]", required = true)]
    pub param: Vec<String>,
    /// The metric to minimise: a column of `maglev sweep`'s table (a run's summary.json
    /// flattened), e.g. max_abs_body_accel (m/s2), ride.weighted_rms_wk (ISO 2631-1 a_w,
    /// m/s2), ride.sperling_vertical (Sperling Wz), ride.peak_ratio (peak over 0.05 g),
    /// min_gap (m), max_gap (m), midspan_max_deflection.2 (m), dynamic_amplification.2,
    /// oscillation.amplitude (m). An unknown name is refused with the close ones.
    #[arg(long, value_name = "METRIC", required = true)]
    pub objective: String,
    /// Maximise the objective instead.
    #[arg(long)]
    pub maximize: bool,
    /// A constraint METRIC<=VALUE or METRIC>=VALUE on a metric aggregated over the cases
    /// (repeatable), e.g. 'min_gap>=0.008'. A point that breaks one, or whose run fails
    /// (gap closed, levitation lost), is infeasible: feasible points beat infeasible ones,
    /// which are ranked by their total violation (each relative to its limit).
    #[arg(long, value_name = "METRIC<=VALUE")]
    pub constraint: Vec<String>,
    /// The cases every evaluation runs: KEY=SPEC as `maglev sweep --vary` takes it
    /// ('motion.speed=10:30:5', 'guideway.irregularity.seed=1:20:1', linked keys joined by
    /// `;`); repeatable, the cases are their product.
    #[arg(long, value_name = "KEY=SPEC")]
    pub case: Vec<String>,
    /// How the objective and the constraints are reduced over the cases: worst, mean or pNN
    /// (a percentile on the bad side, e.g. p95).
    #[arg(long, value_name = "HOW", default_value = "worst")]
    pub aggregate: String,
    /// The searching method.
    #[arg(long, value_enum, default_value_t = Method::NelderMead)]
    pub method: Method,
    /// Most evaluations (each runs every case).
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub budget: usize,
    /// Seed of the random numbers (particle swarm).
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Runs in parallel (default: RAYON_NUM_THREADS if set, else one per core); the result
    /// does not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Output folder (default: `<scenario name>-optimize`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace an existing output folder even if it does not hold a previous result.
    #[arg(long)]
    pub force: bool,
    /// Evaluate points whose linearised levitation loop is unstable (otherwise they are
    /// infeasible).
    #[arg(long)]
    pub allow_unstable: bool,
    /// No summary on stdout.
    #[arg(long)]
    pub quiet: bool,
}
