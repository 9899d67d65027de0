//! A random realisation of a target spectrum over the route, by the spectral representation.
//!
//! **The sum.** Over the band `[Omega_lo, Omega_hi] = [2 pi / wavelength_max,
//! 2 pi / wavelength_min]` the profile of one rail is
//!
//! ```text
//! h(x) = scale * sum_k A_k cos(Omega_k x + phi_k),   h'(x) = -scale * sum_k A_k Omega_k sin(Omega_k x + phi_k)
//! ```
//!
//! on the lines `Omega_k = k dOmega`, `dOmega = 2 pi / P`, whose cells `[Omega_k - dOmega/2,
//! Omega_k + dOmega/2]` meet the band; `A_k = sqrt(2 integral S dOmega)` over the part of the
//! cell inside the band (3-point Gauss-Legendre), so that the variance `sum A_k^2 / 2` is the
//! band integral of `S` (times `scale^2`) and each line carries the power of its cell. The
//! phases `phi_k` are independent and uniform on `[0, 2 pi)`; the amplitudes are not random
//! (every realisation has exactly the target variance over a period).
//!
//! **Period and grid.** The sum is periodic with period `P = max(32 wavelength_max,
//! route length + wavelength_max)`: at least 32 lines per octave at the long-wave end of the band
//! (8 in its lowest third-octave), and the route never meets its own repetition. Phases refer to
//! `x = 0` (the first support), so a longer approach with the same `P` leaves the profile
//! where both are defined unchanged. The sum is the complex inverse DFT of `N` points (the
//! smallest `2^a 3^b 5^c` with `P / N <= wavelength_min / 64`; elevation in the real part,
//! slope in the imaginary part, both from the same lines), evaluated at the grid points
//! covering the route only, by a chirp z-transform (Bluestein) whose FFTs have about as many
//! points as the route has grid points plus twice the lines, with rustfft's scalar planner,
//! so that the result does not depend on the CPU's SIMD features.
//!
//! **Between grid points** the elevation is the cubic Hermite interpolant of the elevations and
//! slopes at the two neighbouring points and the slope is its derivative: O(1), no allocation.
//! At `wavelength_min` (64 points per wavelength) this reproduces a sine to 2.4e-7 of its
//! amplitude and its slope to 8e-6 of the slope's amplitude; longer waves better (as the
//! 4th and 3rd powers of the points per wavelength). The grid is that fine less for these
//! errors than for the curvature's jumps at the grid points: the gap rate carries the slope,
//! so at 16 points the magnets' forces had a kink every few time steps, which the Newton
//! predictor cannot extrapolate (the ODU run over `german_low` then cost 1.76 Newton updates
//! a step instead of 1.10). Outside the route the elevation is held at the end value, with
//! zero slope.
//!
//! **Seed.** ChaCha8 keyed by the seed's 8 little-endian bytes followed by 24 zero bytes; the
//! left rail (and both rails when identical) uses stream 0, the right rail stream 1. Each line,
//! in ascending order, takes one 64-bit word: `phi = 2 pi (word >> 11) 2^-53`. Sines and cosines
//! of the phases are libm's, so the same seed gives the same bits on every machine and at
//! every thread count (the FFT's twiddles are the platform's `sin`/`cos`, identical across
//! x86-64 Linux builds).
//!
//! **Sides.** `identical`: both rails share one profile (no roll excitation).
//! `independent`: each rail is a realisation of the target spectrum with its own phases at short
//! wavelengths and the other rail's at long ones, as the two rails of one beam are: the right
//! rail's phase of line `k` is the phase of
//!
//! ```text
//! rho_k e^{i phi_k} + sqrt(1 - rho_k^2) e^{i psi_k},   rho(Omega) = Omega_s^2 / (Omega^2 + Omega_s^2)
//! ```
//!
//! with `phi_k` the left rail's phase (stream 0), `psi_k` an independent one (stream 1) and
//! `Omega_s` = [`CROSS_LEVEL_OMEGA`] = 0.438 rad/m, the corner of the German cross-level
//! spectrum (Guo, Xia, De Roeck, Liu, Comput. Struct. 112-113 (2012) 205-216: its factor
//! `Omega^2 / (Omega^2 + Omega_s^2)` is what separates the rails). Both rails keep the target
//! amplitudes exactly (each rail's PSD is the target); the rails are coherent at wavelengths
//! well above `2 pi / Omega_s` = 14.3 m (the mean cosine of the phase difference tends to 1) and
//! independent well below (it tends to 0), so the cross-level `h_L - h_R` is small at the long
//! wavelengths that carry most of the variance (and that a beam carries as a whole), and the
//! roll excitation comes from the short ones. Rails fully independent at every wavelength would
//! give cross-levels of centimetres over a few metres with the German spectra's long waves.

