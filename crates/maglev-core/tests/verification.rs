//! Verification of the guideway engine against closed forms and literature tables.
//!
//! Sources (all closed forms and tables are collected, with their derivations, in
//! `docs/benchmarks.md`, cited below as "notes"):
//! - L. Fryba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed., Thomas Telford
//!   1999, Ch. 1 (constant force on a simply supported beam; notes B1).
//! - R.D. Blevins, *Formulas for Natural Frequency and Mode Shape*, 1979, multispan-beam
//!   table (notes B4; the eigenvalues there were recomputed from the dynamic-stiffness roots).
//! - J.M. Biggs, *Introduction to Structural Dynamics*, 1964, and Y.B. Yang, J.D. Yau,
//!   "Vehicle-bridge interaction element for dynamic analysis", J. Struct. Eng. 123(11) (1997):
//!   the moving sprung mass (the case parameters below are this file's own).
//! - The ODU paper ("Development and validation of a dynamic model of the maglev transportation system at Old Dominion University"), Tables 1 and 2 (`docs/odu-model.md`).
//!
//! Every reference value is computed here from a closed form or an independent integration;
//! no number produced by the program is pasted in. Deflections are positive downward.

// The lambda_n L table of the notes lists pi and 2 pi to 7 digits as literature values.
#![allow(clippy::approx_constant)]

mod common;

use std::f64::consts::PI;

use common::*;
use maglev_core::guideway::{Guideway, Section, Support};
use maglev_core::vehicle::{PointForce, SprungMass, Vehicle, G};

// ---------------------------------------------------------------------------------------
// 1. Natural frequencies
// ---------------------------------------------------------------------------------------

/// Simply supported span, first 5 frequencies against the Euler-Bernoulli closed form
/// `f_n = (n pi / L)^2 sqrt(EI / (rho A)) / (2 pi)` (notes B4, "1 span" column; any
/// structural dynamics text, e.g. Blevins 1979 Table 8-1), at the default mesh of 12 elements.
/// Tolerance 0.5 %.
#[test]
fn ss_span_frequencies_match_closed_form() {
    let s = odu_section();
    let g = Guideway::new(ss_span(s, ODU_L, 12, 1e5, 0.0)).unwrap();
    let f = g.frequencies_hz();
    assert!(f.len() >= 5, "only {} modes retained", f.len());
    for n in 1..=5 {
        let reference = ss_frequency(&s, ODU_L, n);
        let err = f[n - 1] / reference - 1.0;
        println!(
            "SS mode {n}: FE {:.6} Hz, closed form {reference:.6} Hz, rel. error {err:+.3e}",
            f[n - 1]
        );
        assert!(
            err.abs() < 5e-3,
            "mode {n}: {} Hz vs {reference} Hz ({err:+.3e})",
            f[n - 1]
        );
        // The library's own closed-form helper must agree with the formula written here.
        let helper = s.simply_supported_frequency(ODU_L, n);
        assert!(
            (helper / reference - 1.0).abs() < 1e-12,
            "helper {helper} vs {reference}"
        );
    }
}

/// Continuous 2- and 3-span beams: frequencies within 0.01 % of the `lambda_n L` table
/// (notes B4): at 20 elements per span the first 6 roots of 2 spans and all 9 of 3 spans, at 40
/// elements per span all 9 of both. (Roots 7-9 of 2 spans are the SS span's modes 4-5 and the
/// clamped-pinned root 13.35, which 20 Hermite elements resolve only to 1e-4..2.5e-4; that is the
/// O(h^4) discretisation error measured in `convergence.rs`, not a defect.) The table is given to
/// 7 significant digits (relative rounding <= 3.2e-7 on f), far below the tolerance.
#[test]
fn continuous_beam_frequencies_match_lambda_table() {
    let s = odu_section();
    let scale = (ei(&s) / mu(&s)).sqrt() / (2.0 * PI * ODU_L * ODU_L);
    for (n_spans, table, elements, roots) in [
        (2, &LAMBDA_L_2_SPANS, 20, 6),
        (3, &LAMBDA_L_3_SPANS, 20, 9),
        (2, &LAMBDA_L_2_SPANS, 40, 9),
        (3, &LAMBDA_L_3_SPANS, 40, 9),
    ] {
        let spec = guideway(vec![ODU_L; n_spans], Support::Continuous, s, elements, 1e5, 0.0);
        let f = Guideway::new(spec).unwrap().frequencies_hz();
        for (i, &lam) in table.iter().enumerate().take(roots) {
            let reference = lam * lam * scale;
            let err = f[i] / reference - 1.0;
            println!(
                "{n_spans} spans, {elements} el/span, mode {}: FE {:.6} Hz, table {reference:.6} Hz (lambda L = {lam}), rel. error {err:+.2e}",
                i + 1,
                f[i]
            );
            assert!(
                err.abs() < 1e-4,
                "{n_spans} spans mode {}: {} vs {reference} ({err:+.2e})",
                i + 1,
                f[i]
            );
        }
    }
}

/// Exact mid-span amplitude ratio (end span / centre span) of a symmetric mode of an
/// equal 3-span continuous beam with eigenvalue `b = lambda L`.
///
/// Derivation (this file's, from the Euler-Bernoulli span solution
/// `w = A sin + B cos + C sinh + D cosh` of `beta x`): the end span `0 <= x <= L`, pinned with
/// zero moment at `x = 0`, is `w1 = sin(beta x) + C sinh(beta x)`, `w1(L) = 0` gives
/// `C = -sin b / sinh b`. The centre span, symmetric about its middle `s = 0`, is
/// `w2 = E cos(beta s) + F cosh(beta s)` with `w2(+-L/2) = 0`: `F = -E cos(b/2) / cosh(b/2)`.
/// Moment continuity over the support: `w1''(L) = w2''(-L/2)`, i.e.
/// `-2 sin b = -2 E cos(b/2)`. Slope continuity is the frequency equation and is returned as
/// its residual (normalised), so that the table value of `b` is checked too.
fn three_span_symmetric_mode_ratio(b: f64) -> (f64, f64) {
    let c = -b.sin() / b.sinh();
    let e = b.sin() / (0.5 * b).cos();
    let f = -e * (0.5 * b).cos() / (0.5 * b).cosh();
    // Slopes (divided by beta) at x = L (end span) and s = -L/2 (centre span).
    let slope1 = b.cos() + c * b.cosh();
    let slope2 = e * (0.5 * b).sin() - f * (0.5 * b).sinh();
    let residual = (slope1 - slope2) / (slope1.abs() + slope2.abs());
    let w1_mid = (0.5 * b).sin() + c * (0.5 * b).sinh();
    let w2_mid = e + f;
    (w1_mid / w2_mid, residual)
}

