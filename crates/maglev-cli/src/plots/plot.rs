//! What a figure shows: the [`Plot`] with its lines ([`Series`]), vertical marks ([`Mark`]) and
//! ringed point ([`Highlight`]), and the colour palette of lines that name none.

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
    pub(super) fn data(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            ..Self::default()
        }
    }
    /// A dashed reference line.
    pub(super) fn reference(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        color: Option<(u8, u8, u8)>,
    ) -> Self {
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

/// Colour `i` of the palette (Tableau 10, then darker variants): distinct on white,
/// colour-blind friendlier than HSV.
pub(super) fn palette(i: usize) -> (u8, u8, u8) {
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
