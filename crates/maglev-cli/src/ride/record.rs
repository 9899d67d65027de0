//! Acceleration records: CSV files streamed row by row, and the body acceleration of a run.

use super::settings::excerpt;
use crate::input::{RowBound, RowTooLong, MAX_RECORD_ROWS, MAX_ROW_BYTES};
use anyhow::{anyhow, Context, Result};
use maglev_core::model::Quantity;
use maglev_core::ride::compact_number;
use maglev_core::simulation::Record;
use std::path::Path;

/// Largest relative deviation of a time step from the mean step for a record to count as
/// evenly sampled (0.1 %: the PSD error of such jitter is negligible).
pub const TIME_STEP_TOLERANCE: f64 = 1e-3;

/// An evenly sampled signal read from a file or a record.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// Samples (m/s^2).
    pub values: Vec<f64>,
    /// Sample rate (Hz).
    pub fs: f64,
    /// How the sample rate was found (for the report).
    pub rate_source: String,
}

/// Sample rate (1 / mean step) of strictly increasing times (s) whose every step lies within
/// [`TIME_STEP_TOLERANCE`] of the median step. On failure returns the index of the offending
/// sample (the first whose step is off: the median is not moved by one glitch, as the mean
/// would be) and the reason.
pub fn sample_rate_from_times(t: &[f64]) -> std::result::Result<f64, (usize, String)> {
    if let Some(i) = t.iter().position(|x| !x.is_finite()) {
        return Err((i, format!("time {} is not a finite number", compact_number(t[i]))));
    }
    for i in 1..t.len() {
        if t[i] <= t[i - 1] {
            return Err((
                i,
                format!(
                    "time {} s is not after the previous sample's {} s; time must increase",
                    compact_number(t[i]),
                    compact_number(t[i - 1])
                ),
            ));
        }
    }
    if t.len() < 2 {
        return Err((0, "one sample: at least 2 are needed".into()));
    }
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let middle = steps.len() / 2;
    let median = *steps.select_nth_unstable_by(middle, f64::total_cmp).1;
    drop(steps);
    for i in 1..t.len() {
        let step = t[i] - t[i - 1];
        if (step - median).abs() > TIME_STEP_TOLERANCE * median {
            return Err((
                i,
                format!(
                    "time {} s is not evenly spaced: step {} s differs from the median step {} s by more than {} %; resample the record, or pass --rate HZ to ignore the time column",
                    compact_number(t[i]),
                    compact_number(step),
                    compact_number(median),
                    TIME_STEP_TOLERANCE * 100.0
                ),
            ));
        }
    }
    Ok((t.len() - 1) as f64 / (t[t.len() - 1] - t[0]))
}

/// Line numbers of the rows of a file, stored only where they stop following one another
/// (comment or blank lines, quoted line breaks), so that millions of rows cost nothing.
#[derive(Debug, Default)]
pub(crate) struct RowLines {
    /// `(row index, line)` of every row whose line is not the previous row's line + 1.
    pub(crate) breaks: Vec<(usize, u64)>,
    rows: usize,
}

impl RowLines {
    pub(crate) fn push(&mut self, line: u64) {
        if self.rows == 0 || self.line(self.rows - 1) + 1 != line {
            self.breaks.push((self.rows, line));
        }
        self.rows += 1;
    }

    /// Line of row `row` (1-based lines, as the CSV reader counts them).
    pub(crate) fn line(&self, row: usize) -> u64 {
        let at = self.breaks.partition_point(|&(r, _)| r <= row);
        self.breaks
            .get(at.wrapping_sub(1))
            .map_or(0, |&(r, line)| line + (row - r) as u64)
    }
}

/// Positions (1-based) of `name` among the header's columns.
fn column_positions(headers: &csv::StringRecord, name: &str) -> Vec<usize> {
    headers
        .iter()
        .enumerate()
        .filter(|(_, h)| *h == name)
        .map(|(i, _)| i + 1)
        .collect()
}

/// The single position (0-based) of column `name`, `None` if absent; an error naming every
/// position when the header has it more than once (which one to read would be a guess).
fn unique_column(headers: &csv::StringRecord, name: &str, file: &str) -> Result<Option<usize>> {
    let at = column_positions(headers, name);
    match at.as_slice() {
        [] => Ok(None),
        [one] => Ok(Some(one - 1)),
        [init @ .., last] => Err(anyhow!(
            "{file}: the header names column `{name}` {} times (columns {} and {last}); rename the copies so that the column to read is unambiguous",
            at.len(),
            init.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
        )),
    }
}

/// Reads column `column` of a CSV file of accelerations (m/s^2); the sample rate is `rate`
/// (Hz) when given (any `time` column is then ignored), else it comes from a `time` column
/// (s), which must be evenly spaced. Lines starting with `#` are comments. The file is
/// streamed row by row: at most [`MAX_RECORD_ROWS`] rows of at most [`MAX_ROW_BYTES`].
pub fn read_signal(path: &Path, column: &str, rate: Option<f64>) -> Result<Signal> {
    let file = path.display().to_string();
    let opened = std::fs::File::open(path).with_context(|| format!("cannot read {file}"))?;
    read_signal_from(opened, &file, column, rate, MAX_RECORD_ROWS)
}

