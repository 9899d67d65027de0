//! The oscillation of the air gaps at the end of a run: whether the levitation settles or
//! vibrates by itself, without reading plots.
//!
//! Over the last half of the record, each gap minus its least-squares line: the magnet whose
//! gap moves most (largest RMS); its dominant frequency, the peak of the Hann-windowed
//! periodogram (zero-padded to a grid finer than 1e-3 of the Nyquist frequency); its growth
//! rate, the least-squares slope of `ln |x|` at the extreme of each half period (exact for
//! `A e^{s t} cos(w t + phi)`, whose extremes are `e^{s t}` apart in proportion).

use super::Record;
use crate::model::Quantity;
use rustfft::{num_complex::Complex, FftPlanner};

/// The fitted oscillation of the gaps over the last half of a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillation {
    /// The magnet whose gap moves most (from 1).
    pub magnet: usize,
    /// Dominant frequency (Hz).
    pub frequency_hz: f64,
    /// Exponential growth rate of the amplitude (1/s): negative decays, positive grows.
    pub growth_rate: f64,
    /// Amplitude over the last period (m).
    pub amplitude: f64,
}

/// The oscillation of the gaps of `record` (see the module docs); `None` without gaps, with
/// fewer than 16 rows in the last half, or with fewer than two periods in it.
pub fn gap_oscillation(record: &Record) -> Option<Oscillation> {
    let gaps = record.columns_of(Quantity::Gap);
    let time = record.column_of(Quantity::Time, 0)?;
    let n = time.len();
    let first = n / 2;
    if gaps.is_empty() || n - first < 16 {
        return None;
    }
    let dt = (time[n - 1] - time[first]) / (n - 1 - first) as f64;
    if dt.is_nan() || dt <= 0.0 {
        return None;
    }
    let detrended: Vec<Vec<f64>> = gaps
        .iter()
        .map(|&c| detrend(&record.column_at(c)[first..]))
        .collect();
    let rms = |x: &Vec<f64>| x.iter().map(|v| v * v).sum::<f64>();
    let (j, x) = detrended
        .iter()
        .enumerate()
        .max_by(|a, b| rms(a.1).total_cmp(&rms(b.1)))?;
    if rms(x).is_nan() || rms(x) <= 0.0 {
        return None;
    }
    let f = dominant_frequency(x, dt)?;
    let (growth_rate, amplitude) = growth(x, dt, f)?;
    Some(Oscillation {
        magnet: record.channels[gaps[j]].index + 1,
        frequency_hz: f,
        growth_rate,
        amplitude,
    })
}

/// `x` minus its least-squares line.
fn detrend(x: &[f64]) -> Vec<f64> {
    let n = x.len() as f64;
    let mt = (n - 1.0) / 2.0;
    let mx = x.iter().sum::<f64>() / n;
    let (sxy, sxx) = x.iter().enumerate().fold((0.0, 0.0), |(a, b), (i, v)| {
        let t = i as f64 - mt;
        (a + t * (v - mx), b + t * t)
    });
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    x.iter()
        .enumerate()
        .map(|(i, v)| v - mx - slope * (i as f64 - mt))
        .collect()
}

