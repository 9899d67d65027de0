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

pub mod layout;
pub mod text;

use crate::ride::Criterion;
use layout::{Occupancy, Rect, Ticks};
use maglev_core::ride::RideAssessment;
use maglev_core::scenario::Scenario;
use maglev_core::simulation::Record;
use maglev_core::vehicle::Vehicle;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;
use text::{text_width, FontBackend, FAMILY};

/// Figure width and height of the SVG (px).
pub const SIZE: (u32, u32) = (960, 540);

/// The PNG is drawn this many times larger than the SVG (1920 x 1080).
pub const PNG_SCALE: u32 = 2;

/// Colour of the 0.05 g limit lines.
const LIMIT_RED: (u8, u8, u8) = (214, 39, 40);

/// Grey of supports and the nominal gap.
const GREY: (u8, u8, u8) = (110, 110, 110);

/// Font sizes (plotters units at scale 1): title, tick labels, axis titles, legend, marks.
const TITLE: f64 = 24.0;
const TICK: f64 = 17.0;
const DESC: f64 = 19.0;
const LEGEND: f64 = 16.0;
const MARK: f64 = 14.0;

/// Legend rows at most; further labelled lines are counted in a last row.
const MAX_LEGEND_ROWS: usize = 12;

/// Numbered channels beyond this many share one legend entry.
const MAX_NUMBERED_LEGEND: usize = 10;

/// One line of a figure: legend label and (x, y) points.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend label; empty for none.
    pub label: String,
    /// Points; non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
    /// Dashed reference line (limits, criteria) rather than data.
    pub reference: bool,
    /// Line colour (RGB); `None` picks the next colour of the palette.
    pub color: Option<(u8, u8, u8)>,
    /// Data drawn dashed (a second group of lines).
    pub dashed: bool,
    /// A dot at every point (few points, as in sweeps).
    pub markers: bool,
}

impl Series {
    /// A data line in the next palette colour.
    fn data(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            ..Self::default()
        }
    }
    /// A dashed reference line.
    fn reference(label: impl Into<String>, points: Vec<(f64, f64)>, color: Option<(u8, u8, u8)>) -> Self {
        Self {
            label: label.into(),
            points,
            reference: true,
            color,
            ..Self::default()
        }
    }
}

/// A vertical line at `x` (a resonance speed), labelled above the frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Position on the x axis.
    pub x: f64,
    /// Short label above the frame.
    pub label: String,
    /// What it marks (one legend entry per kind).
    pub kind: String,
    /// Colour.
    pub color: (u8, u8, u8),
}

/// A point ringed and named in the legend (the worst point of a sweep).
#[derive(Debug, Clone, PartialEq)]
pub struct Highlight {
    /// The point.
    pub point: (f64, f64),
    /// Legend text.
    pub label: String,
}

/// A figure to draw: axes, labels and lines.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plot {
    /// Title drawn above the axes.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Lines.
    pub series: Vec<Series>,
    /// Log-log axes (for the PSD).
    pub log_log: bool,
    /// x range shown (data units); `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// y range shown (data units); `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// Vertical marks.
    pub marks: Vec<Mark>,
    /// Names of the x positions 0, 1, 2 ... for a categorical x axis.
    pub x_categories: Vec<String>,
    /// A point to ring.
    pub highlight: Option<Highlight>,
}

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

/// Stems and captions of the figures, in report order.
pub const FIGURES: [(&str, &str); 5] = [
    (
        "fig11_gaps",
        "Air gap of every magnet against time, coloured by bogie, solid left and dashed right, with the nominal gap (paper Fig. 11).",
    ),
    (
        "fig12_body_accel",
        "Body vertical acceleration (gravity removed) with the +-0.05 g lines (paper Fig. 12).",
    ),
    (
        "fig13_deflection",
        "Mid-span deflection of every span against time, positive downward (paper Fig. 13).",
    ),
    (
        "fig14_psd",
        "One-sided Welch PSD of the body vertical acceleration over the ISO 2631-1 band with every limit curve loaded (paper Fig. 14).",
    ),
    ("position", "Position of the vehicle's reference point on the guideway against time, with the supports."),
];

/// Register the compiled-in font with plotters (once), under "sans-serif" and the family
/// the figures name: plotters measures some text through it.
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; a failure would show as missing figures, not a crash.
        for family in ["sans-serif", FAMILY] {
            let _ = plotters::style::register_font(family, FontStyle::Normal, text::FONT_BYTES);
        }
    });
}

/// Side of a magnet from its lateral offset (positive left).
fn side(y: f64) -> &'static str {
    if y > 0.0 {
        "left"
    } else if y < 0.0 {
        "right"
    } else {
        "centre"
    }
}