/// [`read_signal`] of the CSV text `input`, named `file` in messages, with at most
/// `max_rows` data rows.
pub(crate) fn read_signal_from(
    input: impl std::io::Read,
    file: &str,
    column: &str,
    rate: Option<f64>,
    max_rows: usize,
) -> Result<Signal> {
    if let Some(r) = rate {
        if !(r.is_finite() && r > 0.0) {
            return Err(anyhow!(
                "--rate must be a positive number of Hz, got {}",
                compact_number(r)
            ));
        }
    }
    let (bounded, rows_done) = RowBound::new(input, MAX_ROW_BYTES);
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(bounded);
    let headers = reader.headers().map_err(|e| csv_error(file, e, 1))?.clone();
    rows_done.next_row();
    if headers.is_empty() || headers.iter().all(str::is_empty) {
        return Err(anyhow!(
            "{file}: empty file; expected a header line naming the columns"
        ));
    }
    let header_line = headers.position().map_or(1, |p| p.line());
    let value_col = unique_column(&headers, column, file)?.ok_or_else(|| {
        anyhow!(
            "{file}: no column `{column}`; the columns are: {}",
            headers.iter().collect::<Vec<_>>().join(", ")
        )
    })?;
    let time_col = match rate {
        Some(_) => None,
        None => Some(unique_column(&headers, "time", file)?.ok_or_else(|| {
            anyhow!("{file}: no `time` column; pass --rate HZ for evenly sampled data without one")
        })?),
    };
    let mut values = Vec::new();
    let mut times = Vec::new();
    let mut lines = RowLines::default();
    let mut rec = csv::StringRecord::new();
    loop {
        let next_line = rec.position().map_or(header_line, |p| p.line()) + 1;
        if !reader
            .read_record(&mut rec)
            .map_err(|e| csv_error(file, e, next_line))?
        {
            break;
        }
        rows_done.next_row();
        if values.len() == max_rows {
            return Err(anyhow!(
                "{file}:{}: more than {max_rows} rows, the limit of maglev ride ({MAX_RECORD_ROWS} rows are 10 hours at 1 kHz); split or decimate the record",
                rec.position().map_or(0, |p| p.line())
            ));
        }
        let line = rec.position().map_or(0, |p| p.line());
        let get = |c: usize| -> Result<f64> {
            let name = &headers[c];
            let field = rec.get(c).unwrap_or("");
            let v: f64 = field.parse().map_err(|_| {
                anyhow!(
                    "{file}:{line}: column {name} (column {}): `{}` is not a number",
                    c + 1,
                    excerpt(field)
                )
            })?;
            if !v.is_finite() {
                return Err(anyhow!(
                    "{file}:{line}: column {name} (column {}): `{}` is not finite; remove or interpolate NaN/infinite samples",
                    c + 1,
                    excerpt(field)
                ));
            }
            Ok(v)
        };
        values.push(get(value_col)?);
        if let Some(tc) = time_col {
            times.push(get(tc)?);
        }
        lines.push(line);
    }
    drop(reader);
    if values.len() < 2 {
        return Err(anyhow!(
            "{file}: column {column} has {} sample{}; at least 2 are needed",
            values.len(),
            if values.len() == 1 { "" } else { "s" }
        ));
    }
    let (fs, rate_source) = match rate {
        Some(r) => (r, format!("--rate {} Hz", compact_number(r))),
        None => {
            let fs = sample_rate_from_times(&times).map_err(|(i, why)| {
                anyhow!(
                    "{file}:{}: column time (column {}): {why}",
                    lines.line(i),
                    time_col.unwrap_or(0) + 1
                )
            })?;
            (fs, "time column".to_string())
        }
    };
    Ok(Signal {
        values,
        fs,
        rate_source,
    })
}

/// A CSV reading error as a message naming the file and line; `line` is the line the reader
/// was about to read, for errors that carry no position (a row too long).
fn csv_error(file: &str, e: csv::Error, line: u64) -> anyhow::Error {
    match e.kind() {
        csv::ErrorKind::Io(io) if io.get_ref().is_some_and(|inner| inner.is::<RowTooLong>()) => {
            anyhow!("{file}:{line}: {io}")
        }
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => anyhow!(
            "{file}:{}: {len} fields, but the header has {expected_len}",
            pos.as_ref().map_or(0, |p| p.line())
        ),
        csv::ErrorKind::Utf8 { pos, .. } => anyhow!(
            "{file}:{}: not valid UTF-8 text",
            pos.as_ref().map_or(0, |p| p.line())
        ),
        _ => anyhow!("{file}: {e}"),
    }
}

/// The body acceleration of a run record as an evenly sampled signal, or `None` when the
/// vehicle has no body (moving forces). A failed run may end with one extra row at the
/// failure instant, off the output grid: it is left out.
pub fn run_signal(rec: &Record) -> Option<std::result::Result<Signal, String>> {
    run_signal_of(rec, 0)
}

/// [`run_signal`] of body `body` (from 0): car `body + 1` of a train.
pub fn run_signal_of(rec: &Record, body: usize) -> Option<std::result::Result<Signal, String>> {
    let mut accel = rec.column_of(Quantity::BodyAccel, body)?;
    let time = rec.column_of(Quantity::Time, 0).unwrap_or_default();
    let mut n = accel.len().min(time.len());
    if n >= 3 {
        let dt = time[1] - time[0];
        if ((time[n - 1] - time[n - 2]) - dt).abs() > TIME_STEP_TOLERANCE * dt {
            n -= 1;
        }
    }
    accel.truncate(n);
    Some(
        sample_rate_from_times(&time[..n])
            .map(|fs| Signal {
                values: accel,
                fs,
                rate_source: "output interval of the run".into(),
            })
            .map_err(|(i, why)| format!("body_accel record, sample {i}: {why}")),
    )
}
