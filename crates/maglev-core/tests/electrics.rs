//! Validation of magnets as electromagnets (coil, current loop, controller terms) in the time
//! domain: closed-form single-magnet responses, the ideal-current limit, the energy balance of
//! coil and supply, the critical delay, integral action and absolute-motion feedback.
//!
//! The linearised single magnet (mass `m` on rigid ground, gap `g`, current `I`, operating point
//! `(g0, I0)`, force slopes `k_i = 2 C I0 / g0^2`, `k_n = 2 C I0^2 / g0^3`, `L = L_s + 2 C / g0`):
//!
//! ```text
//! m g'' = k_n g - k_i I                                  (mechanics)
//! L I'  = k_I (I_ref - I) + k_i g'                       (coil with current loop, back-EMF)
//! I_ref = kp g + kd g' + ...                             (controller)
//! ```
//!
//! gives the characteristic polynomial (docs/electrics.md)
//! `(m s^2 - k_n)(L s + k_I) + k_i (k_I kp + (k_I kd + k_i) s) = 0`; with an ideal current source
//! and a delay `D`, `m s^2 - k_n + k_i (kp + kd s) e^{-s D} = 0`, whose roots cross the imaginary
//! axis at `w` with `k_i^2 (kp^2 + kd^2 w^2) = (m w^2 + k_n)^2` and `D = atan2(kd w, kp) / w`.
//! All references are computed here from these closed forms.

mod common;

use common::*;
use maglev_core::levitation::{CoilBank, CoilLaw, CoilModel, ForceLaw, Levitation};
use maglev_core::model::Model;
use maglev_core::scenario::{RunSettings, Scenario};
use maglev_core::simulation::{RunOutput, Simulation};
use maglev_core::solver::{BlockSpec, CoupledSystem};
use maglev_core::vehicle::{Vehicle, G};
use nalgebra::DMatrix;

/// The mass one ODU magnet carries (kg): a twelfth of 10,890 kg.
const M: f64 = 10_890.0 / 12.0;

/// ODU levitation with the derivative gain lowered to 20 A s/m (a lightly damped loop, whose
/// frequency and decay are well resolved by a record of a second).
fn lev(kd: f64) -> Levitation {
    let mut l = odu_levitation(ForceLaw::Nonlinear);
    l.derivative_gain = kd;
    l.max_current = 1e3;
    l
}

/// `(k_i, k_n, I0)` of a magnet of `l` carrying `M g`.
fn slopes(l: &Levitation) -> (f64, f64, f64) {
    let (c, g0) = (l.magnet_constant, l.nominal_gap);
    let i0 = g0 * (M * G / c).sqrt();
    (2.0 * c * i0 / (g0 * g0), 2.0 * c * i0 * i0 / (g0 * g0 * g0), i0)
}

/// Single magnet under `M` on rigid ground at its static equilibrium: one DOF `u` (up), the
/// gap `r = g0 - u`; the magnet's bias current is set for `M g`, and it carries `M g + extra`.
fn single_magnet(l: &Levitation, dt: f64, extra: f64) -> CoupledSystem<CoilBank> {
    let op = l.operating_point(M * G);
    let bank = CoilBank::new(vec![CoilLaw::new(l, &op)], vec![0]);
    let block = BlockSpec::Dense {
        m: DMatrix::from_element(1, 1, M),
        c: DMatrix::zeros(1, 1),
        k: DMatrix::zeros(1, 1),
    };
    let mut sys = CoupledSystem::new(vec![block], bank, dt, 1);
    sys.f_ext[0] = -M * G - extra;
    sys.edit_connectors().begin(l.nominal_gap, 0);
    sys.edit_connectors().term(0, -1.0);
    sys.solve_static().expect("static equilibrium");
    sys
}

