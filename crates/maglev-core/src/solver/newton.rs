//! Newton's method on the connector forces of one step.
//!
//! The unknowns are the forces `lambda`; the equations `lambda_j = law_j(r_j, r_j')` with `r`
//! and `r'` linear in `lambda` ([`super::condense`]). The residual is always exact; the Newton
//! matrix only steers the iteration, so its inverse is kept from step to step while the
//! connectors keep their layout, and formed afresh at the current iterate whenever a step needs
//! more than two updates. Iterations start from the forces extrapolated quadratically from the
//! last three steps. Where the connectors' offsets move fast (an irregular surface:
//! [`super::CoupledSystem::expect_fast_offsets`]) they start from a cubic extrapolation, and
//! each update with a kept matrix is corrected for the laws' change since it was formed.

use super::blocks::{Blocks, Predictor};
use super::condense::{newton_matrix_of, DenseSchur, Layout, ModalSchur, RowValues};
use super::connectors::{Connectors, SeenLayout};
use super::kernels::{row_major, ColumnQuads, Quad};
use super::law::ConnectorLaws;
use super::newmark::Coefficients;
use super::StepError;

/// Relative tolerance on each connector's force residual `|lambda - law(r, r')|` (plus 1e-12 N).
/// Time-step convergence studies see the integrator's own error only (observed orders 1.998 and
/// 2.003 in `tests/convergence.rs`). On the ODU run, outputs differ from those at 1e-9 by
/// 2.5e-9 m/s2 in body acceleration and 3e-12 m in the gaps, while 1e-9 costs 2.5 instead of 2.1
/// law evaluations per step.
pub const NEWTON_TOL: f64 = 1e-8;

/// Most Newton updates in one step.
pub const MAX_ITERATIONS: usize = 30;

/// The connector forces, coordinates and rates at the end of the last accepted step.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Accepted {
    /// Connector forces (N), in connector order.
    pub lambda: Vec<f64>,
    /// Connector coordinates `r`.
    pub r: Vec<f64>,
    /// Connector rates `r'`.
    pub rdot: Vec<f64>,
}

/// Newton's work: the analysed layout, the condensed matrices and the iterates.
#[derive(Debug, Default, Clone)]
pub(crate) struct Newton {
    seen: SeenLayout,
    pub layout: Layout,
    rv: RowValues,
    ms: ModalSchur,
    ds: DenseSchur,
    /// The inverse of the Newton matrix for the current layout, by column quads, if formed;
    /// and `jinv res` of the current update.
    jinv: Option<ColumnQuads>,
    /// Connectors of the formed inverse.
    jinv_n: usize,
    /// Keep the inverse when the layout changes (re-formed when convergence slows): see
    /// [`super::CoupledSystem::keep_newton_matrix_across_layouts`].
    pub keep_across_layouts: bool,
    /// Updates with a kept inverse beyond the usual two after which it is formed anew (0
    /// unless kept across layouts).
    pub extra_updates: usize,
    /// Correct every update of a kept inverse to first order for the change of the laws'
    /// stiffness since it was formed (see [`LawCorrection`]).
    pub correct_laws: bool,
    /// Start from the forces extrapolated cubically from the last four steps instead of
    /// quadratically from three.
    pub cubic_predictor: bool,
    /// The compliances and law coefficients the kept inverse was formed with.
    kept: LawCorrection,
    step_l: Vec<Quad>,
    /// Connector forces of the step before the last, and of the two before that.
    lambda_prev: Vec<f64>,
    lambda_prev2: Vec<f64>,
    lambda_prev3: Vec<f64>,
    /// Newton's iterates of `lambda`, `r`, `rdot` (swapped in when a step converges).
    trial: Accepted,
    /// Residuals, and the laws' forces, stiffnesses and dampings at the current iterate.
    res: Vec<f64>,
    f: Vec<f64>,
    kr: Vec<f64>,
    kv: Vec<f64>,
    /// Predicted coordinates and rates with the connector forces zero.
    rhat: Vec<f64>,
    rdhat: Vec<f64>,
    /// Predicted displacements and velocities with the connector forces zero.
    xp: Vec<f64>,
    vp: Vec<f64>,
}

/// What a kept Newton matrix `J0 = I + diag(a0) G + diag(b0) H` was formed with: the product
/// `K = G J0^-1` by column quads and `a0 = kr bdt2 + kv gdt` of the laws then. At a later
/// iterate with coefficients `a`, the matrix is about `J = J0 + diag(a - a0) G` (the change of
/// the damping term `diag(b - b0) H` is left out: it moves no update count measurably), and
/// the update
///
/// ```text
/// J^-1 res ~ (I - J0^-1 diag(a - a0) G) J0^-1 res = J0^-1 (res - (a - a0) .* (K res))
/// ```
///
/// is exact to first order in `a - a0`, for one more product of `nc x nc`. The laws'
/// coefficients move with the gaps from step to step (over an irregular surface, about 1 % in
/// a few steps), the compliances only with the magnets' positions along the modes, so the kept
/// matrix converges about as fast as a fresh one would.
#[derive(Debug, Default, Clone)]
struct LawCorrection {
    k: Option<ColumnQuads>,
    a0: Vec<f64>,
    /// Scratch: `K res`, and `res - (a - a0) .* (K res)`.
    t: Vec<Quad>,
    w: Vec<f64>,
}

