//! The sweep plots: one SVG per metric that varies, against the first varied key, one line per
//! value of the other keys, the worst point ringed and the resonance speeds marked.

use super::report::Report;
use super::resonance::resonance_marks;
use super::{significant, Point, Study, SPEED};
use crate::scenario::KEYS;
use crate::sweep::table::Status;
use anyhow::{anyhow, Result};

/// One plot.
pub struct Plot {
    /// File stem under `plots/`.
    pub file: String,
    /// SVG text.
    pub svg: String,
}

/// Unit of a scenario key, from the key reference (`vehicle.magnets[0].mass` -> kg).
pub(super) fn unit_of(key: &str) -> Option<&'static str> {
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

/// Line colour `i` of [`COLORS`], cycled.
pub(super) fn color(i: usize) -> (u8, u8, u8) {
    COLORS[i % COLORS.len()]
}

impl Study {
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
}
