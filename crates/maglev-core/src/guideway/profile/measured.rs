//! A measured surface profile: elevations at sorted route positions, one column for both rails
//! or one per rail, interpolated by a natural cubic spline.
//!
//! * **Interpolation**: a natural cubic spline through every row (zero curvature at the first
//!   and last rows): elevation, slope and curvature are continuous, so the gap rate `v s'` has
//!   no kinks, and it is exact at the rows. Two rows give the straight line.
//! * **Outside the measured range** the elevation is held at the first or last row's value
//!   with zero slope: no jump where the measurement ends (a constant offset moves nothing).
//! * **Rows** must have finite values and strictly increasing positions. **Too coarse**: two
//!   consecutive positions more than [`MAX_SPACING`] = 1 m apart. A magnet of the usual 0.5 to
//!   3 m length averages wavelengths below its length, and a spline needs some 4 rows per
//!   wavelength to follow it, so rows must be at most 1 m apart to describe what a magnet
//!   senses (track-recording cars sample every 0.25 to 0.5 m).
//! * Row indices in errors are 0-based among the data rows (the caller adds its header lines).

use super::{Knots, TableError};
use crate::interaction::{Rail, SurfaceProfile};

/// Largest spacing of consecutive measured positions (m).
pub const MAX_SPACING: f64 = 1.0;

/// Column names of a measured profile file.
pub const POSITION: &str = "position";
/// Column of a profile that is the same on both rails.
pub const ELEVATION: &str = "elevation";
/// Left-rail column.
pub const LEFT: &str = "left";
/// Right-rail column.
pub const RIGHT: &str = "right";

/// One natural cubic spline: on interval `i`, `e = a0 + a1 t + a2 t^2 + a3 t^3` with
/// `t = x - x_i` (m).
#[derive(Debug, Clone, PartialEq)]
struct Spline {
    coef: Vec<[f64; 4]>,
    /// First and last values (m), held outside the range.
    ends: [f64; 2],
}

impl Spline {
    /// Natural spline through `(x_i, y_i)` (at least 2 rows): the knot curvatures `M_i` from
    /// the tridiagonal (Thomas) solve, then each interval's polynomial.
    fn new(x: &[f64], y: &[f64]) -> Self {
        let n = x.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            // h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (d_i - d_{i-1}).
            let k = n - 2;
            let mut diag = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            let mut upper = vec![0.0; k];
            for j in 0..k {
                let i = j + 1;
                let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
                diag[j] = 2.0 * (h0 + h1);
                upper[j] = h1;
                rhs[j] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
            }
            for j in 1..k {
                let lower = x[j + 1] - x[j];
                let w = lower / diag[j - 1];
                diag[j] -= w * upper[j - 1];
                rhs[j] -= w * rhs[j - 1];
            }
            for j in (0..k).rev() {
                let next = if j + 1 < k { m[j + 2] } else { 0.0 };
                m[j + 1] = (rhs[j] - upper[j] * next) / diag[j];
            }
        }
        let coef = (0..n - 1)
            .map(|i| {
                let h = x[i + 1] - x[i];
                let (m0, m1) = (m[i], m[i + 1]);
                [
                    y[i],
                    (y[i + 1] - y[i]) / h - h * (2.0 * m0 + m1) / 6.0,
                    0.5 * m0,
                    (m1 - m0) / (6.0 * h),
                ]
            })
            .collect();
        Self {
            coef,
            ends: [y[0], y[n - 1]],
        }
    }

    #[inline]
    fn at(&self, i: usize, t: f64) -> (f64, f64) {
        let [a0, a1, a2, a3] = self.coef[i];
        (
            a0 + t * (a1 + t * (a2 + t * a3)),
            a1 + t * (2.0 * a2 + t * (3.0 * a3)),
        )
    }
}

/// A measured profile, validated and splined.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredProfile {
    x: Knots,
    left: Spline,
    /// The right rail when it has its own column.
    right: Option<Spline>,
}

impl MeasuredProfile {
    /// The same profile on both rails: column `elevation` (m) at `position` (m).
    ///
    /// # Errors
    /// A [`TableError`] for a non-finite value, an unsorted, duplicated or too-coarse position,
    /// fewer than 2 rows, or columns of unequal length.
    pub fn single(position: Vec<f64>, elevation: Vec<f64>) -> Result<Self, TableError> {
        check(&position, &[(ELEVATION, &elevation)])?;
        Ok(Self {
            left: Spline::new(&position, &elevation),
            right: None,
            x: Knots::new(position),
        })
    }

