//! Deterministic geometry of the levitation surface: span camber, support settlement, steps
//! at supports and local features. The same on both rails. Elevations in m, positive upward.
//!
//! Supports are at the span boundaries `x_0 = 0, x_1 = L_1, x_2 = L_1 + L_2, ...`, numbered
//! from 0 at `x = 0` to `n` at the end of span `n`.
//!
//! * **Camber** `c` (m at mid-span, positive upward: a hog): in every span a parabola
//!   `4 c xi (1 - xi)`, `xi = (x - x_k) / L`, zero at both supports; slope `4 c (1 - 2 xi) / L`.
//!   A parabola is the bow of a uniform curvature, as a prestressing or creep moment that is
//!   uniform along the span gives. None on the approaches.
//! * **Settlement** `d_k` at support `k` (m, positive: the support is lower): the surface drops
//!   by `d_k` at the support, varying linearly to the neighbouring supports (the rigid rotation
//!   of simply supported spans; on a continuous beam an approximation of its elastic line that
//!   passes through the same support values). At an end support the drop returns linearly to
//!   zero over one adjacent span length along the approach (a transition slab).
//! * **Step** `s_k` at support `k` (m, positive: the surface after the support is higher): a jump
//!   of `s_k` at `x_k`, the surface from `x_k` on (inclusive) being raised. Its slope is zero
//!   everywhere: the Dirac of the jump is not represented, so a magnet's gap jumps and its gap
//!   rate sees no impulse; a magnet spread over its length feels the step progressively. For a
//!   transition of finite length use a `ramp` feature.
//! * **Features** starting at `position` (m, route coordinate) over `length` (m), with
//!   `xi = (x - position) / length` in [0, 1]:
//!   - `dip` of `depth` (> 0, downward): `-depth (1 - cos 2 pi xi) / 2`, lowest (`-depth`) at
//!     the middle, zero with zero slope at both ends;
//!   - `bump` of `height` (> 0, upward): `+height (1 - cos 2 pi xi) / 2`;
//!   - `ramp` of `height` (signed, positive: higher after): `height (1 - cos pi xi) / 2`, then
//!     `height` for every `x` after the ramp (a smooth permanent change of level).
//!
//! Every part adds to the others.

use std::f64::consts::PI;

use super::Knots;
use crate::interaction::{Rail, SurfaceProfile};

/// A value at one support (settlement or step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportOffset {
    /// Support index: 0 at `x = 0`, `k` at the end of span `k`.
    pub support: usize,
    /// Value (m): settlement positive downward, step positive upward after the support.
    pub value: f64,
}

/// A local feature of the surface (shapes and signs in the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Feature {
    /// A smooth dip.
    Dip {
        /// Start (m).
        position: f64,
        /// Length (m), > 0.
        length: f64,
        /// Depth at the middle (m), > 0 downward.
        depth: f64,
    },
    /// A smooth bump.
    Bump {
        /// Start (m).
        position: f64,
        /// Length (m), > 0.
        length: f64,
        /// Height at the middle (m), > 0 upward.
        height: f64,
    },
    /// A smooth change of level.
    Ramp {
        /// Start (m).
        position: f64,
        /// Length (m), > 0.
        length: f64,
        /// Level after the ramp (m), positive upward.
        height: f64,
    },
}

impl Feature {
    /// Values of the `kind` key.
    pub const KINDS: [&'static str; 3] = ["dip", "bump", "ramp"];

    /// The `kind` key's value.
    pub fn kind(&self) -> &'static str {
        match self {
            Feature::Dip { .. } => "dip",
            Feature::Bump { .. } => "bump",
            Feature::Ramp { .. } => "ramp",
        }
    }

    /// `(position, length)` (m).
    pub fn extent(&self) -> (f64, f64) {
        match *self {
            Feature::Dip { position, length, .. }
            | Feature::Bump { position, length, .. }
            | Feature::Ramp { position, length, .. } => (position, length),
        }
    }

    /// `(elevation, slope)` of the feature at `x`.
    #[inline]
    pub fn at(&self, x: f64) -> (f64, f64) {
        let (p, l) = self.extent();
        let xi = (x - p) / l;
        match *self {
            Feature::Dip { depth: a, .. } | Feature::Bump { height: a, .. } => {
                if !(0.0..=1.0).contains(&xi) {
                    return (0.0, 0.0);
                }
                let a = if matches!(self, Feature::Dip { .. }) {
                    -a
                } else {
                    a
                };
                let (s, c) = libm::sincos(2.0 * PI * xi);
                (0.5 * a * (1.0 - c), a * PI * s / l)
            }
            Feature::Ramp { height, .. } => {
                if xi > 1.0 {
                    (height, 0.0)
                } else if xi >= 0.0 {
                    let (s, c) = libm::sincos(PI * xi);
                    (0.5 * height * (1.0 - c), 0.5 * height * PI * s / l)
                } else {
                    (0.0, 0.0)
                }
            }
        }
    }
}