/// Mode shapes of 3 equal continuous spans at the three mid-spans (notes B4, "Shape
/// descriptions for 3 spans"): exact symmetry patterns for modes 1, 2, 4, 6, and for the
/// symmetric modes 3 and 5 the end/centre amplitude ratio against the closed form of
/// [`three_span_symmetric_mode_ratio`] (it evaluates to 1/2 to 9 digits for both, confirming
/// the notes' "(-0.5, -1, -0.5)" and "(0.5, 1, 0.5)"; signs of mode shapes are arbitrary).
#[test]
fn three_span_mode_shapes_have_the_midspan_pattern() {
    let s = odu_section();
    let g = Guideway::new(guideway(vec![ODU_L; 3], Support::Continuous, s, 20, 1e5, 0.0)).unwrap();
    assert_eq!(g.structures.len(), 1);
    let st = &g.structures[0];
    let nm = st.n_modes();
    let mid = |k: usize| {
        let loc = g.locate((k as f64 + 0.5) * ODU_L).unwrap();
        let mut v = vec![0.0; nm];
        g.mode_values(&loc, &mut v, None);
        v
    };
    let (m1, m2, m3) = (mid(0), mid(1), mid(2));
    let (_, shapes, _) = g.sampled_mode_shapes(4);
    let amp = |m: usize| max_abs(&shapes[m]);
    // Pattern: (expected ratio span1/span2 or None when span 2 is a node, sign relation).
    for m in 0..6 {
        let (a, b, c) = (m1[m] / amp(m), m2[m] / amp(m), m3[m] / amp(m));
        println!(
            "3-span mode {}: mid-span amplitudes ({a:+.5}, {b:+.5}, {c:+.5}) of max",
            m + 1
        );
    }
    let tol = 1e-7;
    // Mode 1 (lambda L = pi): every span an SS half sine, alternating sign.
    let n1 = amp(0);
    assert!(
        (m1[0] + m2[0]).abs() < tol * n1 && (m3[0] + m2[0]).abs() < tol * n1,
        "mode 1"
    );
    assert!(
        m2[0].abs() > 0.5 * n1,
        "mode 1: centre amplitude {} of max {n1}",
        m2[0]
    );
    // Modes 2 and 6: antisymmetric, centre mid-span a node, end spans opposite.
    for m in [1, 5] {
        let n = amp(m);
        assert!(
            m2[m].abs() < tol * n,
            "mode {}: centre mid-span {} not a node",
            m + 1,
            m2[m]
        );
        assert!(
            (m1[m] + m3[m]).abs() < tol * n,
            "mode {}: end spans not opposite",
            m + 1
        );
        assert!(m1[m].abs() > 0.3 * n, "mode {}: end amplitude too small", m + 1);
    }
    // Mode 4 (lambda L = 2 pi): a full sine in every span, all mid-spans nodes.
    let n4 = amp(3);
    for (k, v) in [m1[3], m2[3], m3[3]].iter().enumerate() {
        assert!(v.abs() < tol * n4, "mode 4: mid-span {} = {v} (max {n4})", k + 1);
    }
    // Modes 3 and 5: symmetric, end/centre ratio from the closed form.
    for (m, lam) in [(2, LAMBDA_L_3_SPANS[2]), (4, LAMBDA_L_3_SPANS[4])] {
        let (ratio, residual) = three_span_symmetric_mode_ratio(lam);
        let fe = m1[m] / m2[m];
        println!(
            "3-span mode {}: end/centre mid-span ratio FE {fe:.9}, closed form {ratio:.9} (slope residual {residual:.1e})",
            m + 1
        );
        assert!(
            residual.abs() < 1e-5,
            "table lambda L = {lam} does not satisfy the frequency equation"
        );
        assert!(
            (m1[m] - m3[m]).abs() < tol * amp(m),
            "mode {}: not symmetric",
            m + 1
        );
        assert!(
            (fe - ratio).abs() < 1e-4,
            "mode {}: ratio {fe} vs closed form {ratio}",
            m + 1
        );
    }
}

// ---------------------------------------------------------------------------------------
// 2. Static deflections
// ---------------------------------------------------------------------------------------

/// Static deflection under a midspan point load (notes B4, "Static checks for continuous
/// beams", exact rational values in units of P L^3 / EI): 1 span 1/48; 2 spans, load on span 1,
/// 23/1536; 3 spans, load on an end span, 7/480; load on the centre span, 11/960. Hermite
/// elements are nodally exact for point loads, so with an even number of elements (mid-span is
/// a node) the full-FE static solution must match to round-off; tolerance 1e-6 relative.
#[test]
fn static_deflections_match_exact_fractions() {
    let s = odu_section();
    let p = 1.0e5;
    let unit = p * ODU_L.powi(3) / ei(&s);
    let cases: [(usize, Support, usize, f64, &str); 4] = [
        (1, Support::SimplySupported, 0, 1.0 / 48.0, "1 span, 1/48"),
        (
            2,
            Support::Continuous,
            0,
            23.0 / 1536.0,
            "2 spans, span 1, 23/1536",
        ),
        (3, Support::Continuous, 0, 7.0 / 480.0, "3 spans, end span, 7/480"),
        (
            3,
            Support::Continuous,
            1,
            11.0 / 960.0,
            "3 spans, centre span, 11/960",
        ),
    ];
    for ne in [2, 12, 20] {
        for &(n, support, span, frac, label) in &cases {
            let g = Guideway::new(guideway(vec![ODU_L; n], support, s, ne, 1e5, 0.0)).unwrap();
            let x = (span as f64 + 0.5) * ODU_L;
            let sol = g.static_solution(&[(x, p)]);
            let w = g.static_deflection_at(&sol, x);
            let reference = frac * unit;
            let err = w / reference - 1.0;
            println!("{label}, {ne} el/span: FE {w:.9e} m, exact {reference:.9e} m, rel. error {err:+.2e}");
            assert!(err.abs() < 1e-6, "{label} ({ne} el/span): {w} vs {reference}");
        }
    }
    // 3 simply supported spans, load at mid-span of span 3: 1/48 there, and the other
    // (independent) spans do not deflect at all.
    let g = Guideway::new(guideway(
        vec![ODU_L; 3],
        Support::SimplySupported,
        s,
        12,
        1e5,
        0.0,
    ))
    .unwrap();
    let sol = g.static_solution(&[(2.5 * ODU_L, p)]);
    let w = g.static_deflection_at(&sol, 2.5 * ODU_L);
    assert!((w / (unit / 48.0) - 1.0).abs() < 1e-6, "SS span 3: {w}");
    assert_eq!(g.static_deflection_at(&sol, 0.5 * ODU_L), 0.0);
    assert_eq!(g.static_deflection_at(&sol, 1.5 * ODU_L), 0.0);
}

// ---------------------------------------------------------------------------------------
// 3. ODU paper: Table 1 does not reproduce Table 2
// ---------------------------------------------------------------------------------------

/// Pins the known inconsistency of the ODU paper (`docs/odu-model.md`, "Where the paper is
/// inconsistent"): Table 1's E, I, rho, A on a 27 m simply supported Euler-Bernoulli span give
/// 3.41 / 13.62 / 30.65 Hz, not Table 2's Euler-Bernoulli 2.82 / 11.71 / 25.43 Hz. The model
/// must reproduce the closed form (0.5 %) and differ from Table 2 by more than 15 %; if this
/// test fails on the second assertion, someone has tuned Table 1 to hit Table 2.
#[test]
fn odu_table1_properties_do_not_reproduce_table2() {
    let s = odu_section();
    let f = Guideway::new(ss_span(s, ODU_L, 12, 1e5, 0.0))
        .unwrap()
        .frequencies_hz();
    let notes = [3.41, 13.62, 30.65];
    let table2 = [2.82, 11.71, 25.43];
    for n in 1..=3 {
        let closed = ss_frequency(&s, ODU_L, n);
        let fe = f[n - 1];
        let vs_table2 = fe / table2[n - 1] - 1.0;
        println!(
            "ODU mode {n}: FE {fe:.4} Hz, closed form {closed:.4} Hz, notes {} Hz, Table 2 (E-B) {} Hz, FE/Table2 - 1 = {vs_table2:+.3}",
            notes[n - 1],
            table2[n - 1]
        );
        assert!(
            (fe / closed - 1.0).abs() < 5e-3,
            "mode {n}: {fe} vs closed form {closed}"
        );
        assert!(
            (closed - notes[n - 1]).abs() < 0.005 + 1e-9,
            "closed form {closed} vs notes {}",
            notes[n - 1]
        );
        assert!(
            vs_table2.abs() > 0.15,
            "mode {n}: {fe} Hz is within 15 % of Table 2's {}",
            table2[n - 1]
        );
    }
}

