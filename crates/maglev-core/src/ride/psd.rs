//! One-sided power spectral density by Welch's method of averaged modified periodograms.
//!
//! Scaling is that of `scipy.signal.welch(x, fs, window, nperseg, noverlap,
//! detrend='constant', return_onesided=True, scaling='density')` and of MATLAB `pwelch`:
//! for segments of `L` samples,
//! `G(f_k) = 2 / (fs * sum w_n^2) * |sum_n w_n x_n exp(-j 2 pi k n / L)|^2`, averaged over
//! the segments, with the DC bin and (for even `L`) the Nyquist bin not doubled. Hence
//! `sum_k G(f_k) * fs / L` equals the windowed mean square of the (detrended) segments,
//! which is the variance of a stationary record (Parseval).

use std::f64::consts::PI;

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

use super::error::{check_band, check_sample_rate, check_signal, RideError};

/// Default segment duration (s): 8 s gives a 0.125 Hz bin spacing, i.e. four bins in the
/// 0.5–1 Hz octave where the ISO 2631-1 and Sperling bands start.
pub const DEFAULT_SEGMENT_S: f64 = 8.0;

/// Data window applied to each Welch segment. All are the periodic ("DFT-even") forms used
/// by `scipy.signal.get_window`, i.e. `w_n` for `n = 0..L` with period `L`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// Hann, `w_n = 0.5 - 0.5 cos(2 pi n / L)`: the usual choice for random vibration.
    #[default]
    Hann,
    /// Hamming, `w_n = 0.54 - 0.46 cos(2 pi n / L)`.
    Hamming,
    /// Rectangular (scipy `boxcar`), `w_n = 1`.
    Rectangular,
}

impl Window {
    /// Window coefficients (dimensionless) for a segment of `len` samples.
    pub fn coefficients(self, len: usize) -> Vec<f64> {
        let period = len as f64;
        (0..len)
            .map(|n| {
                let c = (2.0 * PI * n as f64 / period).cos();
                match self {
                    Window::Hann => 0.5 - 0.5 * c,
                    Window::Hamming => 0.54 - 0.46 * c,
                    Window::Rectangular => 1.0,
                }
            })
            .collect()
    }
}

/// Trend removed from each segment before windowing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Detrend {
    /// Keep the segment as it is.
    None,
    /// Subtract the segment mean (scipy `detrend='constant'`).
    #[default]
    Mean,
}

/// Settings of Welch's method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchOptions {
    /// Data window for each segment (default Hann).
    pub window: Window,
    /// Segment length (samples). `None` chooses it with the rule below.
    ///
    /// **Default rule.** 8 s segments ([`DEFAULT_SEGMENT_S`], 0.125 Hz bins), shortened so
    /// that at least 2 overlapping segments fit the record: `L = min(L_res, L_2)`, where
    /// `L_res = round(8 s * fs)` and `L_2` is the longest segment that still leaves 2
    /// overlapping segments (about N / (2 - overlap) samples; never below 2 samples, so
    /// records of 2–3 samples get one segment). A 4 s crossing sampled at 500 Hz (N = 2000)
    /// thus gets L = 1333 (2.67 s, 0.375 Hz bins, 2 segments that use the whole record); a
    /// 60 s record at 1 kHz gets L = 8000 (0.125 Hz bins, 14 segments): long records are
    /// averaged over more segments, not given longer ones, so the bin spacing stays 0.125 Hz
    /// and the estimate's variance falls with the record length. Power-of-two lengths are not
    /// needed: rustfft handles any length.
    pub segment_length: Option<usize>,
    /// Fraction of a segment shared with the next one, in [0, 1) (default 0.5). The overlap
    /// in samples is `floor(overlap * L)`, a product within 1e-9 of an integer being taken
    /// as that integer so that e.g. 0.3 * 10 gives 3.
    pub overlap: f64,
    /// Trend removed from each segment (default mean, as scipy `detrend='constant'`).
    pub detrend: Detrend,
}

/// The default Welch window: Hann.
pub const DEFAULT_WINDOW: Window = Window::Hann;
/// The default overlap of consecutive Welch segments (fraction): one half.
pub const DEFAULT_OVERLAP: f64 = 0.5;

