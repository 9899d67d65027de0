//! Sperling ride index Wz (Wertungsziffer): PSD form, single-sine amplitude form and the
//! passenger-comfort scale. Formulas and constants: `docs/ride-quality.md` §4
//! (comfpy `weighting.py`/`filters.py`, janiex `sperling.m`, Garg & Dukkipati F(f)).

use super::error::RideError;
use super::iso2631::non_negative;
use super::psd::Psd;
use super::Axis;

/// Default Sperling integration band (Hz): 0.5–30 Hz.
pub const SPERLING_BAND_HZ: (f64, f64) = (0.5, 30.0);

/// (m/s^2)^2/Hz to (cm/s^2)^2/Hz.
const CM_PER_M_SQUARED: f64 = 1.0e4;

/// Sperling weighting `B(f)` (dimensionless, for accelerations in cm/s^2) at `f` (Hz):
/// `B_z = 0.588 sqrt((1.911 f^2 + (0.25 f^2)^2) / ((1 - 0.277 f^2)^2 + (1.563 f - 0.0368 f^3)^2))`
/// for [`Axis::Vertical`] and `B_y = 1.25 B_z` for [`Axis::Lateral`].
pub fn sperling_weighting(f: f64, axis: Axis) -> f64 {
    let f2 = f * f;
    let num = 1.911 * f2 + (0.25 * f2).powi(2);
    let den = (1.0 - 0.277 * f2).powi(2) + (1.563 * f - 0.0368 * f2 * f).powi(2);
    let b_z = 0.588 * (num / den).sqrt();
    match axis {
        Axis::Vertical => b_z,
        Axis::Lateral => 1.25 * b_z,
    }
}

/// Sperling correction factor `F(f)` (dimensionless) of the amplitude form at `f` (Hz), or
/// `None` below 0.5 Hz or for non-finite `f`, where the table is not defined.
/// Vertical: 0.325 f^2 (0.5–5.9 Hz), 400/f^2 (5.9–20 Hz), 1 above 20 Hz.
/// Lateral: 0.8 f^2 (0.5–5.4 Hz), 650/f^2 (5.4–26 Hz), 1 above 26 Hz.
pub fn sperling_correction(f: f64, axis: Axis) -> Option<f64> {
    if !f.is_finite() || f < 0.5 {
        return None;
    }
    let (low, split, high, top) = match axis {
        Axis::Vertical => (0.325, 5.9, 400.0, 20.0),
        Axis::Lateral => (0.8, 5.4, 650.0, 26.0),
    };
    Some(if f < split {
        low * f * f
    } else if f < top {
        high / (f * f)
    } else {
        1.0
    })
}

/// Sperling index of a single sine of acceleration amplitude `amplitude` (m/s^2, peak) at
/// `frequency_hz` (Hz): `Wz = 0.896 (a^3 F(f) / f)^0.1` with `a` in cm/s^2, i.e.
/// `3.567 (a^3 F(f) / f)^0.1` with `a` in m/s^2. A 1 m/s^2 vertical sine at 5 Hz gives 3.744.
///
/// # Errors
/// [`RideError::InvalidSine`] for a negative or non-finite amplitude or a frequency below
/// 0.5 Hz.
pub fn sperling_sine(amplitude: f64, frequency_hz: f64, axis: Axis) -> Result<f64, RideError> {
    let invalid = RideError::InvalidSine {
        amplitude,
        frequency_hz,
    };
    if !amplitude.is_finite() || amplitude < 0.0 {
        return Err(invalid);
    }
    let factor = sperling_correction(frequency_hz, axis).ok_or(invalid)?;
    let a_cm = amplitude * 100.0;
    Ok(0.896 * (a_cm.powi(3) * factor / frequency_hz).powf(0.1))
}

