//! Connectors: scalar relative coordinates `r_j = r0_j + a_j . x` with rates
//! `r_j' = r0'_j + a_j . x' + a_j' . x`, stored as runs of coefficients on contiguous DOFs.
//!
//! Every connector has two parts, indexed by [`VALUE`] and [`RATE`]: the runs of `a_j` (which
//! enter both `r` and `r'`) and the runs of `a_j'` (which enter `r'` only). Runs live in one
//! arena of coefficients; connectors that share a run (two magnets side by side over the same
//! beam) point at the same arena offset, and the solver then treats them as one row.
//!
//! The layout (connectors, their runs and laws) changes rarely; the coefficients and offsets
//! change every step. The solver analyses the layout again only when it has changed
//! (a flag set by every layout change); editing goes through [`ConnectorEditor`], which the
//! system hands out, so no layout change can bypass that flag.

use super::kernels::dot;

/// Index of the value part (`a . x`, in `r` and `r'`).
pub const VALUE: usize = 0;
/// Index of the rate-only part (`a' . x`, in `r'`).
pub const RATE: usize = 1;

/// A run of coefficients `coefs[at + i] * x[start + i]` within one block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segment {
    pub start: usize,
    pub len: usize,
    /// Offset of the first coefficient in the arena.
    pub at: usize,
}

/// One connector: its offsets, its runs (a range of each part's run list) and its law.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Entry {
    /// `r0` and `r0'`.
    pub offset: [f64; 2],
    /// Ranges into the value and rate run lists.
    pub runs: [(usize, usize); 2],
    pub law: usize,
    /// Arena offset of this connector's first own coefficient (runs below it are shared).
    pub own: usize,
}

/// The connectors of the step being taken (see the module docs).
#[derive(Debug, Default, Clone)]
pub struct Connectors {
    pub(crate) entries: Vec<Entry>,
    /// Value runs and rate runs.
    pub(crate) runs: [Vec<Segment>; 2],
    pub(crate) coefs: Vec<f64>,
    /// The layout changed since the solver last analysed it.
    pub(crate) layout_changed: bool,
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

impl Connectors {
    /// Number of connectors.
    pub fn len(&self) -> usize {
        self.entries.len()
    }
    /// True if there are no connectors.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
    /// Law index of connector `j`.
    pub fn law(&self, j: usize) -> usize {
        self.entries[j].law
    }
    /// The runs of part `part` ([`VALUE`] or [`RATE`]) of connector `j`.
    pub(crate) fn runs_of(&self, part: usize, j: usize) -> &[Segment] {
        let (a, b) = self.entries[j].runs[part];
        &self.runs[part][a..b]
    }
    pub(crate) fn coefs_of(&self, s: &Segment) -> &[f64] {
        &self.coefs[s.at..s.at + s.len]
    }
    /// `(dof, coef)` of every term of part `part` of connector `j`.
    pub fn terms_of(&self, part: usize, j: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.runs_of(part, j).iter().flat_map(move |s| {
            self.coefs_of(s)
                .iter()
                .enumerate()
                .map(move |(i, c)| (s.start + i, *c))
        })
    }
    /// `r0 + a . x` and the rate `r0' + a . v + a' . x` of connector `j`.
    pub fn evaluate(&self, j: usize, x: &[f64], v: &[f64]) -> (f64, f64) {
        let [mut r, mut rd] = self.entries[j].offset;
        for s in self.runs_of(VALUE, j) {
            r += dot(self.coefs_of(s), &x[s.start..s.start + s.len]);
            rd += dot(self.coefs_of(s), &v[s.start..s.start + s.len]);
        }
        for s in self.runs_of(RATE, j) {
            rd += dot(self.coefs_of(s), &x[s.start..s.start + s.len]);
        }
        (r, rd)
    }
    /// The layout (connectors, runs, laws) without the coefficients and offsets, for comparing.
    pub(crate) fn same_layout_as(&self, seen: &SeenLayout) -> bool {
        self.runs == seen.runs
            && self.entries.len() == seen.entries.len()
            && self
                .entries
                .iter()
                .zip(&seen.entries)
                .all(|(e, s)| (e.runs, e.law) == *s)
    }
}

/// A copy of a layout as last analysed (see [`Connectors::same_layout_as`]).
#[derive(Debug, Default, Clone)]
pub(crate) struct SeenLayout {
    runs: [Vec<Segment>; 2],
    entries: Vec<([(usize, usize); 2], usize)>,
}

impl SeenLayout {
    pub fn copy_from(&mut self, c: &Connectors) {
        self.runs.clone_from(&c.runs);
        self.entries.clear();
        self.entries.extend(c.entries.iter().map(|e| (e.runs, e.law)));
    }
}

/// Edits the connectors of a system: builds them anew, or rewrites their coefficients and
/// offsets in place while the layout holds (no allocation once warm). A connector's relative
/// coordinate is `r = r0 + sum coef * x[dof]`, given as contiguous runs of DOFs (each run inside
/// one block).
pub struct ConnectorEditor<'a> {
    pub(crate) c: &'a mut Connectors,
}