use std::f64::consts::PI;
use std::sync::{Arc, Mutex, OnceLock};

use chacha20::rand_core::{Rng, SeedableRng};
use chacha20::ChaCha8Rng;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftDirection, FftPlannerScalar};

use super::spectra::Spectrum;

/// The spatial frequency that separates coherent from independent rails (rad/m): the corner
/// `Omega_s` of the German cross-level spectrum (see the module docs).
pub const CROSS_LEVEL_OMEGA: f64 = 0.438;

/// The weight of the left rail's phase in the right rail's, `Omega_s^2 / (Omega^2 + Omega_s^2)`.
pub fn rail_coherence_weight(omega: f64) -> f64 {
    let s2 = CROSS_LEVEL_OMEGA * CROSS_LEVEL_OMEGA;
    s2 / (omega * omega + s2)
}
use crate::interaction::{Rail, SurfaceProfile};
use crate::problem::Problem;

/// Grid points per `wavelength_min`.
pub const POINTS_PER_MIN_WAVELENGTH: f64 = 64.0;
/// The period is at least this many `wavelength_max`.
pub const PERIODS_PER_MAX_WAVELENGTH: f64 = 32.0;
/// Most grid points over one period of a realisation (2^22).
pub const MAX_GRID_POINTS: usize = 1 << 22;

/// Default `wavelength_min` (m): the usual lower end of the FRA band.
pub const DEFAULT_WAVELENGTH_MIN: f64 = 1.5;
/// Default `wavelength_max` (m): the usual upper end of the FRA band.
pub const DEFAULT_WAVELENGTH_MAX: f64 = 300.0;

/// How the left and right rails' random profiles relate (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sides {
    /// Both rails have the same profile.
    #[default]
    Identical,
    /// Each rail its own realisation of the spectrum at short wavelengths, coherent with the
    /// other at long ones (see the module docs).
    Independent,
}

impl Sides {
    /// Values of the `sides` key.
    pub const NAMES: [&'static str; 2] = ["identical", "independent"];

    /// The side model called `name` (`"identical"` or `"independent"`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "identical" => Some(Sides::Identical),
            "independent" => Some(Sides::Independent),
            _ => None,
        }
    }
}

/// The random irregularity of `[guideway.irregularity]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Irregularity {
    /// Target one-sided PSD of each rail.
    pub spectrum: Spectrum,
    /// Seed of the random phases.
    pub seed: u64,
    /// Shortest wavelength kept (m).
    pub wavelength_min: f64,
    /// Longest wavelength kept (m).
    pub wavelength_max: f64,
    /// Amplitude factor (-): the PSD is multiplied by its square.
    pub scale: f64,
    /// Left and right rails identical or independent.
    pub sides: Sides,
}

impl Irregularity {
    /// `spectrum` with `seed`, the default band ([`DEFAULT_WAVELENGTH_MIN`] to
    /// [`DEFAULT_WAVELENGTH_MAX`]), scale 1 and identical sides.
    pub fn new(spectrum: Spectrum, seed: u64) -> Self {
        Self {
            spectrum,
            seed,
            wavelength_min: DEFAULT_WAVELENGTH_MIN,
            wavelength_max: DEFAULT_WAVELENGTH_MAX,
            scale: 1.0,
            sides: Sides::Identical,
        }
    }

    /// The band `[Omega_lo, Omega_hi]` (rad/m).
    pub fn band(&self) -> (f64, f64) {
        (2.0 * PI / self.wavelength_max, 2.0 * PI / self.wavelength_min)
    }

    /// The PSD a realisation has on each rail (m^2/(rad/m)) at `omega` (rad/m): `scale^2 S`
    /// inside the band, zero outside.
    pub fn target_psd(&self, omega: f64) -> f64 {
        let (lo, hi) = self.band();
        if omega >= lo && omega <= hi {
            self.scale * self.scale * self.spectrum.psd(omega)
        } else {
            0.0
        }
    }

    /// Variance of each rail's profile (m^2): `scale^2` times the band integral of `S`.
    pub fn target_variance(&self) -> f64 {
        let (lo, hi) = self.band();
        self.scale * self.scale * self.spectrum.band_integral(lo, hi)
    }
}