    /// A profile per rail: columns `left` and `right` (m) at `position` (m).
    ///
    /// # Errors
    /// As [`MeasuredProfile::single`].
    pub fn left_right(position: Vec<f64>, left: Vec<f64>, right: Vec<f64>) -> Result<Self, TableError> {
        check(&position, &[(LEFT, &left), (RIGHT, &right)])?;
        Ok(Self {
            left: Spline::new(&position, &left),
            right: Some(Spline::new(&position, &right)),
            x: Knots::new(position),
        })
    }

    /// First and last measured positions (m).
    pub fn range(&self) -> (f64, f64) {
        let x = self.x.x();
        (x[0], x[x.len() - 1])
    }

    #[inline]
    fn eval(&self, s: &Spline, u: f64) -> (f64, f64) {
        let x = self.x.x();
        let n = x.len();
        // NaN falls here too.
        if u.is_nan() || u <= x[0] {
            return (s.ends[0], 0.0);
        }
        if u >= x[n - 1] {
            return (s.ends[1], 0.0);
        }
        let i = self.x.count_at_or_before(u) - 1;
        s.at(i, u - x[i])
    }
}

impl SurfaceProfile for MeasuredProfile {
    #[inline]
    fn at(&self, rail: Rail, x: f64) -> (f64, f64) {
        match (rail, &self.right) {
            (Rail::Right, Some(r)) => self.eval(r, x),
            (Rail::Centre, Some(r)) => {
                let (a, b) = (self.eval(&self.left, x), self.eval(r, x));
                (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1))
            }
            _ => self.eval(&self.left, x),
        }
    }
}