/// The gap history about the static gap after a downward impulse that opens the gap by about
/// `amplitude` (m), over `duration` (s); and the static gap.
fn impulse_response(l: &Levitation, dt: f64, duration: f64, amplitude: f64, omega: f64) -> (Vec<f64>, f64) {
    let mut sys = single_magnet(l, dt, 0.0);
    let g_s = sys.r()[0];
    // An impulse J gives the velocity J / M; the gap then swings by about J / (M omega).
    let force = amplitude * omega * M / dt;
    sys.f_ext[0] = -M * G - force;
    sys.step().expect("step");
    sys.f_ext[0] = -M * G;
    let mut gaps = vec![sys.r()[0] - g_s];
    // Until the end, or a growing oscillation has reached 300 times the disturbance.
    for _ in 1..(duration / dt).round() as usize {
        sys.step().expect("step");
        gaps.push(sys.r()[0] - g_s);
        if gaps.last().unwrap().abs() > 300.0 * amplitude {
            break;
        }
    }
    (gaps, g_s)
}

/// Frequency (rad/s) and growth rate (1/s) of a damped oscillation sampled every `dt` from
/// `t_from` (s) to where it has decayed to 1e-5 of its largest value (below that the solver's
/// tolerance shows): the frequency from the spacing of the zero crossings (exactly `pi / w` for
/// `A e^{s t} cos(w t + phi)`), the growth rate from the slope of `ln |x|` at the extremes
/// between them (parabolic interpolation), by least squares.
fn fit_oscillation(x: &[f64], dt: f64, t_from: f64) -> (f64, f64) {
    let first = (t_from / dt) as usize;
    let big = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let last = x.iter().rposition(|v| v.abs() > 1e-5 * big).unwrap_or(0);
    let x = &x[..last.max(first) + 1];
    let mut zeros = Vec::new();
    for i in first..x.len() - 1 {
        if x[i] == 0.0 || (x[i] > 0.0) != (x[i + 1] > 0.0) {
            zeros.push((i as f64 + x[i] / (x[i] - x[i + 1])) * dt);
        }
    }
    assert!(zeros.len() >= 6, "too few zero crossings: {}", zeros.len());
    let half = (zeros[zeros.len() - 1] - zeros[0]) / (zeros.len() - 1) as f64;
    let mut peaks = Vec::new();
    for w in zeros.windows(2) {
        let (a, b) = ((w[0] / dt).ceil() as usize, (w[1] / dt).floor() as usize);
        let i = (a..=b)
            .max_by(|&p, &q| x[p].abs().total_cmp(&x[q].abs()))
            .unwrap();
        let (y0, y1, y2) = (x[i - 1].abs(), x[i].abs(), x[i + 1].abs());
        let shift = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
        let peak = y1 - 0.25 * (y0 - y2) * shift;
        peaks.push(((i as f64 + shift) * dt, peak.ln()));
    }
    let n = peaks.len() as f64;
    let (st, sy) = peaks.iter().fold((0.0, 0.0), |s, p| (s.0 + p.0, s.1 + p.1));
    let (mt, my) = (st / n, sy / n);
    let slope = peaks.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum::<f64>()
        / peaks.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>();
    (std::f64::consts::PI / half, slope)
}

/// Roots of the real polynomial `c[0] s^n + c[1] s^(n-1) + ... + c[n]` (companion matrix).
fn roots(c: &[f64]) -> Vec<nalgebra::Complex<f64>> {
    let n = c.len() - 1;
    let companion = DMatrix::from_fn(n, n, |i, j| match i {
        0 => -c[j + 1] / c[0],
        _ if j + 1 == i => 1.0,
        _ => 0.0,
    });
    companion.complex_eigenvalues().iter().copied().collect()
}

