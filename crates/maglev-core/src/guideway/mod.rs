//! Guideway: a sequence of spans of Euler-Bernoulli beam finite elements, its modes, and
//! the evaluation of deflections anywhere through the element shape functions.
//!
//! Sign convention: the guideway deflection `w` is positive **downward** (in the direction of
//! the vehicle's weight); forces on the guideway are positive downward. The guideway occupies
//! `0 <= x <= total_length()`; before and after it the ground is rigid (a load there deflects
//! nothing).
//!
//! Supports: every support is pinned (deflection zero, rotation free). With
//! [`Support::SimplySupported`] each span is an independent beam; with [`Support::Continuous`]
//! the spans form one beam continuous over the intermediate supports. A viaduct is a chain of
//! structures ([`GuidewaySpec::structures`]: continuous units or runs of simply supported spans,
//! each with its section, repeated): between two structures an expansion joint, where both beam
//! ends are pinned on the same pier, no moment crosses and each side deflects on its own.
//!
//! For time integration the guideway is represented by its mass-normalised modes below
//! [`GuidewaySpec::max_mode_frequency`], with modal damping ratio
//! [`GuidewaySpec::damping_ratio`] in every mode. Each independent beam ("structure") keeps its
//! own modes, so the cost of a load on one simply supported span does not depend on how many
//! other spans the route has.

mod assembly;
pub mod beam;
pub mod profile;
mod statics;

use assembly::build_structure;
pub use statics::StaticSolution;

use crate::problem::{Checker, Problem};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use std::sync::Arc;

/// How the spans are supported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Support {
    /// One beam continuous over all supports, pinned at every support.
    Continuous,
    /// Independent spans, each pinned at both ends.
    SimplySupported,
}

/// Cross-section and material of the guideway beam (uniform along the route).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Density rho (kg/m^3).
    pub density: f64,
    /// Cross-section area A (m^2).
    pub area: f64,
    /// Second moment of area I about the bending axis (m^4).
    pub second_moment: f64,
}

impl Section {
    /// Bending stiffness EI (N m^2).
    pub fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * self.second_moment
    }
    /// Mass per unit length rho A (kg/m).
    pub fn mass_per_length(&self) -> f64 {
        self.density * self.area
    }
    /// Closed-form natural frequency (Hz) of mode `n` of a simply supported span of length `l` (m):
    /// `f_n = (n pi / L)^2 sqrt(EI / (rho A)) / (2 pi)`.
    pub fn simply_supported_frequency(&self, l: f64, n: usize) -> f64 {
        let k = n as f64 * PI / l;
        k * k * (self.bending_stiffness() / self.mass_per_length()).sqrt() / (2.0 * PI)
    }
}

/// Most beam elements in one independent beam: its modes come from a dense eigenproblem,
/// O(n^3) in time and O(n^2) in memory (about 30 s for 1000 elements on one core).
pub const MAX_ELEMENTS_PER_BEAM: usize = 4000;

/// One entry of a viaduct's chain of structures: `span_count` consecutive spans of
/// [`GuidewaySpec::spans`] on one support condition and section, repeated `repeat` times in a
/// row. Consecutive structures (and consecutive repetitions) meet at an expansion joint: both
/// beam ends are pinned on the same pier, no moment crosses it and each side deflects on its
/// own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructureSpec {
    /// Spans in one unit of the structure (>= 1).
    pub span_count: usize,
    /// [`Support::Continuous`]: one beam over the unit's spans, pinned at every support;
    /// [`Support::SimplySupported`]: each span its own beam.
    pub support: Support,
    /// Section and material of the structure's beams.
    pub section: Section,
    /// Modal damping ratio of the structure's modes (-), 0 allowed.
    pub damping_ratio: f64,
    /// Units of this structure in a row (>= 1).
    pub repeat: usize,
}

