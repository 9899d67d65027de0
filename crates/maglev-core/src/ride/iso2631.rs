//! ISO 2631-1:1997 whole-body vibration frequency weightings (and EN 12299 Wb), the weighted
//! RMS acceleration and the Annex C comfort wording.
//!
//! Each weighting is the product of analog stages (s = j 2 pi f, w_i = 2 pi f_i):
//! - high-pass band limit `s^2 / (s^2 + s w1/Q1 + w1^2)`, Q1 = 1/sqrt(2);
//! - low-pass band limit `w2^2 / (s^2 + s w2/Q2 + w2^2)`, Q2 = 1/sqrt(2);
//! - acceleration–velocity transition `(1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)`
//!   (numerator 1 when f3 is infinite);
//! - upward step `K (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2)` with
//!   K = (f5/f6)^2 for ISO 2631-1 (so the step tends to 1 at high frequency; Wk(1 Hz) = 0.48)
//!   and K = 0.4 for EN 12299 Wb.
//!
//! Constants: ISO 2631-1:1997 Annex A as transcribed in Project Chrono `ChFilters.cpp`,
//! janiex/SimulinkMatlab `ISO2631.m` and comfpy `filters.py` (see the `docs/ride-quality.md` §3.2, §5).

use std::f64::consts::{FRAC_1_SQRT_2, PI};

use rustfft::num_complex::Complex64;

use super::error::{check_sample_rate, check_signal, RideError};
use super::psd::{power_of_two_scale, Psd};

/// Lower edge of the ISO 2631-1 comfort/health evaluation band (Hz).
pub const ISO_F_LO_HZ: f64 = 0.5;
/// Upper edge of the ISO 2631-1 comfort/health evaluation band (Hz).
pub const ISO_F_HI_HZ: f64 = 80.0;

/// A whole-body vibration frequency weighting (dimensionless gain versus frequency).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// ISO 2631-1 Wk: vertical (z) acceleration, seated/standing/recumbent.
    Wk,
    /// ISO 2631-1 Wd: horizontal (x, y) acceleration; also EN 12299 Wd.
    Wd,
    /// ISO 2631-1 Wc: seat-back x-axis acceleration.
    Wc,
    /// ISO 2631-1 We: rotational acceleration.
    We,
    /// ISO 2631-1 Wj: vertical acceleration under the head of a recumbent person.
    Wj,
    /// ISO 2631-1 Wf: vertical acceleration, motion sickness (evaluate over 0.1–0.5 Hz).
    Wf,
    /// EN 12299 Wb: vertical acceleration for railway ride comfort (step gain K = 0.4).
    Wb,
}

/// Acceleration–velocity transition stage (Hz; `f3 = None` means infinite).
struct Transition {
    f3: Option<f64>,
    f4: f64,
    q4: f64,
}

/// Upward-step stage (Hz) and its DC gain.
struct Step {
    f5: f64,
    q5: f64,
    f6: f64,
    q6: f64,
    dc_gain: f64,
}

/// Stage constants of one weighting (Hz).
struct Params {
    f1: f64,
    f2: f64,
    transition: Option<Transition>,
    step: Option<Step>,
}

const fn iso_step(f5: f64, q5: f64, f6: f64, q6: f64) -> Step {
    Step {
        f5,
        q5,
        f6,
        q6,
        dc_gain: (f5 / f6) * (f5 / f6),
    }
}

const fn transition(f3: f64, f4: f64, q4: f64) -> Option<Transition> {
    Some(Transition { f3: Some(f3), f4, q4 })
}

