//! Static equilibrium of the active blocks under the external forces and the connectors, and
//! accelerations from the equations of motion.

use super::blocks::Kind;
use super::connectors::{RATE, VALUE};
use super::law::ConnectorLaws;
use super::{CoupledSystem, StepError};
use nalgebra::{DMatrix, DVector};

/// Most Newton iterations of a static solution.
const MAX_STATIC_ITERATIONS: usize = 50;

impl<L: ConnectorLaws> CoupledSystem<L> {
    /// Put the active blocks in static equilibrium under `f_ext` and the connectors (velocities
    /// zero, `r' = r0' + a'(t) . x`), by Newton's method on all active DOFs with every law at its
    /// steady state; then settle the laws' internal state there and set the accelerations from
    /// the equations of motion (zero to round-off).
    pub fn solve_static(&mut self) -> Result<(), StepError> {
        let blocks = &self.blocks;
        let act: Vec<usize> = (0..self.n_dofs())
            .filter(|&i| blocks.list[blocks.block_of[i]].active)
            .collect();
        let na = act.len();
        let mut pos = vec![usize::MAX; self.n_dofs()];
        for (p, &i) in act.iter().enumerate() {
            pos[i] = p;
        }
        let mut kmat = DMatrix::zeros(na, na);
        for blk in blocks.list.iter().filter(|b| b.active) {
            match &blk.kind {
                Kind::Modal { k, .. } => {
                    for j in 0..blk.len {
                        let p = pos[blk.offset + j];
                        kmat[(p, p)] = k[j];
                    }
                }
                Kind::Dense { k, .. } => {
                    for r in 0..blk.len {
                        for c in 0..blk.len {
                            kmat[(pos[blk.offset + r], pos[blk.offset + c])] = k[r * blk.len + c];
                        }
                    }
                }
            }
        }
        let time = self.time();
        let conn = &self.connectors;
        let nc = conn.len();
        let acc = &mut self.accepted;
        acc.lambda = vec![0.0; nc];
        acc.r = vec![0.0; nc];
        acc.rdot = vec![0.0; nc];
        for v in &mut self.state.v {
            *v = 0.0;
        }
        if na == 0 {
            // Nothing to balance (e.g. moving forces all off the guideway).
            self.set_accelerations_from_equilibrium();
            return Ok(());
        }
        for it in 0..MAX_STATIC_ITERATIONS {
            // Residual f - K x - A lambda(x).
            let xa = DVector::from_iterator(na, act.iter().map(|&i| self.state.x[i]));
            let fa = DVector::from_iterator(na, act.iter().map(|&i| self.f_ext[i]));
            let mut res = fa - &kmat * xa;
            let mut jac = kmat.clone();
            for j in 0..nc {
                // Velocities are zero: r' = r0' + a'(t) . x.
                let (r, rd) = conn.evaluate(j, &self.state.x, &self.state.v);
                let (f, kr, kv) = self.laws.steady(conn.law(j), r, rd);
                acc.lambda[j] = f;
                acc.r[j] = r;
                acc.rdot[j] = rd;
                for (da, ca) in conn.terms_of(VALUE, j) {
                    let pa = pos[da];
                    if pa == usize::MAX {
                        continue;
                    }
                    res[pa] -= ca * f;
                    for (db, cb) in conn.terms_of(VALUE, j) {
                        let pb = pos[db];
                        if pb != usize::MAX {
                            jac[(pa, pb)] += ca * kr * cb;
                        }
                    }
                    for (db, cb) in conn.terms_of(RATE, j) {
                        let pb = pos[db];
                        if pb != usize::MAX {
                            jac[(pa, pb)] += ca * kv * cb;
                        }
                    }
                }
            }
            let scale = res.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let fscale = self
                .f_ext
                .iter()
                .chain(acc.lambda.iter())
                .fold(1e-12f64, |m, v| m.max(v.abs()));
            if scale <= 1e-12 * fscale && it > 0 {
                break;
            }
            let Some(dx) = jac.lu().solve(&res) else {
                return Err(StepError::Singular { time });
            };
            for (p, &i) in act.iter().enumerate() {
                self.state.x[i] += dx[p];
            }
            if !dx.iter().all(|v| v.is_finite()) {
                return Err(StepError::NonFinite { time });
            }
            if it == MAX_STATIC_ITERATIONS - 1 {
                return Err(StepError::NotConverged {
                    time,
                    iterations: it,
                    residual: scale,
                    connector: 0,
                });
            }
        }
        if self.laws.has_state() {
            let law_of: Vec<usize> = (0..nc).map(|j| conn.law(j)).collect();
            self.laws.settle(&law_of, &acc.r, &acc.rdot);
        }
        self.set_accelerations_from_equilibrium();
        Ok(())
    }

    /// Set accelerations of active blocks from `M a = f - C v - K x - A lambda` at the current
    /// state, with `lambda` from the connector laws in their committed state.
    pub fn set_accelerations_from_equilibrium(&mut self) {
        let mut rhs = self.f_ext.clone();
        let conn = &self.connectors;
        let nc = conn.len();
        let acc = &mut self.accepted;
        acc.lambda.resize(nc, 0.0);
        acc.r.resize(nc, 0.0);
        acc.rdot.resize(nc, 0.0);
        for j in 0..nc {
            let (r, rd) = conn.evaluate(j, &self.state.x, &self.state.v);
            let (f, _, _) = self.laws.force(conn.law(j), r, rd);
            acc.lambda[j] = f;
            acc.r[j] = r;
            acc.rdot[j] = rd;
            for (d, c) in conn.terms_of(VALUE, j) {
                rhs[d] -= c * f;
            }
        }
        for blk in self.blocks.list.iter().filter(|b| b.active) {
            let o = blk.offset;
            match &blk.kind {
                Kind::Modal { c, k, .. } => {
                    for j in 0..blk.len {
                        self.state.a[o + j] =
                            rhs[o + j] - c[j] * self.state.v[o + j] - k[j] * self.state.x[o + j];
                    }
                }
                Kind::Dense { m, c, k, .. } => {
                    let len = blk.len;
                    let mut b = DVector::zeros(len);
                    for r in 0..len {
                        let mut s = rhs[o + r];
                        for col in 0..len {
                            s -= c[r * len + col] * self.state.v[o + col]
                                + k[r * len + col] * self.state.x[o + col];
                        }
                        b[r] = s;
                    }
                    if let Some(sol) = m.clone().cholesky().map(|ch| ch.solve(&b)) {
                        for r in 0..len {
                            self.state.a[o + r] = sol[r];
                        }
                    }
                }
            }
        }
    }
}