/// The air-gap lines: one per magnet (mm), coloured by bogie, solid on the left and dashed
/// on the right, one legend entry per bogie and side naming its magnets; then the nominal
/// gap.
fn gap_series(rec: &Record, time: &[f64], scenario: &Scenario) -> Option<Vec<Series>> {
    let Vehicle::Maglev(v, lev) = &scenario.vehicle else {
        return None;
    };
    let columns: Vec<Vec<f64>> = (1..=v.magnets.len())
        .map(|j| rec.column(&format!("gap_{j}")))
        .collect::<Option<_>>()?;
    let front_rear = v.bogies.len() == 2 && v.bogies[0].position != v.bogies[1].position;
    let bogie_name = |b: usize| {
        let mut s = format!("bogie {}", b + 1);
        if front_rear {
            let front = v.bogies[b].position > v.bogies[1 - b].position;
            s.push_str(if front { " (front)" } else { " (rear)" });
        }
        s
    };
    let mut groups: Vec<(usize, &'static str, Vec<usize>)> = Vec::new();
    for (j, m) in v.magnets.iter().enumerate() {
        let key = (m.bogie, side(m.y));
        match groups.iter_mut().find(|g| (g.0, g.1) == key) {
            Some(g) => g.2.push(j),
            None => groups.push((key.0, key.1, vec![j])),
        }
    }
    let order = |s: &str| ["left", "right", "centre"].iter().position(|x| *x == s);
    groups.sort_by_key(|g| (g.0, order(g.1)));
    let mut out = Vec::new();
    for (bogie, side, magnets) in &groups {
        let (r, g, b) = palette(*bogie);
        let names: Vec<String> = magnets.iter().map(|j| (j + 1).to_string()).collect();
        let word = if magnets.len() == 1 { "magnet" } else { "magnets" };
        for (i, &j) in magnets.iter().enumerate() {
            out.push(Series {
                label: if i == 0 {
                    format!("{} {side}: {word} {}", bogie_name(*bogie), names.join(", "))
                } else {
                    String::new()
                },
                points: time
                    .iter()
                    .zip(&columns[j])
                    .map(|(&t, &g)| (t, g * 1e3))
                    .collect(),
                color: Some((r, g, b)),
                dashed: *side == "right",
                ..Series::default()
            });
        }
    }
    let (t0, t1) = (time.first().copied()?, time.last().copied()?);
    let g0 = lev.nominal_gap * 1e3;
    out.push(Series::reference(
        format!("nominal gap {g0:.2} mm"),
        vec![(t0, g0), (t1, g0)],
        Some(GREY),
    ));
    Some(out)
}

/// The y range of the PSD: from a little above the highest value in the band (body or
/// limit curve) down to five decades below the decade of the body's peak (lower values add
/// nothing to any ride figure), or to the lowest body value in the band if that is higher;
/// always including the limit curves.
fn psd_range(body: &[(f64, f64)], curves: &[&[(f64, f64)]], band: (f64, f64)) -> Option<(f64, f64)> {
    let in_band = |p: &&(f64, f64)| p.0 >= band.0 && p.0 <= band.1 && p.1 > 0.0 && p.1.is_finite();
    let data: Vec<f64> = body.iter().filter(in_band).map(|p| p.1).collect();
    let limits: Vec<f64> = curves
        .iter()
        .filter(|c| c.first().is_some_and(|f| f.0 <= band.1) && c.last().is_some_and(|l| l.0 >= band.0))
        .flat_map(|c| c.iter().map(|p| p.1))
        .filter(|v| *v > 0.0 && v.is_finite())
        .collect();
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let top = max(&data).max(max(&limits));
    if !top.is_finite() {
        return None;
    }
    let hi = 10f64.powf((top.log10() + 0.15).ceil());
    let mut lo = hi / 1e6;
    if !data.is_empty() {
        lo = 10f64
            .powf(max(&data).log10().floor() - 5.0)
            .max(10f64.powf((min(&data).log10() - 0.1).floor()));
    }
    if min(&limits).is_finite() {
        lo = lo.min(10f64.powf((min(&limits).log10() - 0.15).floor()));
    }
    Some((lo, hi))
}

/// The figures of a run record. `ride` is the body-acceleration assessment (if any),
/// `why_no_ride` the reason when there is none; the scenario gives the supports, the
/// magnets' bogies and sides and the nominal gap.
pub fn run_plots(
    rec: &Record,
    ride: Option<&RideAssessment>,
    why_no_ride: &str,
    criteria: &[Criterion],
    scenario: &Scenario,
) -> Vec<(&'static str, Result<Plot, String>)> {
    let supports = crate::report::support_positions(scenario);
    let time = rec.column("time").unwrap_or_default();
    let xy = |ys: &[f64], scale: f64| -> Vec<(f64, f64)> {
        time.iter().zip(ys).map(|(&t, &y)| (t, y * scale)).collect()
    };
    let (t0, t1) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(0.0),
    );
    let time_axis = "time (s)".to_string();
    // One line per channel `<prefix>1`, `<prefix>2`, ... (mm), labelled `<word> <j>`, or
    // one entry for them all when there are many.
    let numbered = |prefix: &str, title: &str, y_label: &str, word: &str, missing: &str| {
        let cols: Vec<Vec<f64>> = (1..).map_while(|j| rec.column(&format!("{prefix}{j}"))).collect();
        if cols.is_empty() {
            return Err(missing.to_string());
        }
        let n = cols.len();
        let lines = cols
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let label = match (n > MAX_NUMBERED_LEGEND, i) {
                    (false, _) => format!("{word} {}", i + 1),
                    (true, 0) => format!("{word}s 1 to {n}, one line each"),
                    (true, _) => String::new(),
                };
                Series::data(label, xy(c, 1e3))
            })
            .collect();
        Ok(Plot {
            title: title.into(),
            x_label: time_axis.clone(),
            y_label: y_label.into(),
            series: lines,
            ..Plot::default()
        })
    };

    let gaps = match gap_series(rec, &time, scenario) {
        Some(series) => Ok(Plot {
            title: "Air gaps".into(),
            x_label: time_axis.clone(),
            y_label: "air gap (mm)".into(),
            series,
            ..Plot::default()
        }),
        None => numbered(
            "gap_",
            "Air gaps",
            "air gap (mm)",
            "magnet",
            "no magnets in this vehicle (no gap_<j> channels)",
        ),
    };

    let accel = match rec.column("body_accel") {
        None => Err("no car body in this vehicle (no body_accel channel)".to_string()),
        Some(a) => {
            let limit = maglev_core::paper::ACCEL_LIMIT;
            Ok(Plot {
                title: "Body vertical acceleration".into(),
                x_label: time_axis.clone(),
                y_label: "acceleration (m/s2)".into(),
                series: vec![
                    Series::data("body", xy(&a, 1.0)),
                    Series::reference(
                        format!("+-0.05 g = +-{limit:.4} m/s2"),
                        vec![(t0, limit), (t1, limit)],
                        Some(LIMIT_RED),
                    ),
                    Series::reference("", vec![(t0, -limit), (t1, -limit)], Some(LIMIT_RED)),
                ],
                ..Plot::default()
            })
        }
    };

    let deflection = numbered(
        "deflection_mid_",
        "Mid-span deflections",
        "deflection, positive downward (mm)",
        "span",
        "no deflection_mid_<k> channels",
    );

    let psd = match ride {
        None => Err(why_no_ride.to_string()),
        Some(a) => {
            let body: Vec<(f64, f64)> = a
                .psd_g2
                .frequency_hz
                .iter()
                .zip(&a.psd_g2.density)
                .filter(|(f, g)| **f > 0.0 && **g > 0.0)
                .map(|(&f, &g)| (f, g))
                .collect();
            let band = a.iso_band_hz;
            let curves: Vec<&[(f64, f64)]> = criteria.iter().map(|c| c.curve.vertices()).collect();
            let y_range = psd_range(&body, &curves, band);
            let mut series = vec![Series::data("body acceleration", body)];
            series.extend(
                criteria
                    .iter()
                    .map(|c| Series::reference(c.curve.name(), c.curve.vertices().to_vec(), None)),
            );
            Ok(Plot {
                title: format!(
                    "PSD of body vertical acceleration, ISO 2631-1 band {}-{} Hz",
                    band.0, band.1
                ),
                x_label: "frequency (Hz)".into(),
                y_label: "PSD (g2/Hz)".into(),
                series,
                log_log: true,
                x_range: Some(band),
                y_range,
                ..Plot::default()
            })
        }
    };

    let position = match rec.column("position") {
        None => Err("no position channel".to_string()),
        Some(p) => {
            let mut series = vec![Series::data("vehicle reference point", xy(&p, 1.0))];
            series.extend(supports.iter().enumerate().map(|(i, &x)| {
                let label = if i == 0 { "supports" } else { "" };
                Series::reference(label, vec![(t0, x), (t1, x)], Some(GREY))
            }));
            Ok(Plot {
                title: "Vehicle position on the guideway".into(),
                x_label: time_axis.clone(),
                y_label: "position (m)".into(),
                series,
                ..Plot::default()
            })
        }
    };
    vec![
        (FIGURES[0].0, gaps),
        (FIGURES[1].0, accel),
        (FIGURES[2].0, deflection),
        (FIGURES[3].0, psd),
        (FIGURES[4].0, position),
    ]
}