/// One independent beam of the route as a [`GuidewaySpec`] lays it out.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamLayout {
    /// Spans (global indices) of the beam.
    pub spans: std::ops::Range<usize>,
    /// Section and material.
    pub section: Section,
    /// Modal damping ratio (-).
    pub damping_ratio: f64,
    /// Index of the [`GuidewaySpec::structures`] entry it comes from (`None`: from
    /// `spans`/`support`).
    pub entry: Option<usize>,
}

/// Everything that defines a guideway.
#[derive(Debug, Clone, PartialEq)]
pub struct GuidewaySpec {
    /// Span lengths in travel order (m), every span of the route.
    pub spans: Vec<f64>,
    /// Support condition of the whole route when `structures` is empty (ignored otherwise).
    pub support: Support,
    /// Section and material when `structures` is empty (otherwise the default each structure
    /// was given).
    pub section: Section,
    /// Modal damping ratio applied to every retained mode (-), 0 allowed, when `structures` is
    /// empty (otherwise the default each structure was given).
    pub damping_ratio: f64,
    /// The route as a chain of structures between expansion joints, covering `spans` in order
    /// (`sum(span_count * repeat) == spans.len()`); empty: the route is one structure, `spans`
    /// under `support` with `section` (one continuous beam, or independent simple spans).
    pub structures: Vec<StructureSpec>,
    /// Number of beam elements per span.
    pub elements_per_span: usize,
    /// Modes with natural frequency above this (Hz) are not retained for time integration.
    pub max_mode_frequency: f64,
    /// The levitation surface's profile: irregularity, measured profile, camber, settlement,
    /// steps, features (`Default`: flat).
    pub profile: profile::ProfileSpec,
}

impl GuidewaySpec {
    /// The independent beams of the route in travel order: one per simply supported span, one
    /// per continuous unit. Spans beyond those the structures cover (an invalid spec) are left
    /// out; never panics.
    pub fn beams(&self) -> Vec<BeamLayout> {
        let n = self.spans.len();
        let mut out = Vec::new();
        if self.structures.is_empty() {
            let (section, damping_ratio) = (self.section, self.damping_ratio);
            let beam = |spans| BeamLayout {
                spans,
                section,
                damping_ratio,
                entry: None,
            };
            match self.support {
                Support::Continuous if n > 0 => out.push(beam(0..n)),
                Support::Continuous => {}
                Support::SimplySupported => out.extend((0..n).map(|i| beam(i..i + 1))),
            }
            return out;
        }
        let mut at = 0;
        'entries: for (i, st) in self.structures.iter().enumerate() {
            if st.span_count == 0 {
                continue;
            }
            for _ in 0..st.repeat {
                if at >= n {
                    break 'entries;
                }
                let end = (at + st.span_count).min(n);
                let beam = |spans| BeamLayout {
                    spans,
                    section: st.section,
                    damping_ratio: st.damping_ratio,
                    entry: Some(i),
                };
                match st.support {
                    Support::Continuous => out.push(beam(at..end)),
                    Support::SimplySupported => out.extend((at..end).map(|k| beam(k..k + 1))),
                }
                at = end;
            }
        }
        out
    }

    /// Check every physical quantity, adding each problem to `c`.
    pub fn validate(&self, c: &mut Checker) {
        if self.spans.is_empty() {
            let key = if self.structures.is_empty() {
                "guideway.spans"
            } else {
                "guideway.structures"
            };
            c.push(key, "must list at least one span");
        }
        for (i, &l) in self.spans.iter().enumerate() {
            c.positive(format!("guideway.spans[{i}]"), l);
        }
        c.positive("guideway.youngs_modulus", self.section.youngs_modulus);
        c.positive("guideway.density", self.section.density);
        c.positive("guideway.area", self.section.area);
        c.positive("guideway.second_moment", self.section.second_moment);
        c.positive("guideway.max_mode_frequency", self.max_mode_frequency);
        if self.elements_per_span == 0 {
            c.push("guideway.elements_per_span", "must be at least 1");
        }
        let mut covered = 0usize;
        for (i, st) in self.structures.iter().enumerate() {
            let key = |k: &str| format!("guideway.structures[{i}].{k}");
            if st.span_count == 0 {
                c.push(key("spans"), "must list at least one span");
            }
            if st.repeat == 0 {
                c.push(key("repeat"), "must be a whole number >= 1 (got 0)");
            }
            c.positive(key("youngs_modulus"), st.section.youngs_modulus);
            c.positive(key("density"), st.section.density);
            c.positive(key("area"), st.section.area);
            c.positive(key("second_moment"), st.section.second_moment);
            if !(st.damping_ratio.is_finite() && (0.0..1.0).contains(&st.damping_ratio)) {
                c.push(
                    key("damping_ratio"),
                    format!("must be in [0, 1) (got {})", st.damping_ratio),
                );
            }
            covered = covered.saturating_add(st.span_count.saturating_mul(st.repeat));
        }
        if !self.structures.is_empty() && covered != self.spans.len() {
            c.push(
                "guideway.structures",
                format!(
                    "cover {covered} spans but guideway.spans lists {}",
                    self.spans.len()
                ),
            );
        }
        let mut reported = std::collections::HashSet::new();
        for b in self.beams() {
            let per_beam = b.spans.len().saturating_mul(self.elements_per_span);
            if per_beam <= MAX_ELEMENTS_PER_BEAM || !reported.insert(b.entry) {
                continue;
            }
            let key = match b.entry {
                Some(i) => format!("guideway.structures[{i}].spans"),
                None => "guideway.elements_per_span".into(),
            };
            c.push(
                key,
                format!(
                    "gives {per_beam} elements in one beam (spans x elements per span for a continuous beam), more than {MAX_ELEMENTS_PER_BEAM}: its modes come from a dense eigenproblem (hours and GBs at that size); use fewer elements per span, or continuous units of fewer spans separated by expansion joints (guideway.structures), or simply supported spans"
                ),
            );
        }
        self.profile.validate(c, self.spans.len() + 1);
        if !(self.damping_ratio.is_finite() && (0.0..1.0).contains(&self.damping_ratio)) {
            c.push(
                "guideway.damping_ratio",
                format!("must be in [0, 1) (got {})", self.damping_ratio),
            );
        }
    }
}

