//! Layout of a figure that does not need the drawing library: tick positions and labels,
//! clipping of lines to the frame, and where the legend goes so that it hides no data.

/// A rectangle in pixels, `x0 <= x1`, `y0 <= y1` (y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left.
    pub x0: f64,
    /// Top.
    pub y0: f64,
    /// Right.
    pub x1: f64,
    /// Bottom.
    pub y1: f64,
}

impl Rect {
    /// Whether the two rectangles share any point.
    pub fn intersects(&self, o: &Rect) -> bool {
        self.x0 <= o.x1 && o.x0 <= self.x1 && self.y0 <= o.y1 && o.y0 <= self.y1
    }

    /// Whether the segment a-b has a point inside (or on the edge of) the rectangle.
    pub fn touches_segment(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        clip_segment(a, b, (self.x0, self.x1), (self.y0, self.y1)).is_some()
    }
}

/// Ticks of an axis: positions (in axis units: log10 of the value on a log axis), minor
/// grid positions, and their labels, all distinct.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Labelled positions.
    pub major: Vec<f64>,
    /// Unlabelled grid positions.
    pub minor: Vec<f64>,
    /// Label of each major position.
    pub labels: Vec<String>,
}

impl Ticks {
    /// The label of the major tick at `v` (empty if `v` is not one).
    pub fn label(&self, v: f64) -> String {
        self.major
            .iter()
            .position(|m| (m - v).abs() <= 1e-9 * m.abs().max(1e-300))
            .map(|i| self.labels[i].clone())
            .unwrap_or_default()
    }
}

/// Step of 1, 2 or 5 times a power of ten giving at most `max` ticks over `lo..=hi`.
fn nice_step(lo: f64, hi: f64, max: usize) -> f64 {
    let span = (hi - lo).abs();
    let raw = span / max.max(2).saturating_sub(1) as f64;
    let mut p = 10f64.powf(raw.log10().floor());
    loop {
        for m in [1.0, 2.0, 5.0] {
            let step = m * p;
            if (((hi / step).floor() - (lo / step).ceil()) as usize) < max {
                return step;
            }
        }
        p *= 10.0;
    }
}

