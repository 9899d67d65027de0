//! Tests of the guideway surface profile (`maglev_core::guideway::profile`): the generator's
//! statistics against the published spectrum formulas (computed here, not by the library),
//! the documented construction of a realisation, determinism, the two side models, the sum of
//! the parts and the input checks.

use std::f64::consts::PI;

use chacha20::rand_core::{Rng, SeedableRng};
use chacha20::ChaCha8Rng;
use maglev_core::guideway::profile::{
    realised_psd, sample, Feature, FraClass, GuidewayProfile, Irregularity, MeasuredProfile, PowerLaw,
    ProfileSpec, RandomProfile, Sides, Spectrum, SupportOffset,
};
use maglev_core::interaction::{Rail, SurfaceProfile};
use maglev_core::problem::Checker;

// ---------------------------------------------------------------------------------------
// The published formulas (see shared notes, guideway-irregularity.md), written out here
// ---------------------------------------------------------------------------------------

/// German high-speed spectrum: A Wc^2 / ((W^2 + Wr^2)(W^2 + Wc^2)), Wc = 0.8246, Wr = 0.0206.
fn german(a: f64, w: f64) -> f64 {
    a * 0.8246f64.powi(2) / ((w * w + 0.0206f64.powi(2)) * (w * w + 0.8246f64.powi(2)))
}

/// FRA: 0.25 A Wc^2 / (W^2 (W^2 + Wc^2)), Wc = 0.8245, A in cm^2 rad/m.
fn fra(a_cm2: f64, w: f64) -> f64 {
    0.25 * a_cm2 * 1e-4 * 0.8245f64.powi(2) / (w * w * (w * w + 0.8245f64.powi(2)))
}

const GERMAN_LOW: f64 = 4.032e-7;
const GERMAN_HIGH: f64 = 1.080e-6;
const FRA_4: f64 = 0.5376;

