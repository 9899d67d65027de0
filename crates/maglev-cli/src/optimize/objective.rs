//! The scenario objective: a batch of candidate points run over every case as one sweep grid
//! (the candidates a linked `--vary` axis, the cases the axes after it), on the sweep's thread
//! pool, each row flattened as `sweep.csv` flattens it; the objective and constraints reduced
//! over the cases.

use super::args::Aggregate;
use super::search::Score;
use super::spec::{close_names, Constraint, Param, Sense};
use crate::sweep::float_literal;
use crate::sweep::points::Points;
use anyhow::{bail, Result};
use std::path::PathBuf;

/// What one evaluation measured, for `optimize.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Detail {
    /// The objective reduced over the cases (in the metric's unit, not negated for
    /// `--maximize`), if measured.
    pub objective: Option<f64>,
    /// Every constraint's metric reduced over the cases, if measured.
    pub constraints: Vec<Option<f64>>,
    /// Why the point could not be evaluated (a case that failed or was invalid), else empty.
    pub reason: String,
    /// The case (from 0, in grid order) with the worst objective, or the first that failed.
    pub worst_case: usize,
}

/// The scenario, the parameters, the cases and the metrics of `maglev optimize`.
pub struct Problem {
    /// Scenario text, how to name its source, its stem and the folder its files are in.
    pub text: String,
    /// Source, for messages.
    pub source: String,
    /// Default name.
    pub stem: String,
    /// Folder the files named in the scenario are relative to.
    pub dir: PathBuf,
    /// The fixed `--set` overrides.
    pub sets: Vec<String>,
    /// The parameters.
    pub params: Vec<Param>,
    /// The `--case` specs.
    pub cases: Vec<String>,
    /// The objective's metric.
    pub objective: String,
    /// Maximise rather than minimise.
    pub maximize: bool,
    /// The constraints.
    pub constraints: Vec<Constraint>,
    /// The reduction over the cases.
    pub aggregate: Aggregate,
    /// Threads (`--jobs`).
    pub jobs: Option<u16>,
    /// Run points with an unstable levitation loop.
    pub allow_unstable: bool,
}

/// `v` reduced by `a`, `high_is_bad` telling which side is the worst.
pub fn reduce(v: &[f64], a: Aggregate, high_is_bad: bool) -> f64 {
    match a {
        Aggregate::Worst if high_is_bad => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        Aggregate::Worst => v.iter().copied().fold(f64::INFINITY, f64::min),
        Aggregate::Mean => crate::sweep::describe(v).0.unwrap_or(f64::NAN),
        Aggregate::Percentile(p) => crate::sweep::percentile(v, if high_is_bad { p } else { 100.0 - p }),
    }
}

impl Problem {
    /// The grid of the cases alone (`None` without `--case`).
    pub fn case_points(&self) -> Result<Option<Points>> {
        if self.cases.is_empty() {
            return Ok(None);
        }
        self.points(&self.cases).map(Some)
    }

    /// The sweep grid of the scenario with the fixed overrides over the axes `vary`.
    fn points(&self, vary: &[String]) -> Result<Points> {
        Points::new(
            self.text.clone(),
            self.source.clone(),
            self.stem.clone(),
            self.dir.clone(),
            self.sets.clone(),
            vary,
            self.allow_unstable,
        )
    }

    /// The `--set` overrides of a point (the fixed ones, then the parameters').
    pub fn point_sets(&self, values: &[f64]) -> Vec<String> {
        let mut s = self.sets.clone();
        for (p, &v) in self.params.iter().zip(values) {
            s.extend(p.sets(v));
        }
        s
    }

    /// The grid of the points of `batch` over the cases, checked as `maglev sweep` checks it.
    pub fn grid(&self, batch: &[Vec<f64>]) -> Result<Points> {
        // The candidates as one linked --vary axis: every key of every parameter, the same
        // number of values each.
        let axis: Vec<String> = self
            .params
            .iter()
            .enumerate()
            .flat_map(|(i, p)| {
                let values: Vec<String> = batch.iter().map(|b| float_literal(b[i])).collect();
                let values = values.join(",");
                p.keys.iter().map(move |k| format!("{k}={values}"))
            })
            .collect();
        let mut vary = vec![axis.join("; ")];
        vary.extend(self.cases.iter().cloned());
        self.points(&vary)
    }