/// One span as seen along the route.
#[derive(Debug, Clone, PartialEq)]
pub struct SpanInfo {
    /// Position of the span's first support (m).
    pub start: f64,
    /// Span length (m).
    pub length: f64,
    /// Index of the structure (independent beam) the span belongs to.
    pub structure: usize,
    /// Index of the span's first element within its structure.
    pub first_element: usize,
    /// Element length in this span (m).
    pub element_length: f64,
}

impl SpanInfo {
    /// Position of mid-span (m).
    pub fn middle(&self) -> f64 {
        self.start + 0.5 * self.length
    }
}

/// One independent beam of the route: where it lies, and its finite-element model and modes,
/// shared through an [`Arc`] by identical beams (a route of equal simply supported spans holds
/// one model, not one per span). Reads as its [`BeamModel`].
#[derive(Debug, Clone)]
pub struct Structure {
    /// First node's global position (m).
    pub start: f64,
    /// Spans (global indices) of this structure.
    pub spans: std::ops::Range<usize>,
    /// Modal damping ratio of its modes (-).
    pub damping_ratio: f64,
    /// The finite-element model and modes, shared by identical beams.
    model: Arc<BeamModel>,
}

impl std::ops::Deref for Structure {
    type Target = BeamModel;
    fn deref(&self) -> &BeamModel {
        &self.model
    }
}

impl Structure {
    /// Whether `self` and `other` share one finite-element model (identical beams).
    pub fn shares_model_with(&self, other: &Structure) -> bool {
        Arc::ptr_eq(&self.model, &other.model)
    }
}

