//! The least-squares fit: Levenberg-Marquardt (crate `levenberg-marquardt`) on the weighted
//! relative residuals `(model_i - target_i) / target_i * w_i`, over parameters scaled to their
//! bounds and kept inside them, with a central finite-difference Jacobian whose perturbed points
//! run in parallel; and the identifiability of each parameter from the SVD of that Jacobian.
//!
//! Bounds: each parameter's bound-scaled coordinate `t = (p - LO) / (HI - LO)` is
//! `t = (sin u + 1) / 2` of an unbounded `u` that the solver moves (the MINUIT transform), so
//! every trial point lies within `[LO, HI]`.

use super::params::Param;
use super::targets::{Setup, Target};
use anyhow::{anyhow, Result};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use std::cell::RefCell;

/// A singular value at most this fraction of the largest marks a near-null direction.
pub const NULL_RATIO: f64 = 1e-6;
/// A parameter whose squared share in the near-null directions exceeds this is not identifiable.
pub const NULL_SHARE: f64 = 0.01;

/// One evaluation of the fit (a point the solver tried).
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Bound-scaled coordinates, one per parameter.
    pub t: Vec<f64>,
    /// Model values, one per target.
    pub values: Vec<f64>,
    /// Weighted relative residuals, one per target.
    pub residuals: Vec<f64>,
    /// `sum of residuals^2 / 2`.
    pub cost: f64,
}

/// What the fit evaluates.
pub struct Fit<'a> {
    /// Scenario and overrides.
    pub setup: &'a Setup,
    /// Fitted parameters.
    pub params: &'a [Param],
    /// Targets.
    pub targets: &'a [Target],
    /// Threads for the Jacobian's perturbed points.
    pub pool: &'a rayon::ThreadPool,
    /// Relative finite-difference step.
    pub step: f64,
}

impl Fit<'_> {
    /// `--set` strings at `t`.
    pub fn sets(&self, t: &[f64]) -> Vec<String> {
        self.params.iter().zip(t).flat_map(|(p, &t)| p.sets(t)).collect()
    }

    /// Model values at `t`.
    pub fn values(&self, t: &[f64], known: bool) -> Result<Vec<f64>> {
        let at = self.sets(t);
        self.setup
            .evaluate(&at, self.targets, known)
            .map_err(|e| match format!("{e:#}") {
                m if m.starts_with("--target ") => e,
                m => anyhow!("the point {} cannot be evaluated: {m}", at.join(", ")),
            })
    }

    /// Weighted relative residuals of `values`.
    pub fn residuals(&self, values: &[f64]) -> Vec<f64> {
        values
            .iter()
            .zip(self.targets)
            .map(|(v, t)| (v - t.value) / t.value * t.weight)
            .collect()
    }

    /// `d values / d t` (targets x parameters) at `t`, whose values are `values`: central
    /// differences with the step `step * max(|p|, 1e-3 (HI - LO))` of the first key, one-sided
    /// where a central step would leave the bounds; the perturbed points run on the pool and
    /// are assembled in order (the same matrix at any thread count).
    pub fn jacobian(&self, t: &[f64], values: &[f64]) -> Result<DMatrix<f64>> {
        let n = t.len();
        let mut points: Vec<(usize, f64)> = Vec::new();
        let mut steps = Vec::with_capacity(n);
        for (j, p) in self.params.iter().enumerate() {
            let b = &p.keys[0];
            let range = b.hi - b.lo;
            let h = self.step * (b.at(t[j]).abs() / range).max(1e-3);
            let (lo, hi) = match (t[j] - h >= 0.0, t[j] + h <= 1.0) {
                (true, true) => (t[j] - h, t[j] + h),
                (false, _) => (t[j], t[j] + h),
                (true, false) => (t[j] - h, t[j]),
            };
            for x in [lo, hi] {
                if x != t[j] {
                    points.push((j, x));
                }
            }
            steps.push((lo, hi));
        }
        let evals: Vec<Vec<f64>> = self.pool.install(|| {
            points
                .par_iter()
                .with_max_len(1)
                .map(|&(j, x)| {
                    let mut tt = t.to_vec();
                    tt[j] = x;
                    self.values(&tt, false)
                })
                .collect::<Result<_>>()
        })?;
        let mut jm = DMatrix::zeros(values.len(), n);
        let mut k = 0;
        for (j, &(lo, hi)) in steps.iter().enumerate() {
            let mut at = |x: f64| {
                if x == t[j] {
                    values.to_vec()
                } else {
                    k += 1;
                    evals[k - 1].clone()
                }
            };
            let (vl, vh) = (at(lo), at(hi));
            for i in 0..values.len() {
                jm[(i, j)] = (vh[i] - vl[i]) / (hi - lo);
            }
        }
        Ok(jm)
    }

    /// The residual Jacobian `d r / d t` from `d values / d t`.
    pub fn residual_jacobian(&self, jm: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(jm.nrows(), jm.ncols(), |i, j| {
            jm[(i, j)] * self.targets[i].weight / self.targets[i].value
        })
    }
}

