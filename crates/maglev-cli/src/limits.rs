//! Resource guards: what a run will hold in memory and write, estimated from the scenario
//! before anything the size of the run is allocated ([`RunEstimate`]), and the refusal of a run
//! that exceeds the limits (exit 2, naming the figures and the keys to change).
//!
//! Limits: memory [`DEFAULT_MEMORY_LIMIT`] (4 GiB), output [`DEFAULT_OUTPUT_LIMIT`] (20 GiB),
//! overridden by the environment variables [`MEMORY_VAR`] and [`OUTPUT_VAR`] (bytes, or with a
//! unit: `8GiB`, `500MB`, `2T`), for a machine with more memory or disk.

use crate::outcome::Format;
use crate::output::stream::figure_rows;
use crate::parquet_file::ROWS_PER_GROUP;
use crate::scenario::{Loaded, ScenarioErrors};
use anyhow::{anyhow, Result};
use maglev_core::model::RunEstimate;
use maglev_core::scenario::Scenario;
use maglev_core::vehicle::Vehicle;
use serde_json::{json, Value};

/// Memory a run may use by default (B): 4 GiB.
pub const DEFAULT_MEMORY_LIMIT: f64 = 4.0 * GIB;

/// Bytes a run may write by default (B): 20 GiB.
pub const DEFAULT_OUTPUT_LIMIT: f64 = 20.0 * GIB;

/// Environment variable that overrides the memory limit.
pub const MEMORY_VAR: &str = "MAGLEV_MAX_MEMORY";

/// Environment variable that overrides the output limit.
pub const OUTPUT_VAR: &str = "MAGLEV_MAX_OUTPUT";

/// Bytes of `report.html`, the figures and `psd.csv` besides what grows with the spans (B):
/// the shipped scenarios write 1 to 3 MB of them.
const EXTRAS_BYTES: f64 = 4e6;

/// Bytes of the report and figures per span (its table row, its line of the deflection
/// figure in the SVG, PNG and the report's copies) (B).
const EXTRAS_PER_SPAN: f64 = 2e3;

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Where a run's rows go, which decides what it keeps in memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keep {
    /// Every row is kept in memory (`Simulation::run`, a sweep's point).
    Record,
    /// Rows stream to disk as they are computed (`maglev run`); memory holds the model, the
    /// time and body acceleration of every row (for the ride), the figures' bounded copy and
    /// one Parquet row group.
    Streamed,
}

/// The sizes of one run and the limits they are held to.
#[derive(Debug, Clone, Copy)]
pub struct Sizes {
    /// The library's estimate.
    pub estimate: RunEstimate,
    /// Peak memory of the run (B).
    pub memory: f64,
    /// Bytes written (B): the time series in the chosen formats, the summary, report and figures.
    pub output: f64,
    /// Memory limit (B).
    pub memory_limit: f64,
    /// Output limit (B).
    pub output_limit: f64,
    /// What the run keeps in memory.
    pub keep: Keep,
}

impl Sizes {
    /// The sizes of a run of `scenario` writing `format` (`None`: no time series written, as a
    /// sweep without `--keep-series`; `Some(Csv)` for a sweep's kept series), keeping `keep`.
    pub fn of(scenario: &Scenario, format: Option<Format>, keep: Keep) -> Result<Self> {
        let e = RunEstimate::of(scenario, ROWS_PER_GROUP);
        let row = e.columns as f64 * 8.0;
        let kept = match keep {
            Keep::Record => e.record_bytes,
            Keep::Streamed => {
                // Time and body acceleration every row, the figures' copy, one row group.
                let ride = match scenario.vehicle {
                    Vehicle::MovingForce(_) => 0.0,
                    _ => 16.0 * e.rows,
                };
                let figure_rows = figure_rows(e.rows.min(usize::MAX as f64) as usize, e.columns) as f64;
                let group = match format {
                    Some(Format::Parquet | Format::Both) => e.rows.min(ROWS_PER_GROUP as f64) * row,
                    _ => 0.0,
                };
                ride + figure_rows * row + group
            }
        };
        let memory = e.build_bytes.max(e.model_bytes + kept);
        let series = match format {
            None => 0.0,
            Some(Format::Csv) => e.csv_bytes,
            Some(Format::Parquet) => e.parquet_bytes,
            Some(Format::Both) => e.csv_bytes + e.parquet_bytes,
        };
        let extras = EXTRAS_BYTES + EXTRAS_PER_SPAN * e.span_columns as f64;
        Ok(Self {
            estimate: e,
            memory,
            output: series + extras,
            memory_limit: limit(MEMORY_VAR, DEFAULT_MEMORY_LIMIT)?,
            output_limit: limit(OUTPUT_VAR, DEFAULT_OUTPUT_LIMIT)?,
            keep,
        })
    }

