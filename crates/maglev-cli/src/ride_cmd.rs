//! `maglev ride`: ride quality of any acceleration record in a CSV file, and the ride part of
//! `maglev run` (the same assessment of the body acceleration, in `summary.json`, `psd.csv`
//! and the report). Also the file formats around it: acceleration CSV, PSD limit-curve CSV.
//!
//! **Limit-curve file** (`--criterion FILE`, `[[ride.criteria]] file = ...`): CSV with the
//! header `frequency_hz,limit_g2_per_hz` and one vertex per line (f in Hz, one-sided PSD limit
//! in g^2/Hz), frequencies strictly increasing, both positive. Lines starting with `#` are
//! comments; `# name: TEXT` names the curve (default: the file stem). The curve is
//! interpolated log-log between vertices and applies only between its first and last
//! frequency (`maglev_core::ride::LimitCurve`). At most 16 MiB are read
//! ([`crate::input::MAX_TEXT_FILE_BYTES`]).
//!
//! **Acceleration CSV** (`maglev ride FILE`): streamed row by row, at most
//! [`crate::input::MAX_RECORD_ROWS`] rows (10 h at 1 kHz) of at most
//! [`crate::input::MAX_ROW_BYTES`] each.

use crate::commands::Outcome;
use crate::input::{read_text, RowBound, RowTooLong, MAX_RECORD_ROWS, MAX_ROW_BYTES, MAX_TEXT_FILE_BYTES};
use crate::output::num;
use crate::scenario::Loaded;
use anyhow::{anyhow, Context, Result};
use maglev_core::model::Quantity;
use maglev_core::ride::{
    assess, compact_number, Axis, CriterionResult, LimitCurve, RideAssessment, RideError, WelchOptions,
    Window, PEAK_LIMIT_G, STANDARD_GRAVITY,
};
use maglev_core::simulation::Record;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Largest relative deviation of a time step from the mean step for a record to count as
/// evenly sampled (0.1 %: the PSD error of such jitter is negligible).
pub const TIME_STEP_TOLERANCE: f64 = 1e-3;

/// Exit code of `maglev ride --fail-on-criterion` when a criterion fails.
pub const EXIT_CRITERION_FAILED: u8 = 3;

/// Header of a limit-curve file.
pub const CRITERION_HEADER: [&str; 2] = ["frequency_hz", "limit_g2_per_hz"];

/// Welch settings as the user gives them: window, segment duration, overlap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RideOptions {
    /// Data window (default Hann).
    pub window: Window,
    /// Segment duration (s); `None` for the library's default rule (8 s, at least 2 segments).
    pub segment_s: Option<f64>,
    /// Overlap of consecutive segments, fraction in [0, 1) (default 0.5).
    pub overlap: f64,
}

impl Default for RideOptions {
    fn default() -> Self {
        Self {
            window: Window::Hann,
            segment_s: None,
            overlap: 0.5,
        }
    }
}

impl RideOptions {
    /// The library's options for a record of `samples` samples at `fs` Hz. `segment_name`
    /// names the option in messages (`--segment` or `ride.segment`).
    pub fn welch(&self, fs: f64, samples: usize, segment_name: &str) -> Result<WelchOptions> {
        let segment_length = match self.segment_s {
            None => None,
            Some(s) => {
                let len = (s * fs).round();
                if len.is_nan() || len < 2.0 {
                    return Err(anyhow!(
                        "{segment_name} = {} s is {} samples at {} Hz; a Welch segment needs at least 2 samples",
                        compact_number(s),
                        compact_number(len),
                        compact_number(fs)
                    ));
                }
                if len > samples as f64 {
                    return Err(anyhow!(
                        "{segment_name} = {} s ({} samples) is longer than the record ({samples} samples, {} s); choose a shorter segment or leave it out for the default",
                        compact_number(s),
                        compact_number(len),
                        fixed(samples as f64 / fs, 4)
                    ));
                }
                Some(len as usize)
            }
        };
        Ok(WelchOptions {
            window: self.window,
            segment_length,
            overlap: self.overlap,
            ..WelchOptions::default()
        })
    }
}