/// One rail's grid as cubics: interval `j` (between points `j` and `j + 1`) holds the
/// coefficients of `e(t) = c0 + c1 t + c2 t^2 + c3 t^3`, `t` in [0, 1], the cubic Hermite
/// interpolant of the two points' elevations and slopes.
#[derive(Debug, Clone)]
struct Cubics {
    coef: Vec<[f64; 4]>,
    /// Elevation (m) and slope (-) of the last point.
    last: [f64; 2],
}

impl Cubics {
    /// From points `[elevation, slope * dx]` (at least 2).
    fn new(points: &[[f64; 2]], inv_dx: f64) -> Self {
        let coef = points
            .windows(2)
            .map(|w| {
                let ([e0, d0], [e1, d1]) = (w[0], w[1]);
                [e0, d0, 3.0 * (e1 - e0) - 2.0 * d0 - d1, 2.0 * (e0 - e1) + d0 + d1]
            })
            .collect();
        let [e, d] = points[points.len() - 1];
        Self {
            coef,
            last: [e, d * inv_dx],
        }
    }

    /// The mean of two rails' cubics (the interpolant is linear in the point values).
    fn mean(a: &Self, b: &Self) -> Self {
        Self {
            coef: a
                .coef
                .iter()
                .zip(&b.coef)
                .map(|(p, q)| [0, 1, 2, 3].map(|i| 0.5 * (p[i] + q[i])))
                .collect(),
            last: [0.5 * (a.last[0] + b.last[0]), 0.5 * (a.last[1] + b.last[1])],
        }
    }

    /// [`Cubics::at`] of one load point `p` at every reference position `x_refs[k]`, into
    /// `out[p.start + k p.stride]`. Four at a time where the CPU has AVX2, bit for bit the same
    /// values.
    fn along(&self, x_refs: &[f64], p: Along, out: &mut [(f64, f64)]) {
        let mut done = 0;
        #[cfg(target_arch = "x86_64")]
        if crate::solver::kernels::Simd::detect().is_avx2() {
            // SAFETY: the CPU has AVX2.
            done = unsafe { self.along_avx2(x_refs, p, out) };
        }
        for (k, &x_ref) in x_refs.iter().enumerate().skip(done) {
            out[p.start + k * p.stride] = self.at(p.u(x_ref), p.inv_dx);
        }
    }

