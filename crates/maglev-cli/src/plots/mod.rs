//! Figures of a run, as SVG and PNG: air gaps grouped by bogie and side with the nominal
//! gap (paper Fig. 11), body vertical acceleration with the 0.05 g lines (Fig. 12),
//! mid-span deflections (Fig. 13), body-acceleration PSD over the ride band with the limit
//! curves (Fig. 14) and the vehicle position; the sweep plots use the same drawing.
//!
//! Drawn with `plotters`. The PNGs are drawn at twice the SVG size ([`PNG_SCALE`]) with
//! their text set by [`text::FontBackend`] from the DejaVu Sans font shipped in `assets/`
//! (licence beside it), so they look the same on every machine. Lines are cut at the
//! frame, ticks are chosen so their labels differ, and the legend goes where it hides no
//! line ([`layout::place_legend`]), or beside the plot. Nothing here embeds a time or a
//! random id: same record, same bytes.
//!
//! | module | holds |
//! |---|---|
//! | `plot` | what a figure shows: [`Plot`], [`Series`], [`Mark`], [`Highlight`]; the palette |
//! | `axis` | axis ranges, ticks and categories |
//! | [`layout`] | tick choice, clipping at the frame, legend placement |
//! | [`text`] | the bundled font: text widths and the backend that sets PNG text |
//! | `draw` | one plot on a drawing area: lines, marks, legend |
//! | `render` | a plot as SVG text or PNG bytes |
//! | `run` | the figures of a run, found by quantity |
//! | `files` | writing a run's figures, and what became of each |

mod axis;
mod draw;
mod files;
pub mod layout;
mod plot;
mod render;
mod run;
#[cfg(test)]
mod tests;
pub mod text;

pub use draw::{decimate, Drawn};
pub use files::{write_figures, FigureOutcome};
pub use plot::{Highlight, Mark, Plot, Series};
pub use render::{register_font, render_png, render_png_with, render_svg, PNG_SCALE, SIZE};
pub use run::{run_plots, ENVELOPE_CAPTION, FIGURES, MANY_SPANS};
