//! The magnets of a vehicle as one set of connector laws, evaluated four at a time.

use super::lanes::F4;
use super::law::{cut, MagnetLaw, Pd};
use super::ForceLaw;
use crate::solver::{ConnectorLaw, ConnectorLaws, Force};

/// The laws of a vehicle's magnets: when all follow the nonlinear law (the default) and
/// connector `j` uses law `j`, the solver's per-iteration evaluation of all magnets is one
/// branch-free pass of the one law (`Pd::force`) over four magnets at a time, which vectorises. The results
/// are those of [`MagnetLaw`] magnet by magnet, bit for bit (the same formula).
#[derive(Debug, Clone)]
pub struct MagnetBank {
    laws: Vec<MagnetLaw>,
    /// Whether every law is the nonlinear one.
    nonlinear: bool,
    /// The parameters four magnets at a time (the last quad padded with the last law).
    quads: Vec<Pd<F4>>,
}

impl MagnetBank {
    /// The bank of `laws`, law `k` at index `k`.
    pub fn new(laws: Vec<MagnetLaw>) -> Self {
        let quads = (0..laws.len().div_ceil(4))
            .map(|q| {
                let law = |k: usize| laws[(4 * q + k).min(laws.len() - 1)].pd;
                let lanes = |f: fn(&Pd<f64>) -> f64| F4([0, 1, 2, 3].map(|k| f(&law(k))));
                Pd {
                    c: lanes(|p| p.c),
                    g0: lanes(|p| p.g0),
                    g_min: lanes(|p| p.g_min),
                    i0: lanes(|p| p.i0),
                    kp: lanes(|p| p.kp),
                    kd: lanes(|p| p.kd),
                }
            })
            .collect();
        Self {
            nonlinear: laws.iter().all(|l| l.law == ForceLaw::Nonlinear),
            quads,
            laws,
        }
    }

    /// The laws, magnet by magnet.
    pub fn laws(&self) -> &[MagnetLaw] {
        &self.laws
    }

    /// Number of magnets.
    pub fn len(&self) -> usize {
        self.laws.len()
    }

    /// Whether the bank has no magnet.
    pub fn is_empty(&self) -> bool {
        self.laws.is_empty()
    }

    /// Nominal gap g0 (m), the same for every magnet (0 for an empty bank).
    pub fn nominal_gap(&self) -> f64 {
        self.laws.first().map_or(0.0, |l| l.nominal_gap())
    }

    /// Coil currents (A) of magnets `first..first + out.len()` at gaps `gap` (m) and gap rates
    /// `rate` (m/s) of every magnet: [`MagnetLaw::current`] of each, in one pass for the
    /// nonlinear law.
    pub fn currents(&self, first: usize, gap: &[f64], rate: &[f64], out: &mut [f64]) {
        let range = first..first + out.len();
        let (laws, gap, rate) = (&self.laws[range.clone()], &gap[range.clone()], &rate[range]);
        if !self.nonlinear {
            for (o, (l, (&g, &r))) in out.iter_mut().zip(laws.iter().zip(gap.iter().zip(rate))) {
                *o = l.current(g, r);
            }
            return;
        }
        for ((o, l), (&g, &r)) in out.iter_mut().zip(laws).zip(gap.iter().zip(rate)) {
            *o = cut(l.pd.command(g, r));
        }
    }

    /// Whether every magnet `0..gap.len()` of a bank of nonlinear laws is plainly within the
    /// limits: finite gap rate, gap in `(0, max_gap]` (m), current at most `max_current` (A).
    /// `false` says only "look closer" (and is the answer for the other laws).
    pub fn all_within_limits(&self, gap: &[f64], rate: &[f64], max_gap: f64, max_current: f64) -> bool {
        let n = gap.len();
        if !self.nonlinear || n > self.laws.len() || rate.len() < n {
            return false;
        }
        let mut ok = true;
        for (l, (&g, &r)) in self.laws.iter().zip(gap.iter().zip(rate)) {
            let i = l.pd.command(g, r);
            // Each comparison is false for a NaN; a current <= max_current (> 0) stays so
            // when cut at zero.
            ok &= (g > 0.0) & (g <= max_gap) & (r.abs() < f64::INFINITY) & (i <= max_current);
        }
        ok
    }

    /// The nonlinear law of magnets `0..r.len()`, in one pass.
    #[inline(always)]
    fn nonlinear(&self, r: &[f64], rdot: &[f64], out: (&mut [f64], &mut [f64], &mut [f64])) {
        let n = r.len();
        let (f, kr, kv) = out;
        for (q, p) in self.quads.iter().enumerate() {
            let b = 4 * q;
            if b >= n {
                break;
            }
            let m = (n - b).min(4);
            // Lanes past the last magnet repeat its law at the nominal gap (discarded); the
            // copies are lane by lane, so that whole quads need no call to memcpy.
            let (mut rq, mut vq) = (p.g0, F4([0.0; 4]));
            for k in 0..m {
                (rq.0[k], vq.0[k]) = (r[b + k], rdot[b + k]);
            }
            let (fq, krq, kvq) = p.force(rq, vq);
            for k in 0..m {
                (f[b + k], kr[b + k], kv[b + k]) = (fq.0[k], krq.0[k], kvq.0[k]);
            }
        }
    }
}

impl ConnectorLaws for MagnetBank {
    fn force(&self, k: usize, r: f64, rdot: f64) -> Force {
        self.laws[k].force(r, rdot)
    }

    #[inline(always)]
    fn trials(
        &self,
        law: &[usize],
        r: &[f64],
        rdot: &[f64],
        _dt: f64,
        out: (&mut [f64], &mut [f64], &mut [f64]),
    ) {
        let n = law.len();
        let in_order = n <= self.laws.len() && law.iter().enumerate().all(|(j, &k)| j == k);
        if self.nonlinear && in_order {
            return self.nonlinear(&r[..n], rdot, out);
        }
        let (f, kr, kv) = out;
        for (j, &k) in law.iter().enumerate() {
            (f[j], kr[j], kv[j]) = self.laws[k].force(r[j], rdot[j]);
        }
    }
}

#[cfg(test)]
impl MagnetBank {
    /// The vectorised pass, for the tests (the solver reaches it through `trials`).
    #[inline(always)]
    pub(crate) fn nonlinear_pass(&self, r: &[f64], rdot: &[f64], out: (&mut [f64], &mut [f64], &mut [f64])) {
        self.nonlinear(r, rdot, out)
    }
}