    /// [`Cubics::along`] for the first `4 floor(n / 4)` of the `n` positions, four at a time:
    /// the operations of [`Cubics::at`] in the same order on four lanes (none fused into a
    /// multiply-add), so each lane's value is `at`'s bit for bit. Four positions of which one is
    /// not strictly inside the grid (or NaN) are left to `at`. Returns the positions done (none
    /// for a grid of `i32::MAX` intervals or more).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn along_avx2(&self, x_refs: &[f64], p: Along, out: &mut [(f64, f64)]) -> usize {
        use std::arch::x86_64::*;
        let Along {
            dx,
            inv_dx,
            first,
            start,
            stride,
        } = p;
        let coef = &self.coef[..];
        let n = x_refs.len();
        if n < 4 || coef.len() >= i32::MAX as usize {
            return 0;
        }
        // Every row's element is in `out` (checked once, for the writes below).
        assert!(start + (n - 1) * stride < out.len());
        let to = out.as_mut_ptr().add(start);
        let (vdx, vinv, vfirst) = (_mm256_set1_pd(dx), _mm256_set1_pd(inv_dx), _mm256_set1_pd(first));
        let (zero, end) = (_mm256_setzero_pd(), _mm256_set1_pd(coef.len() as f64));
        let (two, three) = (_mm256_set1_pd(2.0), _mm256_set1_pd(3.0));
        let quads = x_refs.chunks_exact(4);
        let done = n - quads.remainder().len();
        for (q, x) in quads.enumerate() {
            let k = 4 * q;
            // u = (x_ref + dx) inv_dx - first, as `at`'s caller forms it.
            let u = _mm256_sub_pd(
                _mm256_mul_pd(_mm256_add_pd(_mm256_loadu_pd(x.as_ptr()), vdx), vinv),
                vfirst,
            );
            // Strictly inside, 0 < u < coef.len() (false for NaN): then the truncation is
            // floor(u), an interval's index.
            let inside = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GT_OQ>(u, zero),
                _mm256_cmp_pd::<_CMP_LT_OQ>(u, end),
            );
            if _mm256_movemask_pd(inside) != 0b1111 {
                for (l, &x_ref) in x.iter().enumerate() {
                    out[start + (k + l) * stride] = self.at(p.u(x_ref), inv_dx);
                }
                continue;
            }
            let j = _mm256_cvttpd_epi32(u);
            let t = _mm256_sub_pd(u, _mm256_cvtepi32_pd(j));
            // The four intervals' coefficients, transposed: c_i holds coefficient i of each.
            // (Each index is in 0..coef.len(), as u is.)
            let row = |j: i32| _mm256_loadu_pd(coef.get_unchecked(j as usize).as_ptr());
            let (r0, r1) = (row(_mm_cvtsi128_si32(j)), row(_mm_extract_epi32::<1>(j)));
            let (r2, r3) = (row(_mm_extract_epi32::<2>(j)), row(_mm_extract_epi32::<3>(j)));
            let (a, b) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
            let (c, d) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
            let (c0, c1) = (
                _mm256_permute2f128_pd::<0x20>(a, c),
                _mm256_permute2f128_pd::<0x20>(b, d),
            );
            let (c2, c3) = (
                _mm256_permute2f128_pd::<0x31>(a, c),
                _mm256_permute2f128_pd::<0x31>(b, d),
            );
            // e = c0 + t (c1 + t (c2 + t c3)), slope = (c1 + t (2 c2 + t (3 c3))) inv_dx.
            let e = _mm256_mul_pd(t, c3);
            let e = _mm256_mul_pd(t, _mm256_add_pd(c2, e));
            let e = _mm256_mul_pd(t, _mm256_add_pd(c1, e));
            let e = _mm256_add_pd(c0, e);
            let s = _mm256_mul_pd(t, _mm256_mul_pd(three, c3));
            let s = _mm256_mul_pd(t, _mm256_add_pd(_mm256_mul_pd(two, c2), s));
            let s = _mm256_mul_pd(_mm256_add_pd(c1, s), vinv);
            let (mut ev, mut sv) = ([0.0; 4], [0.0; 4]);
            _mm256_storeu_pd(ev.as_mut_ptr(), e);
            _mm256_storeu_pd(sv.as_mut_ptr(), s);
            for l in 0..4 {
                // In `out`: k + l < n (asserted above).
                to.add((k + l) * stride).write((ev[l], sv[l]));
            }
        }
        done
    }

    /// `(elevation, slope)` at `u` grid spacings from the first point.
    #[inline(always)]
    fn at(&self, u: f64, inv_dx: f64) -> (f64, f64) {
        // NaN falls here too.
        if u.is_nan() || u <= 0.0 {
            return (self.coef[0][0], 0.0);
        }
        // u > 0: the signed conversion (cheaper than the unsigned one) truncates to floor(u).
        let j = u as i64;
        let Some(&[c0, c1, c2, c3]) = self.coef.get(j as usize) else {
            return (self.last[0], 0.0);
        };
        let t = u - j as f64;
        let e = c0 + t * (c1 + t * (c2 + t * c3));
        let d = c1 + t * (2.0 * c2 + t * (3.0 * c3));
        (e, d * inv_dx)
    }
}

/// One load point sampled along several reference positions ([`Cubics::along`]): its offset
/// `dx` (m) from the reference point, the grid (`1 / spacing` (1/m), the first point's index),
/// and where its values go: position `k` into `out[start + k stride]`.
#[derive(Debug, Clone, Copy)]
struct Along {
    dx: f64,
    inv_dx: f64,
    first: f64,
    start: usize,
    stride: usize,
}

impl Along {
    /// The point's grid coordinate with the reference point at `x_ref` (m).
    #[inline(always)]
    fn u(&self, x_ref: f64) -> f64 {
        grid_coordinate(x_ref + self.dx, self.inv_dx, self.first)
    }
}

/// Route position `x` (m) in grid spacings `1 / inv_dx` from grid point `first`.
#[inline(always)]
fn grid_coordinate(x: f64, inv_dx: f64, first: f64) -> f64 {
    x * inv_dx - first
}

/// One realisation over the route: elevation and slope on a uniform grid, cubic Hermite
/// between grid points.
#[derive(Debug, Clone)]
pub struct RandomProfile {
    /// Grid index of the first kept point: point `i` is at `x = (first + i) dx`.
    first: i64,
    dx: f64,
    inv_dx: f64,
    /// Left rail (both rails when identical).
    left: Cubics,
    /// Right rail and the centre (the mean of both) when independent.
    right: Option<(Cubics, Cubics)>,
    period: f64,
    lines: usize,
}

