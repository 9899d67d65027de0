//! Convergence studies of the guideway engine: observed orders of accuracy.
//!
//! - Time step: Newmark's average-acceleration rule (trapezoidal rule) is second-order
//!   accurate (N.M. Newmark, "A method of computation for structural dynamics", J. Eng. Mech.
//!   Div. ASCE 85 (1959); T.J.R. Hughes, *The Finite Element Method*, 2000, §9.1; notes B1
//!   "Newmark average-acceleration period error is about (omega dt)^2/12").
//! - Mesh: cubic Hermite Euler-Bernoulli elements with consistent mass converge on natural
//!   frequencies as O(h^4) (eigenvalue error O(h^(2(k+1-m))) with k = 3, m = 2: Strang & Fix,
//!   *An Analysis of the Finite Element Method*, 1973, §6.3).
//!
//! Errors in the time-step studies are measured against the library itself at a much finer
//! step on the same retained modes, so that modal truncation and mesh error cancel and only
//! the time-integration error is left. The retained modes are limited to those that the
//! coarsest step resolves (omega_max dt <= 0.4), so that every mode is in the asymptotic range.

mod common;

use common::*;
use maglev_core::guideway::Guideway;
use maglev_core::simulation::RunOutput;
use maglev_core::vehicle::{PointForce, SprungMass, Vehicle};

/// Run the same scenario at steps dt0, dt0/2, dt0/4 and dt0/64, recorded every dt0; return the
/// max-norm errors of `channels` against the finest run, per level.
fn step_study(
    mut make: impl FnMut(f64, usize) -> RunOutput,
    dt0: f64,
    channels: &[&str],
) -> Vec<(String, [f64; 3])> {
    let fine = make(dt0 / 64.0, 64);
    let runs: Vec<RunOutput> = [1usize, 2, 4].iter().map(|&k| make(dt0 / k as f64, k)).collect();
    channels
        .iter()
        .map(|ch| {
            let reference = column(&fine, ch);
            let mut e = [0.0; 3];
            for (i, r) in runs.iter().enumerate() {
                let c = column(r, ch);
                assert_eq!(c.len(), reference.len(), "{ch}: rows differ between step levels");
                e[i] = max_abs_diff(&c, &reference) / max_abs(&reference);
            }
            (ch.to_string(), e)
        })
        .collect()
}

fn check_orders(label: &str, results: &[(String, [f64; 3])]) {
    for (ch, e) in results {
        let p1 = observed_order(e[0], e[1], 2.0);
        let p2 = observed_order(e[1], e[2], 2.0);
        println!(
            "{label}, {ch}: rel. max errors {:.3e} / {:.3e} / {:.3e} at dt0, dt0/2, dt0/4; observed orders {p1:.3}, {p2:.3}",
            e[0], e[1], e[2]
        );
        for p in [p1, p2] {
            assert!(
                (1.8..=2.2).contains(&p),
                "{label}, {ch}: observed order {p:.3} not in [1.8, 2.2]"
            );
        }
    }
}

/// Time-step convergence of a constant force crossing a simply supported ODU span at
/// alpha = 0.5 (notes B1), undamped, 3 retained modes, over the crossing and one first-mode
/// period of free vibration. Mid-span deflection errors at dt0 = T1/400, dt0/2, dt0/4 against
/// dt0/64: observed order in [1.8, 2.2] (Newmark average acceleration is 2nd order).
#[test]
fn time_step_convergence_moving_force() {
    let s = odu_section();
    let f1 = ss_frequency(&s, ODU_L, 1);
    let t1 = 1.0 / f1;
    let v = 0.5 * 2.0 * f1 * ODU_L;
    let fmax = 0.5 * (ss_frequency(&s, ODU_L, 3) + ss_frequency(&s, ODU_L, 4));
    let spec = ss_span(s, ODU_L, 12, fmax, 0.0);
    let freqs = Guideway::new(spec.clone()).unwrap().frequencies_hz();
    assert_eq!(freqs.len(), 3);
    let dt0 = t1 / 400.0;
    println!(
        "omega_max dt0 = {:.3}",
        2.0 * std::f64::consts::PI * freqs[2] * dt0
    );
    let duration = (ODU_L / v + t1) / dt0;
    let duration = duration.round() * dt0;
    let results = step_study(
        |dt, every| {
            run(
                spec.clone(),
                Vehicle::MovingForce(vec![PointForce {
                    offset: 0.0,
                    force: 1.0e5,
                }]),
                constant_speed(0.0, v),
                duration,
                dt,
                every,
            )
        },
        dt0,
        &["deflection_mid_1"],
    );
    check_orders("moving force, alpha = 0.5", &results);
}

