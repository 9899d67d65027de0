//! Physical failures that end a run: a gap closed or opened past `levitation.max_gap`, a
//! current past `levitation.max_current`, a non-finite state, a step that did not converge.
//! Each names the magnet, where it is on the guideway, the quantity and its value.

use crate::interaction::Laws;
use crate::model::Model;
use crate::solver::StepError;

/// A physical failure that ends a run early.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// Simulated time (s).
    pub time: f64,
    /// Reference-point position (m).
    pub position: f64,
    /// The magnet concerned, numbered from 1, if one is.
    pub magnet: Option<usize>,
    /// What failed: `"gap"`, `"current"`, `"state"` (non-finite) or `"convergence"`.
    pub quantity: &'static str,
    /// Value of that quantity when the run stopped, as the reason states it first (m for a
    /// gap, A for a current, N for a force residual; NaN when not finite).
    pub value: f64,
    /// What happened, naming the magnet, where it is on the guideway and the quantity.
    pub reason: String,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "at t = {:.4} s, vehicle reference point at x = {:.3} m: {}",
            self.time, self.position, self.reason
        )
    }
}

/// Number of magnets and their nominal gap (m); `(0, 0)` for other vehicles.
fn magnets(model: &Model) -> (usize, f64) {
    match model.system().laws() {
        Laws::Magnets(b) => (b.len(), b.nominal_gap()),
        Laws::Coils(b) => (b.len(), b.nominal_gap()),
        Laws::Springs(_) => (0, 0.0),
    }
}

/// Coil current (A) of magnet `j` at the last step, whose gap and rate were `gap` (m), `rate`
/// (m/s).
pub(crate) fn current(laws: &Laws, j: usize, gap: f64, rate: f64) -> f64 {
    match laws {
        Laws::Magnets(b) => b.laws()[j].current(gap, rate),
        Laws::Coils(b) => b.states()[j].current,
        Laws::Springs(_) => 0.0,
    }
}

/// Where magnet `j` (from 0) is at time `t`: "magnet 3 (x = 12.345 m, span 1)".
fn magnet_where(model: &Model, j: usize, t: f64) -> String {
    let x = model.scenario.motion.position(t) + model.interaction().magnets()[j].centre();
    let on = match model.guideway.locate(x) {
        Some(l) => format!("span {}", l.span + 1),
        None if x < 0.0 => "approach".into(),
        None => "past the guideway".into(),
    };
    format!("magnet {} (x = {x:.3} m, {on})", j + 1)
}

/// The failure of a time step that could not be taken, at `t` (s).
pub(crate) fn step_failure(model: &Model, e: &StepError, t: f64) -> Failure {
    let position = model.scenario.motion.position(t);
    if !model.scenario.vehicle.is_maglev() {
        let quantity = match e {
            StepError::NotConverged { .. } => "convergence",
            _ => "state",
        };
        return Failure {
            time: t,
            position,
            magnet: None,
            quantity,
            value: f64::NAN,
            reason: e.to_string(),
        };
    }
    // The magnet: the one Newton could not settle, else the first with a non-finite gap
    // or force, else the one farthest from the nominal gap.
    let sys = model.system();
    let (r, rdot, lambda) = (sys.r(), sys.rdot(), sys.lambda());
    let (n, g0) = magnets(model);
    let bad = |j: usize| !(r[j].is_finite() && rdot[j].is_finite() && lambda[j].is_finite());
    let j = match e {
        StepError::NotConverged { connector, .. } => *connector,
        _ => (0..n).find(|&j| bad(j)).unwrap_or_else(|| {
            (0..n)
                .max_by(|&a, &b| (r[a] - g0).abs().total_cmp(&(r[b] - g0).abs()))
                .unwrap_or(0)
        }),
    };
    let (quantity, value, what) = match e {
        // C (I / gap)^2 grows without bound as the gap closes: Newton fails just before
        // the magnet strikes the guideway. Say so rather than blame the solver.
        // sys.r and sys.rdot are those of the last converged step; the gap they head for
        // at the failed step tells a closing gap from a solver failure.
        StepError::NotConverged {
            iterations, residual, ..
        } if r[j] + rdot[j] * sys.dt() < 0.1 * g0 => (
            // The value is the last gap known (the one the text gives first), not the
            // extrapolation.
            "gap",
            r[j],
            format!(
                "air gap closing (gap = {:.4} mm at the last converged step, closing at {:.1} mm/s, heading for {:.4} mm at this step, below a tenth of the nominal gap): the magnet strikes the guideway and its force diverges (no convergence in {iterations} Newton iterations, force residual {residual:.4e} N)",
                r[j] * 1e3,
                -rdot[j] * 1e3,
                (r[j] + rdot[j] * sys.dt()) * 1e3
            ),
        ),
        StepError::NotConverged {
            iterations, residual, ..
        } => (
            "convergence",
            *residual,
            format!(
                "levitation force did not converge in {iterations} Newton iterations (force residual {residual:.4e} N, gap = {:.4} mm at the last converged step): reduce run.time_step",
                r[j] * 1e3
            ),
        ),
        StepError::NonFinite { .. } => (
            "state",
            f64::NAN,
            format!(
                "state became non-finite (gap = {} m, force = {} N): the levitation diverged",
                r[j], lambda[j]
            ),
        ),
        StepError::Singular { .. } => (
            "convergence",
            f64::NAN,
            format!("the coupled step matrix became singular (gap = {:.4} mm)", r[j] * 1e3),
        ),
    };
    Failure {
        time: t,
        position,
        magnet: Some(j + 1),
        quantity,
        value,
        reason: format!("{}: {what}", magnet_where(model, j, t)),
    }
}