impl RandomProfile {
    /// A realisation of `irr` covering `x_range = (x_start, x_end)` (m), approaches included.
    ///
    /// # Errors
    /// A [`Problem`] on `guideway.irregularity.wavelength_min` when the grid would need more
    /// than [`MAX_GRID_POINTS`] points, or on `guideway` for an empty or non-finite range.
    /// The irregularity itself is checked by [`super::ProfileSpec::validate`].
    pub fn generate(irr: &Irregularity, x_range: (f64, f64)) -> Result<Self, Problem> {
        let (x0, x1) = x_range;
        if !(x0.is_finite() && x1.is_finite() && x1 >= x0) {
            return Err(Problem {
                key: "guideway".into(),
                reason: format!("the route range [{x0}, {x1}] m for the surface profile is not an interval"),
            });
        }
        let (lmin, lmax) = (irr.wavelength_min, irr.wavelength_max);
        let period = (PERIODS_PER_MAX_WAVELENGTH * lmax).max(x1 - x0 + lmax);
        let wanted = (POINTS_PER_MIN_WAVELENGTH * period / lmin).ceil();
        if wanted.is_nan() || wanted > MAX_GRID_POINTS as f64 {
            return Err(Problem {
                key: "guideway.irregularity.wavelength_min".into(),
                reason: format!(
                    "{lmin} m over a period of {period:.0} m (route plus approaches, at least {PERIODS_PER_MAX_WAVELENGTH} wavelength_max) needs {wanted:.0} grid points, more than {MAX_GRID_POINTS}: raise wavelength_min, lower wavelength_max or shorten the route"
                ),
            });
        }
        let n = fast_fft_size(wanted as usize);
        let dx = period / n as f64;
        let inv_dx = 1.0 / dx;
        let d_omega = 2.0 * PI / period;
        let (lo, hi) = irr.band();
        // Lines whose cells meet the band, with the band's power in each cell.
        let k_lo = ((lo / d_omega).round() as usize).max(1);
        let k_hi = (hi / d_omega).round() as usize;
        let mut amplitudes = Vec::with_capacity(k_hi.saturating_sub(k_lo) + 1);
        for k in k_lo..=k_hi {
            let w = k as f64 * d_omega;
            let (a, b) = ((w - 0.5 * d_omega).max(lo), (w + 0.5 * d_omega).min(hi));
            let power = if b > a {
                gauss_legendre_3(|o| irr.spectrum.psd(o), a, b)
            } else {
                0.0
            };
            amplitudes.push((k, irr.scale * (2.0 * power).sqrt()));
        }
        let first = (x0 / dx).floor() as i64 - 1;
        let count = ((x1 / dx).ceil() as i64 + 1 - first + 1) as usize;
        let zoom = Zoom::new(n, k_hi, first, count);
        let rail = |phasors: &[Complex64]| {
            let points = realise(&amplitudes, phasors, &zoom, d_omega, dx);
            Cubics::new(&points, inv_dx)
        };
        let left_phasors = phasors(irr.seed, 0, amplitudes.len());
        let left = rail(&left_phasors);
        let right = (irr.sides == Sides::Independent).then(|| {
            let own = phasors(irr.seed, 1, amplitudes.len());
            let mixed: Vec<Complex64> = amplitudes
                .iter()
                .zip(left_phasors.iter().zip(&own))
                .map(|(&(k, _), (&p, &q))| {
                    let rho = rail_coherence_weight(k as f64 * d_omega);
                    let m = p * rho + q * (1.0 - rho * rho).sqrt();
                    let norm = m.norm();
                    if norm > 1e-12 {
                        m / norm
                    } else {
                        q
                    }
                })
                .collect();
            let right = rail(&mixed);
            let centre = Cubics::mean(&left, &right);
            (right, centre)
        });
        Ok(Self {
            first,
            dx,
            inv_dx,
            left,
            right,
            period,
            lines: amplitudes.len(),
        })
    }

    /// Grid spacing (m).
    pub fn spacing(&self) -> f64 {
        self.dx
    }

    /// Period of the underlying sum (m).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Number of spectral lines in the band.
    pub fn lines(&self) -> usize {
        self.lines
    }

    #[inline(always)]
    fn cubics(&self, rail: Rail) -> &Cubics {
        match (rail, &self.right) {
            (Rail::Right, Some((r, _))) => r,
            (Rail::Centre, Some((_, c))) => c,
            _ => &self.left,
        }
    }