/// Composite Simpson of `f` over `[a, b]` in ln(Omega), `n` (even) intervals.
fn integral(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let (u0, u1) = (a.ln(), b.ln());
    let h = (u1 - u0) / n as f64;
    let g = |u: f64| f(u.exp()) * u.exp();
    let mut s = g(u0) + g(u1);
    for i in 1..n {
        s += g(u0 + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

fn irregularity(spectrum: Spectrum, seed: u64, lmin: f64, lmax: f64, sides: Sides) -> Irregularity {
    Irregularity {
        spectrum,
        seed,
        wavelength_min: lmin,
        wavelength_max: lmax,
        scale: 1.0,
        sides,
    }
}

fn random_only(irr: Irregularity, x_range: (f64, f64)) -> GuidewayProfile {
    let spec = ProfileSpec {
        irregularity: Some(irr),
        ..ProfileSpec::default()
    };
    GuidewayProfile::build(&spec, &[27.0; 3], x_range).unwrap()
}

fn variance(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ma, mb) = (
        a.iter().sum::<f64>() / a.len() as f64,
        b.iter().sum::<f64>() / b.len() as f64,
    );
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    cov / (variance(a) * variance(b)).sqrt() / a.len() as f64
}

// ---------------------------------------------------------------------------------------
// Statistics of the generator
// ---------------------------------------------------------------------------------------

/// Averaged over 50 seeds, the realised PSD matches the target within 10 % in every
/// one-third-octave band inside the wavelength band (bands `2^(k/3)` rad/m, edges
/// `2^(+-1/6)` about the centre, both edges inside the band). Realised and target are each
/// averaged over the same Welch bins of the band. Both rails of independent sides.
#[test]
fn realised_psd_matches_target_in_third_octave_bands() {
    let (lmin, lmax) = (2.0, 100.0);
    let (lo, hi) = (2.0 * PI / lmax, 2.0 * PI / lmin);
    let (length, dx, segment) = (12_000.0, 0.25, 6000.0);
    for (name, spectrum, target) in [
        (
            "german_low",
            Spectrum::GermanLow,
            Box::new(|w| german(GERMAN_LOW, w)) as Box<dyn Fn(f64) -> f64>,
        ),
        (
            "fra_4",
            Spectrum::Fra(FraClass::new(4).unwrap()),
            Box::new(|w| fra(FRA_4, w)),
        ),
    ] {
        let mut sum: Option<Vec<f64>> = None;
        let mut omega = Vec::new();
        let seeds = 50;
        for seed in 0..seeds {
            let sides = if seed % 2 == 0 {
                Sides::Independent
            } else {
                Sides::Identical
            };
            let rail = if seed % 4 == 0 { Rail::Right } else { Rail::Left };
            let p = random_only(
                irregularity(spectrum.clone(), seed, lmin, lmax, sides),
                (0.0, length),
            );
            let s = sample(&p, rail, 0.0, length, dx);
            let psd = realised_psd(&s.elevation, dx, Some(segment)).unwrap();
            omega = psd.wavenumber_rad_per_m.clone();
            match &mut sum {
                None => sum = Some(psd.psd_m2_per_rad_per_m),
                Some(acc) => acc
                    .iter_mut()
                    .zip(&psd.psd_m2_per_rad_per_m)
                    .for_each(|(a, b)| *a += b),
            }
        }
        let mean: Vec<f64> = sum.unwrap().iter().map(|s| s / seeds as f64).collect();
        let mut bands = 0;
        for k in -30..30 {
            let centre = 2f64.powf(k as f64 / 3.0);
            let (a, b) = (centre * 2f64.powf(-1.0 / 6.0), centre * 2f64.powf(1.0 / 6.0));
            if a < lo || b > hi {
                continue;
            }
            let bins: Vec<usize> = (0..omega.len())
                .filter(|&i| omega[i] >= a && omega[i] < b)
                .collect();
            assert!(bins.len() >= 8, "{name}: band {centre} has {} bins", bins.len());
            let realised: f64 = bins.iter().map(|&i| mean[i]).sum();
            let expected: f64 = bins.iter().map(|&i| target(omega[i])).sum();
            let err = realised / expected - 1.0;
            assert!(
                err.abs() < 0.10,
                "{name}: band {centre:.4} rad/m off by {:.1} %",
                100.0 * err
            );
            bands += 1;
        }
        assert!(
            bands >= 15,
            "{name}: only {bands} bands inside the wavelength band"
        );
        // Nothing outside the band: well below it the realised PSD is a small fraction of
        // the target's level at the band edge.
        let below: Vec<usize> = (1..omega.len()).filter(|&i| omega[i] < 0.5 * lo).collect();
        let leak = below.iter().map(|&i| mean[i]).sum::<f64>() / below.len() as f64;
        assert!(leak < 0.01 * target(lo), "{name}: {leak} below the band");
    }
}

/// The variance of one long realisation equals the band integral of the target (computed
/// here by Simpson's rule on the formula) within 5 %: German high, 1.5 to 300 m, and FRA
/// class 4 with a scale of 0.5 (variance times 0.25).
#[test]
fn variance_of_a_long_realisation_is_the_band_integral() {
    for (spectrum, scale, target) in [
        (
            Spectrum::GermanHigh,
            1.0,
            Box::new(|w| german(GERMAN_HIGH, w)) as Box<dyn Fn(f64) -> f64>,
        ),
        (
            Spectrum::Fra(FraClass::new(4).unwrap()),
            0.5,
            Box::new(|w| fra(FRA_4, w)),
        ),
    ] {
        let (lmin, lmax) = (1.5, 300.0);
        let irr = Irregularity {
            scale,
            ..irregularity(spectrum, 2024, lmin, lmax, Sides::Identical)
        };
        let length = 30_000.0;
        let p = random_only(irr, (0.0, length));
        let s = sample(&p, Rail::Left, 0.0, length, 0.5);
        let expected = scale * scale * integral(&target, 2.0 * PI / lmax, 2.0 * PI / lmin, 20_000);
        let got = variance(&s.elevation);
        assert!((got / expected - 1.0).abs() < 0.05, "{got} vs {expected}");
        // And the slope's variance is that of the slope spectrum Omega^2 S.
        let expected_slope =
            scale * scale * integral(|w| w * w * target(w), 2.0 * PI / lmax, 2.0 * PI / lmin, 20_000);
        let got_slope = variance(&s.slope);
        assert!(
            (got_slope / expected_slope - 1.0).abs() < 0.05,
            "{got_slope} vs {expected_slope}"
        );
    }
}

/// A realisation is the documented sum: lines `k dOmega` (`dOmega = 2 pi / P`) whose cells meet
/// the band, amplitude `sqrt(2 * cell integral)`, phases from ChaCha8 keyed by the seed's
/// little-endian bytes (stream 0 left; the right rail's mixed with stream 1 as documented),
/// `phi = 2 pi (word >> 11) 2^-53`, phases
/// referred to x = 0. Summed directly here and compared with the library's FFT and Hermite
/// interpolation, elevation and slope, on both rails, at points between grid points.
#[test]
fn realisation_is_the_documented_sum() {
    let (lmin, lmax, seed) = (2.0, 50.0, 99u64);
    let irr = irregularity(Spectrum::GermanHigh, seed, lmin, lmax, Sides::Independent);
    let x_range = (-30.0, 200.0);
    let p = RandomProfile::generate(&irr, x_range).unwrap();
    let period = p.period();
    assert!(period >= 32.0 * lmax && period >= x_range.1 - x_range.0 + lmax);
    assert!(p.spacing() <= lmin / 64.0);
    let d = 2.0 * PI / period;
    let (lo, hi) = (2.0 * PI / lmax, 2.0 * PI / lmin);
    let lines: Vec<(f64, f64)> = (((lo / d).round() as usize).max(1)..=(hi / d).round() as usize)
        .map(|k| {
            let w = k as f64 * d;
            let (a, b) = ((w - 0.5 * d).max(lo), (w + 0.5 * d).min(hi));
            let power = if b > a {
                integral(|o| german(GERMAN_HIGH, o), a, b, 16)
            } else {
                0.0
            };
            (w, (2.0 * power).sqrt())
        })
        .collect();
    assert_eq!(lines.len(), p.lines());
    let stream_phases = |stream: u64| -> Vec<f64> {
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        let mut rng = ChaCha8Rng::from_seed(key);
        rng.set_stream(stream);
        lines
            .iter()
            .map(|_| 2.0 * PI * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
            .collect()
    };
    let left = stream_phases(0);
    // The right rail: the phase of rho e^{i phi} + sqrt(1 - rho^2) e^{i psi}, with
    // rho = Omega_s^2 / (Omega^2 + Omega_s^2), Omega_s = 0.438 rad/m (module docs).
    let own = stream_phases(1);
    let right: Vec<f64> = lines
        .iter()
        .zip(left.iter().zip(&own))
        .map(|(&(w, _), (&phi, &psi))| {
            let rho = 0.438f64.powi(2) / (w * w + 0.438f64.powi(2));
            let s = (1.0 - rho * rho).sqrt();
            (rho * phi.sin() + s * psi.sin()).atan2(rho * phi.cos() + s * psi.cos())
        })
        .collect();
    for (phases, rail) in [(left, Rail::Left), (right, Rail::Right)] {
        let (mut rms, mut worst, mut rms_s, mut worst_s) = (0.0, 0.0f64, 0.0, 0.0f64);
        for i in 0..60 {
            let x = -29.0 + 3.777 * i as f64;
            let (mut e, mut s) = (0.0, 0.0);
            for ((w, a), phi) in lines.iter().zip(&phases) {
                e += a * (w * x + phi).cos();
                s -= a * w * (w * x + phi).sin();
            }
            let (ge, gs) = p.at(rail, x);
            worst = worst.max((ge - e).abs());
            worst_s = worst_s.max((gs - s).abs());
            rms += e * e / 60.0;
            rms_s += s * s / 60.0;
        }
        let (rms, rms_s): (f64, f64) = (rms.sqrt(), rms_s.sqrt());
        // Hermite at 16+ points per shortest wavelength: 1e-4 of the elevation, 3e-3 of the slope.
        assert!(worst < 1e-4 * rms, "{rail:?}: {worst} vs rms {rms}");
        assert!(worst_s < 3e-3 * rms_s, "{rail:?}: slope {worst_s} vs rms {rms_s}");
    }
}

// ---------------------------------------------------------------------------------------
// Determinism and sides
// ---------------------------------------------------------------------------------------

fn bits(p: &dyn SurfaceProfile, rail: Rail) -> Vec<u64> {
    (0..500)
        .flat_map(|i| {
            let (e, s) = p.at(rail, -40.0 + 0.3137 * i as f64);
            [e.to_bits(), s.to_bits()]
        })
        .collect()
}

/// The same seed gives the same bits, also built on other threads at the same time; another
/// seed gives another (uncorrelated) profile.
#[test]
fn same_seed_same_bits_other_seed_other_profile() {
    let make = |seed| {
        random_only(
            irregularity(Spectrum::GermanLow, seed, 1.5, 300.0, Sides::Independent),
            (-50.0, 130.0),
        )
    };
    let reference = [bits(&make(5), Rail::Left), bits(&make(5), Rail::Right)];
    let threads: Vec<_> = (0..2)
        .map(|_| std::thread::spawn(move || [bits(&make(5), Rail::Left), bits(&make(5), Rail::Right)]))
        .collect();
    for t in threads {
        assert_eq!(t.join().unwrap(), reference);
    }
    let (a, b) = (make(5), make(6));
    let sa = sample(&a, Rail::Left, -50.0, 130.0, 0.1);
    let sb = sample(&b, Rail::Left, -50.0, 130.0, 0.1);
    assert_ne!(sa.elevation, sb.elevation);
    // Short waves (the slope) of two seeds are uncorrelated.
    assert!(correlation(&sa.slope, &sb.slope).abs() < 0.2);
}

/// Independent sides: over short wavelengths (2-5 m, far below `2 pi / Omega_s` = 14.3 m) the
/// rails are nearly uncorrelated, over long ones (60-100 m) nearly the same profile; each rail
/// has the target variance and the centre line is their mean. Identical sides: the same bits.
#[test]
fn sides_independent_uncorrelated_identical_equal() {
    let length = 12_000.0;
    for (lmin, lmax, lo, hi) in [(2.0, 5.0, -0.15, 0.15), (60.0, 100.0, 0.85, 1.0)] {
        let ind = random_only(
            irregularity(Spectrum::GermanLow, 3, lmin, lmax, Sides::Independent),
            (0.0, length),
        );
        let l = sample(&ind, Rail::Left, 0.0, length, 0.5);
        let r = sample(&ind, Rail::Right, 0.0, length, 0.5);
        let rho = correlation(&l.elevation, &r.elevation);
        println!("wavelengths {lmin}-{lmax} m: rail correlation {rho:.3}");
        assert!(
            rho > lo && rho < hi,
            "wavelengths {lmin}-{lmax} m: rail correlation {rho}"
        );
    }
    let (lmin, lmax) = (2.0, 100.0);
    let ind = random_only(
        irregularity(Spectrum::GermanLow, 3, lmin, lmax, Sides::Independent),
        (0.0, length),
    );
    let same = random_only(
        irregularity(Spectrum::GermanLow, 3, lmin, lmax, Sides::Identical),
        (0.0, length),
    );
    let l = sample(&ind, Rail::Left, 0.0, length, 0.5);
    let r = sample(&ind, Rail::Right, 0.0, length, 0.5);
    let c = sample(&ind, Rail::Centre, 0.0, length, 0.5);
    // The slopes weight the short, independent waves more than the elevations do.
    let (re, rs) = (
        correlation(&l.elevation, &r.elevation),
        correlation(&l.slope, &r.slope),
    );
    println!("2-100 m: rail correlation of elevations {re:.3}, of slopes {rs:.3}");
    assert!(rs < re - 0.2, "slopes {rs}, elevations {re}");
    let target = integral(
        |w| german(GERMAN_LOW, w),
        2.0 * PI / lmax,
        2.0 * PI / lmin,
        20_000,
    );
    for v in [&l.elevation, &r.elevation] {
        assert!((variance(v) / target - 1.0).abs() < 0.1);
    }
    for i in 0..l.x.len() {
        assert!((c.elevation[i] - 0.5 * (l.elevation[i] + r.elevation[i])).abs() < 1e-15);
    }
    assert_eq!(bits(&ind, Rail::Left), bits(&same, Rail::Left));
    assert_eq!(bits(&same, Rail::Left), bits(&same, Rail::Right));
    assert_eq!(bits(&same, Rail::Left), bits(&same, Rail::Centre));
}

/// The profile covers the approaches (no flat piece before the first support) and, with the
/// same period, a longer approach leaves the profile unchanged where both are defined.
#[test]
fn approaches_are_covered_and_stable() {
    let irr = irregularity(Spectrum::GermanLow, 11, 1.5, 300.0, Sides::Identical);
    let short = random_only(irr.clone(), (-20.0, 100.0));
    let long = random_only(irr, (-200.0, 150.0));
    let s = sample(&short, Rail::Left, -20.0, 0.0, 0.05);
    assert!(variance(&s.elevation) > 0.0 && s.slope.iter().all(|&v| v != 0.0));
    for i in 0..200 {
        let x = -19.5 + 0.6 * i as f64;
        let (a, b) = (short.at(Rail::Left, x), long.at(Rail::Left, x));
        assert!((a.0 - b.0).abs() < 1e-15 && (a.1 - b.1).abs() < 1e-13, "{x}");
    }
}

// ---------------------------------------------------------------------------------------
// The sum of the parts
// ---------------------------------------------------------------------------------------

/// Every part adds: the full profile equals random + measured + camber + settlement + step +
/// feature, each evaluated on its own, on both rails.
#[test]
fn parts_superpose() {
    let spans = [20.0, 30.0];
    let x: Vec<f64> = (0..201).map(|i| -10.0 + 0.35 * i as f64).collect();
    let left: Vec<f64> = x.iter().map(|&x| 1e-3 * (0.4 * x).sin()).collect();
    let right: Vec<f64> = x.iter().map(|&x| -5e-4 * (0.3 * x).cos()).collect();
    let measured = MeasuredProfile::left_right(x, left, right).unwrap();
    let irr = irregularity(Spectrum::GermanHigh, 1, 2.0, 80.0, Sides::Independent);
    let full = ProfileSpec {
        irregularity: Some(irr.clone()),
        measured: Some(measured.clone()),
        camber: 0.002,
        settlement: vec![SupportOffset {
            support: 1,
            value: 0.004,
        }],
        steps: vec![SupportOffset {
            support: 2,
            value: 0.001,
        }],
        features: vec![Feature::Dip {
            position: 5.0,
            length: 3.0,
            depth: 0.002,
        }],
    };
    let range = (-15.0, 65.0);
    let p = GuidewayProfile::build(&full, &spans, range).unwrap();
    assert!(!full.is_flat() && !p.is_flat());
    let random = RandomProfile::generate(&irr, range).unwrap();
    for rail in [Rail::Left, Rail::Right, Rail::Centre] {
        for i in 0..300 {
            let x = -14.0 + 0.261 * i as f64;
            // Geometry by hand: camber parabola, settlement hat at x = 20, step after x = 50,
            // cosine dip on [5, 8].
            let (span_start, l) = if !(0.0..50.0).contains(&x) {
                (f64::NAN, f64::NAN)
            } else if x < 20.0 {
                (0.0, 20.0)
            } else {
                (20.0, 30.0)
            };
            let xi = (x - span_start) / l;
            let camber = if xi.is_nan() { 0.0 } else { 0.008 * xi * (1.0 - xi) };
            let settle = if (0.0..=20.0).contains(&x) {
                -0.004 * x / 20.0
            } else if (20.0..=50.0).contains(&x) {
                -0.004 * (50.0 - x) / 30.0
            } else {
                0.0
            };
            let step = if x >= 50.0 { 0.001 } else { 0.0 };
            let dip = if (5.0..=8.0).contains(&x) {
                -0.001 * (1.0 - (2.0 * PI * (x - 5.0) / 3.0).cos())
            } else {
                0.0
            };
            let expected = random.at(rail, x).0 + measured.at(rail, x).0 + camber + settle + step + dip;
            let (e, _) = p.at(rail, x);
            assert!((e - expected).abs() < 1e-12, "{rail:?} at {x}: {e} vs {expected}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Input checks
// ---------------------------------------------------------------------------------------

fn problems(spec: &ProfileSpec, n_supports: usize) -> Vec<(String, String)> {
    let mut c = Checker::default();
    spec.validate(&mut c, n_supports);
    c.problems.into_iter().map(|p| (p.key, p.reason)).collect()
}

fn has(list: &[(String, String)], key: &str, words: &str) -> bool {
    list.iter().any(|(k, r)| k == key && r.contains(words))
}

#[test]
fn bad_irregularity_names_its_keys() {
    let base = Irregularity::new(Spectrum::GermanLow, 1);
    let spec = |irr: Irregularity| ProfileSpec {
        irregularity: Some(irr),
        ..ProfileSpec::default()
    };
    assert!(problems(&spec(base.clone()), 4).is_empty());
    let p = problems(
        &spec(Irregularity {
            wavelength_min: -1.0,
            ..base.clone()
        }),
        4,
    );
    assert!(
        has(&p, "guideway.irregularity.wavelength_min", "positive"),
        "{p:?}"
    );
    let p = problems(
        &spec(Irregularity {
            wavelength_min: 50.0,
            wavelength_max: 10.0,
            ..base.clone()
        }),
        4,
    );
    assert!(
        has(&p, "guideway.irregularity.wavelength_max", "inverted"),
        "{p:?}"
    );
    let p = problems(
        &spec(Irregularity {
            wavelength_max: f64::INFINITY,
            ..base.clone()
        }),
        4,
    );
    assert!(has(&p, "guideway.irregularity.wavelength_max", "finite"), "{p:?}");
    let p = problems(
        &spec(Irregularity {
            scale: -2.0,
            ..base.clone()
        }),
        4,
    );
    assert!(has(&p, "guideway.irregularity.scale", ">= 0"), "{p:?}");
    let p = problems(
        &spec(Irregularity {
            spectrum: Spectrum::PowerLaw(PowerLaw {
                reference_psd: 0.0,
                reference_wavenumber: -1.0,
                exponent: f64::NAN,
            }),
            ..base.clone()
        }),
        4,
    );
    for key in ["reference_psd", "reference_wavenumber", "exponent"] {
        assert!(
            has(&p, &format!("guideway.irregularity.{key}"), "finite"),
            "{key}: {p:?}"
        );
    }
    // A table that does not cover the band: 2 pi / 300 and 2 pi / 1.5 rad/m.
    let table = Spectrum::tabulated(&[0.1, 1.0], &[1e-5, 1e-7]).unwrap();
    let p = problems(
        &spec(Irregularity {
            spectrum: table,
            ..base.clone()
        }),
        4,
    );
    assert!(
        has(
            &p,
            "guideway.irregularity.wavelength_max",
            "guideway.irregularity.file"
        ),
        "{p:?}"
    );
    assert!(
        has(
            &p,
            "guideway.irregularity.wavelength_min",
            "above the last wavenumber"
        ),
        "{p:?}"
    );
    // build returns the first problem.
    let e = GuidewayProfile::build(&spec(Irregularity { scale: -1.0, ..base }), &[27.0], (0.0, 27.0))
        .unwrap_err();
    assert_eq!(e.key, "guideway.irregularity.scale");
}

#[test]
fn bad_geometry_names_its_keys() {
    let spec = ProfileSpec {
        camber: f64::NAN,
        settlement: vec![
            SupportOffset {
                support: 0,
                value: 0.001,
            },
            SupportOffset {
                support: 0,
                value: 0.001,
            },
            SupportOffset {
                support: 4,
                value: 0.001,
            },
        ],
        steps: vec![SupportOffset {
            support: 1,
            value: f64::INFINITY,
        }],
        features: vec![
            Feature::Dip {
                position: 1.0,
                length: 0.0,
                depth: 0.001,
            },
            Feature::Bump {
                position: f64::NAN,
                length: 1.0,
                height: -0.001,
            },
            Feature::Ramp {
                position: 0.0,
                length: 1.0,
                height: f64::NAN,
            },
        ],
        ..ProfileSpec::default()
    };
    // Three spans: supports 0 to 3.
    let p = problems(&spec, 4);
    assert!(has(&p, "guideway.camber", "finite"), "{p:?}");
    assert!(
        has(
            &p,
            "guideway.settlement[1].support",
            "already given by guideway.settlement[0]"
        ),
        "{p:?}"
    );
    assert!(
        has(&p, "guideway.settlement[2].support", "support 4 does not exist"),
        "{p:?}"
    );
    assert!(has(&p, "guideway.settlement[2].support", "0 to 3"), "{p:?}");
    assert!(has(&p, "guideway.steps[0].value", "finite"), "{p:?}");
    assert!(has(&p, "guideway.features[0].length", "positive"), "{p:?}");
    assert!(has(&p, "guideway.features[1].position", "finite"), "{p:?}");
    assert!(has(&p, "guideway.features[1].height", "positive"), "{p:?}");
    assert!(has(&p, "guideway.features[2].height", "finite"), "{p:?}");
    assert_eq!(p.len(), 8, "{p:?}");
    let e = GuidewayProfile::build(&spec, &[27.0; 3], (0.0, 81.0)).unwrap_err();
    assert_eq!(e.key, "guideway.camber");
}
