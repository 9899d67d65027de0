//! Condensation of a step onto the connector forces (a Schur complement of size = number of
//! connectors).
//!
//! Within a step the accelerations are `a = a0 - S^{-1} A^T lambda` (`S` the blocks' effective
//! mass, `A` the connectors' coefficients), so the end-of-step coordinates are linear in the
//! connector forces:
//!
//! ```text
//! r  = rhat  - beta dt^2 G lambda
//! r' = rdhat - gamma dt G lambda - beta dt^2 H lambda,   G = A S^{-1} A^T,  H = A' S^{-1} A^T
//! ```
//!
//! with `rhat`, `rdhat` the coordinates predicted with the connector forces zero. Modal blocks
//! have diagonal `S`, so their part of `G lambda` is computed matrix-free, row by row ("rows" are
//! the distinct coefficient runs on modal blocks; connectors that share a run share its row).
//! Dense blocks are small: their part of `G` and `H` is formed and kept while their coefficients
//! stay the same.

use super::blocks::{Block, Blocks, Kind};
use super::connectors::{Connectors, Segment, RATE, VALUE};
use super::kernels::{axpy, dot, dot2, overlap_dot, ColumnQuads, Quad};
use nalgebra::DMatrix;

/// "No row" in [`Simple`].
const NONE: usize = usize::MAX;

/// A connector of the common shape: at most one modal value row and one rate row (indices into
/// the rows, or [`NONE`]) and a single dense coefficient (its DOF and arena offset).
#[derive(Debug, Clone, Copy)]
struct Simple {
    row: usize,
    rate: usize,
    dof: usize,
    at: usize,
}

/// How the connectors of the current layout meet the blocks, per part ([`VALUE`], [`RATE`]).
#[derive(Debug, Default, Clone)]
pub(crate) struct Layout {
    /// Distinct coefficient runs on modal blocks (start, len, arena offset).
    rows: [Vec<(usize, usize, usize)>; 2],
    /// Each connector's rows, as ranges into `row_list`.
    row_list: [Vec<usize>; 2],
    conn_rows: [Vec<(usize, usize)>; 2],
    /// Each connector's runs on dense blocks (indices into the connectors' runs), as ranges.
    dense_list: [Vec<usize>; 2],
    conn_dense: [Vec<(usize, usize)>; 2],
    /// Each value row's connectors (ranges into `row_conn_list`), for the row forces.
    row_conns: Vec<(usize, usize)>,
    row_conn_list: Vec<usize>,
    /// Modal DOF ranges the connectors act on.
    touched: Vec<(usize, usize)>,
    /// Arena offsets of the coefficients on dense blocks, value runs then rate runs, entry by
    /// entry (what [`DenseSchur`] is formed from).
    dense_index: Vec<usize>,
    /// `(part, connector, first DOF, length)` of every run on a dense block, in the order of
    /// `dense_index`: with the coefficients, what the dense part is formed from.
    dense_shape: Vec<(usize, usize, usize, usize)>,
    /// Every connector's direct indices when all have the common shape, else empty.
    simple: Vec<Simple>,
    /// Each connector's law.
    pub law_of: Vec<usize>,
}

/// Per-step values on the rows.
#[derive(Debug, Default, Clone)]
pub(crate) struct RowValues {
    /// `c . xp` per row of each part, and `c . vp` per value row.
    cx: [Vec<f64>; 2],
    cv: Vec<f64>,
    /// The summed force `mu` of each value row's connectors, and `c . z` per row of each part.
    mu: Vec<f64>,
    cz: [Vec<f64>; 2],
    /// `A^T lambda` and `z = S^{-1} A^T lambda` on the modal touched ranges.
    w: Vec<f64>,
    z: Vec<f64>,
}

/// The modal rows' coupling through the modal blocks, `c_r . S^{-1} c_s` (value rows) and
/// `crate_q . S^{-1} c_s`, at the last forming of the Newton matrix.
#[derive(Debug, Default, Clone)]
pub(crate) struct ModalSchur {
    y_val: Vec<f64>,
    y_at: Vec<usize>,
    gm: Vec<f64>,
    hm: Vec<f64>,
}

