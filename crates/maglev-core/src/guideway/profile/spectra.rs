//! Target spectra of the random vertical irregularity of a levitation rail.
//!
//! Every spectrum is a **one-sided** power spectral density `S(Omega)` in m^2/(rad/m) of the
//! surface elevation, as a function of the spatial angular frequency `Omega` (rad/m,
//! wavelength `lambda = 2 pi / Omega`). The variance of a profile is the integral of `S` over
//! `Omega` from 0 to infinity (or over the band kept). In cycles per metre, `n = Omega / (2 pi)`,
//! the same density is `S_n(n) = 2 pi S(Omega)` in m^2/(cycle/m); at speed `v` a wavenumber
//! gives the temporal frequency `f = v n`.
//!
//! | name | formula | coefficients | source |
//! |---|---|---|---|
//! | `german_low`, `german_high` | `A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))` | `Omega_c = 0.8246`, `Omega_r = 0.0206` rad/m; `A = 4.032e-7` (low disturbance), `1.080e-6` (high) m rad | German high-speed track spectra as given by Guo, Xia, De Roeck, Liu, *Comput. Struct.* 112-113 (2012) 205-216 |
//! | `fra_1` .. `fra_6` | `k A Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))` | `k = 0.25`, `Omega_c = 0.8245` rad/m; `A = 1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339` cm^2 rad/m for classes 1 .. 6, times 1e-4 m^2/cm^2 | US FRA track classes (vertical profile) as commonly written, e.g. in TTB-2D's "FRAv2"; class 6 is the best track |
//! | `power_law` | `A (Omega / Omega_0)^(-n)` | `reference_psd` = A (m^2/(rad/m)), `reference_wavenumber` = `Omega_0` (rad/m), `exponent` = n (-) | e.g. ISO 8608 `G_d(n) = G_d(n_0)(n/n_0)^-2` is `A = G_d(n_0) / (2 pi)`, `Omega_0 = 2 pi n_0`, exponent 2 |
//! | `file` | table `wavenumber_rad_per_m, psd_m2_per_rad_per_m`, linear in `ln S` against `ln Omega` between rows | - | the user's table |
//!
//! Public codes disagree by factors of 2, 2 pi and 1e-4 for the same named spectrum; the
//! values here are the formulas above exactly, checked against hand-computed values in the
//! tests.

use super::TableError;
use crate::problem::Problem;

/// `Omega_c` of the German spectra (rad/m).
pub const GERMAN_OMEGA_C: f64 = 0.8246;
/// `Omega_r` of the German spectra (rad/m).
pub const GERMAN_OMEGA_R: f64 = 0.0206;
/// `A` of the German low-disturbance spectrum (m rad).
pub const GERMAN_LOW_A: f64 = 4.032e-7;
/// `A` of the German high-disturbance spectrum (m rad).
pub const GERMAN_HIGH_A: f64 = 1.080e-6;
/// `k` of the FRA spectra (-).
pub const FRA_K: f64 = 0.25;
/// `Omega_c` of the FRA spectra (rad/m).
pub const FRA_OMEGA_C: f64 = 0.8245;
/// `A_v` of the FRA classes 1 to 6 (cm^2 rad/m; multiply by [`CM2_TO_M2`]).
pub const FRA_A_CM2: [f64; 6] = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339];
/// Square centimetres to square metres.
pub const CM2_TO_M2: f64 = 1e-4;

/// Every value the `spectrum` key takes: the built-in names, then `power_law` and `file`.
pub const SPECTRUM_NAMES: [&str; 10] = [
    "german_low",
    "german_high",
    "fra_1",
    "fra_2",
    "fra_3",
    "fra_4",
    "fra_5",
    "fra_6",
    "power_law",
    "file",
];

/// An FRA track class, 1 (worst) to 6 (best).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FraClass(u8);