impl Default for WelchOptions {
    fn default() -> Self {
        Self {
            window: DEFAULT_WINDOW,
            segment_length: None,
            overlap: DEFAULT_OVERLAP,
            detrend: Detrend::Mean,
        }
    }
}

/// A one-sided power spectral density on bins `f_k = k * resolution_hz`, `k = 0..=L/2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Bin frequencies (Hz), from 0 up to the Nyquist frequency.
    pub frequency_hz: Vec<f64>,
    /// One-sided density at each bin (signal unit^2/Hz, e.g. (m/s^2)^2/Hz or g^2/Hz).
    pub density: Vec<f64>,
    /// Bin spacing `fs / segment_length` (Hz).
    pub resolution_hz: f64,
    /// Segment length used (samples).
    pub segment_length: usize,
    /// Number of segments averaged.
    pub segments: usize,
    /// Overlap actually used: overlap samples / segment length (fraction).
    pub overlap: f64,
    /// Data window used.
    pub window: Window,
}

impl Psd {
    /// The same spectrum with every density multiplied by `factor` (e.g. `1/g^2` to go from
    /// (m/s^2)^2/Hz to g^2/Hz, or `1e4` to (cm/s^2)^2/Hz).
    pub fn scaled(&self, factor: f64) -> Psd {
        Psd {
            frequency_hz: self.frequency_hz.clone(),
            density: self.density.iter().map(|g| g * factor).collect(),
            ..*self
        }
    }

    /// The spectrum of a signal `scale` times larger: every density times `scale^2`,
    /// multiplied in two steps so that a representable result is not lost to an
    /// intermediate overflow (`+inf` when the result is too large).
    pub(crate) fn rescaled(self, scale: f64) -> Psd {
        if scale == 1.0 {
            return self;
        }
        Psd {
            density: self.density.iter().map(|g| g * scale * scale).collect(),
            ..self
        }
    }

    /// Sum of `G(f_k) * resolution_hz` over all bins (unit^2): the mean square of the
    /// detrended record (its variance with [`Detrend::Mean`]).
    pub fn total_power(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.resolution_hz
    }

    /// Rectangle-rule integral `sum_k weight(f_k) * G(f_k) * resolution_hz` over the bins
    /// with `f_lo <= f_k <= f_hi` (Hz), in unit^2 times the unit of `weight`. Each bin counts
    /// with its full width; bins are not split at the band edges.
    ///
    /// # Errors
    /// [`RideError::InvalidBand`] unless `0 <= f_lo < f_hi` are finite;
    /// [`RideError::EmptyBand`] if no bin lies in the band.
    pub fn integrate(&self, f_lo: f64, f_hi: f64, weight: impl Fn(f64) -> f64) -> Result<f64, RideError> {
        check_band(f_lo, f_hi)?;
        let mut bins = 0usize;
        let mut sum = 0.0;
        for (&f, &g) in self.frequency_hz.iter().zip(&self.density) {
            if f >= f_lo && f <= f_hi {
                bins += 1;
                sum += weight(f) * g;
            }
        }
        if bins == 0 {
            return Err(RideError::EmptyBand {
                f_lo,
                f_hi,
                resolution_hz: self.resolution_hz,
                f_max: self.frequency_hz.last().copied().unwrap_or(0.0),
            });
        }
        Ok(sum * self.resolution_hz)
    }

    /// Unweighted band power `integral G df` over `[f_lo, f_hi]` (unit^2); see
    /// [`Psd::integrate`] for the rule and errors.
    pub fn band_power(&self, f_lo: f64, f_hi: f64) -> Result<f64, RideError> {
        self.integrate(f_lo, f_hi, |_| 1.0)
    }
}

