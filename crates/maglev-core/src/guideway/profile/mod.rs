//! The guideway's surface profile: everything that makes the levitation surface depart from
//! the nominal flat one, apart from the guideway's own deflection.
//!
//! The profile is the sum of
//!
//! * a random irregularity drawn from a spectrum ([`spectra`], [`random`]),
//! * a measured profile ([`measured`]),
//! * deterministic geometry: span camber, support settlement, steps at supports, local dips,
//!   bumps and ramps ([`geometry`]),
//!
//! each optional. [`ProfileSpec`] holds the inputs (plain data, `Default` = flat),
//! [`ProfileSpec::validate`] checks them naming the scenario keys, and [`GuidewayProfile::build`]
//! makes the [`SurfaceProfile`] the interaction layer evaluates every step. Conventions (see
//! also `docs/surface.md`): route position `x` in m from the first support, elevations in m
//! positive upward (a higher surface opens the gap of a magnet below it), slopes `d/dx`,
//! spatial angular frequency `Omega` in rad/m, one-sided PSDs in m^2/(rad/m).
//!
//! [`sample`] and [`realised_psd`] give what `maglev profile` shows: the profile on a grid and
//! the realised PSD of a sampled profile, to compare with [`Irregularity::target_psd`].

pub mod geometry;
pub mod measured;
pub mod random;
pub mod spectra;

use std::f64::consts::PI;

pub use geometry::{Feature, Geometry, SupportOffset};
pub use measured::MeasuredProfile;
pub use random::{Irregularity, RandomProfile, Sides};
pub use spectra::{FraClass, PowerLaw, Spectrum};

use crate::interaction::surface::each_point;
use crate::interaction::{Rail, SurfaceProfile};
use crate::problem::{Checker, Problem};
use crate::ride::{welch, Detrend, RideError, WelchOptions, Window};

pub use crate::problem::TableError;

/// Everything that shapes the surface, as the scenario gives it. `Default` is flat.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProfileSpec {
    /// `[guideway.irregularity]`.
    pub irregularity: Option<Irregularity>,
    /// `guideway.profile_file`, read and validated.
    pub measured: Option<MeasuredProfile>,
    /// `guideway.camber` (m at mid-span, positive upward).
    pub camber: f64,
    /// `guideway.settlement` (m, positive: the support is lower).
    pub settlement: Vec<SupportOffset>,
    /// `guideway.steps` (m, positive: the surface after the support is higher).
    pub steps: Vec<SupportOffset>,
    /// `[[guideway.features]]`.
    pub features: Vec<Feature>,
}

impl ProfileSpec {
    /// True when nothing departs from the flat surface.
    pub fn is_flat(&self) -> bool {
        self.irregularity.as_ref().is_none_or(|i| i.scale == 0.0)
            && self.measured.is_none()
            && self.camber == 0.0
            && self.settlement.iter().all(|s| s.value == 0.0)
            && self.steps.iter().all(|s| s.value == 0.0)
            && self.features.is_empty()
    }

    /// Check every value, adding each problem to `c`, for a guideway of `n_supports` supports
    /// (spans + 1, numbered from 0).
    pub fn validate(&self, c: &mut Checker, n_supports: usize) {
        if let Some(irr) = &self.irregularity {
            validate_irregularity(irr, c);
        }
        c.finite("guideway.camber", self.camber);
        for (name, list) in [("settlement", &self.settlement), ("steps", &self.steps)] {
            for (i, o) in list.iter().enumerate() {
                let key = format!("guideway.{name}[{i}]");
                if o.support >= n_supports {
                    c.push(
                        format!("{key}.support"),
                        format!(
                            "support {} does not exist: the guideway has supports 0 to {} (0 at x = 0, one at the end of every span)",
                            o.support,
                            n_supports.saturating_sub(1)
                        ),
                    );
                } else if let Some(j) = list[..i].iter().position(|p| p.support == o.support) {
                    c.push(
                        format!("{key}.support"),
                        format!("support {} is already given by guideway.{name}[{j}]", o.support),
                    );
                }
                c.finite(format!("{key}.value"), o.value);
            }
        }
        for (i, f) in self.features.iter().enumerate() {
            let key = format!("guideway.features[{i}]");
            let (position, length) = f.extent();
            c.finite(format!("{key}.position"), position);
            c.positive(format!("{key}.length"), length);
            match *f {
                Feature::Dip { depth, .. } => c.positive(format!("{key}.depth"), depth),
                Feature::Bump { height, .. } => c.positive(format!("{key}.height"), height),
                Feature::Ramp { height, .. } => c.finite(format!("{key}.height"), height),
            }
        }
    }
}

