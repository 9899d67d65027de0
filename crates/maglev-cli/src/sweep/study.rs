//! What a complete table shows: key metrics against the first varied key (SVG plots, one line
//! per value of the other keys), the worst grid point, and for speed studies the resonance
//! speeds the guideway predicts.
//!
//! Resonance speeds. A vehicle crossing spans of length L excites the guideway at the
//! span-passing frequency v/L and its harmonics; a row of loads (magnets, or moving forces) at
//! pitch d excites it at v/d. Mode n (natural frequency f_n) resonates when a harmonic k of
//! these meets f_n:
//!
//! - span passing: v = f_n L / k;
//! - load spacing: v = f_n d / k;
//!
//! for k = 1..=[`HARMONICS`] and the [`MODES`] lowest distinct guideway frequencies. For a
//! moving force on a simply supported span the k = 1 span-passing speed is Fryba's
//! alpha = v / (2 f_1 L) = 0.5.

use super::grid::{Axis, Grid};
use super::table::Status;
use super::TableRow;
use crate::scenario::{Loaded, KEYS};
use anyhow::{anyhow, Result};
use maglev_core::guideway::Guideway;
use maglev_core::scenario::Scenario;
use maglev_core::vehicle::Vehicle;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::fmt::Write as _;

/// Guideway modes used for resonance speeds.
pub const MODES: usize = 6;
/// Harmonics k used for resonance speeds.
pub const HARMONICS: usize = 4;
/// The key of speed studies.
const SPEED: &str = "motion.speed";
/// At most this many `ride.*` columns are plotted.
const MAX_RIDE_PLOTS: usize = 12;

/// The guideway and vehicle figures resonance speeds come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Basis {
    /// The [`MODES`] lowest distinct guideway natural frequencies (Hz).
    pub frequencies_hz: Vec<f64>,
    /// Distinct span lengths L (m).
    pub span_lengths: Vec<f64>,
    /// Smallest spacing d between distinct load points along the vehicle (m): magnets or
    /// moving forces; none for a single load point.
    pub load_pitch: Option<f64>,
}

/// One predicted resonance speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Resonance {
    /// `span_passing` or `load_spacing`.
    pub excitation: &'static str,
    /// Mode number among the distinct frequencies (from 1).
    pub mode: usize,
    /// f_n (Hz).
    pub frequency_hz: f64,
    /// L or d (m).
    pub length: f64,
    /// Harmonic k.
    pub k: usize,
    /// v = f_n length / k (m/s).
    pub speed: f64,
}

impl Basis {
    /// The figures of a scenario; `None` if its guideway cannot be built.
    pub fn of(s: &Scenario) -> Option<Self> {
        let g = Guideway::new(s.guideway.clone()).ok()?;
        let mut frequencies_hz: Vec<f64> = Vec::new();
        for f in g.frequencies_hz() {
            if frequencies_hz.len() == MODES {
                break;
            }
            if frequencies_hz.last().is_none_or(|&l| f > l * (1.0 + 1e-6)) {
                frequencies_hz.push(f);
            }
        }
        let offsets: Vec<f64> = match &s.vehicle {
            Vehicle::MovingForce(f) => f.iter().map(|p| p.offset).collect(),
            Vehicle::SprungMass(_) => vec![0.0],
            Vehicle::Maglev(v, _) => (0..v.magnets.len()).map(|j| v.magnet_offset(j)).collect(),
        };
        Some(Self {
            frequencies_hz,
            span_lengths: distinct(s.guideway.spans.clone()),
            // Rounded to the nanometre: 3.03 - 1.53 is 1.5, not 1.4999999999999996.
            load_pitch: distinct(offsets)
                .windows(2)
                .map(|w| ((w[1] - w[0]) * 1e9).round() / 1e9)
                .min_by(f64::total_cmp),
        })
    }

    /// The figures of the first grid point that loads (`load(run)`), in grid order, so every
    /// shard finds the same; `load` is called at most once per point.
    pub fn of_first_valid(grid: &Grid, mut load: impl FnMut(usize) -> Option<Loaded>) -> Option<Self> {
        (0..grid.len().min(1000)).find_map(|r| load(r).and_then(|l| Self::of(&l.scenario)))
    }

