//! The search: a minimiser over a box of parameters, driving argmin's Nelder-Mead simplex or
//! particle swarm, for any objective that scores a batch of points ([`minimize`]). The
//! scenario objective of `maglev optimize` is one such objective; an analytic function is
//! another (the tests minimise Rosenbrock's through this very code).
//!
//! The solvers work in the unit cube: parameter `i` at `u` in [0, 1] has the value
//! `lo + u (hi - lo)`, or `lo (hi/lo)^u` on a log scale. The swarm keeps its particles in the
//! cube; the simplex moves freely in `z` with `u = (1 - cos(pi z)) / 2` (a fold: every `z` is
//! a point of the cube, a bound is reached smoothly and no vertex is ever outside). Points are
//! ranked by Deb's feasibility rules, made one number for the solvers ([`Score::cost`]): a
//! feasible point by its objective, an infeasible one after every feasible point, by its total
//! violation. Points are taken on a grid of 2^-30 of each range ([`RESOLUTION`]);
//! every distinct point is evaluated once (a point met again is looked up), and no more than
//! the budget: when it is spent, the solvers see every new point as infinitely bad and stop
//! at their iteration limit.

use anyhow::{bail, Result};
use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use std::cell::RefCell;
use std::collections::HashMap;

/// Added to the cost of an infeasible point so that it ranks after every feasible one.
pub const INFEASIBLE: f64 = 1e30;

/// Violation given to a point whose evaluation failed (a run that lost levitation, an invalid
/// scenario): more than any measured violation, so such points rank last.
pub const FAILED_VIOLATION: f64 = 1e6;

/// The bounds of one parameter, in its unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound (above `lo`).
    pub hi: f64,
    /// Searched on a log scale (needs `lo > 0`).
    pub log: bool,
}

impl Bounds {
    /// The value at `u` in [0, 1] (clamped).
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let v = if self.log {
            self.lo * (self.hi / self.lo).powf(u)
        } else {
            self.lo + u * (self.hi - self.lo)
        };
        // Exactly the bounds at the ends, whatever the rounding.
        match u {
            0.0 => self.lo,
            1.0 => self.hi,
            _ => v.clamp(self.lo, self.hi),
        }
    }

    /// Where `v` lies in [0, 1] (clamped to the bounds).
    pub fn unit(&self, v: f64) -> f64 {
        let v = v.clamp(self.lo, self.hi);
        let u = if self.log {
            (v / self.lo).ln() / (self.hi / self.lo).ln()
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        u.clamp(0.0, 1.0)
    }
}

/// The searching method.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// argmin's Nelder-Mead simplex from the starting point: few evaluations for a smooth
    /// objective of a few parameters; a local method.
    NelderMead,
    /// argmin's particle swarm over the whole box (seeded): global, for rough objectives;
    /// needs more evaluations.
    ParticleSwarm,
}

/// How good a point is: its objective, and the total relative violation of its constraints
/// (0 when feasible).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// The objective (to minimise); `None` when it could not be measured.
    pub objective: Option<f64>,
    /// Total violation of the constraints (relative to each limit); 0 when feasible,
    /// [`FAILED_VIOLATION`] when the point could not be evaluated.
    pub violation: f64,
}

impl Score {
    /// A point that could not be evaluated.
    pub fn failed() -> Self {
        Self {
            objective: None,
            violation: FAILED_VIOLATION,
        }
    }

    /// Whether every constraint holds and the objective was measured.
    pub fn feasible(&self) -> bool {
        self.violation == 0.0 && self.objective.is_some_and(f64::is_finite)
    }

    /// The one number the solvers compare (Deb's rules): the objective of a feasible point;
    /// [`INFEASIBLE`] `* (1 + violation)` for an infeasible one.
    pub fn cost(&self) -> f64 {
        match self.objective {
            Some(f) if self.feasible() => f,
            _ => INFEASIBLE * (1.0 + self.violation.clamp(0.0, FAILED_VIOLATION)),
        }
    }
}

/// One evaluation: the parameter values and their score.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Parameter values, in their units.
    pub values: Vec<f64>,
    /// The score.
    pub score: Score,
}

