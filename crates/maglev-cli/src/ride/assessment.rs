//! The assessment of a signal and its text and JSON forms.

use super::record::{run_signal_of, Signal};
use super::settings::{window_name, Criterion, RideOptions, RideSettings};
use crate::output::num;
use anyhow::{anyhow, Result};
use maglev_core::ride::{
    assess, compact_number, Axis, CriterionResult, LimitCurve, RideAssessment, PEAK_LIMIT_G, STANDARD_GRAVITY,
};
use maglev_core::simulation::Record;
use serde_json::{json, Value};

fn axis_name(a: Axis) -> &'static str {
    match a {
        Axis::Vertical => "vertical",
        Axis::Lateral => "lateral",
    }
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
    /// A train: each car's assessment (front car first) and the index of the worst car (the
    /// largest peak acceleration), whose assessment stands for the train's.
    Train {
        /// Index (from 0) of the worst car.
        worst: usize,
        /// Each car's assessment (never itself a `Train`).
        cars: Vec<RunRide>,
    },
}

impl RunRide {
    /// Assess the `body_accel` channel of a run record with the scenario's ride settings; for
    /// a train, the car with the largest peak acceleration (every car: [`RunRide::cars`]).
    pub fn of(ride: &RideSettings, rec: &Record) -> Self {
        let n = rec
            .channels
            .iter()
            .filter(|c| c.quantity == maglev_core::model::Quantity::BodyAccel && c.car.is_some())
            .count();
        if n == 0 {
            return Self::of_body(ride, rec, 0);
        }
        let cars: Vec<Self> = (0..n).map(|c| Self::of_body(ride, rec, c)).collect();
        let peak = |r: &RunRide| r.assessment().map_or(f64::NEG_INFINITY, |a| a.max_abs_accel);
        let worst = (0..n).fold(0, |w, c| if peak(&cars[c]) > peak(&cars[w]) { c } else { w });
        RunRide::Train { worst, cars }
    }

    /// The assessment of the vehicle, or of a train's worst car: itself for a vehicle alone.
    pub fn worst(&self) -> &RunRide {
        match self {
            RunRide::Train { worst, cars } => &cars[*worst],
            other => other,
        }
    }

    /// Each car's assessment, for a train (front car first); empty for a vehicle alone.
    pub fn cars(&self) -> &[RunRide] {
        match self {
            RunRide::Train { cars, .. } => cars,
            _ => &[],
        }
    }

    /// Why there is no assessment (empty when there is one).
    pub fn why_not(&self) -> String {
        match self.worst() {
            RunRide::NotApplicable(why) | RunRide::Error(why) => why.clone(),
            _ => String::new(),
        }
    }

    /// Assess body `body`'s acceleration (from 0).
    fn of_body(ride: &RideSettings, rec: &Record, body: usize) -> Self {
        match run_signal_of(rec, body) {
            None => RunRide::NotApplicable(
                "the vehicle has no car body (moving forces), so there is no body acceleration to assess"
                    .into(),
            ),
            Some(Err(why)) => RunRide::Error(why),
            Some(Ok(signal)) => match assess_signal(
                &signal,
                Axis::Vertical,
                &ride.options,
                &ride.criteria,
                "ride.segment",
            ) {
                Ok(a) => RunRide::Assessed(Box::new(a)),
                Err(e) => RunRide::Error(format!("{e:#}")),
            },
        }
    }

    /// The assessment (of a train's worst car), if made.
    pub fn assessment(&self) -> Option<&RideAssessment> {
        match self.worst() {
            RunRide::Assessed(a) => Some(a),
            _ => None,
        }
    }

    /// The `ride` object of `summary.json`: `status` (`"assessed"`, `"not applicable"` or
    /// `"error"`), the channel, and the scalars of [`assessment_json`] (no PSD arrays: those
    /// are in `psd.csv`), or the `reason`.
    pub fn json(&self, ride: &RideSettings) -> Value {
        match self {
            RunRide::Assessed(a) => {
                let mut v = json!({"status": "assessed", "channel": "body_accel"});
                if let (Value::Object(m), Value::Object(extra)) =
                    (&mut v, assessment_json(a, &ride.criteria, false))
                {
                    m.extend(extra);
                }
                v
            }
            RunRide::NotApplicable(why) => json!({"status": "not applicable", "reason": why}),
            RunRide::Error(why) => json!({"status": "error", "reason": why}),
            RunRide::Train { worst, cars } => {
                // The worst car's, named; each car's is under `cars` in summary.json.
                let mut v = cars[*worst].json(ride);
                if v["status"] == "assessed" {
                    v["channel"] = json!(format!("car_{}_body_accel", worst + 1));
                }
                v["car"] = json!(worst + 1);
                v
            }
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