impl LawCorrection {
    /// Keep `K = G J0^-1` and the coefficients of the laws at the iterate `kr`, `kv`.
    fn keep(
        &mut self,
        g: &nalgebra::DMatrix<f64>,
        jinv: &nalgebra::DMatrix<f64>,
        kr: &[f64],
        kv: &[f64],
        bdt2: f64,
        gdt: f64,
    ) {
        let nc = kr.len();
        self.k = Some(ColumnQuads::from_row_major(nc, nc, &row_major(&(g * jinv))));
        self.a0.clear();
        self.a0
            .extend(kr.iter().zip(kv).map(|(&r, &v)| r * bdt2 + v * gdt));
        self.t.resize(nc.div_ceil(4), [0.0; 4]);
        self.w.resize(nc, 0.0);
    }

    /// The corrected update `step = J0^-1 (res - (a - a0) .* (K res))`, with `a` from the
    /// laws' coefficients `kr`, `kv` now.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn update(
        &mut self,
        jinv: &ColumnQuads,
        res: &[f64],
        kr: &[f64],
        kv: &[f64],
        bdt2: f64,
        gdt: f64,
        step: &mut [Quad],
    ) {
        let Some(k) = &self.k else {
            return jinv.mul_into(res, step);
        };
        k.mul_into(res, &mut self.t);
        let y = self.t.as_flattened();
        for (((((w, &r), &v), &a0), &y), &e) in
            self.w.iter_mut().zip(kr).zip(kv).zip(&self.a0).zip(y).zip(res)
        {
            *w = e - (r * bdt2 + v * gdt - a0) * y;
        }
        jinv.mul_into(&self.w, step);
    }
}