/// Finite-element model of one independent beam, and its retained modes.
#[derive(Debug)]
pub struct BeamModel {
    /// Global stiffness matrix on the free DOFs (N/m, N, N m).
    pub stiffness: DMatrix<f64>,
    /// Consistent mass matrix on the free DOFs.
    pub mass: DMatrix<f64>,
    /// Cholesky factor of `stiffness`, for static solutions.
    stiffness_factor: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    /// For each of the `2 * n_nodes` nodal DOFs, its index among the free DOFs (None if fixed).
    pub free_index: Vec<Option<usize>>,
    /// Natural circular frequencies of the retained modes, ascending (rad/s).
    pub omega: Vec<f64>,
    /// Mass-normalised mode shapes restricted to each element: `[element][local dof][mode]`,
    /// flattened (modes innermost, so interpolation runs over contiguous memory).
    element_modes: Vec<f64>,
    /// Element lengths, by element index (m).
    element_length: Vec<f64>,
}

impl BeamModel {
    /// Number of retained modes.
    pub fn n_modes(&self) -> usize {
        self.omega.len()
    }
    /// Largest nodal deflection of each retained mode, `max |phi_m|` over the nodes (m per unit
    /// modal coordinate): with 12 or more elements per span within a few percent of the true
    /// peak between nodes.
    pub fn mode_peaks(&self) -> Vec<f64> {
        let nm = self.n_modes();
        let mut peaks = vec![0.0f64; nm];
        for blk in self.element_modes.chunks_exact(4 * nm) {
            for (m, p) in peaks.iter_mut().enumerate() {
                *p = p.max(blk[m].abs()).max(blk[2 * nm + m].abs());
            }
        }
        peaks
    }
    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.element_length.len()
    }
    /// Values (element-local) of every retained mode's 4 element DOFs, for element `e`.
    fn element_block(&self, e: usize) -> &[f64] {
        let n = self.n_modes() * 4;
        &self.element_modes[e * n..(e + 1) * n]
    }
}

/// Where a point of the route falls on the guideway.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Location {
    /// Structure index.
    pub structure: usize,
    /// Element index within the structure.
    pub element: usize,
    /// Local coordinate in [0, 1].
    pub xi: f64,
    /// Element length (m).
    pub h: f64,
    /// Global span index.
    pub span: usize,
}

/// The assembled guideway: finite-element structures and their modes.
#[derive(Debug, Clone)]
pub struct Guideway {
    /// The specification it was built from.
    pub spec: GuidewaySpec,
    /// Spans in travel order.
    pub spans: Vec<SpanInfo>,
    /// Independent beams in travel order (one per continuous unit, one per simply supported
    /// span).
    pub structures: Vec<Structure>,
    /// Start of every span (m), for locating points by bisection.
    span_starts: Vec<f64>,
}

/// Result of building a guideway.
pub type Result<T> = std::result::Result<T, Problem>;

impl Guideway {
    /// Mesh the guideway, assemble every structure and compute its modes below the cutoff.
    pub fn new(spec: GuidewaySpec) -> Result<Self> {
        let mut c = Checker::default();
        spec.validate(&mut c);
        c.first()?;
        let mut spans = Vec::with_capacity(spec.spans.len());
        let mut x = 0.0;
        let beams = spec.beams();
        let mut structures = Vec::with_capacity(beams.len());
        // Identical beams (same span lengths and section) share their model: computed once.
        let mut cache: std::collections::HashMap<Vec<u64>, Arc<BeamModel>> = Default::default();
        for (s, beam) in beams.into_iter().enumerate() {
            let group = beam.spans;
            let start = x;
            let mut first_element = 0;
            for i in group.clone() {
                let l = spec.spans[i];
                spans.push(SpanInfo {
                    start: x,
                    length: l,
                    structure: s,
                    first_element,
                    element_length: l / spec.elements_per_span as f64,
                });
                first_element += spec.elements_per_span;
                x += l;
            }
            let lengths = &spec.spans[group.clone()];
            let sec = beam.section;
            // Keyed by the bits of the lengths and the section: positive numbers, so equal
            // bits is equal value.
            let key: Vec<u64> = lengths
                .iter()
                .chain(&[sec.youngs_modulus, sec.density, sec.area, sec.second_moment])
                .map(|v| v.to_bits())
                .collect();
            let model = match cache.get(&key) {
                Some(m) => Arc::clone(m),
                None => {
                    let m = Arc::new(build_structure(&spec, lengths, &sec)?);
                    cache.insert(key, Arc::clone(&m));
                    m
                }
            };
            structures.push(Structure {
                start,
                spans: group,
                damping_ratio: beam.damping_ratio,
                model,
            });
        }
        let span_starts = spans.iter().map(|s| s.start).collect();
        Ok(Self {
            spec,
            spans,
            structures,
            span_starts,
        })
    }

