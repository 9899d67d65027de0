//! Newmark's method, with its coefficients as data.
//!
//! For `M a + C v + K x = f` over a step `dt`:
//!
//! ```text
//! predictors  x~ = x + dt v + (1/2 - beta) dt^2 a,   v~ = v + (1 - gamma) dt a
//! new state   x1 = x~ + beta dt^2 a1,                v1 = v~ + gamma dt a1
//! with a1 from  (M + gamma dt C + beta dt^2 K) a1 = f1 - C v~ - K x~
//! ```
//!
//! The average-acceleration rule (trapezoidal rule, `beta = 1/4`, `gamma = 1/2`) is
//! second-order accurate and unconditionally stable for linear systems, without numerical
//! damping; its relative period error is about `(omega dt)^2 / 12`.

/// Newmark's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Newmark {
    /// `beta` (-).
    pub beta: f64,
    /// `gamma` (-).
    pub gamma: f64,
}

impl Newmark {
    /// The average-acceleration (trapezoidal) rule: `beta = 1/4`, `gamma = 1/2`.
    pub const AVERAGE_ACCELERATION: Newmark = Newmark {
        beta: 0.25,
        gamma: 0.5,
    };

    /// The coefficients of a step of `dt` (s).
    pub fn coefficients(self, dt: f64) -> Coefficients {
        Coefficients {
            dt,
            xa: (0.5 - self.beta) * dt * dt,
            va: (1.0 - self.gamma) * dt,
            bdt2: self.beta * dt * dt,
            gdt: self.gamma * dt,
        }
    }
}

/// Newmark's coefficients for one step size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// Step (s).
    pub dt: f64,
    /// `(1/2 - beta) dt^2`: the old acceleration's share of the predicted displacement.
    pub xa: f64,
    /// `(1 - gamma) dt`: the old acceleration's share of the predicted velocity.
    pub va: f64,
    /// `beta dt^2`: the new acceleration's share of the displacement.
    pub bdt2: f64,
    /// `gamma dt`: the new acceleration's share of the velocity.
    pub gdt: f64,
}

impl Coefficients {
    /// Predictors `x~`, `v~` of one block from its state.
    #[inline(always)]
    pub fn predict(&self, x: &[f64], v: &[f64], a: &[f64], xt: &mut [f64], vt: &mut [f64]) {
        let (dt, xa, va) = (self.dt, self.xa, self.va);
        let n = xt.len();
        let (x, v, a, vt) = (&x[..n], &v[..n], &a[..n], &mut vt[..n]);
        for i in 0..n {
            xt[i] = x[i] + dt * v[i] + xa * a[i];
            vt[i] = v[i] + va * a[i];
        }
    }

    /// `x = x~ + beta dt^2 a`, `v = v~ + gamma dt a` from predictors and an acceleration.
    #[inline(always)]
    pub fn advance(&self, xt: &[f64], vt: &[f64], a: &[f64], x: &mut [f64], v: &mut [f64]) {
        let (bdt2, gdt) = (self.bdt2, self.gdt);
        let n = x.len();
        let (xt, vt, a, v) = (&xt[..n], &vt[..n], &a[..n], &mut v[..n]);
        for i in 0..n {
            x[i] = xt[i] + bdt2 * a[i];
            v[i] = vt[i] + gdt * a[i];
        }
    }

    /// The corrector of one block: state `(x, v, a)` from the predictors and the new
    /// acceleration `a1`; false if any new value is not finite.
    #[inline(always)]
    pub fn correct(
        &self,
        xt: &[f64],
        vt: &[f64],
        a1: &[f64],
        x: &mut [f64],
        v: &mut [f64],
        a: &mut [f64],
    ) -> bool {
        let (bdt2, gdt) = (self.bdt2, self.gdt);
        let n = a1.len();
        let (xt, vt, x, v, a) = (&xt[..n], &vt[..n], &mut x[..n], &mut v[..n], &mut a[..n]);
        // NaN or infinity anywhere makes some `x + v` non-finite; the flags are combined
        // without a running sum, so the loop vectorises.
        let mut ok = true;
        for i in 0..n {
            a[i] = a1[i];
            x[i] = xt[i] + bdt2 * a1[i];
            v[i] = vt[i] + gdt * a1[i];
            ok &= (x[i] + v[i]).is_finite();
        }
        ok
    }

    /// `1 + gamma dt c + beta dt^2 k`: the effective mass of a unit-mass mode.
    pub fn effective_mass(&self, c: f64, k: f64) -> f64 {
        1.0 + self.gdt * c + self.bdt2 * k
    }

    /// One step's map of `(x, v, a)` for a unit-mass oscillator with damping `c` and stiffness
    /// `k` under zero force.
    pub fn free_transition(&self, c: f64, k: f64) -> [[f64; 3]; 3] {
        let s = self.effective_mass(c, k);
        // a1 = -(c vt + k xt) / s with xt = x + dt v + xa a, vt = v + va a
        let xt = [1.0, self.dt, self.xa];
        let vt = [0.0, 1.0, self.va];
        let mut a1 = [0.0; 3];
        for i in 0..3 {
            a1[i] = -(c * vt[i] + k * xt[i]) / s;
        }
        let mut t = [[0.0; 3]; 3];
        for i in 0..3 {
            t[0][i] = xt[i] + self.bdt2 * a1[i];
            t[1][i] = vt[i] + self.gdt * a1[i];
            t[2][i] = a1[i];
        }
        t
    }
}