/// Draws every plot as `<dir>/<name>.svg` and `.png`. A figure that cannot be drawn or
/// written is reported in its outcome and does not stop the others.
pub fn write_figures(dir: &Path, plots: Vec<(&'static str, Result<Plot, String>)>) -> Vec<FigureOutcome> {
    plots
        .into_iter()
        .map(|(name, plot)| {
            let caption = FIGURES
                .iter()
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

/// The plot as SVG text ([`SIZE`]).
pub fn render_svg(plot: &Plot) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let backend = FontBackend::new(SVGBackend::with_string(&mut s, SIZE), false, None);
        let root = backend.into_drawing_area();
        guarded(|| draw(&root, plot, 1.0).map(|_| ()))?;
        root.present().map_err(|e| format!("drawing failed: {e}"))?;
    }
    Ok(s)
}

/// The plot as PNG bytes (8-bit RGB, [`SIZE`] times [`PNG_SCALE`]).
pub fn render_png(plot: &Plot) -> Result<Vec<u8>, String> {
    render_png_with(plot, None).map(|(png, _)| png)
}

/// What was drawn where in a figure, for checks.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawn {
    /// The plotting area (px).
    pub frame: Rect,
    /// The legend box (px), if any.
    pub legend: Option<Rect>,
    /// Every line drawn, as pixel polylines.
    pub lines: Vec<Vec<(f64, f64)>>,
}

/// The PNG, and with `texts` every string drawn (to check glyphs); also what went where.
pub fn render_png_with(
    plot: &Plot,
    texts: Option<Rc<RefCell<Vec<String>>>>,
) -> Result<(Vec<u8>, Drawn), String> {
    register_font();
    let (w, h) = (SIZE.0 * PNG_SCALE, SIZE.1 * PNG_SCALE);
    let mut pixels = vec![255u8; (w * h * 3) as usize];
    let drawn;
    {
        let backend = FontBackend::new(BitMapBackend::with_buffer(&mut pixels, (w, h)), true, texts);
        let root = backend.into_drawing_area();
        drawn = guarded(|| draw(&root, plot, f64::from(PNG_SCALE)))?;
        root.present().map_err(|e| format!("drawing failed: {e}"))?;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc
            .write_header()
            .map_err(|e| format!("PNG encoding failed: {e}"))?;
        writer
            .write_image_data(&pixels)
            .map_err(|e| format!("PNG encoding failed: {e}"))?;
    }
    Ok((out, drawn))
}

/// Runs a drawing step, turning a panic inside the plotting library into an error message.
fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .unwrap_or_else(|_| Err("the plotting library failed on this data".to_string()))
}

/// Keeps at most `2 * buckets` points: the minimum and maximum of each run of consecutive
/// points, in order, so that peaks survive (the line looks the same at figure resolution).
pub fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 2 * buckets || buckets == 0 {
        return points.to_vec();
    }
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in points.chunks(per) {
        let lo = chunk.iter().enumerate().min_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
        let hi = chunk.iter().enumerate().max_by(|a, b| a.1 .1.total_cmp(&b.1 .1));
        if let (Some((i, &p)), Some((k, &q))) = (lo, hi) {
            if i == k {
                out.push(p);
            } else if i < k {
                out.extend([p, q]);
            } else {
                out.extend([q, p]);
            }
        }
    }
    out
}