/// What the search needs besides the objective.
#[derive(Debug, Clone)]
pub struct Search {
    /// Bounds of every parameter.
    pub bounds: Vec<Bounds>,
    /// The starting point (values; clamped to the bounds): evaluation 0, and the first vertex
    /// of the Nelder-Mead simplex.
    pub start: Vec<f64>,
    /// The method.
    pub method: Method,
    /// Most evaluations (at least 1).
    pub budget: usize,
    /// Seed of the particle swarm's random numbers.
    pub seed: u64,
}

/// Particles of the swarm for `n` parameters and a budget: 10 + 2n, no more than half the
/// budget (so that the swarm moves at least once), at least 2.
pub fn particles(n: usize, budget: usize) -> usize {
    (10 + 2 * n).min(budget / 2).max(2)
}

/// Resolution of the search in the unit cube: 2^-30 of each range (about 1e-9).
pub const RESOLUTION: f64 = 1.0 / (1u64 << 30) as f64;

/// `u` on the grid of [`RESOLUTION`], so that a converging simplex meets the points it has
/// seen instead of spending the budget on differences of a few ulps.
fn snap(u: f64) -> f64 {
    (u / RESOLUTION).round() * RESOLUTION
}

/// The evaluations so far and the budget.
struct Book<E> {
    evaluate: E,
    bounds: Vec<Bounds>,
    budget: usize,
    log: Vec<Evaluation>,
    seen: HashMap<Vec<u64>, f64>,
    error: Option<anyhow::Error>,
    /// The starting point in the cube and its values, taken as given (not snapped).
    start: (Vec<f64>, Vec<f64>),
}

impl<E: FnMut(&[Vec<f64>]) -> Result<Vec<Score>>> Book<E> {
    /// Costs of the unit points `us`, evaluating those not seen yet (in order, while the
    /// budget lasts; the others cost `+inf`).
    fn costs(&mut self, us: &[&Vec<f64>]) -> Vec<f64> {
        let values: Vec<Vec<f64>> = us
            .iter()
            .map(|u| {
                if **u == self.start.0 {
                    return self.start.1.clone();
                }
                u.iter()
                    .zip(&self.bounds)
                    .map(|(&x, b)| b.value(snap(x)))
                    .collect()
            })
            .collect();
        let keys: Vec<Vec<u64>> = values
            .iter()
            .map(|v| v.iter().map(|x| x.to_bits()).collect())
            .collect();
        let mut fresh: Vec<usize> = Vec::new();
        for (i, k) in keys.iter().enumerate() {
            let known = self.seen.contains_key(k) || fresh.iter().any(|&j| keys[j] == *k);
            if !known && self.log.len() + fresh.len() < self.budget {
                fresh.push(i);
            }
        }
        if !fresh.is_empty() && self.error.is_none() {
            let batch: Vec<Vec<f64>> = fresh.iter().map(|&i| values[i].clone()).collect();
            match (self.evaluate)(&batch) {
                Ok(scores) => {
                    for (v, s) in batch.into_iter().zip(scores) {
                        self.seen
                            .insert(v.iter().map(|x| x.to_bits()).collect(), s.cost());
                        self.log.push(Evaluation { values: v, score: s });
                    }
                }
                Err(e) => self.error = Some(e),
            }
        }
        keys.iter()
            .map(|k| self.seen.get(k).copied().unwrap_or(f64::INFINITY))
            .collect()
    }

    fn spent(&self) -> bool {
        self.log.len() >= self.budget || self.error.is_some()
    }
}

/// The objective as argmin sees it: points to costs; with `fold`, a point `z` is the point
/// `(1 - cos(pi z)) / 2` of the unit cube ([`fold`]), else a point of the cube.
struct Cost<'a, E> {
    book: &'a RefCell<Book<E>>,
    fold: bool,
    /// The simplex's starting vertex `z`, which stands for the starting point exactly.
    z0: Vec<f64>,
}

/// The point of the unit cube of the simplex's `z`.
pub fn fold(z: f64) -> f64 {
    (1.0 - (std::f64::consts::PI * z).cos()) / 2.0
}

