//! The scalar results of a run: extremes gathered row by row as the run records
//! (`Extremes`), the static reference of the dynamic amplification factors, and the
//! settings warnings.

use crate::diagnostics::{self, Warning};
use crate::guideway::Structure;
use crate::model::{Channel, Model, Quantity};
use crate::vehicle::PointForce;

/// Where and when an extreme value of a run happened.
#[derive(Debug, Clone, PartialEq)]
pub struct Peak {
    /// The value (m/s^2 for an acceleration, m for a gap).
    pub value: f64,
    /// Simulated time (s).
    pub time: f64,
    /// Position of the vehicle's reference point (m).
    pub position: f64,
    /// Where the vehicle was: `"span k"` (its reference point on span k, every load point on
    /// the guideway), `"entering the guideway"`, `"leaving the guideway"`, `"approach"` or
    /// `"past the guideway"` (see [`place`]).
    pub place: String,
    /// The magnet (from 1), for a gap.
    pub magnet: Option<usize>,
}

/// Per-span figures of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SpanSummary {
    /// Largest mid-span deflection (m, downward).
    pub midspan_max_deflection: f64,
    /// Smallest (most upward) mid-span deflection (m, downward positive).
    pub midspan_min_deflection: f64,
    /// Largest static mid-span deflection under the same loads at any vehicle position (m).
    pub static_midspan_deflection: f64,
    /// Dynamic amplification factor `midspan_max_deflection / static_midspan_deflection`; NaN
    /// unless the whole vehicle crossed the span during the run (a DAF of a span not crossed,
    /// or of a vehicle at rest, means nothing).
    pub dynamic_amplification: f64,
    /// Whether every load point of the vehicle passed the span's far end during the run.
    pub crossed: bool,
}

/// The peaks of one car of a train.
#[derive(Debug, Clone, PartialEq)]
pub struct CarSummary {
    /// Largest |vertical body acceleration| (m/s^2).
    pub max_abs_body_accel: f64,
    /// Where it happened.
    pub max_abs_body_accel_at: Peak,
    /// Smallest and largest air gap over the car's magnets (m).
    pub gap_range: (f64, f64),
    /// Where the smallest gap happened (magnet numbered within the car, from 1).
    pub min_gap_at: Peak,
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
    /// Where the largest |body acceleration| happened.
    pub max_abs_body_accel_at: Option<Peak>,
    /// Where the smallest and the largest gap happened.
    pub min_gap_at: Option<Peak>,
    /// Where the largest gap happened.
    pub max_gap_at: Option<Peak>,
    /// Per car of a train (front car first; empty for a vehicle alone): its own peaks. The
    /// fields above are the worst car's.
    pub cars: Vec<CarSummary>,
    /// Number of time steps taken.
    pub steps: u64,
    /// Settings that make the results suspect ([`diagnostics::warnings`]).
    pub warnings: Vec<Warning>,
}

/// Extremes of the recorded rows, gathered as they are recorded.
#[derive(Debug, Clone)]
pub(crate) struct Extremes {
    /// Columns of the mid-span deflections (consecutive, as the catalog lays them out: their
    /// extremes are taken over one slice of the row, which vectorises), and their largest and
    /// smallest values.
    spans: std::ops::Range<usize>,
    hi: Vec<f64>,
    lo: Vec<f64>,
    /// Column of the (first) body acceleration and its largest magnitude.
    accel: Option<usize>,
    max_abs_accel: f64,
    /// Per car of a train: body-acceleration column, largest magnitude and its `(time,
    /// position)`; gap columns (first, count), range, and `(time, position, magnet in car)`
    /// of the smallest.
    cars: Vec<CarExtremes>,
    /// Columns of the gaps and their range.
    gaps: Vec<usize>,
    gap_range: (f64, f64),
    /// Columns of time and position; `(time, position, magnet)` of the peak acceleration and of
    /// the smallest and largest gap (the first row that reached each).
    time: usize,
    position: usize,
    accel_at: (f64, f64),
    min_gap_at: (f64, f64, usize),
    max_gap_at: (f64, f64, usize),
    /// Position of the reference point in the last row.
    last_position: f64,
}

