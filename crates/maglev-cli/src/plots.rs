//! Figures of a run, as SVG and PNG: air gaps (paper Fig. 11), body vertical acceleration
//! with the 0.05 g lines (Fig. 12), mid-span deflections (Fig. 13), body-acceleration PSD
//! with the limit curves (Fig. 14) and the vehicle position. Drawn with `plotters`; text in
//! the PNGs uses the DejaVu Sans font shipped in `assets/` (licence beside it), so they look
//! the same on every machine. Nothing here embeds a time or a random id: same record, same
//! bytes.

use crate::ride_cmd::Criterion;
use maglev_core::ride::RideAssessment;
use maglev_core::simulation::Record;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Figure width and height (px).
pub const SIZE: (u32, u32) = (960, 540);

/// Colour of the 0.05 g limit lines.
const LIMIT_RED: (u8, u8, u8) = (214, 39, 40);

/// DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// One line of a figure: legend label and (x, y) points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points; non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
    /// Dashed reference line (limits, criteria) rather than data.
    pub reference: bool,
    /// Line colour (RGB); `None` picks the next colour of the palette.
    pub color: Option<(u8, u8, u8)>,
}

impl Series {
    /// A data line in the next palette colour.
    fn data(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            reference: false,
            color: None,
        }
    }
    /// A dashed reference line.
    fn reference(label: impl Into<String>, points: Vec<(f64, f64)>, color: Option<(u8, u8, u8)>) -> Self {
        Self {
            label: label.into(),
            points,
            reference: true,
            color,
        }
    }
}

/// A figure to draw: axes, labels and lines.
#[derive(Debug, Clone, PartialEq)]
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
    ("fig11_gaps", "Air gap of every magnet against time (paper Fig. 11)."),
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
        "One-sided Welch PSD of the body vertical acceleration with every limit curve loaded (paper Fig. 14).",
    ),
    ("position", "Position of the vehicle's reference point on the guideway against time, with the supports."),
];

/// Register the compiled-in font under "sans-serif" (once): plotters draws no text without it.
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; a failure would show as missing figures, not a crash.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The figures of a run record. `ride` is the body-acceleration assessment (if any),
/// `why_no_ride` the reason when there is none; `supports` the support positions (m).
pub fn run_plots(
    rec: &Record,
    ride: Option<&RideAssessment>,
    why_no_ride: &str,
    criteria: &[Criterion],
    supports: &[f64],
) -> Vec<(&'static str, Result<Plot, String>)> {
    let time = rec.column("time").unwrap_or_default();
    let xy = |ys: &[f64], scale: f64| -> Vec<(f64, f64)> {
        time.iter().zip(ys).map(|(&t, &y)| (t, y * scale)).collect()
    };
    let (t0, t1) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(0.0),
    );
    let time_axis = "time (s)".to_string();
    // One line per channel `<prefix>1`, `<prefix>2`, ... (mm), labelled `<word> <j>`.
    let numbered = |prefix: &str, title: &str, y_label: &str, word: &str, missing: &str| {
        let lines: Vec<Series> = (1..)
            .map_while(|j| rec.column(&format!("{prefix}{j}")).map(|c| (j, c)))
            .map(|(j, c)| Series::data(format!("{word} {j}"), xy(&c, 1e3)))
            .collect();
        if lines.is_empty() {
            return Err(missing.to_string());
        }
        Ok(Plot {
            title: title.into(),
            x_label: time_axis.clone(),
            y_label: y_label.into(),
            series: lines,
            log_log: false,
        })
    };

    let gaps = numbered(
        "gap_",
        "Air gaps",
        "air gap (mm)",
        "magnet",
        "no magnets in this vehicle (no gap_<j> channels)",
    );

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
                        format!("+0.05 g = {limit:.4} m/s2"),
                        vec![(t0, limit), (t1, limit)],
                        Some(LIMIT_RED),
                    ),
                    Series::reference("-0.05 g", vec![(t0, -limit), (t1, -limit)], Some(LIMIT_RED)),
                ],
                log_log: false,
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
            let body = a
                .psd_g2
                .frequency_hz
                .iter()
                .zip(&a.psd_g2.density)
                .filter(|(f, g)| **f > 0.0 && **g > 0.0)
                .map(|(&f, &g)| (f, g))
                .collect();
            let mut series = vec![Series::data("body acceleration", body)];
            series.extend(
                criteria
                    .iter()
                    .map(|c| Series::reference(c.curve.name(), c.curve.vertices().to_vec(), None)),
            );
            Ok(Plot {
                title: "PSD of body vertical acceleration".into(),
                x_label: "frequency (Hz)".into(),
                y_label: "PSD (g2/Hz)".into(),
                series,
                log_log: true,
            })
        }
    };

    let position = match rec.column("position") {
        None => Err("no position channel".to_string()),
        Some(p) => {
            let mut series = vec![Series::data("vehicle reference point", xy(&p, 1.0))];
            series.extend(supports.iter().enumerate().map(|(i, &x)| {
                let label = if i == 0 { "supports" } else { "" };
                Series::reference(label, vec![(t0, x), (t1, x)], Some((127, 127, 127)))
            }));
            Ok(Plot {
                title: "Vehicle position on the guideway".into(),
                x_label: time_axis.clone(),
                y_label: "position (m)".into(),
                series,
                log_log: false,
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

/// The plot as SVG text.
pub fn render_svg(plot: &Plot) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, SIZE).into_drawing_area();
        guarded(|| draw(&root, plot))?;
        root.present().map_err(|e| format!("drawing failed: {e}"))?;
    }
    Ok(s)
}

/// The plot as PNG bytes (8-bit RGB).
pub fn render_png(plot: &Plot) -> Result<Vec<u8>, String> {
    register_font();
    let (w, h) = SIZE;
    let mut pixels = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
        guarded(|| draw(&root, plot))?;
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
    Ok(out)
}

/// Runs a drawing step, turning a panic inside the plotting library into an error message.
fn guarded(f: impl FnOnce() -> Result<(), String>) -> Result<(), String> {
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

fn color(i: usize) -> RGBColor {
    // Tableau 10, then darker variants: distinct on white, colour-blind friendlier than HSV.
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
    let (r, g, b) = C[i % C.len()];
    RGBColor(r, g, b)
}

/// Tick label with `decimals` decimals, never "-0".
fn tick(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Tick label of a log axis, 3 significant digits: 1e-6, 2.5e-5, 0.01, 1, 100 ...
fn log_tick(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return format!("{v}");
    }
    let mut e = v.log10().floor() as i32;
    let mut m = (v / 10f64.powi(e) * 100.0).round() / 100.0;
    if m >= 10.0 {
        m /= 10.0;
        e += 1;
    }
    if (-3..=3).contains(&e) {
        format!("{}", (m * 10f64.powi(e) * 1e6).round() / 1e6)
    } else {
        format!("{m}e{e}")
    }
}

/// Decimals for ticks on an axis spanning `lo..hi` (about 10 ticks).
fn decimals(lo: f64, hi: f64) -> usize {
    let step = (hi - lo).abs() / 10.0;
    if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 12.0) as usize
    } else {
        3
    }
}

