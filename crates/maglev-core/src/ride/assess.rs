//! One-call ride-quality assessment of an acceleration record.

use super::criteria::{CriterionResult, LimitCurve};
use super::error::RideError;
use super::iso2631::{comfort_reaction, weighted_rms_from_psd, Weighting, ISO_F_HI_HZ, ISO_F_LO_HZ};
use super::psd::{welch_scaled, Psd, WelchOptions};
use super::sperling::{sperling_comfort, sperling_from_scaled_psd, SPERLING_BAND_HZ};
use super::Axis;

/// Standard gravity g_n (m/s^2), used for every conversion to g.
pub const STANDARD_GRAVITY: f64 = crate::vehicle::G;

/// Peak dynamic carbody acceleration limit (in g): 0.05 g, the AGT criterion used by maglev
/// papers (Zhao & Zhai 2002).
pub const PEAK_LIMIT_G: f64 = 0.05;
/// The same limit in m/s^2.
pub const PEAK_LIMIT: f64 = PEAK_LIMIT_G * STANDARD_GRAVITY;

/// Results of [`assess`] for one axis of carbody acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct RideAssessment {
    /// Axis assessed.
    pub axis: Axis,
    /// Sample rate of the record (Hz). Peak values depend on it.
    pub sample_rate_hz: f64,
    /// Number of samples in the record.
    pub samples: usize,
    /// Record duration, samples / sample rate (s).
    pub duration_s: f64,
    /// Largest |a(t)| over the record, unweighted and unfiltered (m/s^2).
    pub max_abs_accel: f64,
    /// Time of that peak from the first sample (s).
    pub max_abs_accel_time_s: f64,
    /// Largest |a(t)| in g (dimensionless, g = 9.80665 m/s^2).
    pub max_abs_accel_g: f64,
    /// Peak limit 0.05 g = 0.4903325 m/s^2 (m/s^2).
    pub peak_limit: f64,
    /// `max_abs_accel / peak_limit` (dimensionless).
    pub peak_ratio: f64,
    /// `max_abs_accel <= peak_limit`.
    pub peak_ok: bool,
    /// Mean of the record (m/s^2). Should be near 0 for dynamic acceleration; a value near
    /// 9.81 means gravity was not removed.
    pub mean_accel: f64,
    /// Plain RMS `sqrt(mean(a^2))` of the record as given, mean **not** removed (m/s^2):
    /// simulated signals are perturbations about equilibrium, so their mean is part of the
    /// response. The PSD, by contrast, removes each segment's mean ([`WelchOptions::detrend`]).
    pub rms_accel: f64,
    /// One-sided Welch PSD of the acceleration ((m/s^2)^2/Hz).
    pub psd: Psd,
    /// The same PSD in g^2/Hz.
    pub psd_g2: Psd,
    /// ISO 2631-1 weighting applied (Wk vertical, Wd lateral).
    pub iso_weighting: Weighting,
    /// Band of the weighted RMS (Hz): 0.5–80 Hz.
    pub iso_band_hz: (f64, f64),
    /// Frequency-weighted RMS acceleration a_w from the PSD (m/s^2).
    pub iso_weighted_rms: f64,
    /// ISO 2631-1 Annex C likely reaction to `iso_weighted_rms` (see [`comfort_reaction`]).
    pub iso_comfort: &'static str,
    /// Sperling index Wz from the PSD, factor-2 convention (dimensionless).
    pub sperling: f64,
    /// Band of the Sperling integral (Hz): 0.5–30 Hz.
    pub sperling_band_hz: (f64, f64),
    /// Passenger-comfort wording of `sperling` (see [`sperling_comfort`]).
    pub sperling_comfort: &'static str,
    /// One result per supplied limit curve, in the order given (PSD compared in g^2/Hz).
    pub criteria: Vec<CriterionResult>,
    /// Welch settings actually used (`segment_length` resolved to `Some`).
    pub welch: WelchOptions,
}