fn validate_irregularity(irr: &Irregularity, c: &mut Checker) {
    const K: &str = "guideway.irregularity";
    let before = c.problems.len();
    c.positive(format!("{K}.wavelength_min"), irr.wavelength_min);
    c.positive(format!("{K}.wavelength_max"), irr.wavelength_max);
    let band_ok = c.problems.len() == before;
    if band_ok && irr.wavelength_min >= irr.wavelength_max {
        c.push(
            format!("{K}.wavelength_max"),
            format!(
                "must be longer than wavelength_min (got wavelength_min = {} m, wavelength_max = {} m: the band is inverted or empty)",
                irr.wavelength_min, irr.wavelength_max
            ),
        );
    }
    c.non_negative(format!("{K}.scale"), irr.scale);
    match &irr.spectrum {
        Spectrum::PowerLaw(p) => {
            c.positive(format!("{K}.reference_psd"), p.reference_psd);
            c.positive(format!("{K}.reference_wavenumber"), p.reference_wavenumber);
            c.finite(format!("{K}.exponent"), p.exponent);
        }
        Spectrum::Tabulated(t) if band_ok => {
            let (lo, hi) = irr.band();
            let (t_lo, t_hi) = t.range();
            let tol = 1e-9;
            if lo < t_lo * (1.0 - tol) {
                c.push(
                    format!("{K}.wavelength_max"),
                    format!(
                        "{} m needs the PSD at {lo:.6} rad/m, below the first wavenumber of guideway.irregularity.file ({t_lo:.6} rad/m, wavelength {:.3} m)",
                        irr.wavelength_max,
                        2.0 * PI / t_lo
                    ),
                );
            }
            if hi > t_hi * (1.0 + tol) {
                c.push(
                    format!("{K}.wavelength_min"),
                    format!(
                        "{} m needs the PSD at {hi:.6} rad/m, above the last wavenumber of guideway.irregularity.file ({t_hi:.6} rad/m, wavelength {:.3} m)",
                        irr.wavelength_min,
                        2.0 * PI / t_hi
                    ),
                );
            }
        }
        _ => {}
    }
}

/// The built surface profile: the sum of every part of a [`ProfileSpec`].
#[derive(Debug, Clone)]
pub struct GuidewayProfile {
    random: Option<RandomProfile>,
    measured: Option<MeasuredProfile>,
    geometry: Option<Geometry>,
}

impl GuidewayProfile {
    /// Build the profile of `spec` over a guideway of spans `span_lengths` (m), the random
    /// part covering the route range `x_range = (x_start, x_end)` (m, approaches included).
    ///
    /// # Errors
    /// The first problem [`ProfileSpec::validate`] finds, or one of
    /// [`RandomProfile::generate`].
    pub fn build(spec: &ProfileSpec, span_lengths: &[f64], x_range: (f64, f64)) -> Result<Self, Problem> {
        let mut c = Checker::default();
        spec.validate(&mut c, span_lengths.len() + 1);
        c.first()?;
        let random = match &spec.irregularity {
            Some(irr) if irr.scale != 0.0 => Some(RandomProfile::generate(irr, x_range)?),
            _ => None,
        };
        let geometry = Geometry::new(
            span_lengths,
            spec.camber,
            &spec.settlement,
            &spec.steps,
            &spec.features,
        );
        Ok(Self {
            random,
            measured: spec.measured.clone(),
            geometry: (!geometry.is_empty()).then_some(geometry),
        })
    }

    /// True when every part is absent (the surface is flat).
    pub fn is_flat(&self) -> bool {
        self.random.is_none() && self.measured.is_none() && self.geometry.is_none()
    }

    /// The random irregularity alone, if any (for its realised PSD).
    pub fn irregularity(&self) -> Option<&RandomProfile> {
        self.random.as_ref()
    }

    /// The measured profile alone, if any.
    pub fn measured(&self) -> Option<&MeasuredProfile> {
        self.measured.as_ref()
    }

    /// The deterministic geometry alone, if any.
    pub fn geometry(&self) -> Option<&Geometry> {
        self.geometry.as_ref()
    }
}

