//! `sweep.html`: one self-contained page with the summary, the resonance speeds, the plots
//! (inline SVG) and the table of the metrics that vary.

use super::figures::Plot;
use super::report::Report;
use super::resonance::{HARMONICS, MODES};
use super::{significant, Study};
use crate::sweep::grid::Axis;
use crate::sweep::table::Status;
use std::fmt::Write as _;

impl Study {
    /// The self-contained HTML page: summary, resonance speeds, plots (inline SVG) and the
    /// table of the metrics that vary (every column is in sweep.csv).
    #[allow(clippy::too_many_arguments)]
    pub fn html(
        &self,
        name: &str,
        source: &str,
        axes: &[Axis],
        report: &Report,
        stats: Option<&crate::sweep::stats::Report>,
        plots: &[Plot],
    ) -> String {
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
        if let Some(st) = stats {
            h.push_str(&self.stats_html(st));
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