impl ConnectorEditor<'_> {
    /// The connectors as they stand.
    pub fn get(&self) -> &Connectors {
        self.c
    }
    /// Remove all connectors.
    pub fn clear(&mut self) {
        let c = &mut *self.c;
        c.layout_changed = true;
        c.entries.clear();
        c.runs.iter_mut().for_each(Vec::clear);
        c.coefs.clear();
    }
    /// Start a connector with offset `r0` (rate offset 0) and law index `law`; then add its
    /// terms.
    pub fn begin(&mut self, r0: f64, law: usize) {
        let c = &mut *self.c;
        c.layout_changed = true;
        let (v, r) = (c.runs[VALUE].len(), c.runs[RATE].len());
        c.entries.push(Entry {
            offset: [r0, 0.0],
            runs: [(v, v), (r, r)],
            law,
            own: c.coefs.len(),
        });
    }
    /// Set connector `j`'s offsets: `r0` and the rate offset `r0'` (a term of `r'` that
    /// multiplies no DOF, such as a moving point's speed times the slope of a surface).
    pub fn set_offsets(&mut self, j: usize, r0: f64, r0_rate: f64) {
        self.c.entries[j].offset = [r0, r0_rate];
    }
    /// Add `coef * x[dof]` to the current connector's `r`.
    pub fn term(&mut self, dof: usize, coef: f64) {
        self.terms(dof, coef, &[1.0]);
    }
    /// Add `scale * coefs[i] * x[start + i]` to the current connector's `r`; the DOFs must lie
    /// in one block. Runs with the same start and length are accumulated.
    pub fn terms(&mut self, start: usize, scale: f64, coefs: &[f64]) {
        self.push(VALUE, start, scale, coefs);
    }
    /// Add `scale * coefs[i] * x[start + i]` to the current connector's rate only (the
    /// `a'(t) . x` part of `r'`).
    pub fn rate_terms(&mut self, start: usize, scale: f64, coefs: &[f64]) {
        self.push(RATE, start, scale, coefs);
    }
    /// The current connector's runs of coefficients on `x[start..start + len]`, for `r` and for
    /// the rate only (created as zeros if new), to be filled or added to in place; the DOFs
    /// must lie in one block.
    pub fn runs_mut(&mut self, start: usize, len: usize) -> (&mut [f64], &mut [f64]) {
        let a = self.run_at(VALUE, start, len);
        let b = self.run_at(RATE, start, len);
        two_runs_mut(&mut self.c.coefs, a, b, len)
    }
    /// Connector `j`'s own runs of coefficients on `x[start..start + len]`, for `r` and for the
    /// rate, to be rewritten in place (the layout is kept); `None` if it has no such own runs
    /// (then rebuild the connectors).
    pub fn own_runs_mut(&mut self, j: usize, start: usize, len: usize) -> Option<(&mut [f64], &mut [f64])> {
        let c = &mut *self.c;
        let e = c.entries.get(j)?;
        let find = |part: usize| {
            let (a, b) = e.runs[part];
            c.runs[part][a..b]
                .iter()
                .find(|sg| sg.start == start && sg.len == len && sg.at >= e.own)
                .map(|sg| sg.at)
        };
        let a = find(VALUE)?;
        let b = find(RATE)?;
        Some(two_runs_mut(&mut c.coefs, a, b, len))
    }
    /// Give the current connector connector `k`'s runs (for `r` and for the rate) on
    /// `x[start..start + len]`, by reference: for connectors known to share coefficients (two
    /// magnets side by side over the same beam). The integrator then treats them as one row.
    pub fn share(&mut self, k: usize, start: usize, len: usize) {
        let c = &mut *self.c;
        c.layout_changed = true;
        for part in [VALUE, RATE] {
            let (a, b) = c.entries[k].runs[part];
            let Some(sg) = c.runs[part][a..b]
                .iter()
                .find(|sg| sg.start == start && sg.len == len)
                .copied()
            else {
                continue;
            };
            let e = c.entries.last_mut().expect("begin() first");
            let (lo, hi) = e.runs[part];
            let segs = &mut c.runs[part];
            if !segs[lo..hi].iter().any(|s| s.start == start && s.len == len) {
                segs.push(sg);
                e.runs[part].1 = segs.len();
            }
        }
    }
    /// Arena offset of the current connector's own run of part `part` on `x[start..start +
    /// len]`, created as zeros if new (a shared run is copied first).
    fn run_at(&mut self, part: usize, start: usize, len: usize) -> usize {
        let c = &mut *self.c;
        let e = c.entries.last_mut().expect("begin() first");
        let own = e.own;
        let (lo, hi) = e.runs[part];
        let segs = &mut c.runs[part];
        match segs[lo..hi]
            .iter_mut()
            .find(|sg| sg.start == start && sg.len == len)
        {
            Some(sg) if sg.at >= own => sg.at,
            Some(sg) => {
                c.layout_changed = true;
                let at = c.coefs.len();
                c.coefs.extend_from_within(sg.at..sg.at + len);
                sg.at = at;
                at
            }
            None => {
                c.layout_changed = true;
                let at = c.coefs.len();
                c.coefs.resize(at + len, 0.0);
                segs.push(Segment { start, len, at });
                e.runs[part].1 = segs.len();
                at
            }
        }
    }
    fn push(&mut self, part: usize, start: usize, scale: f64, coefs: &[f64]) {
        let at = self.run_at(part, start, coefs.len());
        for (c, v) in self.c.coefs[at..at + coefs.len()].iter_mut().zip(coefs) {
            *c += scale * v;
        }
    }
}
