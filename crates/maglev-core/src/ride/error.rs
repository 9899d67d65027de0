//! Error type of the ride-quality module and the input checks shared by its functions.

use thiserror::Error;

/// Everything that can go wrong in ride-quality analysis. No function of [`crate::ride`]
/// panics on bad input; it returns one of these instead.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RideError {
    /// The record is shorter than the analysis needs (`got` and `needed` in samples).
    #[error(
        "too few samples: got {got}, need at least {needed}; \
         supply a longer record or choose a shorter Welch segment_length"
    )]
    TooFewSamples {
        /// Samples supplied.
        got: usize,
        /// Samples required (2, or the requested segment length).
        needed: usize,
    },

    /// A sample is NaN or infinite.
    #[error(
        "sample {index} is not finite ({}); remove or interpolate NaN/infinite samples \
         before the ride-quality analysis",
        compact_number(*.value)
    )]
    NonFiniteSample {
        /// Zero-based index of the first offending sample.
        index: usize,
        /// The offending value.
        value: f64,
    },

    /// The sample rate is zero, negative or not finite (Hz).
    #[error(
        "sample rate must be a positive finite number of Hz, got {}; \
         pass the rate at which the signal was sampled",
        compact_number(*.0)
    )]
    InvalidSampleRate(f64),

    /// The requested Welch segment length is below 2 samples.
    #[error(
        "Welch segment_length must be at least 2 samples, got {0}; \
         use a longer segment or None for the default"
    )]
    InvalidSegmentLength(usize),

    /// The Welch overlap fraction is outside [0, 1) or not finite.
    #[error(
        "Welch overlap must be a fraction in [0, 1), got {}; \
         0.5 (50 %) is the usual choice for Hann windows",
        compact_number(*.0)
    )]
    InvalidOverlap(f64),

    /// An integration band is empty, reversed, negative or not finite (Hz).
    #[error(
        "frequency band [{}, {}] Hz is invalid; \
         give finite limits with 0 <= f_lo < f_hi",
        compact_number(*.f_lo),
        compact_number(*.f_hi)
    )]
    InvalidBand {
        /// Lower band edge (Hz).
        f_lo: f64,
        /// Upper band edge (Hz).
        f_hi: f64,
    },

    /// No PSD bin lies inside the integration band (Hz).
    #[error(
        "no PSD bin lies in [{}, {}] Hz (bin spacing {} Hz, \
         last bin {} Hz); use a longer segment, a higher sample rate or a wider band",
        compact_number(*.f_lo),
        compact_number(*.f_hi),
        compact_number(*.resolution_hz),
        compact_number(*.f_max)
    )]
    EmptyBand {
        /// Lower band edge (Hz).
        f_lo: f64,
        /// Upper band edge (Hz).
        f_hi: f64,
        /// PSD bin spacing (Hz).
        resolution_hz: f64,
        /// Highest PSD bin frequency (Hz).
        f_max: f64,
    },

    /// Pre-warping a weighting filter needs every corner frequency below Nyquist.
    #[error(
        "cannot pre-warp the {} Hz corner at a sample rate of {} Hz \
         (it must lie below fs/2); raise the sample rate or filter without pre-warping",
        compact_number(*.corner_hz),
        compact_number(*.fs)
    )]
    PrewarpAboveNyquist {
        /// The offending corner frequency (Hz).
        corner_hz: f64,
        /// Sample rate (Hz).
        fs: f64,
    },

    /// Sperling amplitude-form input outside its domain.
    #[error(
        "Sperling sine form needs a finite amplitude >= 0 m/s^2 and a frequency >= 0.5 Hz \
         (the F(f) table starts at 0.5 Hz); got amplitude {} m/s^2 at {} Hz",
        compact_number(*.amplitude),
        compact_number(*.frequency_hz)
    )]
    InvalidSine {
        /// Acceleration amplitude (m/s^2).
        amplitude: f64,
        /// Frequency (Hz).
        frequency_hz: f64,
    },

    /// A limit curve has fewer than two vertices.
    #[error(
        "limit curve '{name}' has {count} vertices; at least 2 (f [Hz], G [g^2/Hz]) \
         vertices are needed to interpolate"
    )]
    TooFewVertices {
        /// Curve name.
        name: String,
        /// Vertices supplied.
        count: usize,
    },

    /// A limit-curve vertex frequency is not above the previous one (Hz).
    #[error(
        "limit curve '{name}': vertex {index} frequency {} Hz is not above \
         vertex {previous}'s {} Hz; list vertices in strictly increasing frequency \
         without repeats",
        compact_number(*.frequency_hz),
        compact_number(*.previous_hz)
    )]
    UnsortedVertex {
        /// Curve name.
        name: String,
        /// Zero-based index of the offending vertex.
        index: usize,
        /// Its frequency (Hz).
        frequency_hz: f64,
        /// Zero-based index of the previous vertex.
        previous: usize,
        /// The previous vertex's frequency (Hz).
        previous_hz: f64,
    },

    /// A limit-curve vertex frequency is zero, negative or not finite (Hz).
    #[error(
        "limit curve '{name}': vertex {index} has frequency {} Hz; \
         log-log interpolation needs finite frequencies > 0 Hz",
        compact_number(*.frequency_hz)
    )]
    NonPositiveFrequency {
        /// Curve name.
        name: String,
        /// Zero-based index of the offending vertex.
        index: usize,
        /// Its frequency (Hz).
        frequency_hz: f64,
    },

    /// A limit-curve vertex level is zero, negative or not finite (g^2/Hz).
    #[error(
        "limit curve '{name}': vertex {index} has limit {} g^2/Hz; \
         log-log interpolation needs finite limits > 0 g^2/Hz",
        compact_number(*.limit)
    )]
    NonPositiveLimit {
        /// Curve name.
        name: String,
        /// Zero-based index of the offending vertex.
        index: usize,
        /// Its PSD limit (g^2/Hz).
        limit: f64,
    },
}