/// Time-step convergence of a damped sprung mass (5750 kg, 1.595e6 N/m, 1.9e4 N s/m; the
/// Biggs / Yang & Yau quarter car of `verification.rs`) crossing a simply supported ODU span at
/// 20 m/s, 2 % guideway damping, 3 retained modes. Errors of the mid-span deflection and of the
/// body acceleration at dt0 = 1e-3 s, dt0/2, dt0/4 against dt0/64: observed order in [1.8, 2.2].
#[test]
fn time_step_convergence_sprung_mass() {
    let s = odu_section();
    let fmax = 0.5 * (ss_frequency(&s, ODU_L, 3) + ss_frequency(&s, ODU_L, 4));
    let spec = ss_span(s, ODU_L, 12, fmax, 0.02);
    let freqs = Guideway::new(spec.clone()).unwrap().frequencies_hz();
    assert_eq!(freqs.len(), 3);
    let dt0 = 1e-3;
    println!(
        "omega_max dt0 = {:.3}",
        2.0 * std::f64::consts::PI * freqs[2] * dt0
    );
    let v = 20.0;
    let duration = (ODU_L / v / dt0).floor() * dt0;
    let results = step_study(
        |dt, every| {
            run(
                spec.clone(),
                Vehicle::SprungMass(SprungMass {
                    mass: 5750.0,
                    stiffness: 1.595e6,
                    damping: 1.9e4,
                }),
                constant_speed(0.0, v),
                duration,
                dt,
                every,
            )
        },
        dt0,
        &["deflection_mid_1", "body_accel"],
    );
    check_orders("sprung mass, 20 m/s", &results);
}

/// Mesh convergence of the simply supported span's frequencies, modes 3-5, at 4, 8 and 16
/// elements, against the closed form `f_n = (n pi / L)^2 sqrt(EI / mu) / (2 pi)`: the error of
/// Hermite cubic elements with consistent mass is O(h^4); observed order > 3.5 on each halving
/// of h (printed; 32 elements are printed as well).
#[test]
fn mesh_convergence_of_frequencies() {
    let s = odu_section();
    let meshes = [4usize, 8, 16, 32];
    let errors: Vec<Vec<f64>> = meshes
        .iter()
        .map(|&ne| {
            let f = Guideway::new(ss_span(s, ODU_L, ne, 1e6, 0.0))
                .unwrap()
                .frequencies_hz();
            (3..=5)
                .map(|n| f[n - 1] / ss_frequency(&s, ODU_L, n) - 1.0)
                .collect()
        })
        .collect();
    for (k, n) in (3..=5).enumerate() {
        let e: Vec<f64> = errors.iter().map(|e| e[k]).collect();
        let orders: Vec<f64> = e.windows(2).map(|w| observed_order(w[0], w[1], 2.0)).collect();
        println!(
            "mode {n}: rel. errors {:.3e} (4 el) {:.3e} (8) {:.3e} (16) {:.3e} (32); observed orders {:.3} {:.3} {:.3}",
            e[0], e[1], e[2], e[3], orders[0], orders[1], orders[2]
        );
        assert!(
            e.iter().all(|&x| x > 0.0),
            "mode {n}: FE frequencies must be upper bounds: {e:?}"
        );
        for (i, &p) in orders.iter().take(2).enumerate() {
            assert!(
                p > 3.5,
                "mode {n}: observed order {p:.3} between {} and {} elements",
                meshes[i],
                meshes[i + 1]
            );
        }
    }
}
