//! Tests of `maglev_core::ride`. References are to `docs/ride-quality.md`
//! (§ numbers) and to the sources they cite.

use std::f64::consts::{PI, SQRT_2};

use maglev_core::ride::{
    assess, filter, filter_with, sperling_from_psd, sperling_sine, sperling_weighting, weighted_rms_from_psd,
    welch, Axis, Detrend, LimitCurve, Psd, RideError, Weighting, WelchOptions, Window, ISO_F_HI_HZ,
    ISO_F_LO_HZ, SPERLING_BAND_HZ, STANDARD_GRAVITY,
};

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

/// xorshift64* generator (Vigna 2016) with Box–Muller normal deviates.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform on (0, 1).
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

fn white_noise(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Rng(seed);
    (0..n).map(|_| rng.normal()).collect()
}

fn sine(amplitude: f64, f: f64, fs: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| amplitude * (2.0 * PI * f * i as f64 / fs).sin())
        .collect()
}

fn variance(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn rel_err(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

// ---------------------------------------------------------------------------------------
// Welch PSD
// ---------------------------------------------------------------------------------------

/// Parseval for white noise (notes §7.2 and §7.7 "PSD of a unit-variance white noise
/// integrates to 1"): sum G df equals the sample variance within 1 % with default options.
#[test]
fn parseval_white_noise() {
    let x = white_noise(1 << 16, 0x9E37_79B9_7F4A_7C15);
    let psd = welch(&x, 1000.0, &WelchOptions::default()).expect("valid input");
    let var = variance(&x);
    assert!((var - 1.0).abs() < 0.02, "generator variance {var}");
    let err = rel_err(psd.total_power(), var);
    assert!(err < 0.01, "Parseval error {err}");
}

/// Parseval is exact (1e-12) for rectangular, non-overlapping segments tiling the record
/// without detrending: sum G df is then the mean square (notes §7.2, DC/Nyquist undoubled).
#[test]
fn parseval_exact_for_rectangular_tiling() {
    let x: Vec<f64> = white_noise(4096, 7).iter().map(|v| v + 0.3).collect();
    for len in [512, 511] {
        let opts = WelchOptions {
            window: Window::Rectangular,
            segment_length: Some(len),
            overlap: 0.0,
            detrend: Detrend::None,
        };
        let psd = welch(&x, 250.0, &opts).expect("valid input");
        let used = &x[..psd.segments * len];
        let mean_square = used.iter().map(|v| v * v).sum::<f64>() / used.len() as f64;
        assert!(rel_err(psd.total_power(), mean_square) < 1e-12, "len {len}");
    }
}

/// A sine of amplitude A integrates to A^2/2 within 1 % and peaks in the bin nearest its
/// frequency (notes §7.7).
#[test]
fn sine_power_and_peak() {
    let (a, f0, fs) = (2.0, 7.3, 500.0);
    let x = sine(a, f0, fs, 10_000);
    let psd = welch(&x, fs, &WelchOptions::default()).expect("valid input");
    assert!(rel_err(psd.total_power(), a * a / 2.0) < 0.01);
    let (k_max, _) = psd
        .density
        .iter()
        .enumerate()
        .fold((0, 0.0), |m, (k, &g)| if g > m.1 { (k, g) } else { m });
    let f_peak = psd.frequency_hz[k_max];
    assert!(
        (f_peak - f0).abs() <= psd.resolution_hz / 2.0,
        "peak at {f_peak} Hz, df {}",
        psd.resolution_hz
    );
}

/// The default segment rule on a 4 s crossing at 500 Hz: 1333 samples, 2 segments.
#[test]
fn default_segment_for_short_crossing() {
    let psd = welch(&white_noise(2000, 3), 500.0, &WelchOptions::default()).expect("valid input");
    assert_eq!(psd.segment_length, 1333);
    assert_eq!(psd.segments, 2);
    assert!((psd.resolution_hz - 500.0 / 1333.0).abs() < 1e-12);
}

/// The default rule keeps 8 s segments on long records (README "Welch options"): 60 s at
/// 1 kHz gives 8000-sample segments, 0.125 Hz bins and floor((60000 - 8000) / 4000) + 1 = 14
/// segments at 50 % overlap; 20 s at 500 Hz gives 4000 samples and 4 segments.
#[test]
fn default_segment_is_8_s_on_long_records() {
    let psd = welch(&white_noise(60_000, 5), 1000.0, &WelchOptions::default()).expect("valid input");
    assert_eq!(psd.segment_length, 8000);
    assert_eq!(psd.segments, 14);
    assert!((psd.resolution_hz - 0.125).abs() < 1e-15);
    let psd = welch(&white_noise(10_000, 6), 500.0, &WelchOptions::default()).expect("valid input");
    assert_eq!((psd.segment_length, psd.segments), (4000, 4));
}

/// Signal of `tools/welch_fixture.py` (its docstring defines it), regenerated in Rust.
fn fixture_signal() -> Vec<f64> {
    let fs = 500.0;
    let mut state: u32 = 12345;
    (0..3000)
        .map(|n| {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let u = f64::from(state) / 4_294_967_296.0;
            let t = n as f64 / fs;
            0.02 + 0.3 * (2.0 * PI * 1.7 * t).sin()
                + 0.1 * (2.0 * PI * 12.3 * t + 0.4).sin()
                + 0.05 * (u - 0.5)
        })
        .collect()
}

struct FixtureCase {
    name: String,
    window: Window,
    nperseg: usize,
    noverlap: usize,
    detrend: Detrend,
    frequency: Vec<f64>,
    density: Vec<f64>,
}

fn parse_fixture() -> (Vec<f64>, Vec<FixtureCase>) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/welch_scipy.csv");
    let text = std::fs::read_to_string(path)
        .expect("fixture missing: run `python3 tools/welch_fixture.py` (needs scipy)");
    let num = |s: &str| s.parse::<f64>().expect("number in fixture");
    let mut signal = Vec::new();
    let mut cases: Vec<FixtureCase> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.is_empty()) {
        let cols: Vec<&str> = line.split(',').collect();
        match cols[0] {
            "signal" => signal.push(num(cols[2])),
            "case" => cases.push(FixtureCase {
                name: cols[1].to_string(),
                window: match cols[2] {
                    "hann" => Window::Hann,
                    "hamming" => Window::Hamming,
                    "boxcar" => Window::Rectangular,
                    other => panic!("unknown window {other}"),
                },
                nperseg: cols[3].parse().expect("nperseg"),
                noverlap: cols[4].parse().expect("noverlap"),
                detrend: match cols[5] {
                    "constant" => Detrend::Mean,
                    _ => Detrend::None,
                },
                frequency: Vec::new(),
                density: Vec::new(),
            }),
            "psd" => {
                let case = cases.last_mut().expect("psd row after its case row");
                assert_eq!(case.name, cols[1]);
                case.frequency.push(num(cols[3]));
                case.density.push(num(cols[4]));
            }
            other => panic!("unknown fixture row {other}"),
        }
    }
    (signal, cases)
}

