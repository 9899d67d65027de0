//! What a complete table shows: key metrics against the first varied key (SVG plots, one line
//! per value of the other keys), the worst grid point, and for speed studies the resonance
//! speeds the guideway predicts.
//!
//! Metrics. [`METRICS`] lists, in order, what is plotted and tabulated in `sweep.html`: peak
//! body acceleration, ISO 2631-1 weighted RMS, Sperling index, RMS acceleration, the worst
//! PSD / limit ratio over the limit curves, minimum and maximum air gap (mm), the largest
//! dynamic amplification factor and mid-span deflection (mm) over the spans. A metric the
//! table has no column for, or whose value is the same in every `ok` run, is not plotted (the
//! page names the constant ones with their value); every column stays in `sweep.csv`.
//!
//! Resonance speeds. A vehicle crossing spans of length L excites the guideway at the
//! span-passing frequency v/L and its harmonics; a row of loads (magnets, or moving forces) at
//! pitch d excites it at v/d; a single load crossing a span of length L meets k half-periods
//! of the fundamental mode in its crossing time L/v. Mode n (natural frequency f_n) resonates
//! when:
//!
//! - span passing: v = f_n L / k (more than one span, or more than one load point);
//! - load spacing: v = f_n d / k (more than one load point);
//! - moving load: v = 2 f_1 L / k (a single load point: one moving force, a sprung mass);
//!
//! for k = 1..=[`HARMONICS`] and the [`MODES`] lowest distinct guideway frequencies. For a
//! moving force on a simply supported span the k = 1 moving-load speed is the critical speed,
//! Fryba's alpha = v / (2 f_1 L) = 1, and k = 2 is alpha = 0.5.

use super::grid::{Axis, Grid};
use super::table::Status;
use super::table::TableRow;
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

/// Where a metric's value comes from in the table.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// One column.
    Column(&'static str),
    /// The largest of `spans.<k>.<field>` over the spans.
    Spans(&'static str),
    /// The largest `ride.criteria.<k>.worst_ratio` over the limit curves.
    Criteria,
}

/// A metric a sweep is judged by.
#[derive(Debug, Clone, Copy)]
pub struct MetricSpec {
    /// Name: the plot's file stem and the metric's name in `sweep.json`.
    pub name: &'static str,
    /// What it is (plot titles, axis labels).
    pub label: &'static str,
    /// Column heading of the page's table.
    pub short: &'static str,
    /// Unit of the plotted value ("-" for none).
    pub unit: &'static str,
    source: Source,
    /// Factor from the table's SI value to `unit`.
    scale: f64,
    /// The smallest value is the worst (the minimum gap); otherwise the largest.
    low_is_worst: bool,
}

impl MetricSpec {
    const fn new(
        name: &'static str,
        label: &'static str,
        short: &'static str,
        unit: &'static str,
        source: Source,
    ) -> Self {
        Self {
            name,
            label,
            short,
            unit,
            source,
            scale: 1.0,
            low_is_worst: false,
        }
    }

    /// Label with its unit.
    fn labelled(&self) -> String {
        if self.unit == "-" {
            self.label.to_string()
        } else {
            format!("{} ({})", self.label, self.unit)
        }
    }
}

/// The metrics a sweep plots and tabulates, in order (see the module documentation).
pub const METRICS: [MetricSpec; 11] = [
    MetricSpec::new(
        "max_abs_body_accel",
        "peak body vertical acceleration",
        "peak |a|",
        "m/s2",
        Source::Column("max_abs_body_accel"),
    ),
    MetricSpec::new(
        "ride_weighted_rms_wk",
        "ISO 2631-1 weighted RMS a_w (Wk)",
        "a_w (Wk)",
        "m/s2",
        Source::Column("ride.weighted_rms_wk"),
    ),
    MetricSpec::new(
        "ride_weighted_rms_wd",
        "ISO 2631-1 weighted RMS a_w (Wd)",
        "a_w (Wd)",
        "m/s2",
        Source::Column("ride.weighted_rms_wd"),
    ),
    MetricSpec::new(
        "ride_sperling_vertical",
        "Sperling index Wz, vertical",
        "Wz",
        "-",
        Source::Column("ride.sperling_vertical"),
    ),
    MetricSpec::new(
        "ride_sperling_lateral",
        "Sperling index Wz, lateral",
        "Wz lat.",
        "-",
        Source::Column("ride.sperling_lateral"),
    ),
    MetricSpec::new(
        "ride_rms_accel",
        "RMS body vertical acceleration",
        "RMS a",
        "m/s2",
        Source::Column("ride.rms_accel"),
    ),
    MetricSpec::new(
        "max_criterion_ratio",
        "worst PSD / limit ratio over the limit curves",
        "PSD / limit",
        "-",
        Source::Criteria,
    ),
    MetricSpec {
        scale: 1e3,
        low_is_worst: true,
        ..MetricSpec::new(
            "min_gap",
            "minimum air gap",
            "min gap",
            "mm",
            Source::Column("min_gap"),
        )
    },
    MetricSpec {
        scale: 1e3,
        ..MetricSpec::new(
            "max_gap",
            "maximum air gap",
            "max gap",
            "mm",
            Source::Column("max_gap"),
        )
    },
    MetricSpec::new(
        "max_dynamic_amplification",
        "largest dynamic amplification factor over spans",
        "DAF",
        "-",
        Source::Spans("dynamic_amplification"),
    ),
    MetricSpec {
        scale: 1e3,
        ..MetricSpec::new(
            "max_midspan_deflection",
            "largest mid-span deflection over spans",
            "max deflection",
            "mm",
            Source::Spans("midspan_max_deflection"),
        )
    },
];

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
    /// Number of spans (0: not recorded, a table of an older version).
    #[serde(default)]
    pub spans: usize,
    /// Number of distinct load positions along the vehicle (0: not recorded).
    #[serde(default)]
    pub load_points: usize,
}