/// Tick label of `v` on an axis with tick `step`: enough decimals that neighbouring ticks
/// differ, never "-0"; in scientific notation for very large or small magnitudes.
pub fn tick_label(v: f64, step: f64) -> String {
    let mag = v.abs().max(step);
    if step < 1e-4 || mag >= 1e7 {
        // Mantissa digits so that one step still changes the label.
        let digits = (mag.log10().floor() - step.log10().floor()).clamp(0.0, 15.0) as usize;
        let s = format!("{v:.digits$e}");
        return if v == 0.0 { "0".into() } else { s };
    }
    let decimals = (-step.log10().floor()).clamp(0.0, 15.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Ticks of a linear axis over `lo..hi`: at most `max` labelled ones, at 1, 2 or 5 times
/// a power of ten, a minor line half-way between.
pub fn linear_ticks(lo: f64, hi: f64, max: usize) -> Ticks {
    if hi <= lo || !lo.is_finite() || !hi.is_finite() {
        return Ticks {
            major: vec![lo],
            minor: vec![],
            labels: vec![tick_label(lo, lo.abs().max(1.0))],
        };
    }
    let step = nice_step(lo, hi, max);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    // Multiples of the step (no accumulated rounding), zero exactly zero.
    let major: Vec<f64> = (first..=last).map(|i| i as f64 * step).collect();
    let minor: Vec<f64> = (first - 1..=last)
        .map(|i| (i as f64 + 0.5) * step)
        .filter(|v| *v > lo && *v < hi)
        .collect();
    let labels = major.iter().map(|&v| tick_label(v, step)).collect();
    Ticks { major, minor, labels }
}

/// Label of a value on a log axis, 3 significant digits: 1e-6, 2.5e-5, 0.01, 1, 100 ...
pub fn log_label(v: f64) -> String {
    log_label_as(v, false)
}

/// [`log_label`], always in powers of ten (`1e-3`, `1e0`) when `exponent` is set.
fn log_label_as(v: f64, exponent: bool) -> String {
    if !(v.is_finite() && v > 0.0) {
        return format!("{v}");
    }
    let mut e = v.log10().floor() as i32;
    let mut m = (v / 10f64.powi(e) * 100.0).round() / 100.0;
    if m >= 10.0 {
        m /= 10.0;
        e += 1;
    }
    if !exponent && (-3..=3).contains(&e) {
        format!("{}", (m * 10f64.powi(e) * 1e6).round() / 1e6)
    } else {
        format!("{m}e{e}")
    }
}

/// Ticks of a log axis given in decades `lo..hi` (log10 of the values): labelled decades
/// (every other one beyond 8 decades; with 1, 2 and 5 within a decade or two) and minor
/// lines at 2..9 times each decade.
pub fn log_ticks(lo: f64, hi: f64) -> Ticks {
    let decades = hi - lo;
    let mut major = Vec::new();
    let (d0, d1) = (lo.floor() as i32, hi.ceil() as i32);
    let every = if decades > 8.0 { 2 } else { 1 };
    let mantissas: &[f64] = if decades < 2.5 { &[1.0, 2.0, 5.0] } else { &[1.0] };
    for d in d0..=d1 {
        if d.rem_euclid(every) != 0 {
            continue;
        }
        for &m in mantissas {
            let v = (m * 10f64.powi(d)).log10();
            if v >= lo - 1e-12 && v <= hi + 1e-12 {
                major.push(v);
            }
        }
    }
    let minor = if decades <= 7.0 {
        (d0..=d1)
            .flat_map(|d| (1..10).map(move |k| (f64::from(k) * 10f64.powi(d)).log10()))
            .filter(|v| *v > lo && *v < hi && !major.iter().any(|m| (m - v).abs() < 1e-9))
            .collect()
    } else {
        Vec::new()
    };
    // One notation for the whole axis: powers of ten as soon as one label needs them.
    let exponent = major.iter().any(|v| !(-3.0 - 1e-9..4.0).contains(v));
    let labels = major
        .iter()
        .map(|&v| log_label_as(10f64.powf(v), exponent))
        .collect();
    Ticks { major, minor, labels }
}

/// The part of segment a-b inside `[x0, x1] x [y0, y1]` (Liang-Barsky), if any.
pub fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - x0), (dx, x1 - a.0), (-dy, a.1 - y0), (dy, y1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some(((a.0 + t0 * dx, a.1 + t0 * dy), (a.0 + t1 * dx, a.1 + t1 * dy)))
}

/// A polyline cut to the frame `[x0, x1] x [y0, y1]`: the pieces inside, in order; where
/// the line leaves the frame it ends at the edge (never drawn outside).
pub fn clip_polyline(points: &[(f64, f64)], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let inside = |p: (f64, f64)| p.0 >= xr.0 && p.0 <= xr.1 && p.1 >= yr.0 && p.1 <= yr.1;
    if points.len() == 1 && inside(points[0]) {
        return vec![points.to_vec()];
    }
    for w in points.windows(2) {
        match clip_segment(w[0], w[1], xr, yr) {
            Some((p, q)) => {
                if cur.last() != Some(&p) {
                    if !cur.is_empty() {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.push(p);
                }
                cur.push(q);
                if q != w[1] {
                    out.push(std::mem::take(&mut cur));
                }
            }
            None => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Which parts of the plotting area are drawn on, on a grid of square cells.
pub struct Occupancy {
    area: Rect,
    cell: f64,
    cols: usize,
    rows: usize,
    busy: Vec<bool>,
}

impl Occupancy {
    /// An empty grid over `area` with cells of `cell` px.
    pub fn new(area: Rect, cell: f64) -> Self {
        let cols = ((area.x1 - area.x0) / cell).ceil().max(1.0) as usize;
        let rows = ((area.y1 - area.y0) / cell).ceil().max(1.0) as usize;
        Self {
            area,
            cell,
            cols,
            rows,
            busy: vec![false; cols * rows],
        }
    }

    fn cell_of(&self, x: f64, y: f64) -> (usize, usize) {
        let c = ((x - self.area.x0) / self.cell)
            .floor()
            .clamp(0.0, (self.cols - 1) as f64);
        let r = ((y - self.area.y0) / self.cell)
            .floor()
            .clamp(0.0, (self.rows - 1) as f64);
        (c as usize, r as usize)
    }

    /// Marks the cells a segment (px) passes through, the part inside the area.
    pub fn segment(&mut self, a: (f64, f64), b: (f64, f64)) {
        let Some((a, b)) = clip_segment(a, b, (self.area.x0, self.area.x1), (self.area.y0, self.area.y1))
        else {
            return;
        };
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let n = (len / (0.25 * self.cell)).ceil().max(1.0) as usize;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let (c, r) = self.cell_of(a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            self.busy[r * self.cols + c] = true;
        }
    }

    /// Marks the cells a rectangle (px) covers.
    pub fn rect(&mut self, r: &Rect) {
        if !r.intersects(&self.area) {
            return;
        }
        let (c0, r0) = self.cell_of(r.x0, r.y0);
        let (c1, r1) = self.cell_of(r.x1, r.y1);
        for row in r0..=r1 {
            for c in c0..=c1 {
                self.busy[row * self.cols + c] = true;
            }
        }
    }

    /// Whether no marked cell meets `r`.
    pub fn free(&self, r: &Rect) -> bool {
        if !r.intersects(&self.area) {
            return true;
        }
        let (c0, r0) = self.cell_of(r.x0, r.y0);
        let (c1, r1) = self.cell_of(r.x1, r.y1);
        (r0..=r1).all(|row| (c0..=c1).all(|c| !self.busy[row * self.cols + c]))
    }
}

/// Where a legend of `size` (px) goes inside the plotting area without covering anything
/// marked in `occ`, at least `gap` px from it and `inset` px inside the frame: the upper
/// right corner, else upper left, lower right, lower left, else the first free place down
/// the right, then the left side, then anywhere. `None` when there is no free place (the
/// legend then goes beside the plot).
pub fn place_legend(occ: &Occupancy, size: (f64, f64), inset: f64, gap: f64) -> Option<Rect> {
    let a = occ.area;
    let (w, h) = size;
    if w + 2.0 * inset > a.x1 - a.x0 || h + 2.0 * inset > a.y1 - a.y0 {
        return None;
    }
    let at = |x: f64, y: f64| Rect {
        x0: x,
        y0: y,
        x1: x + w,
        y1: y + h,
    };
    let fits = |r: &Rect| {
        occ.free(&Rect {
            x0: r.x0 - gap,
            y0: r.y0 - gap,
            x1: r.x1 + gap,
            y1: r.y1 + gap,
        })
    };
    let (left, right) = (a.x0 + inset, a.x1 - inset - w);
    let (top, bottom) = (a.y0 + inset, a.y1 - inset - h);
    let corners = [at(right, top), at(left, top), at(right, bottom), at(left, bottom)];
    if let Some(r) = corners.into_iter().find(|r| fits(r)) {
        return Some(r);
    }
    let step = occ.cell;
    let ys: Vec<f64> = (0..)
        .map(|i| top + i as f64 * step)
        .take_while(|y| *y <= bottom)
        .collect();
    for x in [right, left] {
        if let Some(r) = ys.iter().map(|&y| at(x, y)).find(|r| fits(r)) {
            return Some(r);
        }
    }
    let xs: Vec<f64> = (0..)
        .map(|i| right - i as f64 * step)
        .take_while(|x| *x >= left)
        .collect();
    ys.iter()
        .flat_map(|&y| xs.iter().map(move |&x| (x, y)))
        .map(|(x, y)| at(x, y))
        .find(|r| fits(r))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area() -> Rect {
        Rect {
            x0: 100.0,
            y0: 50.0,
            x1: 900.0,
            y1: 450.0,
        }
    }

    /// Pixel of a data point on the area for data ranges x 0..10, y -1..1.
    fn px(p: (f64, f64)) -> (f64, f64) {
        let a = area();
        (
            a.x0 + p.0 / 10.0 * (a.x1 - a.x0),
            a.y1 - (p.1 + 1.0) / 2.0 * (a.y1 - a.y0),
        )
    }

    fn occupancy(lines: &[Vec<(f64, f64)>]) -> Occupancy {
        let mut occ = Occupancy::new(area(), 6.0);
        for l in lines {
            for w in l.windows(2) {
                occ.segment(px(w[0]), px(w[1]));
            }
        }
        occ
    }

    /// No segment of any line passes through the rectangle (exact geometry, not the grid).
    fn clear_of(r: &Rect, lines: &[Vec<(f64, f64)>]) -> bool {
        lines
            .iter()
            .all(|l| l.windows(2).all(|w| !r.touches_segment(px(w[0]), px(w[1]))))
    }

    #[test]
    fn the_legend_hides_neither_the_limit_lines_nor_the_signal() {
        // A body acceleration well inside +-0.9 with the limit lines at +-0.9, as in Fig. 12:
        // the upper corners are crossed by the limit line, so the legend goes below it.
        let signal: Vec<(f64, f64)> = (0..=1000)
            .map(|i| {
                let t = i as f64 / 100.0;
                (t, 0.3 * (3.0 * t).sin())
            })
            .collect();
        let lines = vec![
            signal,
            vec![(0.0, 0.9), (10.0, 0.9)],
            vec![(0.0, -0.9), (10.0, -0.9)],
        ];
        let occ = occupancy(&lines);
        let r = place_legend(&occ, (220.0, 70.0), 8.0, 4.0).expect("room between signal and limit");
        assert!(clear_of(&r, &lines), "{r:?}");
        let a = area();
        assert!(r.x0 >= a.x0 && r.x1 <= a.x1 && r.y0 >= a.y0 && r.y1 <= a.y1);
        // Right side preferred, between the upper limit line and the signal.
        assert!((r.x1 - (a.x1 - 8.0)).abs() < 1e-9);
        assert!(r.y0 > px((0.0, 0.9)).1 && r.y1 < px((0.0, 0.3)).1, "{r:?}");
    }

    #[test]
    fn a_free_upper_right_corner_is_taken_and_a_full_plot_has_no_place() {
        let low = vec![(0.0, -0.8), (10.0, -0.7)];
        let r = place_legend(&occupancy(std::slice::from_ref(&low)), (200.0, 60.0), 8.0, 4.0).unwrap();
        assert_eq!((r.x1, r.y0), (area().x1 - 8.0, area().y0 + 8.0));
        // A zigzag over the whole area leaves no room for the legend.
        let zig: Vec<(f64, f64)> = (0..=200)
            .map(|i| (i as f64 / 20.0, if i % 2 == 0 { -1.0 } else { 1.0 }))
            .collect();
        assert_eq!(place_legend(&occupancy(&[zig]), (200.0, 60.0), 8.0, 4.0), None);
        // A legend larger than the area never fits.
        assert_eq!(place_legend(&occupancy(&[]), (900.0, 60.0), 8.0, 4.0), None);
    }

    #[test]
    fn lines_are_cut_at_the_frame() {
        let pts = [(-1.0, 0.0), (1.0, 0.0), (3.0, 4.0), (5.0, 0.5), (6.0, 0.5)];
        let pieces = clip_polyline(&pts, (0.0, 5.5), (0.0, 2.0));
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        assert_eq!(pieces[0], vec![(0.0, 0.0), (1.0, 0.0), (2.0, 2.0)]);
        assert_eq!(pieces[1][0].1, 2.0);
        assert_eq!(*pieces[1].last().unwrap(), (5.5, 0.5));
        for p in pieces.iter().flatten() {
            assert!((0.0..=5.5).contains(&p.0) && (0.0..=2.0).contains(&p.1));
        }
        assert!(clip_polyline(&[(0.0, 5.0), (1.0, 6.0)], (0.0, 1.0), (0.0, 1.0)).is_empty());
    }

    #[test]
    fn tick_labels_are_distinct_whatever_the_range() {
        for (lo, hi) in [
            (0.007_895, 0.007_935),
            (7.895, 7.935),
            (-0.53, 0.53),
            (1.0e-7, 3.0e-7),
            (15.0, 35.0),
            (0.0, 1.0e8),
            (1.009, 1.0684),
            (-3.2, 9.1),
        ] {
            let t = linear_ticks(lo, hi, 8);
            assert!(
                t.major.len() >= 3 && t.major.len() <= 8,
                "{lo}..{hi}: {:?}",
                t.major
            );
            assert!(t.major.iter().all(|v| *v >= lo && *v <= hi));
            let mut l = t.labels.clone();
            l.dedup();
            assert_eq!(l.len(), t.labels.len(), "{lo}..{hi}: {:?}", t.labels);
            // Each label reads back as its tick to within a tenth of the step.
            let step = t.major[1] - t.major[0];
            for (v, s) in t.major.iter().zip(&t.labels) {
                let back: f64 = s.parse().unwrap();
                assert!((back - v).abs() <= 0.1 * step, "{s} for {v}");
            }
        }
        assert_eq!(
            linear_ticks(-0.53, 0.53, 8).labels,
            ["-0.4", "-0.2", "0.0", "0.2", "0.4"]
        );
        assert_eq!(linear_ticks(7.895, 7.935, 8).labels[0], "7.90");
    }

    #[test]
    fn log_ticks_label_decades() {
        let t = log_ticks(-12.0, -4.3);
        assert_eq!(t.labels.first().map(String::as_str), Some("1e-12"));
        assert_eq!(t.labels.last().map(String::as_str), Some("1e-5"));
        // One notation per axis: 1e-3, not 0.001, beside 1e-4.
        assert_eq!(log_ticks(-9.0, -3.0).labels[6], "1e-3");
        let band = log_ticks(0.5f64.log10(), 80f64.log10());
        assert_eq!(band.labels, ["0.5", "1", "2", "5", "10", "20", "50"]);
        assert!(band.minor.iter().all(|m| !band.major.contains(m)));
        assert_eq!(log_label(9.99999998e-5), "1e-4");
        assert_eq!(log_label(2.5e-7), "2.5e-7");
        assert_eq!(log_label(0.0099999999), "0.01");
    }
}
