//! `--stats KEY`: statistics over one varied key, a Monte Carlo study when the key is a seed
//! (`--vary guideway.irregularity.seed=1:200:1 --stats seed`).
//!
//! The runs are grouped by the values of every other dimension of the grid (a key varied with
//! others in one `--vary` moves with them: the group is over that dimension). For each group and
//! every numeric summary column, over the group's `ok` runs: the mean, the sample standard
//! deviation (n - 1; empty for one run) and the 95th percentile (linear interpolation between
//! order statistics, `h = 0.95 (n - 1)`: numpy's default, Hyndman and Fan's type 7). The
//! body-acceleration PSDs of a group's `ok` runs are averaged bin by bin (the expected PSD over
//! the realisations: the estimate a ride standard asks for), and the group's ride criteria,
//! ISO 2631-1 weighted RMS and RMS are evaluated on that mean PSD. Everything is summed in grid
//! order, so the results do not depend on the thread count.

use super::grid::{dimensions, Grid};
use super::table::csv_line;
use crate::ride::Criterion;
use anyhow::{bail, Context, Result};
use maglev_core::ride::{weighted_rms_from_psd, Psd, Weighting, ISO_F_HI_HZ, ISO_F_LO_HZ, STANDARD_GRAVITY};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// A run's one-sided body-acceleration PSD, kept with `--stats`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub(super) struct RunPsd {
    /// Bin frequencies (Hz).
    pub frequency_hz: Vec<f64>,
    /// Density ((m/s2)^2/Hz).
    pub density: Vec<f64>,
}

/// Mean, sample standard deviation and 95th percentile of `v` (`None` for what `v` is too
/// short for).
pub(crate) fn describe(v: &[f64]) -> (Option<f64>, Option<f64>, Option<f64>) {
    let n = v.len();
    if n == 0 {
        return (None, None, None);
    }
    // About the first value, so that equal values have exactly that mean and no spread.
    let mean = v[0] + v.iter().map(|x| x - v[0]).sum::<f64>() / n as f64;
    let std = (n > 1).then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
    (Some(mean), std, Some(percentile(v, 95.0)))
}

/// The `p`-th percentile of `v`, not empty (linear interpolation between order statistics,
/// `h = p/100 (n - 1)`: numpy's default, Hyndman and Fan's type 7). `p = 95` gives the 95th of
/// [`describe`] (`95.0 / 100.0` is the double nearest 0.95).
pub(crate) fn percentile(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let h = p / 100.0 * (s.len() - 1) as f64;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(s.len() - 1);
    s[lo] + (h - lo as f64) * (s[hi] - s[lo])
}

/// Which grid dimension the statistics are over.
pub(super) struct Plan {
    /// The key as resolved (the dimension's first key).
    pub key: String,
    /// Indices of the axes of the statistics' dimension.
    axes: Vec<usize>,
}

impl Plan {
    /// The dimension `--stats key` names: a varied key, or the last part of exactly one
    /// (`seed` for `guideway.irregularity.seed`).
    pub fn resolve(grid: &Grid, key: &str) -> Result<Self> {
        let dims = dimensions(&grid.axes);
        let last = |k: &str| k.rsplit('.').next().unwrap_or(k).to_string();
        let exact: Vec<usize> = (0..dims.len())
            .filter(|&d| dims[d].keys.iter().any(|k| k == key))
            .collect();
        let found = if exact.is_empty() {
            (0..dims.len())
                .filter(|&d| dims[d].keys.iter().any(|k| last(k) == key))
                .collect()
        } else {
            exact
        };
        let varied: Vec<&str> = grid.axes.iter().map(|a| a.key.as_str()).collect();
        match found[..] {
            [d] => {
                let keys = &dims[d].keys;
                let axes = (0..grid.axes.len()).filter(|&i| keys.contains(&grid.axes[i].key)).collect();
                Ok(Self {
                    key: keys[0].clone(),
                    axes,
                })
            }
            [] => bail!(
                "--stats {key}: not a varied key (the statistics are over the values of one --vary; varied: {})",
                varied.join(", ")
            ),
            _ => bail!(
                "--stats {key}: names more than one varied key ({}); give the whole key",
                varied.join(", ")
            ),
        }
    }
}

