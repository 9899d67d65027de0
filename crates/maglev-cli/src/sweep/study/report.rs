//! What the report says beyond the table: the worst grid point and the resonance speeds in the
//! swept range, for `sweep.json` and the terminal.

use super::resonance::{Basis, Resonance};
use super::{significant, Point, Study, SPEED};
use crate::sweep::table::Status;
use serde_json::json;

/// The worst grid point.
pub struct Worst {
    pub(super) metric: String,
    pub(super) label: String,
    pub(super) value: f64,
    pub(super) run: usize,
    pub(super) point: Vec<(String, String)>,
}

/// What the report says beyond the table.
pub struct Report {
    pub(super) worst: Option<Worst>,
    /// `motion.speed` is a varied key.
    pub(super) speed_varied: bool,
    pub(super) basis: Option<Basis>,
    pub(super) resonances: Vec<Resonance>,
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

impl Study {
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
}