/// A voltage-driven magnet with its current loop on rigid ground: the free response to a 10 um
/// disturbance oscillates at the frequency and decays at the rate of the complex roots of the
/// cubic `m L s^3 + m k_I s^2 + (k_i (k_I kd + k_i) - k_n L) s + k_I (k_i kp - k_n)`, within 1 %.
#[test]
fn voltage_coil_single_magnet_matches_the_characteristic_cubic() {
    let mut l = lev(20.0);
    l.coil.model = CoilModel::Voltage;
    l.coil.current_gain = 360.0;
    l.coil.resistance = 1.0;
    l.coil.leakage_inductance = 0.05;
    let (ki, kn, _) = slopes(&l);
    let ind = l.coil.leakage_inductance + 2.0 * l.magnet_constant / l.nominal_gap;
    let (k_i, kp, kd) = (l.coil.current_gain, l.proportional_gain, l.derivative_gain);
    let r = roots(&[
        M * ind,
        M * k_i,
        ki * (k_i * kd + ki) - kn * ind,
        k_i * (ki * kp - kn),
    ]);
    let pair = r.iter().find(|z| z.im > 0.0).expect("an oscillating pair");
    let real = r.iter().find(|z| z.im == 0.0).expect("a real root");
    println!("roots: {r:?}");
    assert!(
        real.re < 5.0 * pair.re,
        "the real root decays much faster: {real} vs {pair}"
    );
    let dt = 1e-4;
    let (gaps, _) = impulse_response(&l, dt, 1.0, 10e-6, pair.im);
    let peak = gaps.iter().fold(0.0f64, |a, &g| a.max(g.abs()));
    assert!(
        (5e-6..20e-6).contains(&peak),
        "a disturbance of about 10 um: {peak}"
    );
    // From 5 time constants of the real root on.
    let (w, s) = fit_oscillation(&gaps, dt, -5.0 / real.re);
    println!("time domain w = {w:.4} rad/s, growth {s:.4} 1/s; cubic {pair}");
    assert!(
        (w - pair.im).abs() < 0.01 * pair.im,
        "frequency {w} vs {}",
        pair.im
    );
    assert!(
        (s - pair.re).abs() < 0.01 * pair.re.abs(),
        "decay {s} vs {}",
        pair.re
    );
}

/// Absolute-velocity feedback on rigid ground (`v_abs = g'`) adds to the derivative gain, and
/// absolute-acceleration feedback (`a_abs = g''`) adds the mass `k_i ka`: the response follows
/// `(m + k_i ka) s^2 + k_i (kd + kv) s + k_i kp - k_n` within 1 %.
#[test]
fn absolute_velocity_and_acceleration_feedback_act_as_damping_and_mass() {
    for (kv, ka) in [(0.0, 0.0), (15.0, 0.0), (0.0, 0.2), (10.0, 0.1)] {
        let mut l = lev(10.0);
        l.controller.velocity_gain = kv;
        l.controller.acceleration_gain = ka;
        let (ki, kn, _) = slopes(&l);
        let r = roots(&[
            M + ki * ka,
            ki * (l.derivative_gain + kv),
            ki * l.proportional_gain - kn,
        ]);
        let pair = r.iter().find(|z| z.im > 0.0).expect("oscillating");
        let dt = 1e-4;
        let (gaps, _) = impulse_response(&l, dt, 1.5, 10e-6, pair.im);
        let (w, s) = fit_oscillation(&gaps, dt, 0.02);
        println!("kv {kv} ka {ka}: w {w:.4} s {s:.4}; closed form {pair}");
        assert!(
            (w - pair.im).abs() < 0.01 * pair.im,
            "kv {kv} ka {ka}: w {w} vs {}",
            pair.im
        );
        assert!(
            (s - pair.re).abs() < 0.01 * pair.re.abs(),
            "kv {kv} ka {ka}: s {s} vs {}",
            pair.re
        );
    }
}