/// `x` written compactly for messages: as Rust prints it when that takes at most 10
/// characters (`0.35`, `500`, `1e-7` as `0.0000001`), else rounded to 6 significant digits,
/// in positional form for magnitudes from 1e-4 to below 1e9 (`0.15` for
/// 0.14999999999999997) and in exponent form outside (`1e308`, `1.23457e-12`); `inf`,
/// `-inf` and `NaN` as such.
pub fn compact_number(x: f64) -> String {
    let plain = x.to_string();
    if plain.len() <= 10 || !x.is_finite() {
        return plain;
    }
    let sci = format!("{x:.5e}");
    let (mantissa, exponent) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    if (-4..9).contains(&exponent) {
        let decimals = (5 - exponent).max(0) as usize;
        trim_fraction(&format!("{x:.decimals$}")).to_string()
    } else {
        format!("{}e{exponent}", trim_fraction(mantissa))
    }
}

/// `s` without trailing zeros after a decimal point (and without the point if bare).
fn trim_fraction(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// Checks the sample rate: positive and finite (Hz).
pub(crate) fn check_sample_rate(fs: f64) -> Result<(), RideError> {
    if fs.is_finite() && fs > 0.0 {
        Ok(())
    } else {
        Err(RideError::InvalidSampleRate(fs))
    }
}

/// Checks a record: at least two samples, all finite.
pub(crate) fn check_signal(signal: &[f64]) -> Result<(), RideError> {
    if signal.len() < 2 {
        return Err(RideError::TooFewSamples {
            got: signal.len(),
            needed: 2,
        });
    }
    match signal.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(RideError::NonFiniteSample {
            index,
            value: signal[index],
        }),
        None => Ok(()),
    }
}

/// Checks an integration band: finite, 0 <= f_lo < f_hi (Hz).
pub(crate) fn check_band(f_lo: f64, f_hi: f64) -> Result<(), RideError> {
    if f_lo.is_finite() && f_hi.is_finite() && f_lo >= 0.0 && f_lo < f_hi {
        Ok(())
    } else {
        Err(RideError::InvalidBand { f_lo, f_hi })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Short exact forms are kept; long ones get 6 significant digits (positional from 1e-4
    /// to below 1e9, exponent outside); specials as Rust writes them.
    #[test]
    fn compact_numbers() {
        let c = compact_number;
        assert_eq!(c(0.35), "0.35");
        assert_eq!(c(500.0), "500");
        assert_eq!(c(-2.5), "-2.5");
        assert_eq!(c(0.0), "0");
        assert_eq!(c(0.14999999999999997), "0.15");
        assert_eq!(c(-0.30000000000000004), "-0.3");
        assert_eq!(c(1e308), "1e308");
        assert_eq!(c(-1.7976931348623157e308), "-1.79769e308");
        assert_eq!(c(5e-324), "4.94066e-324");
        assert_eq!(c(1.234567891e-12), "1.23457e-12");
        assert_eq!(c(12345.678901), "12345.7");
        assert_eq!(c(9.99999999e-3), "0.01");
        assert_eq!(c(f64::INFINITY), "inf");
        assert_eq!(c(f64::NAN), "NaN");
        // The message of an empty band at --rate 1e308 stays short.
        let e = RideError::EmptyBand {
            f_lo: 0.5,
            f_hi: 80.0,
            resolution_hz: 5e307,
            f_max: 5e307,
        };
        assert_eq!(
            e.to_string(),
            "no PSD bin lies in [0.5, 80] Hz (bin spacing 5e307 Hz, last bin 5e307 Hz); use a longer segment, a higher sample rate or a wider band"
        );
    }
}
