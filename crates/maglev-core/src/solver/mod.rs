//! Coupled time integration: linear second-order subsystems joined by nonlinear connectors.
//!
//! The system is `M x'' + C x' + K x = f(t) - sum_j a_j(t) lambda_j`, where `M, C, K` are
//! block-diagonal (each block a *linear subsystem*: a set of modal coordinates with diagonal
//! matrices, or a small dense multibody model), and each *connector* `j` couples blocks through
//! a scalar relative coordinate
//!
//! ```text
//! r_j = r0_j + a_j(t) . x,      r_j' = a_j(t) . x' + a_j'(t) . x
//! ```
//!
//! with a force `lambda_j = law_j(r_j, r_j')` that tends to reduce `r_j`. The integrator knows
//! nothing of what the blocks or connectors stand for (a guideway, a vehicle, a magnet gap, a
//! spring).
//!
//! ## Method
//! Newmark's average-acceleration rule (trapezoidal rule, `beta = 1/4`, `gamma = 1/2`):
//! second-order accurate, unconditionally stable for linear systems, no numerical damping,
//! relative period error about `(omega dt)^2 / 12`. All blocks and connectors are advanced
//! together, implicitly: each step reduces the coupled equations to the connector forces
//! (a Schur complement of size = number of connectors), solved by Newton's method to a
//! relative force residual of [`NEWTON_TOL`]. A linear connector law converges in one iteration
//! whenever its Newton matrix is current.
//!
//! Blocks without load or connector ("inactive", such as a simply supported span that the
//! vehicle has left) are not stepped: they are brought up to date in free vibration with the
//! exact Newmark recurrence only when their state is read, so the cost of a step does not grow
//! with unloaded structures.

mod kernels;

use kernels::{ColumnQuads, Quad};
use nalgebra::{DMatrix, DVector};

/// Newmark average-acceleration constants.
pub const BETA: f64 = 0.25;
/// Newmark average-acceleration constants.
pub const GAMMA: f64 = 0.5;
/// Relative tolerance on each connector's force residual `|lambda - law(r, r')|` (plus 1e-12 N).
/// Time-step convergence studies see the integrator's own error only (observed orders 1.998 and
/// 2.003 in `tests/convergence.rs`). On the ODU run, outputs differ from those at 1e-9 by
/// 2.5e-9 m/s2 in body acceleration and 3e-12 m in the gaps, while 1e-9 costs 2.5 instead of 2.1
/// law evaluations per step.
pub const NEWTON_TOL: f64 = 1e-8;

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

/// Force law of a connector: the force `lambda` (N) tending to reduce the relative coordinate
/// `r`, as a function of `r` and its rate.
pub trait ConnectorLaw {
    /// `(lambda, d lambda / d r, d lambda / d r')`.
    fn force(&self, r: f64, rdot: f64) -> (f64, f64, f64);
}

impl<L: ConnectorLaw + ?Sized> ConnectorLaw for Box<L> {
    fn force(&self, r: f64, rdot: f64) -> (f64, f64, f64) {
        (**self).force(r, rdot)
    }
}

/// The force laws of a system's connectors, numbered from 0 (each connector names its law).
/// Any `Vec` of [`ConnectorLaw`]s is one; the solver evaluates all connectors in one call per
/// Newton iteration, so a `Vec` of one concrete law type runs without dynamic dispatch.
pub trait ConnectorLaws {
    /// Law `k` at `(r, r')`: see [`ConnectorLaw::force`].
    fn force(&self, k: usize, r: f64, rdot: f64) -> (f64, f64, f64);
    /// `(f[j], kr[j], kv[j]) = force(law[j], r[j], rdot[j])` for every connector `j`.
    fn forces(&self, law: &[usize], r: &[f64], rdot: &[f64], out: (&mut [f64], &mut [f64], &mut [f64])) {
        forces_one_by_one(self, law, r, rdot, out)
    }
}

/// [`ConnectorLaws::forces`] by one [`ConnectorLaws::force`] call per connector (the default,
/// and the fallback of faster implementations).
pub fn forces_one_by_one<L: ConnectorLaws + ?Sized>(
    laws: &L,
    law: &[usize],
    r: &[f64],
    rdot: &[f64],
    out: (&mut [f64], &mut [f64], &mut [f64]),
) {
    let (f, kr, kv) = out;
    for (j, &k) in law.iter().enumerate() {
        (f[j], kr[j], kv[j]) = laws.force(k, r[j], rdot[j]);
    }
}

impl<L: ConnectorLaw> ConnectorLaws for Vec<L> {
    fn force(&self, k: usize, r: f64, rdot: f64) -> (f64, f64, f64) {
        self[k].force(r, rdot)
    }
}

/// Linear spring-damper law `lambda = k (r - r_free) + c r'` (N; tension positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringDamper {
    /// Stiffness (N/m).
    pub k: f64,
    /// Damping (N s/m).
    pub c: f64,
    /// Value of `r` at which the spring is unloaded.
    pub r_free: f64,
}

impl ConnectorLaw for SpringDamper {
    fn force(&self, r: f64, rdot: f64) -> (f64, f64, f64) {
        (self.k * (r - self.r_free) + self.c * rdot, self.k, self.c)
    }
}

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// Newton's method on the connector forces did not converge.
    #[error("connector forces did not converge in {iterations} Newton iterations at t = {time} s (largest residual {residual} N on connector {connector})")]
    NotConverged {
        /// Simulated time (s).
        time: f64,
        /// Iterations made.
        iterations: usize,
        /// Largest force residual (N).
        residual: f64,
        /// Connector with the largest residual.
        connector: usize,
    },
    /// The Newton matrix is singular.
    #[error("singular coupled system at t = {time} s")]
    Singular {
        /// Simulated time (s).
        time: f64,
    },
    /// A state value became NaN or infinite.
    #[error("non-finite state at t = {time} s")]
    NonFinite {
        /// Simulated time (s).
        time: f64,
    },
}

