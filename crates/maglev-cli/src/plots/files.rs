//! Writing the figures of a run as `<name>.svg` and `<name>.png`, and what became of each.

use super::plot::Plot;
use super::render::{render_png, render_svg};
use super::run::{COIL_FIGURES, FIGURES};
use std::path::Path;

/// What became of one figure.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureOutcome {
    /// File stem.
    pub name: &'static str,
    /// Caption for the report.
    pub caption: String,
    /// The SVG text, or why the figure is missing.
    pub svg: Result<String, String>,
    /// Whether the PNG was written, or why not.
    pub png: Result<(), String>,
}

/// Draws every plot as `<dir>/<name>.svg` and `.png`. A figure that cannot be drawn or
/// written is reported in its outcome and does not stop the others.
pub fn write_figures(dir: &Path, plots: Vec<(&'static str, Result<Plot, String>)>) -> Vec<FigureOutcome> {
    plots
        .into_iter()
        .map(|(name, plot)| {
            let caption = FIGURES
                .iter()
                .chain(&COIL_FIGURES)
                .find(|f| f.0 == name)
                .map_or(String::new(), |f| f.1.to_string());
            let Ok(plot) = plot else {
                let why = plot.err().unwrap_or_default();
                return FigureOutcome {
                    name,
                    caption,
                    svg: Err(why.clone()),
                    png: Err(why),
                };
            };
            let svg = render_svg(&plot).and_then(|s| {
                std::fs::write(dir.join(format!("{name}.svg")), &s)
                    .map_err(|e| format!("cannot write {name}.svg: {e}"))?;
                Ok(s)
            });
            let png = render_png(&plot).and_then(|bytes| {
                std::fs::write(dir.join(format!("{name}.png")), bytes)
                    .map_err(|e| format!("cannot write {name}.png: {e}"))
            });
            FigureOutcome {
                name,
                caption,
                svg,
                png,
            }
        })
        .collect()
}