    /// Total length of the guideway (m).
    pub fn total_length(&self) -> f64 {
        self.spans.last().map_or(0.0, |s| s.start + s.length)
    }

    /// Total number of retained modes over all structures.
    pub fn n_modes(&self) -> usize {
        self.structures.iter().map(|s| s.n_modes()).sum()
    }

    /// Natural frequencies of all retained modes (Hz), ascending.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        let mut f: Vec<f64> = self
            .structures
            .iter()
            .flat_map(|s| s.omega.iter().map(|w| w / (2.0 * PI)))
            .collect();
        f.sort_by(f64::total_cmp);
        f
    }

    /// Locate `x` (m) on the guideway; `None` on the rigid ground before or after it.
    pub fn locate(&self, x: f64) -> Option<Location> {
        let mut hint = 0;
        self.locate_near(x, &mut hint)
    }

    /// [`Guideway::locate`], trying span `*hint` (and the next) first and leaving in `*hint`
    /// the span found: a point that moves along the route is found without a search.
    #[inline(always)]
    pub fn locate_near(&self, x: f64, hint: &mut usize) -> Option<Location> {
        if !(x >= 0.0 && x <= self.total_length()) {
            return None;
        }
        let inside = |k: usize| {
            self.span_starts.get(k).is_some_and(|&s| s <= x)
                && self.span_starts.get(k + 1).is_none_or(|&e| x < e)
        };
        let span = if inside(*hint) {
            *hint
        } else if inside(*hint + 1) {
            *hint + 1
        } else {
            self.span_starts.partition_point(|&s| s <= x).saturating_sub(1)
        };
        *hint = span;
        let sp = &self.spans[span];
        let n_e = self.spec.elements_per_span;
        let u = (x - sp.start) / sp.element_length;
        // u >= 0 here (x is in the span), so truncation is the floor.
        let local = (u as usize).min(n_e - 1);
        let xi = (u - local as f64).clamp(0.0, 1.0);
        Some(Location {
            structure: sp.structure,
            element: sp.first_element + local,
            xi,
            h: sp.element_length,
            span,
        })
    }

    /// Mode-shape values `phi_m(x)` (m per unit modal coordinate) of the structure at `loc`,
    /// written into `out[..n_modes]`; with `slope`, writes `dphi_m/dx` into `slope[..n_modes]`.
    pub fn mode_values(&self, loc: &Location, out: &mut [f64], slope: Option<&mut [f64]>) {
        let nm = self.structures[loc.structure].n_modes();
        out[..nm].iter_mut().for_each(|o| *o = 0.0);
        self.add_mode_values(loc, 1.0, &mut out[..nm]);
        if let Some(slope) = slope {
            slope[..nm].iter_mut().for_each(|o| *o = 0.0);
            self.add_mode_slopes(loc, 1.0, &mut slope[..nm]);
        }
    }

    /// Add `scale * phi_m(x)` to `out[m]` for every mode `m` of the structure at `loc`
    /// (`out.len()` = its number of modes).
    pub fn add_mode_values(&self, loc: &Location, scale: f64, out: &mut [f64]) {
        let n = beam::shape(loc.xi, loc.h);
        self.add_interpolated(loc, n.map(|v| scale * v), out);
    }

    /// Add `scale * dphi_m/dx` (1/m per unit modal coordinate) to `out[m]` for every mode `m` of
    /// the structure at `loc`.
    pub fn add_mode_slopes(&self, loc: &Location, scale: f64, out: &mut [f64]) {
        let d = beam::shape_slope(loc.xi, loc.h);
        self.add_interpolated(loc, d.map(|v| scale * v), out);
    }

    /// Both at once: add `scale * phi_m(x)` to `values[m]` and `slope_scale * dphi_m/dx` to
    /// `slopes[m]`.
    #[inline(always)]
    pub fn add_mode_values_and_slopes(
        &self,
        loc: &Location,
        scale: f64,
        values: &mut [f64],
        slope_scale: f64,
        slopes: &mut [f64],
    ) {
        self.mode_values_and_slopes::<true>(loc, scale, values, slope_scale, slopes);
    }

    /// [`Guideway::add_mode_values_and_slopes`] overwriting `values` and `slopes` instead of
    /// adding to them.
    #[inline(always)]
    pub fn set_mode_values_and_slopes(
        &self,
        loc: &Location,
        scale: f64,
        values: &mut [f64],
        slope_scale: f64,
        slopes: &mut [f64],
    ) {
        self.mode_values_and_slopes::<false>(loc, scale, values, slope_scale, slopes);
    }

    #[inline(always)]
    fn mode_values_and_slopes<const ADD: bool>(
        &self,
        loc: &Location,
        scale: f64,
        values: &mut [f64],
        slope_scale: f64,
        slopes: &mut [f64],
    ) {
        let n = beam::shape(loc.xi, loc.h).map(|v| scale * v);
        let d = beam::shape_slope(loc.xi, loc.h).map(|v| slope_scale * v);
        let st = &self.structures[loc.structure];
        let nm = st.n_modes();
        let blk = st.element_block(loc.element);
        let (c0, rest) = blk.split_at(nm);
        let (c1, rest) = rest.split_at(nm);
        let (c2, c3) = rest.split_at(nm);
        let it = values[..nm].iter_mut().zip(&mut slopes[..nm]);
        for (((((o, s), a), b), c), e) in it.zip(c0).zip(c1).zip(c2).zip(c3) {
            let (v, t) = (
                n[0] * a + n[1] * b + n[2] * c + n[3] * e,
                d[0] * a + d[1] * b + d[2] * c + d[3] * e,
            );
            if ADD {
                (*o, *s) = (*o + v, *s + t);
            } else {
                (*o, *s) = (v, t);
            }
        }
    }

    #[inline(always)]
    fn add_interpolated(&self, loc: &Location, n: [f64; 4], out: &mut [f64]) {
        let st = &self.structures[loc.structure];
        let nm = st.n_modes();
        let blk = st.element_block(loc.element);
        let (c0, rest) = blk.split_at(nm);
        let (c1, rest) = rest.split_at(nm);
        let (c2, c3) = rest.split_at(nm);
        for ((((o, a), b), c), d) in out[..nm].iter_mut().zip(c0).zip(c1).zip(c2).zip(c3) {
            *o += n[0] * a + n[1] * b + n[2] * c + n[3] * d;
        }
    }

    /// Mode shapes sampled at `points_per_element` points per element, for plotting or export:
    /// returns `(x, values)` with `values[mode][point]`, modes in the order of
    /// [`Guideway::frequencies_hz`] (ascending), and the frequencies.
    pub fn sampled_mode_shapes(&self, points_per_element: usize) -> (Vec<f64>, Vec<Vec<f64>>, Vec<f64>) {
        let ppe = points_per_element.max(1);
        let mut xs = Vec::new();
        for sp in &self.spans {
            let n = self.spec.elements_per_span * ppe;
            for k in 0..n {
                xs.push(sp.start + sp.length * k as f64 / n as f64);
            }
        }
        xs.push(self.total_length());
        let mut order: Vec<(f64, usize, usize)> = Vec::new();
        for (s, st) in self.structures.iter().enumerate() {
            for (m, w) in st.omega.iter().enumerate() {
                order.push((w / (2.0 * PI), s, m));
            }
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut vals = vec![vec![0.0; xs.len()]; order.len()];
        let max_modes = self.structures.iter().map(|s| s.n_modes()).max().unwrap_or(0);
        let mut buf = vec![0.0; max_modes];
        for (p, &x) in xs.iter().enumerate() {
            if let Some(loc) = self.locate(x) {
                self.mode_values(&loc, &mut buf, None);
                for (k, &(_, s, m)) in order.iter().enumerate() {
                    if s == loc.structure {
                        vals[k][p] = buf[m];
                    }
                }
            }
        }
        (xs, vals, order.iter().map(|o| o.0).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn odu_section() -> Section {
        Section {
            youngs_modulus: 3.498e10,
            density: 2409.0,
            area: 0.5203,
            second_moment: 0.0895,
        }
    }

    fn spec(spans: Vec<f64>, support: Support, ne: usize) -> GuidewaySpec {
        GuidewaySpec {
            spans,
            support,
            section: odu_section(),
            damping_ratio: 0.0,
            elements_per_span: ne,
            max_mode_frequency: 1e4,
            profile: Default::default(),
            structures: Vec::new(),
        }
    }

    #[test]
    fn locate_finds_span_element_and_rigid_ground() {
        let g = Guideway::new(spec(vec![10.0, 20.0], Support::SimplySupported, 4)).unwrap();
        assert!(g.locate(-0.1).is_none());
        assert!(g.locate(30.1).is_none());
        let l = g.locate(12.5).unwrap();
        assert_eq!((l.span, l.structure, l.element), (1, 1, 0));
        assert!((l.xi - 0.5).abs() < 1e-12);
        let end = g.locate(30.0).unwrap();
        assert_eq!((end.span, end.element), (1, 3));
        assert!((end.xi - 1.0).abs() < 1e-12);
    }

    /// Equal simply supported spans share one FE model (memory of a long route is that of its
    /// distinct spans); the shared model is the one a span of that length builds on its own.
    #[test]
    fn equal_spans_share_one_model() {
        let g = Guideway::new(spec(vec![27.0, 30.0, 27.0, 27.0], Support::SimplySupported, 6)).unwrap();
        let s = &g.structures;
        assert!(s[0].shares_model_with(&s[2]) && s[0].shares_model_with(&s[3]));
        assert!(!s[0].shares_model_with(&s[1]));
        assert_eq!((s[2].start, s[2].spans.clone()), (57.0, 2..3));
        let alone = Guideway::new(spec(vec![27.0], Support::SimplySupported, 6)).unwrap();
        let a = &alone.structures[0];
        assert_eq!(s[3].omega, a.omega);
        assert_eq!(s[3].element_modes, a.element_modes);
        assert_eq!(s[3].stiffness, a.stiffness);
        // Every span of a continuous beam is one structure: nothing to share.
        let c = Guideway::new(spec(vec![27.0; 3], Support::Continuous, 6)).unwrap();
        assert_eq!(c.structures.len(), 1);
    }

    /// Modes are mass-normalised: phi^T M phi = 1, phi^T K phi = omega^2.
    #[test]
    fn modes_are_mass_normalised() {
        let g = Guideway::new(spec(vec![27.0; 3], Support::Continuous, 6)).unwrap();
        let st = &g.structures[0];
        let nf = st.stiffness.nrows();
        // Rebuild the free-DOF vector of mode 2 from element blocks.
        let m = 2;
        let mut phi = DVector::zeros(nf);
        for e in 0..st.n_elements() {
            let blk = st.element_block(e);
            for a in 0..4 {
                if let Some(i) = st.free_index[2 * e + a] {
                    phi[i] = blk[a * st.n_modes() + m];
                }
            }
        }
        let mm = (phi.transpose() * &st.mass * &phi)[0];
        let kk = (phi.transpose() * &st.stiffness * &phi)[0];
        assert!((mm - 1.0).abs() < 1e-9, "{mm}");
        assert!((kk / st.omega[m].powi(2) - 1.0).abs() < 1e-9);
    }
}