fn check(position: &[f64], columns: &[(&'static str, &Vec<f64>)]) -> Result<(), TableError> {
    for (name, c) in columns {
        if c.len() != position.len() {
            return Err(TableError::table(format!(
                "{} positions but {} {name} values",
                position.len(),
                c.len()
            )));
        }
    }
    if position.len() < 2 {
        return Err(TableError::table(format!(
            "needs at least 2 rows (got {})",
            position.len()
        )));
    }
    for (i, &x) in position.iter().enumerate() {
        if !x.is_finite() {
            return Err(TableError::at(
                i,
                POSITION,
                format!("must be a finite number (got {x})"),
            ));
        }
        for (name, c) in columns {
            if !c[i].is_finite() {
                return Err(TableError::at(
                    i,
                    name,
                    format!("must be a finite number in m (got {})", c[i]),
                ));
            }
        }
        if i == 0 {
            continue;
        }
        let prev = position[i - 1];
        if x == prev {
            return Err(TableError::at(
                i,
                POSITION,
                format!("duplicates the row before ({x} m)"),
            ));
        }
        if x < prev {
            return Err(TableError::at(
                i,
                POSITION,
                format!("is not sorted: {x} m comes after {prev} m (positions must increase)"),
            ));
        }
        if x - prev > MAX_SPACING {
            return Err(TableError::at(
                i,
                POSITION,
                format!(
                    "is too coarse: {x} m is {} m after the row before, more than the {MAX_SPACING} m allowed (a magnet senses shorter wavelengths than such a table describes)",
                    x - prev
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> (Vec<f64>, Vec<f64>) {
        let x: Vec<f64> = (0..41)
            .map(|i| -2.0 + 0.25 * i as f64 + 0.01 * (i % 3) as f64)
            .collect();
        let y = x.iter().map(|&x| 1e-3 * (0.7 * x).sin() + 2e-4 * x).collect();
        (x, y)
    }

    /// Exact at the rows; the slope is the derivative of the elevation; elevation and slope
    /// continuous across the rows; zero curvature at the ends (natural spline).
    #[test]
    fn spline_is_exact_at_nodes_and_smooth() {
        let (x, y) = table();
        let p = MeasuredProfile::single(x.clone(), y.clone()).unwrap();
        for (&xi, &yi) in x.iter().zip(&y) {
            assert!((p.at(Rail::Left, xi).0 - yi).abs() < 1e-15, "{xi}");
        }
        let h = 1e-7;
        for &xi in &x[1..x.len() - 1] {
            let (below, above) = (p.at(Rail::Left, xi - 1e-10), p.at(Rail::Left, xi + 1e-10));
            assert!((below.0 - above.0).abs() < 1e-12);
            assert!((below.1 - above.1).abs() < 1e-9, "slope jumps at {xi}");
            let curv = |u: f64| (p.at(Rail::Left, u + h).1 - p.at(Rail::Left, u - h).1) / (2.0 * h);
            assert!(
                (curv(xi - 1e-4) - curv(xi + 1e-4)).abs() < 1e-5,
                "curvature jumps at {xi}"
            );
        }
        for i in 0..100 {
            let u = -1.9 + 0.0997 * i as f64;
            let fd = (p.at(Rail::Left, u + h).0 - p.at(Rail::Left, u - h).0) / (2.0 * h);
            assert!((fd - p.at(Rail::Left, u).1).abs() < 1e-7);
            // Close to the smooth function it samples.
            assert!(
                (p.at(Rail::Left, u).0 - (1e-3 * (0.7 * u).sin() + 2e-4 * u)).abs() < 2e-6,
                "{u}"
            );
        }
        // Held outside.
        assert_eq!(p.at(Rail::Centre, -10.0), (y[0], 0.0));
        assert_eq!(p.at(Rail::Right, 100.0), (y[40], 0.0));
    }

    /// A straight line is reproduced exactly by the natural spline (its curvature is zero).
    #[test]
    fn spline_reproduces_a_line() {
        let x: Vec<f64> = (0..10).map(|i| 0.3 * i as f64).collect();
        let y: Vec<f64> = x.iter().map(|&x| 0.002 - 0.001 * x).collect();
        let p = MeasuredProfile::single(x, y).unwrap();
        let (e, s) = p.at(Rail::Left, 1.234);
        assert!((e - (0.002 - 0.001234)).abs() < 1e-15);
        assert!((s + 0.001).abs() < 1e-14);
    }

    #[test]
    fn left_right_columns_and_centre_mean() {
        let x = vec![0.0, 0.5, 1.0];
        let p = MeasuredProfile::left_right(x, vec![0.0, 1e-3, 0.0], vec![0.0, -1e-3, 2e-3]).unwrap();
        assert!((p.at(Rail::Left, 0.5).0 - 1e-3).abs() < 1e-15);
        assert!((p.at(Rail::Right, 0.5).0 + 1e-3).abs() < 1e-15);
        let c = p.at(Rail::Centre, 0.7);
        let (l, r) = (p.at(Rail::Left, 0.7), p.at(Rail::Right, 0.7));
        assert!((c.0 - 0.5 * (l.0 + r.0)).abs() < 1e-18);
    }

    #[test]
    fn bad_rows_are_named() {
        let e = MeasuredProfile::single(vec![0.0, 0.5, 0.5], vec![0.0; 3]).unwrap_err();
        assert_eq!((e.row, e.column), (Some(2), Some(POSITION)));
        assert!(e.reason.contains("duplicates"));
        let e = MeasuredProfile::single(vec![0.0, 0.5, 0.4], vec![0.0; 3]).unwrap_err();
        assert!(e.reason.contains("not sorted") && e.row == Some(2));
        let e = MeasuredProfile::single(vec![0.0, 0.5, 1.6], vec![0.0; 3]).unwrap_err();
        assert!(e.reason.contains("too coarse") && e.row == Some(2), "{e}");
        let e = MeasuredProfile::single(vec![0.0, f64::NAN], vec![0.0; 2]).unwrap_err();
        assert_eq!((e.row, e.column), (Some(1), Some(POSITION)));
        let e =
            MeasuredProfile::left_right(vec![0.0, 0.5], vec![0.0; 2], vec![0.0, f64::INFINITY]).unwrap_err();
        assert_eq!((e.row, e.column), (Some(1), Some(RIGHT)));
        let e = MeasuredProfile::single(vec![0.0], vec![0.0]).unwrap_err();
        assert_eq!(e.row, None);
        let e = MeasuredProfile::single(vec![0.0, 0.5], vec![0.0]).unwrap_err();
        assert_eq!(e.row, None);
    }
}
