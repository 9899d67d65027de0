//! What `--stats` adds to the page and the plots: per group of runs (the values of the keys
//! other than the statistics' key), each key metric's mean, standard deviation and 95th
//! percentile over the group's `ok` runs, and the mean body-acceleration PSD against the limit
//! curves.

use super::figures::Plot;
use super::{significant, Point, Study};
use crate::sweep::stats::{describe, Report};
use crate::sweep::table::Status;
use anyhow::{anyhow, Result};
use maglev_core::ride::STANDARD_GRAVITY;
use std::fmt::Write as _;

/// The points of one line.
type Line = Vec<(f64, f64)>;

impl Study {
    /// The `ok` points of each group, groups in order of first appearance (grid order), and
    /// the index of the statistics' key among the study's axes.
    fn groups(&self, key: &str) -> Vec<Vec<&Point>> {
        let at = self.axes.iter().position(|a| a == key);
        let mut names: Vec<Vec<&str>> = Vec::new();
        let mut out: Vec<Vec<&Point>> = Vec::new();
        for p in &self.points {
            let name: Vec<&str> = (0..p.axes.len())
                .filter(|&i| Some(i) != at)
                .map(|i| p.axes[i].as_str())
                .collect();
            let g = match names.iter().position(|n| *n == name) {
                Some(g) => g,
                None => {
                    names.push(name);
                    out.push(Vec::new());
                    out.len() - 1
                }
            };
            if p.status == Status::Ok {
                out[g].push(p);
            }
        }
        out
    }

    /// Metric `m`'s values over `points`.
    fn values_of(points: &[&Point], m: usize) -> Vec<f64> {
        points.iter().filter_map(|p| p.values[m]).collect()
    }

