//! Linear second-order subsystems ("blocks"): unit-mass modal coordinates or small dense
//! systems, their Newmark step matrices, and the exact free vibration of blocks left
//! without load.
//!
//! Blocks without load or connector ("inactive", such as a simply supported span that the
//! vehicle has left) are not stepped: they are brought up to date in free vibration with the
//! exact Newmark recurrence only when their state is read, so the cost of a step does not grow
//! with unloaded structures.

use super::kernels::{dot, map2, row_major, ColumnQuads, Quad};
use super::newmark::Coefficients;
use super::State;
use nalgebra::DMatrix;

/// A linear second-order subsystem.
#[derive(Debug, Clone)]
pub enum BlockSpec {
    /// Unit-mass modal coordinates: `q'' + 2 zeta omega q' + omega^2 q = f`.
    Modal {
        /// Circular frequencies (rad/s).
        omega: Vec<f64>,
        /// Damping ratio of every mode (-).
        zeta: f64,
    },
    /// Small dense system with mass, damping and stiffness matrices (SI units of its DOFs).
    Dense {
        /// Mass matrix (symmetric positive definite).
        m: DMatrix<f64>,
        /// Damping matrix.
        c: DMatrix<f64>,
        /// Stiffness matrix.
        k: DMatrix<f64>,
    },
}

impl BlockSpec {
    fn len(&self) -> usize {
        match self {
            BlockSpec::Modal { omega, .. } => omega.len(),
            BlockSpec::Dense { m, .. } => m.nrows(),
        }
    }
}

#[derive(Debug, Clone)]
pub(crate) enum Kind {
    Modal {
        c: Vec<f64>,
        k: Vec<f64>,
        /// 1 / (1 + gamma dt c + beta dt^2 k)
        s_inv: Vec<f64>,
        /// Free-vibration one-step transition of (x, v, a) per mode.
        t1: Vec<[[f64; 3]; 3]>,
        /// The one-step and stride-step maps reduced to `(x, v)` on free vibration's invariant
        /// set `a = -c v - k x`, as the four entry arrays `[r00, r01, r10, r11]` (so the update
        /// vectorises).
        r1: [Vec<f64>; 4],
        rs: [Vec<f64>; 4],
    },
    Dense {
        m: DMatrix<f64>,
        /// C and K, row-major.
        c: Vec<f64>,
        k: Vec<f64>,
        /// S^{-1}, S = M + gamma dt C + beta dt^2 K, row-major.
        p: Vec<f64>,
        /// `[S^{-1} C | S^{-1} K]` (`len x 2 len`), by columns of quads.
        pck: ColumnQuads,
        /// Scratch for `pck [v~ | x~]`.
        pck_acc: Vec<Quad>,
        /// S^{-1} f for the force `f_seen` last applied to the block.
        pf: Vec<f64>,
        f_seen: Vec<f64>,
    },
}

#[derive(Debug, Clone)]
pub(crate) struct Block {
    pub offset: usize,
    pub len: usize,
    pub kind: Kind,
    pub active: bool,
    /// Step index up to which this block's state is valid.
    synced: u64,
    /// State is exactly zero (never loaded, or put to rest).
    at_rest: bool,
    /// Inactive and at least one free step taken since: `a = -c v - k x` holds.
    consistent: bool,
    /// `a` not yet brought up to date with `x`, `v` (see `sync`).
    a_stale: bool,
}

impl Block {
    pub fn is_modal(&self) -> bool {
        matches!(self.kind, Kind::Modal { .. })
    }
    pub fn range(&self) -> std::ops::Range<usize> {
        self.offset..self.offset + self.len
    }
}

/// The blocks of a system, which of them are active, and their lazy free vibration.
#[derive(Debug, Clone)]
pub(crate) struct Blocks {
    pub list: Vec<Block>,
    /// Block of every DOF.
    pub block_of: Vec<usize>,
    /// Indices of the active blocks (rebuilt when `active_dirty`).
    pub active: Vec<usize>,
    active_dirty: bool,
    /// Steps between reads of inactive blocks (the output stride), for their precomputed
    /// free-vibration maps.
    stride: u64,
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn mat_pow(t: &[[f64; 3]; 3], n: u64) -> [[f64; 3]; 3] {
    let mut r = *t;
    for _ in 1..n {
        r = mat_mul(&r, t);
    }
    r
}

impl Blocks {
    /// The blocks of `specs`, with their step matrices for Newmark's coefficients `nm`; returns
    /// them and the number of DOFs.
    pub fn new(specs: Vec<BlockSpec>, nm: &Coefficients, stride: u64) -> (Self, usize) {
        let stride = stride.max(1);
        let mut list = Vec::with_capacity(specs.len());
        let mut offset = 0;
        let mut block_of = Vec::new();
        for (bi, b) in specs.into_iter().enumerate() {
            let len = b.len();
            block_of.extend(std::iter::repeat_n(bi, len));
            let kind = match b {
                BlockSpec::Modal { omega, zeta } => modal_kind(&omega, zeta, nm, stride),
                BlockSpec::Dense { m, c, k } => dense_kind(m, c, k, nm),
            };
            list.push(Block {
                offset,
                len,
                kind,
                active: true,
                synced: 0,
                at_rest: false,
                consistent: false,
                a_stale: false,
            });
            offset += len;
        }
        let blocks = Self {
            list,
            block_of,
            active: Vec::new(),
            active_dirty: true,
            stride,
        };
        (blocks, offset)
    }