#[derive(Debug, Clone)]
enum Kind {
    Modal {
        c: Vec<f64>,
        k: Vec<f64>,
        /// 1 / (1 + gamma dt c + beta dt^2 k)
        s_inv: Vec<f64>,
        /// Free-vibration one-step transition of (x, v, a) per mode.
        t1: Vec<[[f64; 3]; 3]>,
        /// The same maps reduced to `(x, v)` on free vibration's invariant set `a = -c v - k x`.
        /// (Stored as the four entry arrays `[r00, r01, r10, r11]`, so the update vectorises.)
        r1: [Vec<f64>; 4],
        rs: [Vec<f64>; 4],
    },
    Dense {
        m: DMatrix<f64>,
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
struct Block {
    offset: usize,
    len: usize,
    kind: Kind,
    active: bool,
    /// Step index up to which this block's state is valid.
    synced: u64,
    /// State is exactly zero (never loaded, or put to rest).
    at_rest: bool,
    /// Inactive and at least one free step taken since: `a = -c v - k x` holds.
    consistent: bool,
    /// `a` not yet brought up to date with `x`, `v` (see `sync_displacements`).
    a_stale: bool,
}

/// A run of coefficients `coefs[i] * x[start + i]` within one block.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    start: usize,
    len: usize,
    /// Offset of the first coefficient in the arena.
    at: usize,
}

#[derive(Debug, Clone, Copy)]
struct ConnectorEntry {
    r0: f64,
    segs: (usize, usize),
    rate_segs: (usize, usize),
    law: usize,
    /// Arena offset of this connector's first own coefficient (runs below it are shared).
    own: usize,
}

/// The connectors of the current step, set by the model before every step: rebuilt, or their
/// coefficients rewritten in place while the layout holds (no allocation once warm). A
/// connector's relative coordinate is `r = r0 + sum coef * x[dof]`, given as contiguous runs of
/// DOFs (each run inside one block).
#[derive(Debug, Default, Clone)]
pub struct Connectors {
    entries: Vec<ConnectorEntry>,
    segs: Vec<Segment>,
    rate_segs: Vec<Segment>,
    coefs: Vec<f64>,
    /// Changed (to a value never used before, by any instance) by every change of layout:
    /// connectors and their runs, not coefficients rewritten through [`Connectors::own_runs_mut`].
    version: u64,
}

/// The disjoint runs `coefs[a..a + len]` and `coefs[b..b + len]`, both mutable.
fn two_runs_mut(coefs: &mut [f64], a: usize, b: usize, len: usize) -> (&mut [f64], &mut [f64]) {
    if a < b {
        let (lo, hi) = coefs.split_at_mut(b);
        (&mut lo[a..a + len], &mut hi[..len])
    } else {
        let (lo, hi) = coefs.split_at_mut(a);
        (&mut hi[..len], &mut lo[b..b + len])
    }
}

/// A [`Connectors`] layout version never handed out before.
fn next_version() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl Connectors {
    fn touch(&mut self) {
        self.version = next_version();
    }
    /// Remove all connectors.
    pub fn clear(&mut self) {
        self.touch();
        self.entries.clear();
        self.segs.clear();
        self.rate_segs.clear();
        self.coefs.clear();
    }
    /// Number of connectors.
    pub fn len(&self) -> usize {
        self.entries.len()
    }
    /// True if there are no connectors.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
    /// Start a connector with offset `r0` and law index `law`; then add its terms.
    pub fn begin(&mut self, r0: f64, law: usize) {
        self.touch();
        let (s, r) = (self.segs.len(), self.rate_segs.len());
        self.entries.push(ConnectorEntry {
            r0,
            segs: (s, s),
            rate_segs: (r, r),
            law,
            own: self.coefs.len(),
        });
    }
    /// Add `coef * x[dof]` to the current connector's `r`.
    pub fn term(&mut self, dof: usize, coef: f64) {
        self.terms(dof, coef, &[1.0]);
    }
    /// Add `scale * coefs[i] * x[start + i]` to the current connector's `r`; the DOFs must lie
    /// in one block. Runs with the same start and length are accumulated.
    pub fn terms(&mut self, start: usize, scale: f64, coefs: &[f64]) {
        self.push(false, start, scale, coefs);
    }
    /// Add `scale * coefs[i] * x[start + i]` to the current connector's rate only (the
    /// `a'(t) . x` part of `r'`).
    pub fn rate_terms(&mut self, start: usize, scale: f64, coefs: &[f64]) {
        self.push(true, start, scale, coefs);
    }
    /// The current connector's runs of coefficients on `x[start..start + len]`, for `r` and
    /// for the rate only (created as zeros if new), to be filled or added to in place; the DOFs
    /// must lie in one block.
    pub fn runs_mut(&mut self, start: usize, len: usize) -> (&mut [f64], &mut [f64]) {
        let a = self.run_at(false, start, len);
        let b = self.run_at(true, start, len);
        two_runs_mut(&mut self.coefs, a, b, len)
    }
    /// Connector `j`'s own runs of coefficients on `x[start..start + len]`, for `r` and for the
    /// rate, to be rewritten in place (the layout is kept); `None` if it has no such own runs
    /// (then rebuild the connectors).
    pub fn own_runs_mut(&mut self, j: usize, start: usize, len: usize) -> Option<(&mut [f64], &mut [f64])> {
        let e = self.entries.get(j)?;
        let find = |segs: &[Segment], (a, b): (usize, usize)| {
            segs[a..b]
                .iter()
                .find(|sg| sg.start == start && sg.len == len && sg.at >= e.own)
                .map(|sg| sg.at)
        };
        let a = find(&self.segs, e.segs)?;
        let b = find(&self.rate_segs, e.rate_segs)?;
        Some(two_runs_mut(&mut self.coefs, a, b, len))
    }
    /// Give the current connector connector `k`'s runs (for `r` and for the rate) on
    /// `x[start..start + len]`, by reference: for connectors known to share coefficients (two
    /// magnets side by side over the same beam). The integrator then treats them as one row.
    pub fn share(&mut self, k: usize, start: usize, len: usize) {
        self.touch();
        for rate in [false, true] {
            let (a, b) = if rate {
                self.entries[k].rate_segs
            } else {
                self.entries[k].segs
            };
            let segs = if rate { &self.rate_segs } else { &self.segs };
            let Some(sg) = segs[a..b]
                .iter()
                .find(|sg| sg.start == start && sg.len == len)
                .copied()
            else {
                continue;
            };
            let e = self.entries.last_mut().expect("begin() first");
            let (range, segs) = if rate {
                (&mut e.rate_segs, &mut self.rate_segs)
            } else {
                (&mut e.segs, &mut self.segs)
            };
            if !segs[range.0..range.1]
                .iter()
                .any(|s| s.start == start && s.len == len)
            {
                segs.push(sg);
                range.1 = segs.len();
            }
        }
    }
    /// Arena offset of the current connector's own run on `x[start..start + len]`, created as
    /// zeros if new (a shared run is copied first).
    fn run_at(&mut self, rate: bool, start: usize, len: usize) -> usize {
        let e = self.entries.last_mut().expect("begin() first");
        let own = e.own;
        let (range, segs) = if rate {
            (&mut e.rate_segs, &mut self.rate_segs)
        } else {
            (&mut e.segs, &mut self.segs)
        };
        match segs[range.0..range.1]
            .iter_mut()
            .find(|sg| sg.start == start && sg.len == len)
        {
            Some(sg) if sg.at >= own => sg.at,
            Some(sg) => {
                self.version = next_version();
                let at = self.coefs.len();
                self.coefs.extend_from_within(sg.at..sg.at + len);
                sg.at = at;
                at
            }
            None => {
                self.version = next_version();
                let at = self.coefs.len();
                self.coefs.resize(at + len, 0.0);
                segs.push(Segment { start, len, at });
                range.1 = segs.len();
                at
            }
        }
    }
    fn push(&mut self, rate: bool, start: usize, scale: f64, coefs: &[f64]) {
        let at = self.run_at(rate, start, coefs.len());
        for (c, v) in self.coefs[at..at + coefs.len()].iter_mut().zip(coefs) {
            *c += scale * v;
        }
    }
    fn segs_of(&self, j: usize) -> &[Segment] {
        let (a, b) = self.entries[j].segs;
        &self.segs[a..b]
    }
    fn rate_segs_of(&self, j: usize) -> &[Segment] {
        let (a, b) = self.entries[j].rate_segs;
        &self.rate_segs[a..b]
    }
    /// `(dof, coef)` of every term of connector `j`'s `r`.
    fn terms_of(&self, j: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.segs_of(j).iter().flat_map(move |s| {
            self.coefs(s)
                .iter()
                .enumerate()
                .map(move |(i, c)| (s.start + i, *c))
        })
    }
    /// `(dof, coef)` of every rate-only term of connector `j`.
    fn rate_terms_of(&self, j: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.rate_segs_of(j).iter().flat_map(move |s| {
            self.coefs(s)
                .iter()
                .enumerate()
                .map(move |(i, c)| (s.start + i, *c))
        })
    }
    fn coefs(&self, s: &Segment) -> &[f64] {
        &self.coefs[s.at..s.at + s.len]
    }
    /// `r0 + a . x` and the rate `a . v + adot . x` of connector `j`.
    fn evaluate(&self, j: usize, x: &[f64], v: &[f64]) -> (f64, f64) {
        let mut r = self.entries[j].r0;
        let mut rd = 0.0;
        for s in self.segs_of(j) {
            r += dot(self.coefs(s), &x[s.start..s.start + s.len]);
            rd += dot(self.coefs(s), &v[s.start..s.start + s.len]);
        }
        for s in self.rate_segs_of(j) {
            rd += dot(self.coefs(s), &x[s.start..s.start + s.len]);
        }
        (r, rd)
    }
}

/// `(x, v) <- R (x, v)` mode by mode, `R` the 2 x 2 free-vibration maps `r` (`[r00, r01, r10,
/// r11]`, one entry per mode). The slices arrive as arguments, so the compiler knows they do not
/// overlap and vectorises without run-time overlap checks.
#[inline(always)]
fn free_map(r: &[Vec<f64>; 4], x: &mut [f64], v: &mut [f64]) {
    let len = x.len().min(v.len());
    let (x, v) = (&mut x[..len], &mut v[..len]);
    let (r00, r01, r10, r11) = (&r[0][..len], &r[1][..len], &r[2][..len], &r[3][..len]);
    for i in 0..len {
        let (xi, vi) = (x[i], v[i]);
        x[i] = r00[i] * xi + r01[i] * vi;
        v[i] = r10[i] * xi + r11[i] * vi;
    }
}

/// Dot product with four accumulators (vectorises; fixed order, so deterministic).
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let ca = a.chunks_exact(4);
    let cb = b.chunks_exact(4);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// `y += alpha x`.
#[inline(always)]
fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &mut y[..n]);
    for i in 0..n {
        y[i] += alpha * x[i];
    }
}

/// `(a . x, a . y)` in one pass, four accumulators each (the order of [`dot`]).
#[inline(always)]
fn dot2(a: &[f64], x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = a.len().min(x.len()).min(y.len());
    let (a, x, y) = (&a[..n], &x[..n], &y[..n]);
    let mut p = [0.0; 4];
    let mut q = [0.0; 4];
    let (ca, cx, cy) = (a.chunks_exact(4), x.chunks_exact(4), y.chunks_exact(4));
    let (ra, rx, ry) = (ca.remainder(), cx.remainder(), cy.remainder());
    for ((a, x), y) in ca.zip(cx).zip(cy) {
        for k in 0..4 {
            p[k] += a[k] * x[k];
            q[k] += a[k] * y[k];
        }
    }
    let (mut s, mut t) = ((p[0] + p[2]) + (p[1] + p[3]), (q[0] + q[2]) + (q[1] + q[3]));
    for ((a, x), y) in ra.iter().zip(rx).zip(ry) {
        s += a * x;
        t += a * y;
    }
    (s, t)
}

/// `sum coefs[i] * y[i]` over the overlap of a coefficient run and a y run.
#[inline(always)]
fn overlap_dot(c: &[f64], cs: usize, y: &[f64], ys: usize) -> f64 {
    let lo = cs.max(ys);
    let hi = (cs + c.len()).min(ys + y.len());
    if lo >= hi {
        return 0.0;
    }
    dot(&c[lo - cs..hi - cs], &y[lo - ys..hi - ys])
}

/// Displacements (x), velocities (v) and accelerations (a) of all DOFs.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Displacements.
    pub x: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
}

/// The coupled system and its Newmark integrator.
pub struct CoupledSystem {
    blocks: Vec<Block>,
    /// Indices of the active blocks (rebuilt when `active_dirty`).
    active_blocks: Vec<usize>,
    active_dirty: bool,
    block_of: Vec<usize>,
    /// Current state (valid for active blocks; call [`CoupledSystem::sync`] before reading
    /// inactive ones).
    pub state: State,
    /// External force at the end of the step being taken, set by the model before each step.
    pub f_ext: Vec<f64>,
    /// Connectors of the step being taken.
    pub connectors: Connectors,
    laws: Box<dyn ConnectorLaws>,
    /// Connector forces of the last step (N), in connector order.
    pub lambda: Vec<f64>,
    /// Connector relative coordinates `r` of the last step.
    pub r: Vec<f64>,
    /// Connector rates `r'` of the last step.
    pub rdot: Vec<f64>,
    dt: f64,
    step: u64,
    stride: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Newton iterations in the last step.
    pub last_iterations: usize,
    scratch: Scratch,
}