// ---------------------------------------------------------------------------------------
// 4-5. Constant force crossing a simply supported span (Fryba)
// ---------------------------------------------------------------------------------------

/// Response from rest of `q'' + 2 zeta w q' + w^2 q = f sin(om t)`: `(q, q')` at `t`.
/// Particular solution plus the homogeneous part fixed by `q(0) = q'(0) = 0`; the undamped
/// resonance `om = w` is the limit `f / (2 w^2) (sin wt - wt cos wt)` (notes B1).
fn sdof_sine_from_rest(w: f64, zeta: f64, f: f64, om: f64, t: f64) -> (f64, f64) {
    if zeta == 0.0 && (om - w).abs() <= 1e-9 * w {
        let (s, c) = (w * t).sin_cos();
        return (f / (2.0 * w * w) * (s - w * t * c), 0.5 * f * t * s);
    }
    let d = (w * w - om * om).powi(2) + (2.0 * zeta * w * om).powi(2);
    let xs = f * (w * w - om * om) / d;
    let yc = -f * 2.0 * zeta * w * om / d;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let a = -yc;
    let b = (zeta * w * a - xs * om) / wd;
    let e = (-zeta * w * t).exp();
    let (so, co) = (om * t).sin_cos();
    let (sd, cd) = (wd * t).sin_cos();
    let h = a * cd + b * sd;
    let q = xs * so + yc * co + e * h;
    let qd = xs * om * co - yc * om * so + e * (-zeta * w * h + wd * (-a * sd + b * cd));
    (q, qd)
}

/// Free vibration of `q'' + 2 zeta w q' + w^2 q = 0` from `(q0, v0)` after time `tau`.
fn sdof_free(w: f64, zeta: f64, q0: f64, v0: f64, tau: f64) -> (f64, f64) {
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let e = (-zeta * w * tau).exp();
    let b = (v0 + zeta * w * q0) / wd;
    let (s, c) = (wd * tau).sin_cos();
    let h = q0 * c + b * s;
    (e * h, e * (-zeta * w * h + wd * (-q0 * s + b * c)))
}

/// Fryba's modal series for a constant force `P` crossing a simply supported span at speed
/// `v` (Fryba 1999, Ch. 1, §1.3.2-1.3.3; notes B1 "Modal equation"):
/// `w = sum_j q_j(t) sin(j pi x / L)`,
/// `q_j'' + 2 zeta_j w_j q_j' + w_j^2 q_j = (2 P / (mu L)) sin(j pi v t / L)` for
/// `0 <= t <= T = L / v`, free vibration after (notes B1, "Free vibration after exit").
struct FrybaSeries {
    l: f64,
    ei: f64,
    mu: f64,
    p: f64,
    v: f64,
    /// Damping ratio of mode j (index j - 1).
    zeta: Vec<f64>,
}