/// The deterministic geometry over a guideway of given spans.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Support positions `x_0 = 0 .. x_n` (m).
    supports: Knots,
    /// `1 / L` of every span (1/m).
    inv_lengths: Vec<f64>,
    camber: f64,
    /// Settlement as a piecewise-linear elevation: knots and elevations (m), `None` when
    /// there is none.
    settlement: Option<(Knots, Vec<f64>)>,
    /// `steps[k]`: sum of the steps at supports `0..=k` (empty when there are none).
    steps: Vec<f64>,
    features: Vec<Feature>,
}

impl Geometry {
    /// The geometry over spans `span_lengths` (m). Support indices must be below
    /// `span_lengths.len() + 1` ([`super::ProfileSpec::validate`] checks them); others are
    /// ignored, and values at one support add up.
    pub fn new(
        span_lengths: &[f64],
        camber: f64,
        settlement: &[SupportOffset],
        steps: &[SupportOffset],
        features: &[Feature],
    ) -> Self {
        let mut supports = Vec::with_capacity(span_lengths.len() + 1);
        let mut x = 0.0;
        supports.push(x);
        for &l in span_lengths {
            x += l;
            supports.push(x);
        }
        let ns = supports.len();
        let per_support = |list: &[SupportOffset]| {
            let mut v = vec![0.0; ns];
            for o in list.iter().filter(|o| o.support < ns) {
                v[o.support] += o.value;
            }
            v
        };
        let settle = per_support(settlement);
        let settlement = (settle.iter().any(|&d| d != 0.0) && !span_lengths.is_empty()).then(|| {
            let first = span_lengths[0];
            let last = span_lengths[span_lengths.len() - 1];
            let mut x = Vec::with_capacity(ns + 2);
            x.push(-first);
            x.extend(&supports);
            x.push(supports[ns - 1] + last);
            let mut e = Vec::with_capacity(ns + 2);
            e.push(0.0);
            e.extend(settle.iter().map(|d| -d));
            e.push(0.0);
            (Knots::new(x), e)
        });
        let step = per_support(steps);
        let steps = if step.iter().any(|&s| s != 0.0) {
            step.iter()
                .scan(0.0, |sum, &s| {
                    *sum += s;
                    Some(*sum)
                })
                .collect()
        } else {
            Vec::new()
        };
        Self {
            supports: Knots::new(supports),
            inv_lengths: span_lengths.iter().map(|l| 1.0 / l).collect(),
            camber,
            settlement,
            steps,
            features: features.to_vec(),
        }
    }

    /// No camber, settlement, step or feature.
    pub fn is_empty(&self) -> bool {
        self.camber == 0.0 && self.settlement.is_none() && self.steps.is_empty() && self.features.is_empty()
    }

    /// `(elevation (m), slope (-))` at `x` (m).
    #[inline]
    pub fn elevation(&self, x: f64) -> (f64, f64) {
        // Supports at or before x.
        let p = self.supports.count_at_or_before(x);
        let (mut e, mut s) = (0.0, 0.0);
        if self.camber != 0.0 && p >= 1 && p <= self.inv_lengths.len() {
            let inv_l = self.inv_lengths[p - 1];
            let xi = (x - self.supports.x()[p - 1]) * inv_l;
            e += 4.0 * self.camber * xi * (1.0 - xi);
            s += 4.0 * self.camber * (1.0 - 2.0 * xi) * inv_l;
        }
        if p >= 1 && !self.steps.is_empty() {
            e += self.steps[p - 1];
        }
        if let Some((knots, values)) = &self.settlement {
            let q = knots.count_at_or_before(x);
            if q >= 1 && q < values.len() {
                let xs = knots.x();
                let (x0, e0, e1) = (xs[q - 1], values[q - 1], values[q]);
                let g = (e1 - e0) / (xs[q] - x0);
                e += e0 + g * (x - x0);
                s += g;
            }
        }
        for f in &self.features {
            let (fe, fs) = f.at(x);
            e += fe;
            s += fs;
        }
        (e, s)
    }
}