macro_rules! chart_body {
    ($root:expr, $plot:expr, $x:expr, $y:expr, $xf:expr, $yf:expr) => {{
        let mut chart = ChartBuilder::on($root)
            .caption(&$plot.title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d($x, $y)
            .map_err(|e| format!("drawing failed: {e}"))?;
        chart
            .configure_mesh()
            .x_desc($plot.x_label.as_str())
            .y_desc($plot.y_label.as_str())
            .x_label_formatter($xf)
            .y_label_formatter($yf)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| format!("drawing failed: {e}"))?;
        let mut palette_i = 0;
        let mut labelled = false;
        for s in &$plot.series {
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite() && (!$plot.log_log || (*x > 0.0 && *y > 0.0)))
                .collect();
            let pts = decimate(&pts, SIZE.0 as usize);
            let c = match s.color {
                Some((r, g, b)) => RGBColor(r, g, b),
                None => {
                    palette_i += 1;
                    color(palette_i - 1)
                }
            };
            let style = ShapeStyle::from(&c).stroke_width(if s.reference { 2 } else { 1 });
            let drawn = if s.reference {
                chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))
            } else {
                chart.draw_series(LineSeries::new(pts, style))
            }
            .map_err(|e| format!("drawing failed: {e}"))?;
            if !s.label.is_empty() {
                labelled = true;
                drawn.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], ShapeStyle::from(&c).stroke_width(2))
                });
            }
        }
        if labelled {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(|e| format!("drawing failed: {e}"))?;
        }
    }};
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, plot: &Plot) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| format!("drawing failed: {e}"))?;
    let xs = plot.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = plot.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let no_data = || format!("no finite data to draw in \"{}\"", plot.title);
    let (x0, x1) = range(xs, plot.log_log).ok_or_else(no_data)?;
    let (y0, y1) = range(ys, plot.log_log).ok_or_else(no_data)?;
    if !plot
        .series
        .iter()
        .any(|s| !s.reference && s.points.iter().any(|p| p.0.is_finite() && p.1.is_finite()))
    {
        return Err(no_data());
    }
    if plot.log_log {
        let lt = |v: &f64| log_tick(*v);
        chart_body!(root, plot, (x0..x1).log_scale(), (y0..y1).log_scale(), &lt, &lt);
    } else {
        let (dx, dy) = (decimals(x0, x1), decimals(y0, y1));
        let xt = move |v: &f64| tick(*v, dx);
        let yt = move |v: &f64| tick(*v, dy);
        chart_body!(root, plot, x0..x1, y0..y1, &xt, &yt);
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
            series: vec![Series {
                label: "s".into(),
                points,
                reference: false,
                color: None,
            }],
            log_log,
        }
    }

    #[test]
    fn tick_labels() {
        assert_eq!(tick(-0.0001, 1), "0.0");
        assert_eq!(tick(-0.25, 2), "-0.25");
        assert_eq!(log_tick(1e-6), "1e-6");
        assert_eq!(log_tick(10.0), "10");
        assert_eq!(log_tick(9.99999998e-5), "1e-4");
        assert_eq!(log_tick(2.5e-7), "2.5e-7");
        assert_eq!(log_tick(0.0099999999), "0.01");
        assert_eq!(decimals(0.0, 5.5), 1);
        assert_eq!(decimals(0.0, 90.0), 0);
        assert_eq!(decimals(-0.5, 0.5), 1);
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