    /// Why the run cannot be made within the limits, as a `(keys, reason)` problem; `None` when
    /// it can. A figure that is not finite (an infinite duration) exceeds every limit.
    pub fn refusal(&self) -> Option<(String, String)> {
        let e = &self.estimate;
        let over_memory = self.memory.is_nan() || self.memory > self.memory_limit;
        let over_output = self.output.is_nan() || self.output > self.output_limit;
        if !over_memory && !over_output {
            return None;
        }
        let mut parts = Vec::new();
        if over_memory {
            let what = if e.build_bytes >= self.memory {
                format!(
                    "building the guideway's largest beam ({} degrees of freedom, a dense eigenproblem) takes {}",
                    e.largest_beam_dofs,
                    bytes(e.build_bytes)
                )
            } else if self.keep == Keep::Record {
                format!(
                    "{} in memory ({} rows x {} columns x 8 bytes = {}, the model {})",
                    bytes(self.memory),
                    count(e.rows),
                    e.columns,
                    bytes(e.record_bytes),
                    bytes(e.model_bytes)
                )
            } else {
                format!(
                    "{} in memory ({} rows x 16 bytes of time and body acceleration for the ride assessment, the figures' copy and the model {})",
                    bytes(self.memory),
                    count(e.rows),
                    bytes(e.model_bytes)
                )
            };
            parts.push(format!(
                "the run needs about {what}, over the memory limit of {} ({MEMORY_VAR})",
                bytes(self.memory_limit)
            ));
        }
        if over_output {
            parts.push(format!(
                "it would write about {} ({} rows x {} columns, {} spans), over the output limit of {} ({OUTPUT_VAR})",
                bytes(self.output),
                count(e.rows),
                e.columns,
                e.span_columns,
                bytes(self.output_limit)
            ));
        }
        let keys = if e.build_bytes >= self.memory && over_memory && !over_output {
            "guideway.spans / guideway.elements_per_span / guideway.support"
        } else {
            "run.duration / run.output_interval / guideway.spans"
        };
        let advice = if keys.starts_with("run.") {
            "shorten run.duration, lengthen run.output_interval or use fewer guideway.spans"
        } else {
            "use fewer guideway.spans or guideway.elements_per_span in one continuous beam, or guideway.support = \"simply_supported\""
        };
        Some((
            keys.to_string(),
            format!("{}; {advice} (or raise the limit)", parts.join("; ")),
        ))
    }

    /// The refusal as the error of a command (exit 2), naming `source`.
    pub fn check(&self, source: &str) -> Result<()> {
        match self.refusal() {
            None => Ok(()),
            Some(problem) => Err(ScenarioErrors {
                source: source.into(),
                problems: vec![problem],
            }
            .into()),
        }
    }