/// One group: the runs that differ only in the statistics' key.
struct Group {
    /// The values (as in the table) of every axis outside the statistics' dimension.
    values: Vec<String>,
    /// The group's first run (its scenario gives the ride criteria).
    first_run: usize,
    runs: usize,
    ok: usize,
    /// Values of each numeric column over the `ok` runs, by column index.
    columns: Vec<Vec<f64>>,
    /// Sum of the `ok` runs' PSDs, their count, and whether their bins differed.
    psd: Option<RunPsd>,
    psd_runs: usize,
    psd_mismatch: bool,
}

/// The statistics, gathered row by row in grid order.
pub(super) struct Stats {
    plan: Plan,
    /// Keys of the axes outside the statistics' dimension, in grid order.
    other_keys: Vec<String>,
    /// The summary columns (header order) and whether each is numeric in every `ok` run.
    columns: Vec<String>,
    numeric: Vec<bool>,
    groups: Vec<Group>,
    index: HashMap<Vec<usize>, usize>,
}

/// What the page and `sweep.json` show of one group: the mean PSD's verdicts.
pub(super) struct MeanPsd {
    /// Runs averaged.
    pub runs: usize,
    /// ISO 2631-1 weighted RMS (Wk) of the mean PSD (m/s2).
    pub weighted_rms_wk: f64,
    /// Worst PSD / limit ratio per criterion (name, ratio, pass).
    pub criteria: Vec<(String, Option<f64>, bool)>,
    /// The mean PSD.
    pub psd: RunPsd,
    /// The limit curves (name, vertices in Hz and g^2/Hz).
    pub limits: Vec<(String, Vec<(f64, f64)>)>,
}

impl Stats {
    /// Statistics of `plan` over a table whose summary columns are `columns` (header order,
    /// after the fixed columns).
    pub fn new(plan: Plan, grid: &Grid, columns: &[String]) -> Self {
        let other_keys = (0..grid.axes.len())
            .filter(|i| !plan.axes.contains(i))
            .map(|i| grid.axes[i].key.clone())
            .collect();
        Self {
            plan,
            other_keys,
            columns: columns.to_vec(),
            numeric: vec![true; columns.len()],
            groups: Vec::new(),
            index: HashMap::new(),
        }
    }