    /// Rebuild the list of active blocks if it changed.
    pub fn refresh_active_list(&mut self) {
        if self.active_dirty {
            self.active.clear();
            self.active
                .extend((0..self.list.len()).filter(|&b| self.list[b].active));
            self.active_dirty = false;
        }
    }

    /// Mark block `b` active or inactive at step `step`; activating brings it up to date.
    pub fn set_active(&mut self, b: usize, active: bool, st: &mut State, step: u64) {
        self.active_dirty |= self.list[b].active != active;
        if active && !self.list[b].active {
            self.advance(b, true, st, step);
        }
        if !active && self.list[b].active {
            let blk = &mut self.list[b];
            blk.synced = step;
            blk.consistent = false;
            let r = blk.range();
            blk.at_rest = [&st.x, &st.v, &st.a]
                .iter()
                .all(|v| v[r.clone()].iter().all(|&x| x == 0.0));
        }
        self.list[b].active = active;
    }

    /// Set inactive block `b` to rest (state exactly zero).
    pub fn put_to_rest(&mut self, b: usize, st: &mut State) {
        let blk = &mut self.list[b];
        if blk.active {
            return;
        }
        blk.at_rest = true;
        blk.a_stale = false;
        let r = blk.range();
        for v in [&mut st.x, &mut st.v, &mut st.a] {
            v[r.clone()].iter_mut().for_each(|x| *x = 0.0);
        }
    }

    /// Whether block `b` is inactive and exactly at rest.
    pub fn is_at_rest(&self, b: usize) -> bool {
        !self.list[b].active && self.list[b].at_rest
    }

    /// Bring every inactive block up to step `step` (accelerations too if `with_a`).
    pub fn sync_all(&mut self, with_a: bool, st: &mut State, step: u64) {
        for b in 0..self.list.len() {
            // A block at rest has nothing to bring up to date (a long route's many spans).
            let blk = &mut self.list[b];
            if !blk.active && blk.at_rest {
                blk.synced = step;
                continue;
            }
            self.advance(b, with_a, st, step);
        }
    }