/// The frequency (Hz) of the largest peak of the Hann-windowed periodogram of `x` sampled every
/// `dt` (s), DC excluded.
fn dominant_frequency(x: &[f64], dt: f64) -> Option<f64> {
    let n = x.len();
    let len = (4 * n).max(2048).next_power_of_two();
    let w = |i: usize| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
    let mut buf: Vec<Complex<f64>> = (0..len)
        .map(|i| Complex::new(if i < n { x[i] * w(i) } else { 0.0 }, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(len).process(&mut buf);
    // Past the window's main lobe at DC (two bins of the record).
    let skip = (2 * len / n).max(1);
    let (k, _) = buf[skip..len / 2]
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.norm_sqr().total_cmp(&b.1.norm_sqr()))?;
    let k = k + skip;
    // Parabolic interpolation on the log magnitude.
    let m = |i: usize| buf[i].norm().max(f64::MIN_POSITIVE).ln();
    let shift = if k + 1 < len / 2 {
        let (a, b, c) = (m(k - 1), m(k), m(k + 1));
        let d = a - 2.0 * b + c;
        if d < 0.0 {
            0.5 * (a - c) / d
        } else {
            0.0
        }
    } else {
        0.0
    };
    Some((k as f64 + shift) / (len as f64 * dt))
}

/// Growth rate (1/s) and last amplitude (m) of `x` sampled every `dt` (s) oscillating at `f`
/// (Hz): `ln |x|` at the extreme between each pair of zero crossings at least a quarter period
/// apart (parabolic interpolation), fitted by a line.
fn growth(x: &[f64], dt: f64, f: f64) -> Option<(f64, f64)> {
    let quarter = 0.25 / (f * dt);
    let mut zeros: Vec<usize> = Vec::new();
    for i in 0..x.len() - 1 {
        if (x[i] > 0.0) != (x[i + 1] > 0.0) && zeros.last().is_none_or(|&z| (i - z) as f64 >= quarter) {
            zeros.push(i);
        }
    }
    let peaks: Vec<(f64, f64, f64)> = zeros
        .windows(2)
        .filter_map(|w| {
            let i = (w[0] + 1..=w[1]).max_by(|&a, &b| x[a].abs().total_cmp(&x[b].abs()))?;
            if i == 0 || i + 1 >= x.len() {
                return None;
            }
            let (a, b, c) = (x[i - 1].abs(), x[i].abs(), x[i + 1].abs());
            let d = a - 2.0 * b + c;
            let (shift, peak) = if d < 0.0 {
                let sh = 0.5 * (a - c) / d;
                (sh, b - 0.25 * (a - c) * sh)
            } else {
                (0.0, b)
            };
            (peak > 0.0).then(|| ((i as f64 + shift) * dt, peak.ln(), peak))
        })
        .collect();
    if peaks.len() < 3 {
        return None;
    }
    let n = peaks.len() as f64;
    let (mt, my) = peaks
        .iter()
        .fold((0.0, 0.0), |s, p| (s.0 + p.0 / n, s.1 + p.1 / n));
    let sxx: f64 = peaks.iter().map(|p| (p.0 - mt).powi(2)).sum();
    let sxy: f64 = peaks.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    Some((sxy / sxx, peaks.last()?.2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Channel;

    fn record(signal: impl Fn(f64) -> f64, dt: f64, n: usize) -> Record {
        let channels = vec![
            Channel::new(Quantity::Time, 0),
            Channel::new(Quantity::Gap, 0),
            Channel::new(Quantity::Gap, 1),
        ];
        let mut data = Vec::new();
        for i in 0..n {
            let t = i as f64 * dt;
            data.extend([t, 0.0076 + 1e-7 * (3.0 * t).sin(), 0.0076 + 1e-6 * t + signal(t)]);
        }
        Record { channels, data }
    }

    /// A growing and a decaying damped cosine on a drifting gap, beside a smaller one: the
    /// fit names the magnet and gives the frequency within 0.5 % and the rate within 2 %.
    #[test]
    fn fits_frequency_and_growth_of_a_damped_cosine() {
        for (s, f) in [(0.8, 7.3), (-1.5, 12.0), (0.0, 3.1)] {
            let w = 2.0 * std::f64::consts::PI * f;
            let r = record(|t| 2e-5 * (s * t).exp() * (w * t + 0.4).cos(), 2e-3, 2500);
            let o = gap_oscillation(&r).expect("an oscillation");
            assert_eq!(o.magnet, 2);
            assert!((o.frequency_hz - f).abs() < 5e-3 * f, "{o:?} vs {f}");
            assert!(
                (o.growth_rate - s).abs() < 0.02 * s.abs().max(0.1),
                "{o:?} vs {s}"
            );
        }
    }
}