impl FraClass {
    /// Class `n`, if `1 <= n <= 6`.
    pub fn new(n: u8) -> Option<Self> {
        (1..=6).contains(&n).then_some(Self(n))
    }
    /// The class number, 1 to 6.
    pub fn number(self) -> u8 {
        self.0
    }
    /// `A_v` of this class in m^2 rad/m.
    pub fn a_v(self) -> f64 {
        FRA_A_CM2[usize::from(self.0 - 1)] * CM2_TO_M2
    }
}

/// `S = reference_psd (Omega / reference_wavenumber)^(-exponent)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    /// `A`: the PSD at the reference wavenumber (m^2/(rad/m)), > 0.
    pub reference_psd: f64,
    /// `Omega_0` (rad/m), > 0.
    pub reference_wavenumber: f64,
    /// `n` (-), finite; 2 for a profile whose slope is white noise.
    pub exponent: f64,
}

/// A tabulated PSD, interpolated linearly in `ln S` against `ln Omega`.
#[derive(Debug, Clone, PartialEq)]
pub struct PsdTable {
    ln_omega: Vec<f64>,
    ln_psd: Vec<f64>,
}

impl PsdTable {
    /// Lowest and highest tabulated wavenumbers (rad/m).
    pub fn range(&self) -> (f64, f64) {
        let first = self.ln_omega.first().copied().unwrap_or(0.0);
        let last = self.ln_omega.last().copied().unwrap_or(0.0);
        (libm::exp(first), libm::exp(last))
    }

    fn psd(&self, omega: f64) -> f64 {
        let (lo, hi) = self.range();
        // Rows are exact at their own wavenumbers; only the logs round.
        if !(omega >= lo * (1.0 - 1e-12) && omega <= hi * (1.0 + 1e-12)) {
            return 0.0;
        }
        let u = libm::log(omega);
        let n = self.ln_omega.len();
        let i = self.ln_omega.partition_point(|&w| w <= u).clamp(1, n - 1);
        let (w0, w1) = (self.ln_omega[i - 1], self.ln_omega[i]);
        let (s0, s1) = (self.ln_psd[i - 1], self.ln_psd[i]);
        let t = ((u - w0) / (w1 - w0)).clamp(0.0, 1.0);
        libm::exp(s0 + t * (s1 - s0))
    }
}

/// A one-sided target PSD of the surface elevation (see the module docs for every formula).
#[derive(Debug, Clone, PartialEq)]
pub enum Spectrum {
    /// German high-speed spectrum, low disturbance.
    GermanLow,
    /// German high-speed spectrum, high disturbance.
    GermanHigh,
    /// FRA track class 1 to 6.
    Fra(FraClass),
    /// A power law with its coefficients.
    PowerLaw(PowerLaw),
    /// A table read from a file.
    Tabulated(PsdTable),
}

impl Spectrum {
    /// The built-in spectrum called `name` (`german_low`, `german_high`, `fra_1` .. `fra_6`).
    ///
    /// # Errors
    /// A [`Problem`] on `guideway.irregularity.spectrum` listing every known name, also for
    /// `power_law` and `file`, which need their own keys and are built with
    /// [`Spectrum::PowerLaw`] and [`Spectrum::tabulated`].
    pub fn parse_name(name: &str) -> Result<Self, Problem> {
        let fra = name
            .strip_prefix("fra_")
            .and_then(|n| n.parse::<u8>().ok())
            .filter(|_| name.len() == 5)
            .and_then(FraClass::new);
        match (name, fra) {
            ("german_low", _) => Ok(Spectrum::GermanLow),
            ("german_high", _) => Ok(Spectrum::GermanHigh),
            (_, Some(class)) => Ok(Spectrum::Fra(class)),
            ("power_law" | "file", _) => Err(Problem {
                key: "guideway.irregularity.spectrum".into(),
                reason: format!(
                    "\"{name}\" is not a built-in spectrum: it needs its own keys ({})",
                    if name == "file" {
                        "guideway.irregularity.file"
                    } else {
                        "guideway.irregularity.reference_psd, reference_wavenumber, exponent"
                    }
                ),
            }),
            _ => Err(Problem {
                key: "guideway.irregularity.spectrum".into(),
                reason: format!(
                    "unknown spectrum \"{name}\": known ones are {}",
                    SPECTRUM_NAMES.join(", ")
                ),
            }),
        }
    }