    /// Score every point of `batch` (parameter values) over every case, running all
    /// (point, case) pairs on one thread pool. The metric names are checked against the first
    /// table with a successful run (`checked` tells whether that was done).
    pub fn evaluate(
        &self,
        batch: &[Vec<f64>],
        ncases: usize,
        checked: &mut bool,
    ) -> Result<Vec<(Score, Detail)>> {
        let points = self.grid(batch)?;
        debug_assert_eq!(points.len(), batch.len() * ncases);
        let runs: Vec<usize> = (0..points.len()).collect();
        let table = points.table(points.run_many(&runs, self.jobs)?)?;
        let col = |name: &str| table.header.iter().position(|c| c == name);
        let (status, reason) = (
            col("status").expect("status column"),
            col("reason").expect("reason column"),
        );
        let ok_rows = table.rows.iter().any(|r| r[status] == "ok");
        if ok_rows && !*checked {
            let names = std::iter::once(("--objective", &self.objective))
                .chain(self.constraints.iter().map(|c| ("--constraint", &c.metric)));
            for (option, name) in names {
                if !table.metrics().iter().any(|m| m == name) {
                    bail!(
                        "{option} {name}: unknown metric (not a column of the run summary); close names: {}",
                        close_names(name, table.metrics()).join(", ")
                    );
                }
            }
            *checked = true;
        }
        let cell = |r: &Vec<String>, name: &str| -> Option<f64> {
            table.metric(r, name).and_then(|c| c.parse().ok())
        };
        Ok((0..batch.len())
            .map(|c| {
                let rows = &table.rows[c * ncases..(c + 1) * ncases];
                if let Some((j, r)) = rows.iter().enumerate().find(|(_, r)| r[status] != "ok") {
                    let why = format!("case {j}: {}: {}", r[status], r[reason]);
                    return (Score::failed(), detail_failed(&self.constraints, why, j));
                }
                let series = |name: &str| -> std::result::Result<Vec<f64>, usize> {
                    rows.iter()
                        .enumerate()
                        .map(|(j, r)| cell(r, name).ok_or(j))
                        .collect()
                };
                let obj = match series(&self.objective) {
                    Ok(v) => v,
                    Err(j) => {
                        let why = format!("case {j}: no value of {}", self.objective);
                        return (Score::failed(), detail_failed(&self.constraints, why, j));
                    }
                };
                let high_is_bad = !self.maximize;
                let objective = reduce(&obj, self.aggregate, high_is_bad);
                let worst_case = (0..obj.len())
                    .reduce(|a, b| {
                        let worse = if high_is_bad {
                            obj[b] > obj[a]
                        } else {
                            obj[b] < obj[a]
                        };
                        if worse {
                            b
                        } else {
                            a
                        }
                    })
                    .unwrap_or(0);
                let mut violation = 0.0;
                let mut values = Vec::new();
                let mut missing = None;
                for k in &self.constraints {
                    match series(&k.metric) {
                        Ok(v) => {
                            let x = reduce(&v, self.aggregate, k.sense == Sense::AtMost);
                            violation += k.violation(x);
                            values.push(Some(x));
                        }
                        Err(j) => {
                            missing.get_or_insert(format!("case {j}: no value of {}", k.metric));
                            values.push(None);
                        }
                    }
                }
                let score = Score {
                    objective: Some(if self.maximize { -objective } else { objective }),
                    violation: if missing.is_some() {
                        super::search::FAILED_VIOLATION
                    } else {
                        violation
                    },
                };
                let detail = Detail {
                    objective: Some(objective),
                    constraints: values,
                    reason: missing.unwrap_or_default(),
                    worst_case,
                };
                (score, detail)
            })
            .collect())
    }
}

fn detail_failed(constraints: &[Constraint], reason: String, case: usize) -> Detail {
    Detail {
        objective: None,
        constraints: vec![None; constraints.len()],
        reason,
        worst_case: case,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reductions_take_the_bad_side() {
        let v = [3.0, 1.0, 2.0, 5.0, 4.0];
        assert_eq!(reduce(&v, Aggregate::Worst, true), 5.0);
        assert_eq!(reduce(&v, Aggregate::Worst, false), 1.0);
        assert_eq!(reduce(&v, Aggregate::Mean, true), 3.0);
        // The 95th percentile is the one `maglev sweep --stats` reports.
        let p95 = crate::sweep::describe(&v).2.unwrap();
        assert_eq!(reduce(&v, Aggregate::Percentile(95.0), true), p95);
        assert!((reduce(&v, Aggregate::Percentile(75.0), true) - 4.0).abs() < 1e-12);
        assert!((reduce(&v, Aggregate::Percentile(75.0), false) - 2.0).abs() < 1e-12);
    }
}