/// A pure delay of the command destabilises the PD loop where the roots of
/// `m s^2 - k_n + k_i (kp + kd s) e^{-sD}` cross the imaginary axis: bisection on the growth of
/// the time-domain response finds that critical delay within 2 %, and the response there
/// oscillates at the crossover frequency within 1 %.
#[test]
fn critical_delay_matches_the_quasi_polynomial_crossover() {
    let base = lev(odu_levitation(ForceLaw::Nonlinear).derivative_gain);
    let (ki, kn, _) = slopes(&base);
    let (kp, kd) = (base.proportional_gain, base.derivative_gain);
    // (m w^2 + k_n)^2 = k_i^2 (kp^2 + kd^2 w^2): a quadratic in W = w^2.
    let (a, b, c) = (
        M * M,
        2.0 * M * kn - (ki * kd).powi(2),
        kn * kn - (ki * kp).powi(2),
    );
    let w2 = (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    let wc = w2.sqrt();
    let dc = (kd * wc).atan2(kp) / wc;
    println!(
        "analytic crossover: w = {wc:.3} rad/s, critical delay {:.4} ms",
        dc * 1e3
    );
    let dt = 2e-5;
    let growth = |delay: f64| {
        let mut l = base;
        l.controller.delay = delay;
        let (gaps, _) = impulse_response(&l, dt, 1.5, 1e-6, wc);
        fit_oscillation(&gaps, dt, 0.1)
    };
    let (mut lo, mut hi) = (0.8 * dc, 1.2 * dc);
    assert!(
        growth(lo).1 < 0.0 && growth(hi).1 > 0.0,
        "the bracket holds the crossover"
    );
    for _ in 0..6 {
        let mid = 0.5 * (lo + hi);
        if growth(mid).1 < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let d = 0.5 * (lo + hi);
    let (w, _) = growth(d);
    println!("time domain: critical delay {:.4} ms, w = {w:.3} rad/s", d * 1e3);
    assert!((d - dc).abs() < 0.02 * dc, "critical delay {d} vs {dc}");
    assert!((w - wc).abs() < 0.01 * wc, "frequency {w} vs {wc}");
}

/// Integral action: a magnet carrying more than its bias current was set for sits at the
/// nominal gap (the static solution), and a load added later is carried at the nominal gap once
/// the integrator has settled; the PD law alone leaves the error `dF / (k_i kp - k_n)` both times.
#[test]
fn integral_action_removes_the_static_error() {
    let dt = 1e-4;
    let (static_extra, extra) = (300.0, 500.0);
    let settle = |ki_gain: f64| {
        let mut l = lev(40.0);
        l.controller.integral_gain = ki_gain;
        let mut sys = single_magnet(&l, dt, static_extra);
        let g_static = sys.r()[0];
        sys.f_ext[0] -= extra;
        for _ in 0..(6.0 / dt) as usize {
            sys.step().expect("step");
        }
        (g_static, sys.r()[0], l)
    };
    let (g_s, g_end, l) = settle(2e4);
    let g0 = l.nominal_gap;
    let (ki, kn, _) = slopes(&l);
    let k = ki * l.proportional_gain - kn;
    let (pd_static, pd_error) = (static_extra / k, extra / k);
    println!(
        "integral: static gap - g0 {:.3e} m, after the load {:.3e} m (PD: {pd_static:.3e}, {pd_error:.3e})",
        g_s - g0,
        g_end - g0
    );
    assert!((g_s - g0).abs() < 1e-3 * pd_static, "static gap {g_s} vs {g0}");
    assert!(
        (g_end - g0).abs() < 1e-3 * pd_error,
        "error {} vs PD {pd_error}",
        g_end - g0
    );
    let (g_s, g_end, _) = settle(0.0);
    let (e_s, e_end) = (g_s - g0, g_end - g_s);
    // The linear estimate, within the law's curvature over 0.1 mm.
    assert!(
        (e_s - pd_static).abs() < 0.03 * pd_static,
        "PD static error {e_s} vs {pd_static}"
    );
    assert!(
        (e_end - pd_error).abs() < 0.03 * pd_error,
        "PD error {e_end} vs {pd_error}"
    );
}

fn odu_scenario(l: Levitation, duration: f64, dt: f64, out_every: usize) -> Scenario {
    Scenario {
        name: "electrics".into(),
        guideway: guideway(
            vec![ODU_L; 3],
            maglev_core::guideway::Support::Continuous,
            odu_section(),
            12,
            300.0,
            0.02,
        ),
        vehicle: Vehicle::Maglev(Box::new(odu_vehicle()), l),
        motion: constant_speed(-10.0, 20.0).into(),
        run: RunSettings {
            duration,
            time_step: dt,
            output_interval: dt * out_every as f64,
        },
    }
}

fn run(s: Scenario) -> RunOutput {
    let out = Simulation::new(Model::new(s).expect("model")).run();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    out
}

/// As the current-loop gain grows the voltage-driven coil becomes the ideal current source:
/// the ODU crossing with k_I = 1e6 V/A follows the ideal run's gaps within 1e-4 of the gap swing.
#[test]
fn stiff_current_loop_recovers_the_ideal_current_source() {
    let ideal = odu_levitation(ForceLaw::Nonlinear);
    let mut stiff = ideal;
    stiff.coil.model = CoilModel::Voltage;
    stiff.coil.current_gain = 1e6;
    stiff.coil.max_voltage = 1e9;
    let a = run(odu_scenario(ideal, 5.0, 1e-3, 2));
    let b = run(odu_scenario(stiff, 5.0, 1e-3, 2));
    let mut worst: f64 = 0.0;
    for j in 1..=12 {
        let (ga, gb) = (column(&a, &format!("gap_{j}")), column(&b, &format!("gap_{j}")));
        let swing = max_of(&ga) - ga.iter().copied().fold(f64::INFINITY, f64::min);
        worst = worst.max(max_abs_diff(&ga, &gb) / swing);
    }
    println!("largest gap difference / swing: {worst:.3e}");
    assert!(worst < 1e-4, "{worst}");
}

/// Energy: over an ODU crossing with voltage-driven coils (the supply saturating at times),
/// the energy supplied, `sum h V I_m`, equals the change of magnetic energy `L I^2 / 2` plus the
/// resistive losses `sum h R I_m^2` plus the mechanical work of the magnet forces on the gap,
/// `-sum (F0 + F1) / 2 (g1 - g0)`, within 1e-6 of the energy supplied, magnet by magnet; all
/// from the recorded time series (every step).
#[test]
fn supply_energy_balances_magnetic_energy_losses_and_work() {
    let mut l = odu_levitation(ForceLaw::Nonlinear);
    l.coil.model = CoilModel::Voltage;
    l.coil.current_gain = 360.0;
    l.coil.resistance = 1.2;
    l.coil.leakage_inductance = 0.02;
    l.coil.max_voltage = 40.0;
    let dt = 5e-4;
    let out = run(odu_scenario(l, 4.0, dt, 1));
    let mut saturated = false;
    for j in 1..=12 {
        let g = column(&out, &format!("gap_{j}"));
        let i = column(&out, &format!("current_{j}"));
        let v = column(&out, &format!("voltage_{j}"));
        let f = column(&out, &format!("force_{j}"));
        let ind = |g: f64| l.coil.leakage_inductance + 2.0 * l.magnet_constant / g;
        let (mut supplied, mut lost, mut work) = (0.0, 0.0, 0.0);
        for n in 0..g.len() - 1 {
            let im = 0.5 * (i[n] + i[n + 1]);
            supplied += dt * v[n + 1] * im;
            lost += dt * l.coil.resistance * im * im;
            work -= 0.5 * (f[n] + f[n + 1]) * (g[n + 1] - g[n]);
            saturated |= v[n + 1].abs() >= l.coil.max_voltage * (1.0 - 1e-12);
            assert!(v[n + 1].abs() <= l.coil.max_voltage * (1.0 + 1e-12));
        }
        let last = g.len() - 1;
        let magnetic = 0.5 * (ind(g[last]) * i[last].powi(2) - ind(g[0]) * i[0].powi(2));
        let balance = supplied - magnetic - lost - work;
        println!("magnet {j}: supplied {supplied:.4} J, magnetic {magnetic:.3e}, lost {lost:.4}, work {work:.4e}, imbalance {balance:.3e}");
        assert!(
            balance.abs() < 1e-6 * supplied,
            "magnet {j}: {balance} of {supplied}"
        );
    }
    assert!(saturated, "the case exercises the supply limit");
}