/// Sperling index from a one-sided acceleration PSD in **(m/s^2)^2/Hz** (converted to
/// (cm/s^2)^2/Hz inside): `Wz = (2 sum_k B^2(f_k) G_cm(f_k) df)^0.15` over
/// `f_lo <= f_k <= f_hi` (Hz; [`SPERLING_BAND_HZ`] by default). The factor 2 (comfpy and
/// janiex convention) makes a pure sine reproduce the amplitude form `(a B)^0.3`; papers
/// that omit it get values smaller by 2^0.15 = 1.11.
///
/// # Errors
/// An invalid band or a band containing no PSD bin (see [`Psd::integrate`]).
pub fn sperling_from_psd(psd: &Psd, axis: Axis, f_lo: f64, f_hi: f64) -> Result<f64, RideError> {
    sperling_from_scaled_psd(psd, 1.0, axis, f_lo, f_hi)
}

/// [`sperling_from_psd`] of the PSD `psd * scale^2`, without forming that product: when
/// `2 integral B^2 G df` would overflow or underflow, `Wz` is still right
/// (`(P scale^2)^0.15 = P^0.15 scale^0.3`).
pub(crate) fn sperling_from_scaled_psd(
    psd: &Psd,
    scale: f64,
    axis: Axis,
    f_lo: f64,
    f_hi: f64,
) -> Result<f64, RideError> {
    let power = psd.integrate(f_lo, f_hi, |f| sperling_weighting(f, axis).powi(2))?;
    let weighted = non_negative(2.0 * CM_PER_M_SQUARED * power);
    Ok(if scale == 1.0 {
        weighted.powf(0.15)
    } else {
        weighted.powf(0.15) * scale.powf(0.3)
    })
}

/// Passenger-comfort wording of a Sperling index (Urban Rail Transit 2015, Table 4,
/// doi 10.1007/s40864-015-0007-8). The scale gives labels at Wz = 1, 2, 2.5, 3, 3.25, 3.5
/// and 4; the label reported is that of the highest scale point not above `wz`, and
/// "below just noticeable" under 1. NaN or negative input gives "undefined".
pub fn sperling_comfort(wz: f64) -> &'static str {
    match wz {
        w if w.is_nan() || w < 0.0 => "undefined (Wz must be a non-negative number)",
        w if w < 1.0 => "below just noticeable",
        w if w < 2.0 => "just noticeable",
        w if w < 2.5 => "clearly noticeable",
        w if w < 3.0 => "more pronounced but not unpleasant",
        w if w < 3.25 => "strong, irregular, but still tolerable",
        w if w < 3.5 => "very irregular",
        w if w < 4.0 => "extremely irregular, unpleasant; prolonged exposure intolerable",
        _ => "extremely unpleasant; prolonged exposure harmful",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Notes §4.1: for a 1 m/s^2 vertical sine at 5 Hz the B-form `(a B)^0.3` gives 3.741.
    #[test]
    fn b_form_at_5_hz() {
        let wz = (100.0 * sperling_weighting(5.0, Axis::Vertical)).powf(0.3);
        assert!((wz - 3.741).abs() < 0.001, "{wz}");
    }

    /// F(f) break points (notes §4.1 table) and domain.
    #[test]
    fn correction_break_points() {
        let v = |f| sperling_correction(f, Axis::Vertical);
        let l = |f| sperling_correction(f, Axis::Lateral);
        assert_eq!(v(0.4), None);
        assert_eq!(v(2.0), Some(0.325 * 4.0));
        assert_eq!(v(10.0), Some(4.0));
        assert_eq!(v(25.0), Some(1.0));
        assert_eq!(l(5.0), Some(20.0));
        assert_eq!(l(10.0), Some(6.5));
        assert_eq!(l(30.0), Some(1.0));
    }

    /// Scale wording follows the floor rule documented on `sperling_comfort`.
    #[test]
    fn comfort_scale() {
        assert_eq!(sperling_comfort(0.5), "below just noticeable");
        assert_eq!(sperling_comfort(2.4), "clearly noticeable");
        assert_eq!(sperling_comfort(2.5), "more pronounced but not unpleasant");
        assert!(sperling_comfort(4.2).starts_with("extremely unpleasant"));
        assert!(sperling_comfort(f64::NAN).starts_with("undefined"));
    }
}