/// Assesses one axis of dynamic carbody acceleration `signal` (m/s^2, gravity removed)
/// sampled at `fs` (Hz): peak against 0.05 g, RMS, Welch PSD, ISO 2631-1 weighted RMS
/// (Wk vertical, Wd lateral, 0.5–80 Hz), Sperling Wz (B_z vertical, B_y lateral,
/// 0.5–30 Hz) and every limit curve in `criteria` (compared with the PSD in g^2/Hz).
///
/// Every measure is finite for finite input unless its true value exceeds `f64::MAX`
/// (then `+inf`, e.g. the PSD of accelerations above about 1e154 m/s^2); a non-finite
/// measure never reads as comfortable or passing.
///
/// # Errors
/// Any input error of [`welch`](super::welch), or [`RideError::EmptyBand`] when the PSD has no bin in the
/// ISO or Sperling band (very low sample rate).
pub fn assess(
    signal: &[f64],
    fs: f64,
    axis: Axis,
    opts: &WelchOptions,
    criteria: &[LimitCurve],
) -> Result<RideAssessment, RideError> {
    // `welch_scaled` checks the signal and the sample rate first, as this function documents.
    // Every measure is computed on `signal / scale` (a power of two, exact) and scaled back,
    // so that records of huge values give their finite measures (or +inf), never a NaN
    // turned into a comfortable 0.
    let (unit_psd, scale) = welch_scaled(signal, fs, opts)?;
    let iso_weighting = axis.iso_weighting();
    let iso_weighted_rms = weighted_rms_from_psd(&unit_psd, iso_weighting, ISO_F_LO_HZ, ISO_F_HI_HZ)? * scale;
    let (s_lo, s_hi) = SPERLING_BAND_HZ;
    let sperling = sperling_from_scaled_psd(&unit_psd, scale, axis, s_lo, s_hi)?;
    let psd = unit_psd.rescaled(scale);
    let psd_g2 = psd.scaled(1.0 / (STANDARD_GRAVITY * STANDARD_GRAVITY));
    let criteria = criteria.iter().map(|c| c.compare(&psd_g2)).collect();

    let (peak_index, max_abs_accel) = peak(signal);
    let peak_limit = PEAK_LIMIT;
    let n = signal.len() as f64;
    let mean_unit = signal.iter().map(|a| a / scale).sum::<f64>() / n;
    let mean_square_unit = signal.iter().map(|a| (a / scale) * (a / scale)).sum::<f64>() / n;
    let welch = WelchOptions {
        segment_length: Some(psd.segment_length),
        ..*opts
    };
    Ok(RideAssessment {
        axis,
        sample_rate_hz: fs,
        samples: signal.len(),
        duration_s: n / fs,
        max_abs_accel,
        max_abs_accel_time_s: peak_index as f64 / fs,
        max_abs_accel_g: max_abs_accel / STANDARD_GRAVITY,
        peak_limit,
        peak_ratio: max_abs_accel / peak_limit,
        peak_ok: max_abs_accel <= peak_limit,
        mean_accel: mean_unit * scale,
        rms_accel: mean_square_unit.sqrt() * scale,
        psd,
        psd_g2,
        iso_weighting,
        iso_band_hz: (ISO_F_LO_HZ, ISO_F_HI_HZ),
        iso_weighted_rms,
        iso_comfort: comfort_reaction(iso_weighted_rms),
        sperling,
        sperling_band_hz: SPERLING_BAND_HZ,
        sperling_comfort: sperling_comfort(sperling),
        criteria,
        welch,
    })
}

/// Index and value of the largest |a| (first occurrence); `(0, 0.0)` for an empty slice.
fn peak(signal: &[f64]) -> (usize, f64) {
    signal
        .iter()
        .map(|a| a.abs())
        .enumerate()
        .fold((0, 0.0), |best, (i, a)| if a > best.1 { (i, a) } else { best })
}