/// Agreement with scipy.signal.welch (scipy 1.17.1; fixture from `tools/welch_fixture.py`):
/// Hann/Hamming/boxcar, even and odd segments, with and without mean removal. Tolerance
/// 1e-9 relative per bin, plus an absolute floor of 1e-12 x the peak density that only
/// matters for bins whose density is near zero (observed agreement: 6e-14 relative).
#[test]
fn welch_matches_scipy() {
    let (stored, cases) = parse_fixture();
    let x = fixture_signal();
    assert_eq!(stored.len(), x.len());
    for (n, (a, b)) in x.iter().zip(&stored).enumerate() {
        assert!((a - b).abs() < 1e-14, "signal sample {n}: {a} vs {b}");
    }
    assert_eq!(cases.len(), 4);
    for case in &cases {
        let opts = WelchOptions {
            window: case.window,
            segment_length: Some(case.nperseg),
            overlap: case.noverlap as f64 / case.nperseg as f64,
            detrend: case.detrend,
        };
        let psd = welch(&x, 500.0, &opts).expect("valid input");
        assert_eq!(psd.density.len(), case.density.len(), "{}", case.name);
        let peak = case.density.iter().cloned().fold(0.0, f64::max);
        for k in 0..psd.density.len() {
            assert!((psd.frequency_hz[k] - case.frequency[k]).abs() < 1e-9);
            let (ours, theirs) = (psd.density[k], case.density[k]);
            let tol = 1e-9 * theirs.abs() + 1e-12 * peak;
            assert!(
                (ours - theirs).abs() <= tol,
                "{} bin {k}: {ours} vs scipy {theirs}",
                case.name
            );
        }
    }
    // The default rule picks the segment of the last case (6 s at 500 Hz -> 2000 samples).
    let default_case = &cases[3];
    let psd = welch(&x, 500.0, &WelchOptions::default()).expect("valid input");
    assert_eq!(psd.segment_length, default_case.nperseg);
    let max_rel = psd
        .density
        .iter()
        .zip(&default_case.density)
        .skip(1)
        .map(|(a, b)| rel_err(*a, *b))
        .fold(0.0, f64::max);
    assert!(max_rel < 1e-9, "{max_rel}");
}