/// The dense-block part of the Schur complement.
#[derive(Debug, Default, Clone)]
pub(crate) struct DenseSchur {
    /// Coefficients on dense blocks as last seen, and the runs they are on (the part is kept
    /// while both stay the same, whatever happens on the modal blocks).
    coefs: Vec<f64>,
    shape: Vec<(usize, usize, usize, usize)>,
    valid: bool,
    /// `Gd_jk = ad_j . S^{-1} ad_k`, `Hd_jk = addot_j . S^{-1} ad_k` (row-major), by columns of
    /// quads, and their products with the trial forces.
    gd: Vec<f64>,
    hd: Vec<f64>,
    gd_q: ColumnQuads,
    hd_q: ColumnQuads,
    gd_l: Vec<Quad>,
    hd_l: Vec<Quad>,
    /// Whether any `Hd` entry is nonzero.
    rate: bool,
    /// The columns `S^{-1} ad_k` as runs (start, len, offset into `yd_val`), per connector.
    yd_seg: Vec<(usize, usize, usize)>,
    yd_val: Vec<f64>,
    yd_range: Vec<(usize, usize)>,
    /// Per dense block acted on (offset, length), the connectors' columns side by side, by
    /// quads; and scratch for their product with the forces.
    yd_blocks: Vec<(usize, usize, ColumnQuads)>,
    yd_l: Vec<Quad>,
}

impl Layout {
    /// Sort the connectors' runs into modal rows (distinct runs) and dense runs, and find the
    /// modal DOF ranges touched.
    pub fn analyse(&mut self, blocks: &Blocks, conn: &Connectors, rv: &mut RowValues) {
        let modal = |st: usize| blocks.list[blocks.block_of[st]].is_modal();
        fn row_of(rows: &mut Vec<(usize, usize, usize)>, sg: &Segment) -> usize {
            let key = (sg.start, sg.len, sg.at);
            rows.iter().position(|r| *r == key).unwrap_or_else(|| {
                rows.push(key);
                rows.len() - 1
            })
        }
        for part in [VALUE, RATE] {
            self.rows[part].clear();
            self.row_list[part].clear();
            self.conn_rows[part].clear();
            self.dense_list[part].clear();
            self.conn_dense[part].clear();
        }
        for e in &conn.entries {
            for part in [VALUE, RATE] {
                let (r0, d0) = (self.row_list[part].len(), self.dense_list[part].len());
                for i in e.runs[part].0..e.runs[part].1 {
                    let sg = &conn.runs[part][i];
                    if modal(sg.start) {
                        let r = row_of(&mut self.rows[part], sg);
                        self.row_list[part].push(r);
                    } else {
                        self.dense_list[part].push(i);
                    }
                }
                self.conn_rows[part].push((r0, self.row_list[part].len()));
                self.conn_dense[part].push((d0, self.dense_list[part].len()));
            }
        }
        self.dense_index.clear();
        self.dense_shape.clear();
        for part in [VALUE, RATE] {
            let runs = self.dense_list[part].iter().map(|&i| &conn.runs[part][i]);
            self.dense_index.extend(runs.flat_map(|sg| sg.at..sg.at + sg.len));
            for (j, &(lo, hi)) in self.conn_dense[part].iter().enumerate() {
                for &i in &self.dense_list[part][lo..hi] {
                    let sg = &conn.runs[part][i];
                    self.dense_shape.push((part, j, sg.start, sg.len));
                }
            }
        }
        // Each value row's connectors, ascending (for the row forces).
        self.row_conn_list.clear();
        self.row_conns.clear();
        for r in 0..self.rows[VALUE].len() {
            let a = self.row_conn_list.len();
            for (j, &(lo, hi)) in self.conn_rows[VALUE].iter().enumerate() {
                for _ in self.row_list[VALUE][lo..hi].iter().filter(|&&i| i == r) {
                    self.row_conn_list.push(j);
                }
            }
            self.row_conns.push((a, self.row_conn_list.len()));
        }
        self.law_of.clear();
        self.law_of.extend(conn.entries.iter().map(|e| e.law));
        let (nv, nr) = (self.rows[VALUE].len(), self.rows[RATE].len());
        let [cx_v, cx_r] = &mut rv.cx;
        let [cz_v, cz_r] = &mut rv.cz;
        for (v, n) in [
            (cx_v, nv),
            (&mut rv.cv, nv),
            (&mut rv.mu, nv),
            (cz_v, nv),
            (cz_r, nr),
            (cx_r, nr),
        ] {
            v.resize(n, 0.0);
        }
        self.find_simple(conn);
        // Per modal block that rows act on, in block order, the DOF range they span: from the
        // rows alone, so that a layout change costs nothing per structure of a long line.
        let mut spans: Vec<(usize, usize, usize)> = self.rows[VALUE]
            .iter()
            .chain(&self.rows[RATE])
            .map(|r| (blocks.block_of[r.0], r.0, r.0 + r.1))
            .filter(|&(b, _, _)| blocks.list[b].is_modal())
            .collect();
        spans.sort_unstable_by_key(|&(b, _, _)| b);
        self.touched.clear();
        for block in spans.chunk_by(|a, b| a.0 == b.0) {
            let lo = block.iter().map(|s| s.1).min().unwrap_or(usize::MAX);
            let hi = block.iter().map(|s| s.2).max().unwrap_or(0);
            if lo < hi {
                self.touched.push((lo, hi));
            }
        }
    }

