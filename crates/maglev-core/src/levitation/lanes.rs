//! Arithmetic on one value or on four values at once, so that a formula written once runs as
//! scalar code and as four-wide vector code (each operation applied lane by lane, statement by
//! statement, which the compiler turns into one vector instruction).

use std::ops::{Add, Div, Mul, Sub};

/// A number or four numbers: the operations a force law needs.
pub trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// Every lane equal to `v`.
    fn splat(v: f64) -> Self;
    /// `if a > b { a } else { b }`, lane by lane (so `b` for a NaN `a`).
    fn max_or(a: Self, b: Self) -> Self;
    /// `if c <= 0 { 0 } else { x }`, lane by lane (`x` for a NaN `c`).
    fn zero_where_not_positive(c: Self, x: Self) -> Self;
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn max_or(a: Self, b: Self) -> Self {
        if a > b {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn zero_where_not_positive(c: Self, x: Self) -> Self {
        if c <= 0.0 {
            0.0
        } else {
            x
        }
    }
}

/// Four lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F4(pub [f64; 4]);

#[inline(always)]
fn lanes(f: impl Fn(usize) -> f64) -> F4 {
    F4([f(0), f(1), f(2), f(3)])
}

macro_rules! lane_op {
    ($tr:ident, $m:ident, $op:tt) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $m(self, o: F4) -> F4 {
                lanes(|k| self.0[k] $op o.0[k])
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Lanes for F4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F4([v; 4])
    }
    #[inline(always)]
    fn max_or(a: Self, b: Self) -> Self {
        lanes(|k| f64::max_or(a.0[k], b.0[k]))
    }
    #[inline(always)]
    fn zero_where_not_positive(c: Self, x: Self) -> Self {
        lanes(|k| f64::zero_where_not_positive(c.0[k], x.0[k]))
    }
}