    /// The figures as JSON (`maglev check --json`), bytes as numbers.
    pub fn json(&self) -> Value {
        let e = &self.estimate;
        json!({
            "rows": e.rows,
            "columns": e.columns,
            "memory_bytes": self.memory.round(),
            "memory_limit_bytes": self.memory_limit,
            "model_bytes": e.model_bytes.round(),
            "record_bytes": e.record_bytes,
            "csv_bytes": e.csv_bytes.round(),
            "parquet_bytes": e.parquet_bytes.round(),
            "output_bytes": self.output.round(),
            "output_limit_bytes": self.output_limit,
        })
    }

    /// The figures in words, on one line.
    pub fn words(&self) -> String {
        let e = &self.estimate;
        format!(
            "memory about {} (limit {}), output about {} (limit {}): timeseries.csv {}, timeseries.parquet {}",
            bytes(self.memory),
            bytes(self.memory_limit),
            bytes(self.output),
            bytes(self.output_limit),
            bytes(e.csv_bytes),
            bytes(e.parquet_bytes)
        )
    }
}

/// The sizes of `maglev run` of `loaded` writing `format`, refused (exit 2) beyond the limits.
pub fn guard_run(loaded: &Loaded, format: Format, keep: Keep) -> Result<Sizes> {
    let s = Sizes::of(&loaded.scenario, Some(format), keep)?;
    s.check(&loaded.source)?;
    Ok(s)
}

/// A limit from the environment variable `var`, else `default` (B).
fn limit(var: &str, default: f64) -> Result<f64> {
    match std::env::var(var) {
        Ok(text) => parse_bytes(&text).ok_or_else(|| {
            anyhow!("environment variable {var}={text:?}: not a size in bytes (e.g. 8GiB, 500MB, 2000000000)")
        }),
        Err(_) => Ok(default),
    }
}

/// `8GiB`, `8 GB`, `8G` (= GiB), `500MB`, `1e9`: bytes; `None` for anything else.
pub fn parse_bytes(text: &str) -> Option<f64> {
    let t = text.trim();
    let split = t
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let n: f64 = number.trim().parse().ok()?;
    let k = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kib" => 1024.0,
        "m" | "mib" => 1024.0 * 1024.0,
        "g" | "gib" => GIB,
        "t" | "tib" => 1024.0 * GIB,
        "kb" => 1e3,
        "mb" => 1e6,
        "gb" => 1e9,
        "tb" => 1e12,
        _ => return None,
    };
    (n.is_finite() && n >= 0.0).then_some(n * k)
}

/// `32.0 GiB`, `512 kiB`, `12 B`; `unbounded` for a figure that is not finite.
pub fn bytes(b: f64) -> String {
    if !b.is_finite() {
        return "an unbounded amount".into();
    }
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b.max(0.0);
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{v:.0} B")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// A count of rows: `995,000,001`, or `1.0e30` beyond what reads as digits.
fn count(n: f64) -> String {
    if n.is_nan() || n >= 1e15 {
        return format!("{n:.1e}");
    }
    let s = format!("{n:.0}");
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_units() {
        assert_eq!(parse_bytes("1000"), Some(1000.0));
        assert_eq!(parse_bytes("1e9"), Some(1e9));
        assert_eq!(parse_bytes("8GiB"), Some(8.0 * GIB));
        assert_eq!(parse_bytes("8 G"), Some(8.0 * GIB));
        assert_eq!(parse_bytes("500MB"), Some(5e8));
        assert_eq!(parse_bytes("2t"), Some(2.0 * 1024.0 * GIB));
        for bad in ["", "lots", "-1", "5 parsecs", "inf"] {
            assert_eq!(parse_bytes(bad), None, "{bad}");
        }
    }

    #[test]
    fn figures_read_as_words() {
        assert_eq!(bytes(12.0), "12 B");
        assert_eq!(bytes(32.0 * GIB), "32.0 GiB");
        assert_eq!(bytes(f64::INFINITY), "an unbounded amount");
        assert_eq!(count(995_000_001.0), "995,000,001");
        assert_eq!(count(12.0), "12");
        assert_eq!(count(1e30), "1.0e30");
    }
}