/// Welch one-sided PSD of `signal` sampled at `fs` (Hz), in signal unit^2/Hz.
///
/// Segments start every `L - noverlap` samples; trailing samples that do not fill a
/// segment are not used (as in scipy). Records of very large or very small values (beyond
/// about 1e77 or below 1e-77) are analysed divided by a power of two, which is exact, so the
/// squares do not overflow or underflow; a density too large for `f64` is `+inf`, never NaN.
///
/// # Errors
/// Fewer than 2 samples, a non-finite sample, a non-positive sample rate, a segment length
/// below 2 or above the record length, or an overlap outside [0, 1).
pub fn welch(signal: &[f64], fs: f64, opts: &WelchOptions) -> Result<Psd, RideError> {
    let (psd, scale) = welch_scaled(signal, fs, opts)?;
    Ok(psd.rescaled(scale))
}

/// The Welch PSD of `signal / scale` and `scale`, the power of two of
/// [`power_of_two_scale`]: the PSD of `signal` is this one times `scale^2`.
pub(crate) fn welch_scaled(signal: &[f64], fs: f64, opts: &WelchOptions) -> Result<(Psd, f64), RideError> {
    check_signal(signal)?;
    check_sample_rate(fs)?;
    check_overlap(opts.overlap)?;
    let len = match opts.segment_length {
        Some(len) => check_segment_length(len, signal.len())?,
        None => default_segment_length(signal.len(), fs, opts.overlap),
    };
    let noverlap = overlap_samples(opts.overlap, len);
    let scale = power_of_two_scale(signal);
    let psd = if scale == 1.0 {
        averaged_periodogram(signal, fs, opts, len, noverlap)
    } else {
        let unit: Vec<f64> = signal.iter().map(|x| x / scale).collect();
        averaged_periodogram(&unit, fs, opts, len, noverlap)
    };
    Ok((psd, scale))
}

/// The power of two `2^k` that brings the largest |x| of `signal` into [1, 2) when it lies
/// outside `2^-256..2^256` (about 1e-77 to 1e77), else 1. Dividing by a power of two is exact
/// and commutes with every step of the analysis (sums, products, FFT, square roots of
/// squares), so results scaled back are those of the unscaled computation whenever that one
/// neither overflows nor underflows.
pub(crate) fn power_of_two_scale(signal: &[f64]) -> f64 {
    let max = signal.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if !max.is_finite() || max == 0.0 {
        return 1.0;
    }
    // Unbiased binary exponent of max; subnormals count as the smallest normal exponent.
    let exponent = (((max.to_bits() >> 52) & 0x7ff) as i32 - 1023).max(-1022);
    if (-256..=256).contains(&exponent) {
        1.0
    } else {
        f64::from_bits(((exponent + 1023) as u64) << 52)
    }
}

/// The segment length the default rule of [`WelchOptions::segment_length`] picks for a
/// record of `samples` samples at `fs` (Hz) with the given overlap fraction.
pub fn default_segment_length(samples: usize, fs: f64, overlap: f64) -> usize {
    let n = samples as f64;
    let for_resolution = (DEFAULT_SEGMENT_S * fs).round();
    let for_two = (n / (2.0 - overlap)).floor();
    let wanted = for_resolution.min(for_two);
    let mut len = (wanted.max(2.0) as usize).min(samples);
    // Shorten until two overlapping segments fit (the overlap is rounded to samples).
    while len > 2 && len + (len - overlap_samples(overlap, len)) > samples {
        len -= 1;
    }
    len.max(2).min(samples)
}

fn check_overlap(overlap: f64) -> Result<(), RideError> {
    if overlap.is_finite() && (0.0..1.0).contains(&overlap) {
        Ok(())
    } else {
        Err(RideError::InvalidOverlap(overlap))
    }
}

fn check_segment_length(len: usize, samples: usize) -> Result<usize, RideError> {
    if len < 2 {
        Err(RideError::InvalidSegmentLength(len))
    } else if len > samples {
        Err(RideError::TooFewSamples {
            got: samples,
            needed: len,
        })
    } else {
        Ok(len)
    }
}

/// Overlap in samples: `floor(overlap * len)`, snapping products within 1e-9 of an integer,
/// and always below `len`.
fn overlap_samples(overlap: f64, len: usize) -> usize {
    let exact = overlap * len as f64;
    let nearest = exact.round();
    let samples = if (exact - nearest).abs() < 1e-9 {
        nearest
    } else {
        exact.floor()
    };
    (samples.max(0.0) as usize).min(len.saturating_sub(1))
}