    /// The common shape, at most one modal row, at most one rate row and one dense coefficient
    /// per connector, gets direct indices (see [`Simple`]).
    fn find_simple(&mut self, conn: &Connectors) {
        self.simple.clear();
        for j in 0..conn.len() {
            let one = |(a, b): (usize, usize), list: &[usize]| match b - a {
                0 => Some(NONE),
                1 => Some(list[a]),
                _ => None,
            };
            let (dv, dr) = (self.conn_dense[VALUE][j], self.conn_dense[RATE][j]);
            let dense = match (dv, dr) {
                ((a, b), (c, d))
                    if b == a + 1 && c == d && conn.runs[VALUE][self.dense_list[VALUE][a]].len == 1 =>
                {
                    let sg = conn.runs[VALUE][self.dense_list[VALUE][a]];
                    Some((sg.start, sg.at))
                }
                _ => None,
            };
            match (
                one(self.conn_rows[VALUE][j], &self.row_list[VALUE]),
                one(self.conn_rows[RATE][j], &self.row_list[RATE]),
                dense,
            ) {
                (Some(row), Some(rate), Some((dof, at))) => self.simple.push(Simple { row, rate, dof, at }),
                _ => {
                    self.simple.clear();
                    break;
                }
            }
        }
    }

    /// Whether the common shape's direct indices are in use.
    #[cfg(test)]
    pub fn is_simple(&self) -> bool {
        !self.simple.is_empty()
    }

