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

pub mod assessment;
pub mod record;
pub mod settings;
#[cfg(test)]
mod tests;

pub use assessment::{
    all_pass, assess_signal, assessment_json, assessment_text, record_hints, RunRide, NO_UTACV,
    SPERLING_CONVENTION,
};
pub use record::{read_signal, run_signal, Signal};
pub use settings::{load_criterion_file, parse_window, window_name, Criterion, RideOptions, RideSettings};

use crate::outcome::Outcome;
use anyhow::{anyhow, Context, Result};
use maglev_core::ride::{compact_number, Axis, Window, DEFAULT_OVERLAP, DEFAULT_WINDOW};
use serde_json::{json, Value};
use std::path::PathBuf;

/// Exit code of `maglev ride --fail-on-criterion` when a criterion fails.
pub const EXIT_CRITERION_FAILED: u8 = 3;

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
    #[arg(long, value_enum, default_value = window_name(DEFAULT_WINDOW))]
    pub window: WindowArg,
    /// Welch segment duration (s) [default: 8 s, shortened to leave at least 2 segments].
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub segment: Option<f64>,
    /// Overlap of Welch segments, a fraction in [0, 1).
    #[arg(
        long,
        value_name = "FRACTION",
        default_value_t = DEFAULT_OVERLAP,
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
