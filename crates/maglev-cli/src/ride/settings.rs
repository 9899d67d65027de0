//! Ride settings and PSD limit curves: the Welch options of `[ride]` and `maglev ride`, and
//! limit-curve files (see the parent module's docs for the file format).

use super::assessment::fixed;
use crate::input::{read_text, MAX_TEXT_FILE_BYTES};
use anyhow::{anyhow, Result};
use maglev_core::ride::{
    compact_number, LimitCurve, RideError, WelchOptions, Window, DEFAULT_OVERLAP, DEFAULT_WINDOW,
};
use std::path::Path;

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
            window: DEFAULT_WINDOW,
            segment_s: None,
            overlap: DEFAULT_OVERLAP,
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
pub const fn window_name(w: Window) -> &'static str {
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

/// `text` for a message: whole when short, else its first 40 characters and `...`.
pub(crate) fn excerpt(text: &str) -> std::borrow::Cow<'_, str> {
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
