//! Validation of the EMS levitation and maglev vehicle: single-magnet closed loop, static
//! equilibrium, rest states, vehicle modes and time-step convergence.
//!
//! Sources: force laws and linearisation from `src/levitation/mod.rs` (module docs) and
//! `docs/odu-model.md`; vehicle data from `scenarios/odu.toml` (seed paper
//! Secs. 2-4 plus the assumptions marked there); Newmark's average-acceleration rule is
//! second-order accurate (Newmark 1959; Hughes, *The Finite Element Method*, 2000, §9.1).
//! All references are computed here from closed forms.

mod common;

use common::*;
use maglev_core::guideway::{Guideway, GuidewaySpec, Support};
use maglev_core::levitation::MagnetLaw;
use maglev_core::levitation::{ForceLaw, Levitation};
use maglev_core::model::{static_shares, Model};
use maglev_core::motion::SpeedProfile;
use maglev_core::scenario::{RunSettings, Scenario};
use maglev_core::simulation::{RunOutput, Simulation};
use maglev_core::solver::{BlockSpec, CoupledSystem};
use maglev_core::vehicle::modes::vehicle_modes;
use maglev_core::vehicle::{Vehicle, G};
use nalgebra::DMatrix;

/// ODU guideway: three continuous 27 m spans (paper Sec. 2.1, Table 1).
fn odu_guideway(max_mode_frequency: f64) -> GuidewaySpec {
    guideway(
        vec![ODU_L; 3],
        Support::Continuous,
        odu_section(),
        12,
        max_mode_frequency,
        0.02,
    )
}

/// The ODU vehicle with the nonlinear force law.
fn odu_maglev() -> Vehicle {
    Vehicle::Maglev(Box::new(odu_vehicle()), odu_levitation(ForceLaw::Nonlinear))
}

fn scenario(gw: GuidewaySpec, motion: SpeedProfile, duration: f64, dt: f64, out_dt: f64) -> Scenario {
    Scenario {
        name: "levitation".into(),
        guideway: gw,
        vehicle: odu_maglev(),
        motion: motion.into(),
        run: RunSettings {
            duration,
            time_step: dt,
            output_interval: out_dt,
        },
    }
}

/// Single magnet under a mass `m` on rigid ground: 1-DOF dense block (u up), gravity in
/// `f_ext`, one connector `r = g0 - u` (gap), at its static equilibrium.
fn single_magnet_at_rest(m: f64, lev: &Levitation, dt: f64) -> CoupledSystem<Vec<MagnetLaw>> {
    let op = lev.operating_point(m * G);
    let law = lev.magnet_law(&op);
    let block = BlockSpec::Dense {
        m: DMatrix::from_element(1, 1, m),
        c: DMatrix::zeros(1, 1),
        k: DMatrix::zeros(1, 1),
    };
    let mut sys = CoupledSystem::new(vec![block], vec![law], dt, 1);
    sys.f_ext[0] = -m * G;
    sys.edit_connectors().begin(lev.nominal_gap, 0);
    sys.edit_connectors().term(0, -1.0);
    sys.solve_static().expect("static equilibrium");
    sys
}

/// The single magnet of [`single_magnet_at_rest`] released from `u0` above its equilibrium.
/// Returns the magnet displacement history about the equilibrium, and the equilibrium.
fn single_magnet(m: f64, lev: &Levitation, u0: f64, dt: f64, steps: usize) -> (Vec<f64>, f64) {
    let mut sys = single_magnet_at_rest(m, lev, dt);
    let u_eq = sys.state.x[0];
    sys.state.x[0] += u0;
    sys.state.v[0] = 0.0;
    sys.set_accelerations_from_equilibrium();
    let mut u = vec![sys.state.x[0] - u_eq];
    for _ in 0..steps {
        sys.step().expect("step");
        u.push(sys.state.x[0] - u_eq);
    }
    (u, u_eq)
}