    /// The grid points kept: `(x (m), elevation (m), slope (-))` of `rail` (Centre: the mean).
    pub fn grid(&self, rail: Rail) -> Vec<(f64, f64, f64)> {
        let c = self.cubics(rail);
        let x = |i: usize| (self.first + i as i64) as f64 * self.dx;
        c.coef
            .iter()
            .enumerate()
            .map(|(i, k)| (x(i), k[0], k[1] * self.inv_dx))
            .chain(std::iter::once((x(c.coef.len()), c.last[0], c.last[1])))
            .collect()
    }
}

impl SurfaceProfile for RandomProfile {
    #[inline(always)]
    fn at(&self, rail: Rail, x: f64) -> (f64, f64) {
        let u = grid_coordinate(x, self.inv_dx, self.first as f64);
        self.cubics(rail).at(u, self.inv_dx)
    }

    /// Point by point, along the reference positions: one point's grid cells are read in
    /// order.
    fn sample(&self, rail: Rail, x_refs: &[f64], offsets: &[f64], out: &mut [(f64, f64)]) {
        let c = self.cubics(rail);
        let n = offsets.len();
        let rows = x_refs.len().min(out.len() / n.max(1));
        for (i, &dx) in offsets.iter().enumerate() {
            let p = Along {
                dx,
                inv_dx: self.inv_dx,
                first: self.first as f64,
                start: i,
                stride: n,
            };
            c.along(&x_refs[..rows], p, out);
        }
    }
}

/// An FFT of `n` points in `direction` from rustfft's scalar planner, kept for the next
/// realisations of the same size (the last four plans are kept: a sweep over seeds plans once).
fn planned_fft(n: usize, direction: FftDirection) -> Arc<dyn Fft<f64>> {
    type Cache = Mutex<Vec<(usize, FftDirection, Arc<dyn Fft<f64>>)>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    // A poisoned cache only lost an entry being pushed: its contents are still plans.
    let mut plans = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((.., f)) = plans.iter().find(|(m, d, _)| *m == n && *d == direction) {
        return Arc::clone(f);
    }
    let f = FftPlannerScalar::<f64>::new().plan_fft(n, direction);
    if plans.len() == 4 {
        plans.remove(0);
    }
    plans.push((n, direction, Arc::clone(&f)));
    f
}

/// The unit phasors `e^{i phi_k}` of `lines` lines from stream `stream` of the seed's ChaCha8
/// generator, in ascending line order.
fn phasors(seed: u64, stream: u64, lines: usize) -> Vec<Complex64> {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut rng = ChaCha8Rng::from_seed(key);
    rng.set_stream(stream);
    (0..lines)
        .map(|_| {
            let phi = 2.0 * PI * ((rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64));
            let (s, c) = libm::sincos(phi);
            Complex64::new(c, s)
        })
        .collect()
}

/// The outputs `j = first .. first + count` of the `n`-point inverse DFT
/// `z_j = sum_s a_s e^{2 pi i s j / n}` of a spectrum whose only lines are the signed
/// `s = -k_hi ..= k_hi`, by Bluestein's chirp z-transform. With
/// `s j = (s^2 + j^2 - (j - s)^2) / 2`,
///
/// ```text
/// z_j = e^{i pi j^2 / n} sum_s (a_s e^{i pi s^2 / n}) e^{-i pi (j - s)^2 / n}
/// ```
///
/// is a convolution of the `2 k_hi + 1` weighted lines with a chirp of `count + 2 k_hi`
/// points, done by FFTs of `L >= count + 4 k_hi` points instead of `n`: the few points kept
/// over the route cost what they need, not the whole period (the ODU route over the default
/// band: `L` = 18,000 instead of `n` = 409,600, and 0.3 MB of buffer instead of 13 MB). The
/// chirps' phases are `pi e / n` of exact integer exponents `e` reduced modulo `2 n`, their
/// sines and cosines libm's, and the FFTs rustfft's scalar ones: the same bits on every machine.
struct Zoom {
    k_hi: usize,
    /// `e^{i pi s^2 / n}`, `s = -k_hi ..= k_hi`.
    line_chirp: Vec<Complex64>,
    /// The FFT of the chirp `e^{-i pi (first - k_hi + t)^2 / n}`, `t = 0 .. L`, divided by `L`.
    kernel: Vec<Complex64>,
    /// `e^{i pi j^2 / n}`, `j = first .. first + count`.
    out_chirp: Vec<Complex64>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
}