/// The `[ride]` table of a scenario: options and limit curves for the body acceleration.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RideSettings {
    /// Welch settings.
    pub options: RideOptions,
    /// PSD limit curves, in the order given.
    pub criteria: Vec<Criterion>,
}

/// A limit curve and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Criterion {
    /// The curve.
    pub curve: LimitCurve,
    /// File path, or the scenario key of an inline curve.
    pub source: String,
}

impl Criterion {
    /// Whether this is (by its name) a UTACV curve.
    pub fn is_utacv(&self) -> bool {
        self.curve.name().to_ascii_lowercase().contains("utacv")
    }
}

/// Window name as used in options and JSON.
pub fn window_name(w: Window) -> &'static str {
    match w {
        Window::Hann => "hann",
        Window::Hamming => "hamming",
        Window::Rectangular => "rectangular",
    }
}

/// Parse a window name (`hann`, `hamming`, `rectangular`).
pub fn parse_window(s: &str) -> Option<Window> {
    match s {
        "hann" => Some(Window::Hann),
        "hamming" => Some(Window::Hamming),
        "rectangular" => Some(Window::Rectangular),
        _ => None,
    }
}

fn axis_name(a: Axis) -> &'static str {
    match a {
        Axis::Vertical => "vertical",
        Axis::Lateral => "lateral",
    }
}

/// `text` for a message: whole when short, else its first 40 characters and `...`.
fn excerpt(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(40) {
        None => text.into(),
        Some((cut, _)) => format!("{}...", &text[..cut]).into(),
    }
}

/// Reads a limit-curve file (format in the module documentation), at most 16 MiB.
pub fn load_criterion_file(path: &Path) -> Result<Criterion> {
    let text = read_text(path, "criterion file", MAX_TEXT_FILE_BYTES)?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "criterion".into());
    parse_criterion(&text, &path.display().to_string(), &stem)
}

/// Parses limit-curve text; `file` names it in messages, `stem` is the default curve name.
pub fn parse_criterion(text: &str, file: &str, stem: &str) -> Result<Criterion> {
    let mut name = None;
    let mut header_seen = false;
    let mut vertices = Vec::new();
    let mut lines = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if let Some(comment) = line.strip_prefix('#') {
            if let Some(n) = comment.trim().strip_prefix("name:") {
                name = Some(n.trim().to_string());
            }
            continue;
        }
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if !header_seen {
            if fields != CRITERION_HEADER {
                return Err(anyhow!(
                    "{file}:{line_no}: expected the header `{}`, found `{}`",
                    CRITERION_HEADER.join(","),
                    excerpt(line)
                ));
            }
            header_seen = true;
            continue;
        }
        if fields.len() != 2 {
            return Err(anyhow!(
                "{file}:{line_no}: expected 2 fields (frequency_hz,limit_g2_per_hz), found {}",
                fields.len()
            ));
        }
        let mut pair = [0.0; 2];
        for (c, (field, column)) in fields.iter().zip(CRITERION_HEADER).enumerate() {
            pair[c] = field.parse::<f64>().map_err(|_| {
                anyhow!(
                    "{file}:{line_no}: column {column}: `{}` is not a number",
                    excerpt(field)
                )
            })?;
        }
        vertices.push((pair[0], pair[1]));
        lines.push(line_no);
    }
    if !header_seen {
        return Err(anyhow!(
            "{file}: empty criterion file; expected the header `{}` and at least 2 vertices",
            CRITERION_HEADER.join(",")
        ));
    }
    let name = name.filter(|n| !n.is_empty()).unwrap_or_else(|| stem.to_string());
    let curve = LimitCurve::new(name, vertices).map_err(|e| {
        let at = |index: usize, column: &str| format!("{file}:{}: column {column}: {e}", lines[index]);
        anyhow!(match &e {
            RideError::NonPositiveFrequency { index, .. } => at(*index, "frequency_hz"),
            RideError::UnsortedVertex { index, .. } => at(*index, "frequency_hz"),
            RideError::NonPositiveLimit { index, .. } => at(*index, "limit_g2_per_hz"),
            _ => format!("{file}: {e}"),
        })
    })?;
    Ok(Criterion {
        curve,
        source: file.to_string(),
    })
}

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
struct RowLines {
    /// `(row index, line)` of every row whose line is not the previous row's line + 1.
    breaks: Vec<(usize, u64)>,
    rows: usize,
}