    /// `rhat = r0 + a . xp` and `rdhat = r0' + a . vp + a' . xp`: the connector coordinates and
    /// rates with the connector forces of this step still zero.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn predicted(
        &self,
        conn: &Connectors,
        xp: &[f64],
        vp: &[f64],
        rv: &mut RowValues,
        rhat: &mut Vec<f64>,
        rdhat: &mut Vec<f64>,
    ) {
        let nc = conn.len();
        let c = &conn.coefs;
        for (i, &(st, len, at)) in self.rows[VALUE].iter().enumerate() {
            let (x, v) = dot2(&c[at..at + len], &xp[st..st + len], &vp[st..st + len]);
            rv.cx[VALUE][i] = x;
            rv.cv[i] = v;
        }
        for (i, &(st, len, at)) in self.rows[RATE].iter().enumerate() {
            rv.cx[RATE][i] = dot(&c[at..at + len], &xp[st..st + len]);
        }
        rhat.resize(nc, 0.0);
        rdhat.resize(nc, 0.0);
        if self.simple.len() == nc {
            for (j, s) in self.simple.iter().enumerate() {
                // The sums in the order of the general path below, for the same roundings.
                let [mut r, mut rd] = conn.entries[j].offset;
                if s.row != NONE {
                    r += rv.cx[VALUE][s.row];
                    rd += rv.cv[s.row];
                }
                if s.rate != NONE {
                    rd += rv.cx[RATE][s.rate];
                }
                let a = c[s.at];
                rhat[j] = r + a * xp[s.dof];
                rdhat[j] = rd + a * vp[s.dof];
            }
            return;
        }
        for j in 0..nc {
            let [mut r, mut rd] = conn.entries[j].offset;
            let (a, b) = self.conn_rows[VALUE][j];
            for &i in &self.row_list[VALUE][a..b] {
                r += rv.cx[VALUE][i];
                rd += rv.cv[i];
            }
            let (a, b) = self.conn_rows[RATE][j];
            for &i in &self.row_list[RATE][a..b] {
                rd += rv.cx[RATE][i];
            }
            let (a, b) = self.conn_dense[VALUE][j];
            for &i in &self.dense_list[VALUE][a..b] {
                let sg = &conn.runs[VALUE][i];
                let (x, v) = dot2(
                    conn.coefs_of(sg),
                    &xp[sg.start..sg.start + sg.len],
                    &vp[sg.start..sg.start + sg.len],
                );
                r += x;
                rd += v;
            }
            let (a, b) = self.conn_dense[RATE][j];
            for &i in &self.dense_list[RATE][a..b] {
                let sg = &conn.runs[RATE][i];
                rd += dot(conn.coefs_of(sg), &xp[sg.start..sg.start + sg.len]);
            }
            rhat[j] = r;
            rdhat[j] = rd;
        }
    }

    /// `(a_j . S^{-1} A^T lambda, adot_j . S^{-1} A^T lambda)` for the forces of the last
    /// [`Layout::compliance`] call: the modal part from its rows, the dense part from its Schur
    /// products.
    #[inline(always)]
    pub fn linear_response(&self, j: usize, rv: &RowValues, ds: &DenseSchur) -> (f64, f64) {
        let mut g = ds.gd_l.as_flattened()[j];
        let mut h = if ds.rate { ds.hd_l.as_flattened()[j] } else { 0.0 };
        if let Some(s) = self.simple.get(j) {
            if s.row != NONE {
                g += rv.cz[VALUE][s.row];
            }
            if s.rate != NONE {
                h += rv.cz[RATE][s.rate];
            }
            return (g, h);
        }
        let (a, b) = self.conn_rows[VALUE][j];
        for &i in &self.row_list[VALUE][a..b] {
            g += rv.cz[VALUE][i];
        }
        let (a, b) = self.conn_rows[RATE][j];
        for &i in &self.row_list[RATE][a..b] {
            h += rv.cz[RATE][i];
        }
        (g, h)
    }

    /// `w = A_m^T lambda` and `z = S^{-1} w` on the modal touched ranges (the dense blocks are
    /// handled through their Schur part), then `c . z` for every row: the linear response of
    /// the modal blocks to trial connector forces, matrix-free.
    #[inline(always)]
    pub fn compliance(
        &self,
        blocks: &Blocks,
        conn: &Connectors,
        lambda: &[f64],
        rv: &mut RowValues,
        ds: &mut DenseSchur,
    ) {
        ds.gd_q.mul_into(lambda, &mut ds.gd_l);
        if ds.rate {
            ds.hd_q.mul_into(lambda, &mut ds.hd_l);
        }
        // `mu`: the summed force of each value row's connectors, row by row in ascending order
        // (each sum held in a register).
        for (m, &(a, b)) in rv.mu.iter_mut().zip(&self.row_conns) {
            *m = self.row_conn_list[a..b].iter().fold(0.0, |s, &j| s + lambda[j]);
        }
        let c = &conn.coefs;
        // z = S^{-1} A_m^T lambda on the touched ranges, from the row forces.
        for &(lo, hi) in &self.touched {
            rv.w[lo..hi].iter_mut().for_each(|w| *w = 0.0);
        }
        for (&(st, len, at), &m) in self.rows[VALUE].iter().zip(&rv.mu) {
            axpy(m, &c[at..at + len], &mut rv.w[st..st + len]);
        }
        for &(lo, hi) in &self.touched {
            let blk = &blocks.list[blocks.block_of[lo]];
            if let Kind::Modal { s_inv, .. } = &blk.kind {
                let o = blk.offset;
                let (z, w, s) = (&mut rv.z[lo..hi], &rv.w[lo..hi], &s_inv[lo - o..hi - o]);
                for i in 0..z.len() {
                    z[i] = s[i] * w[i];
                }
            }
        }
        for part in [VALUE, RATE] {
            for (g, &(st, len, at)) in rv.cz[part].iter_mut().zip(&self.rows[part]) {
                *g = dot(&c[at..at + len], &rv.z[st..st + len]);
            }
        }
    }

    /// `a0 -= S^{-1} A^T lambda` for the forces of the last [`Layout::compliance`] call: the
    /// accelerations the connector forces take away (modal blocks through `z`, dense blocks
    /// through their columns `S^{-1} ad_k`).
    #[inline(always)]
    pub fn apply_forces(&self, lambda: &[f64], rv: &RowValues, ds: &mut DenseSchur, a0: &mut [f64]) {
        for &(lo, hi) in &self.touched {
            axpy(-1.0, &rv.z[lo..hi], &mut a0[lo..hi]);
        }
        for (st, len, q) in &ds.yd_blocks {
            q.mul_into(lambda, &mut ds.yd_l);
            for (a, y) in a0[*st..st + len].iter_mut().zip(ds.yd_l.as_flattened()) {
                *a -= y;
            }
        }
    }

    /// The modal rows' coupling through the modal blocks this step: `y_s = S^{-1} c_s`, then
    /// `gm_rs = c_r . y_s` and `hm_qs = crate_q . y_s` (row-major, one column per value row).
    pub fn condense(&self, blocks: &Blocks, conn: &Connectors, ms: &mut ModalSchur) {
        let c = &conn.coefs;
        ms.y_val.clear();
        ms.y_at.clear();
        for &(st, len, at) in &self.rows[VALUE] {
            ms.y_at.push(ms.y_val.len());
            let blk = &blocks.list[blocks.block_of[st]];
            if let Kind::Modal { s_inv, .. } = &blk.kind {
                let o = st - blk.offset;
                ms.y_val
                    .extend(c[at..at + len].iter().zip(&s_inv[o..o + len]).map(|(c, s)| c * s));
            }
        }
        let rows = &self.rows[VALUE];
        let nr = rows.len();
        let (y_val, y_at) = (&ms.y_val, &ms.y_at);
        let y = |s: usize| (rows[s].0, &y_val[y_at[s]..y_at[s] + rows[s].1]);
        ms.gm.resize(nr * nr, 0.0);
        for (r, &(st, len, at)) in rows.iter().enumerate() {
            for s in 0..=r {
                let (ys, yv) = y(s);
                let v = overlap_dot(&c[at..at + len], st, yv, ys);
                ms.gm[r * nr + s] = v;
                ms.gm[s * nr + r] = v;
            }
        }
        ms.hm.resize(self.rows[RATE].len() * nr, 0.0);
        for (q, &(st, len, at)) in self.rows[RATE].iter().enumerate() {
            for s in 0..nr {
                let (ys, yv) = y(s);
                ms.hm[q * nr + s] = overlap_dot(&c[at..at + len], st, yv, ys);
            }
        }
    }

    /// The condensed compliances `G = P gm P^T + gd` and `H = Q hm P^T + hd` of the Newton
    /// matrix ([`newton_matrix_of`]; `P`, `Q`: which value and rate rows each connector uses),
    /// connector by connector.
    pub fn compliance_matrices(&self, ms: &ModalSchur, ds: &DenseSchur) -> (DMatrix<f64>, DMatrix<f64>) {
        let nc = self.law_of.len();
        let (nr, nq) = (self.rows[VALUE].len(), self.rows[RATE].len());
        let incidence = |n: usize, part: usize| {
            let mut m: DMatrix<f64> = DMatrix::zeros(nc, n);
            for (j, &(a, b)) in self.conn_rows[part].iter().enumerate() {
                for &r in &self.row_list[part][a..b] {
                    m[(j, r)] += 1.0;
                }
            }
            m
        };
        let p = incidence(nr, VALUE);
        let q = incidence(nq, RATE);
        // Row-major storage read as column-major gives the transpose; gm is symmetric.
        let gm = DMatrix::from_column_slice(nr, nr, &ms.gm);
        let hm = DMatrix::from_column_slice(nr, nq, &ms.hm).transpose();
        let g: DMatrix<f64> = &p * gm * p.transpose() + DMatrix::from_row_slice(nc, nc, &ds.gd);
        let h: DMatrix<f64> = &q * hm * p.transpose() + DMatrix::from_row_slice(nc, nc, &ds.hd);
        (g, h)
    }
}