/// A `z` of the unit point `u` (in [0, 1]).
fn unfold(u: f64) -> f64 {
    (1.0 - 2.0 * u).clamp(-1.0, 1.0).acos() / std::f64::consts::PI
}

impl<E: FnMut(&[Vec<f64>]) -> Result<Vec<Score>>> CostFunction for Cost<'_, E> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.bulk_cost(std::slice::from_ref(p))?[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>>,
    {
        let us: Vec<Vec<f64>> = params
            .iter()
            .map(|p| {
                let p = p.borrow();
                if self.fold && *p == self.z0 {
                    self.book.borrow().start.0.clone()
                } else if self.fold {
                    p.iter().map(|&z| fold(z)).collect()
                } else {
                    p.clone()
                }
            })
            .collect();
        Ok(self.book.borrow_mut().costs(&us.iter().collect::<Vec<_>>()))
    }
}

/// Minimise over the box of `search`: `evaluate` scores a batch of points (parameter values,
/// in their units) and returns one [`Score`] per point, in order; a batch holds the points
/// that can be evaluated together (the swarm's generation, the simplex's first vertices).
/// Returns every evaluation in the order made, the first at the starting point; an error of
/// `evaluate` ends the search with that error.
pub fn minimize<E>(search: &Search, evaluate: E) -> Result<Vec<Evaluation>>
where
    E: FnMut(&[Vec<f64>]) -> Result<Vec<Score>>,
{
    let n = search.bounds.len();
    if n == 0 || search.start.len() != n {
        bail!("a search needs at least one parameter and a starting value for each");
    }
    if search.budget == 0 {
        bail!("--budget 0: at least one evaluation is needed");
    }
    let start: Vec<f64> = search
        .start
        .iter()
        .zip(&search.bounds)
        .map(|(&v, b)| b.unit(v))
        .collect();
    let start_values: Vec<f64> = search
        .start
        .iter()
        .zip(&search.bounds)
        .map(|(&v, b)| v.clamp(b.lo, b.hi))
        .collect();
    let book = RefCell::new(Book {
        evaluate,
        bounds: search.bounds.clone(),
        budget: search.budget,
        log: Vec::new(),
        seen: HashMap::new(),
        error: None,
        start: (start.clone(), start_values),
    });
    match search.method {
        Method::NelderMead => {
            // The starting point and a step of a quarter in z along each axis (inward at a
            // bound), evaluated in one batch so that they run together.
            let z0: Vec<f64> = start.iter().map(|&u| unfold(u)).collect();
            let simplex = simplex_around(&z0, 0.25);
            let mut units: Vec<Vec<f64>> = simplex
                .iter()
                .map(|z| z.iter().map(|&x| fold(x)).collect())
                .collect();
            units[0] = start.clone();
            book.borrow_mut().costs(&units.iter().collect::<Vec<_>>());
            let mut exact = Some(z0);
            let mut simplex = simplex;
            let mut least = f64::INFINITY;
            // Restarted from the best point on a smaller simplex for as long as a restart
            // improves on it (a simplex can stall, on a constraint above all).
            while !book.borrow().spent() {
                let solver = NelderMead::new(simplex).with_sd_tolerance(f64::MIN_POSITIVE)?;
                let max_iters = search.budget as u64;
                run_until_spent(&book, exact.take(), |cost| {
                    Executor::new(cost, solver)
                        .configure(|s| s.max_iters(max_iters))
                        .run()
                        .map(|r| r.state().get_termination_status().clone())
                })?;
                let b = book.borrow();
                let Some(e) = best(&b.log) else { break };
                if e.score.cost() >= least {
                    break;
                }
                least = e.score.cost();
                let z: Vec<f64> = e
                    .values
                    .iter()
                    .zip(&search.bounds)
                    .map(|(&v, bd)| unfold(bd.unit(v)))
                    .collect();
                simplex = simplex_around(&z, 0.05);
            }
        }
        Method::ParticleSwarm => {
            book.borrow_mut().costs(&[&start]);
            let np = particles(n, search.budget);
            let rounds = (search.budget.saturating_sub(1) / np).max(1) as u64;
            if !book.borrow().spent() {
                let solver = ParticleSwarm::new((vec![0.0; n], vec![1.0; n]), np)
                    .with_rng_generator(rand::rngs::StdRng::seed_from_u64(search.seed));
                run_until_spent(&book, None, |cost| {
                    Executor::new(cost, solver)
                        .configure(|s| s.max_iters(rounds))
                        .run()
                        .map(|r| r.state().get_termination_status().clone())
                })?;
            }
        }
    }
    let book = book.into_inner();
    if let Some(e) = book.error {
        return Err(e);
    }
    Ok(book.log)
}