impl RowLines {
    fn push(&mut self, line: u64) {
        if self.rows == 0 || self.line(self.rows - 1) + 1 != line {
            self.breaks.push((self.rows, line));
        }
        self.rows += 1;
    }

    /// Line of row `row` (1-based lines, as the CSV reader counts them).
    fn line(&self, row: usize) -> u64 {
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
fn read_signal_from(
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
    let mut accel = rec.column_of(Quantity::BodyAccel, 0)?;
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

/// The ride assessment of a run: the body acceleration against the scenario's `[ride]`
/// settings.
#[derive(Debug, Clone, PartialEq)]
pub enum RunRide {
    /// Assessed over the whole record.
    Assessed(Box<RideAssessment>),
    /// The vehicle has no car body (moving forces): nothing to assess.
    NotApplicable(String),
    /// The record could not be assessed (too short, bad option); the reason.
    Error(String),
}

impl RunRide {
    /// Assess the `body_accel` channel of a run record with the scenario's ride settings.
    pub fn of(l: &Loaded, rec: &Record) -> Self {
        match run_signal(rec) {
            None => RunRide::NotApplicable(
                "the vehicle has no car body (moving forces), so there is no body acceleration to assess"
                    .into(),
            ),
            Some(Err(why)) => RunRide::Error(why),
            Some(Ok(signal)) => match assess_signal(
                &signal,
                Axis::Vertical,
                &l.ride.options,
                &l.ride.criteria,
                "ride.segment",
            ) {
                Ok(a) => RunRide::Assessed(Box::new(a)),
                Err(e) => RunRide::Error(format!("{e:#}")),
            },
        }
    }

    /// The assessment, if made.
    pub fn assessment(&self) -> Option<&RideAssessment> {
        match self {
            RunRide::Assessed(a) => Some(a),
            _ => None,
        }
    }

    /// The `ride` object of `summary.json`: `status` (`"assessed"`, `"not applicable"` or
    /// `"error"`), the channel, and the scalars of [`assessment_json`] (no PSD arrays: those
    /// are in `psd.csv`), or the `reason`.
    pub fn json(&self, l: &Loaded) -> Value {
        match self {
            RunRide::Assessed(a) => {
                let mut v = json!({"status": "assessed", "channel": "body_accel"});
                if let (Value::Object(m), Value::Object(extra)) =
                    (&mut v, assessment_json(a, &l.ride.criteria, false))
                {
                    m.extend(extra);
                }
                v
            }
            RunRide::NotApplicable(why) => json!({"status": "not applicable", "reason": why}),
            RunRide::Error(why) => json!({"status": "error", "reason": why}),
        }
    }
}

/// Runs the assessment of `signal` with `opts` and `criteria`.
pub fn assess_signal(
    signal: &Signal,
    axis: Axis,
    opts: &RideOptions,
    criteria: &[Criterion],
    segment_name: &str,
) -> Result<RideAssessment> {
    let welch = opts.welch(signal.fs, signal.values.len(), segment_name)?;
    let curves: Vec<LimitCurve> = criteria.iter().map(|c| c.curve.clone()).collect();
    assess(&signal.values, signal.fs, axis, &welch, &curves).map_err(|e| anyhow!("{e}"))
}

/// Whether every criterion passes: the 0.05 g peak and each supplied PSD curve.
pub fn all_pass(a: &RideAssessment) -> bool {
    a.peak_ok && a.criteria.iter().all(|c| c.pass)
}

/// Convention of the Sperling value, printed with it.
pub const SPERLING_CONVENTION: &str =
    "PSD form Wz = (2 * integral B^2 G df)^0.15, G in (cm/s2)^2/Hz (factor-2 convention)";

/// Plain statement when no UTACV curve is loaded.
pub const NO_UTACV: &str = "No UTACV curve was supplied, so the UTACV PSD criterion was not checked (its vertices are not available from a citable source here); supply a digitised curve with --criterion FILE or ride.criteria.";

/// The assessment as JSON: scalars (plain numbers, booleans, strings), the criteria and the
/// verdicts; with `psd` also the PSD arrays `psd_frequency_hz` and `psd_g2_per_hz`.
pub fn assessment_json(a: &RideAssessment, criteria: &[Criterion], psd: bool) -> Value {
    let (aw_key, sp_key) = match a.axis {
        Axis::Vertical => ("weighted_rms_wk", "sperling_vertical"),
        Axis::Lateral => ("weighted_rms_wd", "sperling_lateral"),
    };
    let curves: Vec<Value> = a
        .criteria
        .iter()
        .zip(criteria)
        .map(|(r, c)| criterion_json(r, c))
        .collect();
    let utacv = criteria.iter().any(Criterion::is_utacv);
    let mut v = json!({
        "axis": axis_name(a.axis),
        "sample_rate_hz": num(a.sample_rate_hz),
        "samples": a.samples,
        "duration_s": num(a.duration_s),
        "max_abs_accel": num(a.max_abs_accel),
        "max_abs_accel_time_s": num(a.max_abs_accel_time_s),
        "max_abs_accel_g": num(a.max_abs_accel_g),
        "peak_limit": num(a.peak_limit),
        "peak_limit_g": num(PEAK_LIMIT_G),
        "peak_ratio": num(a.peak_ratio),
        "mean_accel": num(a.mean_accel),
        "rms_accel": num(a.rms_accel),
        "iso_weighting": a.iso_weighting.label(),
        aw_key: num(a.iso_weighted_rms),
        "iso_band_lo_hz": num(a.iso_band_hz.0),
        "iso_band_hi_hz": num(a.iso_band_hz.1),
        "iso_comfort": a.iso_comfort,
        sp_key: num(a.sperling),
        "sperling_band_lo_hz": num(a.sperling_band_hz.0),
        "sperling_band_hi_hz": num(a.sperling_band_hz.1),
        "sperling_comfort": a.sperling_comfort,
        "sperling_convention": SPERLING_CONVENTION,
        "window": window_name(a.welch.window),
        "segment_length": a.psd.segment_length,
        "segment_s": num(a.psd.segment_length as f64 / a.sample_rate_hz),
        "overlap": num(a.psd.overlap),
        "segments": a.psd.segments,
        "resolution_hz": num(a.psd.resolution_hz),
        "detrend": "mean",
        "criteria": curves,
        "utacv_supplied": utacv,
        "verdicts": {
            "peak_0_05g": a.peak_ok,
            "psd_criteria": if a.criteria.is_empty() { Value::Null } else { json!(a.criteria.iter().all(|c| c.pass)) },
            "all_pass": all_pass(a),
        },
    });
    if !utacv {
        v["utacv_note"] = json!(NO_UTACV);
    }
    if psd {
        v["psd_frequency_hz"] = json!(a.psd_g2.frequency_hz);
        v["psd_g2_per_hz"] = json!(a.psd_g2.density);
    }
    v
}

fn criterion_json(r: &CriterionResult, c: &Criterion) -> Value {
    let (lo, hi) = c.curve.frequency_range();
    json!({
        "name": r.name,
        "source": c.source,
        "f_min_hz": num(lo),
        "f_max_hz": num(hi),
        "worst_ratio": r.worst_ratio.map(num),
        "worst_frequency_hz": r.worst_frequency_hz.map(num),
        "bins_compared": r.bins_compared,
        "pass": r.pass,
    })
}

/// `x` with `places` decimals for text output when that is short (|x| < 1e6), else in the
/// compact form of [`compact_number`] (`1e308`, `inf`): never hundreds of digits.
pub fn fixed(x: f64, places: usize) -> String {
    if x.is_finite() && x.abs() < 1e6 {
        format!("{x:.places$}")
    } else {
        compact_number(x)
    }
}

/// Human-readable lines of an assessment.
pub fn assessment_text(a: &RideAssessment, criteria: &[Criterion]) -> String {
    let mut s = String::new();
    let mut line = |t: String| {
        s.push_str(&t);
        s.push('\n');
    };
    let c = compact_number;
    line(format!(
        "{} samples at {} Hz ({} s), axis {}",
        a.samples,
        c(a.sample_rate_hz),
        fixed(a.duration_s, 3),
        axis_name(a.axis)
    ));
    line(format!(
        "peak |a| = {} m/s2 = {} g at t = {} s: {} the 0.05 g limit (ratio {})",
        fixed(a.max_abs_accel, 4),
        fixed(a.max_abs_accel_g, 4),
        fixed(a.max_abs_accel_time_s, 3),
        if a.peak_ok { "within" } else { "EXCEEDS" },
        fixed(a.peak_ratio, 3)
    ));
    line(format!(
        "RMS = {} m/s2 (mean {} m/s2 included)",
        fixed(a.rms_accel, 4),
        fixed(a.mean_accel, 4)
    ));
    line(format!(
        "ISO 2631-1 {}: a_w = {} m/s2 over {}-{} Hz: {}",
        a.iso_weighting.label(),
        fixed(a.iso_weighted_rms, 4),
        c(a.iso_band_hz.0),
        c(a.iso_band_hz.1),
        a.iso_comfort
    ));
    line(format!(
        "Sperling Wz = {} over {}-{} Hz: {} [{}]",
        fixed(a.sperling, 3),
        c(a.sperling_band_hz.0),
        c(a.sperling_band_hz.1),
        a.sperling_comfort,
        SPERLING_CONVENTION
    ));
    line(format!(
        "Welch PSD: {} window, segment {} samples ({} s), overlap {}, {} segment{}, bins {} Hz",
        window_name(a.welch.window),
        a.psd.segment_length,
        fixed(a.psd.segment_length as f64 / a.sample_rate_hz, 3),
        fixed(a.psd.overlap, 3),
        a.psd.segments,
        if a.psd.segments == 1 { "" } else { "s" },
        fixed(a.psd.resolution_hz, 4)
    ));
    for (r, cr) in a.criteria.iter().zip(criteria) {
        let (lo, hi) = cr.curve.frequency_range();
        line(match (r.worst_ratio, r.worst_frequency_hz) {
            (Some(ratio), Some(f)) => format!(
                "criterion {} ({}): worst PSD / limit = {} at {} Hz over {} bins in {}-{} Hz: {}",
                r.name,
                cr.source,
                fixed(ratio, 3),
                fixed(f, 3),
                r.bins_compared,
                c(lo),
                c(hi),
                if r.pass { "pass" } else { "FAIL" }
            ),
            _ => format!(
                "criterion {} ({}): no PSD bin lies in {}-{} Hz: not checked (FAIL)",
                r.name,
                cr.source,
                c(lo),
                c(hi)
            ),
        });
    }
    if !criteria.iter().any(Criterion::is_utacv) {
        line(NO_UTACV.to_string());
    }
    s
}

/// Relative distance from standard gravity within which the mean of a record suggests that
/// gravity was left in (10 %).
pub const GRAVITY_HINT_TOLERANCE: f64 = 0.1;

/// Hints about an assessed record: a mean within 10 % of +-9.81 m/s2 means gravity was
/// probably not removed (it counts in the peak and the RMS; the PSD, a_w and Sperling remove
/// each segment's mean).
pub fn record_hints(a: &RideAssessment) -> Vec<String> {
    let mut hints = Vec::new();
    if (a.mean_accel.abs() - STANDARD_GRAVITY).abs() <= GRAVITY_HINT_TOLERANCE * STANDARD_GRAVITY {
        hints.push(format!(
            "the record's mean is {} m/s2: gravity may be left in; remove it (e.g. subtract the mean) so that the peak and the RMS are those of the dynamic acceleration (the PSD, a_w and Sperling already remove each segment's mean)",
            fixed(a.mean_accel, 2)
        ));
    }
    hints
}

/// Window option of `maglev ride`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WindowArg {
    /// Hann (default).
    Hann,
    /// Hamming.
    Hamming,
    /// Rectangular (boxcar).
    Rectangular,
}

/// Axis option of `maglev ride`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum AxisArg {
    /// Vertical: ISO 2631-1 Wk, Sperling B_z.
    Vertical,
    /// Lateral: ISO 2631-1 Wd, Sperling B_y.
    Lateral,
}

/// Options of `maglev ride`.
#[derive(clap::Args, Clone, Debug)]
pub struct RideArgs {
    /// CSV file with a header line; lines starting with # are comments.
    #[arg(value_name = "FILE.csv")]
    pub file: PathBuf,
    /// Column holding the acceleration (m/s2, gravity removed).
    #[arg(long, value_name = "NAME")]
    pub column: String,
    /// Sample rate (Hz) of evenly sampled data; without it the `time` column (s) is used.
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub rate: Option<f64>,
    /// Direction of the acceleration.
    #[arg(long, value_enum, default_value = "vertical")]
    pub axis: AxisArg,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// PSD limit curve (CSV `frequency_hz,limit_g2_per_hz`, `# name:` comment); repeatable.
    #[arg(long, value_name = "FILE")]
    pub criterion: Vec<PathBuf>,
    /// Welch data window.
    #[arg(long, value_enum, default_value = "hann")]
    pub window: WindowArg,
    /// Welch segment duration (s) [default: 8 s, shortened to leave at least 2 segments].
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub segment: Option<f64>,
    /// Overlap of Welch segments, a fraction in [0, 1).
    #[arg(
        long,
        value_name = "FRACTION",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    pub overlap: f64,
    /// Exit with code 3 when the 0.05 g peak or a PSD criterion fails.
    #[arg(long)]
    pub fail_on_criterion: bool,
}

/// `maglev ride`.
pub fn ride(args: &RideArgs) -> Result<Outcome> {
    if !(args.overlap.is_finite() && (0.0..1.0).contains(&args.overlap)) {
        return Err(anyhow!(
            "--overlap must be a fraction in [0, 1), got {}",
            compact_number(args.overlap)
        ));
    }
    if let Some(s) = args.segment {
        if !(s.is_finite() && s > 0.0) {
            return Err(anyhow!(
                "--segment must be a positive number of seconds, got {}",
                compact_number(s)
            ));
        }
    }
    let criteria = args
        .criterion
        .iter()
        .map(|p| load_criterion_file(p))
        .collect::<Result<Vec<_>>>()?;
    let signal = read_signal(&args.file, &args.column, args.rate)?;
    let opts = RideOptions {
        window: match args.window {
            WindowArg::Hann => Window::Hann,
            WindowArg::Hamming => Window::Hamming,
            WindowArg::Rectangular => Window::Rectangular,
        },
        segment_s: args.segment,
        overlap: args.overlap,
    };
    let axis = match args.axis {
        AxisArg::Vertical => Axis::Vertical,
        AxisArg::Lateral => Axis::Lateral,
    };
    let a = assess_signal(&signal, axis, &opts, &criteria, "--segment")
        .with_context(|| format!("{}: column {}", args.file.display(), args.column))?;
    let hints = record_hints(&a);
    if args.json {
        let mut v = json!({
            "file": args.file.display().to_string(),
            "column": args.column,
            "rate_source": signal.rate_source,
            "hints": hints,
        });
        if let (Value::Object(m), Value::Object(extra)) = (&mut v, assessment_json(&a, &criteria, true)) {
            m.extend(extra);
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "{}: column {} (sample rate from {})",
            args.file.display(),
            args.column,
            signal.rate_source
        );
        print!("{}", assessment_text(&a, &criteria));
        for h in &hints {
            println!("hint: {h}");
        }
    }
    Ok(if args.fail_on_criterion && !all_pass(&a) {
        Outcome::CriterionFailed
    } else {
        Outcome::Ok
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn criterion_file_names_and_lines() {
        let c = parse_criterion(
            "# name: Test curve\nfrequency_hz,limit_g2_per_hz\n1,1e-4\n10,1e-3\n",
            "c.csv",
            "c",
        )
        .unwrap();
        assert_eq!(c.curve.name(), "Test curve");
        assert_eq!(c.curve.vertices(), &[(1.0, 1e-4), (10.0, 1e-3)]);
        let c = parse_criterion("frequency_hz,limit_g2_per_hz\n1,1\n2,1\n", "c.csv", "stem").unwrap();
        assert_eq!(c.curve.name(), "stem");

        let e = |t: &str| parse_criterion(t, "c.csv", "c").unwrap_err().to_string();
        let h = "frequency_hz,limit_g2_per_hz\n";
        assert!(e(&format!("{h}1,1\n# x\n0.5,1\n")).starts_with("c.csv:4: column frequency_hz:"));
        assert!(e(&format!("{h}1,1\n2,-1\n")).starts_with("c.csv:3: column limit_g2_per_hz:"));
        assert!(e(&format!("{h}-1,1\n2,1\n")).starts_with("c.csv:2: column frequency_hz:"));
        assert!(e(&format!("{h}1,x\n")).starts_with("c.csv:2: column limit_g2_per_hz: `x` is not a number"));
        assert!(e("f,g\n").starts_with("c.csv:1: expected the header"));
        assert!(e(&format!("{h}1,1\n")).contains("at least 2"));
        assert!(e("").contains("empty criterion file"));
    }

    #[test]
    fn uneven_and_decreasing_times_name_the_sample() {
        assert_eq!(sample_rate_from_times(&[0.0, 0.5, 1.0]), Ok(2.0));
        let (i, why) = sample_rate_from_times(&[0.0, 0.1, 0.1, 0.3]).unwrap_err();
        assert_eq!(i, 2);
        assert!(why.contains("not after"), "{why}");
        let (i, why) = sample_rate_from_times(&[0.0, 0.1, 0.25, 0.3]).unwrap_err();
        assert_eq!(i, 2);
        assert!(why.contains("not evenly spaced"), "{why}");
        // One long step at the end shifts the mean step (0.125 s) away from every other step;
        // the median (0.1 s) does not move, so the long step itself is named.
        let (i, why) = sample_rate_from_times(&[0.0, 0.1, 0.2, 0.3, 0.5]).unwrap_err();
        assert_eq!(i, 4, "{why}");
        assert!(
            why.contains("step 0.2 s differs from the median step 0.1 s"),
            "{why}"
        );
        // Steps within 0.1 % of the median pass; the rate is 1 / mean step.
        let fs = sample_rate_from_times(&[0.0, 0.1, 0.20005, 0.3]).unwrap();
        assert!((fs - 10.0).abs() < 1e-12, "{fs}");
    }

    /// Line numbers kept only at breaks give every row's line.
    #[test]
    fn row_lines_across_breaks() {
        let mut l = RowLines::default();
        let lines = [2, 3, 5, 6, 7, 10, 11];
        for line in lines {
            l.push(line);
        }
        assert_eq!(l.breaks.len(), 3);
        for (row, line) in lines.iter().enumerate() {
            assert_eq!(l.line(row), *line);
        }
    }

    /// More rows than the limit: an error naming the first row beyond it; at the limit, fine.
    #[test]
    fn row_limit_is_enforced() {
        let text = "a\n1\n2\n3\n";
        let s = read_signal_from(text.as_bytes(), "r.csv", "a", Some(10.0), 3).unwrap();
        assert_eq!(s.values, vec![1.0, 2.0, 3.0]);
        let e = read_signal_from(text.as_bytes(), "r.csv", "a", Some(10.0), 2)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("r.csv:4: more than 2 rows, the limit of maglev ride"),
            "{e}"
        );
    }

    /// A long unparsable field is quoted only in part.
    #[test]
    fn long_fields_are_shortened_in_messages() {
        let text = format!("a\n1\n{}\n", "x".repeat(5000));
        let e = read_signal_from(text.as_bytes(), "r.csv", "a", Some(10.0), 10)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            format!(
                "r.csv:3: column a (column 1): `{}...` is not a number",
                "x".repeat(40)
            )
        );
    }

    #[test]
    fn failed_run_extra_row_is_dropped() {
        use maglev_core::model::Channel;
        let rec = Record {
            channels: vec![
                Channel::new(Quantity::Time, 0),
                Channel::new(Quantity::BodyAccel, 0),
            ],
            data: vec![0.0, 1.0, 0.01, 2.0, 0.02, 3.0, 0.025, 4.0],
        };
        let s = run_signal(&rec).unwrap().unwrap();
        assert_eq!(s.values, vec![1.0, 2.0, 3.0]);
        assert!((s.fs - 100.0).abs() < 1e-9);
        let rec = Record {
            channels: vec![Channel::new(Quantity::Time, 0)],
            data: vec![0.0],
        };
        assert!(run_signal(&rec).is_none());
    }
}
