//! `--target NAME=VALUE[:WEIGHT]`: what a calibration fits, and the evaluation of every target at
//! one parameter point.
//!
//! Names:
//! - `modes.LABEL`: an undamped vehicle mode (Hz) as `maglev modes` labels it, spaces written
//!   `_` (`modes.heave`, `modes.pitch`, `modes.roll`, `modes.bogie_1_pitch`); a label that
//!   several modes share is numbered from 1 in ascending frequency (`modes.magnets.3`);
//!   `modes.guideway.N`: guideway mode N (Hz). From the model alone: no time run.
//! - `static.midspan_deflection.N`: the largest static mid-span deflection of span N (m, down)
//!   over the vehicle's positions (summary.json's `static_midspan_deflection`);
//!   `static.magnet_force.N`, `static.bias_current.N`: magnet N's static force (N) and bias
//!   current (A) at the nominal gap. From the model alone: no time run.
//! - any other name: a numeric column of `maglev sweep`'s table (the flattened summary.json,
//!   e.g. `max_abs_body_accel`, `min_gap`, `spans.2.midspan_max_deflection`): one run per
//!   evaluation.

use crate::commands;
use crate::scenario;
use crate::sweep::points::Points;
use anyhow::{anyhow, bail, Result};
use maglev_core::model::Model;
use maglev_core::simulation::static_midspan_deflections;
use std::path::PathBuf;

/// Where a target's value comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A vehicle or guideway mode, or a static figure: from the model alone.
    Model,
    /// A summary column: needs a run.
    Run,
}

/// One target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// The target's name.
    pub name: String,
    /// The value to fit (the name's unit).
    pub value: f64,
    /// Weight of the relative residual `(model - value) / value * weight`.
    pub weight: f64,
    /// Where the model's value comes from.
    pub source: Source,
}

impl Target {
    /// Parse `NAME=VALUE` or `NAME=VALUE:WEIGHT`.
    pub fn parse(arg: &str) -> Result<Self> {
        let named = |e: String| anyhow!("--target {arg}: {e}");
        let (name, spec) = arg
            .split_once('=')
            .ok_or_else(|| named("expected NAME=VALUE[:WEIGHT], e.g. modes.heave=4.13".into()))?;
        let name = name.trim();
        if name.is_empty() {
            return Err(named("missing NAME before `=`".into()));
        }
        let (value, weight) = match spec.split_once(':') {
            Some((v, w)) => (v, Some(w)),
            None => (spec, None),
        };
        let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
        let value = num(value).ok_or_else(|| named(format!("`{}` is not a finite number", value.trim())))?;
        if value == 0.0 {
            return Err(named(
                "a target of 0 has no relative residual; fit a non-zero value".into(),
            ));
        }
        let weight = match weight {
            None => 1.0,
            Some(w) => num(w)
                .filter(|w| *w > 0.0)
                .ok_or_else(|| named(format!("weight `{}` is not a positive number", w.trim())))?,
        };
        let source = if name.starts_with("modes.") || name.starts_with("static.") {
            Source::Model
        } else {
            Source::Run
        };
        Ok(Self {
            name: name.to_string(),
            value,
            weight,
            source,
        })
    }
}

/// Everything an evaluation needs: the scenario text and the `--set` overrides before the
/// parameters'.
pub struct Setup {
    /// Scenario text.
    pub text: String,
    /// How messages name it.
    pub source: String,
    /// Its file stem.
    pub stem: String,
    /// The folder its files are relative to.
    pub dir: PathBuf,
    /// `--set` overrides.
    pub sets: Vec<String>,
    /// Run even with an unstable levitation loop.
    pub allow_unstable: bool,
}

/// The names of the model figures of `model` and their values.
pub fn model_figures(model: &Model) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    if let Some(vm) = commands::maglev_modes(model) {
        let norm = |l: &str| l.trim().to_lowercase().replace(' ', "_");
        for m in &vm.modes {
            let label = norm(&m.label);
            let same: Vec<_> = vm.modes.iter().filter(|x| norm(&x.label) == label).collect();
            let name = if same.len() == 1 {
                format!("modes.{label}")
            } else {
                let k = same.iter().take_while(|x| !std::ptr::eq(**x, m)).count() + 1;
                format!("modes.{label}.{k}")
            };
            out.push((name, m.frequency_hz));
        }
    }
    for (i, f) in model.derived().guideway_hz.iter().enumerate() {
        out.push((format!("modes.guideway.{}", i + 1), *f));
    }
    for (k, d) in static_midspan_deflections(model).iter().enumerate() {
        out.push((format!("static.midspan_deflection.{}", k + 1), *d));
    }
    for (j, op) in model.operating_points.iter().enumerate() {
        out.push((format!("static.magnet_force.{}", j + 1), op.static_force));
        out.push((format!("static.bias_current.{}", j + 1), op.bias_current));
    }
    out
}