impl GuidewayProfile {
    /// The measured profile and the geometry (kept out of line so that a random profile alone
    /// stays a short call).
    #[inline(never)]
    fn deterministic_at(&self, rail: Rail, x: f64) -> (f64, f64) {
        let (mut e, mut s) = match &self.measured {
            Some(m) => m.at(rail, x),
            None => (0.0, 0.0),
        };
        if let Some(g) = &self.geometry {
            let (a, b) = g.elevation(x);
            (e, s) = (e + a, s + b);
        }
        (e, s)
    }
}

impl SurfaceProfile for GuidewayProfile {
    #[inline(always)]
    fn at(&self, rail: Rail, x: f64) -> (f64, f64) {
        let (e, s) = match &self.random {
            Some(r) => r.at(rail, x),
            None => (0.0, 0.0),
        };
        if self.measured.is_none() && self.geometry.is_none() {
            return (e, s);
        }
        let (a, b) = self.deterministic_at(rail, x);
        (e + a, s + b)
    }

    fn sample(&self, rail: Rail, x_refs: &[f64], offsets: &[f64], out: &mut [(f64, f64)]) {
        match &self.random {
            Some(r) => r.sample(rail, x_refs, offsets, out),
            None => out.iter_mut().for_each(|o| *o = (0.0, 0.0)),
        }
        if self.measured.is_some() || self.geometry.is_some() {
            each_point(x_refs, offsets, out, |o, x| {
                let (a, b) = self.deterministic_at(rail, x);
                *o = (o.0 + a, o.1 + b);
            });
        }
    }
}

/// Sorted positions with an O(1) search for near-uniform spacing: `partition_point(|p| p <= x)`
/// started from the index the mean spacing predicts.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Knots {
    x: Vec<f64>,
    inv_mean: f64,
}

impl Knots {
    /// `x` increasing, at least 1 entry.
    pub(crate) fn new(x: Vec<f64>) -> Self {
        let n = x.len();
        let inv_mean = (n.saturating_sub(1)) as f64 / (x[n - 1] - x[0]);
        let inv_mean = if inv_mean.is_finite() && inv_mean > 0.0 {
            inv_mean
        } else {
            0.0
        };
        Self { x, inv_mean }
    }

    pub(crate) fn x(&self) -> &[f64] {
        &self.x
    }

    /// How many knots are at or before `x` (0 for NaN).
    #[inline]
    pub(crate) fn count_at_or_before(&self, x: f64) -> usize {
        let xs = &self.x;
        let n = xs.len();
        let g = (x - xs[0]) * self.inv_mean + 1.0;
        let mut p = if g > 0.0 { (g as i64 as usize).min(n) } else { 0 };
        for _ in 0..4 {
            if p > 0 && xs[p - 1] > x {
                p -= 1;
            } else if p < n && xs[p] <= x {
                p += 1;
            } else {
                return p;
            }
        }
        if (p == 0 || xs[p - 1] <= x) && (p == n || xs[p] > x) {
            p
        } else {
            xs.partition_point(|&k| k <= x)
        }
    }
}

/// A profile sampled on a uniform grid.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProfileSamples {
    /// Positions (m).
    pub x: Vec<f64>,
    /// Elevations (m, up).
    pub elevation: Vec<f64>,
    /// Slopes (-).
    pub slope: Vec<f64>,
}

/// `profile` on `rail` at `x_start + i spacing` for every `i` with the position not beyond
/// `x_end` (to within 1e-9 of a spacing). Empty for a non-positive or non-finite spacing or an
/// empty range.
pub fn sample(
    profile: &dyn SurfaceProfile,
    rail: Rail,
    x_start: f64,
    x_end: f64,
    spacing: f64,
) -> ProfileSamples {
    let mut out = ProfileSamples::default();
    let steps = (x_end - x_start) / spacing;
    if !(spacing > 0.0 && steps.is_finite() && steps >= 0.0) {
        return out;
    }
    let n = (steps + 1e-9).floor() as usize + 1;
    out.x.reserve(n);
    out.elevation.reserve(n);
    out.slope.reserve(n);
    for i in 0..n {
        let x = x_start + i as f64 * spacing;
        let (e, s) = profile.at(rail, x);
        out.x.push(x);
        out.elevation.push(e);
        out.slope.push(s);
    }
    out
}