// ---------------------------------------------------------------------------------------
// ISO 2631-1
// ---------------------------------------------------------------------------------------

/// ISO 2631-1:1997 Table 3 weighting factors x1000 at f = 10^(n/10), n = -10..=26
/// (0.1–400 Hz), as in Project Chrono's `test_iso2631_1_wk/wd` (notes §3.3).
const TABLE3_WK: [f64; 37] = [
    31.2, 48.6, 79.0, 121.0, 182.0, 263.0, 352.0, 418.0, 459.0, 477.0, 482.0, 484.0, 494.0, 531.0, 631.0,
    804.0, 967.0, 1039.0, 1054.0, 1036.0, 988.0, 902.0, 768.0, 636.0, 513.0, 405.0, 314.0, 246.0, 186.0,
    132.0, 88.7, 54.0, 28.5, 15.2, 7.9, 3.98, 1.95,
];
const TABLE3_WD: [f64; 37] = [
    62.4, 97.3, 158.0, 243.0, 365.0, 530.0, 713.0, 853.0, 944.0, 992.0, 1011.0, 1008.0, 968.0, 890.0, 776.0,
    642.0, 512.0, 409.0, 323.0, 253.0, 202.0, 161.0, 125.0, 100.0, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1, 14.1,
    8.63, 4.55, 2.43, 1.26, 0.64, 0.31,
];

fn assert_table_db(weighting: Weighting, first_n: i32, table_x1000: &[f64], tol_db: f64) {
    for (i, &expected) in table_x1000.iter().enumerate() {
        let f = 10f64.powf(f64::from(first_n + i as i32) / 10.0);
        let w = weighting.magnitude(f);
        let db = 20.0 * (w / (expected / 1000.0)).log10();
        assert!(
            db.abs() <= tol_db,
            "{weighting:?} at {f:.4} Hz: {w:.5} vs table {:.5} ({db:+.3} dB)",
            expected / 1000.0
        );
    }
}

/// Wk and Wd against ISO 2631-1 Table 3 within 0.3 dB at every tabulated frequency
/// (notes §3.3: the analytic forms match within 0.22 dB). Catches a wrong upward-step
/// normalisation, which would put Wk 6 dB high above ~5 Hz.
#[test]
fn iso_wk_wd_match_table3() {
    assert_table_db(Weighting::Wk, -10, &TABLE3_WK, 0.3);
    assert_table_db(Weighting::Wd, -10, &TABLE3_WD, 0.3);
    assert!((Weighting::Wk.magnitude(1.0) - 0.482).abs() < 0.005);
}

/// Wf against ISO 2631-1 Table 4 values at f = 10^(n/10), n = -17..=6, from Project Chrono
/// `test_iso2631_1_wf`, within 0.4 dB (notes §3.3 found 0.37 dB at worst).
#[test]
fn iso_wf_matches_table() {
    let table = [
        24.2, 37.7, 57.7, 97.1, 157.0, 267.0, 461.0, 695.0, 895.0, 1006.0, 992.0, 854.0, 619.0, 384.0, 224.0,
        116.0, 53.0, 23.5, 9.98, 3.77, 1.55, 0.64, 0.25, 0.097,
    ];
    assert_table_db(Weighting::Wf, -17, &table, 0.4);
}

/// Analog |W| of a sine's weighted RMS, A |W(f)| / sqrt 2.
fn analytic_weighted_rms(a: f64, f: f64, w: Weighting) -> f64 {
    a * w.magnitude(f) / SQRT_2
}