/// Every magnet's limits `(max_gap m, max_current A)` (its car's levitation) and the tightest of
/// them, for the quick test: taken once per run, not at every step.
pub(crate) struct Limits {
    per_magnet: Vec<(f64, f64)>,
    tightest: (f64, f64),
}

impl Limits {
    /// The limits of `model`'s magnets; `None` for a vehicle without magnets.
    pub(crate) fn of(model: &Model) -> Option<Self> {
        let tr = model.scenario.vehicle.train()?;
        let per_magnet: Vec<(f64, f64)> = (0..tr.n_magnets())
            .map(|j| {
                let l = &tr.cars[tr.magnet_car(j).0].levitation;
                (l.max_gap, l.max_current)
            })
            .collect();
        let tightest = per_magnet.iter().fold((f64::INFINITY, f64::INFINITY), |a, b| {
            (a.0.min(b.0), a.1.min(b.1))
        });
        Some(Self { per_magnet, tightest })
    }
}

pub(crate) fn check_failure(model: &Model, limits: Option<&Limits>) -> Option<Failure> {
    let limits = limits?;
    let tightest = limits.tightest;
    let t = model.system().time();
    let fail = |j: usize, quantity, value, what: String| {
        Some(Failure {
            time: t,
            position: model.scenario.motion.position(t),
            magnet: Some(j + 1),
            quantity,
            value,
            reason: format!("{}: {what}", magnet_where(model, j, t)),
        })
    };
    let sys = model.system();
    match sys.laws() {
        Laws::Magnets(b) if b.all_within_limits(sys.r(), sys.rdot(), tightest.0, tightest.1) => return None,
        Laws::Springs(_) => return None,
        _ => {}
    }
    for j in 0..magnets(model).0 {
        let (max_gap, max_current) = limits.per_magnet[j];
        let (gap, rate) = (sys.r()[j], sys.rdot()[j]);
        if !(gap.is_finite() && rate.is_finite()) {
            return fail(
                j,
                "state",
                f64::NAN,
                format!("non-finite air gap ({gap} m, rate {rate} m/s)"),
            );
        }
        if gap <= 0.0 {
            return fail(
                j,
                "gap",
                gap,
                format!(
                    "air gap closed (gap = {:.4} mm): the magnet strikes the guideway",
                    gap * 1e3
                ),
            );
        }
        if gap > max_gap {
            return fail(
                j,
                "gap",
                gap,
                format!(
                    "lost levitation (gap = {:.4} mm exceeds levitation.max_gap = {:.4} mm)",
                    gap * 1e3,
                    max_gap * 1e3
                ),
            );
        }
        let i = current(sys.laws(), j, gap, rate);
        if i.is_nan() || i > max_current {
            return fail(
                j,
                "current",
                i,
                format!("current {i:.3} A exceeds levitation.max_current = {max_current} A",),
            );
        }
    }
    None
}