/// `t` of `u`.
fn t_of(u: f64) -> f64 {
    (u.sin() + 1.0) / 2.0
}

/// `u` of `t` (in `[-pi/2, pi/2]`).
pub fn u_of(t: f64) -> f64 {
    (2.0 * t - 1.0).clamp(-1.0, 1.0).asin()
}

/// The least-squares problem the solver sees: residuals padded with zeros to at least as many
/// rows as parameters.
struct Problem<'a, 'b> {
    fit: &'b Fit<'a>,
    u: DVector<f64>,
    rows: usize,
    current: RefCell<Option<Evaluation>>,
    log: RefCell<Vec<Evaluation>>,
    error: RefCell<Option<anyhow::Error>>,
}

impl Problem<'_, '_> {
    fn t(&self) -> Vec<f64> {
        self.u.iter().map(|&u| t_of(u)).collect()
    }

    fn evaluate(&self) {
        let t = self.t();
        match self.fit.values(&t, false) {
            Ok(values) => {
                let residuals = self.fit.residuals(&values);
                let cost = residuals.iter().map(|r| r * r).sum::<f64>() / 2.0;
                let e = Evaluation {
                    t,
                    values,
                    residuals,
                    cost,
                };
                self.log.borrow_mut().push(e.clone());
                *self.current.borrow_mut() = Some(e);
            }
            Err(e) => {
                *self.current.borrow_mut() = None;
                self.error.borrow_mut().get_or_insert(e);
            }
        }
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
        self.evaluate();
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let cur = self.current.borrow();
        let e = cur.as_ref()?;
        let mut r = DVector::zeros(self.rows);
        r.rows_mut(0, e.residuals.len()).copy_from_slice(&e.residuals);
        Some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let cur = self.current.borrow();
        let e = cur.as_ref()?;
        let jm = match self.fit.jacobian(&e.t, &e.values) {
            Ok(j) => j,
            Err(err) => {
                self.error.borrow_mut().get_or_insert(err);
                return None;
            }
        };
        let jr = self.fit.residual_jacobian(&jm);
        let mut j = DMatrix::zeros(self.rows, self.u.len());
        for c in 0..self.u.len() {
            let dt_du = self.u[c].cos() / 2.0;
            for i in 0..jr.nrows() {
                j[(i, c)] = jr[(i, c)] * dt_du;
            }
        }
        Some(j)
    }
}

/// The solver's result.
pub struct Solution {
    /// The best point's bound-scaled coordinates.
    pub t: Vec<f64>,
    /// Every point the solver evaluated, in order (the first is the start).
    pub log: Vec<Evaluation>,
    /// Why the solver stopped.
    pub termination: String,
    /// Whether that counts as converged.
    pub converged: bool,
}