/// Test 1(a): Single magnet, static equilibrium: `C (I0/g0)^2 = m g` fixes I0, so the static solve
/// must return force = m g and gap = g0 (levitation module docs).
#[test]
fn single_magnet_static_equilibrium() {
    let m = 907.5;
    let lev = odu_levitation(ForceLaw::Nonlinear);
    let op = lev.operating_point(m * G);
    // Closed form I0 = g0 sqrt(F0 / C).
    let i0 = G0 * (m * G / lev.magnet_constant).sqrt();
    assert!((op.bias_current - i0).abs() <= 1e-12 * i0);
    assert_eq!(lev.nominal_gap, G0);
    let sys = single_magnet_at_rest(m, &lev, 1e-4);
    let (f, gap) = (sys.lambda()[0], sys.r()[0]);
    println!("static force {f} N (m g = {}), gap {gap} m", m * G);
    assert!((f - m * G).abs() <= 1e-9 * m * G, "force {f}");
    assert!((gap - G0).abs() <= 1e-9 * G0, "gap {gap}");
    assert!(sys.state.a[0].abs() < 1e-9, "accel {}", sys.state.a[0]);
}

/// Damped-oscillation figures from a free response sampled every `dt`: zero crossings (linear
/// interpolation) are spaced pi/omega_d; successive extrema of u = e^{-s t}(cos + s/wd sin)
/// lie at t = k pi / omega_d and decay by e^{-sigma pi / omega_d} per half period.
fn fit_free_response(u: &[f64], dt: f64) -> (f64, f64) {
    let mut zc = Vec::new();
    for i in 1..u.len() {
        if u[i - 1] != 0.0 && u[i - 1].signum() != u[i].signum() {
            let t = (i - 1) as f64 * dt + dt * u[i - 1] / (u[i - 1] - u[i]);
            zc.push(t);
        }
    }
    assert!(zc.len() >= 6, "too few zero crossings: {}", zc.len());
    let n = zc.len() - 1;
    let half = (zc[n] - zc[0]) / n as f64;
    let wd = std::f64::consts::PI / half;
    // Extremum magnitudes between zero crossings (plus u(0), itself an extremum).
    let mut peaks = vec![u[0].abs()];
    for k in 0..n {
        let (a, b) = ((zc[k] / dt).ceil() as usize, (zc[k + 1] / dt).floor() as usize);
        peaks.push(u[a..=b].iter().fold(0.0f64, |m, v| m.max(v.abs())));
    }
    let np = peaks.len() - 1;
    let sigma = (peaks[0] / peaks[np]).ln() / (np as f64 * half);
    (wd, sigma)
}

/// Test 1(b): Single magnet closed-loop poles. Linearising `F = C (I/gap)^2` about (g0, I0) with
/// `I = I0 + kp (gap - g0) + kd gap'` gives `m u'' + c u' + k u = 0` with
/// `k = 2 C I0 kp / g0^2 - 2 C I0^2 / g0^3`, `c = 2 C I0 kd / g0^2` (levitation module docs);
/// poles `s = -sigma +- i omega_d`, `sigma = c / 2m`, `omega_d = sqrt(k/m - sigma^2)`.
/// A 1e-6 m disturbance under the nonlinear law must show these within 1%.
#[test]
fn single_magnet_closed_loop_poles() {
    let m = 907.5;
    let mut lev = odu_levitation(ForceLaw::Nonlinear);
    // Lower derivative gain so the loop is clearly underdamped (zeta ~ 0.06).
    lev.derivative_gain = 5.0;
    let (c, kp, kd) = (lev.magnet_constant, lev.proportional_gain, lev.derivative_gain);
    let i0 = G0 * (m * G / c).sqrt();
    let k = 2.0 * c * i0 * kp / (G0 * G0) - 2.0 * c * i0 * i0 / (G0 * G0 * G0);
    let cd = 2.0 * c * i0 * kd / (G0 * G0);
    let op = lev.operating_point(m * G);
    assert!((op.stiffness - k).abs() <= 1e-9 * k);
    assert!((op.damping - cd).abs() <= 1e-9 * cd);
    let sigma_ref = cd / (2.0 * m);
    let wd_ref = (k / m - sigma_ref * sigma_ref).sqrt();
    assert!(k > 0.0 && sigma_ref < wd_ref);
    let dt = 1e-4;
    let t_end = 12.0 * std::f64::consts::PI / wd_ref;
    let (u, _) = single_magnet(m, &lev, 1e-6, dt, (t_end / dt) as usize);
    let (wd, sigma) = fit_free_response(&u, dt);
    println!(
        "omega_d fit {wd:.6} vs {wd_ref:.6} rad/s ({:.2e}); sigma fit {sigma:.6} vs {sigma_ref:.6} 1/s ({:.2e})",
        wd / wd_ref - 1.0,
        sigma / sigma_ref - 1.0
    );
    assert!((wd / wd_ref - 1.0).abs() < 0.01);
    assert!((sigma / sigma_ref - 1.0).abs() < 0.01);
}

