//! The scalar results of a run: extremes gathered row by row as the run records
//! (`Extremes`), the static reference of the dynamic amplification factors, and the
//! settings warnings.

use crate::diagnostics::{self, Warning};
use crate::guideway::Structure;
use crate::model::{Channel, Model, Quantity};
use crate::vehicle::PointForce;

/// Per-span figures of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SpanSummary {
    /// Largest mid-span deflection (m, downward).
    pub midspan_max_deflection: f64,
    /// Smallest (most upward) mid-span deflection (m, downward positive).
    pub midspan_min_deflection: f64,
    /// Largest static mid-span deflection under the same loads at any vehicle position (m).
    pub static_midspan_deflection: f64,
    /// Dynamic amplification factor `midspan_max_deflection / static_midspan_deflection`.
    pub dynamic_amplification: f64,
}

/// Scalar results of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Simulated time reached (s).
    pub simulated_time: f64,
    /// Per span, in travel order.
    pub spans: Vec<SpanSummary>,
    /// Largest |vertical body acceleration| (m/s^2), when the vehicle has a body.
    pub max_abs_body_accel: Option<f64>,
    /// Smallest and largest air gap over all magnets (m), for a maglev.
    pub gap_range: Option<(f64, f64)>,
    /// Number of time steps taken.
    pub steps: u64,
    /// Settings that make the results suspect ([`diagnostics::warnings`]).
    pub warnings: Vec<Warning>,
}

/// Extremes of the recorded rows, gathered as they are recorded.
#[derive(Debug, Clone)]
pub(crate) struct Extremes {
    /// Columns of the mid-span deflections, and their largest and smallest values.
    spans: Vec<usize>,
    hi: Vec<f64>,
    lo: Vec<f64>,
    /// Column of the body acceleration and its largest magnitude.
    accel: Option<usize>,
    max_abs_accel: f64,
    /// Columns of the gaps and their range.
    gaps: Vec<usize>,
    gap_range: (f64, f64),
}

impl Extremes {
    pub fn new(channels: &[Channel]) -> Self {
        let cols = |q: Quantity| -> Vec<usize> {
            (0..channels.len())
                .filter(|&i| channels[i].quantity == q)
                .collect()
        };
        let spans = cols(Quantity::MidspanDeflection);
        Self {
            hi: vec![f64::NEG_INFINITY; spans.len()],
            lo: vec![f64::INFINITY; spans.len()],
            spans,
            accel: cols(Quantity::BodyAccel).first().copied(),
            max_abs_accel: 0.0,
            gaps: cols(Quantity::Gap),
            gap_range: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }

    /// Take in one recorded row.
    pub fn add(&mut self, row: &[f64]) {
        for ((h, l), &c) in self.hi.iter_mut().zip(&mut self.lo).zip(&self.spans) {
            *h = h.max(row[c]);
            *l = l.min(row[c]);
        }
        if let Some(c) = self.accel {
            self.max_abs_accel = self.max_abs_accel.max(row[c].abs());
        }
        for &c in &self.gaps {
            let r = &mut self.gap_range;
            *r = (r.0.min(row[c]), r.1.max(row[c]));
        }
    }

    /// The summary of a run of `model` whose rows these are.
    pub fn summary(&self, model: &Model) -> Summary {
        let stat = static_midspan_deflections(model);
        let spans = (0..self.spans.len())
            .map(|k| {
                let (max, min) = (self.hi[k], self.lo[k]);
                SpanSummary {
                    midspan_max_deflection: max,
                    midspan_min_deflection: min,
                    static_midspan_deflection: stat[k],
                    dynamic_amplification: if stat[k] > 0.0 { max / stat[k] } else { f64::NAN },
                }
            })
            .collect();
        let sys = model.system();
        Summary {
            simulated_time: sys.time(),
            spans,
            max_abs_body_accel: self.accel.map(|_| self.max_abs_accel),
            gap_range: (!self.gaps.is_empty()).then_some(self.gap_range),
            steps: sys.steps(),
            warnings: diagnostics::warnings(model),
        }
    }
}

/// Largest static mid-span deflection of every span under the vehicle's static loads, over
/// all vehicle positions (full FE stiffness, by reciprocity from unit loads at mid-span).
pub fn static_midspan_deflections(model: &Model) -> Vec<f64> {
    let loads = model.static_loads();
    let g = &model.guideway;
    let (lo, hi) = loads
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
            (a.min(f.offset), b.max(f.offset))
        });
    let h = g
        .spans
        .iter()
        .map(|s| s.element_length)
        .fold(f64::INFINITY, f64::min)
        / 8.0;
    // Identical structures (a route of equal simply supported spans) have the same
    // references: computed once, for all spans of a structure together.
    let mut done: Vec<(Vec<u64>, Vec<f64>)> = Vec::new();
    let mut out = vec![0.0; g.spans.len()];
    for st in &g.structures {
        let key: Vec<u64> = g.spans[st.spans.clone()]
            .iter()
            .map(|s| s.length.to_bits())
            .collect();
        let i = done.iter().position(|(k, _)| *k == key).unwrap_or_else(|| {
            done.push((key, static_midspan_deflections_of(model, st, &loads, lo, hi, h)));
            done.len() - 1
        });
        out[st.spans.clone()].copy_from_slice(&done[i].1);
    }
    out
}

/// The largest static mid-span deflection of each span of structure `st`, over the vehicle
/// positions that put a load on it.
fn static_midspan_deflections_of(
    model: &Model,
    st: &Structure,
    loads: &[PointForce],
    lo: f64,
    hi: f64,
    h: f64,
) -> Vec<f64> {
    let g = &model.guideway;
    let infl: Vec<_> = g.spans[st.spans.clone()]
        .iter()
        .map(|sp| g.static_solution(&[(sp.middle(), 1.0)]))
        .collect();
    let first = &g.spans[st.spans.start];
    let last = &g.spans[st.spans.end - 1];
    let (x0, x1) = (first.start - hi, last.start + last.length - lo);
    // Each load located once per vehicle position (from where it was at the last), for all
    // the spans.
    let mut hints = vec![0; loads.len()];
    let mut total = vec![0.0; infl.len()];
    let mut best = vec![0.0f64; infl.len()];
    let mut visit = |xr: f64| {
        total.iter_mut().for_each(|t| *t = 0.0);
        for (f, hint) in loads.iter().zip(&mut hints) {
            if let Some(l) = g.locate_near(xr + f.offset, hint) {
                g.add_static_deflections_at(&infl, &l, f.force, &mut total);
            }
        }
        for (b, t) in best.iter_mut().zip(&total) {
            *b = b.max(*t);
        }
    };
    let n = ((x1 - x0) / h).ceil().max(1.0);
    if n <= 1e6 {
        let n = n as usize;
        for i in 0..=n {
            visit(x0 + (x1 - x0) * i as f64 / n as f64);
        }
        return best;
    }
    // Loads far apart, or elements of very different lengths: put each load at 9
    // points of every element of the structure instead (bounded work).
    for f in loads {
        for span in &g.spans[st.spans.clone()] {
            let ne = (span.length / span.element_length).round() as usize;
            for k in 0..=8 * ne {
                visit(span.start + span.element_length * k as f64 / 8.0 - f.offset);
            }
        }
    }
    best
}