/// Time-domain and frequency-domain weighted RMS agree within 3 % for broadband white
/// noise at fs = 1000 Hz (notes §7.5 "the two must agree within a few percent"). The PSD
/// sum runs over all bins (0–500 Hz) so both see the same band; the first 10 s of filter
/// output (high-pass settling) and of input are dropped.
#[test]
fn weighted_rms_time_vs_frequency_broadband() {
    let fs = 1000.0;
    let x = white_noise(70_000, 0xDEAD_BEEF);
    let skip = 10_000;
    let psd = welch(&x[skip..], fs, &WelchOptions::default()).expect("valid input");
    for w in [Weighting::Wk, Weighting::Wd] {
        let freq = weighted_rms_from_psd(&psd, w, 0.0, fs / 2.0).expect("band has bins");
        for prewarp in [false, true] {
            let y = filter_with(&x, fs, w, prewarp).expect("valid input");
            let time = rms(&y[skip..]);
            let err = rel_err(time, freq);
            assert!(err < 0.03, "{w:?} prewarp {prewarp}: {time} vs {freq}");
        }
    }
}

/// Same cross-check on a band-limited multisine (0.8–60 Hz, 40 components) with the
/// standard 0.5–80 Hz band, within 3 %; both also within 3 % of the analytic sum.
#[test]
fn weighted_rms_time_vs_frequency_multisine() {
    let fs = 1000.0;
    let n = 60_000;
    let mut rng = Rng(42);
    let components: Vec<(f64, f64)> = (0..40)
        .map(|i| (0.8 * 75f64.powf(f64::from(i) / 39.0), 2.0 * PI * rng.uniform()))
        .collect();
    let x: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            components
                .iter()
                .map(|(f, phase)| 0.1 * (2.0 * PI * f * t + phase).sin())
                .sum()
        })
        .collect();
    let skip = 10_000;
    let psd = welch(&x[skip..], fs, &WelchOptions::default()).expect("valid input");
    let w = Weighting::Wk;
    let exact = components
        .iter()
        .map(|(f, _)| analytic_weighted_rms(0.1, *f, w).powi(2))
        .sum::<f64>()
        .sqrt();
    let freq = weighted_rms_from_psd(&psd, w, ISO_F_LO_HZ, ISO_F_HI_HZ).expect("bins");
    let time = rms(&filter(&x, fs, w).expect("valid input")[skip..]);
    assert!(rel_err(freq, exact) < 0.03, "{freq} vs {exact}");
    assert!(rel_err(time, exact) < 0.03, "{time} vs {exact}");
    assert!(rel_err(time, freq) < 0.03, "{time} vs {freq}");
}