/// A connector's layout: its ranges of value runs and of rate runs, and its law.
type EntryLayout = ((usize, usize), (usize, usize), usize);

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

#[derive(Default)]
struct Scratch {
    xt: Vec<f64>,
    vt: Vec<f64>,
    a0: Vec<f64>,
    /// `S^{-1} c_s` of every modal row, concatenated, and where each row's starts.
    y_val: Vec<f64>,
    y_at: Vec<usize>,
    /// Row by row, `c_r . S^{-1} c_s` and `crate_q . S^{-1} c_s` at the last forming of the
    /// Newton matrix (see [`condense`]).
    gm: Vec<f64>,
    hm: Vec<f64>,
    xp: Vec<f64>,
    vp: Vec<f64>,
    rhat: Vec<f64>,
    rdhat: Vec<f64>,
    res: Vec<f64>,
    /// Each connector's law (of the current layout), and the laws' forces, stiffnesses and
    /// dampings at the current iterate.
    law_of: Vec<usize>,
    f: Vec<f64>,
    kr: Vec<f64>,
    kv: Vec<f64>,
    /// Connector layout of the last step (its version, runs and each connector's range of them).
    seen_version: u64,
    seen_segs: Vec<Segment>,
    seen_rate_segs: Vec<Segment>,
    seen_ranges: Vec<EntryLayout>,
    /// Modal DOF ranges the connectors act on.
    touched: Vec<(usize, usize)>,
    /// Distinct coefficient runs on modal blocks (start, len, arena offset), for `r` and for
    /// the rate: connectors that share a run (see [`Connectors::share`]) use one row.
    rows: Vec<(usize, usize, usize)>,
    rate_rows: Vec<(usize, usize, usize)>,
    /// Each connector's rows, as ranges into `row_list` / `rate_row_list`.
    row_list: Vec<usize>,
    rate_row_list: Vec<usize>,
    conn_rows: Vec<(usize, usize)>,
    conn_rate_rows: Vec<(usize, usize)>,
    /// Each connector's runs on dense blocks (indices into `Connectors::segs` / `rate_segs`).
    dense_list: Vec<usize>,
    dense_rate_list: Vec<usize>,
    conn_dense: Vec<(usize, usize)>,
    conn_dense_rate: Vec<(usize, usize)>,
    /// Every connector's direct indices when all have the common shape, else empty.
    simple: Vec<Simple>,
    /// Per row: `c . xp`, `c . vp` (value rows), `c . xp` (rate rows) this step.
    row_x: Vec<f64>,
    row_v: Vec<f64>,
    rate_row_x: Vec<f64>,
    /// Per row: the summed force `mu` of its connectors, and `c . z` (see [`compliance`]).
    mu: Vec<f64>,
    row_g: Vec<f64>,
    rate_row_h: Vec<f64>,
    /// Each modal row's connectors (ranges into `row_conn_list`), for the row forces.
    row_conns: Vec<(usize, usize)>,
    row_conn_list: Vec<usize>,
    /// Coefficients of the runs on dense blocks, as last seen (their Schur part is kept while
    /// they stay the same).
    dense_coefs: Vec<f64>,
    /// Where those coefficients are in the arena, value runs then rate runs, entry by entry:
    /// what `dense_coefs` is a copy of.
    dense_index: Vec<usize>,
    /// `gd`, `hd`, `yd_*` hold the dense Schur part of `dense_coefs` under the current layout.
    dense_valid: bool,
    /// Dense part of the Schur complement: `Gd_jk = ad_j . S^{-1} ad_k`, `Hd_jk = addot_j . S^{-1} ad_k`,
    /// and the columns `S^{-1} ad_k` as runs (start, len, offset into `yd_val`) per connector.
    gd: Vec<f64>,
    hd: Vec<f64>,
    /// `gd`, `hd` by columns of quads, and their products with the trial forces.
    gd_q: ColumnQuads,
    hd_q: ColumnQuads,
    gd_l: Vec<Quad>,
    hd_l: Vec<Quad>,
    /// Per dense block acted on (offset, length), the connectors' columns `S^{-1} ad_k` on it
    /// side by side, by quads; and scratch for their product with the forces.
    yd_blocks: Vec<(usize, usize, ColumnQuads)>,
    yd_l: Vec<Quad>,
    dense_rate: bool,
    yd_seg: Vec<(usize, usize, usize)>,
    yd_val: Vec<f64>,
    yd_range: Vec<(usize, usize)>,
    /// `A^T lambda` and `z = S^{-1} A^T lambda` on the modal touched ranges.
    w: Vec<f64>,
    z: Vec<f64>,
    /// The inverse of the Newton matrix for the current layout (row-major), if formed.
    jinv: Option<ColumnQuads>,
    /// `jinv res` of the current update.
    step_l: Vec<Quad>,
    /// Connector forces of the step before the last, and of the one before that.
    lambda_prev: Vec<f64>,
    lambda_prev2: Vec<f64>,
    /// Newton's iterates of `lambda`, `r`, `rdot` (swapped in when a step converges).
    trial_lambda: Vec<f64>,
    trial_r: Vec<f64>,
    trial_rdot: Vec<f64>,
}

