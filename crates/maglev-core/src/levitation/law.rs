//! The force law of one magnet, written once: [`Pd::force`] is the PD current-controlled law
//! `F = C (I / gap)^2`, generic over [`Lanes`] so that the same formula runs for one magnet
//! ([`MagnetLaw`]) and for four at a time (the vectorised [`super::MagnetBank`]).

use super::lanes::Lanes;
use super::{ForceLaw, Levitation, OperatingPoint};
use crate::solver::{ConnectorLaw, Force};

/// Parameters of the PD current-controlled law of one magnet (or of four, lane by lane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pd<T> {
    /// Magnet constant C (N m^2 / A^2).
    pub c: T,
    /// Nominal gap g0 (m).
    pub g0: T,
    /// `1e-6 g0` (m): the smallest gap the law is evaluated at (the model reports a closed
    /// gap as a failure; the law stays finite).
    pub g_min: T,
    /// Bias current I0 (A).
    pub i0: T,
    /// Proportional gain kp (A/m).
    pub kp: T,
    /// Derivative gain kd (A s/m).
    pub kd: T,
}

impl Pd<f64> {
    /// The PD law of a magnet of `lev` at operating point `op`.
    pub fn of(lev: &Levitation, op: &OperatingPoint) -> Self {
        let g0 = lev.nominal_gap;
        Pd {
            c: lev.magnet_constant,
            g0,
            g_min: 1e-6 * g0,
            i0: op.bias_current,
            kp: lev.proportional_gain,
            kd: lev.derivative_gain,
        }
    }
}

impl<T: Lanes> Pd<T> {
    /// The current the controller commands at gap `g` (m) and gap rate `rate` (m/s), before the
    /// cut at zero: `I0 + kp (g - g0) + kd g'` (A).
    #[inline(always)]
    pub fn command(&self, g: T, rate: T) -> T {
        self.i0 + self.kp * (g - self.g0) + self.kd * rate
    }

    /// `(F, dF/d gap, dF/d gap')` of `F = C (I / g)^2` with `I` the command at the gap `g` held
    /// at or above `g_min`; zero where the command is not positive (the coil cannot push).
    #[inline(always)]
    pub fn force(&self, r: T, rdot: T) -> (T, T, T) {
        let g = T::max_or(r, self.g_min);
        let i = self.command(g, rdot);
        let two = T::splat(2.0);
        let f = self.c * i * i / (g * g);
        let df_di = two * self.c * i / (g * g);
        let kr = df_di * self.kp - two * f / g;
        let kv = df_di * self.kd;
        let on = |x| T::zero_where_not_positive(i, x);
        (on(f), on(kr), on(kv))
    }
}

/// The coil current of a command: cut at zero (the supply cannot reverse it), `0` for a NaN.
#[inline(always)]
pub(crate) fn cut(i: f64) -> f64 {
    if i > 0.0 {
        i
    } else {
        0.0
    }
}

/// Force law of one magnet as a connector: `lambda` = attractive force (N), `r` = gap (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagnetLaw {
    pub(crate) law: ForceLaw,
    pub(crate) pd: Pd<f64>,
    f0: f64,
    k_lin: f64,
    c_lin: f64,
}

impl MagnetLaw {
    /// The law of a magnet of `lev` at operating point `op`.
    pub fn new(lev: &Levitation, op: &OperatingPoint) -> Self {
        Self {
            law: lev.force_law,
            pd: Pd::of(lev, op),
            f0: op.static_force,
            k_lin: op.stiffness,
            c_lin: op.damping,
        }
    }
    /// Nominal gap g0 (m).
    pub fn nominal_gap(&self) -> f64 {
        self.pd.g0
    }
    /// Coil current (A) at gap `gap` (m) and gap rate `rate` (m/s); for the linearized and
    /// paper laws, the current of the nonlinear law that gives the same force.
    pub fn current(&self, gap: f64, rate: f64) -> f64 {
        match self.law {
            ForceLaw::Nonlinear => cut(self.pd.command(gap, rate)),
            _ => {
                let (f, _, _) = self.force(gap, rate);
                gap.max(0.0) * (f.max(0.0) / self.pd.c).sqrt()
            }
        }
    }
}

impl ConnectorLaw for MagnetLaw {
    fn force(&self, r: f64, rdot: f64) -> Force {
        let p = &self.pd;
        match self.law {
            ForceLaw::Nonlinear => p.force(r, rdot),
            ForceLaw::Linearized => (
                self.f0 + self.k_lin * (r - p.g0) + self.c_lin * rdot,
                self.k_lin,
                self.c_lin,
            ),
            ForceLaw::Paper => {
                // Keep the law finite for a closed gap; the model reports the failure.
                let g = r.max(p.g_min);
                let e = g - p.g0;
                let a = p.c * p.kp * p.kp;
                let b = p.c * p.kd * p.kd;
                let g2 = g * g;
                let fs = a * e * e.abs() / g2;
                let fd = b * rdot * rdot.abs() / g2;
                let f = self.f0 + fs + fd;
                (
                    f,
                    2.0 * a * e.abs() / g2 - 2.0 * (fs + fd) / g,
                    2.0 * b * rdot.abs() / g2,
                )
            }
        }
    }
}