/// Axis range of the finite values, widened a little (and made non-empty).
fn range(values: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return None;
    }
    Some(if log {
        if hi / lo < 10.0 {
            let mid = (hi * lo).sqrt();
            (mid / 10f64.sqrt(), mid * 10f64.sqrt())
        } else {
            (lo / 1.5, hi * 1.5)
        }
    } else if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        let pad = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        (lo - pad, hi + pad)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    })
}

/// Colour `i` of the palette (Tableau 10, then darker variants): distinct on white,
/// colour-blind friendlier than HSV.
fn palette(i: usize) -> (u8, u8, u8) {
    const C: [(u8, u8, u8); 12] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
        (0, 60, 120),
        (120, 60, 0),
    ];
    C[i % C.len()]
}

/// One axis: shown range and ticks, in axis units (log10 of the values on a log axis).
struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    ticks: Ticks,
}

impl Axis {
    fn new(
        values: impl Iterator<Item = f64>,
        given: Option<(f64, f64)>,
        log: bool,
        max_ticks: usize,
    ) -> Option<Self> {
        let given = given.filter(|(a, b)| a.is_finite() && b.is_finite() && b > a && (!log || *a > 0.0));
        let (lo, hi) = match given {
            Some(r) => r,
            None => range(values, log)?,
        };
        Some(if log {
            let (lo, hi) = (lo.log10(), hi.log10());
            Self {
                lo,
                hi,
                log,
                ticks: layout::log_ticks(lo, hi),
            }
        } else {
            Self {
                lo,
                hi,
                log,
                ticks: layout::linear_ticks(lo, hi, max_ticks),
            }
        })
    }

    fn categorical(names: &[String]) -> Self {
        Self {
            lo: -0.5,
            hi: names.len() as f64 - 0.5,
            log: false,
            ticks: Ticks {
                major: (0..names.len()).map(|i| i as f64).collect(),
                minor: Vec::new(),
                labels: names.to_vec(),
            },
        }
    }

    /// A value in axis units (`None` if it cannot be shown on a log axis).
    fn to_axis(&self, v: f64) -> Option<f64> {
        match (self.log, v.is_finite()) {
            (_, false) => None,
            (true, _) if v <= 0.0 => None,
            (true, _) => Some(v.log10()),
            (false, _) => Some(v),
        }
    }

    fn coord(&self) -> TickCoord {
        TickCoord {
            inner: (self.lo..self.hi).into(),
            major: self.ticks.major.clone(),
            minor: self.ticks.minor.clone(),
        }
    }
}

/// A linear coordinate with given grid positions (plotters' own `WithKeyPoints` cannot take
/// a label formatter).
struct TickCoord {
    inner: RangedCoordf64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ranged for TickCoord {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

/// A line ready to draw: pieces inside the frame (axis units) and its style.
struct Line {
    pieces: Vec<Vec<(f64, f64)>>,
    dots: Vec<(f64, f64)>,
    color: RGBColor,
    dashed: bool,
    width: f64,
}

/// What a legend row shows.
enum Sample {
    Line {
        color: RGBColor,
        dashed: bool,
        width: f64,
        dot: bool,
    },
    Ring,
    Nothing,
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<TickCoord, TickCoord>>;

/// Pixel sizes of a figure at scale `s`.
struct Geometry {
    s: f64,
    margin: f64,
    x_area: f64,
    y_area: f64,
    band: f64,
}

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size).into_font())
}

fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    format!("drawing failed: {e}")
}

fn build<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    g: &Geometry,
    x: &Axis,
    y: &Axis,
) -> Result<Chart<'a, DB>, String> {
    ChartBuilder::on(area)
        .margin(g.margin.round() as u32)
        .margin_top((g.margin + g.band).round() as u32)
        .x_label_area_size(g.x_area.round() as u32)
        .y_label_area_size(g.y_area.round() as u32)
        .build_cartesian_2d(x.coord(), y.coord())
        .map_err(err)
}