/// Newton matrix `J = I + diag(kr) bdt2 G + diag(kv) (gdt G + bdt2 H)` of the connector
/// equations from the condensed compliances (`Layout::compliance_matrices`) and the stiffness
/// `kr` and damping `kv` of the laws at the current iterate.
pub fn newton_matrix_of(
    bdt2: f64,
    gdt: f64,
    kr: &[f64],
    kv: &[f64],
    g: &DMatrix<f64>,
    h: &DMatrix<f64>,
) -> DMatrix<f64> {
    DMatrix::from_fn(g.nrows(), g.ncols(), |j, k| {
        let djk = if j == k { 1.0 } else { 0.0 };
        djk + (kr[j] * bdt2 + kv[j] * gdt) * g[(j, k)] + kv[j] * bdt2 * h[(j, k)]
    })
}

impl DenseSchur {
    /// Keep the dense part while its runs and coefficients stay the same (compared in one pass
    /// over their arena indices): a new layout of the modal blocks (a load point onto another
    /// structure) keeps it; form it anew otherwise.
    pub fn refresh(&mut self, layout: &Layout, blocks: &Blocks, conn: &Connectors) {
        let same = self.valid
            && self.gd.len() == conn.len() * conn.len()
            && self.shape == layout.dense_shape
            && self.coefs.len() == layout.dense_index.len()
            && layout
                .dense_index
                .iter()
                .zip(&self.coefs)
                .fold(true, |same, (&i, &c)| same & (conn.coefs[i] == c));
        if !same {
            self.shape.clone_from(&layout.dense_shape);
            self.coefs.clear();
            self.coefs
                .extend(layout.dense_index.iter().map(|&i| conn.coefs[i]));
            self.form(blocks, conn);
            self.valid = true;
        }
    }