/// Test 1(c): Nonlinear vs linearized law: the linearized law is the tangent at (g0, I0), so the
/// responses differ at second order in `delta / g0`: for delta = 1e-6 m (1.3e-4 g0) within
/// 1e-3 of the peak; for delta = 1e-3 m (0.13 g0) clearly more (> 1e-2 of the peak).
#[test]
fn nonlinear_vs_linearized_response() {
    let m = 907.5;
    let dt = 1e-4;
    let steps = 5000;
    let mut rel = Vec::new();
    for delta in [1e-6, 1e-3] {
        let mut nl = odu_levitation(ForceLaw::Nonlinear);
        nl.derivative_gain = 5.0;
        let mut li = nl;
        li.force_law = ForceLaw::Linearized;
        let (un, _) = single_magnet(m, &nl, delta, dt, steps);
        let (ul, _) = single_magnet(m, &li, delta, dt, steps);
        let r = max_abs_diff(&un, &ul) / max_abs(&ul);
        println!("delta {delta:e} m: max |u_nl - u_lin| / peak = {r:.3e}");
        rel.push(r);
    }
    assert!(rel[0] < 1e-3, "small disturbance: {}", rel[0]);
    assert!(rel[1] > 1e-2, "large disturbance: {}", rel[1]);
    assert!(rel[1] > 100.0 * rel[0]);
}

/// Test 2: Vehicle static equilibrium parked on the rigid approach (no guideway under any magnet):
/// sum of magnet forces = total weight and every gap = g0.
#[test]
fn vehicle_static_equilibrium_rigid() {
    let v = odu_vehicle();
    let w = v.total_mass() * G;
    let s = scenario(
        odu_guideway(100.0),
        constant_speed(-1000.0, 0.0),
        0.01,
        1e-3,
        1e-3,
    );
    let model = Model::new(s).expect("model builds");
    let sum_ops: f64 = model.operating_points.iter().map(|o| o.static_force).sum();
    assert!((sum_ops - w).abs() <= 1e-9 * w, "shares {sum_ops} vs {w}");
    let out = Simulation::new(model).run();
    assert!(out.failure.is_none());
    let mut sum = 0.0;
    for j in 1..=12 {
        let gap = column(&out, &format!("gap_{j}"))[0];
        sum += column(&out, &format!("force_{j}"))[0];
        assert!((gap - G0).abs() <= 1e-12, "gap_{j} = {gap}");
    }
    println!("sum of forces {sum} N, weight {w} N, rel {:.2e}", sum / w - 1.0);
    assert!((sum - w).abs() <= 1e-9 * w);
}

fn assert_at_rest(out: &RunOutput, label: &str) {
    let mut dg: f64 = 0.0;
    for j in 1..=12 {
        let g = column(out, &format!("gap_{j}"));
        dg = dg.max(g.iter().map(|x| (x - g[0]).abs()).fold(0.0, f64::max));
    }
    let acc = max_abs(&column(out, "body_accel"));
    println!("{label}: max |gap - gap(0)| = {dg:.3e} m, max |body_accel| = {acc:.3e} m/s^2");
    assert!(dg < 1e-12, "{label}: gap drift {dg}");
    assert!(acc < 1e-9, "{label}: body accel {acc}");
}

/// Test 3a: A vehicle held at rest on the rigid approach stays exactly at rest for 1 s.
#[test]
fn parked_on_rigid_approach_stays_put() {
    let out = run(
        odu_guideway(100.0),
        odu_maglev(),
        constant_speed(-1000.0, 0.0),
        1.0,
        1e-3,
        1,
    );
    assert_at_rest(&out, "rigid approach");
    for g in 1..=12 {
        let gap = column(&out, &format!("gap_{g}"))[0];
        assert!((gap - G0).abs() <= 1e-12);
    }
}