    /// Bring inactive block `b` up to step `step` (free vibration, exact Newmark recurrence).
    pub fn advance(&mut self, b: usize, with_a: bool, st: &mut State, step: u64) {
        let stride = self.stride;
        let blk = &mut self.list[b];
        if blk.active || (blk.synced == step && !(with_a && blk.a_stale)) {
            return;
        }
        let mut n = step - blk.synced;
        blk.synced = step;
        if blk.at_rest {
            return;
        }
        let Kind::Modal { c, k, t1, r1, rs, .. } = &blk.kind else {
            // Dense blocks are never put to sleep by the models; nothing to do.
            return;
        };
        let (o, len) = (blk.offset, blk.len);
        let x = &mut st.x[o..o + len];
        let v = &mut st.v[o..o + len];
        let a = &mut st.a[o..o + len];
        if !blk.consistent && n > 0 {
            // First free step from the last loaded state: the full map of (x, v, a).
            for (i, t) in t1[..len].iter().enumerate() {
                let s = [x[i], v[i], a[i]];
                x[i] = t[0][0] * s[0] + t[0][1] * s[1] + t[0][2] * s[2];
                v[i] = t[1][0] * s[0] + t[1][1] * s[1] + t[1][2] * s[2];
                a[i] = t[2][0] * s[0] + t[2][1] * s[1] + t[2][2] * s[2];
            }
            n -= 1;
            blk.consistent = true;
        }
        while n > 0 {
            let r = if n >= stride { rs } else { r1 };
            n -= if n >= stride { stride } else { 1 };
            map2(r, x, v);
            blk.a_stale = true;
        }
        if with_a && blk.a_stale {
            let (c, k) = (&c[..len], &k[..len]);
            for i in 0..len {
                a[i] = -(c[i] * v[i] + k[i] * x[i]);
            }
            blk.a_stale = false;
        }
    }
}

fn modal_kind(omega: &[f64], zeta: f64, nm: &Coefficients, stride: u64) -> Kind {
    let c: Vec<f64> = omega.iter().map(|w| 2.0 * zeta * w).collect();
    let k: Vec<f64> = omega.iter().map(|w| w * w).collect();
    let s_inv: Vec<f64> = c
        .iter()
        .zip(&k)
        .map(|(&c, &k)| 1.0 / nm.effective_mass(c, k))
        .collect();
    let t1: Vec<[[f64; 3]; 3]> = c
        .iter()
        .zip(&k)
        .map(|(&c, &k)| nm.free_transition(c, k))
        .collect();
    let ts: Vec<[[f64; 3]; 3]> = t1.iter().map(|t| mat_pow(t, stride)).collect();
    let reduce = |t: &[[f64; 3]; 3], c: f64, k: f64| {
        [
            [t[0][0] - k * t[0][2], t[0][1] - c * t[0][2]],
            [t[1][0] - k * t[1][2], t[1][1] - c * t[1][2]],
        ]
    };
    let soa = |ts: &[[[f64; 3]; 3]]| {
        let red: Vec<[[f64; 2]; 2]> = ts
            .iter()
            .zip(c.iter().zip(&k))
            .map(|(t, (&c, &k))| reduce(t, c, k))
            .collect();
        [0, 1, 2, 3].map(|e| red.iter().map(|m| m[e / 2][e % 2]).collect::<Vec<f64>>())
    };
    let r1 = soa(&t1);
    let rs = soa(&ts);
    Kind::Modal {
        c,
        k,
        s_inv,
        t1,
        r1,
        rs,
    }
}

fn dense_kind(m: DMatrix<f64>, c: DMatrix<f64>, k: DMatrix<f64>, nm: &Coefficients) -> Kind {
    let len = m.nrows();
    let s = &m + &c * nm.gdt + &k * nm.bdt2;
    let p = s.try_inverse().unwrap_or_else(|| DMatrix::zeros(len, len));
    let pc = &p * &c;
    let pk = &p * &k;
    let mut pck = Vec::with_capacity(2 * len * len);
    for r in 0..len {
        pck.extend((0..len).map(|col| pc[(r, col)]));
        pck.extend((0..len).map(|col| pk[(r, col)]));
    }
    let pck = ColumnQuads::from_row_major(len, 2 * len, &pck);
    Kind::Dense {
        pck_acc: vec![[0.0; 4]; pck.groups],
        pck,
        pf: vec![0.0; len],
        f_seen: vec![f64::NAN; len],
        m,
        c: row_major(&c),
        k: row_major(&k),
        p: row_major(&p),
    }
}

/// Newmark predictors `x~`, `v~` of the active blocks and their accelerations `a0` with the
/// connector forces left out: `S a0 = f - C v~ - K x~`.
#[inline(always)]
pub(crate) fn predict(blocks: &mut Blocks, nm: &Coefficients, st: &State, f_ext: &[f64], p: &mut Predictor) {
    blocks.refresh_active_list();
    let n = st.x.len();
    p.xt.resize(n, 0.0);
    p.vt.resize(n, 0.0);
    p.a0.resize(n, 0.0);
    for &b in &blocks.active {
        let blk = &mut blocks.list[b];
        blk.at_rest = false;
        let (o, len) = (blk.offset, blk.len);
        let (xt, vt) = (&mut p.xt[o..o + len], &mut p.vt[o..o + len]);
        nm.predict(&st.x[o..o + len], &st.v[o..o + len], &st.a[o..o + len], xt, vt);
        let a0 = &mut p.a0[o..o + len];
        let f = &f_ext[o..o + len];
        match &mut blk.kind {
            Kind::Modal { c, k, s_inv, .. } => {
                let (c, k, s) = (&c[..len], &k[..len], &s_inv[..len]);
                for i in 0..len {
                    a0[i] = (f[i] - c[i] * vt[i] - k[i] * xt[i]) * s[i];
                }
            }
            Kind::Dense {
                p,
                pck,
                pck_acc,
                pf,
                f_seen,
                ..
            } => {
                if f != &f_seen[..] {
                    f_seen.copy_from_slice(f);
                    for (pf, pr) in pf.iter_mut().zip(p.chunks_exact(len)) {
                        *pf = dot(pr, f);
                    }
                }
                pck.mul_parts_into(&[vt, xt], pck_acc);
                for ((a0, pf), p) in a0.iter_mut().zip(pf.iter()).zip(pck_acc.as_flattened()) {
                    *a0 = pf - p;
                }
            }
        }
    }
}

/// The predictors of a step and the accelerations without connector forces.
#[derive(Debug, Default, Clone)]
pub(crate) struct Predictor {
    pub xt: Vec<f64>,
    pub vt: Vec<f64>,
    pub a0: Vec<f64>,
}