    /// The dense-block part of the Schur complement, `Gd`, `Hd`, and the columns `S^{-1} ad_k`.
    fn form(&mut self, blocks: &Blocks, conn: &Connectors) {
        let nc = conn.len();
        self.yd_seg.clear();
        self.yd_val.clear();
        self.yd_range.clear();
        let block = |sg: &Segment| -> &Block { &blocks.list[blocks.block_of[sg.start]] };
        for k in 0..nc {
            let first = self.yd_seg.len();
            for sg in conn.runs_of(VALUE, k) {
                let blk = block(sg);
                if let Kind::Dense { p, .. } = &blk.kind {
                    let (len, o) = (blk.len, sg.start - blk.offset);
                    let at = self.yd_val.len();
                    for row in 0..len {
                        self.yd_val
                            .push(dot(&p[row * len + o..row * len + o + sg.len], conn.coefs_of(sg)));
                    }
                    self.yd_seg.push((blk.offset, len, at));
                }
            }
            self.yd_range.push((first, self.yd_seg.len()));
        }
        self.gd.resize(nc * nc, 0.0);
        self.hd.resize(nc * nc, 0.0);
        self.rate = false;
        let dense = |sg: &&Segment| !block(sg).is_modal();
        for j in 0..nc {
            for k in 0..nc {
                let runs = &self.yd_seg[self.yd_range[k].0..self.yd_range[k].1];
                let ydot = |segs: &[Segment]| {
                    let mut s = 0.0;
                    for sg in segs.iter().filter(dense) {
                        for &(st, len, at) in runs {
                            s += overlap_dot(conn.coefs_of(sg), sg.start, &self.yd_val[at..at + len], st);
                        }
                    }
                    s
                };
                self.gd[j * nc + k] = ydot(conn.runs_of(VALUE, j));
                let h = ydot(conn.runs_of(RATE, j));
                self.rate |= h != 0.0;
                self.hd[j * nc + k] = h;
            }
        }
        self.gd_q = ColumnQuads::from_row_major(nc, nc, &self.gd);
        self.hd_q = ColumnQuads::from_row_major(nc, nc, &self.hd);
        for v in [&mut self.gd_l, &mut self.hd_l] {
            v.resize(self.gd_q.groups, [0.0; 4]);
        }
        // The columns `S^{-1} ad_k` of each dense block side by side (zero for a connector that
        // does not act on it), so the forces are applied to a block as one product.
        self.yd_blocks.clear();
        for &(st, len, _) in &self.yd_seg {
            if self.yd_blocks.iter().any(|b| b.0 == st) {
                continue;
            }
            // Row-major len x nc: entry (i, k) is row i of connector k's column.
            let mut a = vec![0.0; len * nc];
            for (k, &(r0, r1)) in self.yd_range.iter().enumerate() {
                for &(_, _, at) in self.yd_seg[r0..r1].iter().filter(|y| y.0 == st) {
                    for i in 0..len {
                        a[i * nc + k] += self.yd_val[at + i];
                    }
                }
            }
            let q = ColumnQuads::from_row_major(len, nc, &a);
            if self.yd_l.len() < q.groups {
                self.yd_l.resize(q.groups, [0.0; 4]);
            }
            self.yd_blocks.push((st, len, q));
        }
    }
}

impl RowValues {
    /// Size the DOF-long buffers for `n` DOFs.
    pub fn resize(&mut self, n: usize) {
        self.w.resize(n, 0.0);
        self.z.resize(n, 0.0);
    }
}