impl CoupledSystem {
    /// Build the system from its blocks; `dt` is the time step (s) and `stride` the number of
    /// steps between reads of inactive blocks (the output stride), used to precompute their
    /// free-vibration transition.
    pub fn new(blocks: Vec<BlockSpec>, laws: impl ConnectorLaws + 'static, dt: f64, stride: u64) -> Self {
        let mut out = Vec::with_capacity(blocks.len());
        let mut offset = 0;
        let mut block_of = Vec::new();
        for (bi, b) in blocks.into_iter().enumerate() {
            let len = b.len();
            block_of.extend(std::iter::repeat_n(bi, len));
            let kind = match b {
                BlockSpec::Modal { omega, zeta } => {
                    let c: Vec<f64> = omega.iter().map(|w| 2.0 * zeta * w).collect();
                    let k: Vec<f64> = omega.iter().map(|w| w * w).collect();
                    let s_inv: Vec<f64> = c
                        .iter()
                        .zip(&k)
                        .map(|(c, k)| 1.0 / (1.0 + GAMMA * dt * c + BETA * dt * dt * k))
                        .collect();
                    let t1: Vec<[[f64; 3]; 3]> = c
                        .iter()
                        .zip(&k)
                        .map(|(&c, &k)| free_transition(c, k, dt))
                        .collect();
                    let ts: Vec<[[f64; 3]; 3]> = t1.iter().map(|t| mat_pow(t, stride.max(1))).collect();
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
                BlockSpec::Dense { m, c, k } => {
                    let s = &m + &c * (GAMMA * dt) + &k * (BETA * dt * dt);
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
            };
            out.push(Block {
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
        let n = offset;
        Self {
            blocks: out,
            active_blocks: Vec::new(),
            active_dirty: true,
            block_of,
            state: State {
                x: vec![0.0; n],
                v: vec![0.0; n],
                a: vec![0.0; n],
            },
            f_ext: vec![0.0; n],
            connectors: Connectors::default(),
            laws: Box::new(laws),
            lambda: Vec::new(),
            r: Vec::new(),
            rdot: Vec::new(),
            dt,
            step: 0,
            stride: stride.max(1),
            time: 0.0,
            last_iterations: 0,
            scratch: Scratch {
                xp: vec![0.0; n],
                vp: vec![0.0; n],
                ..Default::default()
            },
        }
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.state.x.len()
    }
    /// Offset of block `b`'s first DOF in the global vectors.
    pub fn block_offset(&self, b: usize) -> usize {
        self.blocks[b].offset
    }
    /// Time step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Mark block `b` active (stepped with loads and connectors) or inactive (free vibration,
    /// no force may act on it). Activating a block brings it up to date first.
    pub fn set_active(&mut self, b: usize, active: bool) {
        self.active_dirty |= self.blocks[b].active != active;
        if active && !self.blocks[b].active {
            self.sync_block(b);
        }
        if !active && self.blocks[b].active {
            let blk = &mut self.blocks[b];
            blk.synced = self.step;
            blk.consistent = false;
            let r = blk.offset..blk.offset + blk.len;
            let st = &self.state;
            blk.at_rest = [&st.x, &st.v, &st.a]
                .iter()
                .all(|v| v[r.clone()].iter().all(|&x| x == 0.0));
        }
        self.blocks[b].active = active;
    }

    /// Set inactive block `b` to rest (state exactly zero; it costs nothing until loaded again):
    /// for a model that knows the block's free vibration has become negligible.
    pub fn put_to_rest(&mut self, b: usize) {
        let blk = &mut self.blocks[b];
        if blk.active {
            return;
        }
        blk.at_rest = true;
        blk.a_stale = false;
        let r = blk.offset..blk.offset + blk.len;
        for v in [&mut self.state.x, &mut self.state.v, &mut self.state.a] {
            v[r.clone()].iter_mut().for_each(|x| *x = 0.0);
        }
    }

    /// Whether block `b` is inactive and exactly at rest.
    pub fn is_at_rest(&self, b: usize) -> bool {
        !self.blocks[b].active && self.blocks[b].at_rest
    }

    /// Whether block `b` is active.
    pub fn is_active(&self, b: usize) -> bool {
        self.blocks[b].active
    }

    /// Bring every inactive block's state up to the current step.
    pub fn sync(&mut self) {
        self.sync_all(true);
    }

    /// Like [`CoupledSystem::sync`] for displacements and velocities only: the accelerations of
    /// blocks in free vibration (`a = -c v - k x`) are filled in at the next full sync. For
    /// output that reads displacements.
    pub fn sync_displacements(&mut self) {
        self.sync_all(false);
    }

    fn sync_all(&mut self, with_a: bool) {
        for b in 0..self.blocks.len() {
            // A block at rest has nothing to bring up to date (a long route's many spans).
            let blk = &mut self.blocks[b];
            if !blk.active && blk.at_rest {
                blk.synced = self.step;
                continue;
            }
            self.advance(b, with_a);
        }
    }

    /// Bring inactive block `b` up to the current step (free vibration, exact Newmark
    /// recurrence).
    pub fn sync_block(&mut self, b: usize) {
        self.advance(b, true);
    }

    fn advance(&mut self, b: usize, with_a: bool) {
        let step = self.step;
        let stride = self.stride;
        let blk = &mut self.blocks[b];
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
        let x = &mut self.state.x[o..o + len];
        let v = &mut self.state.v[o..o + len];
        let a = &mut self.state.a[o..o + len];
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
            free_map(r, x, v);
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

    /// Take one step of `dt`: `f_ext` and `connectors` must describe time `time + dt`.
    ///
    /// On x86-64 CPUs with AVX2 the step runs as code compiled for it (four-wide vectors instead
    /// of two). The results are the same bit for bit: no operation is fused into a multiply-add
    /// or reordered (tested).
    pub fn step(&mut self) -> Result<(), StepError> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.step_avx2() };
        }
        self.step_portable()
    }

    /// [`CoupledSystem::step`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn step_avx2(&mut self) -> Result<(), StepError> {
        self.step_portable()
    }

    #[inline(always)]
    fn step_portable(&mut self) -> Result<(), StepError> {
        let t_new = self.time + self.dt;
        self.predict();
        if self.connectors.is_empty() {
            self.lambda.clear();
            self.r.clear();
            self.rdot.clear();
        } else {
            self.solve_connectors(t_new)?;
        }
        self.correct(t_new)
    }

    fn refresh_active_list(&mut self) {
        if self.active_dirty {
            self.active_blocks.clear();
            self.active_blocks
                .extend((0..self.blocks.len()).filter(|&b| self.blocks[b].active));
            self.active_dirty = false;
        }
    }

    /// Newmark predictors `x~`, `v~` of the active blocks and their accelerations `a0` with
    /// the connector forces left out.
    #[inline(always)]
    fn predict(&mut self) {
        self.refresh_active_list();
        let dt = self.dt;
        let n = self.n_dofs();
        let sc = &mut self.scratch;
        sc.xt.resize(n, 0.0);
        sc.vt.resize(n, 0.0);
        sc.a0.resize(n, 0.0);
        let (x, v, a) = (&self.state.x, &self.state.v, &self.state.a);
        // Predictors and the connector-free accelerations a0, block by block.
        for &b in &self.active_blocks {
            let blk = &mut self.blocks[b];
            if !blk.active {
                continue;
            }
            blk.at_rest = false;
            let (o, len) = (blk.offset, blk.len);
            let (xt, vt) = (&mut sc.xt[o..o + len], &mut sc.vt[o..o + len]);
            let c1 = (0.5 - BETA) * dt * dt;
            let c2 = (1.0 - GAMMA) * dt;
            let (x, v, a) = (&x[o..o + len], &v[o..o + len], &a[o..o + len]);
            for i in 0..len {
                xt[i] = x[i] + dt * v[i] + c1 * a[i];
                vt[i] = v[i] + c2 * a[i];
            }
            let a0 = &mut sc.a0[o..o + len];
            let f = &self.f_ext[o..o + len];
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

    /// Connector forces of the step by Newton's method, and `a0` corrected by them. On failure
    /// `lambda`, `r` and `rdot` keep their values of the last step that converged: Newton
    /// iterates in scratch buffers that replace them (by swapping) only on success.
    #[inline(always)]
    fn solve_connectors(&mut self, t_new: f64) -> Result<(), StepError> {
        let sc = &mut self.scratch;
        let mut trial = [
            std::mem::take(&mut sc.trial_lambda),
            std::mem::take(&mut sc.trial_r),
            std::mem::take(&mut sc.trial_rdot),
        ];
        let res = self.newton(t_new, &mut trial);
        let sc = &mut self.scratch;
        let [mut lambda, mut r, mut rdot] = trial;
        if res.is_ok() {
            // History of the forces: (prev2, prev, lambda) <- (prev, lambda, new), by swaps.
            std::mem::swap(&mut sc.lambda_prev2, &mut sc.lambda_prev);
            std::mem::swap(&mut sc.lambda_prev, &mut self.lambda);
            std::mem::swap(&mut self.lambda, &mut lambda);
            std::mem::swap(&mut self.r, &mut r);
            std::mem::swap(&mut self.rdot, &mut rdot);
        }
        (sc.trial_lambda, sc.trial_r, sc.trial_rdot) = (lambda, r, rdot);
        res
    }

    #[inline(always)]
    fn newton(&mut self, t_new: f64, trial: &mut [Vec<f64>; 3]) -> Result<(), StepError> {
        let dt = self.dt;
        let n = self.n_dofs();
        let nc = self.connectors.len();
        let sc = &mut self.scratch;
        let bdt2 = BETA * dt * dt;
        let gdt = GAMMA * dt;
        let conn = &self.connectors;
        // The Jacobian of the connector equations is kept from step to step while the
        // connectors touch the same DOF runs; it only steers Newton's method (the residual
        // is always exact), and is refreshed whenever convergence slows.
        let same_layout = conn.version == sc.seen_version
            || (conn.segs == sc.seen_segs
                && conn.rate_segs == sc.seen_rate_segs
                && conn.entries.len() == sc.seen_ranges.len()
                && conn
                    .entries
                    .iter()
                    .zip(&sc.seen_ranges)
                    .all(|(e, r)| (e.segs, e.rate_segs, e.law) == *r));
        sc.seen_version = conn.version;
        if !same_layout {
            sc.seen_segs.clone_from(&conn.segs);
            sc.seen_rate_segs.clone_from(&conn.rate_segs);
            sc.seen_ranges.clear();
            sc.seen_ranges
                .extend(conn.entries.iter().map(|e| (e.segs, e.rate_segs, e.law)));
            sc.jinv = None;
            analyse_layout(&self.blocks, &self.block_of, conn, sc);
            sc.dense_valid = false;
        }
        // The dense part of the Schur complement is kept while its coefficients stay the same
        // (compared in one pass over their arena indices).
        let same_dense = sc.dense_valid
            && sc
                .dense_index
                .iter()
                .zip(&sc.dense_coefs)
                .fold(true, |same, (&i, &c)| same & (conn.coefs[i] == c));
        if !same_dense {
            sc.dense_coefs.clear();
            sc.dense_coefs
                .extend(sc.dense_index.iter().map(|&i| conn.coefs[i]));
            dense_schur(&self.blocks, &self.block_of, conn, sc);
            sc.dense_valid = true;
        }
        // Predicted r and r' with connector forces zero.
        for blk in self.active_blocks.iter().map(|&b| &self.blocks[b]) {
            let r = blk.offset..blk.offset + blk.len;
            let (xp, vp) = (&mut sc.xp[r.clone()], &mut sc.vp[r.clone()]);
            let (xt, vt, a0) = (&sc.xt[r.clone()], &sc.vt[r.clone()], &sc.a0[r]);
            for i in 0..xp.len() {
                xp[i] = xt[i] + bdt2 * a0[i];
                vp[i] = vt[i] + gdt * a0[i];
            }
        }
        predicted_gaps(conn, sc);
        // Newton on lambda, from the forces extrapolated quadratically from the last three
        // steps (the last step's forces until there are three).
        if self.lambda.len() != nc {
            self.lambda = vec![0.0; nc];
        }
        if sc.lambda_prev.len() != nc {
            sc.lambda_prev.clone_from(&self.lambda);
        }
        if sc.lambda_prev2.len() != nc {
            sc.lambda_prev2.clone_from(&sc.lambda_prev);
        }
        let [lambda, r, rdot] = trial;
        lambda.resize(nc, 0.0);
        for (((l, &now), &p), &q) in lambda
            .iter_mut()
            .zip(&self.lambda)
            .zip(&sc.lambda_prev)
            .zip(&sc.lambda_prev2)
        {
            *l = 3.0 * now - 3.0 * p + q;
        }
        r.resize(nc, 0.0);
        rdot.resize(nc, 0.0);
        sc.res.resize(nc, 0.0);
        sc.kr.resize(nc, 0.0);
        sc.kv.resize(nc, 0.0);
        sc.f.resize(nc, 0.0);
        sc.w.resize(n, 0.0);
        sc.z.resize(n, 0.0);
        let mut it = 0;
        let mut fresh = false;
        loop {
            // z = S^{-1} A^T lambda: the accelerations the connector forces take away.
            compliance(&self.blocks, &self.block_of, conn, lambda, sc);

            // Three passes (coordinates, laws, residuals), so the first and last vectorise.
            for j in 0..nc {
                let (g, h) = linear_response(j, sc);
                r[j] = sc.rhat[j] - bdt2 * g;
                rdot[j] = sc.rdhat[j] - gdt * g - bdt2 * h;
            }
            let out = (&mut sc.f[..], &mut sc.kr[..], &mut sc.kv[..]);
            self.laws.forces(&sc.law_of, r, rdot, out);
            let mut worst = (0.0, 0);
            for j in 0..nc {
                let (f, l) = (sc.f[j], lambda[j]);
                sc.res[j] = l - f;
                let tol = NEWTON_TOL * f.abs().max(l.abs()) + 1e-12;
                let ratio = sc.res[j].abs() / tol;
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
            if it >= 30 {
                return Err(StepError::NotConverged {
                    time: t_new,
                    iterations: it,
                    residual: sc.res[worst.1].abs(),
                    connector: worst.1,
                });
            }
            // The Newton matrix only steers the iteration (the residual is always exact): its
            // inverse is kept from step to step while the layout holds, and formed afresh at the
            // current iterate whenever a step needs more than two updates.
            if sc.jinv.is_none() || (it >= 2 && !fresh) {
                condense(&self.blocks, &self.block_of, conn, sc);
                let Some(inv) = newton_matrix(nc, dt, sc).try_inverse() else {
                    sc.jinv = None;
                    return Err(StepError::Singular { time: t_new });
                };
                // By column quads, for one product per update.
                let q = ColumnQuads::from_row_major(nc, nc, &row_major(&inv));
                sc.step_l.resize(q.groups, [0.0; 4]);
                sc.jinv = Some(q);
                fresh = true;
            }
            if let Some(jinv) = &sc.jinv {
                jinv.mul_into(&sc.res, &mut sc.step_l);
            }
            for (l, s) in lambda.iter_mut().zip(sc.step_l.as_flattened()) {
                *l -= s;
            }
            it += 1;
        }
        self.last_iterations = it;
        apply_forces(lambda, sc);
        Ok(())
    }

    /// Newmark correctors: the new state of the active blocks from `a0`.
    #[inline(always)]
    fn correct(&mut self, t_new: f64) -> Result<(), StepError> {
        let bdt2 = BETA * self.dt * self.dt;
        let gdt = GAMMA * self.dt;
        let sc = &self.scratch;
        let st = &mut self.state;
        let mut finite = true;
        for blk in self.active_blocks.iter().map(|&b| &self.blocks[b]) {
            if !blk.active {
                continue;
            }
            let r = blk.offset..blk.offset + blk.len;
            let (a0, xt, vt) = (&sc.a0[r.clone()], &sc.xt[r.clone()], &sc.vt[r.clone()]);
            let (a, x, v) = (&mut st.a[r.clone()], &mut st.x[r.clone()], &mut st.v[r]);
            // NaN or infinity anywhere makes some `x + v` non-finite; the flags are combined
            // without a running sum, so the loop vectorises.
            let mut ok = true;
            for i in 0..a0.len() {
                a[i] = a0[i];
                x[i] = xt[i] + bdt2 * a0[i];
                v[i] = vt[i] + gdt * a0[i];
                ok &= (x[i] + v[i]).is_finite();
            }
            finite &= ok;
        }
        self.step += 1;
        self.time = t_new;
        if !finite {
            return Err(StepError::NonFinite { time: t_new });
        }
        Ok(())
    }

    /// Put the active blocks in static equilibrium under `f_ext` and the connectors (velocities
    /// zero, `r' = a'(t) . x`), by Newton's method on all active DOFs; accelerations are then
    /// set from the equations of motion (zero to round-off).
    pub fn solve_static(&mut self) -> Result<(), StepError> {
        let act: Vec<usize> = (0..self.n_dofs())
            .filter(|&i| self.blocks[self.block_of[i]].active)
            .collect();
        let na = act.len();
        let mut pos = vec![usize::MAX; self.n_dofs()];
        for (p, &i) in act.iter().enumerate() {
            pos[i] = p;
        }
        let mut kmat = DMatrix::zeros(na, na);
        for blk in self.blocks.iter().filter(|b| b.active) {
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
        let nc = self.connectors.len();
        self.lambda = vec![0.0; nc];
        self.r = vec![0.0; nc];
        self.rdot = vec![0.0; nc];
        for v in &mut self.state.v {
            *v = 0.0;
        }
        if na == 0 {
            // Nothing to balance (e.g. moving forces all off the guideway).
            self.set_accelerations_from_equilibrium();
            return Ok(());
        }
        for it in 0..50 {
            // Residual f - K x - A lambda(x).
            let xa = DVector::from_iterator(na, act.iter().map(|&i| self.state.x[i]));
            let fa = DVector::from_iterator(na, act.iter().map(|&i| self.f_ext[i]));
            let mut res = fa - &kmat * xa;
            let mut jac = kmat.clone();
            for j in 0..nc {
                let e = self.connectors.entries[j];
                // Velocities are zero: r' = a'(t) . x.
                let (r, rd) = self.connectors.evaluate(j, &self.state.x, &self.state.v);
                let (f, kr, kv) = self.laws.force(e.law, r, rd);
                self.lambda[j] = f;
                self.r[j] = r;
                self.rdot[j] = rd;
                for (da, ca) in self.connectors.terms_of(j) {
                    let pa = pos[da];
                    if pa == usize::MAX {
                        continue;
                    }
                    res[pa] -= ca * f;
                    for (db, cb) in self.connectors.terms_of(j) {
                        let pb = pos[db];
                        if pb != usize::MAX {
                            jac[(pa, pb)] += ca * kr * cb;
                        }
                    }
                    for (db, cb) in self.connectors.rate_terms_of(j) {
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
                .chain(self.lambda.iter())
                .fold(1e-12f64, |m, v| m.max(v.abs()));
            if scale <= 1e-12 * fscale && it > 0 {
                break;
            }
            let Some(dx) = jac.lu().solve(&res) else {
                return Err(StepError::Singular { time: self.time });
            };
            for (p, &i) in act.iter().enumerate() {
                self.state.x[i] += dx[p];
            }
            if !dx.iter().all(|v| v.is_finite()) {
                return Err(StepError::NonFinite { time: self.time });
            }
            if it == 49 {
                return Err(StepError::NotConverged {
                    time: self.time,
                    iterations: it,
                    residual: scale,
                    connector: 0,
                });
            }
        }
        self.set_accelerations_from_equilibrium();
        Ok(())
    }

    /// Set accelerations of active blocks from `M a = f - C v - K x - A lambda` at the current
    /// state, with `lambda` from the current connector laws.
    pub fn set_accelerations_from_equilibrium(&mut self) {
        let mut rhs = self.f_ext.clone();
        let nc = self.connectors.len();
        self.lambda.resize(nc, 0.0);
        self.r.resize(nc, 0.0);
        self.rdot.resize(nc, 0.0);
        for j in 0..nc {
            let e = self.connectors.entries[j];
            let (r, rd) = self.connectors.evaluate(j, &self.state.x, &self.state.v);
            let (f, _, _) = self.laws.force(e.law, r, rd);
            self.lambda[j] = f;
            self.r[j] = r;
            self.rdot[j] = rd;
            for (d, c) in self.connectors.terms_of(j) {
                rhs[d] -= c * f;
            }
        }
        for blk in self.blocks.iter().filter(|b| b.active) {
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

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let (r, c) = m.shape();
    let mut v = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// Newmark one-step map of `(x, v, a)` for a unit-mass SDOF with damping `c` and stiffness
/// `k` under zero force.
fn free_transition(c: f64, k: f64, dt: f64) -> [[f64; 3]; 3] {
    let s = 1.0 + GAMMA * dt * c + BETA * dt * dt * k;
    // a1 = -(c vt + k xt)/s with xt = x + dt v + (1/2-b)dt^2 a, vt = v + (1-g) dt a
    let xt = [1.0, dt, (0.5 - BETA) * dt * dt];
    let vt = [0.0, 1.0, (1.0 - GAMMA) * dt];
    let mut a1 = [0.0; 3];
    for i in 0..3 {
        a1[i] = -(c * vt[i] + k * xt[i]) / s;
    }
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        t[0][i] = xt[i] + BETA * dt * dt * a1[i];
        t[1][i] = vt[i] + GAMMA * dt * a1[i];
        t[2][i] = a1[i];
    }
    t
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

/// Sort the connectors' runs into modal rows (distinct runs) and dense runs, and find the
/// modal DOF ranges touched.
fn analyse_layout(blocks: &[Block], block_of: &[usize], conn: &Connectors, sc: &mut Scratch) {
    let modal = |st: usize| matches!(blocks[block_of[st]].kind, Kind::Modal { .. });
    fn row_of(rows: &mut Vec<(usize, usize, usize)>, sg: &Segment) -> usize {
        let key = (sg.start, sg.len, sg.at);
        rows.iter().position(|r| *r == key).unwrap_or_else(|| {
            rows.push(key);
            rows.len() - 1
        })
    }
    for v in [&mut sc.rows, &mut sc.rate_rows] {
        v.clear();
    }
    for v in [
        &mut sc.row_list,
        &mut sc.rate_row_list,
        &mut sc.dense_list,
        &mut sc.dense_rate_list,
    ] {
        v.clear();
    }
    for v in [
        &mut sc.conn_rows,
        &mut sc.conn_rate_rows,
        &mut sc.conn_dense,
        &mut sc.conn_dense_rate,
    ] {
        v.clear();
    }
    for e in &conn.entries {
        let (r0, d0) = (sc.row_list.len(), sc.dense_list.len());
        for i in e.segs.0..e.segs.1 {
            let sg = &conn.segs[i];
            if modal(sg.start) {
                let r = row_of(&mut sc.rows, sg);
                sc.row_list.push(r);
            } else {
                sc.dense_list.push(i);
            }
        }
        sc.conn_rows.push((r0, sc.row_list.len()));
        sc.conn_dense.push((d0, sc.dense_list.len()));
        let (r0, d0) = (sc.rate_row_list.len(), sc.dense_rate_list.len());
        for i in e.rate_segs.0..e.rate_segs.1 {
            let sg = &conn.rate_segs[i];
            if modal(sg.start) {
                let r = row_of(&mut sc.rate_rows, sg);
                sc.rate_row_list.push(r);
            } else {
                sc.dense_rate_list.push(i);
            }
        }
        sc.conn_rate_rows.push((r0, sc.rate_row_list.len()));
        sc.conn_dense_rate.push((d0, sc.dense_rate_list.len()));
    }
    let value = sc.dense_list.iter().map(|&i| &conn.segs[i]);
    let rate = sc.dense_rate_list.iter().map(|&i| &conn.rate_segs[i]);
    sc.dense_index.clear();
    sc.dense_index
        .extend(value.chain(rate).flat_map(|sg| sg.at..sg.at + sg.len));
    // Each row's connectors, ascending (for the row forces).
    sc.row_conn_list.clear();
    sc.row_conns.clear();
    for r in 0..sc.rows.len() {
        let a = sc.row_conn_list.len();
        for (j, &(lo, hi)) in sc.conn_rows.iter().enumerate() {
            for _ in sc.row_list[lo..hi].iter().filter(|&&i| i == r) {
                sc.row_conn_list.push(j);
            }
        }
        sc.row_conns.push((a, sc.row_conn_list.len()));
    }
    sc.law_of.clear();
    sc.law_of.extend(conn.entries.iter().map(|e| e.law));
    for (v, n) in [
        (&mut sc.row_x, sc.rows.len()),
        (&mut sc.row_v, sc.rows.len()),
        (&mut sc.mu, sc.rows.len()),
        (&mut sc.row_g, sc.rows.len()),
        (&mut sc.rate_row_h, sc.rate_rows.len()),
        (&mut sc.rate_row_x, sc.rate_rows.len()),
    ] {
        v.resize(n, 0.0);
    }
    // The common shape, at most one modal row, at most one rate row and one dense coefficient per
    // connector, gets direct indices (see `Simple`).
    sc.simple.clear();
    for j in 0..conn.len() {
        let one = |(a, b): (usize, usize), list: &[usize]| match b - a {
            0 => Some(NONE),
            1 => Some(list[a]),
            _ => None,
        };
        let dense = match (sc.conn_dense[j], sc.conn_dense_rate[j]) {
            ((a, b), (c, d)) if b == a + 1 && c == d && conn.segs[sc.dense_list[a]].len == 1 => {
                let sg = conn.segs[sc.dense_list[a]];
                Some((sg.start, sg.at))
            }
            _ => None,
        };
        match (
            one(sc.conn_rows[j], &sc.row_list),
            one(sc.conn_rate_rows[j], &sc.rate_row_list),
            dense,
        ) {
            (Some(row), Some(rate), Some((dof, at))) => sc.simple.push(Simple { row, rate, dof, at }),
            _ => {
                sc.simple.clear();
                break;
            }
        }
    }
    sc.touched.clear();
    for (b, blk) in blocks.iter().enumerate() {
        if !matches!(blk.kind, Kind::Modal { .. }) {
            continue;
        }
        let (lo, hi) = sc
            .rows
            .iter()
            .chain(&sc.rate_rows)
            .filter(|r| block_of[r.0] == b)
            .fold((usize::MAX, 0), |(lo, hi), r| (lo.min(r.0), hi.max(r.0 + r.1)));
        if lo < hi {
            sc.touched.push((lo, hi));
        }
    }
}

/// `rhat = r0 + a . xp` and `rdhat = a . vp + adot . xp`: the connector coordinates and rates
/// with the connector forces of this step still zero.
#[inline(always)]
fn predicted_gaps(conn: &Connectors, sc: &mut Scratch) {
    let nc = conn.len();
    let c = &conn.coefs;
    for (i, &(st, len, at)) in sc.rows.iter().enumerate() {
        let (x, v) = dot2(&c[at..at + len], &sc.xp[st..st + len], &sc.vp[st..st + len]);
        sc.row_x[i] = x;
        sc.row_v[i] = v;
    }
    for (i, &(st, len, at)) in sc.rate_rows.iter().enumerate() {
        sc.rate_row_x[i] = dot(&c[at..at + len], &sc.xp[st..st + len]);
    }
    sc.rhat.resize(nc, 0.0);
    sc.rdhat.resize(nc, 0.0);
    if sc.simple.len() == nc {
        for (j, s) in sc.simple.iter().enumerate() {
            // The sums in the order of the general path below, for the same roundings.
            let (mut r, mut rd) = (conn.entries[j].r0, 0.0);
            if s.row != NONE {
                r += sc.row_x[s.row];
                rd += sc.row_v[s.row];
            }
            if s.rate != NONE {
                rd += sc.rate_row_x[s.rate];
            }
            let a = c[s.at];
            sc.rhat[j] = r + a * sc.xp[s.dof];
            sc.rdhat[j] = rd + a * sc.vp[s.dof];
        }
        return;
    }
    for j in 0..nc {
        let mut r = conn.entries[j].r0;
        let mut rd = 0.0;
        let (a, b) = sc.conn_rows[j];
        for &i in &sc.row_list[a..b] {
            r += sc.row_x[i];
            rd += sc.row_v[i];
        }
        let (a, b) = sc.conn_rate_rows[j];
        for &i in &sc.rate_row_list[a..b] {
            rd += sc.rate_row_x[i];
        }
        let (a, b) = sc.conn_dense[j];
        for &i in &sc.dense_list[a..b] {
            let sg = &conn.segs[i];
            let (x, v) = dot2(
                conn.coefs(sg),
                &sc.xp[sg.start..sg.start + sg.len],
                &sc.vp[sg.start..sg.start + sg.len],
            );
            r += x;
            rd += v;
        }
        let (a, b) = sc.conn_dense_rate[j];
        for &i in &sc.dense_rate_list[a..b] {
            let sg = &conn.rate_segs[i];
            rd += dot(conn.coefs(sg), &sc.xp[sg.start..sg.start + sg.len]);
        }
        sc.rhat[j] = r;
        sc.rdhat[j] = rd;
    }
}

/// The dense-block part of the Schur complement, `Gd`, `Hd`, and the columns `S^{-1} ad_k`.
fn dense_schur(blocks: &[Block], block_of: &[usize], conn: &Connectors, sc: &mut Scratch) {
    let nc = conn.len();
    sc.yd_seg.clear();
    sc.yd_val.clear();
    sc.yd_range.clear();
    for k in 0..nc {
        let first = sc.yd_seg.len();
        for sg in conn.segs_of(k) {
            let blk = &blocks[block_of[sg.start]];
            if let Kind::Dense { p, .. } = &blk.kind {
                let (len, o) = (blk.len, sg.start - blk.offset);
                let at = sc.yd_val.len();
                for row in 0..len {
                    sc.yd_val
                        .push(dot(&p[row * len + o..row * len + o + sg.len], conn.coefs(sg)));
                }
                sc.yd_seg.push((blk.offset, len, at));
            }
        }
        sc.yd_range.push((first, sc.yd_seg.len()));
    }
    sc.gd.resize(nc * nc, 0.0);
    sc.hd.resize(nc * nc, 0.0);
    sc.dense_rate = false;
    let dense = |sg: &&Segment| matches!(blocks[block_of[sg.start]].kind, Kind::Dense { .. });
    for j in 0..nc {
        for k in 0..nc {
            let runs = &sc.yd_seg[sc.yd_range[k].0..sc.yd_range[k].1];
            let ydot = |segs: &[Segment]| {
                let mut s = 0.0;
                for sg in segs.iter().filter(dense) {
                    for &(st, len, at) in runs {
                        s += overlap_dot(conn.coefs(sg), sg.start, &sc.yd_val[at..at + len], st);
                    }
                }
                s
            };
            sc.gd[j * nc + k] = ydot(conn.segs_of(j));
            let h = ydot(conn.rate_segs_of(j));
            sc.dense_rate |= h != 0.0;
            sc.hd[j * nc + k] = h;
        }
    }
    sc.gd_q = ColumnQuads::from_row_major(nc, nc, &sc.gd);
    sc.hd_q = ColumnQuads::from_row_major(nc, nc, &sc.hd);
    for v in [&mut sc.gd_l, &mut sc.hd_l] {
        v.resize(sc.gd_q.groups, [0.0; 4]);
    }
    // The columns `S^{-1} ad_k` of each dense block side by side (zero for a connector that
    // does not act on it), so the forces are applied to a block as one product.
    sc.yd_blocks.clear();
    for &(st, len, _) in &sc.yd_seg {
        if sc.yd_blocks.iter().any(|b| b.0 == st) {
            continue;
        }
        // Row-major len x nc: entry (i, k) is row i of connector k's column.
        let mut a = vec![0.0; len * nc];
        for (k, &(r0, r1)) in sc.yd_range.iter().enumerate() {
            for &(_, _, at) in sc.yd_seg[r0..r1].iter().filter(|y| y.0 == st) {
                for i in 0..len {
                    a[i * nc + k] += sc.yd_val[at + i];
                }
            }
        }
        let q = ColumnQuads::from_row_major(len, nc, &a);
        if sc.yd_l.len() < q.groups {
            sc.yd_l.resize(q.groups, [0.0; 4]);
        }
        sc.yd_blocks.push((st, len, q));
    }
}

/// `(a_j . S^{-1} A^T lambda, adot_j . S^{-1} A^T lambda)` for the forces of the last
/// [`compliance`] call: the modal part from its rows, the dense part from its Schur products.
#[inline(always)]
fn linear_response(j: usize, sc: &Scratch) -> (f64, f64) {
    let mut g = sc.gd_l.as_flattened()[j];
    let mut h = if sc.dense_rate {
        sc.hd_l.as_flattened()[j]
    } else {
        0.0
    };
    if let Some(s) = sc.simple.get(j) {
        if s.row != NONE {
            g += sc.row_g[s.row];
        }
        if s.rate != NONE {
            h += sc.rate_row_h[s.rate];
        }
        return (g, h);
    }
    let (a, b) = sc.conn_rows[j];
    for &i in &sc.row_list[a..b] {
        g += sc.row_g[i];
    }
    let (a, b) = sc.conn_rate_rows[j];
    for &i in &sc.rate_row_list[a..b] {
        h += sc.rate_row_h[i];
    }
    (g, h)
}

/// The modal rows' coupling through the modal blocks this step: `y_s = S^{-1} c_s`, then
/// `gm_rs = c_r . y_s` and `hm_qs = crate_q . y_s` (row-major, `nr` columns).
fn condense(blocks: &[Block], block_of: &[usize], conn: &Connectors, sc: &mut Scratch) {
    let c = &conn.coefs;
    sc.y_val.clear();
    sc.y_at.clear();
    for &(st, len, at) in &sc.rows {
        sc.y_at.push(sc.y_val.len());
        let blk = &blocks[block_of[st]];
        if let Kind::Modal { s_inv, .. } = &blk.kind {
            let o = st - blk.offset;
            sc.y_val
                .extend(c[at..at + len].iter().zip(&s_inv[o..o + len]).map(|(c, s)| c * s));
        }
    }
    let nr = sc.rows.len();
    let (rows, y_val, y_at) = (&sc.rows, &sc.y_val, &sc.y_at);
    let y = |s: usize| (rows[s].0, &y_val[y_at[s]..y_at[s] + rows[s].1]);
    sc.gm.resize(nr * nr, 0.0);
    for (r, &(st, len, at)) in rows.iter().enumerate() {
        for s in 0..=r {
            let (ys, yv) = y(s);
            let v = overlap_dot(&c[at..at + len], st, yv, ys);
            sc.gm[r * nr + s] = v;
            sc.gm[s * nr + r] = v;
        }
    }
    sc.hm.resize(sc.rate_rows.len() * nr, 0.0);
    for (q, &(st, len, at)) in sc.rate_rows.iter().enumerate() {
        for s in 0..nr {
            let (ys, yv) = y(s);
            sc.hm[q * nr + s] = overlap_dot(&c[at..at + len], st, yv, ys);
        }
    }
}

/// `mu`: the summed force of the connectors on each modal row.
#[inline(always)]
fn row_forces(lambda: &[f64], sc: &mut Scratch) {
    // Row by row, its connectors in ascending order (each sum held in a register).
    for (m, &(a, b)) in sc.mu.iter_mut().zip(&sc.row_conns) {
        *m = sc.row_conn_list[a..b].iter().fold(0.0, |s, &j| s + lambda[j]);
    }
}

/// `w = A_m^T lambda` and `z = S^{-1} w` on the modal touched ranges (the dense blocks are
/// handled through their Schur part), then `c . z` for every row: the linear response of the
/// modal blocks to trial connector forces, matrix-free.
#[inline(always)]
fn compliance(blocks: &[Block], block_of: &[usize], conn: &Connectors, lambda: &[f64], sc: &mut Scratch) {
    sc.gd_q.mul_into(lambda, &mut sc.gd_l);
    if sc.dense_rate {
        sc.hd_q.mul_into(lambda, &mut sc.hd_l);
    }
    row_forces(lambda, sc);
    let c = &conn.coefs;
    modal_compliance(blocks, block_of, c, sc);
    for (g, &(st, len, at)) in sc.row_g.iter_mut().zip(&sc.rows) {
        *g = dot(&c[at..at + len], &sc.z[st..st + len]);
    }
    for (h, &(st, len, at)) in sc.rate_row_h.iter_mut().zip(&sc.rate_rows) {
        *h = dot(&c[at..at + len], &sc.z[st..st + len]);
    }
}

/// `z = S^{-1} A_m^T lambda` on the modal touched ranges from the row forces `mu`, row by row.
#[inline(always)]
fn modal_compliance(blocks: &[Block], block_of: &[usize], c: &[f64], sc: &mut Scratch) {
    for &(lo, hi) in &sc.touched {
        sc.w[lo..hi].iter_mut().for_each(|w| *w = 0.0);
    }
    for (&(st, len, at), &m) in sc.rows.iter().zip(&sc.mu) {
        axpy(m, &c[at..at + len], &mut sc.w[st..st + len]);
    }
    for &(lo, hi) in &sc.touched {
        let blk = &blocks[block_of[lo]];
        if let Kind::Modal { s_inv, .. } = &blk.kind {
            let o = blk.offset;
            let (z, w, s) = (&mut sc.z[lo..hi], &sc.w[lo..hi], &s_inv[lo - o..hi - o]);
            for i in 0..z.len() {
                z[i] = s[i] * w[i];
            }
        }
    }
}

/// Newton matrix `J = I + diag(kr) bdt2 G + diag(kv) (gdt G + bdt2 H)` of the connector
/// equations, with `G = P gm P^T + gd` and `H = Q hm P^T + hd` (`P`, `Q`: which value and rate
/// rows each connector uses; `gm`, `hm` from [`condense`]; `gd`, `hd` the dense Schur part), from
/// the stiffness `kr` and damping `kv` of the connector laws at the current iterate.
fn newton_matrix(nc: usize, dt: f64, sc: &Scratch) -> DMatrix<f64> {
    let bdt2 = BETA * dt * dt;
    let gdt = GAMMA * dt;
    let (nr, nq) = (sc.rows.len(), sc.rate_rows.len());
    let incidence = |n: usize, ranges: &[(usize, usize)], list: &[usize]| {
        let mut m: DMatrix<f64> = DMatrix::zeros(nc, n);
        for (j, &(a, b)) in ranges.iter().enumerate() {
            for &r in &list[a..b] {
                m[(j, r)] += 1.0;
            }
        }
        m
    };
    let p = incidence(nr, &sc.conn_rows, &sc.row_list);
    let q = incidence(nq, &sc.conn_rate_rows, &sc.rate_row_list);
    // Row-major storage read as column-major gives the transpose; gm is symmetric.
    let gm = DMatrix::from_column_slice(nr, nr, &sc.gm);
    let hm = DMatrix::from_column_slice(nr, nq, &sc.hm).transpose();
    let g: DMatrix<f64> = &p * gm * p.transpose() + DMatrix::from_row_slice(nc, nc, &sc.gd);
    let h: DMatrix<f64> = &q * hm * p.transpose() + DMatrix::from_row_slice(nc, nc, &sc.hd);
    DMatrix::from_fn(nc, nc, |j, k| {
        let djk = if j == k { 1.0 } else { 0.0 };
        djk + (sc.kr[j] * bdt2 + sc.kv[j] * gdt) * g[(j, k)] + sc.kv[j] * bdt2 * h[(j, k)]
    })
}

/// `a0 -= S^{-1} A^T lambda` for the forces of the last [`compliance`] call: the accelerations
/// the connector forces take away (modal blocks through `z`, dense blocks through their columns
/// `S^{-1} ad_k`).
#[inline(always)]
fn apply_forces(lambda: &[f64], sc: &mut Scratch) {
    for &(lo, hi) in &sc.touched {
        axpy(-1.0, &sc.z[lo..hi], &mut sc.a0[lo..hi]);
    }
    for (st, len, q) in &sc.yd_blocks {
        q.mul_into(lambda, &mut sc.yd_l);
        for (a, y) in sc.a0[*st..st + len].iter_mut().zip(sc.yd_l.as_flattened()) {
            *a -= y;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Undamped SDOF in free vibration: Newmark's period elongation matches the closed form
    /// `T_num / T = omega dt / (2 atan(omega dt / 2))` (trapezoidal rule) and energy is conserved.
    #[test]
    fn sdof_free_vibration_period_and_energy() {
        let w = 2.0 * std::f64::consts::PI * 5.0;
        let dt = 0.004;
        let mut sys = CoupledSystem::new(
            vec![BlockSpec::Modal {
                omega: vec![w],
                zeta: 0.0,
            }],
            Vec::<SpringDamper>::new(),
            dt,
            1,
        );
        sys.state.x[0] = 1.0;
        sys.state.a[0] = -w * w;
        let mut crossings = Vec::new();
        let mut prev = 1.0;
        for _ in 0..5000 {
            sys.step().unwrap();
            let x = sys.state.x[0];
            let e = 0.5 * sys.state.v[0].powi(2) + 0.5 * w * w * x * x;
            assert!((e - 0.5 * w * w).abs() < 1e-9 * w * w);
            if prev > 0.0 && x <= 0.0 {
                let tc = sys.time - dt * x / (x - prev);
                crossings.push(tc);
            }
            prev = x;
        }
        let period = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
        let wd = w * dt;
        let expected = 2.0 * std::f64::consts::PI / w * wd / (2.0 * (wd / 2.0).atan());
        assert!((period / expected - 1.0).abs() < 1e-5, "{period} vs {expected}");
    }

    /// Two unit masses joined by a linear spring connector behave like the same system
    /// assembled as one dense block.
    #[test]
    fn connector_equals_assembled_spring() {
        let (k, c, dt) = (400.0, 3.0, 0.01);
        let blocks = vec![
            BlockSpec::Modal {
                omega: vec![10.0],
                zeta: 0.05,
            },
            BlockSpec::Modal {
                omega: vec![0.0],
                zeta: 0.0,
            },
        ];
        let law: Vec<Box<dyn ConnectorLaw>> = vec![Box::new(SpringDamper { k, c, r_free: 0.0 })];
        let mut a = CoupledSystem::new(blocks, law, dt, 1);
        let m = DMatrix::identity(2, 2);
        let kk = DMatrix::from_row_slice(2, 2, &[100.0 + k, -k, -k, k]);
        let cc = DMatrix::from_row_slice(2, 2, &[1.0 + c, -c, -c, c]);
        let mut b = CoupledSystem::new(
            vec![BlockSpec::Dense { m, c: cc, k: kk }],
            Vec::<SpringDamper>::new(),
            dt,
            1,
        );
        for s in [&mut a, &mut b] {
            s.state.x[0] = 0.01;
            s.f_ext[1] = 2.0;
        }
        a.connectors.begin(0.0, 0);
        a.connectors.term(1, 1.0);
        a.connectors.term(0, -1.0);
        assert_eq!(
            a.connectors.terms_of(0).collect::<Vec<_>>(),
            vec![(1, 1.0), (0, -1.0)]
        );
        a.set_accelerations_from_equilibrium();
        b.set_accelerations_from_equilibrium();
        for _ in 0..300 {
            a.step().unwrap();
            b.step().unwrap();
        }
        for i in 0..2 {
            assert!(
                (a.state.x[i] - b.state.x[i]).abs() < 1e-12,
                "{} {}",
                a.state.x[i],
                b.state.x[i]
            );
        }
        assert!(a.last_iterations <= 1);
    }

    /// Coefficients rewritten in place (`own_runs_mut`) step exactly as connectors rebuilt
    /// every step: a mass on a spring riding over three modes whose coefficients change with
    /// time, as a moving vehicle's do.
    #[test]
    fn rewritten_connectors_equal_rebuilt_ones() {
        let blocks = || {
            vec![
                BlockSpec::Modal {
                    omega: vec![8.0, 30.0, 70.0],
                    zeta: 0.02,
                },
                BlockSpec::Dense {
                    m: DMatrix::from_element(1, 1, 2.0),
                    c: DMatrix::zeros(1, 1),
                    k: DMatrix::zeros(1, 1),
                },
            ]
        };
        let law = || -> Vec<Box<dyn ConnectorLaw>> {
            vec![Box::new(SpringDamper {
                k: 900.0,
                c: 4.0,
                r_free: 0.0,
            })]
        };
        let coefs = |t: f64| {
            let x = 0.3 + 2.0 * t;
            (
                [1.0, 2.0, 3.0].map(|m: f64| (m * x).sin()),
                [1.0, 2.0, 3.0].map(|m: f64| 2.0 * m * (m * x).cos()),
            )
        };
        let (mut a, mut b) = (
            CoupledSystem::new(blocks(), law(), 0.002, 1),
            CoupledSystem::new(blocks(), law(), 0.002, 1),
        );
        // A third copy with a zero rate term on the mass takes the general (not `Simple`) path.
        let mut g = CoupledSystem::new(blocks(), law(), 0.002, 1);
        for s in [&mut a, &mut b, &mut g] {
            s.f_ext[3] = -19.6;
        }
        for step in 0..400 {
            let (val, rate) = coefs((step + 1) as f64 * 0.002);
            a.connectors.clear();
            a.connectors.begin(0.0, 0);
            a.connectors.term(3, 1.0);
            a.connectors.terms(0, 1.0, &val);
            a.connectors.rate_terms(0, 1.0, &rate);
            if step == 0 {
                b.connectors.begin(0.0, 0);
                b.connectors.term(3, 1.0);
                b.connectors.terms(0, 1.0, &val);
                b.connectors.rate_terms(0, 1.0, &rate);
            } else {
                let (v, r) = b.connectors.own_runs_mut(0, 0, 3).expect("own runs");
                v.copy_from_slice(&val);
                r.copy_from_slice(&rate);
            }
            g.connectors.clear();
            g.connectors.begin(0.0, 0);
            g.connectors.term(3, 1.0);
            g.connectors.terms(0, 1.0, &val);
            g.connectors.rate_terms(0, 1.0, &rate);
            g.connectors.rate_terms(3, 0.0, &[1.0]);
            a.step().unwrap();
            b.step().unwrap();
            g.step().unwrap();
        }
        assert!(!a.scratch.simple.is_empty() && g.scratch.simple.is_empty());
        assert_eq!(a.state, b.state);
        assert_eq!(a.state, g.state);
        assert!(a.state.x[3].abs() > 1e-3, "the mass moved: {}", a.state.x[3]);
        assert!(b.connectors.own_runs_mut(0, 1, 2).is_none());
        assert!(b.connectors.own_runs_mut(1, 0, 3).is_none());
    }

    /// A cubic spring, `k r + k3 r^3`, for a nonlinear connector.
    struct Cubic {
        k: f64,
        k3: f64,
    }

    impl ConnectorLaw for Cubic {
        fn force(&self, r: f64, rdot: f64) -> (f64, f64, f64) {
            (
                self.k * r + self.k3 * r * r * r + 3.0 * rdot,
                self.k + 3.0 * self.k3 * r * r,
                3.0,
            )
        }
    }

    /// The step compiled for AVX2 and the portable one give the same state bit for bit, on a
    /// modal block and a coupled dense block joined by three nonlinear connectors with moving
    /// coefficients (all the kernels of a step).
    #[test]
    fn avx2_step_equals_portable_step_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: both calls take the portable path");
        }
        let make = || {
            let m = DMatrix::from_diagonal(&DVector::from_vec(vec![3.0, 2.0, 1.5, 1.0, 0.8]));
            let mut k = DMatrix::from_diagonal(&DVector::from_vec(vec![400.0, 900.0, 700.0, 500.0, 600.0]));
            for (i, j) in [(0, 1), (1, 2), (2, 3), (3, 4), (0, 4)] {
                k[(i, j)] -= 150.0;
                k[(j, i)] -= 150.0;
                k[(i, i)] += 150.0;
                k[(j, j)] += 150.0;
            }
            let c = &k * 0.004;
            let omega: Vec<f64> = (1..=11).map(|i| 9.0 * i as f64).collect();
            let blocks = vec![
                BlockSpec::Modal { omega, zeta: 0.02 },
                BlockSpec::Dense { m, c, k },
            ];
            let laws: Vec<Cubic> = (0..3)
                .map(|j| Cubic {
                    k: 2e3 + 500.0 * j as f64,
                    k3: 4e6,
                })
                .collect();
            let mut s = CoupledSystem::new(blocks, laws, 0.001, 1);
            s.f_ext[11] = -30.0;
            s.f_ext[14] = 12.0;
            s
        };
        let (mut a, mut b) = (make(), make());
        for step in 0..600 {
            let t = (step + 1) as f64 * 0.001;
            for s in [&mut a, &mut b] {
                s.connectors.clear();
                for j in 0..3 {
                    let x = 0.4 * j as f64 + 3.0 * t;
                    let val: Vec<f64> = (1..=11).map(|m| (m as f64 * x).sin()).collect();
                    let rate: Vec<f64> = (1..=11).map(|m| 3.0 * m as f64 * (m as f64 * x).cos()).collect();
                    s.connectors.begin(0.0, j);
                    s.connectors.term(11 + j, 1.0);
                    s.connectors.terms(0, 1.0, &val);
                    s.connectors.rate_terms(0, 1.0, &rate);
                }
            }
            a.step().unwrap();
            b.step_portable().unwrap();
        }
        assert!(a.state.x[11].abs() > 1e-3, "the vehicle moved: {}", a.state.x[11]);
        let bits = |s: &CoupledSystem| {
            let st = &s.state;
            [&st.x, &st.v, &st.a, &s.lambda].map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
        };
        assert_eq!(bits(&a), bits(&b));
    }

    /// An inactive block synced later equals one stepped every step.
    #[test]
    fn lazy_free_vibration_is_exact() {
        let spec = vec![BlockSpec::Modal {
            omega: vec![30.0, 70.0],
            zeta: 0.02,
        }];
        let mut a = CoupledSystem::new(spec.clone(), Vec::<SpringDamper>::new(), 0.001, 4);
        let mut b = CoupledSystem::new(spec, Vec::<SpringDamper>::new(), 0.001, 4);
        for s in [&mut a, &mut b] {
            s.state.x = vec![1e-3, -2e-3];
            s.state.v = vec![0.1, 0.0];
            s.set_accelerations_from_equilibrium();
        }
        b.set_active(0, false);
        for i in 0..103 {
            a.step().unwrap();
            b.step().unwrap();
            if i % 10 == 3 {
                b.sync();
            }
        }
        b.sync();
        for i in 0..2 {
            assert!((a.state.x[i] - b.state.x[i]).abs() < 1e-15);
            assert!((a.state.v[i] - b.state.v[i]).abs() < 1e-13);
        }
    }
}