impl SurfaceProfile for Geometry {
    #[inline]
    fn at(&self, _rail: Rail, x: f64) -> (f64, f64) {
        self.elevation(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPANS: [f64; 3] = [20.0, 30.0, 25.0];

    fn fd(g: &Geometry, x: f64) -> f64 {
        let h = 1e-6;
        (g.elevation(x + h).0 - g.elevation(x - h).0) / (2.0 * h)
    }

    /// Camber: the given value at every mid-span, zero at every support, the parabola between,
    /// slope its derivative, nothing on the approaches.
    #[test]
    fn camber_is_parabolic_per_span() {
        let g = Geometry::new(&SPANS, 0.004, &[], &[], &[]);
        let mut start = 0.0;
        for l in SPANS {
            assert!((g.elevation(start + 0.5 * l).0 - 0.004).abs() < 1e-15);
            assert!(g.elevation(start).0.abs() < 1e-15);
            // A quarter of the span: 4 c (1/4)(3/4) = 0.75 c.
            assert!((g.elevation(start + 0.25 * l).0 - 0.003).abs() < 1e-15);
            let x = start + 0.3 * l;
            assert!((fd(&g, x) - g.elevation(x).1).abs() < 1e-8);
            start += l;
        }
        assert!(g.elevation(75.0).0.abs() < 1e-15);
        assert_eq!(g.elevation(-3.0), (0.0, 0.0));
        assert_eq!(g.elevation(80.0), (0.0, 0.0));
    }

    /// Settlement of support 1 by 5 mm: -5 mm there, linear to 0 at supports 0 and 2; an end
    /// support's drop returns to zero over one span along the approach.
    #[test]
    fn settlement_is_linear_between_supports() {
        let g = Geometry::new(
            &SPANS,
            0.0,
            &[SupportOffset {
                support: 1,
                value: 0.005,
            }],
            &[],
            &[],
        );
        assert!((g.elevation(20.0).0 + 0.005).abs() < 1e-15);
        assert!((g.elevation(10.0).0 + 0.0025).abs() < 1e-15);
        assert!((g.elevation(35.0).0 + 0.0025).abs() < 1e-15);
        assert!(g.elevation(0.0).0.abs() < 1e-15 && g.elevation(50.0).0.abs() < 1e-15);
        assert!((g.elevation(10.0).1 + 0.005 / 20.0).abs() < 1e-15);
        let end = Geometry::new(
            &SPANS,
            0.0,
            &[SupportOffset {
                support: 3,
                value: 0.002,
            }],
            &[],
            &[],
        );
        assert!((end.elevation(75.0).0 + 0.002).abs() < 1e-15);
        assert!((end.elevation(87.5).0 + 0.001).abs() < 1e-15);
        assert_eq!(end.elevation(100.0).0, 0.0);
        assert!((end.elevation(62.5).0 + 0.001).abs() < 1e-15);
    }

    /// Steps: the jump across the support equals the value, the surface after it is higher,
    /// steps add up, the slope is zero.
    #[test]
    fn steps_jump_at_supports() {
        let g = Geometry::new(
            &SPANS,
            0.0,
            &[],
            &[
                SupportOffset {
                    support: 1,
                    value: 0.002,
                },
                SupportOffset {
                    support: 2,
                    value: -0.0005,
                },
            ],
            &[],
        );
        let e = 1e-9;
        assert_eq!(g.elevation(20.0 - e), (0.0, 0.0));
        assert_eq!(g.elevation(20.0), (0.002, 0.0));
        assert_eq!(g.elevation(20.0 + e), (0.002, 0.0));
        assert!((g.elevation(50.0 + e).0 - 0.0015).abs() < 1e-15);
        assert!((g.elevation(200.0).0 - 0.0015).abs() < 1e-15);
    }

    /// Features: a dip's depth at its middle, its length (zero outside, zero slope at the
    /// ends), a bump's height, a ramp's level after it and its mid-value.
    #[test]
    fn features_have_their_depth_and_length() {
        let dip = Feature::Dip {
            position: 30.0,
            length: 4.0,
            depth: 0.003,
        };
        let g = Geometry::new(&SPANS, 0.0, &[], &[], &[dip]);
        assert!((g.elevation(32.0).0 + 0.003).abs() < 1e-15);
        assert!((g.elevation(31.0).0 + 0.0015).abs() < 1e-15);
        assert_eq!(g.elevation(29.999), (0.0, 0.0));
        assert_eq!(g.elevation(34.001), (0.0, 0.0));
        assert!(g.elevation(30.0).1.abs() < 1e-15 && g.elevation(34.0).1.abs() < 1e-15);
        assert!((fd(&g, 31.3) - g.elevation(31.3).1).abs() < 1e-8);
        let bump = Feature::Bump {
            position: -5.0,
            length: 2.0,
            height: 0.001,
        };
        let ramp = Feature::Ramp {
            position: 60.0,
            length: 10.0,
            height: -0.002,
        };
        let g = Geometry::new(&SPANS, 0.0, &[], &[], &[bump, ramp]);
        assert!((g.elevation(-4.0).0 - 0.001).abs() < 1e-15);
        assert!((g.elevation(65.0).0 + 0.001).abs() < 1e-15);
        assert_eq!(g.elevation(70.5), (-0.002, 0.0));
        assert_eq!(g.elevation(1e4), (-0.002, 0.0));
        assert!((fd(&g, 63.0) - g.elevation(63.0).1).abs() < 1e-8);
    }
}
