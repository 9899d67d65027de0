//! What a complete table shows: key metrics against the first varied key (SVG plots, one line
//! per value of the other keys), the worst grid point, and for speed studies the resonance
//! speeds the guideway predicts.
//!
//! Metrics. [`METRICS`](metrics::METRICS) lists, in order, what is plotted and tabulated in `sweep.html`: peak
//! body acceleration, ISO 2631-1 weighted RMS, Sperling index, RMS acceleration, the worst
//! PSD / limit ratio over the limit curves, minimum and maximum air gap (mm), the largest
//! dynamic amplification factor and mid-span deflection (mm) over the spans. A metric the
//! table has no column for, or whose value is the same in every `ok` run, is not plotted (the
//! page names the constant ones with their value); every column stays in `sweep.csv`.
//!
//! Resonance speeds. A vehicle crossing spans of length L excites the guideway at the
//! span-passing frequency v/L and its harmonics; a row of loads (magnets, or moving forces) at
//! pitch d excites it at v/d; a single load crossing a span of length L meets k half-periods
//! of the fundamental mode in its crossing time L/v. Mode n (natural frequency f_n) resonates
//! when:
//!
//! - span passing: v = f_n L / k (more than one span, or more than one load point);
//! - load spacing: v = f_n d / k (more than one load point);
//! - moving load: v = 2 f_1 L / k (a single load point: one moving force, a sprung mass);
//!
//! for k = 1..=[`HARMONICS`](resonance::HARMONICS) and the [`MODES`](resonance::MODES) lowest distinct guideway frequencies. For a
//! moving force on a simply supported span the k = 1 moving-load speed is the critical speed,
//! Fryba's alpha = v / (2 f_1 L) = 1, and k = 2 is alpha = 0.5.
//!
//! | module | holds |
//! |---|---|
//! | `metrics` | [`METRICS`](metrics::METRICS) and the columns of a table each is read from |
//! | `resonance` | the [`Basis`] of resonance speeds, the speeds that apply, their plot marks |
//! | `report` | the worst point and the resonance speeds, for `sweep.json` and the terminal |
//! | `figures` | the sweep plots |
//! | `page` | `sweep.html` |
//! | `stats_view` | the statistics of `--stats` on the page and in plots |

mod figures;
mod metrics;
mod page;
mod report;
mod resonance;
mod stats_view;
#[cfg(test)]
mod tests;

pub use report::Report;
pub use resonance::Basis;

use super::table::{Status, TableRow};
use metrics::Metric;

/// The key of speed studies.
const SPEED: &str = "motion.speed";

/// One run as the report needs it.
struct Point {
    run: usize,
    status: Status,
    reason: String,
    axes: Vec<String>,
    /// Value of each metric, in the metric's unit.
    values: Vec<Option<f64>>,
}

/// The key metrics of every run, gathered while the table is written.
pub struct Study {
    axes: Vec<String>,
    metrics: Vec<Metric>,
    points: Vec<Point>,
}

/// Whether values differ by more than rounding (relative 1e-9): a metric that does not is
/// constant over the grid.
fn varies(values: &[f64]) -> bool {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    hi - lo > 1e-9 * hi.abs().max(lo.abs())
}

impl Study {
    /// A study of a table with these columns (`header`), plotted against the varied `axes`: the
    /// metrics of [`METRICS`](metrics::METRICS) the table has columns for.
    pub fn new(header: &[String], axes: &[String]) -> Self {
        Self {
            axes: axes.to_vec(),
            metrics: metrics::select(header),
            points: Vec::new(),
        }
    }

    /// Take one row (in grid order).
    pub fn add(&mut self, row: &TableRow, status: Status) {
        let num = |c: &str| row.get(c).parse::<f64>().ok().filter(|v| v.is_finite());
        let values = self
            .metrics
            .iter()
            .map(|m| {
                m.columns
                    .iter()
                    .filter_map(|c| num(c))
                    .max_by(f64::total_cmp)
                    .map(|v| v * m.spec.scale)
            })
            .collect();
        self.points.push(Point {
            run: row.run,
            status,
            reason: row.get(super::table::REASON).to_string(),
            axes: self.axes.iter().map(|a| row.get(a).to_string()).collect(),
            values,
        });
    }

    /// Values of metric `m` over the `ok` runs.
    fn ok_values(&self, m: usize) -> Vec<f64> {
        self.points
            .iter()
            .filter(|p| p.status == Status::Ok)
            .filter_map(|p| p.values[m])
            .collect()
    }

    /// Indices of the metrics that vary over the `ok` runs (plotted and tabulated), and of
    /// those that have the same value in every `ok` run.
    fn split_metrics(&self) -> (Vec<usize>, Vec<usize>) {
        (0..self.metrics.len())
            .filter(|&m| !self.ok_values(m).is_empty())
            .partition(|&m| varies(&self.ok_values(m)))
    }
}

/// `v` to 6 significant digits.
fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (5 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}