    /// Resonance speeds within `[lo, hi]` (m/s), ascending.
    pub fn speeds(&self, lo: f64, hi: f64) -> Vec<Resonance> {
        let mut out = Vec::new();
        let lengths = self
            .span_lengths
            .iter()
            .map(|&l| ("span_passing", l))
            .chain(self.load_pitch.map(|d| ("load_spacing", d)));
        for (excitation, length) in lengths {
            for (n, &f) in self.frequencies_hz.iter().enumerate() {
                for k in 1..=HARMONICS {
                    let speed = f * length / k as f64;
                    if speed >= lo && speed <= hi {
                        out.push(Resonance {
                            excitation,
                            mode: n + 1,
                            frequency_hz: f,
                            length,
                            k,
                            speed,
                        });
                    }
                }
            }
        }
        out.sort_by(|a, b| a.speed.total_cmp(&b.speed));
        out
    }
}

/// Sorted, without near-duplicates (relative 1e-9).
fn distinct(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::new();
    for x in v {
        if out
            .last()
            .is_none_or(|&l| (x - l).abs() > 1e-9 * x.abs().max(1.0))
        {
            out.push(x);
        }
    }
    out
}

/// Unit of a scenario key, from the key reference (`vehicle.magnets[0].mass` -> kg).
fn unit_of(key: &str) -> Option<&'static str> {
    let mut generic = String::new();
    let mut in_index = false;
    for c in key.chars() {
        match c {
            '[' => {
                in_index = true;
                generic.push_str("[]");
            }
            ']' => in_index = false,
            _ if in_index => {}
            _ => generic.push(c),
        }
    }
    KEYS.iter()
        .find(|k| k.key == generic)
        .map(|k| k.unit)
        .filter(|u| *u != "-")
}

/// A value each run is judged by.
struct Metric {
    /// Name (also the plot's file name).
    name: String,
    /// Axis label, with unit.
    label: String,
    /// Columns it is read from: one, or several of which the largest counts.
    columns: Vec<String>,
}

/// One run as the report needs it.
struct Point {
    run: usize,
    status: Status,
    reason: String,
    axes: Vec<String>,
    values: Vec<Option<f64>>,
}

/// The key metrics of every run, gathered while the table is written.
pub struct Study {
    axes: Vec<String>,
    metrics: Vec<Metric>,
    points: Vec<Point>,
}

/// The worst grid point.
pub struct Worst {
    metric: String,
    label: String,
    value: f64,
    run: usize,
    point: Vec<(String, String)>,
}

/// What the report says beyond the table.
pub struct Report {
    worst: Option<Worst>,
    /// `motion.speed` is a varied key.
    speed_varied: bool,
    basis: Option<Basis>,
    resonances: Vec<Resonance>,
}

impl Report {
    /// For `sweep.json`.
    pub fn json(&self) -> serde_json::Value {
        json!({
            "worst": self.worst.as_ref().map(|w| json!({
                "metric": w.metric,
                "label": w.label,
                "value": w.value,
                "run": w.run,
                "point": w.point.iter().map(|(k, v)| json!({"key": k, "value": v})).collect::<Vec<_>>(),
            })),
            "resonance_speeds": self.speed_varied.then(|| json!({
                "formula": "span passing v = f_n L / k; load spacing v = f_n d / k",
                "in_swept_range": self.resonances,
            })),
        })
    }

    /// Print the worst point and the resonance speeds.
    pub fn print(&self) {
        if let Some(w) = &self.worst {
            let what = if self.speed_varied {
                "worst speed"
            } else {
                "worst point"
            };
            let at: Vec<String> = w.point.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            println!(
                "{what}: {} (run {}): {} {}",
                at.join(", "),
                w.run,
                w.label,
                significant(w.value)
            );
        }
        if self.speed_varied {
            if self.resonances.is_empty() {
                println!("no resonance speed (v = f_n L / k, v = f_n d / k) in the swept range");
            } else {
                println!("resonance speeds in the swept range (span passing v = f_n L / k, load spacing v = f_n d / k):");
                for r in &self.resonances {
                    println!(
                        "  {:9.3} m/s  {:<13} mode {} ({:.3} Hz)  {} = {} m  k = {}",
                        r.speed,
                        r.excitation.replace('_', " "),
                        r.mode,
                        r.frequency_hz,
                        if r.excitation == "span_passing" { "L" } else { "d" },
                        r.length,
                        r.k
                    );
                }
            }
        }
    }
}