impl Weighting {
    /// Short label, e.g. `"Wk (ISO 2631-1, vertical)"`.
    pub fn label(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk (ISO 2631-1, vertical)",
            Weighting::Wd => "Wd (ISO 2631-1, horizontal)",
            Weighting::Wc => "Wc (ISO 2631-1, seat-back x)",
            Weighting::We => "We (ISO 2631-1, rotational)",
            Weighting::Wj => "Wj (ISO 2631-1, recumbent head)",
            Weighting::Wf => "Wf (ISO 2631-1, motion sickness)",
            Weighting::Wb => "Wb (EN 12299, vertical)",
        }
    }

    fn params(self) -> Params {
        let (f1, f2) = (0.4, 100.0);
        match self {
            Weighting::Wk => Params {
                f1,
                f2,
                transition: transition(12.5, 12.5, 0.63),
                step: Some(iso_step(2.37, 0.91, 3.35, 0.91)),
            },
            Weighting::Wd => Params {
                f1,
                f2,
                transition: transition(2.0, 2.0, 0.63),
                step: None,
            },
            Weighting::Wc => Params {
                f1,
                f2,
                transition: transition(8.0, 8.0, 0.63),
                step: None,
            },
            Weighting::We => Params {
                f1,
                f2,
                transition: transition(1.0, 1.0, 0.63),
                step: None,
            },
            Weighting::Wj => Params {
                f1,
                f2,
                transition: None,
                step: Some(iso_step(3.75, 0.91, 5.32, 0.91)),
            },
            Weighting::Wf => Params {
                f1: 0.08,
                f2: 0.63,
                transition: Some(Transition {
                    f3: None,
                    f4: 0.25,
                    q4: 0.86,
                }),
                step: Some(iso_step(0.0625, 0.80, 0.10, 0.80)),
            },
            Weighting::Wb => Params {
                f1,
                f2,
                transition: transition(16.0, 16.0, 0.63),
                step: Some(Step {
                    f5: 2.5,
                    q5: 0.8,
                    f6: 4.0,
                    q6: 0.8,
                    dc_gain: 0.4,
                }),
            },
        }
    }

    /// Analog stages with every corner angular frequency passed through `warp` (rad/s).
    fn analog_sections(self, warp: impl Fn(f64) -> f64) -> Vec<AnalogBiquad> {
        let p = self.params();
        let w = |f: f64| warp(2.0 * PI * f);
        let (w1, w2) = (w(p.f1), w(p.f2));
        let mut sections = vec![
            AnalogBiquad {
                num: [1.0, 0.0, 0.0],
                den: [1.0, w1 / FRAC_1_SQRT_2, w1 * w1],
            },
            AnalogBiquad {
                num: [0.0, 0.0, w2 * w2],
                den: [1.0, w2 / FRAC_1_SQRT_2, w2 * w2],
            },
        ];
        if let Some(t) = &p.transition {
            let w4 = w(t.f4);
            let inv_w3 = t.f3.map_or(0.0, |f3| 1.0 / w(f3));
            sections.push(AnalogBiquad {
                num: [0.0, inv_w3, 1.0],
                den: [1.0 / (w4 * w4), 1.0 / (t.q4 * w4), 1.0],
            });
        }
        if let Some(s) = &p.step {
            let (w5, w6) = (w(s.f5), w(s.f6));
            let k = s.dc_gain;
            sections.push(AnalogBiquad {
                num: [k / (w5 * w5), k / (s.q5 * w5), k],
                den: [1.0 / (w6 * w6), 1.0 / (s.q6 * w6), 1.0],
            });
        }
        sections
    }

    /// Finite corner frequencies of the stages (Hz).
    fn corners_hz(self) -> Vec<f64> {
        let p = self.params();
        let mut corners = vec![p.f1, p.f2];
        if let Some(t) = &p.transition {
            corners.extend(t.f3);
            corners.push(t.f4);
        }
        if let Some(s) = &p.step {
            corners.extend([s.f5, s.f6]);
        }
        corners
    }

    /// Complex analog response `W(j 2 pi f)` at frequency `f` (Hz).
    pub fn response(self, f: f64) -> Complex64 {
        let s = Complex64::new(0.0, 2.0 * PI * f);
        self.analog_sections(|w| w)
            .iter()
            .map(|section| section.eval(s))
            .product()
    }

    /// Weighting factor `|W(f)|` (dimensionless) at frequency `f` (Hz).
    pub fn magnitude(self, f: f64) -> f64 {
        self.response(f).norm()
    }
}

/// `(num[0] s^2 + num[1] s + num[2]) / (den[0] s^2 + den[1] s + den[2])`.
struct AnalogBiquad {
    num: [f64; 3],
    den: [f64; 3],
}