    /// A tabulated spectrum from rows `(wavenumber (rad/m), psd (m^2/(rad/m)))`.
    ///
    /// # Errors
    /// A [`TableError`] naming the row (0-based among the data rows) and column for a value
    /// that is not finite or not positive, or a wavenumber not above the one before; or for a
    /// table of fewer than 2 rows.
    pub fn tabulated(wavenumber: &[f64], psd: &[f64]) -> Result<Self, TableError> {
        const W: &str = "wavenumber_rad_per_m";
        const S: &str = "psd_m2_per_rad_per_m";
        if wavenumber.len() != psd.len() {
            return Err(TableError::table(format!(
                "{} wavenumbers but {} PSD values",
                wavenumber.len(),
                psd.len()
            )));
        }
        if wavenumber.len() < 2 {
            return Err(TableError::table(format!(
                "needs at least 2 rows for log-log interpolation (got {})",
                wavenumber.len()
            )));
        }
        for (i, (&w, &s)) in wavenumber.iter().zip(psd).enumerate() {
            if !(w.is_finite() && w > 0.0) {
                return Err(TableError::at(
                    i,
                    W,
                    format!("must be a positive finite number (got {w})"),
                ));
            }
            if !(s.is_finite() && s > 0.0) {
                return Err(TableError::at(
                    i,
                    S,
                    format!("must be a positive finite number (got {s}): log-log interpolation needs S > 0"),
                ));
            }
            if i > 0 {
                let prev = wavenumber[i - 1];
                if w == prev {
                    return Err(TableError::at(i, W, format!("duplicates the row before ({w})")));
                }
                if w < prev {
                    return Err(TableError::at(
                        i,
                        W,
                        format!("is not sorted: {w} comes after {prev} (wavenumbers must increase)"),
                    ));
                }
            }
        }
        Ok(Spectrum::Tabulated(PsdTable {
            ln_omega: wavenumber.iter().map(|&w| libm::log(w)).collect(),
            ln_psd: psd.iter().map(|&s| libm::log(s)).collect(),
        }))
    }

    /// The value of the `spectrum` key that gives this spectrum.
    pub fn name(&self) -> String {
        match self {
            Spectrum::GermanLow => "german_low".into(),
            Spectrum::GermanHigh => "german_high".into(),
            Spectrum::Fra(c) => format!("fra_{}", c.number()),
            Spectrum::PowerLaw(_) => "power_law".into(),
            Spectrum::Tabulated(_) => "file".into(),
        }
    }

    /// One-sided PSD `S(Omega)` (m^2/(rad/m)) at `omega` (rad/m). Zero for `omega <= 0`, for a
    /// non-finite `omega` and, for a table, outside its range.
    pub fn psd(&self, omega: f64) -> f64 {
        if !(omega > 0.0 && omega.is_finite()) {
            return 0.0;
        }
        let w2 = omega * omega;
        match self {
            Spectrum::GermanLow | Spectrum::GermanHigh => {
                let a = if *self == Spectrum::GermanLow {
                    GERMAN_LOW_A
                } else {
                    GERMAN_HIGH_A
                };
                let (c2, r2) = (GERMAN_OMEGA_C * GERMAN_OMEGA_C, GERMAN_OMEGA_R * GERMAN_OMEGA_R);
                a * c2 / ((w2 + r2) * (w2 + c2))
            }
            Spectrum::Fra(class) => {
                let c2 = FRA_OMEGA_C * FRA_OMEGA_C;
                FRA_K * class.a_v() * c2 / (w2 * (w2 + c2))
            }
            Spectrum::PowerLaw(p) => p.reference_psd * libm::pow(omega / p.reference_wavenumber, -p.exponent),
            Spectrum::Tabulated(t) => t.psd(omega),
        }
    }