/// Averages the one-sided modified periodograms of all full segments.
fn averaged_periodogram(signal: &[f64], fs: f64, opts: &WelchOptions, len: usize, noverlap: usize) -> Psd {
    let window = opts.window.coefficients(len);
    let window_power: f64 = window.iter().map(|w| w * w).sum();
    let step = len - noverlap;
    let segments = (signal.len() - len) / step + 1;
    let bins = len / 2 + 1;

    let fft = FftPlanner::<f64>::new().plan_fft_forward(len);
    let mut buffer = vec![Complex64::new(0.0, 0.0); len];
    let mut scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    let mut power = vec![0.0; bins];

    for segment in signal.windows(len).step_by(step).take(segments) {
        let offset = match opts.detrend {
            Detrend::None => 0.0,
            Detrend::Mean => segment.iter().sum::<f64>() / len as f64,
        };
        for ((b, &x), &w) in buffer.iter_mut().zip(segment).zip(&window) {
            *b = Complex64::new((x - offset) * w, 0.0);
        }
        fft.process_with_scratch(&mut buffer, &mut scratch);
        for (p, b) in power.iter_mut().zip(&buffer) {
            *p += b.norm_sqr();
        }
    }

    let scale = 1.0 / (fs * window_power * segments as f64);
    let density = power
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let is_nyquist = len % 2 == 0 && k == len / 2;
            let one_sided = if k == 0 || is_nyquist { 1.0 } else { 2.0 };
            one_sided * scale * p
        })
        .collect();
    let resolution_hz = fs / len as f64;
    Psd {
        frequency_hz: (0..bins).map(|k| k as f64 * resolution_hz).collect(),
        density,
        resolution_hz,
        segment_length: len,
        segments,
        overlap: noverlap as f64 / len as f64,
        window: opts.window,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rule of `WelchOptions::segment_length` on the worked examples of its doc comment.
    #[test]
    fn default_segment_rule_examples() {
        assert_eq!(default_segment_length(2000, 500.0, 0.5), 1333);
        // 60 s at 1 kHz: 8 s segments (8000 samples), not longer ones.
        assert_eq!(default_segment_length(60_000, 1000.0, 0.5), 8000);
        // An hour at 1 kHz still gets 8 s segments.
        assert_eq!(default_segment_length(3_600_000, 1000.0, 0.5), 8000);
        // 20 s at 500 Hz: the 8 s resolution floor wins (4000 samples, 4 segments).
        assert_eq!(default_segment_length(10_000, 500.0, 0.5), 4000);
        assert_eq!(default_segment_length(2, 500.0, 0.5), 2);
        assert_eq!(default_segment_length(3, 500.0, 0.0), 2);
    }

    /// The default always leaves at least two segments when the record has 4+ samples.
    #[test]
    fn default_segment_rule_leaves_two_segments() {
        for samples in 4..300 {
            for overlap in [0.0, 0.25, 0.5, 0.75, 0.9] {
                let len = default_segment_length(samples, 50.0, overlap);
                let step = len - overlap_samples(overlap, len);
                assert!(len + step <= samples, "{samples} {overlap} {len}");
            }
        }
    }

    /// Overlap rounding absorbs binary representation error of the fraction.
    #[test]
    fn overlap_samples_snaps_to_integers() {
        assert_eq!(overlap_samples(0.3, 10), 3);
        assert_eq!(overlap_samples(0.7, 10), 7);
        assert_eq!(overlap_samples(0.5, 1333), 666);
        assert_eq!(overlap_samples(0.2, 375), 75);
        assert_eq!(overlap_samples(0.999_999, 2), 1);
    }

    /// Periodic Hann window, as scipy.signal.get_window('hann', 4): [0, 0.5, 1, 0.5].
    #[test]
    fn hann_is_periodic() {
        let w = Window::Hann.coefficients(4);
        let expected = [0.0, 0.5, 1.0, 0.5];
        for (a, b) in w.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15);
        }
    }
}