impl Zoom {
    fn new(n: usize, k_hi: usize, first: i64, count: usize) -> Self {
        // The lines `-k_hi ..= k_hi` are distinct bins of the period.
        debug_assert!(2 * k_hi < n);
        let n = n as i64;
        let chirp = |e: i64| {
            let (s, c) = libm::sincos(PI * e.rem_euclid(2 * n) as f64 / n as f64);
            Complex64::new(c, s)
        };
        let lines = 2 * k_hi + 1;
        let len = fast_fft_size(count + lines - 1);
        let forward = planned_fft(len, FftDirection::Forward);
        let inverse = planned_fft(len, FftDirection::Inverse);
        let line_chirp = (0..lines as i64)
            .map(|i| {
                let s = i - k_hi as i64;
                chirp(s * s)
            })
            .collect();
        // The kernel's points t >= count + 2 k_hi never meet a kept output: any value serves.
        let mut kernel: Vec<Complex64> = (0..len as i64)
            .map(|t| {
                let d = first - k_hi as i64 + t;
                chirp(-d * d)
            })
            .collect();
        forward.process(&mut kernel);
        let inv_len = 1.0 / len as f64;
        kernel.iter_mut().for_each(|k| *k *= inv_len);
        let out_chirp = (first..first + count as i64).map(|j| chirp(j * j)).collect();
        Self {
            k_hi,
            line_chirp,
            kernel,
            out_chirp,
            forward,
            inverse,
        }
    }

    /// `z_j`, `j = first .. first + count`, of the lines `a` (`a[i]` at `s = i - k_hi`).
    fn outputs(&self, a: &[Complex64]) -> Vec<Complex64> {
        let mut u = vec![Complex64::new(0.0, 0.0); self.kernel.len()];
        for ((u, a), c) in u.iter_mut().zip(a).zip(&self.line_chirp) {
            *u = a * c;
        }
        self.forward.process(&mut u);
        for (u, k) in u.iter_mut().zip(&self.kernel) {
            *u *= k;
        }
        self.inverse.process(&mut u);
        // Output m sits at t = m + 2 k_hi of the convolution.
        u[2 * self.k_hi..]
            .iter()
            .zip(&self.out_chirp)
            .map(|(y, c)| y * c)
            .collect()
    }
}

/// The grid points `first .. first + count` (of a period of `n`) of one rail's sum of lines
/// `amplitudes` with unit phasors `phasors`: `[elevation, slope * dx]`.
fn realise(
    amplitudes: &[(usize, f64)],
    phasors: &[Complex64],
    zoom: &Zoom,
    d_omega: f64,
    dx: f64,
) -> Vec<[f64; 2]> {
    // z_j = h_j + i h'_j: the two-sided spectra of the real h and h' combined as H + i H'.
    let k_hi = zoom.k_hi;
    let mut a = vec![Complex64::new(0.0, 0.0); 2 * k_hi + 1];
    for (&(k, amp), p) in amplitudes.iter().zip(phasors) {
        let ck = p * amp;
        let w = k as f64 * d_omega;
        a[k_hi + k] += ck * (0.5 * (1.0 - w));
        a[k_hi - k] += ck.conj() * (0.5 * (1.0 + w));
    }
    zoom.outputs(&a).iter().map(|z| [z.re, z.im * dx]).collect()
}

