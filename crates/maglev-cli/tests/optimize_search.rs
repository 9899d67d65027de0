//! The search of `maglev optimize` on analytic objectives: the same code that drives the
//! scenario objective ([`maglev_cli::optimize::search::minimize`]), with known optima.

use maglev_cli::optimize::search::{best, minimize, Bounds, Method, Score, Search};

fn rosenbrock(x: &[f64]) -> f64 {
    (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)
}

fn search(method: Method, budget: usize, start: Vec<f64>, bounds: Vec<Bounds>) -> Search {
    Search {
        bounds,
        start,
        method,
        budget,
        seed: 7,
    }
}

fn unconstrained(f: fn(&[f64]) -> f64) -> impl FnMut(&[Vec<f64>]) -> anyhow::Result<Vec<Score>> {
    move |batch| {
        Ok(batch
            .iter()
            .map(|x| Score {
                objective: Some(f(x)),
                violation: 0.0,
            })
            .collect())
    }
}

/// Nelder-Mead finds Rosenbrock's minimum (1, 1) from the classic start (-1.2, 1) to 1e-6.
#[test]
fn nelder_mead_minimises_rosenbrock_to_1e_6() {
    let b = Bounds {
        lo: -2.0,
        hi: 2.0,
        log: false,
    };
    let s = search(Method::NelderMead, 3000, vec![-1.2, 1.0], vec![b; 2]);
    let log = minimize(&s, unconstrained(rosenbrock)).unwrap();
    let x = &best(&log).unwrap().values;
    assert!(
        (x[0] - 1.0).abs() < 1e-6 && (x[1] - 1.0).abs() < 1e-6,
        "{x:?} after {} evaluations",
        log.len()
    );
    assert!(log.len() <= 3000);
}

/// On a log scale too: the minimum of (ln x - ln 3)^2 + (ln y - ln 0.02)^2 over decades.
#[test]
fn log_scaled_parameters_reach_their_optimum() {
    let b = Bounds {
        lo: 1e-3,
        hi: 1e3,
        log: true,
    };
    let f = |x: &[f64]| (x[0].ln() - 3f64.ln()).powi(2) + (x[1].ln() - 0.02f64.ln()).powi(2);
    let s = search(Method::NelderMead, 500, vec![1.0, 1.0], vec![b; 2]);
    let log = minimize(&s, unconstrained(f)).unwrap();
    let x = &best(&log).unwrap().values;
    assert!(
        (x[0] / 3.0 - 1.0).abs() < 1e-6 && (x[1] / 0.02 - 1.0).abs() < 1e-6,
        "{x:?}"
    );
}

/// The particle swarm finds the global minimum of a function with many local ones
/// (Rastrigin's in 2-D: minimum 0 at the origin, local minima at every integer point).
#[test]
fn particle_swarm_finds_a_global_minimum() {
    let b = Bounds {
        lo: -5.12,
        hi: 5.12,
        log: false,
    };
    let f = |x: &[f64]| {
        20.0 + x
            .iter()
            .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
            .sum::<f64>()
    };
    let s = search(Method::ParticleSwarm, 2000, vec![3.0, -3.0], vec![b; 2]);
    let log = minimize(&s, unconstrained(f)).unwrap();
    let x = &best(&log).unwrap().values;
    assert!(x[0].abs() < 0.05 && x[1].abs() < 0.05, "{x:?}");
}

/// A constrained problem whose optimum lies on the constraint: minimise (x-2)^2 + (y-1)^2
/// subject to x + y <= 1, optimum (1, 0) on the line x + y = 1; scored as the command scores
/// it (violation relative to the limit), found within 2 % by both methods.
#[test]
fn the_optimum_on_a_constraint_is_found_within_2_percent() {
    let b = Bounds {
        lo: -3.0,
        hi: 3.0,
        log: false,
    };
    for method in [Method::NelderMead, Method::ParticleSwarm] {
        let s = search(method, 1500, vec![-1.0, -1.0], vec![b; 2]);
        let log = minimize(&s, |batch| {
            Ok(batch
                .iter()
                .map(|x| Score {
                    objective: Some((x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2)),
                    violation: (x[0] + x[1] - 1.0).max(0.0),
                })
                .collect())
        })
        .unwrap();
        let e = best(&log).unwrap();
        assert!(e.score.feasible());
        let x = &e.values;
        // Within 2 % of the range (6) of (1, 0), on the constraint, and the objective within
        // 2 % of its constrained minimum 2.
        let d = ((x[0] - 1.0).powi(2) + x[1].powi(2)).sqrt();
        assert!(d < 0.02 * 6.0, "{method:?}: {x:?}");
        assert!((x[0] + x[1] - 1.0).abs() < 0.02, "{method:?}: {x:?}");
        assert!(
            (e.score.objective.unwrap() / 2.0 - 1.0).abs() < 0.02,
            "{method:?}: {:?}",
            e.score
        );
    }
}

/// With no feasible point, the best is the least infeasible; every feasible point beats it.
#[test]
fn infeasible_points_are_ranked_by_violation() {
    let b = Bounds {
        lo: 0.0,
        hi: 1.0,
        log: false,
    };
    let s = search(Method::NelderMead, 200, vec![0.5], vec![b]);
    // x >= 2 cannot hold on [0, 1]; the least violation is at x = 1.
    let log = minimize(&s, |batch| {
        Ok(batch
            .iter()
            .map(|x| Score {
                objective: Some(-x[0]),
                violation: (2.0 - x[0]) / 2.0,
            })
            .collect())
    })
    .unwrap();
    let e = best(&log).unwrap();
    assert!(!e.score.feasible());
    assert!((e.values[0] - 1.0).abs() < 1e-6, "{:?}", e.values);
}

/// The same seed gives the same evaluations; another seed other ones.
#[test]
fn the_swarm_is_deterministic_for_a_seed() {
    let b = Bounds {
        lo: -2.0,
        hi: 2.0,
        log: false,
    };
    let run = |seed| {
        let mut s = search(Method::ParticleSwarm, 120, vec![0.0, 0.0], vec![b; 2]);
        s.seed = seed;
        minimize(&s, unconstrained(rosenbrock)).unwrap()
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
}