    /// `integral S dOmega` over `[lo, hi]` (rad/m), in m^2: the variance of a profile of this
    /// spectrum limited to that band. Composite 5-point Gauss-Legendre on 64 logarithmically
    /// equal pieces per decade (relative error far below 1e-9 for the built-in spectra).
    pub fn band_integral(&self, lo: f64, hi: f64) -> f64 {
        if !(lo > 0.0 && hi > lo && hi.is_finite()) {
            return 0.0;
        }
        let decades = libm::log10(hi / lo);
        let pieces = ((decades * 64.0).ceil() as usize).max(1);
        let ratio = libm::pow(hi / lo, 1.0 / pieces as f64);
        let mut a = lo;
        let mut sum = 0.0;
        for p in 0..pieces {
            let b = if p + 1 == pieces { hi } else { a * ratio };
            sum += gauss_legendre_5(|w| self.psd(w), a, b);
            a = b;
        }
        sum
    }
}

/// 5-point Gauss-Legendre quadrature of `f` over `[a, b]`.
pub(crate) fn gauss_legendre_5(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const X: [f64; 5] = [
        0.0,
        0.538_469_310_105_683_1,
        -0.538_469_310_105_683_1,
        0.906_179_845_938_664,
        -0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    h * X.iter().zip(W).map(|(&x, w)| w * f(m + h * x)).sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    /// Values computed by hand (Python, from the published formulas with the coefficients of
    /// the module table) at 0.05, 0.5 and 2 rad/m.
    #[test]
    fn german_spectra_match_hand_values() {
        let low = [
            1.373_712_544_029_536_3e-4,
            1.177_237_081_235_397_5e-6,
            1.464_395_889_625_851e-8,
        ];
        let high = [
            3.679_587_171_507_686e-4,
            3.153_313_610_451_957_7e-6,
            3.922_488_990_069_244e-8,
        ];
        for (i, w) in [0.05, 0.5, 2.0].into_iter().enumerate() {
            assert!(close(Spectrum::GermanLow.psd(w), low[i], 1e-12), "{w}");
            assert!(close(Spectrum::GermanHigh.psd(w), high[i], 1e-12), "{w}");
        }
    }

    /// FRA classes at 0.05, 0.5, 2 rad/m, in m^2/(rad/m) (cm^2 converted by hand).
    #[test]
    fn fra_spectra_match_hand_values() {
        let expected = [
            [
                0.012_062_639_031_350_202,
                8.851_730_924_733_567e-5,
                1.099_184_418_548_366_8e-6,
            ],
            [
                0.010_143_696_041_808_573,
                7.443_584_087_281_113e-5,
                9.243_244_870_934_931e-7,
            ],
            [
                0.006_791_025_657_692_489,
                4.983_348_309_489_054e-5,
                6.188_189_474_540_074e-7,
            ],
            [
                0.005_356_301_927_194_076,
                3.930_528_244_104_043e-5,
                4.880_825_501_045_691e-7,
            ],
            [
                0.002_087_323_760_690_4,
                1.531_706_970_126_110_6e-5,
                1.902_033_003_104_673_3e-7,
            ],
            [
                3.377_578_782_215_015e-4,
                2.478_513_903_927_214_6e-6,
                3.077_752_687_601_357e-8,
            ],
        ];
        for (c, row) in expected.iter().enumerate() {
            let s = Spectrum::parse_name(&format!("fra_{}", c + 1)).unwrap();
            for (i, w) in [0.05, 0.5, 2.0].into_iter().enumerate() {
                assert!(close(s.psd(w), row[i], 1e-12), "class {} at {w}", c + 1);
            }
        }
    }

    /// ISO 8608 class A (G_d(n0) = 16e-6 m^3 at n0 = 0.1 cycle/m, exponent 2) written as a power
    /// law in Omega: at n = 0.2 cycle/m, G_d = 4e-6 m^3, so S(Omega) = 4e-6 / (2 pi).
    #[test]
    fn power_law_converts_iso_8608() {
        let two_pi = 2.0 * std::f64::consts::PI;
        let s = Spectrum::PowerLaw(PowerLaw {
            reference_psd: 16e-6 / two_pi,
            reference_wavenumber: two_pi * 0.1,
            exponent: 2.0,
        });
        assert!(close(s.psd(two_pi * 0.2), 4e-6 / two_pi, 1e-12));
    }

    /// Log-log interpolation: halfway (in ln Omega) between (1, 1e-4) and (4, 1e-6) the PSD is
    /// their geometric mean 1e-5, at Omega = 2; exact at the rows; zero outside.
    #[test]
    fn table_is_log_log() {
        let s = Spectrum::tabulated(&[1.0, 4.0], &[1e-4, 1e-6]).unwrap();
        assert!(close(s.psd(2.0), 1e-5, 1e-12));
        assert!(close(s.psd(1.0), 1e-4, 1e-12));
        assert!(close(s.psd(4.0), 1e-6, 1e-12));
        assert_eq!(s.psd(0.5), 0.0);
        assert_eq!(s.psd(5.0), 0.0);
    }

    #[test]
    fn table_errors_name_row_and_column() {
        let e = Spectrum::tabulated(&[1.0, 2.0, 2.0], &[1.0, 1.0, 1.0]).unwrap_err();
        assert_eq!((e.row, e.column), (Some(2), Some("wavenumber_rad_per_m")));
        assert!(e.reason.contains("duplicates"), "{e}");
        let e = Spectrum::tabulated(&[1.0, 3.0, 2.0], &[1.0, 1.0, 1.0]).unwrap_err();
        assert_eq!(e.row, Some(2));
        assert!(e.reason.contains("not sorted"), "{e}");
        let e = Spectrum::tabulated(&[1.0, 2.0], &[1.0, f64::NAN]).unwrap_err();
        assert_eq!((e.row, e.column), (Some(1), Some("psd_m2_per_rad_per_m")));
        let e = Spectrum::tabulated(&[1.0, 2.0], &[1.0, 0.0]).unwrap_err();
        assert_eq!(e.row, Some(1));
        let e = Spectrum::tabulated(&[1.0], &[1.0]).unwrap_err();
        assert_eq!(e.row, None);
    }

    #[test]
    fn unknown_name_lists_known_ones() {
        let e = Spectrum::parse_name("german_medium").unwrap_err();
        assert_eq!(e.key, "guideway.irregularity.spectrum");
        for n in SPECTRUM_NAMES {
            assert!(e.reason.contains(n), "{}", e.reason);
        }
        for bad in ["fra_0", "fra_7", "fra_01", "fra_"] {
            assert!(Spectrum::parse_name(bad).is_err(), "{bad}");
        }
        assert!(Spectrum::parse_name("file")
            .unwrap_err()
            .reason
            .contains("guideway.irregularity.file"));
        for n in &SPECTRUM_NAMES[..8] {
            assert_eq!(Spectrum::parse_name(n).unwrap().name(), *n);
        }
    }

    /// The band integral of a power law with exponent 2 is `A W0^2 (1/lo - 1/hi)`.
    #[test]
    fn band_integral_of_power_law() {
        let s = Spectrum::PowerLaw(PowerLaw {
            reference_psd: 3e-6,
            reference_wavenumber: 0.5,
            exponent: 2.0,
        });
        let exact = 3e-6 * 0.25 * (1.0 / 0.02 - 1.0 / 4.0);
        assert!(close(s.band_integral(0.02, 4.0), exact, 1e-10));
    }
}