/// Minimise from `t0` with at most `max_evaluations` residual evaluations (about); an
/// evaluation that fails is an error.
pub fn solve(fit: &Fit, t0: &[f64], max_evaluations: usize) -> Result<Solution> {
    let n = t0.len();
    let u = DVector::from_iterator(n, t0.iter().map(|&t| u_of(t)));
    let problem = Problem {
        fit,
        u,
        rows: fit.targets.len().max(n),
        current: RefCell::new(None),
        log: RefCell::new(Vec::new()),
        error: RefCell::new(None),
    };
    problem.evaluate();
    if let Some(e) = problem.error.borrow_mut().take() {
        return Err(e);
    }
    let patience = max_evaluations.div_ceil(n + 1).max(1);
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(patience)
        .minimize(problem);
    if let Some(e) = problem.error.borrow_mut().take() {
        return Err(e);
    }
    let converged = report.termination.was_successful();
    let termination = format!("{:?}", report.termination);
    let log = problem.log.into_inner();
    // The solver leaves its best point set; take the best logged point (the same one).
    let best = log
        .iter()
        .min_by(|a, b| a.cost.total_cmp(&b.cost))
        .map(|e| e.t.clone())
        .expect("the start was evaluated");
    Ok(Solution {
        t: best,
        log,
        termination,
        converged,
    })
}

/// Identifiability of the parameters from the residual Jacobian `jr` (targets x parameters, in
/// bound-scaled coordinates).
#[derive(Debug, Clone)]
pub struct Identifiability {
    /// Singular values, descending (as many as parameters).
    pub singular_values: Vec<f64>,
    /// Each parameter's squared share in the near-null right singular directions.
    pub null_share: Vec<f64>,
    /// Each parameter's verdict.
    pub identifiable: Vec<bool>,
}

/// The SVD rule: the right singular vectors whose singular value is at most [`NULL_RATIO`] of
/// the largest (or all, when every one is zero) span the directions the targets do not see; a
/// parameter with more than [`NULL_SHARE`] of its unit vector in them is not identifiable.
pub fn identify(jr: &DMatrix<f64>) -> Identifiability {
    let n = jr.ncols();
    let mut padded = DMatrix::zeros(jr.nrows().max(n), n);
    padded.view_mut((0, 0), (jr.nrows(), n)).copy_from(jr);
    let svd = padded.svd(false, true);
    let v_t = svd.v_t.expect("asked for V");
    let s = &svd.singular_values;
    let max = s.iter().copied().fold(0.0, f64::max);
    let mut null_share = vec![0.0; n];
    for (k, &sk) in s.iter().enumerate() {
        if max == 0.0 || sk <= NULL_RATIO * max || !sk.is_finite() {
            for (j, share) in null_share.iter_mut().enumerate() {
                *share += v_t[(k, j)].powi(2);
            }
        }
    }
    let mut singular_values: Vec<f64> = s.iter().copied().collect();
    singular_values.sort_by(|a, b| b.total_cmp(a));
    Identifiability {
        singular_values,
        identifiable: null_share.iter().map(|&s| s <= NULL_SHARE).collect(),
        null_share,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_round_trips_inside_the_bounds() {
        for t in [0.0, 0.1, 0.5, 0.9, 1.0] {
            assert!((t_of(u_of(t)) - t).abs() < 1e-15);
        }
        for u in [-10.0, -1.0, 0.3, 7.0] {
            assert!((0.0..=1.0).contains(&t_of(u)));
        }
    }

    #[test]
    fn a_zero_column_and_a_degenerate_pair_are_not_identifiable() {
        // p0 seen alone; p1 never seen; p2 and p3 only through their sum.
        let j = DMatrix::from_row_slice(
            3,
            4,
            &[1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 2.0, 2.0, 0.0, 0.0, 1.0, 1.0],
        );
        let id = identify(&j);
        assert_eq!(id.identifiable, [true, false, false, false]);
        assert!((id.null_share[1] - 1.0).abs() < 1e-12);
        assert!((id.null_share[2] - 0.5).abs() < 1e-12);
        // Full rank: every parameter identifiable.
        let j = DMatrix::from_row_slice(2, 2, &[1.0, 0.2, 0.0, 3.0]);
        assert_eq!(identify(&j).identifiable, [true, true]);
        // More parameters than targets: some direction is always unseen.
        let j = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        assert_eq!(identify(&j).identifiable, [false, false]);
    }
}
