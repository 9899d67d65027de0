//! `maglev optimize`: search scenario parameters within bounds for the least objective (a
//! summary metric reduced over cases) subject to constraints on other metrics.
//!
//! Every evaluation runs the scenario at the point over every `--case`, exactly as `maglev
//! sweep` runs a grid point; the points a solver can take together (the Nelder-Mead simplex's
//! first vertices, a swarm's generation) run as one grid on the thread pool, so the result
//! does not depend on `--jobs`: every run is deterministic and the rows come back in grid
//! order.
//!
//! | module | holds |
//! |---|---|
//! | `args` | the command line, `--aggregate` |
//! | `spec` | `--param`, `--constraint`, metric names, the checks against the scenario |
//! | [`search`] | the minimiser over a box for any batch objective (argmin's solvers, Deb's rules) |
//! | `objective` | the scenario objective: a batch of points over the cases as one sweep grid |
//! | `files` | `optimize.csv`, `best.toml`, the convergence figure, the runs and `optimize.html` |

mod args;
mod files;
mod objective;
pub mod search;
mod spec;

pub use args::{Aggregate, OptimizeArgs};

use crate::outcome::Outcome;
use crate::output::Staging;
use crate::scenario;
use anyhow::{anyhow, Result};
use objective::{Detail, Problem};
use search::{Evaluation, Search};
use spec::{Constraint, Param};
use std::cell::RefCell;
use std::path::PathBuf;

/// `maglev optimize`.
pub fn optimize(a: &OptimizeArgs) -> Result<Outcome> {
    let started = std::time::Instant::now();
    if a.budget == 0 {
        return Err(anyhow!("--budget 0: at least one evaluation is needed"));
    }
    let aggregate = Aggregate::parse(&a.aggregate)?;
    let params = a
        .param
        .iter()
        .map(|p| Param::parse(p))
        .collect::<Result<Vec<_>>>()?;
    // No value searched twice: the same key, or two keys reaching one value (`a[*].b`, `a[0].b`).
    let keys: Vec<&str> = params
        .iter()
        .flat_map(|p| p.keys.iter().map(String::as_str))
        .collect();
    if let Some((i, j)) = crate::sweep::first_overlap(&keys) {
        let k = keys[i];
        if keys[..i].contains(&k) {
            return Err(anyhow!("--param {k}: the key is given twice"));
        }
        return Err(anyhow!(
            "--param {k}: overlaps --param {} (both set the same value); search each value once",
            keys[j]
        ));
    }
    let constraints = a
        .constraint
        .iter()
        .map(|c| Constraint::parse(c))
        .collect::<Result<Vec<_>>>()?;
    let (text, source, stem) = scenario::read_source(a.scenario.scenario.as_deref())?;
    let dir = scenario::base_dir(a.scenario.scenario.as_deref()).to_path_buf();
    // The scenario itself must load (with the fixed overrides) before anything is searched.
    let loaded = scenario::parse_in(&text, &source, &stem, &a.scenario.set, &dir)?;
    let doc = scenario::document(&text, &source, &a.scenario.set)?;
    let start = params
        .iter()
        .map(|p| spec::check_param(&text, &source, &a.scenario.set, &doc, p))
        .collect::<Result<Vec<_>>>()?;
    let problem = Problem {
        text,
        source,
        stem,
        dir,
        sets: a.scenario.set.clone(),
        params,
        cases: a.case.clone(),
        objective: a.objective.trim().to_string(),
        maximize: a.maximize,
        constraints,
        aggregate,
        jobs: a.jobs,
        allow_unstable: a.allow_unstable,
    };
    let ncases = problem
        .case_points()
        .map_err(|e| anyhow!("--case: {e:#}"))?
        .map_or(1, |p| p.len());
    // The parameters with the cases make a grid (no key given twice, none overlapping).
    problem
        .grid(std::slice::from_ref(&start))
        .map_err(|e| anyhow!("--param with --case: {e:#}"))?;
    let name = loaded.scenario.name.clone();
    let target = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{name}-optimize")));
    let staging = Staging::new(&target, a.force)?;

    let search = Search {
        bounds: problem.params.iter().map(|p| p.bounds).collect(),
        start: start.clone(),
        method: a.method,
        budget: a.budget,
        seed: a.seed,
    };
    let details: RefCell<Vec<Detail>> = RefCell::new(Vec::new());
    let mut checked = false;
    let log: Vec<Evaluation> = search::minimize(&search, |batch| {
        let scored = problem.evaluate(batch, ncases, &mut checked)?;
        let (scores, d): (Vec<_>, Vec<_>) = scored.into_iter().unzip();
        details.borrow_mut().extend(d);
        Ok(scores)
    })?;
    let details = details.into_inner();
    let outcome = files::write(&staging, &problem, &search, &log, &details, ncases)?;
    let dir = staging.commit()?;
    files::report(
        &problem,
        &log,
        &details,
        &dir,
        started.elapsed().as_secs_f64(),
        a.quiet,
    );
    Ok(outcome)
}