impl FrybaSeries {
    fn new(s: &Section, l: f64, p: f64, v: f64, modes: usize, zeta: impl Fn(usize) -> f64) -> Self {
        Self {
            l,
            ei: ei(s),
            mu: mu(s),
            p,
            v,
            zeta: (1..=modes).map(zeta).collect(),
        }
    }
    fn crossing_time(&self) -> f64 {
        self.l / self.v
    }
    fn omega(&self, j: usize) -> f64 {
        (j as f64 * PI / self.l).powi(2) * (self.ei / self.mu).sqrt()
    }
    /// Modal coordinate and rate of mode j at t.
    fn modal(&self, j: usize, t: f64) -> (f64, f64) {
        let (w, z) = (self.omega(j), self.zeta[j - 1]);
        let f = 2.0 * self.p / (self.mu * self.l);
        let om = j as f64 * PI * self.v / self.l;
        let tc = self.crossing_time();
        if t <= tc {
            sdof_sine_from_rest(w, z, f, om, t)
        } else {
            let (q0, v0) = sdof_sine_from_rest(w, z, f, om, tc);
            sdof_free(w, z, q0, v0, t - tc)
        }
    }
    fn deflection(&self, x: f64, t: f64) -> f64 {
        (1..=self.zeta.len())
            .map(|j| self.modal(j, t).0 * (j as f64 * PI * x / self.l).sin())
            .sum()
    }
    /// Largest mid-span deflection for `t` in `[t0, t1]` on a grid of `n` intervals.
    fn max_midspan(&self, t0: f64, t1: f64, n: usize) -> f64 {
        (0..=n)
            .map(|i| self.deflection(0.5 * self.l, t0 + (t1 - t0) * i as f64 / n as f64))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Speed giving speed parameter `alpha = v / (2 f_1 L)` (notes B1, "Conventions").
fn speed_for_alpha(s: &Section, l: f64, alpha: f64) -> f64 {
    alpha * 2.0 * ss_frequency(s, l, 1) * l
}

/// Self-check of the reference used below: the series implemented here reproduces the notes'
/// B1 tables (101 modes, as there): undamped max during crossing at alpha = 0.1, 0.25, 0.5,
/// 0.617, 1.0 (1.0965, 1.2576, 1.7054, 1.7317, 1.5481 x w_st); the damped value with Fryba's
/// mass-proportional damping (zeta_j = beta / j^2), beta = 0.02, alpha = 0.5 (1.6592); the
/// time-history check points at alpha = 0.5; and the closed-form first-mode residual amplitude
/// `A_1 / v0 = 2 alpha |cos(pi / (2 alpha))| / |1 - alpha^2|`.
#[test]
fn fryba_series_reproduces_literature_tables() {
    let s = odu_section();
    let p = 1.0e5;
    let w_st = p * ODU_L.powi(3) / (48.0 * ei(&s));
    let v0 = 2.0 * p * ODU_L.powi(3) / (PI.powi(4) * ei(&s));
    for (alpha, table) in [
        (0.1, 1.0965),
        (0.25, 1.2576),
        (0.5, 1.7054),
        (0.617, 1.7317),
        (1.0, 1.5481),
    ] {
        let ser = FrybaSeries::new(&s, ODU_L, p, speed_for_alpha(&s, ODU_L, alpha), 101, |_| 0.0);
        let daf = ser.max_midspan(0.0, ser.crossing_time(), 20_000) / w_st;
        println!("series alpha = {alpha}: DAF {daf:.5} (Fryba table {table})");
        assert!((daf - table).abs() < 1e-4, "alpha {alpha}: {daf} vs {table}");
        // First-mode residual amplitude after exit.
        let (q, qd) = ser.modal(1, ser.crossing_time());
        let amp = (q * q + (qd / ser.omega(1)).powi(2)).sqrt() / v0;
        let closed = if alpha == 1.0 {
            PI / 2.0 // limit of 2 alpha cos(pi/(2 alpha)) / (1 - alpha^2) at alpha = 1
        } else {
            2.0 * alpha * (PI / (2.0 * alpha)).cos().abs() / (1.0 - alpha * alpha).abs()
        };
        assert!(
            (amp / closed - 1.0).abs() < 1e-9,
            "alpha {alpha}: residual {amp} vs {closed}"
        );
    }
    // Damped, Fryba's mass-proportional form, and constant modal damping (<= 0.04 % apart).
    let v = speed_for_alpha(&s, ODU_L, 0.5);
    let fryba = FrybaSeries::new(&s, ODU_L, p, v, 101, |j| 0.02 / (j * j) as f64);
    let constant = FrybaSeries::new(&s, ODU_L, p, v, 101, |_| 0.02);
    let t = fryba.crossing_time();
    let d_fryba = fryba.max_midspan(0.0, t, 20_000) / w_st;
    let d_const = constant.max_midspan(0.0, t, 20_000) / w_st;
    println!("series alpha = 0.5, beta = 0.02: Fryba damping {d_fryba:.5}, constant zeta {d_const:.5} (table 1.6592)");
    assert!((d_fryba - 1.6592).abs() < 1e-4);
    assert!((d_const / d_fryba - 1.0).abs() < 4e-4 + 5e-5);
    // Time-history check points, alpha = 0.5 undamped, load at x = kL/10.
    let ser = FrybaSeries::new(&s, ODU_L, p, v, 101, |_| 0.0);
    let table = [
        0.0, 0.00981, 0.13388, 0.43077, 0.86920, 1.32888, 1.64407, 1.68453, 1.38765, 0.78468, 0.0,
    ];
    for (k, &r) in table.iter().enumerate() {
        let w = ser.deflection(0.5 * ODU_L, k as f64 / 10.0 * t) / w_st;
        assert!((w - r).abs() < 1e-5, "k = {k}: {w} vs {r}");
    }
}

/// Result of comparing a library moving-force run against the series.
struct CrossingComparison {
    daf_lib: f64,
    daf_ref: f64,
    rms_crossing: f64,
    max_err_crossing: f64,
    rms_free: f64,
    max_err_free: f64,
}

/// Run a constant force P across one ODU span at speed parameter `alpha` and compare the
/// mid-span history with the series (100 modes, damping `zeta_series(j)`), during the
/// crossing and for two first-mode periods after exit. Errors are in units of w_st.
fn compare_crossing(alpha: f64, zeta_lib: f64, zeta_series: impl Fn(usize) -> f64) -> CrossingComparison {
    let s = odu_section();
    let p = 1.0e5;
    let w_st = p * ODU_L.powi(3) / (48.0 * ei(&s));
    let v = speed_for_alpha(&s, ODU_L, alpha);
    let t_cross = ODU_L / v;
    let t1 = 1.0 / ss_frequency(&s, ODU_L, 1);
    // Notes B1: dt <= T1/100 and <= (L/v)/200; we take 4x finer.
    let dt = (t1 / 400.0).min(t_cross / 800.0);
    // Cutoff between f_9 and f_10: 9 modes (5 symmetric ones act at mid-span).
    let fmax = 0.5 * (ss_frequency(&s, ODU_L, 9) + ss_frequency(&s, ODU_L, 10));
    let spec = ss_span(s, ODU_L, 12, fmax, zeta_lib);
    assert_eq!(Guideway::new(spec.clone()).unwrap().frequencies_hz().len(), 9);
    let out = run(
        spec,
        Vehicle::MovingForce(vec![PointForce {
            offset: 0.0,
            force: p,
        }]),
        constant_speed(0.0, v),
        t_cross + 2.0 * t1,
        dt,
        1,
    );
    let time = column(&out, "time");
    let w = column(&out, "deflection_mid_1");
    let ser = FrybaSeries::new(&s, ODU_L, p, v, 100, zeta_series);
    let w_ref: Vec<f64> = time.iter().map(|&t| ser.deflection(0.5 * ODU_L, t)).collect();
    let n_cross = time.iter().filter(|&&t| t <= t_cross * (1.0 + 1e-9)).count();
    let (lib_c, ref_c) = (&w[..n_cross], &w_ref[..n_cross]);
    let (lib_f, ref_f) = (&w[n_cross..], &w_ref[n_cross..]);
    assert!(lib_f.len() > 100);
    CrossingComparison {
        daf_lib: max_of(lib_c) / w_st,
        daf_ref: ser.max_midspan(0.0, t_cross, 20_000) / w_st,
        rms_crossing: rms_diff(lib_c, ref_c) / w_st,
        max_err_crossing: max_abs_diff(lib_c, ref_c) / w_st,
        rms_free: rms_diff(lib_f, ref_f) / w_st,
        max_err_free: max_abs_diff(lib_f, ref_f) / w_st,
    }
}

/// Constant force crossing a simply supported ODU span, undamped, against Fryba's modal
/// series (Fryba 1999 Ch. 1 §1.3.2, notes B1 "Undamped" and "Free vibration after exit"), 100
/// modes, evaluated here. alpha = 0.1, 0.25, 0.5, 0.617, 1.0. Pass criteria of notes B1:
/// max mid-span deflection during the crossing within 0.5 % of w_st, RMS error of the mid-span
/// history within 1 % of w_st during the crossing and during two first-mode periods of free
/// vibration after exit. The force enters at t = 0 with the span at rest (start = 0).
#[test]
fn moving_force_matches_fryba_series_undamped() {
    for alpha in [0.1, 0.25, 0.5, 0.617, 1.0] {
        let c = compare_crossing(alpha, 0.0, |_| 0.0);
        println!(
            "alpha = {alpha}: DAF library {:.5}, series {:.5} (diff {:+.2e} w_st); crossing RMS err {:.2e}, max err {:.2e}; free vib. RMS err {:.2e}, max err {:.2e} (units of w_st)",
            c.daf_lib,
            c.daf_ref,
            c.daf_lib - c.daf_ref,
            c.rms_crossing,
            c.max_err_crossing,
            c.rms_free,
            c.max_err_free
        );
        assert!(
            (c.daf_lib - c.daf_ref).abs() < 5e-3,
            "alpha {alpha}: DAF {} vs {}",
            c.daf_lib,
            c.daf_ref
        );
        assert!(
            c.rms_crossing < 1e-2,
            "alpha {alpha}: crossing RMS error {}",
            c.rms_crossing
        );
        assert!(
            c.rms_free < 1e-2,
            "alpha {alpha}: free-vibration RMS error {}",
            c.rms_free
        );
    }
}

/// Damped crossing, alpha = 0.5, beta = 0.02 (notes B1 "Damped peak during crossing" table:
/// 1.6592 w_st, Fryba 1999 §1.3.3). The library uses constant modal damping 0.02 in every mode;
/// the notes show the difference to Fryba's mass-proportional damping is <= 0.04 %. Checks the
/// DAF against the table within 0.5 %, and the history against the series with the same
/// constant modal damping (RMS within 1 % of w_st).
#[test]
fn moving_force_damped_matches_fryba_table() {
    let c = compare_crossing(0.5, 0.02, |_| 0.02);
    let table = 1.6592;
    println!(
        "alpha = 0.5, zeta = 0.02: DAF library {:.5}, series (const. zeta) {:.5}, Fryba table {table}; crossing RMS err {:.2e}, free vib. RMS err {:.2e} (w_st)",
        c.daf_lib, c.daf_ref, c.rms_crossing, c.rms_free
    );
    assert!(
        (c.daf_lib / table - 1.0).abs() < 5e-3,
        "DAF {} vs table {table}",
        c.daf_lib
    );
    assert!((c.daf_lib - c.daf_ref).abs() < 5e-3);
    assert!(c.rms_crossing < 1e-2 && c.rms_free < 1e-2);
}

/// A very slow crossing is quasi-static (notes B1: DAF -> 1 as alpha -> 0; the dynamic part
/// is of order alpha w_st). alpha = 0.002: the max mid-span deflection is within 0.5 % of
/// `P L^3 / (48 EI)`; the summary's static deflection equals that closed form, and its dynamic
/// amplification equals max / w_st of the recorded history.
#[test]
fn very_slow_crossing_tends_to_static() {
    let s = odu_section();
    let p = 1.0e5;
    let w_st = p * ODU_L.powi(3) / (48.0 * ei(&s));
    let alpha = 0.002;
    let v = speed_for_alpha(&s, ODU_L, alpha);
    let t1 = 1.0 / ss_frequency(&s, ODU_L, 1);
    let out = run(
        ss_span(s, ODU_L, 12, 400.0, 0.0),
        Vehicle::MovingForce(vec![PointForce {
            offset: 0.0,
            force: p,
        }]),
        constant_speed(0.0, v),
        ODU_L / v,
        t1 / 100.0,
        2,
    );
    let w = column(&out, "deflection_mid_1");
    let max = max_of(&w);
    let sp = &out.summary.spans[0];
    println!(
        "alpha = {alpha}: max {max:.6e} m, P L^3/48EI = {w_st:.6e} m, ratio {:.5}; summary static {:.6e}, DAF {:.6}",
        max / w_st,
        sp.static_midspan_deflection,
        sp.dynamic_amplification
    );
    assert!((max / w_st - 1.0).abs() < 5e-3, "max {max} vs static {w_st}");
    assert!((sp.static_midspan_deflection / w_st - 1.0).abs() < 1e-6);
    assert!((sp.midspan_max_deflection - max).abs() <= 1e-15 * max);
    assert!((sp.dynamic_amplification - max / sp.static_midspan_deflection).abs() < 1e-12);
}

/// Consistency of a route of simply supported spans (guideway module docs: each span is an
/// independent beam; a span the load has left vibrates freely and is brought up to date lazily
/// with the exact Newmark recurrence): with 2 identical SS spans, span 2's mid-span history is
/// span 1's shifted by L/v (both start at rest when the force reaches their first support),
/// and recording every 5th step gives the same rows as recording every step.
#[test]
fn simply_supported_spans_respond_identically_and_output_stride_is_transparent() {
    let s = odu_section();
    let p = 1.0e5;
    let v = speed_for_alpha(&s, ODU_L, 0.5);
    let t_cross = ODU_L / v;
    let shift = 800;
    let dt = t_cross / shift as f64;
    let t1 = 1.0 / ss_frequency(&s, ODU_L, 1);
    let spec = guideway(vec![ODU_L; 2], Support::SimplySupported, s, 12, 200.0, 0.02);
    let duration = (2.0 * t_cross + t1) / dt;
    let duration = duration.round() * dt;
    let force = Vehicle::MovingForce(vec![PointForce {
        offset: 0.0,
        force: p,
    }]);
    let every1 = run(
        spec.clone(),
        force.clone(),
        constant_speed(0.0, v),
        duration,
        dt,
        1,
    );
    let every5 = run(spec, force, constant_speed(0.0, v), duration, dt, 5);
    let (w1, w2) = (
        column(&every1, "deflection_mid_1"),
        column(&every1, "deflection_mid_2"),
    );
    let scale = max_abs(&w1);
    assert!(
        w2[..shift].iter().all(|&w| w == 0.0),
        "span 2 moves before the force reaches it"
    );
    let d_shift = max_abs_diff(&w1[..w1.len() - shift], &w2[shift..]);
    println!(
        "span 2 vs span 1 shifted by L/v: max diff {:.2e} of max",
        d_shift / scale
    );
    assert!(d_shift < 1e-9 * scale, "span 2 is not span 1 shifted: {d_shift}");
    for ch in ["time", "deflection_mid_1", "deflection_mid_2"] {
        let (a, b) = (column(&every1, ch), column(&every5, ch));
        let sub: Vec<f64> = a.iter().step_by(5).copied().collect();
        assert_eq!(sub.len(), b.len(), "{ch}: row counts");
        let d = max_abs_diff(&sub, &b);
        println!("{ch}: output every step vs every 5th step: max diff {d:.2e}");
        assert!(
            d <= 1e-10 * max_abs(&a),
            "{ch}: output stride changes the solution by {d}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// 6. Loads off the guideway
// ---------------------------------------------------------------------------------------

/// A load crossing two simply supported ODU spans from `x < 0` (reference-point positions
/// `x`, mid-span deflections `w1`, `w2`): span 1 is exactly undeflected until the load reaches
/// `x = 0`, span 2 exactly undeflected while the load is on span 1, and span 1 deflects once
/// loaded.
fn assert_spans_undeflected_until_loaded(x: &[f64], w1: &[f64], w2: &[f64]) {
    for i in 0..x.len() {
        if x[i] <= 0.0 {
            assert_eq!(
                w1[i], 0.0,
                "span 1 deflects at x = {} (before the guideway)",
                x[i]
            );
        }
        if x[i] <= ODU_L {
            assert_eq!(w2[i], 0.0, "span 2 deflects at x = {} (load on span 1)", x[i]);
        }
    }
    let on = (0..x.len()).find(|&i| x[i] > 0.1 * ODU_L).unwrap();
    assert!(w1[on] > 0.0, "span 1 does not deflect once loaded");
}

/// The ground before `x = 0` and after the last span is rigid (guideway module docs): a
/// constant force approaching from `start < 0` deflects nothing until it reaches `x = 0`, and a
/// force beyond the last span deflects nothing.
///
/// Regression: while this suite was written, `Model::new` panicked here ("Matrix slicing out
/// of bounds" in nalgebra's `LU::solve` from `CoupledSystem::solve_static`): with no force on
/// the guideway at t = 0 every structure was inactive and the moving-force vehicle has no DOF,
/// so the static solve was a 0 x 0 system. Fixed in the solver (empty system skipped).
#[test]
fn moving_force_off_the_guideway_at_start_deflects_nothing() {
    let s = odu_section();
    let p = 1.0e5;
    let v = 20.0;
    let dt = 1e-3;
    let spec2 = guideway(vec![ODU_L; 2], Support::SimplySupported, s, 12, 200.0, 0.02);
    // Approach from 5 m before the guideway.
    let out = run(
        spec2.clone(),
        Vehicle::MovingForce(vec![PointForce {
            offset: 0.0,
            force: p,
        }]),
        constant_speed(-5.0, v),
        (5.0 + 1.5 * ODU_L) / v,
        dt,
        1,
    );
    let (x, w1, w2) = (
        column(&out, "position"),
        column(&out, "deflection_mid_1"),
        column(&out, "deflection_mid_2"),
    );
    assert!(x.iter().filter(|&&x| x < 0.0).count() > 200);
    assert_spans_undeflected_until_loaded(&x, &w1, &w2);
    // A force beyond the last span for the whole run.
    let out = run(
        spec2,
        Vehicle::MovingForce(vec![PointForce {
            offset: 0.0,
            force: p,
        }]),
        constant_speed(2.0 * ODU_L + 0.5, v),
        1.0,
        dt,
        1,
    );
    assert_eq!(max_abs(&column(&out, "deflection_mid_1")), 0.0);
    assert_eq!(max_abs(&column(&out, "deflection_mid_2")), 0.0);
}

/// Rigid ground before `x = 0` and after the last span (guideway module docs), other cases:
/// - a sprung mass approaching from `start = -5 m`
///   leaves span 1 exactly undeflected until it reaches `x = 0`, and, on simply supported
///   spans, span 2 exactly undeflected while it is on span 1;
/// - extra constant forces that stay beyond the last span or before the first for the whole run
///   change the response of a force crossing the spans by nothing (to round-off);
/// - static loads off the guideway deflect nothing and do not alter an on-span solution.
#[test]
fn loads_off_the_guideway_deflect_nothing() {
    let s = odu_section();
    let p = 1.0e5;
    let v = 20.0;
    let dt = 1e-3;
    let spec2 = guideway(vec![ODU_L; 2], Support::SimplySupported, s, 12, 200.0, 0.02);
    let out = run(
        spec2.clone(),
        Vehicle::SprungMass(SprungMass {
            mass: 5750.0,
            stiffness: 1.595e6,
            damping: 1.9e4,
        }),
        constant_speed(-5.0, v),
        (5.0 + 1.5 * ODU_L) / v,
        dt,
        1,
    );
    let (x, w1, w2) = (
        column(&out, "position"),
        column(&out, "deflection_mid_1"),
        column(&out, "deflection_mid_2"),
    );
    let before = x.iter().filter(|&&x| x < 0.0).count();
    assert!(before > 200, "{before} rows before the guideway");
    assert_spans_undeflected_until_loaded(&x, &w1, &w2);
    assert!(max_abs(&w2) > 0.0, "span 2 never deflects");
    // Before the guideway the mass sits still on its statically compressed spring.
    let z = column(&out, "body_displacement");
    let a = column(&out, "body_accel");
    for i in (0..x.len()).filter(|&i| x[i] <= 0.0) {
        assert!(
            (z[i] + 5750.0 * G / 1.595e6).abs() < 1e-12 && a[i].abs() < 1e-9,
            "row {i}: z {} a {}",
            z[i],
            a[i]
        );
    }

    // Extra forces that stay beyond the end / before the start change nothing.
    let single = run(
        spec2.clone(),
        Vehicle::MovingForce(vec![PointForce {
            offset: 0.0,
            force: p,
        }]),
        constant_speed(0.0, v),
        2.0 * ODU_L / v,
        dt,
        1,
    );
    let triple = run(
        spec2.clone(),
        Vehicle::MovingForce(vec![
            PointForce {
                offset: 0.0,
                force: p,
            },
            PointForce {
                offset: 2.0 * ODU_L + 0.5,
                force: 3.0 * p,
            },
            PointForce {
                offset: -2.0 * ODU_L - 0.5,
                force: 2.0 * p,
            },
        ]),
        constant_speed(0.0, v),
        2.0 * ODU_L / v,
        dt,
        1,
    );
    for ch in ["deflection_mid_1", "deflection_mid_2"] {
        let (a, b) = (column(&single, ch), column(&triple, ch));
        let d = max_abs_diff(&a, &b);
        println!(
            "{ch}: single force vs + off-guideway forces: max diff {d:.1e} m (max {:.3e} m)",
            max_abs(&a)
        );
        assert!(max_abs(&a) > 0.0);
        assert!(
            d <= 1e-14 * max_abs(&a),
            "{ch}: off-guideway forces change the response by {d}"
        );
    }

    // Static: loads before/after the guideway deflect nothing.
    let g = Guideway::new(spec2).unwrap();
    let off = g.static_solution(&[(-1.0, p), (2.0 * ODU_L + 1.0, p)]);
    let on = g.static_solution(&[(0.5 * ODU_L, p)]);
    let both = g.static_solution(&[(-1.0, p), (0.5 * ODU_L, p), (2.0 * ODU_L + 1.0, p)]);
    for k in 0..=20 {
        let x = 2.0 * ODU_L * k as f64 / 20.0;
        assert_eq!(g.static_deflection_at(&off, x), 0.0, "x = {x}");
        assert_eq!(
            g.static_deflection_at(&on, x),
            g.static_deflection_at(&both, x),
            "x = {x}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// 7. Moving sprung mass against an independent modal reference
// ---------------------------------------------------------------------------------------

/// Independent reference for a sprung mass (quarter car) crossing a simply supported span:
/// analytic modes `phi_n = sqrt(2 / (mu L)) sin(n pi x / L)` (mass-normalised for `mu`),
/// `q_n'' + 2 zeta w_n q_n' + w_n^2 q_n = -phi_n(vt) lambda`,
/// `m z'' = -m g - lambda`,
/// `lambda = k r + c r'`, `r = z + w(vt)`, `r' = z' + sum_n [phi_n(vt) q_n' + v phi_n'(vt) q_n]`
/// (the last term is the convective `v dw/dx`), `z` upward, `w` downward, the mass entering at
/// the support at t = 0 with the beam at rest and the spring statically compressed.
/// Integrated with classical 4th-order Runge-Kutta. Same equations as Biggs 1964 §8 /
/// Yang & Yau 1997 (moving sprung mass), written independently of the library.
struct QuarterCarReference {
    l: f64,
    ei: f64,
    mu: f64,
    zeta: f64,
    mass: f64,
    k: f64,
    c: f64,
    v: f64,
    modes: usize,
    convective: bool,
}

struct ReferenceHistory {
    time: Vec<f64>,
    w_mid: Vec<f64>,
    accel: Vec<f64>,
}

impl QuarterCarReference {
    fn omega(&self, n: usize) -> f64 {
        (n as f64 * PI / self.l).powi(2) * (self.ei / self.mu).sqrt()
    }
    /// `phi_n(x)` and `phi_n'(x)`, n = 1..=modes (0 off the span).
    fn shapes(&self, x: f64, phi: &mut [f64], dphi: &mut [f64]) {
        if !(0.0..=self.l).contains(&x) {
            phi.iter_mut().for_each(|p| *p = 0.0);
            dphi.iter_mut().for_each(|p| *p = 0.0);
            return;
        }
        let a = (2.0 / (self.mu * self.l)).sqrt();
        let th = PI * x / self.l;
        let (s1, c1) = th.sin_cos();
        let (mut s, mut c) = (s1, c1);
        for n in 0..self.modes {
            phi[n] = a * s;
            dphi[n] = a * (n + 1) as f64 * PI / self.l * c;
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        }
    }
    /// State y = [q (N), q' (N), z, z']; writes y' into dy and returns z''.
    fn deriv(&self, t: f64, y: &[f64], dy: &mut [f64], phi: &mut [f64], dphi: &mut [f64]) -> f64 {
        let n = self.modes;
        self.shapes(self.v * t, phi, dphi);
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        let (z, zd) = (y[2 * n], y[2 * n + 1]);
        let mut r = z;
        let mut rd = zd;
        for i in 0..n {
            r += phi[i] * q[i];
            rd += phi[i] * qd[i];
            if self.convective {
                rd += self.v * dphi[i] * q[i];
            }
        }
        let lambda = self.k * r + self.c * rd;
        for i in 0..n {
            let w = self.omega(i + 1);
            dy[i] = qd[i];
            dy[n + i] = -2.0 * self.zeta * w * qd[i] - w * w * q[i] - phi[i] * lambda;
        }
        let zdd = -G - lambda / self.mass;
        dy[2 * n] = zd;
        dy[2 * n + 1] = zdd;
        zdd
    }
    /// Integrate with step h for `steps` steps, recording every `every` steps.
    fn integrate(&self, h: f64, steps: usize, every: usize) -> ReferenceHistory {
        let n = self.modes;
        let dim = 2 * n + 2;
        let mut y = vec![0.0; dim];
        y[2 * n] = -self.mass * G / self.k;
        let (mut phi, mut dphi) = (vec![0.0; n], vec![0.0; n]);
        let mut k = vec![vec![0.0; dim]; 4];
        let mut tmp = vec![0.0; dim];
        let mut hist = ReferenceHistory {
            time: Vec::new(),
            w_mid: Vec::new(),
            accel: Vec::new(),
        };
        let mid: Vec<f64> = {
            let mut p = vec![0.0; n];
            let mut d = vec![0.0; n];
            self.shapes(0.5 * self.l, &mut p, &mut d);
            p
        };
        for i in 0..=steps {
            let t = i as f64 * h;
            if i % every == 0 {
                let a = self.deriv(t, &y, &mut tmp, &mut phi, &mut dphi);
                hist.time.push(t);
                hist.w_mid.push((0..n).map(|m| mid[m] * y[m]).sum());
                hist.accel.push(a);
            }
            if i == steps {
                break;
            }
            self.deriv(t, &y, &mut k[0], &mut phi, &mut dphi);
            for (s, c) in [(1, 0.5), (2, 0.5), (3, 1.0)] {
                let (done, rest) = k.split_at_mut(s);
                for d in 0..dim {
                    tmp[d] = y[d] + c * h * done[s - 1][d];
                }
                self.deriv(t + c * h, &tmp, &mut rest[0], &mut phi, &mut dphi);
            }
            for d in 0..dim {
                y[d] += h / 6.0 * (k[0][d] + 2.0 * k[1][d] + 2.0 * k[2][d] + k[3][d]);
            }
        }
        hist
    }
}

/// One sprung-mass case.
#[derive(Clone, Copy)]
struct QuarterCarCase {
    label: &'static str,
    section: Section,
    l: f64,
    zeta: f64,
    mass: f64,
    k: f64,
    c: f64,
    v: f64,
}

/// Yang & Yau (1997) / Biggs (1964) style case: 25 m span with EI = 8.323e9 N m^2,
/// mu = 2303 kg/m (f_1 = 4.78 Hz), sprung mass 5750 kg on 1.595e6 N/m (2.65 Hz, mass ratio
/// 0.1), undamped, 27.78 m/s (100 km/h). Values are this test's own.
fn case_yang_yau() -> QuarterCarCase {
    QuarterCarCase {
        label: "Yang-Yau-like, c = 0, 27.78 m/s",
        section: Section {
            youngs_modulus: 2.943e10,
            density: 2303.0,
            area: 1.0,
            second_moment: 8.323e9 / 2.943e10,
        },
        l: 25.0,
        zeta: 0.0,
        mass: 5750.0,
        k: 1.595e6,
        c: 0.0,
        v: 27.78,
    }
}

/// ODU span (27 m), 2 % guideway damping, the same sprung mass with a damper of about 10 %
/// of critical (so that the convective term `v dw/dx` of the damper rate matters), 20 m/s.
fn case_odu_damped() -> QuarterCarCase {
    QuarterCarCase {
        label: "ODU span, c = 1.9e4, zeta_g = 0.02, 20 m/s",
        section: odu_section(),
        l: ODU_L,
        zeta: 0.02,
        mass: 5750.0,
        k: 1.595e6,
        c: 1.9e4,
        v: 20.0,
    }
}

const LIB_DT: f64 = 1e-4;
const REF_H: f64 = 1e-5;

/// Library run of a case with `elements` per span and cutoff `fmax`, over the crossing.
fn library_quarter_car(
    c: &QuarterCarCase,
    elements: usize,
    fmax: f64,
    dt: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t_cross = c.l / c.v;
    let steps = (t_cross / dt).floor();
    let out = run(
        ss_span(c.section, c.l, elements, fmax, c.zeta),
        Vehicle::SprungMass(SprungMass {
            mass: c.mass,
            stiffness: c.k,
            damping: c.c,
        }),
        constant_speed(0.0, c.v),
        steps * dt,
        dt,
        1,
    );
    // Static initial state: spring compressed by m g / k, guideway at rest.
    let z = column(&out, "body_displacement");
    assert!(
        (z[0] + c.mass * G / c.k).abs() < 1e-12,
        "initial z {} vs {}",
        z[0],
        -c.mass * G / c.k
    );
    assert_eq!(column(&out, "deflection_mid_1")[0], 0.0);
    // Contact force (down on the guideway) = m (g + z'') by the vehicle's equation of motion.
    let (a, fc) = (column(&out, "body_accel"), column(&out, "contact_force"));
    for (a, fc) in a.iter().zip(&fc) {
        assert!(
            (fc - c.mass * (G + a)).abs() < 1e-8 * c.mass * G,
            "contact force {fc} vs m (g + a)"
        );
    }
    (column(&out, "time"), column(&out, "deflection_mid_1"), a)
}

fn reference_quarter_car(c: &QuarterCarCase, modes: usize, convective: bool) -> ReferenceHistory {
    reference_quarter_car_h(c, modes, convective, REF_H)
}

fn reference_quarter_car_h(c: &QuarterCarCase, modes: usize, convective: bool, h: f64) -> ReferenceHistory {
    let r = QuarterCarReference {
        l: c.l,
        ei: ei(&c.section),
        mu: mu(&c.section),
        zeta: c.zeta,
        mass: c.mass,
        k: c.k,
        c: c.c,
        v: c.v,
        modes,
        convective,
    };
    let every = (LIB_DT / h).round() as usize;
    let steps = ((c.l / c.v) / LIB_DT).floor() as usize * every;
    r.integrate(h, steps, every)
}

/// Errors (relative to the reference's max |.|) of deflection and acceleration histories.
fn relative_errors(w: &[f64], a: &[f64], r: &ReferenceHistory) -> (f64, f64) {
    assert_eq!(
        w.len(),
        r.w_mid.len(),
        "library and reference sample counts differ"
    );
    (
        max_abs_diff(w, &r.w_mid) / max_abs(&r.w_mid),
        max_abs_diff(a, &r.accel) / max_abs(&r.accel),
    )
}

/// Sprung mass crossing a simply supported span: library (12 elements, all FE modes, Newmark,
/// dt = 1e-4 s) against the independent RK4 modal reference (20 analytic modes, h = 1e-5 s),
/// during the crossing. Requirements: mid-span deflection history within 1 % of its max,
/// vehicle (body) acceleration history within 2 % of its max. For the damped case, the
/// reference without the convective term must be measurably further away (the test can see it).
#[test]
fn sprung_mass_matches_independent_modal_reference() {
    for case in [case_yang_yau(), case_odu_damped()] {
        let (time, w, a) = library_quarter_car(&case, 12, 1e5, LIB_DT);
        let r = reference_quarter_car(&case, 20, true);
        // The reference itself is converged: doubling its step (h = 2e-5) changes nothing.
        let r2 = reference_quarter_car_h(&case, 20, true, 2.0 * REF_H);
        let (sw, sa) = relative_errors(&r2.w_mid, &r2.accel, &r);
        println!(
            "{}: RK4 reference h = 2e-5 vs 1e-5: deflection {sw:.1e}, accel {sa:.1e} (of max)",
            case.label
        );
        assert!(sw < 1e-6 && sa < 1e-6, "RK4 reference not converged: {sw} {sa}");
        for (t, tr) in time.iter().zip(&r.time) {
            assert!((t - tr).abs() < 1e-9, "time grids differ: {t} vs {tr}");
        }
        let (ew, ea) = relative_errors(&w, &a, &r);
        println!(
            "{}: max |w_mid| {:.4e} m, max |z''| {:.4} m/s^2; library vs RK4 (20 modes): deflection err {:.2e}, accel err {:.2e} (of max)",
            case.label,
            max_abs(&r.w_mid),
            max_abs(&r.accel),
            ew,
            ea
        );
        assert!(ew < 1e-2, "{}: deflection error {ew:.3e} of max", case.label);
        assert!(ea < 2e-2, "{}: acceleration error {ea:.3e} of max", case.label);
        if case.c > 0.0 {
            let rn = reference_quarter_car(&case, 20, false);
            let (ewn, ean) = relative_errors(&w, &a, &rn);
            println!(
                "{}: against the reference WITHOUT the convective term: deflection err {ewn:.2e}, accel err {ean:.2e}",
                case.label
            );
            assert!(
                ean > 2.0 * ea,
                "the convective term is not visible: {ean} vs {ea}"
            );
        }
    }
}

/// One-mode limit: library with `max_mode_frequency` between f_1 and f_2 (1 mode) against the
/// RK4 reference with N = 1. The only differences left are the FE mode (12 elements, nearly
/// exact for mode 1) and Newmark's O(dt^2) error, so the agreement must be much tighter:
/// deflection and acceleration within 0.1 % of their max.
#[test]
fn sprung_mass_one_mode_limit() {
    for case in [case_yang_yau(), case_odu_damped()] {
        let fmax = 0.5 * (ss_frequency(&case.section, case.l, 1) + ss_frequency(&case.section, case.l, 2));
        let spec = ss_span(case.section, case.l, 12, fmax, case.zeta);
        assert_eq!(Guideway::new(spec).unwrap().frequencies_hz().len(), 1);
        let (_, w, a) = library_quarter_car(&case, 12, fmax, LIB_DT);
        let r = reference_quarter_car(&case, 1, true);
        let (ew, ea) = relative_errors(&w, &a, &r);
        println!(
            "{} (1 mode): deflection err {ew:.2e}, accel err {ea:.2e} (of max)",
            case.label
        );
        assert!(ew < 1e-3 && ea < 1e-3, "{}: {ew:.3e} {ea:.3e}", case.label);
    }
}

/// The one-mode model is not enough for the vehicle response (notes, sprung-mass paragraph:
/// "the one-mode answer differs noticeably in vehicle acceleration"): the one-mode and the
/// many-mode library histories of the body acceleration differ by more than 5 % of the
/// many-mode max, and so do the reference's (N = 1 vs N = 20), so this is physics, not a
/// numerical artefact. The mid-span deflection difference and the peak acceleration ratio are
/// printed, not asserted.
#[test]
fn one_mode_and_many_mode_vehicle_accelerations_differ() {
    for case in [case_yang_yau(), case_odu_damped()] {
        let f1 = ss_frequency(&case.section, case.l, 1);
        let f2 = ss_frequency(&case.section, case.l, 2);
        let (_, w1, a1) = library_quarter_car(&case, 12, 0.5 * (f1 + f2), LIB_DT);
        let (_, wn, an) = library_quarter_car(&case, 12, 1e5, LIB_DT);
        let da = max_abs_diff(&a1, &an) / max_abs(&an);
        let dw = max_abs_diff(&w1, &wn) / max_abs(&wn);
        let peak = max_abs(&a1) / max_abs(&an) - 1.0;
        let r1 = reference_quarter_car(&case, 1, true);
        let rn = reference_quarter_car(&case, 20, true);
        let da_ref = max_abs_diff(&r1.accel, &rn.accel) / max_abs(&rn.accel);
        println!(
            "{}: 1 mode vs all modes: accel history diff {da:.3} of max (reference: {da_ref:.3}), peak |accel| ratio - 1 = {peak:+.3}, deflection diff {dw:.3}",
            case.label
        );
        assert!(
            da > 0.05,
            "{}: one-mode acceleration differs by only {da:.3}",
            case.label
        );
        assert!(
            da_ref > 0.05,
            "{}: reference one-mode acceleration differs by only {da_ref:.3}",
            case.label
        );
    }
}

/// A simply supported span the load has left decays freely and is set to rest only once its
/// deflection is negligible (`REST_DEFLECTION`, 1 nm): the mid-span history is exact free
/// vibration down to that level, then exactly zero, and the zeroing happens about when the
/// slowest mode's envelope `w0 exp(-zeta omega_1 t)` crosses 1 nm.
#[test]
fn spans_left_behind_come_to_rest_only_when_negligible() {
    use maglev_core::model::REST_DEFLECTION;
    let s = odu_section();
    let zeta = 0.02;
    let v = 20.0;
    let dt = 1e-3;
    let out = run(
        guideway(vec![ODU_L, ODU_L], Support::SimplySupported, s, 12, 300.0, zeta),
        Vehicle::MovingForce(vec![PointForce {
            offset: 0.0,
            force: 1.0e5,
        }]),
        constant_speed(0.0, v),
        45.0,
        dt,
        2,
    );
    let t = column(&out, "time");
    let w = column(&out, "deflection_mid_1");
    let left = ODU_L / v;
    let after: Vec<usize> = (0..t.len()).filter(|&i| t[i] > left).collect();
    let first_zero = after
        .iter()
        .copied()
        .find(|&i| w[i] == 0.0)
        .expect("span 1 comes to rest");
    assert!(w[first_zero..].iter().all(|&x| x == 0.0), "stays at rest");
    let before = w[first_zero - 1].abs();
    assert!(before < REST_DEFLECTION, "last value before rest {before:e} m");
    // Envelope of the free decay: amplitude when the load leaves, slowest decay rate.
    let w0 = after[..200].iter().map(|&i| w[i].abs()).fold(0.0, f64::max);
    let rate = zeta * 2.0 * std::f64::consts::PI * ss_frequency(&s, ODU_L, 1);
    let expected = left + (w0 / REST_DEFLECTION).ln() / rate;
    let got = t[first_zero];
    println!(
        "span 1 at rest from t = {got:.3} s; envelope estimate {expected:.3} s; last value {before:.2e} m"
    );
    assert!(
        (got - expected).abs() < 3.0,
        "rest at {got} s, envelope {expected} s"
    );
}