/// Single sines from 1 to 63 Hz: PSD-based a_w within 1 % of A|W|/sqrt 2; the bilinear
/// filter within 3 % (plain) and 1 % (pre-warped) at fs = 1000 Hz (notes §3.4 table of
/// bilinear errors).
#[test]
fn weighted_rms_sines() {
    let fs = 1000.0;
    let n = 30_000;
    let skip = 10_000;
    for w in [Weighting::Wk, Weighting::Wd] {
        for f in [1.0, 4.0, 8.0, 16.0, 31.5, 63.0] {
            let x = sine(1.0, f, fs, n);
            let exact = analytic_weighted_rms(1.0, f, w);
            let psd = welch(&x, fs, &WelchOptions::default()).expect("valid input");
            let freq = weighted_rms_from_psd(&psd, w, ISO_F_LO_HZ, ISO_F_HI_HZ).expect("bins");
            assert!(rel_err(freq, exact) < 0.01, "{w:?} {f} Hz PSD: {freq} vs {exact}");
            let plain = rms(&filter(&x, fs, w).expect("valid")[skip..]);
            assert!(
                rel_err(plain, exact) < 0.03,
                "{w:?} {f} Hz plain: {plain} vs {exact}"
            );
            let warped = rms(&filter_with(&x, fs, w, true).expect("valid")[skip..]);
            assert!(
                rel_err(warped, exact) < 0.01,
                "{w:?} {f} Hz warped: {warped} vs {exact}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Sperling
// ---------------------------------------------------------------------------------------

/// Notes §4.1 / §7.7: a 1 m/s^2 vertical sine at 5 Hz gives Wz = 3.74 (F-form 3.744);
/// the PSD form (B-form, 3.741) of the sampled sine agrees within 1 %.
#[test]
fn sperling_5hz_sine() {
    let wz_sine = sperling_sine(1.0, 5.0, Axis::Vertical).expect("valid sine");
    assert!((wz_sine - 3.74).abs() <= 0.01, "{wz_sine}");
    let fs = 500.0;
    let psd = welch(&sine(1.0, 5.0, fs, 10_000), fs, &WelchOptions::default()).expect("valid input");
    let (lo, hi) = SPERLING_BAND_HZ;
    let wz_psd = sperling_from_psd(&psd, Axis::Vertical, lo, hi).expect("bins");
    assert!(rel_err(wz_psd, wz_sine) < 0.01, "{wz_psd} vs {wz_sine}");
    // Lateral uses B_y = 1.25 B_z (notes §4.1), so Wz scales by 1.25^0.3.
    let wz_lat = sperling_from_psd(&psd, Axis::Lateral, lo, hi).expect("bins");
    assert!(rel_err(wz_lat / wz_psd, 1.25f64.powf(0.3)) < 1e-12);
    assert!(
        rel_err(
            sperling_weighting(5.0, Axis::Lateral),
            1.25 * sperling_weighting(5.0, Axis::Vertical)
        ) < 1e-15
    );
}

/// Sperling amplitude form rejects frequencies below 0.5 Hz and negative amplitudes.
#[test]
fn sperling_sine_domain() {
    assert!(matches!(
        sperling_sine(1.0, 0.3, Axis::Vertical),
        Err(RideError::InvalidSine { .. })
    ));
    assert!(sperling_sine(-1.0, 5.0, Axis::Vertical).is_err());
    assert!(sperling_sine(f64::NAN, 5.0, Axis::Lateral).is_err());
    assert_eq!(sperling_sine(0.0, 5.0, Axis::Vertical), Ok(0.0));
}

// ---------------------------------------------------------------------------------------
// Limit curves
// ---------------------------------------------------------------------------------------

/// Hand-made test curve (NOT a UTACV curve): +2 slope from 1 to 10 Hz, flat to 100 Hz.
fn test_curve() -> LimitCurve {
    LimitCurve::new("test", vec![(1.0, 1e-4), (10.0, 1e-2), (100.0, 1e-2)]).expect("valid")
}

/// Notes §2.3: exact at the vertices, log-log straight between them. By hand on the
/// slope-2 segment: G(sqrt 10) = 1e-3 and G(3) = 1e-4 * 3^2 = 9e-4; flat segment 1e-2.
#[test]
fn limit_curve_interpolation() {
    let c = test_curve();
    assert_eq!(c.limit_at(1.0), Some(1e-4));
    assert_eq!(c.limit_at(10.0), Some(1e-2));
    assert_eq!(c.limit_at(100.0), Some(1e-2));
    let mid = c.limit_at(10f64.sqrt()).expect("inside");
    assert!(rel_err(mid, 1e-3) < 1e-12, "{mid}");
    assert!(rel_err(c.limit_at(3.0).expect("inside"), 9e-4) < 1e-12);
    assert!(rel_err(c.limit_at(31.6).expect("inside"), 1e-2) < 1e-12);
    assert_eq!(c.limit_at(0.99), None);
    assert_eq!(c.limit_at(100.01), None);
    assert_eq!(c.limit_at(f64::NAN), None);
}

/// Invalid vertices are rejected with the vertex index in the message.
#[test]
fn limit_curve_rejections() {
    let msg = |v: Vec<(f64, f64)>| LimitCurve::new("c", v).expect_err("invalid").to_string();
    let m = msg(vec![(1.0, 1.0), (3.0, 1.0), (2.0, 1.0)]);
    assert!(m.contains("vertex 2") && m.contains("increasing"), "{m}");
    let m = msg(vec![(1.0, 1.0), (1.0, 2.0)]);
    assert!(m.contains("vertex 1"), "{m}");
    let m = msg(vec![(1.0, 1.0), (0.0, 1.0)]);
    assert!(m.contains("vertex 1") && m.contains("> 0 Hz"), "{m}");
    let m = msg(vec![(1.0, -1e-3), (2.0, 1.0)]);
    assert!(m.contains("vertex 0") && m.contains("g^2/Hz"), "{m}");
    let m = msg(vec![(1.0, 1.0), (2.0, f64::NAN)]);
    assert!(m.contains("vertex 1"), "{m}");
    assert!(msg(vec![(1.0, 1.0)]).contains("at least 2"));
    assert!(matches!(
        LimitCurve::new("c", vec![]),
        Err(RideError::TooFewVertices { count: 0, .. })
    ));
}

/// compare() finds the worst ratio at the right bin, and reports "nothing compared" as
/// `bins_compared == 0`, `pass == false`, no worst value.
#[test]
fn limit_curve_compare() {
    let c = test_curve();
    let frequency_hz: Vec<f64> = (0..=200).map(|k| k as f64 * 0.5).collect();
    // Flat 5e-4 g^2/Hz everywhere; limit is lowest at 1 Hz (1e-4) -> ratio 5 there.
    let flat = Psd {
        density: vec![5e-4; frequency_hz.len()],
        frequency_hz: frequency_hz.clone(),
        resolution_hz: 0.5,
        segment_length: 400,
        segments: 1,
        overlap: 0.0,
        window: Window::Hann,
    };
    let r = c.compare(&flat);
    assert_eq!(r.bins_compared, 199); // 1.0, 1.5, ..., 100.0 Hz
    assert_eq!(r.worst_frequency_hz, Some(1.0));
    assert!(rel_err(r.worst_ratio.expect("compared"), 5.0) < 1e-12);
    assert!(!r.pass);
    // Spike at 40 Hz, well under the limit elsewhere.
    let mut spiky = flat.scaled(1e-3);
    spiky.density[80] = 2e-2;
    let r = c.compare(&spiky);
    assert_eq!(r.worst_frequency_hz, Some(40.0));
    assert!(rel_err(r.worst_ratio.expect("compared"), 2.0) < 1e-12);
    assert!(!r.pass);
    assert!(c.compare(&flat.scaled(0.1)).pass);
    // No bin inside the curve's range.
    let high = LimitCurve::new("high", vec![(1000.0, 1.0), (2000.0, 1.0)]).expect("valid");
    let r = high.compare(&flat);
    assert_eq!(r.bins_compared, 0);
    assert_eq!(r.worst_ratio, None);
    assert!(!r.pass);
}

// ---------------------------------------------------------------------------------------
// assess and bad input
// ---------------------------------------------------------------------------------------

/// End to end on a 4 s, 500 Hz vertical 5 Hz sine of 0.3 m/s^2 (below 0.05 g) and of
/// 0.6 m/s^2 (above): peak, RMS, PSD units, a_w ~ A Wk(5)/sqrt 2, Sperling ~ sine form.
#[test]
fn assess_sine_crossing() {
    let fs = 500.0;
    let curves = [
        LimitCurve::new("loose", vec![(0.5, 1.0), (50.0, 1.0)]).expect("valid"),
        LimitCurve::new("tight", vec![(0.5, 1e-9), (50.0, 1e-9)]).expect("valid"),
    ];
    let x = sine(0.3, 5.0, fs, 2000);
    let r = assess(&x, fs, Axis::Vertical, &WelchOptions::default(), &curves).expect("valid input");
    // 0.05 g with standard gravity 9.80665 m/s^2.
    assert!((r.peak_limit - 0.4903325).abs() < 1e-12);
    assert!((r.max_abs_accel - 0.3).abs() < 1e-3 && r.peak_ok);
    assert!((r.max_abs_accel_g - r.max_abs_accel / 9.80665).abs() < 1e-15);
    assert!(rel_err(r.rms_accel, 0.3 / SQRT_2) < 1e-3);
    assert_eq!(r.welch.segment_length, Some(1333));
    assert_eq!(r.iso_weighting, Weighting::Wk);
    let g2 = STANDARD_GRAVITY * STANDARD_GRAVITY;
    assert!(rel_err(r.psd_g2.density[20] * g2, r.psd.density[20]) < 1e-12);
    let exact = analytic_weighted_rms(0.3, 5.0, Weighting::Wk);
    assert!(
        rel_err(r.iso_weighted_rms, exact) < 0.03,
        "{}",
        r.iso_weighted_rms
    );
    assert_eq!(r.iso_comfort, "not uncomfortable");
    let wz = sperling_sine(0.3, 5.0, Axis::Vertical).expect("valid");
    assert!(rel_err(r.sperling, wz) < 0.02, "{} vs {wz}", r.sperling);
    assert_eq!(r.criteria.len(), 2);
    assert!(r.criteria[0].pass && !r.criteria[1].pass);

    let loud = sine(0.6, 5.0, fs, 2000);
    let r = assess(&loud, fs, Axis::Lateral, &WelchOptions::default(), &[]).expect("valid input");
    assert!(!r.peak_ok && r.peak_ratio > 1.2);
    assert_eq!(r.iso_weighting, Weighting::Wd);
}

/// Bad input gives errors, never panics: 1 sample, NaN (index named), zero/negative/NaN
/// sample rate, overlap 1.0, segment too short or too long.
#[test]
fn bad_input_is_an_error() {
    let good = sine(1.0, 5.0, 500.0, 1000);
    let o = WelchOptions::default();
    assert_eq!(
        welch(&[1.0], 500.0, &o),
        Err(RideError::TooFewSamples { got: 1, needed: 2 })
    );
    assert!(welch(&[], 500.0, &o).is_err());
    let mut bad = good.clone();
    bad[7] = f64::NAN;
    let e = welch(&bad, 500.0, &o).expect_err("NaN");
    assert!(matches!(e, RideError::NonFiniteSample { index: 7, .. }));
    assert!(e.to_string().contains("sample 7"), "{e}");
    bad[7] = f64::INFINITY;
    assert!(assess(&bad, 500.0, Axis::Vertical, &o, &[]).is_err());
    assert!(filter(&bad, 500.0, Weighting::Wk).is_err());
    for fs in [0.0, -500.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            welch(&good, fs, &o),
            Err(RideError::InvalidSampleRate(_))
        ));
        assert!(filter(&good, fs, Weighting::Wd).is_err());
    }
    for overlap in [1.0, -0.1, f64::NAN] {
        let opts = WelchOptions { overlap, ..o };
        assert!(matches!(
            welch(&good, 500.0, &opts),
            Err(RideError::InvalidOverlap(_))
        ));
    }
    let short = WelchOptions {
        segment_length: Some(1),
        ..o
    };
    assert!(matches!(
        welch(&good, 500.0, &short),
        Err(RideError::InvalidSegmentLength(1))
    ));
    let long = WelchOptions {
        segment_length: Some(1001),
        ..o
    };
    assert_eq!(
        welch(&good, 500.0, &long),
        Err(RideError::TooFewSamples {
            got: 1000,
            needed: 1001
        })
    );
    // Pre-warping the 100 Hz band limit is impossible at fs = 200 Hz.
    assert!(matches!(
        filter_with(&good, 200.0, Weighting::Wk, true),
        Err(RideError::PrewarpAboveNyquist { .. })
    ));
    // Bands: reversed, and no bin inside (fs = 0.5 Hz: bins at 0 and 0.25 Hz).
    let psd = welch(&good, 500.0, &o).expect("valid");
    assert!(weighted_rms_from_psd(&psd, Weighting::Wk, 80.0, 0.5).is_err());
    let slow = welch(&good[..4], 0.5, &o).expect("valid");
    assert!(matches!(
        assess(&good[..4], 0.5, Axis::Vertical, &o, &[]),
        Err(RideError::EmptyBand { .. })
    ));
    assert!(slow.band_power(0.5, 80.0).is_err());
}

// ---------------------------------------------------------------------------------------
// Huge and tiny values
// ---------------------------------------------------------------------------------------

/// A record scaled by k has every measure scaled as physics says: peak, mean, RMS and a_w
/// by k, Sperling by k^0.3 (Wz ~ power^0.15), the PSD by k^2. Checked against the unscaled
/// record for k = 1e-200 (squares underflow), 1e150, 1e200 (the PSD itself overflows) and
/// 1e308 (so do the squares): a_w and Wz stay finite and correct, never 0 or NaN, and the
/// verdicts are the failing ones. Tolerance 1e-12: k is not a power of two, so the scaled
/// samples are rounded.
#[test]
fn scaled_records_scale_their_measures() {
    let fs = 500.0;
    let x = sine(1.0, 5.0, fs, 10_000);
    let curve = LimitCurve::new("loose", vec![(0.5, 1.0), (50.0, 1.0)]).expect("valid");
    let o = WelchOptions::default();
    let base = assess(&x, fs, Axis::Vertical, &o, std::slice::from_ref(&curve)).expect("valid input");
    assert!(base.criteria[0].pass);
    let peak_bin = 40; // 5 Hz at 0.125 Hz bins
    assert!((base.psd.frequency_hz[peak_bin] - 5.0).abs() < 1e-12);
    for k in [1e-200, 1e150, 1e200, 1e308] {
        let big: Vec<f64> = x.iter().map(|v| v * k).collect();
        let r = assess(&big, fs, Axis::Vertical, &o, std::slice::from_ref(&curve)).expect("valid input");
        let close = |got: f64, want: f64, what: &str| {
            assert!(
                got.is_finite() && rel_err(got, want) < 1e-12,
                "k = {k:e}: {what} {got:e} vs {want:e}"
            );
        };
        close(r.max_abs_accel, base.max_abs_accel * k, "peak");
        close(r.rms_accel, base.rms_accel * k, "RMS");
        close(r.iso_weighted_rms, base.iso_weighted_rms * k, "a_w");
        close(r.sperling, base.sperling * k.powf(0.3), "Sperling");
        assert!(
            (r.mean_accel - base.mean_accel * k).abs() <= 1e-12 * r.rms_accel,
            "k = {k:e}: mean {:e}",
            r.mean_accel
        );
        let want_peak = base.psd.density[peak_bin] * k * k;
        if want_peak.is_normal() {
            close(r.psd.density[peak_bin], want_peak, "PSD peak");
        } else if want_peak.is_infinite() {
            assert_eq!(r.psd.density[peak_bin], f64::INFINITY, "k = {k:e}");
        } else {
            assert!(
                r.psd.density[peak_bin] < f64::MIN_POSITIVE,
                "k = {k:e}: PSD underflows"
            );
        }
        assert!(
            r.psd.density.iter().all(|g| !g.is_nan()),
            "k = {k:e}: NaN in the PSD"
        );
        if k > 1.0 {
            assert!(!r.peak_ok, "k = {k:e}");
            assert_eq!(r.iso_comfort, "extremely uncomfortable", "k = {k:e}");
            assert!(
                r.sperling_comfort.starts_with("extremely unpleasant"),
                "k = {k:e}"
            );
            assert!(!r.criteria[0].pass, "k = {k:e}: {:?}", r.criteria[0]);
        } else {
            assert_eq!(r.iso_comfort, "not uncomfortable");
        }
    }
}

/// The largest finite samples: every measure is finite or +inf, and none reads as
/// comfortable (the user's report: +-1e308 gave a_w = 0, "not uncomfortable").
#[test]
fn largest_samples_never_read_comfortable() {
    let mut rng = Rng(7);
    let x: Vec<f64> = (0..10_000)
        .map(|_| if rng.uniform() < 0.5 { f64::MAX } else { -f64::MAX })
        .collect();
    let r = assess(&x, 500.0, Axis::Vertical, &WelchOptions::default(), &[]).expect("valid input");
    // Wz ~ (2e4 a^2 / Hz)^0.15 ~ (1e620)^0.15 ~ 1e93.
    for (what, v, floor) in [
        ("peak", r.max_abs_accel, 1e308),
        ("RMS", r.rms_accel, 1e308),
        ("a_w", r.iso_weighted_rms, 1e300),
        ("Sperling", r.sperling, 1e90),
    ] {
        assert!(!v.is_nan() && v > floor, "{what} = {v:e}");
    }
    assert_eq!(r.iso_comfort, "extremely uncomfortable");
    assert!(r.sperling_comfort.starts_with("extremely unpleasant"));
}

/// A NaN in a PSD gives a NaN a_w and Wz ("undefined" wording), not 0 ("not uncomfortable").
#[test]
fn nan_psd_is_not_comfortable() {
    let mut psd = welch(&sine(1.0, 5.0, 500.0, 4000), 500.0, &WelchOptions::default()).expect("valid");
    psd.density[20] = f64::NAN;
    let a_w = weighted_rms_from_psd(&psd, Weighting::Wk, ISO_F_LO_HZ, ISO_F_HI_HZ).expect("bins");
    assert!(a_w.is_nan(), "{a_w}");
    assert!(maglev_core::ride::comfort_reaction(a_w).starts_with("undefined"));
    let (lo, hi) = SPERLING_BAND_HZ;
    let wz = sperling_from_psd(&psd, Axis::Vertical, lo, hi).expect("bins");
    assert!(wz.is_nan(), "{wz}");
}

/// The time-domain weighting is linear: a record 1e308 times larger gives an output 1e308
/// times larger (it overflowed to inf/NaN in the filter states before).
#[test]
fn filter_of_huge_record_is_scaled() {
    let fs = 500.0;
    let x = sine(1.0, 5.0, fs, 2000);
    let y = filter(&x, fs, Weighting::Wk).expect("valid");
    let big: Vec<f64> = x.iter().map(|v| v * 1e308).collect();
    let y_big = filter(&big, fs, Weighting::Wk).expect("valid");
    let y_max = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in y_big.iter().zip(&y) {
        assert!(
            a.is_finite() && (a / 1e308 - b).abs() <= 1e-12 * y_max,
            "{a} vs {b}"
        );
    }
}
