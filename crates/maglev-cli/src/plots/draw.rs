//! Drawing one [`Plot`] on a plotters area at a scale: lines thinned to the figure's resolution
//! and cut at the frame, marks and their labels, the ringed point, and the legend placed where it
//! hides no line, or beside the plot.

use super::axis::{Axis, TickCoord};
use super::layout::{self, Occupancy, Rect};
use super::plot::{palette, Mark, Plot};
use super::text::{self, text_width, FAMILY};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Font sizes (plotters units at scale 1): title, tick labels, axis titles, legend, marks.
const TITLE: f64 = 24.0;
const TICK: f64 = 17.0;
const DESC: f64 = 19.0;
const LEGEND: f64 = 16.0;
const MARK: f64 = 14.0;

/// Legend rows at most; further labelled lines are counted in a last row.
const MAX_LEGEND_ROWS: usize = 12;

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

/// Pixel path length, in figure widths, beyond which a dashed line is drawn solid.
const DENSE_PATH: f64 = 20.0;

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

/// Draws `plot` on `root` at scale `s` (1 for the SVG, [`PNG_SCALE`](super::PNG_SCALE) for the PNG).
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plot: &Plot,
    s: f64,
) -> Result<Drawn, String> {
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
        // A line whose path runs many times across the figure (a long record's envelope, a
        // dense band) is drawn solid: its dashes would be hundreds of thousands of shapes
        // that look like the solid band.
        let pieces: Vec<Vec<(f64, f64)>> = l
            .pieces
            .iter()
            .map(|piece| piece.iter().map(|&p| to_px(&chart, p)).collect())
            .collect();
        let path: f64 = pieces
            .iter()
            .flat_map(|px| px.windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)))
            .sum();
        let dense = path > DENSE_PATH * w;
        for (piece, px) in l.pieces.iter().zip(pieces) {
            drawn_lines.push(px);
            if l.dashed && !dense {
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