impl AnalogBiquad {
    fn eval(&self, s: Complex64) -> Complex64 {
        let poly = |c: &[f64; 3]| (s * c[0] + c[1]) * s + c[2];
        poly(&self.num) / poly(&self.den)
    }

    /// Bilinear transform `s = k (1 - 1/z) / (1 + 1/z)`, `k = 2 fs` (1/s).
    fn bilinear(&self, k: f64) -> Biquad {
        let map = |c: &[f64; 3]| {
            let (c2, c1, c0) = (c[0] * k * k, c[1] * k, c[2]);
            [c2 + c1 + c0, 2.0 * (c0 - c2), c2 - c1 + c0]
        };
        let b = map(&self.num);
        let a = map(&self.den);
        Biquad {
            b: [b[0] / a[0], b[1] / a[0], b[2] / a[0]],
            a: [a[1] / a[0], a[2] / a[0]],
            state: [0.0; 2],
        }
    }
}

/// Digital second-order section in transposed direct form II.
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    state: [f64; 2],
}

impl Biquad {
    fn step(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.state[0];
        self.state[0] = self.b[1] * x - self.a[0] * y + self.state[1];
        self.state[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

/// Frequency-domain weighted RMS `a_w = sqrt(sum_k |W(f_k)|^2 G(f_k) df)` (m/s^2 for an
/// acceleration PSD in (m/s^2)^2/Hz) over the bins with `f_lo <= f_k <= f_hi` (Hz).
/// ISO 2631-1 comfort and health use [`ISO_F_LO_HZ`]–[`ISO_F_HI_HZ`] (0.5–80 Hz).
///
/// # Errors
/// An invalid band or a band containing no PSD bin (see [`Psd::integrate`]).
pub fn weighted_rms_from_psd(
    psd: &Psd,
    weighting: Weighting,
    f_lo: f64,
    f_hi: f64,
) -> Result<f64, RideError> {
    let power = psd.integrate(f_lo, f_hi, |f| weighting.magnitude(f).powi(2))?;
    Ok(non_negative(power).sqrt())
}

/// `x`, or 0 when negative (rounding); NaN stays NaN (`f64::max` would turn it into 0).
pub(crate) fn non_negative(x: f64) -> f64 {
    if x < 0.0 {
        0.0
    } else {
        x
    }
}

/// Time-domain weighting of `signal` sampled at `fs` (Hz): the analog stages discretised
/// by the plain bilinear transform as a cascade of second-order sections, started from rest.
/// Output in the unit of the input. Works at any sample rate; the bilinear frequency
/// compression makes it read low near Nyquist (about -0.3 dB at 80 Hz for Wk at 1 kHz,
/// -1.3 dB at 500 Hz), so use fs >= 500 Hz or [`filter_with`] with pre-warping. Discard
/// the first few seconds of output (the 0.4 Hz high-pass settles slowly).
///
/// Records of very large or very small values are filtered divided by a power of two (exact)
/// so that the filter states do not overflow; an output too large for `f64` is `+inf`.
///
/// # Errors
/// Fewer than 2 samples, a non-finite sample or a non-positive sample rate.
pub fn filter(signal: &[f64], fs: f64, weighting: Weighting) -> Result<Vec<f64>, RideError> {
    filter_with(signal, fs, weighting, false)
}

/// As [`filter`], optionally pre-warping every corner frequency
/// (`w -> 2 fs tan(w / (2 fs))`) so that each corner lands at its analog frequency.
///
/// # Errors
/// As [`filter`], plus [`RideError::PrewarpAboveNyquist`] when `prewarp` is set and a corner
/// frequency is not below fs/2 (e.g. the 100 Hz band limit at fs <= 200 Hz).
pub fn filter_with(
    signal: &[f64],
    fs: f64,
    weighting: Weighting,
    prewarp: bool,
) -> Result<Vec<f64>, RideError> {
    check_signal(signal)?;
    check_sample_rate(fs)?;
    let k = 2.0 * fs;
    let analog = if prewarp {
        if let Some(&corner_hz) = weighting.corners_hz().iter().find(|&&f| f >= fs / 2.0) {
            return Err(RideError::PrewarpAboveNyquist { corner_hz, fs });
        }
        weighting.analog_sections(|w| k * (w / k).tan())
    } else {
        weighting.analog_sections(|w| w)
    };
    let mut sections: Vec<Biquad> = analog.iter().map(|s| s.bilinear(k)).collect();
    let scale = power_of_two_scale(signal);
    Ok(signal
        .iter()
        .map(|&x| sections.iter_mut().fold(x / scale, |y, s| s.step(y)) * scale)
        .collect())
}

/// ISO 2631-1:1997 Annex C likely reaction of passengers in public transport to a weighted
/// RMS acceleration `a_w` (or vector sum `a_v`) in m/s^2.
///
/// The standard's bands overlap (0.315–0.63 a little uncomfortable, 0.5–1.0 fairly
/// uncomfortable, 0.8–1.6 uncomfortable, 1.25–2.5 very uncomfortable, > 2 extremely
/// uncomfortable, < 0.315 not uncomfortable). Rule used: every band containing the value is
/// reported, joined by " / " (bands closed at both ends, except "< 0.315" and "> 2.0").
/// For example 0.55 m/s^2 gives "a little uncomfortable / fairly uncomfortable". Negative
/// or NaN input gives "undefined (a_w must be a non-negative number)".
pub fn comfort_reaction(a_w: f64) -> &'static str {
    match a_w {
        a if a.is_nan() || a < 0.0 => "undefined (a_w must be a non-negative number)",
        a if a < 0.315 => "not uncomfortable",
        a if a < 0.5 => "a little uncomfortable",
        a if a <= 0.63 => "a little uncomfortable / fairly uncomfortable",
        a if a < 0.8 => "fairly uncomfortable",
        a if a <= 1.0 => "fairly uncomfortable / uncomfortable",
        a if a < 1.25 => "uncomfortable",
        a if a <= 1.6 => "uncomfortable / very uncomfortable",
        a if a <= 2.0 => "very uncomfortable",
        a if a <= 2.5 => "very uncomfortable / extremely uncomfortable",
        _ => "extremely uncomfortable",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bilinear transform maps s = 0 to z = 1, so a stage keeps its DC gain: here 0.4,
    /// the EN 12299 Wb step gain K (notes §5). Tolerance 1e-9: the k^2 = 1e6 terms cancel.
    #[test]
    fn bilinear_preserves_dc_gain() {
        let step = AnalogBiquad {
            num: [0.4, 0.1, 0.4],
            den: [0.2, 0.3, 1.0],
        };
        let d = step.bilinear(1000.0);
        let dc = (d.b[0] + d.b[1] + d.b[2]) / (1.0 + d.a[0] + d.a[1]);
        assert!((dc - 0.4).abs() < 1e-9, "{dc}");
    }

    /// Comfort wording at band edges follows the documented overlap rule (ISO 2631-1 Annex C).
    #[test]
    fn comfort_reaction_band_edges() {
        assert_eq!(comfort_reaction(0.0), "not uncomfortable");
        assert_eq!(comfort_reaction(0.315), "a little uncomfortable");
        assert_eq!(
            comfort_reaction(0.6),
            "a little uncomfortable / fairly uncomfortable"
        );
        assert_eq!(comfort_reaction(0.7), "fairly uncomfortable");
        assert_eq!(comfort_reaction(1.1), "uncomfortable");
        assert_eq!(comfort_reaction(2.0), "very uncomfortable");
        assert_eq!(comfort_reaction(3.0), "extremely uncomfortable");
        assert!(comfort_reaction(f64::NAN).starts_with("undefined"));
        assert!(comfort_reaction(-1.0).starts_with("undefined"));
    }

    /// EN 12299 Wb against the values computed in the notes §5 (self-consistency, 1 %).
    #[test]
    fn wb_matches_notes() {
        let table = [
            (1.0, 0.391),
            (2.0, 0.437),
            (4.0, 0.822),
            (5.0, 0.957),
            (8.0, 1.056),
            (10.0, 1.048),
            (16.0, 0.918),
            (20.0, 0.798),
        ];
        for (f, expected) in table {
            let w = Weighting::Wb.magnitude(f);
            assert!((w / expected - 1.0).abs() < 0.01, "Wb({f}) = {w}");
        }
    }
}