/// Test 3b: Parked on span 1 (reference point at 13.5 m: magnets between 7.63 and 18.03 m), the
/// coupled static state stays put for 1 s; the initial mid-span deflection equals the full-FE
/// static deflection (`Guideway::static_solution`) under the magnet forces, up to modal
/// truncation (0.5%).
#[test]
fn parked_on_flexible_span_stays_put() {
    let start = 13.5;
    let v = odu_vehicle();
    let gw = odu_guideway(300.0);
    let model =
        Model::new(scenario(gw.clone(), constant_speed(start, 0.0), 1.0, 1e-3, 1e-3)).expect("model builds");
    let ops = model.operating_points.clone();
    let out = Simulation::new(model).run();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    assert_at_rest(&out, "flexible span");
    let mid = column(&out, "deflection_mid_1");
    let d_mid = max_abs_diff(&mid, &vec![mid[0]; mid.len()]);
    println!("mid-span 1 deflection {:.6e} m, drift {d_mid:.3e} m", mid[0]);
    assert!(d_mid < 1e-12);
    let g = Guideway::new(gw).expect("guideway");
    let x: Vec<f64> = (0..v.magnets.len()).map(|j| start + v.magnet_offset(j)).collect();
    let infl = |loads: &[(f64, f64)]| {
        let sol = g.static_solution(loads);
        g.static_deflection_at(&sol, ODU_L / 2.0)
    };
    let static_loads: Vec<(f64, f64)> = x.iter().zip(&ops).map(|(&x, o)| (x, o.static_force)).collect();
    let actual_loads: Vec<(f64, f64)> = x
        .iter()
        .enumerate()
        .map(|(j, &x)| (x, column(&out, &format!("force_{}", j + 1))[0]))
        .collect();
    let (w_static, w_actual) = (infl(&static_loads), infl(&actual_loads));
    println!(
        "FE static mid-span: {w_static:.6e} (static shares, rel {:.2e}), {w_actual:.6e} (equilibrium forces, rel {:.2e})",
        mid[0] / w_static - 1.0,
        mid[0] / w_actual - 1.0
    );
    assert!((mid[0] / w_static - 1.0).abs() < 5e-3);
    assert!((mid[0] / w_actual - 1.0).abs() < 5e-3);
}

/// Test 4: Crossing the rigid approach at 20 m/s for 2 s (reference point -1000 -> -960 m, never on
/// the guideway): a flat rigid surface excites nothing.
#[test]
fn moving_on_rigid_approach_stays_at_rest() {
    let out = run(
        odu_guideway(100.0),
        odu_maglev(),
        constant_speed(-1000.0, 20.0),
        2.0,
        1e-3,
        1,
    );
    assert_at_rest(&out, "moving on rigid approach");
    for j in 1..=12 {
        let g = column(&out, &format!("gap_{j}"));
        assert!(g.iter().all(|x| (x - G0).abs() <= 1e-12));
    }
}

/// Test 5: Vehicle modes: with the ODU gains the body heave/pitch/roll modes exist and the closed
/// loop is stable; with kp below I0/g0 each magnet's control stiffness `2 C I0 kp / g0^2` is
/// below the open-loop negative stiffness `2 C I0^2 / g0^3`, the net levitation stiffness is
/// negative and the vehicle is statically unstable (a real positive eigenvalue).
#[test]
fn vehicle_modes_and_stability() {
    let v = odu_vehicle();
    let mats = v.matrices().expect("matrices");
    let shares = static_shares(&v, &mats).expect("shares");
    let lev = odu_levitation(ForceLaw::Nonlinear);
    let ops: Vec<_> = shares.iter().map(|&f| lev.operating_point(f)).collect();
    let modes = vehicle_modes(&v, &mats, &ops);
    for name in ["heave", "pitch", "roll"] {
        let m = modes
            .modes
            .iter()
            .find(|m| m.label == name)
            .unwrap_or_else(|| panic!("no {name} mode: {:?}", modes.modes));
        println!("{name}: {:.3} Hz", m.frequency_hz);
    }
    println!("ODU gains: max real part {:.4}", modes.max_real_part);
    assert!(modes.stable && modes.max_real_part < 0.0);

    let i0_min = ops.iter().map(|o| o.bias_current).fold(f64::INFINITY, f64::min);
    let mut weak = lev;
    weak.proportional_gain = 0.5 * i0_min / G0;
    let ops_w: Vec<_> = shares.iter().map(|&f| weak.operating_point(f)).collect();
    for o in &ops_w {
        let c = weak.magnet_constant;
        let kc = 2.0 * c * o.bias_current * weak.proportional_gain / (G0 * G0);
        let kn = 2.0 * c * o.bias_current * o.bias_current / (G0 * G0 * G0);
        assert!(kc < kn && o.stiffness < 0.0);
        assert!((o.stiffness - (kc - kn)).abs() <= 1e-9 * kn);
    }
    let mw = vehicle_modes(&v, &mats, &ops_w);
    println!("kp = I0/(2 g0): max real part {:.4}", mw.max_real_part);
    assert!(!mw.stable && mw.max_real_part > 0.0);
}