/// A list of names for a message: the first 40, and how many more.
fn listed(names: &[String]) -> String {
    let mut s = names.iter().take(40).cloned().collect::<Vec<_>>().join(", ");
    if names.len() > 40 {
        s.push_str(&format!(" and {} more", names.len() - 40));
    }
    s
}

impl Setup {
    /// The model values of `targets` with the parameter overrides `params` (`--set` strings).
    /// An error says why the point could not be evaluated (an invalid scenario, a failed run,
    /// a target the model does not have: `known` lists the names it has when `true`).
    pub fn evaluate(&self, params: &[String], targets: &[Target], known: bool) -> Result<Vec<f64>> {
        let mut out = vec![f64::NAN; targets.len()];
        if targets.iter().any(|t| t.source == Source::Model) {
            let mut sets = self.sets.clone();
            sets.extend_from_slice(params);
            let loaded = scenario::parse_in(&self.text, &self.source, &self.stem, &sets, &self.dir)
                .map_err(|e| anyhow!("{}", crate::sweep::reason_of(&e)))?;
            let model = commands::build(&loaded).map_err(|e| anyhow!("{}", crate::sweep::reason_of(&e)))?;
            let figures = model_figures(&model);
            for (slot, t) in out.iter_mut().zip(targets) {
                if t.source != Source::Model {
                    continue;
                }
                *slot = match figures.iter().find(|(n, _)| *n == t.name) {
                    Some((_, v)) => *v,
                    None if known => {
                        let names: Vec<String> = figures.iter().map(|(n, _)| n.clone()).collect();
                        bail!(
                            "--target {}: unknown target name; this scenario has {}",
                            t.name,
                            listed(&names)
                        )
                    }
                    None => bail!("--target {}: the model has no such figure here", t.name),
                };
            }
        }
        if targets.iter().any(|t| t.source == Source::Run) {
            let mut vary: Vec<String> = params.to_vec();
            if vary.is_empty() {
                // A sweep point needs a varied key: the scenario's own name, unchanged.
                let l = scenario::parse_in(&self.text, &self.source, &self.stem, &self.sets, &self.dir)?;
                vary.push(format!("name={}", toml::Value::String(l.scenario.name)));
            }
            let points = Points::new(
                self.text.clone(),
                self.source.clone(),
                self.stem.clone(),
                self.dir.clone(),
                self.sets.clone(),
                &vary,
                self.allow_unstable,
            )?;
            let table = points.table(vec![points.run(0)?])?;
            let row = &table.rows[0];
            let cell = |c: &str| table.header.iter().position(|h| h == c).map(|i| row[i].as_str());
            if cell("status") != Some("ok") {
                bail!(
                    "the run {}: {}",
                    cell("status").unwrap_or("failed"),
                    cell("reason").unwrap_or("")
                );
            }
            for (slot, t) in out.iter_mut().zip(targets) {
                if t.source != Source::Run {
                    continue;
                }
                *slot = match table.metric(row, &t.name).and_then(|c| c.parse::<f64>().ok()) {
                    Some(v) if v.is_finite() => v,
                    _ if known => {
                        let names: Vec<String> = table
                            .metrics()
                            .iter()
                            .filter(|m| table.metric(row, m).is_some_and(|c| c.parse::<f64>().is_ok()))
                            .cloned()
                            .collect();
                        bail!(
                            "--target {}: unknown target name (not a numeric summary column, nor a modes.* or static.* name); the run has {}",
                            t.name,
                            listed(&names)
                        )
                    }
                    _ => bail!("--target {}: the run gives no number for it here", t.name),
                };
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_and_weights() {
        let t = Target::parse("modes.heave=4.13").unwrap();
        assert_eq!((t.value, t.weight, t.source), (4.13, 1.0, Source::Model));
        let t = Target::parse("min_gap=0.007:2.5").unwrap();
        assert_eq!((t.value, t.weight, t.source), (0.007, 2.5, Source::Run));
        let e = |a: &str| format!("{:#}", Target::parse(a).unwrap_err());
        assert!(e("modes.heave").contains("expected NAME=VALUE"));
        assert!(e("modes.heave=x").contains("`x` is not a finite number"));
        assert!(e("modes.heave=0").contains("a target of 0"));
        assert!(e("modes.heave=4:-1").contains("weight `-1` is not a positive number"));
    }
}