/// Extremes of one car of a train.
#[derive(Debug, Clone)]
struct CarExtremes {
    accel: usize,
    max_abs_accel: f64,
    accel_at: (f64, f64),
    gaps: std::ops::Range<usize>,
    gap_range: (f64, f64),
    min_gap_at: (f64, f64, usize),
}

impl Extremes {
    pub fn new(channels: &[Channel]) -> Self {
        let train_cars = channels.iter().filter_map(|c| c.car).max().map_or(0, |c| c + 1);
        let cars = (0..train_cars)
            .map(|k| {
                let of = |q: Quantity| {
                    (0..channels.len())
                        .filter(move |&i| channels[i].quantity == q && channels[i].car == Some(k))
                };
                let gaps: Vec<usize> = of(Quantity::Gap).collect();
                CarExtremes {
                    accel: of(Quantity::BodyAccel).next().expect("every car has a body"),
                    max_abs_accel: 0.0,
                    accel_at: (f64::NAN, f64::NAN),
                    gaps: gaps.first().copied().unwrap_or(0)..gaps.last().map_or(0, |g| g + 1),
                    gap_range: (f64::INFINITY, f64::NEG_INFINITY),
                    min_gap_at: (f64::NAN, f64::NAN, 0),
                }
            })
            .collect();
        let cols = |q: Quantity| -> Vec<usize> {
            (0..channels.len())
                .filter(|&i| channels[i].quantity == q)
                .collect()
        };
        let spans = cols(Quantity::MidspanDeflection);
        debug_assert!(
            spans.windows(2).all(|w| w[1] == w[0] + 1),
            "mid-span columns in one group"
        );
        let spans = spans.first().copied().unwrap_or(0)..spans.last().map_or(0, |c| c + 1);
        Self {
            hi: vec![f64::NEG_INFINITY; spans.len()],
            lo: vec![f64::INFINITY; spans.len()],
            spans,
            accel: cols(Quantity::BodyAccel).first().copied(),
            max_abs_accel: 0.0,
            cars,
            gaps: cols(Quantity::Gap),
            gap_range: (f64::INFINITY, f64::NEG_INFINITY),
            time: cols(Quantity::Time).first().copied().unwrap_or(0),
            position: cols(Quantity::Position).first().copied().unwrap_or(0),
            accel_at: (f64::NAN, f64::NAN),
            min_gap_at: (f64::NAN, f64::NAN, 0),
            max_gap_at: (f64::NAN, f64::NAN, 0),
            last_position: f64::NAN,
        }
    }

    /// Take in one recorded row.
    pub fn add(&mut self, row: &[f64]) {
        // Over every span of a long line each row: one pass over their slice.
        for ((h, l), &v) in self.hi.iter_mut().zip(&mut self.lo).zip(&row[self.spans.clone()]) {
            *h = h.max(v);
            *l = l.min(v);
        }
        let at = (row[self.time], row[self.position]);
        self.last_position = at.1;
        if let Some(c) = self.accel {
            if row[c].abs() > self.max_abs_accel || self.accel_at.0.is_nan() {
                self.accel_at = at;
            }
            self.max_abs_accel = self.max_abs_accel.max(row[c].abs());
        }
        for car in &mut self.cars {
            let a = row[car.accel].abs();
            if a > car.max_abs_accel || car.accel_at.0.is_nan() {
                car.accel_at = at;
            }
            car.max_abs_accel = car.max_abs_accel.max(a);
            for (j, &g) in row[car.gaps.clone()].iter().enumerate() {
                if g < car.gap_range.0 {
                    car.min_gap_at = (at.0, at.1, j);
                }
                car.gap_range = (car.gap_range.0.min(g), car.gap_range.1.max(g));
            }
        }
        if let Some(worst) = self.cars.iter().map(|c| c.max_abs_accel).reduce(f64::max) {
            // The train's peak is the worst car's (its own place and time).
            if worst > self.max_abs_accel {
                let car = self
                    .cars
                    .iter()
                    .find(|c| c.max_abs_accel == worst)
                    .expect("the worst");
                self.max_abs_accel = worst;
                self.accel_at = car.accel_at;
            }
        }
        for (j, &c) in self.gaps.iter().enumerate() {
            let r = &mut self.gap_range;
            if row[c] < r.0 {
                self.min_gap_at = (at.0, at.1, j);
            }
            if row[c] > r.1 {
                self.max_gap_at = (at.0, at.1, j);
            }
            *r = (r.0.min(row[c]), r.1.max(row[c]));
        }
    }