/// Draws `plot` on `root` at scale `s` (1 for the SVG, [`PNG_SCALE`] for the PNG).
fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, plot: &Plot, s: f64) -> Result<Drawn, String> {
    root.fill(&WHITE).map_err(err)?;
    let no_data = || format!("no finite data to draw in \"{}\"", plot.title);
    if !plot
        .series
        .iter()
        .any(|s| !s.reference && s.points.iter().any(|p| p.0.is_finite() && p.1.is_finite()))
    {
        return Err(no_data());
    }
    let xs = plot.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = plot.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let xa = if plot.x_categories.is_empty() {
        Axis::new(xs, plot.x_range, plot.log_log, 10).ok_or_else(no_data)?
    } else {
        Axis::categorical(&plot.x_categories)
    };
    let ya = Axis::new(ys, plot.y_range, plot.log_log, 8).ok_or_else(no_data)?;
    let w = f64::from(root.dim_in_pixel().0);

    // Lines in axis units, thinned to the figure's resolution and cut at the frame.
    let mut lines = Vec::new();
    let mut palette_i = 0;
    for sr in &plot.series {
        let pts: Vec<(f64, f64)> = sr
            .points
            .iter()
            .filter_map(|&(x, y)| Some((xa.to_axis(x)?, ya.to_axis(y)?)))
            .collect();
        let pts = decimate(&pts, (w / s) as usize);
        let color = match sr.color {
            Some((r, g, b)) => RGBColor(r, g, b),
            None => {
                palette_i += 1;
                let (r, g, b) = palette(palette_i - 1);
                RGBColor(r, g, b)
            }
        };
        let inside = |p: &&(f64, f64)| p.0 >= xa.lo && p.0 <= xa.hi && p.1 >= ya.lo && p.1 <= ya.hi;
        lines.push((
            sr,
            Line {
                pieces: layout::clip_polyline(&pts, (xa.lo, xa.hi), (ya.lo, ya.hi)),
                dots: if sr.markers {
                    pts.iter().filter(inside).copied().collect()
                } else {
                    Vec::new()
                },
                color,
                dashed: sr.dashed || sr.reference,
                width: if sr.reference || sr.markers { 2.0 } else { 1.0 },
            },
        ));
    }

    // Legend rows.
    let mut rows: Vec<(Sample, String)> = Vec::new();
    for (sr, l) in &lines {
        if !sr.label.is_empty() {
            rows.push((
                Sample::Line {
                    color: l.color,
                    dashed: l.dashed,
                    width: l.width.max(2.0),
                    dot: sr.markers,
                },
                sr.label.clone(),
            ));
        }
    }
    if rows.len() > MAX_LEGEND_ROWS {
        let more = rows.len() - (MAX_LEGEND_ROWS - 1);
        rows.truncate(MAX_LEGEND_ROWS - 1);
        rows.push((Sample::Nothing, format!("and {more} more lines")));
    }
    let marks: Vec<&Mark> = plot
        .marks
        .iter()
        .filter(|m| xa.to_axis(m.x).is_some_and(|x| x >= xa.lo && x <= xa.hi))
        .collect();
    let mut kinds: Vec<&Mark> = Vec::new();
    for m in &marks {
        if !kinds.iter().any(|k| k.kind == m.kind) {
            kinds.push(m);
        }
    }
    for k in &kinds {
        let (r, g, b) = k.color;
        rows.push((
            Sample::Line {
                color: RGBColor(r, g, b),
                dashed: true,
                width: 1.0,
                dot: false,
            },
            k.kind.clone(),
        ));
    }
    let highlight = plot.highlight.as_ref().and_then(|hl| {
        let p = (xa.to_axis(hl.point.0)?, ya.to_axis(hl.point.1)?);
        (p.0 >= xa.lo && p.0 <= xa.hi && p.1 >= ya.lo && p.1 <= ya.hi).then_some((p, hl))
    });
    if let Some((_, hl)) = highlight {
        rows.push((Sample::Ring, hl.label.clone()));
    }

    // Geometry: title, a band for the mark labels, label areas sized to their text.
    let em = |size: f64| f64::from(text::em(size * s));
    let title_h = (em(TITLE) * 1.8).ceil();
    // Each mark label goes in the first of at most 3 rows where it overlaps no other label
    // (positions estimated on the full width; the band is as high as the rows used).
    let mut taken: Vec<Vec<(f64, f64)>> = Vec::new();
    let mark_row: Vec<usize> = marks
        .iter()
        .map(|m| {
            let x = xa.to_axis(m.x).unwrap_or(xa.lo);
            let px = (x - xa.lo) / (xa.hi - xa.lo) * w * 0.85;
            let half = text_width(&m.label, MARK * s) / 2.0 + 4.0 * s;
            let span = (px - half, px + half);
            let free = taken
                .iter()
                .position(|row| row.iter().all(|&(a, b)| span.1 < a || span.0 > b));
            let r = match free {
                Some(r) => r,
                None if taken.len() < 3 => {
                    taken.push(Vec::new());
                    taken.len() - 1
                }
                None => (0..taken.len()).min_by_key(|&r| taken[r].len()).unwrap_or(0),
            };
            taken[r].push(span);
            r
        })
        .collect();
    let mark_rows = taken.len();
    let mark_row_h = (em(MARK) * 1.35).ceil();
    let widest_y = ya
        .ticks
        .labels
        .iter()
        .map(|l| text_width(l, TICK * s))
        .fold(0.0, f64::max);
    let geo = Geometry {
        s,
        margin: 12.0 * s,
        x_area: em(TICK) * 1.2 + 10.0 * s + em(DESC) * 1.7,
        y_area: widest_y + 14.0 * s + em(DESC) * 1.9,
        band: mark_rows as f64 * mark_row_h,
    };
    let legend_row_h = (em(LEGEND) * 1.55).ceil();
    let pad = 8.0 * s;
    let sample_w = 30.0 * s;
    let legend_w = rows
        .iter()
        .map(|(_, t)| text_width(t, LEGEND * s))
        .fold(0.0, f64::max)
        + sample_w
        + 3.0 * pad;
    let legend_h = rows.len() as f64 * legend_row_h + pad;

    let (title_area, body) = root.split_vertically(title_h.round() as u32);
    // The plot beside an outside legend (declared here: the charts borrow it).
    let split;
    title_area
        .draw(&Text::new(
            plot.title.clone(),
            ((w / 2.0).round() as i32, (em(TITLE) * 0.45).round() as i32),
            font(TITLE * s).pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(err)?;

    let frame_of = |c: &Chart<DB>| {
        let (xr, yr) = c.plotting_area().get_pixel_range();
        Rect {
            x0: f64::from(xr.start),
            y0: f64::from(yr.start),
            x1: f64::from(xr.end - 1),
            y1: f64::from(yr.end - 1),
        }
    };
    let to_px = |c: &Chart<DB>, p: (f64, f64)| {
        let (x, y) = c.backend_coord(&p);
        (f64::from(x), f64::from(y))
    };
    let occupancy = |c: &Chart<DB>, with_marks: bool| {
        let mut occ = Occupancy::new(frame_of(c), 6.0 * s);
        for (_, l) in &lines {
            for piece in &l.pieces {
                if piece.len() == 1 {
                    let p = to_px(c, piece[0]);
                    occ.segment(p, p);
                }
                for seg in piece.windows(2) {
                    occ.segment(to_px(c, seg[0]), to_px(c, seg[1]));
                }
            }
            for &d in &l.dots {
                let (x, y) = to_px(c, d);
                let r = 4.0 * s;
                occ.rect(&Rect {
                    x0: x - r,
                    y0: y - r,
                    x1: x + r,
                    y1: y + r,
                });
            }
        }
        for m in marks.iter().filter(|_| with_marks) {
            if let Some(x) = xa.to_axis(m.x) {
                occ.segment(to_px(c, (x, ya.lo)), to_px(c, (x, ya.hi)));
            }
        }
        if let Some((p, _)) = highlight {
            let (x, y) = to_px(c, p);
            let r = 9.0 * s;
            occ.rect(&Rect {
                x0: x - r,
                y0: y - r,
                x1: x + r,
                y1: y + r,
            });
        }
        occ
    };

    let first = build(&body, &geo, &xa, &ya)?;
    // Clear of every line; else clear of the data, over a stretch of a mark line (the mark
    // stays readable above and below); else beside the plot.
    let place = |with_marks: bool| {
        layout::place_legend(
            &occupancy(&first, with_marks),
            (legend_w, legend_h),
            8.0 * s,
            4.0 * s,
        )
    };
    let inside = if rows.is_empty() {
        None
    } else {
        place(true).or_else(|| if marks.is_empty() { None } else { place(false) })
    };
    let (chart, legend) = match (rows.is_empty(), inside) {
        (true, _) => (first, None),
        (false, Some(r)) => (first, Some(r)),
        (false, None) => {
            drop(first);
            let keep = (w - legend_w - pad).max(w / 2.0).round() as u32;
            split = body.split_horizontally(keep);
            let c = build(&split.0, &geo, &xa, &ya)?;
            let f = frame_of(&c);
            // Inside the canvas even when the legend is wider than the room beside the plot.
            let x0 = (f64::from(keep) + 0.5 * pad)
                .min(w - legend_w - 0.5 * pad)
                .max(0.0);
            (
                c,
                Some(Rect {
                    x0,
                    y0: f.y0,
                    x1: x0 + legend_w,
                    y1: f.y0 + legend_h,
                }),
            )
        }
    };
    let mut chart = chart;

    let xf = |v: &f64| xa.ticks.label(*v);
    let yf = |v: &f64| ya.ticks.label(*v);
    let sw = s.round().max(1.0) as u32;
    chart
        .configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .x_labels(xa.ticks.major.len().max(1))
        .y_labels(ya.ticks.major.len().max(1))
        .label_style(font(TICK * s))
        .axis_desc_style(font(DESC * s))
        .bold_line_style(RGBColor(200, 200, 200).stroke_width(sw))
        .light_line_style(RGBColor(236, 236, 236).stroke_width(sw))
        .axis_style(BLACK.stroke_width(sw))
        .set_all_tick_mark_size((5.0 * s).round() as u32)
        .draw()
        .map_err(err)?;

    // Marks first, so the data stays on top.
    let frame = frame_of(&chart);
    for (m, &row) in marks.iter().zip(&mark_row) {
        let Some(x) = xa.to_axis(m.x) else { continue };
        let (r, g, b) = m.color;
        let c = RGBColor(r, g, b);
        chart
            .draw_series(DashedLineSeries::new(
                [(x, ya.lo), (x, ya.hi)],
                (6.0 * s) as u32,
                (4.0 * s) as u32,
                c.stroke_width(sw),
            ))
            .map_err(err)?;
        let px = to_px(&chart, (x, ya.hi)).0;
        let y = frame.y0 - geo.band + row as f64 * mark_row_h + 0.15 * mark_row_h;
        root.draw(&Text::new(
            m.label.clone(),
            (px.round() as i32, y.round() as i32),
            font(MARK * s).color(&c).pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(err)?;
    }

    let mut drawn_lines = Vec::new();
    for (_, l) in &lines {
        let style = ShapeStyle::from(&l.color).stroke_width((l.width * s).round() as u32);
        for piece in &l.pieces {
            drawn_lines.push(piece.iter().map(|&p| to_px(&chart, p)).collect());
            if l.dashed {
                chart
                    .draw_series(DashedLineSeries::new(
                        piece.iter().copied(),
                        (8.0 * s) as u32,
                        (5.0 * s) as u32,
                        style,
                    ))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(piece.iter().copied(), style))
                    .map_err(err)?;
            }
        }
        if !l.dots.is_empty() {
            let r = (3.0 * s).round() as u32;
            chart
                .draw_series(l.dots.iter().map(|&p| Circle::new(p, r, l.color.filled())))
                .map_err(err)?;
        }
    }
    if let Some((p, _)) = highlight {
        chart
            .draw_series(std::iter::once(Circle::new(
                p,
                (8.0 * s).round() as u32,
                BLACK.stroke_width((2.0 * s).round() as u32),
            )))
            .map_err(err)?;
    }

    if let Some(r) = legend {
        draw_legend(root, &r, &rows, &geo, legend_row_h, sample_w)?;
    }
    Ok(Drawn {
        frame,
        legend,
        lines: drawn_lines,
    })
}

/// The legend box at `r` (px): a sample of each line and its label.
fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    r: &Rect,
    rows: &[(Sample, String)],
    g: &Geometry,
    row_h: f64,
    sample_w: f64,
) -> Result<(), String> {
    let s = g.s;
    let sw = s.round().max(1.0) as u32;
    let px = |v: f64| v.round() as i32;
    root.draw(&Rectangle::new(
        [(px(r.x0), px(r.y0)), (px(r.x1), px(r.y1))],
        WHITE.filled(),
    ))
    .map_err(err)?;
    root.draw(&Rectangle::new(
        [(px(r.x0), px(r.y0)), (px(r.x1), px(r.y1))],
        RGBColor(120, 120, 120).stroke_width(sw),
    ))
    .map_err(err)?;
    let pad = 8.0 * s;
    for (i, (sample, label)) in rows.iter().enumerate() {
        let y = r.y0 + 0.5 * pad + (i as f64 + 0.5) * row_h;
        let (a, b) = (r.x0 + pad, r.x0 + pad + sample_w);
        match sample {
            Sample::Line {
                color,
                dashed,
                width,
                dot,
            } => {
                let style = ShapeStyle::from(color).stroke_width((width * s).round() as u32);
                if *dashed {
                    let (dash, gap) = (8.0 * s, 5.0 * s);
                    let mut x = a;
                    while x < b {
                        let e = (x + dash).min(b);
                        root.draw(&PathElement::new(vec![(px(x), px(y)), (px(e), px(y))], style))
                            .map_err(err)?;
                        x = e + gap;
                    }
                } else {
                    root.draw(&PathElement::new(vec![(px(a), px(y)), (px(b), px(y))], style))
                        .map_err(err)?;
                }
                if *dot {
                    root.draw(&Circle::new(
                        (px((a + b) / 2.0), px(y)),
                        (3.0 * s).round() as u32,
                        color.filled(),
                    ))
                    .map_err(err)?;
                }
            }
            Sample::Ring => {
                root.draw(&Circle::new(
                    (px((a + b) / 2.0), px(y)),
                    (7.0 * s).round() as u32,
                    BLACK.stroke_width((2.0 * s).round() as u32),
                ))
                .map_err(err)?;
            }
            Sample::Nothing => {}
        }
        root.draw(&Text::new(
            label.clone(),
            (px(b + pad), px(y)),
            font(LEGEND * s).pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plot(points: Vec<(f64, f64)>, log_log: bool) -> Plot {
        Plot {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series::data("s", points)],
            log_log,
            ..Plot::default()
        }
    }

    /// The built-in ODU scenario and a record shaped like its crossing: 500 Hz for 5 s, each
    /// magnet's gap about the nominal gap (left and right a little apart), the body
    /// acceleration, three mid-span deflections and the position.
    fn odu_record() -> (crate::scenario::Loaded, Record) {
        let loaded = crate::scenario::load(None, &[]).unwrap();
        let n = 2500;
        use maglev_core::model::{Channel, Quantity};
        let mut channels = vec![
            Channel::new(Quantity::Time, 0),
            Channel::new(Quantity::Position, 0),
            Channel::new(Quantity::BodyAccel, 0),
        ];
        channels.extend((0..12).map(|j| Channel::new(Quantity::Gap, j)));
        channels.extend((0..3).map(|k| Channel::new(Quantity::MidspanDeflection, k)));
        let mut data = Vec::with_capacity(n * channels.len());
        for i in 0..n {
            let t = i as f64 / 500.0;
            data.extend([t, 20.0 * t, 0.12 * (2.6 * t).sin() + 0.03 * (44.0 * t).sin()]);
            for j in 0..12 {
                let side = if j % 2 == 0 { 4e-5 } else { -4e-5 };
                data.push(0.00762 + side + 2e-4 * (3.0 * t - 0.2 * (j / 2) as f64).sin());
            }
            for k in 0..3 {
                let bump = (-(t - 1.4 * (k + 1) as f64).powi(2) / 0.3).exp();
                data.push(8e-3 * bump - 1e-3 * (5.0 * t).sin());
            }
        }
        (loaded, Record { channels, data })
    }

    fn odu_plots() -> Vec<(&'static str, Plot)> {
        let (loaded, rec) = odu_record();
        let accel = rec.column("body_accel").unwrap();
        let curve =
            maglev_core::ride::LimitCurve::new("test curve", vec![(1.0, 1e-4), (10.0, 1e-4), (20.0, 4e-4)])
                .unwrap();
        let ride = maglev_core::ride::assess(
            &accel,
            500.0,
            maglev_core::ride::Axis::Vertical,
            &maglev_core::ride::WelchOptions::default(),
            std::slice::from_ref(&curve),
        )
        .unwrap();
        let criteria = [Criterion {
            curve,
            source: "test".into(),
        }];
        run_plots(&rec, Some(&ride), "", &criteria, &loaded.scenario)
            .into_iter()
            .map(|(n, p)| (n, p.unwrap()))
            .collect()
    }

    #[test]
    fn air_gaps_are_grouped_by_bogie_and_side_with_the_nominal_gap() {
        let (loaded, rec) = odu_record();
        let plots = run_plots(&rec, None, "no ride", &[], &loaded.scenario);
        let gaps = plots[0].1.as_ref().unwrap();
        let labels: Vec<&str> = gaps
            .series
            .iter()
            .map(|s| s.label.as_str())
            .filter(|l| !l.is_empty())
            .collect();
        // scenarios/odu.toml: magnets 1, 3, 5 on the front bogie at y = +0.9 m (left) ...
        assert_eq!(
            labels,
            [
                "bogie 1 (front) left: magnets 1, 3, 5",
                "bogie 1 (front) right: magnets 2, 4, 6",
                "bogie 2 (rear) left: magnets 7, 9, 11",
                "bogie 2 (rear) right: magnets 8, 10, 12",
                "nominal gap 7.62 mm",
            ]
        );
        let Vehicle::Maglev(v, _) = &loaded.scenario.vehicle else {
            panic!("ODU is a maglev")
        };
        let data: Vec<&Series> = gaps.series.iter().filter(|s| !s.reference).collect();
        assert_eq!(data.len(), 12);
        for (j, m) in v.magnets.iter().enumerate() {
            // The line drawn from magnet j's channel (mm).
            let gap_j = rec.column(&format!("gap_{}", j + 1)).unwrap();
            let line = data
                .iter()
                .find(|s| s.points.iter().zip(&gap_j).all(|(p, g)| p.1 == g * 1e3))
                .unwrap_or_else(|| panic!("no line for magnet {}", j + 1));
            assert_eq!(
                line.color,
                Some(palette(m.bogie)),
                "magnet {}: colour of its bogie",
                j + 1
            );
            assert_eq!(line.dashed, m.y < 0.0, "magnet {}: dashed on the right", j + 1);
        }
        let colours: Vec<_> = v.bogies.iter().enumerate().map(|(b, _)| palette(b)).collect();
        assert_ne!(colours[0], colours[1]);
        let nominal = gaps.series.iter().find(|s| s.reference).unwrap();
        assert!(nominal.points.iter().all(|p| (p.1 - 7.62).abs() < 1e-12));
    }

    #[test]
    fn the_psd_shows_the_ride_band_and_the_decades_that_matter() {
        let plots = odu_plots();
        let psd = &plots.iter().find(|p| p.0 == "fig14_psd").unwrap().1;
        assert_eq!(psd.x_range, Some((0.5, 80.0)));
        let (lo, hi) = psd.y_range.unwrap();
        let body_max = psd.series[0]
            .points
            .iter()
            .filter(|p| (0.5..=80.0).contains(&p.0))
            .map(|p| p.1)
            .fold(0.0, f64::max);
        // The curve and the limit curve inside the frame, with room above; at most five
        // decades below the peak's decade.
        assert!(hi >= 1.4 * body_max.max(4e-4), "{hi} vs {body_max}");
        assert!(hi <= 20.0 * body_max.max(4e-4));
        assert!(lo <= 1e-4 && lo >= 10f64.powf(body_max.log10().floor() - 5.0) * 0.999);
        // Drawn: every line inside the frame.
        let (_, drawn) = render_png_with(psd, None).unwrap();
        let f = drawn.frame;
        for p in drawn.lines.iter().flatten() {
            assert!(
                p.0 >= f.x0 - 1.0 && p.0 <= f.x1 + 1.0 && p.1 >= f.y0 - 1.0 && p.1 <= f.y1 + 1.0,
                "{p:?} outside {f:?}"
            );
        }
    }

    #[test]
    fn no_legend_hides_a_line_and_every_glyph_exists() {
        for (name, plot) in odu_plots() {
            let texts = Rc::new(RefCell::new(Vec::new()));
            let (png, drawn) = render_png_with(&plot, Some(texts.clone())).unwrap();
            assert_eq!(&png[1..4], b"PNG");
            let legend = drawn.legend.unwrap_or_else(|| panic!("{name}: a legend"));
            // Exact geometry: no drawn segment (data, limit lines, supports, nominal gap)
            // meets the legend box.
            for line in &drawn.lines {
                for w in line.windows(2) {
                    assert!(
                        !legend.touches_segment(w[0], w[1]),
                        "{name}: legend {legend:?} over {w:?}"
                    );
                }
            }
            let (w, h) = (f64::from(SIZE.0 * PNG_SCALE), f64::from(SIZE.1 * PNG_SCALE));
            assert!(legend.x0 >= 0.0 && legend.x1 <= w && legend.y0 >= 0.0 && legend.y1 <= h);
            let texts = texts.borrow();
            assert!(texts.contains(&plot.title), "{name}: title drawn");
            for t in texts.iter() {
                assert!(
                    text::missing_glyphs(t).is_empty(),
                    "{name}: no glyph for {:?} in {t:?}",
                    text::missing_glyphs(t)
                );
            }
        }
    }

    #[test]
    fn a_plot_full_of_data_gets_its_legend_beside_it() {
        let zigzag: Vec<(f64, f64)> = (0..400)
            .map(|i| (i as f64, if i % 2 == 0 { -1.0 } else { 1.0 }))
            .collect();
        let (_, drawn) = render_png_with(&plot(zigzag, false), None).unwrap();
        let legend = drawn.legend.unwrap();
        assert!(
            legend.x0 > drawn.frame.x1,
            "{legend:?} right of {:?}",
            drawn.frame
        );
    }

    #[test]
    fn svg_text_names_the_font_the_png_uses() {
        let svg = render_svg(&plot(vec![(0.0, 1.0), (1.0, 2.0)], false)).unwrap();
        assert!(svg.contains("font-family=\"DejaVu Sans, sans-serif\""));
        assert!(!svg.contains("font-family=\"sans-serif\""));
    }

    #[test]
    fn decimation_keeps_extremes_and_order() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64, ((i * 7919) % 1000) as f64))
            .collect();
        let d = decimate(&pts, 100);
        assert!(d.len() <= 200);
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(d.iter().map(|p| p.1).fold(f64::MIN, f64::max), 999.0);
        assert_eq!(d.iter().map(|p| p.1).fold(f64::MAX, f64::min), 0.0);
    }

    #[test]
    fn bad_data_is_an_error_not_a_panic() {
        assert!(render_svg(&plot(vec![], false)).is_err());
        assert!(render_svg(&plot(vec![(f64::NAN, 1.0)], false)).is_err());
        assert!(render_svg(&plot(vec![(1.0, 0.0), (2.0, -1.0)], true)).is_err());
        // A constant signal still gets a non-empty axis.
        assert!(render_svg(&plot(vec![(0.0, 2.0), (1.0, 2.0)], false)).is_ok());
    }

    #[test]
    fn svg_and_png_are_deterministic() {
        let p = plot(
            (0..500)
                .map(|i| (i as f64 * 0.01, (i as f64 * 0.1).sin()))
                .collect(),
            false,
        );
        assert_eq!(render_svg(&p).unwrap(), render_svg(&p).unwrap());
        let a = render_png(&p).unwrap();
        assert_eq!(a, render_png(&p).unwrap());
        assert_eq!(&a[1..4], b"PNG");
    }
}
