//! What a calibration writes: `calibrate.json` (fitted values, residuals, sensitivities,
//! identifiability), `calibrate.csv` (every point the solver evaluated), `calibrated.toml` (the
//! scenario with the fitted values in place) and the printed summary.

use super::doc::Doc;
use super::fit::{Fit, Identifiability, Solution, NULL_RATIO, NULL_SHARE};
use crate::output::{num, write_json, Staging};
use crate::sweep::csv_line;
use anyhow::{Context, Result};
use nalgebra::DMatrix;
use serde_json::{json, Value};
use std::path::Path;

/// The calibrated scenario's file name in the output folder.
pub const SCENARIO_FILE: &str = "calibrated.toml";

/// A finished fit, ready to be written.
pub struct Report<'a> {
    /// The problem.
    pub fit: &'a Fit<'a>,
    /// The solver's result.
    pub sol: &'a Solution,
    /// Model values at the fitted point.
    pub values: &'a [f64],
    /// `d values / d t` at the fitted point.
    pub jm: &'a DMatrix<f64>,
    /// Identifiability at the fitted point.
    pub id: &'a Identifiability,
    /// The command line.
    pub command: &'a str,
    /// The scenario's source.
    pub source: &'a str,
    /// Whether a target needed a run.
    pub runs: bool,
}

/// A bound-scaled coordinate this close to 0 or 1 is on its bound.
const ON_BOUND: f64 = 1e-6;