    /// The page's statistics section.
    pub(crate) fn stats_html(&self, r: &Report) -> String {
        let e = crate::report::esc;
        let groups = self.groups(&r.key);
        let metrics: Vec<usize> = (0..self.metrics.len())
            .filter(|&m| groups.iter().any(|g| !Self::values_of(g, m).is_empty()))
            .collect();
        let mut h = String::new();
        let _ = writeln!(
            h,
            "<h2>Statistics over <code>{}</code></h2>\n<p>For each group of runs (the values of the other keys): mean &plusmn; sample standard deviation [95th percentile] of each metric over the group's ok runs, and the ride verdicts of the group's mean body-acceleration PSD (the PSDs of its ok runs averaged bin by bin). Every numeric summary column is in <code>stats.csv</code>, the mean PSDs in <code>stats_psd.csv</code>.</p>\n<div class=\"wide\">\n<table>\n<tr><th>group</th><th>ok / runs</th>",
            e(&r.key)
        );
        for &m in &metrics {
            let spec = &self.metrics[m].spec;
            let _ = write!(h, "<th title=\"{}\">{}</th>", e(&spec.labelled()), e(spec.short));
        }
        let _ = writeln!(h, "<th>mean PSD: a<sub>w</sub> (Wk), worst PSD / limit</th></tr>");
        for (g, pts) in groups.iter().enumerate() {
            let Some(gr) = r.groups.get(g) else { break };
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{} / {}</td>",
                e(&r.group_name(g)),
                gr.ok,
                gr.runs
            );
            for &m in &metrics {
                let (mean, std, p95) = describe(&Self::values_of(pts, m));
                let f = |v: Option<f64>| v.map_or("-".to_string(), significant);
                let _ = write!(h, "<td>{} &plusmn; {} [{}]</td>", f(mean), f(std), f(p95));
            }
            let verdict = gr.mean_psd.as_ref().map_or("-".to_string(), |mp| {
                let mut s = format!("{} m/s<sup>2</sup>", significant(mp.weighted_rms_wk));
                for (name, ratio, pass) in &mp.criteria {
                    let _ = write!(
                        s,
                        "; {}: {} ({})",
                        e(name),
                        ratio.map_or("-".to_string(), significant),
                        if *pass { "pass" } else { "FAIL" }
                    );
                }
                s
            });
            let _ = writeln!(h, "<td>{verdict}</td></tr>");
        }
        let _ = writeln!(h, "</table>\n</div>");
        h
    }

    /// The statistics' plots: the mean PSDs against the limit curves, and, when other keys
    /// vary, each metric's mean and 95th percentile against the first of them.
    pub(crate) fn stats_plots(&self, r: &Report) -> Result<Vec<Plot>> {
        let mut out = Vec::new();
        let g2 = 1.0 / (STANDARD_GRAVITY * STANDARD_GRAVITY);
        let mut series = Vec::new();
        let mut limits_drawn = Vec::new();
        for (g, gr) in r.groups.iter().enumerate().take(12) {
            let Some(mp) = &gr.mean_psd else { continue };
            let points = mp.psd.frequency_hz.iter().zip(&mp.psd.density);
            series.push(crate::plots::Series {
                label: format!("{} ({} runs)", r.group_name(g), mp.runs),
                points: points
                    .filter(|(f, _)| **f > 0.0)
                    .map(|(f, d)| (*f, d * g2))
                    .collect(),
                ..crate::plots::Series::default()
            });
            for (name, v) in &mp.limits {
                if !limits_drawn.contains(name) {
                    limits_drawn.push(name.clone());
                    series.push(crate::plots::Series {
                        label: name.clone(),
                        points: v.clone(),
                        reference: true,
                        ..crate::plots::Series::default()
                    });
                }
            }
        }
        if !series.is_empty() {
            let plot = crate::plots::Plot {
                title: format!("mean body-acceleration PSD over {}", r.key),
                x_label: "frequency (Hz)".into(),
                y_label: "PSD (g2/Hz)".into(),
                series,
                log_log: true,
                ..crate::plots::Plot::default()
            };
            let svg =
                crate::plots::render_svg(&plot).map_err(|e| anyhow!("cannot draw the mean PSD: {e}"))?;
            out.push(Plot {
                file: "stats_mean_psd".into(),
                svg,
            });
        }
        // Metrics against the first other key (numeric), one pair of lines per value of the rest.
        let at = self.axes.iter().position(|a| *a == r.key);
        let Some(x_axis) = (0..self.axes.len()).find(|&i| Some(i) != at) else {
            return Ok(out);
        };
        let groups = self.groups(&r.key);
        for m in 0..self.metrics.len() {
            let spec = &self.metrics[m].spec;
            let mut lines: Vec<(String, Line, Line)> = Vec::new();
            for pts in &groups {
                let Some(p0) = pts.first() else { continue };
                let Ok(x) = p0.axes[x_axis].parse::<f64>() else {
                    return Ok(out);
                };
                let (mean, _, p95) = describe(&Self::values_of(pts, m));
                let (Some(mean), Some(p95)) = (mean, p95) else {
                    continue;
                };
                let name: Vec<String> = (0..self.axes.len())
                    .filter(|&i| Some(i) != at && i != x_axis)
                    .map(|i| format!("{} = {}", self.axes[i], p0.axes[i]))
                    .collect();
                let name = name.join(", ");
                match lines.iter_mut().find(|l| l.0 == name) {
                    Some(l) => {
                        l.1.push((x, mean));
                        l.2.push((x, p95));
                    }
                    None => lines.push((name, vec![(x, mean)], vec![(x, p95)])),
                }
            }
            if lines.iter().all(|l| l.1.len() < 2) {
                continue;
            }
            let mut series = Vec::new();
            for (i, (name, mean, p95)) in lines.into_iter().enumerate().take(8) {
                let color = Some(super::figures::color(i));
                let sep = if name.is_empty() { "" } else { ", " };
                series.push(crate::plots::Series {
                    label: format!("mean{sep}{name}"),
                    points: mean,
                    color,
                    markers: true,
                    ..crate::plots::Series::default()
                });
                series.push(crate::plots::Series {
                    label: format!("95th percentile{sep}{name}"),
                    points: p95,
                    color,
                    dashed: true,
                    markers: true,
                    ..crate::plots::Series::default()
                });
            }
            let x_key = &self.axes[x_axis];
            let x_label = match super::figures::unit_of(x_key) {
                Some(u) => format!("{x_key} ({u})"),
                None => x_key.clone(),
            };
            let plot = crate::plots::Plot {
                title: format!("{} over {}: mean and 95th percentile", spec.label, r.key),
                x_label,
                y_label: spec.labelled(),
                series,
                ..crate::plots::Plot::default()
            };
            let svg = crate::plots::render_svg(&plot)
                .map_err(|e| anyhow!("cannot draw the statistics of {}: {e}", spec.name))?;
            out.push(Plot {
                file: format!("stats_{}", spec.name),
                svg,
            });
        }
        Ok(out)
    }
}