/// One plot.
pub struct Plot {
    /// File stem under `plots/`.
    pub file: String,
    /// SVG text.
    pub svg: String,
}

impl Study {
    /// Pick the metrics from the table's columns.
    pub fn new(header: &[String], axes: &[String]) -> Self {
        let mut metrics = Vec::new();
        let has = |c: &str| header.iter().any(|h| h == c);
        for (c, label) in [
            ("max_abs_body_accel", "peak body vertical acceleration (m/s2)"),
            ("min_gap", "minimum air gap (m)"),
            ("max_gap", "maximum air gap (m)"),
        ] {
            if has(c) {
                metrics.push(Metric {
                    name: c.into(),
                    label: label.into(),
                    columns: vec![c.into()],
                });
            }
        }
        for (field, name, label) in [
            (
                "dynamic_amplification",
                "max_dynamic_amplification",
                "largest dynamic amplification factor over spans",
            ),
            (
                "midspan_max_deflection",
                "max_midspan_deflection",
                "largest mid-span deflection over spans (m)",
            ),
        ] {
            let cols: Vec<String> = header
                .iter()
                .filter(|h| {
                    let p: Vec<&str> = h.split('.').collect();
                    p.len() == 3 && p[0] == "spans" && p[1].parse::<usize>().is_ok() && p[2] == field
                })
                .cloned()
                .collect();
            if !cols.is_empty() {
                metrics.push(Metric {
                    name: name.into(),
                    label: label.into(),
                    columns: cols,
                });
            }
        }
        for c in header
            .iter()
            .filter(|h| h.starts_with("ride."))
            .take(MAX_RIDE_PLOTS)
        {
            metrics.push(Metric {
                name: c.replace(['.', '[', ']'], "_"),
                label: c.clone(),
                columns: vec![c.clone()],
            });
        }
        Self {
            axes: axes.to_vec(),
            metrics,
            points: Vec::new(),
        }
    }

    /// Take one row (in grid order).
    pub fn add(&mut self, row: &TableRow, status: Status) {
        let num = |c: &str| row.get(c).parse::<f64>().ok().filter(|v| v.is_finite());
        let values = self
            .metrics
            .iter()
            .map(|m| m.columns.iter().filter_map(|c| num(c)).max_by(f64::total_cmp))
            .collect();
        self.points.push(Point {
            run: row.run,
            status,
            reason: row.get(super::REASON).to_string(),
            axes: self.axes.iter().map(|a| row.get(a).to_string()).collect(),
            values,
        });
    }

    /// The worst point (largest peak body acceleration, or else largest dynamic amplification,
    /// among the runs that ended `ok`) and the resonance speeds in the swept range.
    pub fn report(&self, basis: Option<&Basis>) -> Report {
        let pick = ["max_abs_body_accel", "max_dynamic_amplification"]
            .iter()
            .find_map(|name| {
                let m = self.metrics.iter().position(|m| m.name == *name)?;
                let best = self
                    .points
                    .iter()
                    .filter(|p| p.status == Status::Ok)
                    .filter_map(|p| p.values[m].map(|v| (p, v)))
                    .fold(None, |acc: Option<(&Point, f64)>, (p, v)| match acc {
                        Some((_, bv)) if bv >= v => acc,
                        _ => Some((p, v)),
                    })?;
                Some((m, best))
            });
        let worst = pick.map(|(m, (p, v))| Worst {
            metric: self.metrics[m].name.clone(),
            label: self.metrics[m].label.clone(),
            value: v,
            run: p.run,
            point: self.axes.iter().cloned().zip(p.axes.iter().cloned()).collect(),
        });
        let speed = self.axes.iter().position(|a| a == SPEED);
        let resonances = match (basis, speed) {
            (Some(b), Some(i)) => {
                let xs: Vec<f64> = self
                    .points
                    .iter()
                    .filter_map(|p| p.axes[i].parse().ok())
                    .collect();
                let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                b.speeds(lo, hi)
            }
            _ => Vec::new(),
        };
        Report {
            worst,
            speed_varied: speed.is_some(),
            basis: basis.cloned(),
            resonances,
        }
    }