/// A simplex of `z` and a step of `step` along each axis (inward beyond 1).
fn simplex_around(z: &[f64], step: f64) -> Vec<Vec<f64>> {
    let mut simplex = vec![z.to_vec()];
    for i in 0..z.len() {
        let mut v = z.to_vec();
        v[i] += if z[i] + step <= 1.0 { step } else { -step };
        simplex.push(v);
    }
    simplex
}

/// Run a solver on the book's cost; an error of the solver itself is a bug of the search.
fn run_until_spent<'a, E, R>(book: &'a RefCell<Book<E>>, z0: Option<Vec<f64>>, run: R) -> Result<()>
where
    E: FnMut(&[Vec<f64>]) -> Result<Vec<Score>>,
    R: FnOnce(Cost<'a, E>) -> Result<argmin::core::TerminationStatus, Error>,
{
    let fold = z0.is_some();
    run(Cost {
        book,
        fold,
        z0: z0.unwrap_or_default(),
    })
    .map(|_| ())
    .map_err(|e| anyhow::anyhow!("the search stopped: {e}"))
}

/// The best evaluation: least [`Score::cost`], the earliest of equals.
pub fn best(log: &[Evaluation]) -> Option<&Evaluation> {
    log.iter()
        .reduce(|a, b| if b.score.cost() < a.score.cost() { b } else { a })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_and_value_are_inverse_on_both_scales() {
        for log in [false, true] {
            let b = Bounds {
                lo: 0.01,
                hi: 10.0,
                log,
            };
            for u in [0.0, 0.1, 0.5, 0.9, 1.0] {
                assert!((b.unit(b.value(u)) - u).abs() < 1e-12, "{log} {u}");
            }
            assert_eq!(b.value(0.0), 0.01);
            assert_eq!(b.value(1.0), 10.0);
            assert_eq!(b.value(-3.0), 0.01);
        }
        let b = Bounds {
            lo: 1.0,
            hi: 100.0,
            log: true,
        };
        assert!((b.value(0.5) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn infeasible_ranks_after_feasible_and_by_violation() {
        let ok = Score {
            objective: Some(1e9),
            violation: 0.0,
        };
        let a = Score {
            objective: Some(-1e9),
            violation: 0.1,
        };
        let b = Score {
            objective: Some(-1e9),
            violation: 0.2,
        };
        assert!(ok.cost() < a.cost() && a.cost() < b.cost() && b.cost() < Score::failed().cost());
    }

    #[test]
    fn the_budget_is_never_exceeded() {
        for method in [Method::NelderMead, Method::ParticleSwarm] {
            let search = Search {
                bounds: vec![
                    Bounds {
                        lo: -1.0,
                        hi: 1.0,
                        log: false
                    };
                    3
                ],
                start: vec![0.5; 3],
                method,
                budget: 37,
                seed: 1,
            };
            let mut calls = 0;
            let log = minimize(&search, |b| {
                calls += b.len();
                Ok(b.iter()
                    .map(|x| Score {
                        objective: Some(x.iter().map(|v| v * v).sum()),
                        violation: 0.0,
                    })
                    .collect())
            })
            .unwrap();
            assert_eq!(calls, log.len());
            assert!(log.len() <= 37 && log.len() > 20, "{method:?}: {}", log.len());
            assert_eq!(log[0].values, vec![0.5; 3]);
        }
    }
}
