//! `maglev ride`: ride quality of any acceleration record in a CSV file, and the ride part of
//! `maglev run` (the same assessment of the body acceleration, in `summary.json`, `psd.csv`
//! and the report). Also the file formats around it: acceleration CSV, PSD limit-curve CSV.
//!
//! **Limit-curve file** (`--criterion FILE`, `[[ride.criteria]] file = ...`): CSV with the
//! header `frequency_hz,limit_g2_per_hz` and one vertex per line (f in Hz, one-sided PSD limit
//! in g^2/Hz), frequencies strictly increasing, both positive. Lines starting with `#` are
//! comments; `# name: TEXT` names the curve (default: the file stem). The curve is
//! interpolated log-log between vertices and applies only between its first and last
//! frequency (`maglev_core::ride::LimitCurve`).

use crate::commands::Outcome;
use crate::output::num;
use crate::scenario::Loaded;
use anyhow::{anyhow, Context, Result};
use maglev_core::model::Quantity;
use maglev_core::ride::{
    assess, Axis, CriterionResult, LimitCurve, RideAssessment, RideError, WelchOptions, Window, PEAK_LIMIT_G,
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
                        "{segment_name} = {s} s is {len} samples at {fs} Hz; a Welch segment needs at least 2 samples"
                    ));
                }
                if len > samples as f64 {
                    return Err(anyhow!(
                        "{segment_name} = {s} s ({len} samples) is longer than the record ({samples} samples, {:.4} s); choose a shorter segment or leave it out for the default",
                        samples as f64 / fs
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

/// Reads a limit-curve file (format in the module documentation).
pub fn load_criterion_file(path: &Path) -> Result<Criterion> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read criterion file {}", path.display()))?;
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
                    "{file}:{line_no}: expected the header `{}`, found `{line}`",
                    CRITERION_HEADER.join(",")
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
            pair[c] = field
                .parse::<f64>()
                .map_err(|_| anyhow!("{file}:{line_no}: column {column}: `{field}` is not a number"))?;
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

/// Sample rate of evenly spaced, strictly increasing times (s). On failure returns the index
/// of the offending sample and the reason.
pub fn sample_rate_from_times(t: &[f64]) -> std::result::Result<f64, (usize, String)> {
    if let Some(i) = t.iter().position(|x| !x.is_finite()) {
        return Err((i, format!("time {} is not a finite number", t[i])));
    }
    for i in 1..t.len() {
        if t[i] <= t[i - 1] {
            return Err((
                i,
                format!(
                    "time {} s is not after the previous sample's {} s; time must increase",
                    t[i],
                    t[i - 1]
                ),
            ));
        }
    }
    if t.len() < 2 {
        return Err((0, "one sample: at least 2 are needed".into()));
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    for i in 1..t.len() {
        let step = t[i] - t[i - 1];
        if (step - dt).abs() > TIME_STEP_TOLERANCE * dt {
            return Err((
                i,
                format!(
                    "time {} s is not evenly spaced: step {step} s differs from the mean step {dt} s by more than {} %; resample the record, or pass --rate HZ to ignore the time column",
                    t[i],
                    TIME_STEP_TOLERANCE * 100.0
                ),
            ));
        }
    }
    Ok(1.0 / dt)
}

/// Reads column `column` of a CSV file of accelerations (m/s^2); the sample rate is `rate`
/// (Hz) when given (any `time` column is then ignored), else it comes from a `time` column
/// (s), which must be evenly spaced. Lines starting with `#` are comments.
pub fn read_signal(path: &Path, column: &str, rate: Option<f64>) -> Result<Signal> {
    let file = path.display().to_string();
    if let Some(r) = rate {
        if !(r.is_finite() && r > 0.0) {
            return Err(anyhow!("--rate must be a positive number of Hz, got {r}"));
        }
    }
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot read {file}"))?;
    let headers = reader.headers().map_err(|e| csv_error(&file, e))?.clone();
    if headers.is_empty() || headers.iter().all(str::is_empty) {
        return Err(anyhow!(
            "{file}: empty file; expected a header line naming the columns"
        ));
    }
    let find = |name: &str| headers.iter().position(|h| h == name);
    let value_col = find(column).ok_or_else(|| {
        anyhow!(
            "{file}: no column `{column}`; the columns are: {}",
            headers.iter().collect::<Vec<_>>().join(", ")
        )
    })?;
    let time_col = match rate {
        Some(_) => None,
        None => Some(find("time").ok_or_else(|| {
            anyhow!("{file}: no `time` column; pass --rate HZ for evenly sampled data without one")
        })?),
    };
    let mut values = Vec::new();
    let mut times = Vec::new();
    let mut lines = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| csv_error(&file, e))?;
        let line = rec.position().map_or(0, |p| p.line());
        let get = |c: usize| -> Result<f64> {
            let name = &headers[c];
            let field = rec.get(c).unwrap_or("");
            let v: f64 = field.parse().map_err(|_| {
                anyhow!(
                    "{file}:{line}: column {name} (column {}): `{field}` is not a number",
                    c + 1
                )
            })?;
            if !v.is_finite() {
                return Err(anyhow!(
                    "{file}:{line}: column {name} (column {}): `{field}` is not finite; remove or interpolate NaN/infinite samples",
                    c + 1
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
    if values.len() < 2 {
        return Err(anyhow!(
            "{file}: column {column} has {} sample{}; at least 2 are needed",
            values.len(),
            if values.len() == 1 { "" } else { "s" }
        ));
    }
    let (fs, rate_source) = match rate {
        Some(r) => (r, format!("--rate {r} Hz")),
        None => {
            let fs = sample_rate_from_times(&times).map_err(|(i, why)| {
                anyhow!(
                    "{file}:{}: column time (column {}): {why}",
                    lines[i],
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

fn csv_error(file: &str, e: csv::Error) -> anyhow::Error {
    match e.kind() {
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

/// Human-readable lines of an assessment.
pub fn assessment_text(a: &RideAssessment, criteria: &[Criterion]) -> String {
    let mut s = String::new();
    let mut line = |t: String| {
        s.push_str(&t);
        s.push('\n');
    };
    line(format!(
        "{} samples at {} Hz ({:.3} s), axis {}",
        a.samples,
        a.sample_rate_hz,
        a.duration_s,
        axis_name(a.axis)
    ));
    line(format!(
        "peak |a| = {:.4} m/s2 = {:.4} g at t = {:.3} s: {} the 0.05 g limit (ratio {:.3})",
        a.max_abs_accel,
        a.max_abs_accel_g,
        a.max_abs_accel_time_s,
        if a.peak_ok { "within" } else { "EXCEEDS" },
        a.peak_ratio
    ));
    line(format!(
        "RMS = {:.4} m/s2 (mean {:.4} m/s2 included)",
        a.rms_accel, a.mean_accel
    ));
    line(format!(
        "ISO 2631-1 {}: a_w = {:.4} m/s2 over {}-{} Hz: {}",
        a.iso_weighting.label(),
        a.iso_weighted_rms,
        a.iso_band_hz.0,
        a.iso_band_hz.1,
        a.iso_comfort
    ));
    line(format!(
        "Sperling Wz = {:.3} over {}-{} Hz: {} [{}]",
        a.sperling, a.sperling_band_hz.0, a.sperling_band_hz.1, a.sperling_comfort, SPERLING_CONVENTION
    ));
    line(format!(
        "Welch PSD: {} window, segment {} samples ({:.3} s), overlap {:.3}, {} segment{}, bins {:.4} Hz",
        window_name(a.welch.window),
        a.psd.segment_length,
        a.psd.segment_length as f64 / a.sample_rate_hz,
        a.psd.overlap,
        a.psd.segments,
        if a.psd.segments == 1 { "" } else { "s" },
        a.psd.resolution_hz
    ));
    for (r, c) in a.criteria.iter().zip(criteria) {
        let (lo, hi) = c.curve.frequency_range();
        line(match (r.worst_ratio, r.worst_frequency_hz) {
            (Some(ratio), Some(f)) => format!(
                "criterion {} ({}): worst PSD / limit = {:.3} at {:.3} Hz over {} bins in {}-{} Hz: {}",
                r.name,
                c.source,
                ratio,
                f,
                r.bins_compared,
                lo,
                hi,
                if r.pass { "pass" } else { "FAIL" }
            ),
            _ => format!(
                "criterion {} ({}): no PSD bin lies in {}-{} Hz: not checked (FAIL)",
                r.name, c.source, lo, hi
            ),
        });
    }
    if !criteria.iter().any(Criterion::is_utacv) {
        line(NO_UTACV.to_string());
    }
    s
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
            args.overlap
        ));
    }
    if let Some(s) = args.segment {
        if !(s.is_finite() && s > 0.0) {
            return Err(anyhow!("--segment must be a positive number of seconds, got {s}"));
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
    if args.json {
        let mut v = json!({
            "file": args.file.display().to_string(),
            "column": args.column,
            "rate_source": signal.rate_source,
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