/// One predicted resonance speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Resonance {
    /// `span_passing`, `load_spacing` or `moving_load`.
    pub excitation: &'static str,
    /// Mode number among the distinct frequencies (from 1).
    pub mode: usize,
    /// f_n (Hz).
    pub frequency_hz: f64,
    /// L or d (m).
    pub length: f64,
    /// Harmonic k.
    pub k: usize,
    /// v = f_n length / k, or 2 f_1 L / k for a moving load (m/s).
    pub speed: f64,
}

/// Excitation kinds: name, label of its marks' legend entry, colour.
const EXCITATIONS: [(&str, &str, (u8, u8, u8)); 3] = [
    ("span_passing", "span passing v = f_n L / k", (200, 30, 30)),
    ("load_spacing", "load spacing v = f_n d / k", (30, 60, 200)),
    ("moving_load", "moving load v = 2 f_1 L / k", (130, 40, 160)),
];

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
        let positions = distinct(offsets);
        Some(Self {
            frequencies_hz,
            span_lengths: distinct(s.guideway.spans.clone()),
            // Rounded to the nanometre: 3.03 - 1.53 is 1.5, not 1.4999999999999996.
            load_pitch: positions
                .windows(2)
                .map(|w| ((w[1] - w[0]) * 1e9).round() / 1e9)
                .min_by(f64::total_cmp),
            spans: s.guideway.spans.len(),
            load_points: positions.len(),
        })
    }

    /// The excitations that apply to this guideway and vehicle: span passing with more than
    /// one span or more than one load point, load spacing with more than one load point, the
    /// moving-load speeds with a single load point. A basis without counts (older tables)
    /// keeps span passing and load spacing.
    pub fn excitations(&self) -> Vec<&'static str> {
        let known = self.spans > 0 && self.load_points > 0;
        let mut out = Vec::new();
        if !known || self.spans > 1 || self.load_points > 1 {
            out.push("span_passing");
        }
        if self.load_pitch.is_some() {
            out.push("load_spacing");
        }
        if known && self.load_points == 1 {
            out.push("moving_load");
        }
        out
    }

    /// The figures of the first grid point that loads (`load(run)`), in grid order, so every
    /// shard finds the same; `load` is called at most once per point.
    pub fn of_first_valid(grid: &Grid, mut load: impl FnMut(usize) -> Option<Loaded>) -> Option<Self> {
        (0..grid.len().min(1000)).find_map(|r| load(r).and_then(|l| Self::of(&l.scenario)))
    }

    /// Resonance speeds of the [`excitations`](Self::excitations) that apply, within
    /// `[lo, hi]` (m/s), ascending.
    pub fn speeds(&self, lo: f64, hi: f64) -> Vec<Resonance> {
        let mut out = Vec::new();
        let apply = self.excitations();
        let spans = self.span_lengths.iter().copied();
        let lengths = spans
            .clone()
            .map(|l| ("span_passing", l))
            .chain(self.load_pitch.map(|d| ("load_spacing", d)))
            .chain(spans.map(|l| ("moving_load", l)))
            .filter(|(e, _)| apply.contains(e));
        for (excitation, length) in lengths {
            // The moving load meets half-periods of the fundamental mode: f_1 only.
            let (modes, factor) = if excitation == "moving_load" {
                (1, 2.0)
            } else {
                (self.frequencies_hz.len(), 1.0)
            };
            for (n, &f) in self.frequencies_hz.iter().take(modes).enumerate() {
                for k in 1..=HARMONICS {
                    let speed = factor * f * length / k as f64;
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

/// A metric of this table: its definition and the columns it is read from (one, or several
/// of which the largest counts).
struct Metric {
    spec: MetricSpec,
    columns: Vec<String>,
}

/// One run as the report needs it.
struct Point {
    run: usize,
    status: Status,
    reason: String,
    axes: Vec<String>,
    /// Value of each metric, in the metric's unit.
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

/// Formulas of the resonance speeds, as printed and in `sweep.json`.
const FORMULAS: &str = "span passing v = f_n L / k; load spacing v = f_n d / k; moving load v = 2 f_1 L / k";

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
                "formula": FORMULAS,
                "excitations": self.basis.as_ref().map(Basis::excitations),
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
                println!("no resonance speed ({FORMULAS}) in the swept range");
            } else {
                println!("resonance speeds in the swept range ({FORMULAS}):");
                for r in &self.resonances {
                    println!(
                        "  {:9.3} m/s  {:<13} mode {} ({:.3} Hz)  {} = {} m  k = {}",
                        r.speed,
                        r.excitation.replace('_', " "),
                        r.mode,
                        r.frequency_hz,
                        if r.excitation == "load_spacing" { "d" } else { "L" },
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

/// Whether values differ by more than rounding (relative 1e-9): a metric that does not is
/// constant over the grid.
fn varies(values: &[f64]) -> bool {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    hi - lo > 1e-9 * hi.abs().max(lo.abs())
}

impl Study {
    /// Pick the metrics of [`METRICS`] the table has columns for.
    pub fn new(header: &[String], axes: &[String]) -> Self {
        let metrics = METRICS
            .iter()
            .filter_map(|spec| {
                let columns: Vec<String> = header
                    .iter()
                    .filter(|h| {
                        let p: Vec<&str> = h.split('.').collect();
                        let numbered = |i: usize| p.get(i).is_some_and(|x| x.parse::<usize>().is_ok());
                        match spec.source {
                            Source::Column(c) => h.as_str() == c,
                            Source::Spans(field) => {
                                p.len() == 3 && p[0] == "spans" && numbered(1) && p[2] == field
                            }
                            Source::Criteria => {
                                p.len() == 4
                                    && p[0] == "ride"
                                    && p[1] == "criteria"
                                    && numbered(2)
                                    && p[3] == "worst_ratio"
                            }
                        }
                    })
                    .cloned()
                    .collect();
                (!columns.is_empty()).then_some(Metric { spec: *spec, columns })
            })
            .collect();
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
            .map(|m| {
                m.columns
                    .iter()
                    .filter_map(|c| num(c))
                    .max_by(f64::total_cmp)
                    .map(|v| v * m.spec.scale)
            })
            .collect();
        self.points.push(Point {
            run: row.run,
            status,
            reason: row.get(super::table::REASON).to_string(),
            axes: self.axes.iter().map(|a| row.get(a).to_string()).collect(),
            values,
        });
    }

    /// Values of metric `m` over the `ok` runs.
    fn ok_values(&self, m: usize) -> Vec<f64> {
        self.points
            .iter()
            .filter(|p| p.status == Status::Ok)
            .filter_map(|p| p.values[m])
            .collect()
    }

    /// Indices of the metrics that vary over the `ok` runs (plotted and tabulated), and of
    /// those that have the same value in every `ok` run.
    fn split_metrics(&self) -> (Vec<usize>, Vec<usize>) {
        (0..self.metrics.len())
            .filter(|&m| !self.ok_values(m).is_empty())
            .partition(|&m| varies(&self.ok_values(m)))
    }

    /// The worst point (largest peak body acceleration, or else largest dynamic amplification,
    /// among the runs that ended `ok`) and the resonance speeds in the swept range.
    pub fn report(&self, basis: Option<&Basis>) -> Report {
        let pick = ["max_abs_body_accel", "max_dynamic_amplification"]
            .iter()
            .find_map(|name| {
                let m = self.metrics.iter().position(|m| m.spec.name == *name)?;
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
            metric: self.metrics[m].spec.name.to_string(),
            label: self.metrics[m].spec.labelled(),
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

    /// One SVG per metric that varies over the `ok` runs, against the first varied key: one
    /// line per value of the other keys, the worst point ringed, and against `motion.speed`
    /// the resonance speeds that apply.
    pub fn plots(&self, report: &Report) -> Result<Vec<Plot>> {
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
        let x_unit = unit_of(x_key);
        let x_label = match x_unit {
            Some(u) => format!("{x_key} ({u})"),
            None => x_key.clone(),
        };
        let marks = if x_key == SPEED {
            resonance_marks(&report.resonances)
        } else {
            Vec::new()
        };
        let (varying, _) = self.split_metrics();
        let mut out = Vec::new();
        for m in varying {
            let spec = &self.metrics[m].spec;
            let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
            let mut worst: Option<(f64, f64, &Point)> = None;
            for (p, &x) in ok.iter().zip(&xs) {
                let Some(y) = p.values[m] else { continue };
                let name = series_name(p);
                match lines.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, pts)) => pts.push((x, y)),
                    None => lines.push((name, vec![(x, y)])),
                }
                let worse = |w: f64| if spec.low_is_worst { y < w } else { y > w };
                if worst.is_none_or(|(_, w, _)| worse(w)) {
                    worst = Some((x, y, p));
                }
            }
            for (_, pts) in &mut lines {
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
            let highlight = worst.map(|(x, y, p)| {
                let at = match x_unit {
                    Some(u) => format!("{x_key} = {} {u}", p.axes[0]),
                    None => format!("{x_key} = {}", p.axes[0]),
                };
                let what = if spec.low_is_worst { "lowest" } else { "highest" };
                crate::plots::Highlight {
                    point: (x, y),
                    label: format!("{what}: {} at {at}", significant(y)),
                }
            });
            let named = lines.len() > 1;
            let series = lines
                .into_iter()
                .enumerate()
                .map(|(i, (name, points))| crate::plots::Series {
                    label: if named { name } else { String::new() },
                    points,
                    color: Some(COLORS[i % COLORS.len()]),
                    markers: true,
                    ..crate::plots::Series::default()
                })
                .collect();
            let plot = crate::plots::Plot {
                title: format!("{} against {x_key}", spec.label),
                x_label: x_label.clone(),
                y_label: spec.labelled(),
                series,
                marks: marks.clone(),
                x_categories: if numeric { Vec::new() } else { categories.clone() },
                highlight,
                ..crate::plots::Plot::default()
            };
            let svg = crate::plots::render_svg(&plot)
                .map_err(|e| anyhow!("cannot draw the plot of {}: {e}", spec.name))?;
            out.push(Plot {
                file: spec.name.to_string(),
                svg,
            });
        }
        Ok(out)
    }

    /// The self-contained HTML page: summary, resonance speeds, plots (inline SVG) and the
    /// table of the metrics that vary (every column is in sweep.csv).
    pub fn html(&self, name: &str, source: &str, axes: &[Axis], report: &Report, plots: &[Plot]) -> String {
        let mut h = String::new();
        let e = crate::report::esc;
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Sweep of {}</title>\n<style>\nbody {{ font-family: sans-serif; margin: 2em auto; max-width: 1200px; padding: 0 1em; color: #222; }}\ntable {{ border-collapse: collapse; font-size: 0.85em; }}\nth, td {{ border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }}\nth {{ background: #f0f0f0; vertical-align: bottom; }}\ntd {{ font-variant-numeric: tabular-nums; }}\ntr.failed td, tr.invalid td, tr.error td {{ background: #fde8e8; }}\ntd.reason {{ text-align: left; max-width: 28em; overflow-wrap: anywhere; }}\n.wide {{ max-width: 100%; overflow-x: auto; }}\nfigure {{ margin: 1em 0; }}\nfigure svg {{ width: 100%; max-width: 960px; height: auto; }}\n</style>\n</head>\n<body>\n<h1>Sweep of {}</h1>\n<p>Scenario <code>{}</code>; {} runs, the grid of ",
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
        let (varying, constant) = self.split_metrics();
        if !constant.is_empty() {
            let list: Vec<String> = constant
                .iter()
                .map(|&m| {
                    let spec = &self.metrics[m].spec;
                    let v = self.ok_values(m)[0];
                    let unit = if spec.unit == "-" {
                        String::new()
                    } else {
                        format!(" {}", spec.unit)
                    };
                    format!("{} {}{}", e(spec.label), significant(v), e(&unit))
                })
                .collect();
            let _ = writeln!(
                h,
                "<p>The same in every ok run (not plotted): {}.</p>",
                list.join("; ")
            );
        }
        if report.speed_varied {
            let _ = writeln!(h, "<h2>Resonance speeds</h2>\n<p>Span passing v = f<sub>n</sub> L / k (more than one span or load point), load spacing v = f<sub>n</sub> d / k (more than one load point), moving load v = 2 f<sub>1</sub> L / k (a single load point), for the {MODES} lowest distinct guideway frequencies and k = 1..{HARMONICS}, within the swept range (dashed lines in the plots against <code>motion.speed</code>: red span passing, blue load spacing, purple moving load).</p>");
            if let Some(b) = &report.basis {
                let names: Vec<String> = b.excitations().iter().map(|x| x.replace('_', " ")).collect();
                let _ = writeln!(
                    h,
                    "<p>Guideway frequencies {} Hz; {} span(s) of {} m; {} load point(s), pitch d {}. Applies here: {}.</p>",
                    b.frequencies_hz
                        .iter()
                        .map(|f| format!("{f:.3}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    b.spans,
                    b.span_lengths
                        .iter()
                        .map(|l| l.to_string())
                        .collect::<Vec<_>>()
                        .join(", "),
                    b.load_points,
                    b.load_pitch
                        .map_or("none (one load point)".into(), |d| format!("{d} m")),
                    names.join(", ")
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
        let reasons = self.points.iter().any(|p| !p.reason.is_empty());
        let _ = writeln!(
            h,
            "<h2>Runs</h2>\n<div class=\"wide\">\n<table>\n<tr><th>run</th>"
        );
        for a in &self.axes {
            let _ = write!(h, "<th>{}</th>", e(a));
        }
        let _ = write!(h, "<th>status</th>");
        for &m in &varying {
            let spec = &self.metrics[m].spec;
            let unit = if spec.unit == "-" {
                String::new()
            } else {
                format!("<br>({})", e(spec.unit))
            };
            let _ = write!(
                h,
                "<th title=\"{}\">{}{unit}</th>",
                e(&spec.labelled()),
                e(spec.short)
            );
        }
        if reasons {
            let _ = write!(h, "<th>reason</th>");
        }
        let _ = writeln!(h, "</tr>");
        for p in &self.points {
            let _ = write!(h, "<tr class=\"{}\"><td>{}</td>", p.status.as_str(), p.run);
            for a in &p.axes {
                let _ = write!(h, "<td>{}</td>", e(a));
            }
            let _ = write!(h, "<td>{}</td>", p.status.as_str());
            for &m in &varying {
                let _ = write!(h, "<td>{}</td>", p.values[m].map_or(String::new(), significant));
            }
            if reasons {
                let _ = write!(h, "<td class=\"reason\">{}</td>", e(&p.reason));
            }
            let _ = writeln!(h, "</tr>");
        }
        let _ = writeln!(h, "</table>\n</div>\n</body>\n</html>");
        h
    }
}

/// The vertical marks of the resonance speeds: marks of one excitation at (nearly) the same
/// speed share one line and one label (`f1L/2`, `f3d/1`, `2f1L/2`).
fn resonance_marks(resonances: &[Resonance]) -> Vec<crate::plots::Mark> {
    let (lo, hi) = resonances
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.speed), b.max(r.speed))
        });
    let close = 0.002 * (hi - lo).max(1e-9);
    let mut merged: Vec<(f64, &'static str, String)> = Vec::new();
    for r in resonances {
        let label = match r.excitation {
            "moving_load" => format!("2f{}L/{}", r.mode, r.k),
            "load_spacing" => format!("f{}d/{}", r.mode, r.k),
            _ => format!("f{}L/{}", r.mode, r.k),
        };
        match merged
            .iter_mut()
            .find(|(v, e, _)| *e == r.excitation && (r.speed - *v).abs() <= close)
        {
            Some((_, _, l)) => {
                l.push_str(", ");
                l.push_str(&label);
            }
            None => merged.push((r.speed, r.excitation, label)),
        }
    }
    merged
        .into_iter()
        .map(|(x, excitation, label)| {
            let (_, kind, color) = EXCITATIONS
                .iter()
                .find(|(n, _, _)| *n == excitation)
                .copied()
                .unwrap_or(("", "", (0, 0, 0)));
            crate::plots::Mark {
                x,
                label,
                kind: kind.to_string(),
                color,
            }
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resonance_speeds_follow_the_formulas() {
        let b = Basis {
            frequencies_hz: vec![3.4, 13.6],
            span_lengths: vec![27.0],
            load_pitch: Some(1.5),
            spans: 3,
            load_points: 6,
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

    fn basis(spans: usize, load_points: usize) -> Basis {
        Basis {
            frequencies_hz: vec![3.405, 13.622, 30.657],
            span_lengths: vec![27.0],
            load_pitch: (load_points > 1).then_some(1.5),
            spans,
            load_points,
        }
    }

    fn kinds(b: &Basis) -> Vec<&'static str> {
        let mut k: Vec<&'static str> = b.speeds(0.0, 1e9).iter().map(|r| r.excitation).collect();
        k.sort_unstable();
        k.dedup();
        k
    }

    #[test]
    fn resonance_marks_are_those_that_apply_to_the_case() {
        // One force on one span: no periodic span passing, no load row; the moving-load
        // speeds v = 2 f1 L / k (k = 1: critical speed, alpha = 1; k = 2: alpha = 0.5).
        let single = basis(1, 1);
        assert_eq!(kinds(&single), ["moving_load"]);
        let v = single.speeds(0.0, 1e9);
        assert_eq!(v.len(), HARMONICS);
        for r in &v {
            assert_eq!(r.mode, 1);
            assert!((r.speed - 2.0 * 3.405 * 27.0 / r.k as f64).abs() < 1e-9, "{r:?}");
        }
        // A row of loads on several spans: span passing and load spacing, no moving load.
        assert_eq!(kinds(&basis(3, 6)), ["load_spacing", "span_passing"]);
        // One load point over several spans: span passing and the moving-load speeds.
        assert_eq!(kinds(&basis(3, 1)), ["moving_load", "span_passing"]);
        // Several loads on one span: span passing and load spacing.
        assert_eq!(kinds(&basis(1, 6)), ["load_spacing", "span_passing"]);
        // A basis without the counts (older sweep.json) keeps what was marked before.
        assert_eq!(kinds(&basis(0, 0)), ["span_passing"]);
    }

    #[test]
    fn the_shipped_scenarios_get_their_own_resonances() {
        let mf = crate::scenario::parse(
            include_str!("../../../../scenarios/moving_force.toml"),
            "moving_force.toml",
            "moving_force",
            &[],
        )
        .unwrap();
        let b = Basis::of(&mf.scenario).unwrap();
        assert_eq!((b.spans, b.load_points, b.load_pitch), (1, 1, None));
        assert_eq!(b.excitations(), ["moving_load"]);
        let odu = crate::scenario::load(None, &[]).unwrap();
        let b = Basis::of(&odu.scenario).unwrap();
        // Two bogies of three magnet stations each, left and right at the same x.
        assert_eq!((b.spans, b.load_points, b.load_pitch), (3, 6, Some(1.5)));
        assert_eq!(b.excitations(), ["span_passing", "load_spacing"]);
    }

    fn row(run: usize, cells: &[(&str, String)]) -> TableRow {
        TableRow {
            run,
            cells: cells.iter().map(|(k, v)| (k.to_string(), v.clone())).collect(),
        }
    }

    /// Text content of every `<text>` element of an SVG.
    fn svg_texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_string()))
            .collect()
    }

    #[test]
    fn metrics_that_matter_are_plotted_and_constants_are_not() {
        let header: Vec<String> = [
            "run",
            "motion.speed",
            "status",
            "reason",
            "max_abs_body_accel",
            "min_gap",
            "max_gap",
            "ride.duration_s",
            "ride.iso_band_lo_hz",
            "ride.status",
            "ride.weighted_rms_wk",
            "ride.criteria.1.worst_ratio",
            "ride.criteria.2.worst_ratio",
            "spans.1.dynamic_amplification",
            "spans.2.dynamic_amplification",
        ]
        .map(String::from)
        .to_vec();
        let axes = vec!["motion.speed".to_string()];
        let mut st = Study::new(&header, &axes);
        for (i, v) in [20.0, 25.0, 30.0].iter().enumerate() {
            let f = i as f64;
            let cells = [
                ("motion.speed", v.to_string()),
                ("status", "ok".to_string()),
                ("max_abs_body_accel", (0.1 + 0.05 * f).to_string()),
                ("min_gap", "0.0074".to_string()),
                // Gaps that differ in the fifth significant digit (0.0079, 0.00791, ...).
                ("max_gap", (0.0079 + 1e-5 * f).to_string()),
                ("ride.duration_s", "5.5".to_string()),
                ("ride.iso_band_lo_hz", "0.5".to_string()),
                ("ride.status", "assessed".to_string()),
                ("ride.weighted_rms_wk", (0.02 + 0.01 * f).to_string()),
                ("ride.criteria.1.worst_ratio", (0.5 + f).to_string()),
                ("ride.criteria.2.worst_ratio", (2.0 + f).to_string()),
                ("spans.1.dynamic_amplification", (1.01 + 0.01 * f).to_string()),
                ("spans.2.dynamic_amplification", (1.02 + 0.02 * f).to_string()),
            ];
            st.add(&row(i, &cells), Status::Ok);
        }
        let report = st.report(None);
        let plots = st.plots(&report).unwrap();
        let files: Vec<&str> = plots.iter().map(|p| p.file.as_str()).collect();
        assert_eq!(
            files,
            [
                "max_abs_body_accel",
                "ride_weighted_rms_wk",
                "max_criterion_ratio",
                "max_gap",
                "max_dynamic_amplification"
            ]
        );
        // The worst ratio and the DAF are the largest over their columns; gaps are in mm.
        let col = |name: &str| st.metrics.iter().position(|m| m.spec.name == name).unwrap();
        assert_eq!(st.points[2].values[col("max_criterion_ratio")], Some(4.0));
        assert!((st.points[2].values[col("max_dynamic_amplification")].unwrap() - 1.06).abs() < 1e-12);
        assert!((st.points[1].values[col("max_gap")].unwrap() - 7.91).abs() < 1e-9);
        // The gap's y tick labels differ from one another.
        let labels: Vec<String> = svg_texts(&plots[3].svg)
            .into_iter()
            .filter(|t| t.parse::<f64>().is_ok_and(|v| (7.85..7.95).contains(&v)))
            .collect();
        let mut distinct = labels.clone();
        distinct.sort();
        distinct.dedup();
        assert!(labels.len() >= 3 && distinct.len() == labels.len(), "{labels:?}");
        // The page tabulates what varies, names what does not, and nothing else.
        let html = st.html("t", "t.toml", &[], &report, &plots);
        let table = &html[html.find("<h2>Runs</h2>").unwrap()..];
        assert!(table.contains("max gap<br>(mm)") && table.contains("PSD / limit"));
        assert!(!table.contains("min gap") && !table.contains("reason"));
        for constant in [
            "ride.duration_s",
            "ride_duration_s",
            "iso_band",
            "ride_status",
            "ride.status",
        ] {
            assert!(!html.contains(constant), "{constant} in the page");
        }
        assert!(html.contains("The same in every ok run (not plotted): minimum air gap 7.40000 mm."));
    }

    #[test]
    fn units_come_from_the_key_reference() {
        assert_eq!(unit_of("motion.speed"), Some("m/s"));
        assert_eq!(unit_of("vehicle.magnets[3].mass"), Some("kg"));
        assert_eq!(unit_of("guideway.support"), None);
    }
}