    /// Take run `run` (in grid order): its status, cells by column and PSD.
    pub fn add(
        &mut self,
        grid: &Grid,
        run: usize,
        ok: bool,
        cell: impl Fn(&str) -> String,
        psd: Option<RunPsd>,
    ) {
        let idx: Vec<usize> = grid
            .indices(run)
            .into_iter()
            .enumerate()
            .filter(|(i, _)| !self.plan.axes.contains(i))
            .map(|(_, v)| v)
            .collect();
        let n = self.columns.len();
        let g = *self.index.entry(idx).or_insert_with(|| {
            let point = grid.point(run);
            let values = (0..grid.axes.len())
                .filter(|i| !self.plan.axes.contains(i))
                .map(|i| point[i].text.clone())
                .collect();
            self.groups.push(Group {
                values,
                first_run: run,
                runs: 0,
                ok: 0,
                columns: vec![Vec::new(); n],
                psd: None,
                psd_runs: 0,
                psd_mismatch: false,
            });
            self.groups.len() - 1
        });
        let group = &mut self.groups[g];
        group.runs += 1;
        if !ok {
            return;
        }
        group.ok += 1;
        for (c, name) in self.columns.iter().enumerate() {
            let text = cell(name);
            if text.is_empty() {
                continue;
            }
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => group.columns[c].push(v),
                Ok(_) => {}
                Err(_) => self.numeric[c] = false,
            }
        }
        if let Some(p) = psd {
            match &mut group.psd {
                None => group.psd = Some(p),
                Some(sum) if sum.frequency_hz == p.frequency_hz => {
                    sum.density.iter_mut().zip(&p.density).for_each(|(s, d)| *s += d);
                }
                Some(_) => group.psd_mismatch = true,
            }
            group.psd_runs += 1;
        }
    }

    /// The mean PSD of group `g` and its verdicts against `criteria`, if its runs had PSDs on
    /// the same bins.
    fn mean_psd(&self, g: usize, criteria: &[Criterion]) -> Option<MeanPsd> {
        let group = &self.groups[g];
        let sum = group
            .psd
            .as_ref()
            .filter(|_| !group.psd_mismatch && group.psd_runs > 0)?;
        let k = group.psd_runs as f64;
        let density: Vec<f64> = sum.density.iter().map(|d| d / k).collect();
        let f = &sum.frequency_hz;
        let psd = Psd {
            frequency_hz: f.clone(),
            resolution_hz: if f.len() > 1 { f[1] - f[0] } else { 0.0 },
            density,
            segment_length: 2 * f.len().saturating_sub(1),
            segments: group.psd_runs,
            overlap: 0.0,
            window: maglev_core::ride::DEFAULT_WINDOW,
        };
        let weighted_rms_wk = weighted_rms_from_psd(&psd, Weighting::Wk, ISO_F_LO_HZ, ISO_F_HI_HZ).ok()?;
        let g2 = psd.scaled(1.0 / (STANDARD_GRAVITY * STANDARD_GRAVITY));
        let limits = criteria
            .iter()
            .map(|c| (c.curve.name().to_string(), c.curve.vertices().to_vec()))
            .collect();
        let criteria = criteria
            .iter()
            .map(|c| {
                let r = c.curve.compare(&g2);
                (c.curve.name().to_string(), r.worst_ratio, r.pass)
            })
            .collect();
        Some(MeanPsd {
            runs: group.psd_runs,
            weighted_rms_wk,
            criteria,
            psd: RunPsd {
                frequency_hz: psd.frequency_hz,
                density: psd.density,
            },
            limits,
        })
    }

    /// Write `stats.csv` and `stats_psd.csv` into `dir`; `criteria(run)` gives the ride
    /// criteria of a run's scenario. Returns the report for the page and `sweep.json`.
    pub fn write(&self, dir: &Path, criteria: impl Fn(usize) -> Vec<Criterion>) -> Result<Report> {
        let means: Vec<Option<MeanPsd>> = (0..self.groups.len())
            .map(|g| self.mean_psd(g, &criteria(self.groups[g].first_run)))
            .collect();
        let n_criteria = means
            .iter()
            .flatten()
            .map(|m| m.criteria.len())
            .max()
            .unwrap_or(0);
        let used: Vec<usize> = (0..self.columns.len())
            .filter(|&c| self.numeric[c] && self.groups.iter().any(|g| !g.columns[c].is_empty()))
            .collect();
        let mut header: Vec<String> = self.other_keys.clone();
        header.extend(["runs".into(), "ok".into()]);
        for &c in &used {
            for s in ["mean", "std", "p95"] {
                header.push(format!("{}.{s}", self.columns[c]));
            }
        }
        header.extend(["mean_psd.runs".into(), "mean_psd.weighted_rms_wk".into()]);
        for k in 1..=n_criteria {
            for f in ["name", "worst_ratio", "pass"] {
                header.push(format!("mean_psd.criteria.{k}.{f}"));
            }
        }
        let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
        let path = dir.join("stats.csv");
        let mut w = std::io::BufWriter::new(
            std::fs::File::create(&path).with_context(|| format!("cannot create {}", path.display()))?,
        );
        w.write_all(csv_line(header.iter().map(String::as_str)).as_bytes())?;
        for (g, group) in self.groups.iter().enumerate() {
            let mut cells: Vec<String> = group.values.clone();
            cells.extend([group.runs.to_string(), group.ok.to_string()]);
            for &c in &used {
                let (m, s, p) = describe(&group.columns[c]);
                cells.extend([num(m), num(s), num(p)]);
            }
            match &means[g] {
                Some(m) => {
                    cells.extend([m.runs.to_string(), num(Some(m.weighted_rms_wk))]);
                    for k in 0..n_criteria {
                        match m.criteria.get(k) {
                            Some((name, ratio, pass)) => {
                                cells.extend([name.clone(), num(*ratio), pass.to_string()])
                            }
                            None => cells.extend([String::new(), String::new(), String::new()]),
                        }
                    }
                }
                None => cells.extend(std::iter::repeat_n(String::new(), 2 + 3 * n_criteria)),
            }
            w.write_all(csv_line(cells.iter().map(String::as_str)).as_bytes())?;
        }
        w.flush()
            .with_context(|| format!("cannot write {}", path.display()))?;
        if means.iter().any(Option::is_some) {
            let path = dir.join("stats_psd.csv");
            let mut w = std::io::BufWriter::new(
                std::fs::File::create(&path).with_context(|| format!("cannot create {}", path.display()))?,
            );
            let mut head = self.other_keys.clone();
            head.extend([
                "frequency_hz".into(),
                "psd_m2_s4_per_hz".into(),
                "psd_g2_per_hz".into(),
            ]);
            w.write_all(csv_line(head.iter().map(String::as_str)).as_bytes())?;
            let g2 = 1.0 / (STANDARD_GRAVITY * STANDARD_GRAVITY);
            for (group, m) in self.groups.iter().zip(&means) {
                let Some(m) = m else { continue };
                for (f, d) in m.psd.frequency_hz.iter().zip(&m.psd.density) {
                    let mut cells = group.values.clone();
                    cells.extend([format!("{f}"), format!("{d}"), format!("{}", d * g2)]);
                    w.write_all(csv_line(cells.iter().map(String::as_str)).as_bytes())?;
                }
            }
            w.flush()
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        Ok(Report {
            key: self.plan.key.clone(),
            other_keys: self.other_keys.clone(),
            groups: self
                .groups
                .iter()
                .zip(means)
                .map(|(g, m)| GroupReport {
                    values: g.values.clone(),
                    runs: g.runs,
                    ok: g.ok,
                    mean_psd: m,
                })
                .collect(),
        })
    }
}