    /// The summary of a run of `model` whose rows these are.
    pub fn summary(&self, model: &Model) -> Summary {
        let stat = static_midspan_deflections(model);
        let (rear, _) = model.interaction().offset_range();
        let spans = (0..self.spans.len())
            .map(|k| {
                let (max, min) = (self.hi[k], self.lo[k]);
                let sp = &model.guideway.spans[k];
                let crossed = self.last_position + rear >= sp.start + sp.length;
                SpanSummary {
                    midspan_max_deflection: max,
                    midspan_min_deflection: min,
                    static_midspan_deflection: stat[k],
                    dynamic_amplification: if stat[k] > 0.0 && crossed {
                        max / stat[k]
                    } else {
                        f64::NAN
                    },
                    crossed,
                }
            })
            .collect();
        let peak = |value: f64, (time, position): (f64, f64), magnet: Option<usize>| Peak {
            value,
            time,
            position,
            place: place(model, position),
            magnet,
        };
        let has_gaps = !self.gaps.is_empty();
        let (mg, xg) = (self.min_gap_at, self.max_gap_at);
        let sys = model.system();
        Summary {
            simulated_time: sys.time(),
            spans,
            max_abs_body_accel: self.accel.map(|_| self.max_abs_accel),
            gap_range: has_gaps.then_some(self.gap_range),
            max_abs_body_accel_at: self.accel.map(|_| peak(self.max_abs_accel, self.accel_at, None)),
            min_gap_at: has_gaps.then(|| peak(self.gap_range.0, (mg.0, mg.1), Some(mg.2 + 1))),
            max_gap_at: has_gaps.then(|| peak(self.gap_range.1, (xg.0, xg.1), Some(xg.2 + 1))),
            cars: self
                .cars
                .iter()
                .map(|c| CarSummary {
                    max_abs_body_accel: c.max_abs_accel,
                    max_abs_body_accel_at: peak(c.max_abs_accel, c.accel_at, None),
                    gap_range: c.gap_range,
                    min_gap_at: peak(
                        c.gap_range.0,
                        (c.min_gap_at.0, c.min_gap_at.1),
                        Some(c.min_gap_at.2 + 1),
                    ),
                })
                .collect(),
            steps: sys.steps(),
            warnings: diagnostics::warnings(model),
        }
    }
}

/// Where the vehicle is with its reference point at `position` (m): `"approach"` or `"past the
/// guideway"` when every load point is off it, `"entering the guideway"` or `"leaving the
/// guideway"` when some are, else `"span k"` (from 1) of the reference point.
pub fn place(model: &Model, position: f64) -> String {
    let (rear, front) = model.interaction().offset_range();
    let end = model.guideway.total_length();
    let (x0, x1) = (position + rear, position + front);
    if x1 < 0.0 {
        "approach".into()
    } else if x0 > end {
        "past the guideway".into()
    } else if x0 < 0.0 {
        "entering the guideway".into()
    } else if x1 > end {
        "leaving the guideway".into()
    } else {
        let span = model.guideway.locate(position).map_or(0, |l| l.span);
        format!("span {}", span + 1)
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
    // Identical structures (one shared model: equal simply supported spans, repeated
    // continuous units) have the same references: computed once, for all spans of a
    // structure together.
    let mut done: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut out = vec![0.0; g.spans.len()];
    for st in &g.structures {
        let i = done
            .iter()
            .position(|(first, _)| g.structures[*first].shares_model_with(st))
            .unwrap_or_else(|| {
                let first = st.spans.start;
                let s = g.spans[first].structure;
                done.push((s, static_midspan_deflections_of(model, st, &loads, lo, hi, h)));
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
