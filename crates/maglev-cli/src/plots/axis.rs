//! The axes of a figure: the range shown (fitted to the data or given), the ticks in axis units
//! (log10 of the values on a log axis), categories, and the coordinate plotters draws with.

use super::layout::{self, Ticks};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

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

/// One axis: shown range and ticks, in axis units (log10 of the values on a log axis).
pub(super) struct Axis {
    pub(super) lo: f64,
    pub(super) hi: f64,
    log: bool,
    pub(super) ticks: Ticks,
}

impl Axis {
    pub(super) fn new(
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

    pub(super) fn categorical(names: &[String]) -> Self {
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
    pub(super) fn to_axis(&self, v: f64) -> Option<f64> {
        match (self.log, v.is_finite()) {
            (_, false) => None,
            (true, _) if v <= 0.0 => None,
            (true, _) => Some(v.log10()),
            (false, _) => Some(v),
        }
    }

    pub(super) fn coord(&self) -> TickCoord {
        TickCoord {
            inner: (self.lo..self.hi).into(),
            major: self.ticks.major.clone(),
            minor: self.ticks.minor.clone(),
        }
    }
}

/// A linear coordinate with given grid positions (plotters' own `WithKeyPoints` cannot take
/// a label formatter).
pub(super) struct TickCoord {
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
