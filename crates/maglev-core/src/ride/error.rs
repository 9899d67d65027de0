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
        "sample {index} is not finite ({value}); remove or interpolate NaN/infinite samples \
         before the ride-quality analysis"
    )]
    NonFiniteSample {
        /// Zero-based index of the first offending sample.
        index: usize,
        /// The offending value.
        value: f64,
    },

    /// The sample rate is zero, negative or not finite (Hz).
    #[error(
        "sample rate must be a positive finite number of Hz, got {0}; \
         pass the rate at which the signal was sampled"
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
        "Welch overlap must be a fraction in [0, 1), got {0}; \
         0.5 (50 %) is the usual choice for Hann windows"
    )]
    InvalidOverlap(f64),

    /// An integration band is empty, reversed, negative or not finite (Hz).
    #[error(
        "frequency band [{f_lo}, {f_hi}] Hz is invalid; \
         give finite limits with 0 <= f_lo < f_hi"
    )]
    InvalidBand {
        /// Lower band edge (Hz).
        f_lo: f64,
        /// Upper band edge (Hz).
        f_hi: f64,
    },

    /// No PSD bin lies inside the integration band (Hz).
    #[error(
        "no PSD bin lies in [{f_lo}, {f_hi}] Hz (bin spacing {resolution_hz} Hz, \
         last bin {f_max} Hz); use a longer segment, a higher sample rate or a wider band"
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
        "cannot pre-warp the {corner_hz} Hz corner at a sample rate of {fs} Hz \
         (it must lie below fs/2); raise the sample rate or filter without pre-warping"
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
         (the F(f) table starts at 0.5 Hz); got amplitude {amplitude} m/s^2 at {frequency_hz} Hz"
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
        "limit curve '{name}': vertex {index} frequency {frequency_hz} Hz is not above \
         vertex {previous}'s {previous_hz} Hz; list vertices in strictly increasing frequency \
         without repeats"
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
        "limit curve '{name}': vertex {index} has frequency {frequency_hz} Hz; \
         log-log interpolation needs finite frequencies > 0 Hz"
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
        "limit curve '{name}': vertex {index} has limit {limit} g^2/Hz; \
         log-log interpolation needs finite limits > 0 g^2/Hz"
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