/// A realised one-sided PSD of a sampled profile, in spatial angular frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialPsd {
    /// Bin wavenumbers `Omega` (rad/m), from 0.
    pub wavenumber_rad_per_m: Vec<f64>,
    /// One-sided density (m^2/(rad/m)).
    pub psd_m2_per_rad_per_m: Vec<f64>,
    /// Bin spacing (rad/m).
    pub resolution_rad_per_m: f64,
    /// Segments averaged.
    pub segments: usize,
}

impl SpatialPsd {
    /// `sum S dOmega` over every bin (m^2): the variance of the (mean-removed) record.
    pub fn total_power(&self) -> f64 {
        self.psd_m2_per_rad_per_m.iter().sum::<f64>() * self.resolution_rad_per_m
    }
}

/// Welch PSD ([`crate::ride::welch`], Hann window, 50 % overlap, segment mean removed) of
/// `elevation` sampled every `spacing` m, converted to angular wavenumber.
///
/// Welch is run with the sample rate `1 / spacing` samples per metre, so its bins are
/// spatial frequencies `n` in cycles/m and its density `S_n` is in m^2/(cycle/m); then
/// `Omega = 2 pi n` and `S_Omega = S_n / (2 pi)`, which keeps `sum S dOmega` equal to
/// `sum S_n dn`, the variance. Segments are `segment_length` m long (rounded to samples);
/// `None` takes the longest that gives 8 half-overlapping segments (record / 4.5).
///
/// # Errors
/// Those of [`crate::ride::welch`]: too few samples, a non-finite sample, a bad spacing or a
/// segment longer than the record.
pub fn realised_psd(
    elevation: &[f64],
    spacing: f64,
    segment_length: Option<f64>,
) -> Result<SpatialPsd, RideError> {
    let len = match segment_length {
        Some(l) => {
            let n = (l / spacing).round();
            if n.is_finite() && n >= 0.0 {
                n as usize
            } else {
                0
            }
        }
        None => ((elevation.len() as f64 / 4.5).floor() as usize).max(2),
    };
    let opts = WelchOptions {
        window: Window::Hann,
        segment_length: Some(len),
        overlap: 0.5,
        detrend: Detrend::Mean,
    };
    let psd = welch(elevation, 1.0 / spacing, &opts)?;
    let two_pi = 2.0 * PI;
    Ok(SpatialPsd {
        wavenumber_rad_per_m: psd.frequency_hz.iter().map(|n| two_pi * n).collect(),
        psd_m2_per_rad_per_m: psd.density.iter().map(|g| g / two_pi).collect(),
        resolution_rad_per_m: two_pi * psd.resolution_hz,
        segments: psd.segments,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sine of amplitude a and wavelength 5 m: its realised PSD peaks at 2 pi / 5 rad/m
    /// and its power `sum S dOmega` is a^2 / 2 (the density conversion keeps the variance).
    #[test]
    fn realised_psd_converts_to_rad_per_m() {
        let (a, lambda, dx) = (2e-3, 5.0, 0.1);
        let y: Vec<f64> = (0..20_000)
            .map(|i| a * (2.0 * PI * i as f64 * dx / lambda).sin())
            .collect();
        let p = realised_psd(&y, dx, Some(200.0)).unwrap();
        assert!(
            (p.total_power() - a * a / 2.0).abs() < 1e-3 * a * a / 2.0,
            "{}",
            p.total_power()
        );
        let peak = (0..p.psd_m2_per_rad_per_m.len())
            .max_by(|&i, &j| p.psd_m2_per_rad_per_m[i].total_cmp(&p.psd_m2_per_rad_per_m[j]))
            .unwrap();
        assert!((p.wavenumber_rad_per_m[peak] - 2.0 * PI / lambda).abs() < 1e-9);
        assert!((p.resolution_rad_per_m - 2.0 * PI / 200.0).abs() < 1e-12);
        // White noise of variance s2 sampled every dx has S_Omega = s2 dx / pi (one-sided,
        // flat up to the Nyquist wavenumber pi / dx).
        let mut state = 1u64;
        let noise: Vec<f64> = (0..40_000)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 12f64.sqrt()
            })
            .collect();
        let p = realised_psd(&noise, dx, Some(50.0)).unwrap();
        let n = p.psd_m2_per_rad_per_m.len();
        let mean = p.psd_m2_per_rad_per_m[1..n - 1].iter().sum::<f64>() / (n - 2) as f64;
        assert!((mean / (dx / PI) - 1.0).abs() < 0.03, "{mean}");
    }

    #[test]
    fn default_is_flat_and_builds_flat() {
        let spec = ProfileSpec::default();
        assert!(spec.is_flat());
        let p = GuidewayProfile::build(&spec, &[27.0; 3], (-50.0, 130.0)).unwrap();
        assert!(p.is_flat());
        assert_eq!(p.at(Rail::Left, 13.0), (0.0, 0.0));
        let zero_scale = ProfileSpec {
            irregularity: Some(Irregularity {
                scale: 0.0,
                ..Irregularity::new(Spectrum::GermanLow, 1)
            }),
            ..ProfileSpec::default()
        };
        assert!(zero_scale.is_flat());
        assert!(!ProfileSpec {
            camber: 1e-3,
            ..ProfileSpec::default()
        }
        .is_flat());
    }

    /// Sampling several points at several reference positions at once gives what `at` gives at
    /// each, bit for bit, for a random profile alone and with a deterministic part, on each rail,
    /// inside and outside the route.
    #[test]
    fn sample_is_at_at_every_point() {
        let random = ProfileSpec {
            irregularity: Some(Irregularity {
                sides: Sides::Independent,
                ..Irregularity::new(Spectrum::GermanHigh, 3)
            }),
            ..ProfileSpec::default()
        };
        let with_camber = ProfileSpec {
            camber: 2e-3,
            ..random.clone()
        };
        let offsets: Vec<f64> = (0..9).map(|i| -11.3 + 2.71 * i as f64).collect();
        for spec in [random, with_camber] {
            let p = GuidewayProfile::build(&spec, &[27.0; 3], (-20.0, 100.0)).unwrap();
            for rail in [Rail::Left, Rail::Right, Rail::Centre] {
                // Single positions, and a sweep in and out of the route (four at a time where
                // the CPU has AVX2; groups with a position outside or NaN, and the last three,
                // one at a time).
                let mut x_refs = vec![-40.0, 0.3, 13.37, 80.0, 140.0];
                x_refs.extend((0..203).map(|k| -31.0 + 0.6137 * k as f64));
                x_refs[100] = f64::NAN;
                let mut out = vec![(f64::NAN, f64::NAN); x_refs.len() * offsets.len()];
                p.sample(rail, &x_refs, &offsets, &mut out);
                for (&x_ref, row) in x_refs.iter().zip(out.chunks_exact(offsets.len())) {
                    for (&o, &v) in offsets.iter().zip(row) {
                        let (e, s) = p.at(rail, x_ref + o);
                        assert_eq!(v.0.to_bits(), e.to_bits(), "{rail:?} at {x_ref} + {o}");
                        assert_eq!(v.1.to_bits(), s.to_bits(), "{rail:?} at {x_ref} + {o}");
                    }
                }
            }
        }
    }

    /// The guided search agrees with a binary search on uniform, irregular and clustered knots.
    #[test]
    fn knot_search_is_partition_point() {
        let sets: [Vec<f64>; 3] = [
            (0..50).map(|i| i as f64 * 0.5).collect(),
            (0..50)
                .map(|i| i as f64 * 0.5 + 0.2 * ((i * 7) % 5) as f64 / 5.0)
                .collect(),
            (0..50)
                .map(|i| if i < 45 { i as f64 * 0.01 } else { 10.0 * i as f64 })
                .collect(),
        ];
        for xs in sets {
            let k = Knots::new(xs.clone());
            for j in -100..6000 {
                let x = j as f64 * 0.0973;
                assert_eq!(k.count_at_or_before(x), xs.partition_point(|&p| p <= x), "{x}");
            }
            for &x in &xs {
                assert_eq!(k.count_at_or_before(x), xs.partition_point(|&p| p <= x));
            }
            assert_eq!(k.count_at_or_before(f64::NAN), 0);
        }
    }

    #[test]
    fn sample_covers_the_range() {
        let g = Geometry::new(&[10.0], 0.001, &[], &[], &[]);
        let s = sample(&g, Rail::Left, 0.0, 10.0, 0.1);
        assert_eq!(s.x.len(), 101);
        assert!((s.elevation[50] - 0.001).abs() < 1e-15);
        assert!((s.x[100] - 10.0).abs() < 1e-12);
        assert!(sample(&g, Rail::Left, 0.0, 10.0, 0.0).x.is_empty());
        assert!(sample(&g, Rail::Left, 1.0, 0.0, 0.1).x.is_empty());
    }
}