/// Errors (max norm over samples every 1e-3 s) of `gap_1` and `body_accel` at dt = 1e-3,
/// 5e-4, 2.5e-4 against dt = 6.25e-5 (same retained modes, so only time-integration error is
/// left), and the observed orders between successive levels.
fn step_orders(motion: SpeedProfile, duration: f64) -> Vec<(&'static str, [f64; 3], [f64; 2])> {
    let make = |dt: f64| {
        // Samples every 1e-3 s at every dt (1e-3 / dt is a power of two).
        let every = (1e-3 / dt).round() as usize;
        assert_eq!(dt * every as f64, 1e-3);
        run(odu_guideway(100.0), odu_maglev(), motion, duration, dt, every)
    };
    let reference = make(6.25e-5);
    let outs: Vec<RunOutput> = [1e-3, 5e-4, 2.5e-4].iter().map(|&dt| make(dt)).collect();
    ["gap_1", "body_accel"]
        .into_iter()
        .map(|ch| {
            let r = column(&reference, ch);
            let e: Vec<f64> = outs.iter().map(|o| max_abs_diff(&column(o, ch), &r)).collect();
            let p = [observed_order(e[0], e[1], 2.0), observed_order(e[1], e[2], 2.0)];
            println!("{ch}: errors {e:?}, observed orders {:.3} {:.3}", p[0], p[1]);
            (ch, [e[0], e[1], e[2]], p)
        })
        .collect()
}

/// Test 6a: Time-step convergence of the ODU vehicle moving on the 3 x 27 m continuous guideway:
/// starts levitated at rest over span 1 (reference point 13.5 m), speed ramped linearly from 0
/// to 20 m/s over 0.5 s (speed continuous), 1.5 s (reference point ends at 38.5 m, all magnets
/// stay on the guideway). The solution is smooth, so Newmark's average-acceleration rule must
/// show its second order (Newmark 1959; Hughes 2000 §9.1): observed order in [1.7, 2.3].
#[test]
fn time_step_convergence_on_guideway() {
    let motion = SpeedProfile {
        start: 13.5,
        speed: 20.0,
        hold_time: 0.0,
        ramp_time: 0.5,
    };
    for (ch, _, p) in step_orders(motion, 1.5) {
        for p in p {
            assert!((1.7..=2.3).contains(&p), "{ch}: order {p}");
        }
    }
}

/// Test 6b: The same vehicle crossing from the rigid approach onto the guideway (reference point
/// from -4.99 m, so each magnet reaches x = 0 at a multiple of 1e-3 s; same 0.5 s speed ramp;
/// 1.5 s). A magnet entering after the beam is loaded meets a slope discontinuity (flat
/// approach, rotated beam end), so its gap rate jumps by `v w'(0)` and, through the derivative
/// gain, its force jumps. The trapezoidal rule integrates a force jump at a step boundary with
/// an O(dt) error (it averages the left-limit acceleration into the step), so only first-order
/// convergence is asserted here (observed order >= 0.8, and the error must fall).
#[test]
fn time_step_convergence_crossing_onto_guideway() {
    let motion = SpeedProfile {
        start: -4.99,
        speed: 20.0,
        hold_time: 0.0,
        ramp_time: 0.5,
    };
    for (ch, e, p) in step_orders(motion, 1.5) {
        assert!(e[0] > e[1] && e[1] > e[2], "{ch}: errors {e:?}");
        for p in p {
            assert!(p >= 0.8, "{ch}: order {p}");
        }
    }
}