impl Newton {
    /// Connector forces of the step by Newton's method, and `pred.a0` corrected by them;
    /// returns the iterations made. On failure `acc` keeps the last accepted values: Newton
    /// iterates in buffers that replace them (by swapping) only on success.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn solve<L: ConnectorLaws>(
        &mut self,
        blocks: &Blocks,
        conn: &mut Connectors,
        laws: &L,
        nm: &Coefficients,
        pred: &mut Predictor,
        acc: &mut Accepted,
        t_new: f64,
    ) -> Result<usize, StepError> {
        let mut trial = std::mem::take(&mut self.trial);
        let res = self.iterate(blocks, conn, laws, nm, pred, acc, &mut trial, t_new);
        if res.is_ok() {
            // History of the forces: (prev2, prev, lambda) <- (prev, lambda, new), by swaps.
            std::mem::swap(&mut self.lambda_prev3, &mut self.lambda_prev2);
            std::mem::swap(&mut self.lambda_prev2, &mut self.lambda_prev);
            std::mem::swap(&mut self.lambda_prev, &mut acc.lambda);
            // The iterates become the accepted values; the old ones are the next step's
            // buffers (rewritten before they are read).
            std::mem::swap(acc, &mut trial);
        }
        self.trial = trial;
        res
    }

    /// The layout's law of each connector.
    pub fn law_of(&self) -> &[usize] {
        &self.layout.law_of
    }

    /// Bring the layout analysis and the dense Schur part up to date with `conn`.
    fn refresh(&mut self, blocks: &Blocks, conn: &mut Connectors) {
        let same_layout = !conn.layout_changed || conn.same_layout_as(&self.seen);
        conn.layout_changed = false;
        if !same_layout {
            self.seen.copy_from(conn);
            if !self.keep_across_layouts || self.jinv_n != conn.len() {
                self.jinv = None;
            }
            self.layout.analyse(blocks, conn, &mut self.rv);
        }
        self.ds.refresh(&self.layout, blocks, conn);
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn iterate<L: ConnectorLaws>(
        &mut self,
        blocks: &Blocks,
        conn: &mut Connectors,
        laws: &L,
        nm: &Coefficients,
        pred: &mut Predictor,
        acc: &mut Accepted,
        trial: &mut Accepted,
        t_new: f64,
    ) -> Result<usize, StepError> {
        let n = pred.a0.len();
        let nc = conn.len();
        let (bdt2, gdt) = (nm.bdt2, nm.gdt);
        self.refresh(blocks, conn);
        let conn = &*conn;
        // Predicted r and r' with connector forces zero.
        self.xp.resize(n, 0.0);
        self.vp.resize(n, 0.0);
        for blk in blocks.active.iter().map(|&b| &blocks.list[b]) {
            let r = blk.range();
            let (xp, vp) = (&mut self.xp[r.clone()], &mut self.vp[r.clone()]);
            nm.advance(&pred.xt[r.clone()], &pred.vt[r.clone()], &pred.a0[r], xp, vp);
        }
        let layout = &self.layout;
        layout.predicted(
            conn,
            &self.xp,
            &self.vp,
            &mut self.rv,
            &mut self.rhat,
            &mut self.rdhat,
        );
        // Newton on lambda, from the forces extrapolated quadratically from the last three
        // steps, or cubically from four (the last step's forces until there are enough).
        if acc.lambda.len() != nc {
            acc.lambda = vec![0.0; nc];
        }
        if self.lambda_prev.len() != nc {
            self.lambda_prev.clone_from(&acc.lambda);
        }
        if self.lambda_prev2.len() != nc {
            self.lambda_prev2.clone_from(&self.lambda_prev);
        }
        if self.lambda_prev3.len() != nc {
            self.lambda_prev3.clone_from(&self.lambda_prev2);
        }
        let Accepted { lambda, r, rdot } = trial;
        lambda.resize(nc, 0.0);
        let history = acc.lambda.iter().zip(&self.lambda_prev).zip(&self.lambda_prev2);
        if self.cubic_predictor {
            for ((l, ((&now, &p), &q)), &w) in lambda.iter_mut().zip(history).zip(&self.lambda_prev3) {
                *l = 4.0 * now - 6.0 * p + 4.0 * q - w;
            }
        } else {
            for (l, ((&now, &p), &q)) in lambda.iter_mut().zip(history) {
                *l = 3.0 * now - 3.0 * p + q;
            }
        }
        r.resize(nc, 0.0);
        rdot.resize(nc, 0.0);
        for v in [&mut self.res, &mut self.kr, &mut self.kv, &mut self.f] {
            v.resize(nc, 0.0);
        }
        self.rv.resize(n);
        let mut it = 0;
        let mut fresh = false;
        loop {
            let mut formed_now = false;
            // z = S^{-1} A^T lambda: the accelerations the connector forces take away.
            layout.compliance(blocks, conn, lambda, &mut self.rv, &mut self.ds);
            // Three passes (coordinates, laws, residuals), so the first and last vectorise.
            for j in 0..nc {
                let (g, h) = layout.linear_response(j, &self.rv, &self.ds);
                r[j] = self.rhat[j] - bdt2 * g;
                rdot[j] = self.rdhat[j] - gdt * g - bdt2 * h;
            }
            let out = (&mut self.f[..], &mut self.kr[..], &mut self.kv[..]);
            laws.trials(&layout.law_of, r, rdot, nm.dt, out);
            let mut worst = (0.0, 0);
            for j in 0..nc {
                let (f, l) = (self.f[j], lambda[j]);
                self.res[j] = l - f;
                let tol = NEWTON_TOL * f.abs().max(l.abs()) + 1e-12;
                let ratio = self.res[j].abs() / tol;
                if !ratio.is_finite() {
                    return Err(StepError::NonFinite { time: t_new });
                }
                if ratio > worst.0 {
                    worst = (ratio, j);
                }
            }
            if worst.0 <= 1.0 {
                break;
            }
            if it >= MAX_ITERATIONS {
                return Err(StepError::NotConverged {
                    time: t_new,
                    iterations: it,
                    residual: self.res[worst.1].abs(),
                    connector: worst.1,
                });
            }
            if self.jinv.is_none() || (it >= 2 + self.extra_updates && !fresh) {
                layout.condense(blocks, conn, &mut self.ms);
                let (g, h) = layout.compliance_matrices(&self.ms, &self.ds);
                let jm = newton_matrix_of(bdt2, gdt, &self.kr, &self.kv, &g, &h);
                let Some(inv) = jm.try_inverse() else {
                    self.jinv = None;
                    return Err(StepError::Singular { time: t_new });
                };
                if self.correct_laws {
                    self.kept.keep(&g, &inv, &self.kr, &self.kv, bdt2, gdt);
                }
                // By column quads, for one product per update.
                let q = ColumnQuads::from_row_major(nc, nc, &row_major(&inv));
                self.step_l.resize(q.groups, [0.0; 4]);
                self.jinv = Some(q);
                self.jinv_n = nc;
                fresh = true;
                formed_now = true;
            }
            if let Some(jinv) = &self.jinv {
                if self.correct_laws && !formed_now {
                    let (kr, kv) = (&self.kr, &self.kv);
                    self.kept
                        .update(jinv, &self.res, kr, kv, bdt2, gdt, &mut self.step_l);
                } else {
                    jinv.mul_into(&self.res, &mut self.step_l);
                }
            }
            for (l, s) in lambda.iter_mut().zip(self.step_l.as_flattened()) {
                *l -= s;
            }
            it += 1;
        }
        layout.apply_forces(lambda, &self.rv, &mut self.ds, &mut pred.a0);
        Ok(it)
    }
}