    /// One SVG per metric that has a value in some `ok` run, against the first varied key.
    pub fn plots(&self, report: &Report) -> Result<Vec<Plot>> {
        crate::plots::register_font();
        let ok: Vec<&Point> = self.points.iter().filter(|p| p.status == Status::Ok).collect();
        let numeric = ok.iter().all(|p| p.axes[0].parse::<f64>().is_ok());
        let mut categories: Vec<String> = Vec::new();
        let x_of = |p: &Point, cats: &mut Vec<String>| -> f64 {
            if numeric {
                p.axes[0].parse().expect("numeric")
            } else {
                match cats.iter().position(|c| *c == p.axes[0]) {
                    Some(i) => i as f64,
                    None => {
                        cats.push(p.axes[0].clone());
                        (cats.len() - 1) as f64
                    }
                }
            }
        };
        let xs: Vec<f64> = ok.iter().map(|p| x_of(p, &mut categories)).collect();
        let series_name = |p: &Point| -> String {
            self.axes[1..]
                .iter()
                .zip(&p.axes[1..])
                .map(|(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let x_key = &self.axes[0];
        let x_label = match unit_of(x_key) {
            Some(u) => format!("{x_key} ({u})"),
            None => x_key.clone(),
        };
        let mut out = Vec::new();
        for (m, metric) in self.metrics.iter().enumerate() {
            let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
            for (p, &x) in ok.iter().zip(&xs) {
                let Some(y) = p.values[m] else { continue };
                let name = series_name(p);
                match lines.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, pts)) => pts.push((x, y)),
                    None => lines.push((name, vec![(x, y)])),
                }
            }
            if lines.is_empty() {
                continue;
            }
            for (_, pts) in &mut lines {
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
            let title = format!("{} against {x_key}", metric.label);
            let svg = svg_plot(
                &title,
                &x_label,
                &metric.label,
                &lines,
                if x_key == SPEED { &report.resonances } else { &[] },
                &categories,
            )?;
            out.push(Plot {
                file: metric.name.clone(),
                svg,
            });
        }
        Ok(out)
    }

    /// The self-contained HTML page: summary, resonance speeds, plots (inline SVG) and the
    /// table of key metrics (every column is in sweep.csv).
    pub fn html(&self, name: &str, source: &str, axes: &[Axis], report: &Report, plots: &[Plot]) -> String {
        let mut h = String::new();
        let e = crate::report::esc;
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Sweep of {}</title>\n<style>\nbody {{ font-family: sans-serif; margin: 2em; color: #222; }}\ntable {{ border-collapse: collapse; font-size: 0.85em; }}\nth, td {{ border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }}\nth {{ background: #f0f0f0; }}\ntr.failed td, tr.invalid td, tr.error td {{ background: #fde8e8; }}\ntd.reason {{ text-align: left; }}\nfigure {{ display: inline-block; margin: 0.5em; }}\n</style>\n</head>\n<body>\n<h1>Sweep of {}</h1>\n<p>Scenario <code>{}</code>; {} runs, the grid of ",
            e(name),
            e(name),
            e(source),
            self.points.len()
        );
        let desc: Vec<String> = axes
            .iter()
            .map(|a| format!("<code>{}</code> ({} values)", e(&a.key), a.values.len()))
            .collect();
        let _ = writeln!(
            h,
            "{} (the first key varies slowest).</p>",
            desc.join(" &times; ")
        );
        let count = |s: Status| self.points.iter().filter(|p| p.status == s).count();
        let _ = writeln!(
            h,
            "<p>{} ok, {} failed, {} invalid, {} internal errors. Every column of every run is in <code>sweep.csv</code>.</p>",
            count(Status::Ok),
            count(Status::Failed),
            count(Status::Invalid),
            count(Status::Error)
        );
        if let Some(w) = &report.worst {
            let at: Vec<String> = w
                .point
                .iter()
                .map(|(k, v)| format!("{} = {}", e(k), e(v)))
                .collect();
            let _ = writeln!(
                h,
                "<p><b>Worst {}:</b> {} (run {}): {} {}</p>",
                if report.speed_varied { "speed" } else { "point" },
                at.join(", "),
                w.run,
                e(&w.label),
                significant(w.value)
            );
        }
        if report.speed_varied {
            let _ = writeln!(h, "<h2>Resonance speeds</h2>\n<p>Span passing v = f<sub>n</sub> L / k, load spacing v = f<sub>n</sub> d / k, for the {MODES} lowest distinct guideway frequencies and k = 1..{HARMONICS}, within the swept range (dashed lines in the plots against <code>motion.speed</code>: red span passing, blue load spacing).</p>");
            if let Some(b) = &report.basis {
                let _ = writeln!(
                    h,
                    "<p>Guideway frequencies {} Hz; span lengths {} m; load pitch d {}.</p>",
                    b.frequencies_hz
                        .iter()
                        .map(|f| format!("{f:.3}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    b.span_lengths
                        .iter()
                        .map(|l| l.to_string())
                        .collect::<Vec<_>>()
                        .join(", "),
                    b.load_pitch
                        .map_or("none (one load point)".into(), |d| format!("{d} m"))
                );
            }
            if report.resonances.is_empty() {
                let _ = writeln!(h, "<p>None in the swept range.</p>");
            } else {
                let _ = writeln!(h, "<table>\n<tr><th>speed (m/s)</th><th>excitation</th><th>mode</th><th>f<sub>n</sub> (Hz)</th><th>L or d (m)</th><th>k</th></tr>");
                for r in &report.resonances {
                    let _ = writeln!(
                        h,
                        "<tr><td>{:.3}</td><td>{}</td><td>{}</td><td>{:.3}</td><td>{}</td><td>{}</td></tr>",
                        r.speed,
                        r.excitation.replace('_', " "),
                        r.mode,
                        r.frequency_hz,
                        r.length,
                        r.k
                    );
                }
                let _ = writeln!(h, "</table>");
            }
        }
        if !plots.is_empty() {
            let _ = writeln!(h, "<h2>Plots</h2>");
            for p in plots {
                let _ = writeln!(h, "<figure>\n{}\n</figure>", p.svg);
            }
        }
        let _ = writeln!(h, "<h2>Runs</h2>\n<table>\n<tr><th>run</th>");
        for a in &self.axes {
            let _ = write!(h, "<th>{}</th>", e(a));
        }
        let _ = write!(h, "<th>status</th>");
        for m in &self.metrics {
            let _ = write!(h, "<th>{}</th>", e(&m.name));
        }
        let _ = writeln!(h, "<th>reason</th></tr>");
        for p in &self.points {
            let _ = write!(h, "<tr class=\"{}\"><td>{}</td>", p.status.as_str(), p.run);
            for a in &p.axes {
                let _ = write!(h, "<td>{}</td>", e(a));
            }
            let _ = write!(h, "<td>{}</td>", p.status.as_str());
            for v in &p.values {
                let _ = write!(h, "<td>{}</td>", v.map_or(String::new(), |v| format!("{v:.6}")));
            }
            let _ = writeln!(h, "<td class=\"reason\">{}</td></tr>", e(&p.reason));
        }
        let _ = writeln!(h, "</table>\n</body>\n</html>");
        h
    }
}

/// `v` to 6 significant digits.
fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (5 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// Line colours (colour-blind friendly, Okabe-Ito), cycled.
const COLORS: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (230, 159, 0),
    (0, 158, 115),
    (204, 121, 167),
    (86, 180, 233),
    (213, 94, 0),
    (240, 228, 66),
    (0, 0, 0),
];

/// Lines beyond this many are drawn but not named in the legend.
const MAX_LEGEND: usize = 12;

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    } else {
        let pad = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        (lo - pad, hi + pad)
    }
}

fn svg_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[(String, Vec<(f64, f64)>)],
    marks: &[Resonance],
    categories: &[String],
) -> Result<String> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| anyhow!("cannot draw the plot {title}: {e}");
    let all = lines.iter().flat_map(|(_, p)| p.iter());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let (x0, x1) = padded(x0, x1);
    let (y0, y1) = padded(y0, y1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 460)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        let cat_label = |x: &f64| -> String {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                categories.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let num_label = |x: &f64| format!("{x}");
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(x_label).y_desc(y_label);
        if categories.is_empty() {
            mesh.x_label_formatter(&num_label);
        } else {
            mesh.x_label_formatter(&cat_label)
                .x_labels(categories.len() * 4 + 1);
        }
        mesh.light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| err(&e))?;
        // Marks at (nearly) the same speed share one line and one label.
        let mut merged: Vec<(f64, &'static str, String)> = Vec::new();
        for r in marks {
            let label = format!(
                "f{}{}/{}",
                r.mode,
                if r.excitation == "span_passing" { "L" } else { "d" },
                r.k
            );
            match merged.last_mut() {
                Some((v, e, l)) if *e == r.excitation && (r.speed - *v).abs() <= 0.002 * (x1 - x0) => {
                    l.push_str(", ");
                    l.push_str(&label);
                }
                _ => merged.push((r.speed, r.excitation, label)),
            }
        }
        for (i, (speed, excitation, label)) in merged.into_iter().enumerate() {
            let color = if excitation == "span_passing" {
                RGBColor(200, 30, 30)
            } else {
                RGBColor(30, 60, 200)
            };
            chart
                .draw_series(DashedLineSeries::new(
                    [(speed, y0), (speed, y1)],
                    6,
                    4,
                    color.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    // Staggered so that labels of neighbouring marks do not overlap.
                    (speed, y1 - (i % 3) as f64 * 0.04 * (y1 - y0)),
                    ("sans-serif", 11).into_font().color(&color),
                )))
                .map_err(|e| err(&e))?;
        }
        let named = lines.len() > 1 || !lines[0].0.is_empty();
        for (i, (name, pts)) in lines.iter().enumerate() {
            let (r, g, b) = COLORS[i % COLORS.len()];
            let color = RGBColor(r, g, b);
            let s = chart
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
                .map_err(|e| err(&e))?;
            if named && i < MAX_LEGEND {
                s.label(name.clone())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color.stroke_width(2)));
            }
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .map_err(|e| err(&e))?;
        }
        if named {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resonance_speeds_follow_the_formulas() {
        let b = Basis {
            frequencies_hz: vec![3.4, 13.6],
            span_lengths: vec![27.0],
            load_pitch: Some(1.5),
        };
        let all = b.speeds(0.0, 1e9);
        assert_eq!(all.len(), 2 * 2 * HARMONICS);
        let find = |e: &str, n: usize, k: usize| {
            all.iter()
                .find(|r| r.excitation == e && r.mode == n && r.k == k)
                .unwrap()
                .speed
        };
        assert!((find("span_passing", 1, 1) - 3.4 * 27.0).abs() < 1e-12);
        assert!((find("span_passing", 2, 3) - 13.6 * 27.0 / 3.0).abs() < 1e-12);
        assert!((find("load_spacing", 2, 2) - 13.6 * 1.5 / 2.0).abs() < 1e-12);
        assert!(all.windows(2).all(|w| w[0].speed <= w[1].speed));
        let some = b.speeds(20.0, 50.0);
        assert!(some.iter().all(|r| (20.0..=50.0).contains(&r.speed)));
        // f_1 L / 2 = 45.9 m/s.
        assert!(some.iter().any(|r| r.excitation == "span_passing" && r.k == 2));
    }

    #[test]
    fn units_come_from_the_key_reference() {
        assert_eq!(unit_of("motion.speed"), Some("m/s"));
        assert_eq!(unit_of("vehicle.magnets[3].mass"), Some("kg"));
        assert_eq!(unit_of("guideway.support"), None);
    }
}