/// The smallest `2^a 3^b 5^c >= m`.
fn fast_fft_size(m: usize) -> usize {
    let m = m.max(1);
    let mut best = m.next_power_of_two();
    let mut p5 = 1usize;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut v = p35;
            while v < m {
                v *= 2;
            }
            best = best.min(v);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// 3-point Gauss-Legendre quadrature of `f` over `[a, b]`.
fn gauss_legendre_3(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    let x = 0.774_596_669_241_483_4 * h;
    h * (8.0 * f(m) + 5.0 * (f(m - x) + f(m + x))) / 9.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_sizes_are_5_smooth_and_minimal() {
        let smooth = |mut v: usize| {
            for p in [2, 3, 5] {
                while v % p == 0 {
                    v /= p;
                }
            }
            v == 1
        };
        for m in 1..2000 {
            let n = fast_fft_size(m);
            assert!(n >= m && smooth(n), "{m} -> {n}");
            assert!((m..n).all(|v| !smooth(v)), "{m} -> {n}");
        }
        assert_eq!(fast_fft_size(102_400), 102_400);
    }

    /// The chirp z-transform equals the inverse DFT summed term by term, for even and odd
    /// periods and for outputs that start below zero and run past the period.
    #[test]
    fn zoom_is_the_inverse_dft_at_the_kept_points() {
        for (n, k_hi, first, count) in [
            (300usize, 7usize, -13i64, 50usize),
            (375, 11, 340, 90),
            (64, 0, 5, 3),
        ] {
            let zoom = Zoom::new(n, k_hi, first, count);
            let a: Vec<Complex64> = (0..2 * k_hi + 1)
                .map(|i| Complex64::new((0.37 * i as f64).sin() + 0.2, (1.3 * i as f64).cos()))
                .collect();
            let scale: f64 = a.iter().map(|c| c.norm()).sum();
            let z = zoom.outputs(&a);
            assert_eq!(z.len(), count);
            for (m, z) in z.iter().enumerate() {
                let j = first + m as i64;
                let direct: Complex64 = a
                    .iter()
                    .enumerate()
                    .map(|(i, a)| {
                        let s = i as i64 - k_hi as i64;
                        let e = (s * j).rem_euclid(n as i64) as f64;
                        let (sn, cs) = libm::sincos(2.0 * PI * e / n as f64);
                        a * Complex64::new(cs, sn)
                    })
                    .sum();
                assert!(
                    (z - direct).norm() < 1e-13 * scale,
                    "n {n} j {j}: {z} vs {direct}"
                );
            }
        }
    }

    fn irr(sides: Sides) -> Irregularity {
        Irregularity {
            wavelength_min: 2.0,
            wavelength_max: 50.0,
            sides,
            ..Irregularity::new(Spectrum::GermanHigh, 7)
        }
    }

    /// At a grid point the interpolant returns the grid values; between points its slope is
    /// the derivative of its elevation (central differences).
    #[test]
    fn hermite_reproduces_grid_and_is_consistent() {
        let p = RandomProfile::generate(&irr(Sides::Independent), (-20.0, 100.0)).unwrap();
        for rail in [Rail::Left, Rail::Right, Rail::Centre] {
            let grid = p.grid(rail);
            for &(x, e, s) in grid.iter().skip(1).step_by(37).take(30) {
                let (ea, sa) = p.at(rail, x);
                assert!((ea - e).abs() <= 1e-12 * e.abs().max(1e-6), "{x}");
                assert!((sa - s).abs() <= 1e-9 * s.abs().max(1e-6), "{x}");
            }
            let h = 1e-5;
            for i in 0..200 {
                let x = -19.0 + 0.5937 * i as f64;
                let (_, s) = p.at(rail, x);
                let fd = (p.at(rail, x + h).0 - p.at(rail, x - h).0) / (2.0 * h);
                assert!((fd - s).abs() < 1e-6 * s.abs().max(1e-4), "{x}: {fd} vs {s}");
            }
        }
    }

    /// The grid slope is the derivative of the grid elevation: a high-order central difference
    /// of the grid elevations matches it to the truncation error of the difference.
    #[test]
    fn grid_slope_is_derivative_of_elevation() {
        let p = RandomProfile::generate(&irr(Sides::Identical), (0.0, 200.0)).unwrap();
        let g = p.grid(Rail::Left);
        let dx = p.spacing();
        let (mut err, mut scale) = (0.0f64, 0.0f64);
        for i in 3..g.len() - 3 {
            let e = |k: usize| g[k].1;
            let fd = (45.0 * (e(i + 1) - e(i - 1)) - 9.0 * (e(i + 2) - e(i - 2)) + (e(i + 3) - e(i - 3)))
                / (60.0 * dx);
            err = err.max((fd - g[i].2).abs());
            scale = scale.max(g[i].2.abs());
        }
        assert!(err < 1e-3 * scale, "{err} vs {scale}");
    }

    /// Outside the route the elevation is held and the slope is zero.
    #[test]
    fn held_outside_the_route() {
        let p = RandomProfile::generate(&irr(Sides::Identical), (0.0, 100.0)).unwrap();
        let g = p.grid(Rail::Left);
        assert_eq!(p.at(Rail::Left, -1e3), (g[0].1, 0.0));
        assert_eq!(p.at(Rail::Left, 1e6), (g[g.len() - 1].1, 0.0));
        assert_eq!(p.at(Rail::Left, f64::NAN), (g[0].1, 0.0));
    }

    #[test]
    fn too_fine_a_grid_is_refused() {
        let mut i = irr(Sides::Identical);
        i.wavelength_min = 1e-3;
        let e = RandomProfile::generate(&i, (0.0, 100.0)).unwrap_err();
        assert_eq!(e.key, "guideway.irregularity.wavelength_min");
    }
}