/// One group as reported.
pub(super) struct GroupReport {
    /// Values of the other keys.
    pub values: Vec<String>,
    /// Runs, and `ok` runs.
    pub runs: usize,
    pub ok: usize,
    /// The mean PSD and its verdicts.
    pub mean_psd: Option<MeanPsd>,
}

/// The statistics as the page, the plots and `sweep.json` show them.
pub(super) struct Report {
    /// The key the statistics are over.
    pub key: String,
    /// The keys that tell groups apart.
    pub other_keys: Vec<String>,
    /// The groups, in grid order.
    pub groups: Vec<GroupReport>,
}

impl Report {
    /// Name of group `g`: `key = value, ...`, or "all runs".
    pub fn group_name(&self, g: usize) -> String {
        if self.other_keys.is_empty() {
            return "all runs".into();
        }
        let mut s = String::new();
        for (i, (k, v)) in self.other_keys.iter().zip(&self.groups[g].values).enumerate() {
            let _ = write!(s, "{}{k} = {v}", if i > 0 { ", " } else { "" });
        }
        s
    }

    /// The `stats` object of `sweep.json`.
    pub fn json(&self) -> Value {
        let groups: Vec<Value> = self
            .groups
            .iter()
            .map(|g| {
                let values: serde_json::Map<String, Value> = self
                    .other_keys
                    .iter()
                    .zip(&g.values)
                    .map(|(k, v)| (k.clone(), Value::String(v.clone())))
                    .collect();
                json!({
                    "values": values,
                    "runs": g.runs,
                    "ok": g.ok,
                    "mean_psd": g.mean_psd.as_ref().map(|m| json!({
                        "runs": m.runs,
                        "weighted_rms_wk": crate::output::num(m.weighted_rms_wk),
                        "criteria": m.criteria.iter().map(|(n, r, p)| json!({"name": n, "worst_ratio": r.map(crate::output::num), "pass": p})).collect::<Vec<_>>(),
                    })),
                })
            })
            .collect();
        json!({
            "key": self.key,
            "files": ["stats.csv", "stats_psd.csv"],
            "groups": groups,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn describe_matches_the_definitions() {
        // 1..=20: mean 10.5, sample variance n(n+1)/12 = 35, p95 at h = 18.05: 19.05.
        let v: Vec<f64> = (1..=20).map(f64::from).collect();
        let (m, s, p) = describe(&v);
        assert_eq!(m, Some(10.5));
        assert!((s.unwrap() - 35f64.sqrt()).abs() < 1e-12);
        assert!((p.unwrap() - 19.05).abs() < 1e-12);
        // Order does not matter; one value has no spread.
        let mut r = v.clone();
        r.reverse();
        assert_eq!(describe(&r).2, p);
        assert_eq!(describe(&[3.0]), (Some(3.0), None, Some(3.0)));
        assert_eq!(describe(&[]), (None, None, None));
    }

    #[test]
    fn the_95th_percentile_is_the_former_arithmetic() {
        assert_eq!(95.0 / 100.0, 0.95);
        for n in 1..60 {
            let v: Vec<f64> = (0..n)
                .map(|i| ((i * 37) % 11) as f64 * 0.1 + i as f64 / 7.0)
                .collect();
            let mut s = v.clone();
            s.sort_by(f64::total_cmp);
            let h = 0.95 * (n - 1) as f64;
            let lo = h.floor() as usize;
            let hi = (lo + 1).min(n - 1);
            let p95 = s[lo] + (h - lo as f64) * (s[hi] - s[lo]);
            assert_eq!(percentile(&v, 95.0).to_bits(), p95.to_bits(), "{n}");
        }
    }
}