impl Report<'_> {
    fn target_list(&self) -> String {
        self.fit
            .targets
            .iter()
            .map(|t| format!("{}={}", t.name, t.value))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// `d value_i / d p_j` in scenario units (of the first key of each parameter).
    fn sensitivity(&self, i: usize, j: usize) -> f64 {
        let b = &self.fit.params[j].keys[0];
        self.jm[(i, j)] / (b.hi - b.lo)
    }

    /// The scenario text with the fitted values in place, marked, and a header saying how.
    pub fn scenario(&self, doc: &mut Doc) -> Result<String> {
        let note = format!("calibrated: fitted to {}", self.target_list());
        for (p, &t) in self.fit.params.iter().zip(&self.sol.t) {
            for b in &p.keys {
                doc.put(&b.key, b.at(t).into(), Some(&note))?;
            }
        }
        let mut head = String::from(
            "# CALIBRATED by `maglev calibrate`: the values marked `calibrated` below were fitted by least\n",
        );
        head.push_str(&format!(
            "# squares to the targets {} (from {}).\n",
            self.target_list(),
            self.source
        ));
        head.push_str(&format!("# Command: {}\n", self.command));
        head.push_str("# Fitted (target: model value, relative error):");
        for (t, v) in self.fit.targets.iter().zip(self.values) {
            head.push_str(&format!(
                " {}: {v:.6} ({:+.2e});",
                t.name,
                (v - t.value) / t.value
            ));
        }
        head.pop();
        head.push_str(".\n\n");
        Ok(head + &doc.text())
    }

    fn json(&self) -> Value {
        let f = self.fit;
        let params: Vec<Value> = f
            .params
            .iter()
            .enumerate()
            .map(|(j, p)| {
                let t = self.sol.t[j];
                json!({
                    "key": p.name(),
                    "param": p.arg,
                    "keys": p.keys.iter().map(|b| json!({"key": b.key, "lower": b.lo, "upper": b.hi, "start": num(b.at(self.sol.log[0].t[j])), "fitted": num(b.at(t))})).collect::<Vec<_>>(),
                    "start": num(p.value(self.sol.log[0].t[j])),
                    "fitted": num(p.value(t)),
                    "scaled": num(t),
                    "at_bound": !(ON_BOUND..=1.0 - ON_BOUND).contains(&t),
                    "identifiable": self.id.identifiable[j],
                    "null_share": num(self.id.null_share[j]),
                })
            })
            .collect();
        let start = &self.sol.log[0];
        let targets: Vec<Value> = f
            .targets
            .iter()
            .enumerate()
            .map(|(i, t)| {
                json!({
                    "name": t.name,
                    "target": t.value,
                    "weight": t.weight,
                    "start": num(start.values[i]),
                    "fitted": num(self.values[i]),
                    "relative_error": num((self.values[i] - t.value) / t.value),
                    "residual": num((self.values[i] - t.value) / t.value * t.weight),
                })
            })
            .collect();
        let (m, n) = (f.targets.len(), f.params.len());
        let sens: Vec<Vec<Value>> = (0..m)
            .map(|i| (0..n).map(|j| num(self.sensitivity(i, j))).collect())
            .collect();
        let norm: Vec<Vec<Value>> = (0..m)
            .map(|i| {
                (0..n)
                    .map(|j| num(self.sensitivity(i, j) * f.params[j].value(self.sol.t[j]) / self.values[i]))
                    .collect()
            })
            .collect();
        let cost = self.sol.log.iter().map(|e| e.cost).fold(f64::INFINITY, f64::min);
        json!({
            "command": self.command,
            "scenario": self.source,
            "software_version": env!("CARGO_PKG_VERSION"),
            "method": "Levenberg-Marquardt (crate levenberg-marquardt) on the residuals (model - target) / target * weight, parameters scaled to their bounds by t = (sin u + 1) / 2, central finite-difference Jacobian",
            "termination": self.sol.termination,
            "converged": self.sol.converged,
            "evaluations": self.sol.log.len(),
            "cost": num(cost),
            "finite_difference_step": f.step,
            "needs_runs": self.runs,
            "parameters": params,
            "targets": targets,
            "jacobian": {
                "targets": f.targets.iter().map(|t| t.name.clone()).collect::<Vec<_>>(),
                "parameters": f.params.iter().map(|p| p.name().to_string()).collect::<Vec<_>>(),
                "d_target_d_parameter": sens,
                "normalised": norm,
                "normalised_is": "(parameter / model value) * d model value / d parameter: the % change of the target per % of the parameter",
            },
            "identifiability": {
                "singular_values": self.id.singular_values.iter().map(|&s| num(s)).collect::<Vec<_>>(),
                "rule": format!("SVD of the weighted relative residuals' Jacobian in bound-scaled parameters; the right singular vectors of singular values <= {NULL_RATIO:e} x the largest are not seen by the targets; a parameter with more than {NULL_SHARE} of its squared unit vector in them is not identifiable from these targets"),
                "null_ratio": NULL_RATIO,
                "null_share_limit": NULL_SHARE,
            },
            "calibrated_scenario": SCENARIO_FILE,
        })
    }

    fn csv(&self) -> String {
        let f = self.fit;
        let mut header = vec!["evaluation".to_string()];
        header.extend(f.params.iter().map(|p| p.name().to_string()));
        header.extend(f.targets.iter().map(|t| t.name.clone()));
        header.extend(f.targets.iter().map(|t| format!("residual.{}", t.name)));
        header.push("cost".into());
        let mut s = csv_line(header.iter().map(String::as_str));
        for (k, e) in self.sol.log.iter().enumerate() {
            let mut row = vec![k.to_string()];
            row.extend(
                f.params
                    .iter()
                    .zip(&e.t)
                    .map(|(p, &t)| format!("{:?}", p.value(t))),
            );
            row.extend(e.values.iter().map(|v| format!("{v:?}")));
            row.extend(e.residuals.iter().map(|v| format!("{v:?}")));
            row.push(format!("{:?}", e.cost));
            s.push_str(&csv_line(row.iter().map(String::as_str)));
        }
        s
    }

    /// Write the three files into the staging folder.
    pub fn write(&self, staging: &Staging, calibrated: &str) -> Result<()> {
        write_json(&staging.path("calibrate.json"), &self.json())?;
        let p = staging.path("calibrate.csv");
        std::fs::write(&p, self.csv()).with_context(|| format!("cannot write {}", p.display()))?;
        let p = staging.path(SCENARIO_FILE);
        std::fs::write(&p, calibrated).with_context(|| format!("cannot write {}", p.display()))
    }

    /// The summary on stdout.
    pub fn print(&self, dir: &Path) {
        let f = self.fit;
        println!(
            "calibration: {} ({} evaluations, {})",
            if self.sol.converged {
                "converged"
            } else {
                "NOT converged"
            },
            self.sol.log.len(),
            self.sol.termination
        );
        println!("  parameter                                  start          fitted         identifiable");
        for (j, p) in f.params.iter().enumerate() {
            let t = self.sol.t[j];
            let bound = if (ON_BOUND..=1.0 - ON_BOUND).contains(&t) {
                ""
            } else {
                " (on a bound)"
            };
            println!(
                "  {:<40} {:>13.6e}  {:>13.6e}  {}{bound}",
                p.name(),
                p.value(self.sol.log[0].t[j]),
                p.value(t),
                if self.id.identifiable[j] {
                    "yes"
                } else {
                    "NO: the targets do not determine it"
                }
            );
        }
        println!("  target                                     target         start          fitted         rel. error");
        for (i, t) in f.targets.iter().enumerate() {
            println!(
                "  {:<40} {:>13.6e}  {:>13.6e}  {:>13.6e}  {:+.3e}",
                t.name,
                t.value,
                self.sol.log[0].values[i],
                self.values[i],
                (self.values[i] - t.value) / t.value
            );
        }
        println!(
            "results written to {} (calibrate.json, calibrate.csv, {SCENARIO_FILE})",
            dir.display()
        );
    }
}
