//! Where the vehicle meets the guideway: the one place that knows both.
//!
//! Every step it finds each load point of the vehicle on the route (which structure, element
//! and local coordinate it is on, or the rigid ground beyond the guideway ends), makes the
//! structures under the vehicle active, and writes what the solver needs:
//!
//! * moving forces: consistent modal loads `P phi_m(x)` on the structure under each force;
//! * a sprung mass: the spring's elongation `r = z - (s(x) - w(x))`;
//! * magnets: the air gap of each magnet,
//!
//! ```text
//! gap = g0 + w_up(x) + s(x) - u,   gap' = w_up'(x) + v d w_up/dx + v s'(x) - u'
//! ```
//!
//! with `g0` the nominal gap, `w_up = -sum_m phi_m(x) q_m` the guideway's upward displacement
//! (the guideway module's deflection is positive downward), `s` the elevation of the levitation
//! surface ([`surface`]: a higher surface opens the gap of a magnet hanging below it), `u` the
//! magnet's upward displacement and `v` the speed. The convective terms `v d/dx` come from the
//! moving point. A magnet spread over its length averages all of it over its points.
//!
//! As connectors: `r0 = g0 + mean s`, `r0' = v mean s'`, value coefficients `-w phi_m(x_i)` on
//! the modes and `-1` on the magnet, rate coefficients `-w v phi_m'(x_i)`.

pub mod surface;

use crate::guideway::{Guideway, Location};
use crate::levitation::{CoilBank, Levitation, MagnetBank};
use crate::motion::Motion;
use crate::solver::{ConnectorEditor, ConnectorLaw, ConnectorLaws, CoupledSystem, Force, SpringDamper};
use crate::vehicle::{MaglevVehicle, PointForce, Vehicle};
pub use surface::{Flat, Rail, Surface, SurfaceProfile};

/// A magnet's load points: offsets from the reference point and weights (sum 1).
#[derive(Debug, Clone, PartialEq)]
pub struct MagnetPoints {
    /// Offsets of the points from the vehicle's reference point, positive ahead (m).
    pub offsets: Vec<f64>,
    /// Weight of every point (-).
    pub weight: f64,
    /// The rail the magnet is under.
    pub rail: Rail,
    /// An earlier magnet with the same points (side by side over the beam): its guideway
    /// coefficients are shared instead of recomputed.
    same_as: Option<usize>,
}

/// Points along a magnet's pole length: 8 equal segments (midpoint rule).
pub const POINTS_PER_MAGNET: usize = 8;

impl MagnetPoints {
    /// Magnet `j` of `v`: its centre, or [`POINTS_PER_MAGNET`] points over its length when the
    /// levitation spreads forces over it.
    pub fn of(v: &MaglevVehicle, j: usize, lev: &Levitation) -> Self {
        let centre = v.magnet_offset(j);
        let rail = Rail::of_lateral_offset(v.magnets[j].y);
        if !lev.spread_over_length {
            return Self {
                offsets: vec![centre],
                weight: 1.0,
                rail,
                same_as: None,
            };
        }
        let n = POINTS_PER_MAGNET;
        let l = v.magnets[j].length;
        let offsets = (0..n)
            .map(|i| centre - 0.5 * l + l * (i as f64 + 0.5) / n as f64)
            .collect();
        Self {
            offsets,
            weight: 1.0 / n as f64,
            rail,
            same_as: None,
        }
    }
    /// The points of magnet `j` of train `t` (numbered over all its cars), from the first
    /// car's reference point: [`MagnetPoints::of`] of the magnet in its car, moved back by the
    /// car's offset.
    pub fn of_train(t: &crate::vehicle::Train, j: usize) -> Self {
        let (c, l) = t.magnet_car(j);
        let car = &t.cars[c];
        let mut p = Self::of(&car.vehicle, l, &car.levitation);
        if car.offset != 0.0 {
            p.offsets.iter_mut().for_each(|o| *o -= car.offset);
        }
        p
    }
    /// Mean offset of the points from the reference point (m).
    pub fn centre(&self) -> f64 {
        self.offsets.iter().sum::<f64>() / self.offsets.len() as f64
    }
}

/// Offsets from the reference point of every load point of `vehicle` (m, positive ahead): the
/// forces, the sprung mass's contact, or each magnet's points (see [`MagnetPoints::of`]).
pub fn load_offsets(vehicle: &Vehicle) -> Vec<f64> {
    match vehicle {
        Vehicle::MovingForce(forces) => forces.iter().map(|f| f.offset).collect(),
        Vehicle::SprungMass(_) => vec![0.0],
        Vehicle::Maglev(v, lev) => (0..v.magnets.len())
            .flat_map(|j| MagnetPoints::of(v, j, lev).offsets)
            .collect(),
        Vehicle::Train(t) => (0..t.n_magnets())
            .flat_map(|j| MagnetPoints::of_train(t, j).offsets)
            .collect(),
    }
}

/// The rear-most and front-most of `vehicle`'s [`load_offsets`] (m); `(inf, -inf)` when it
/// has no load point.
pub fn load_offset_range(vehicle: &Vehicle) -> (f64, f64) {
    range_of(&load_offsets(vehicle))
}

/// The smallest and largest of `offsets` (`(inf, -inf)` for none).
fn range_of(offsets: &[f64]) -> (f64, f64) {
    offsets
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &o| {
            (a.min(o), b.max(o))
        })
}

/// How the vehicle acts on the guideway.
#[derive(Debug, Clone)]
pub enum Coupling {
    /// Constant forces: loads on the guideway, no connector.
    Forces(Vec<PointForce>),
    /// One spring-damper contact at the reference point (a sprung mass of DOF `dof`):
    /// connector 0, its elongation.
    Contact {
        /// The mass's DOF.
        dof: usize,
    },
    /// Magnets: connector `j` is the gap of magnet `j`, whose DOF is `dof + j`.
    Magnets {
        /// Each magnet's load points.
        magnets: Vec<MagnetPoints>,
        /// DOF of the first magnet.
        dof: usize,
        /// Nominal gap g0 (m).
        nominal_gap: f64,
    },
}

/// The connector laws of a vehicle on a guideway: the contact spring or the magnets.
#[derive(Debug, Clone)]
pub enum Laws {
    /// Spring-damper contacts.
    Springs(Vec<SpringDamper>),
    /// The magnets' levitation laws (ideal current sources under PD control: no state).
    Magnets(MagnetBank),
    /// The magnets' laws with coil and controller state.
    Coils(CoilBank),
}

impl ConnectorLaws for Laws {
    fn force(&self, k: usize, r: f64, rdot: f64) -> Force {
        match self {
            Laws::Springs(s) => s[k].force(r, rdot),
            Laws::Magnets(b) => b.force(k, r, rdot),
            Laws::Coils(b) => b.force(k, r, rdot),
        }
    }
    fn steady(&self, k: usize, r: f64, rdot: f64) -> Force {
        match self {
            Laws::Coils(b) => b.steady(k, r, rdot),
            _ => self.force(k, r, rdot),
        }
    }
    fn trial(&self, k: usize, r: f64, rdot: f64, dt: f64) -> Force {
        match self {
            Laws::Coils(b) => b.trial(k, r, rdot, dt),
            _ => self.force(k, r, rdot),
        }
    }
    fn has_state(&self) -> bool {
        matches!(self, Laws::Coils(_))
    }
    fn commit(&mut self, law: &[usize], r: &[f64], rdot: &[f64], dt: f64) {
        if let Laws::Coils(b) = self {
            b.commit(law, r, rdot, dt)
        }
    }
    fn settle(&mut self, law: &[usize], r: &[f64], rdot: &[f64]) {
        if let Laws::Coils(b) = self {
            b.settle(law, r, rdot)
        }
    }
    fn sense(&mut self, x: &[f64], v: &[f64], a: &[f64]) {
        if let Laws::Coils(b) = self {
            b.sense(x, v, a)
        }
    }
    #[inline(always)]
    fn trials(
        &self,
        law: &[usize],
        r: &[f64],
        rdot: &[f64],
        dt: f64,
        out: (&mut [f64], &mut [f64], &mut [f64]),
    ) {
        match self {
            Laws::Springs(s) => s.trials(law, r, rdot, dt, out),
            Laws::Magnets(b) => b.trials(law, r, rdot, dt, out),
            Laws::Coils(b) => b.trials(law, r, rdot, dt, out),
        }
    }
}

/// The vehicle's load points on the guideway, and the connectors and loads they give.
#[derive(Debug)]
pub struct Interaction {
    coupling: Coupling,
    /// The levitation surface.
    surface: Surface,
    /// Offsets of every load point from the reference point, in the order of the coupling: the
    /// forces, the contact, or each magnet's points magnet by magnet.
    offsets: Vec<f64>,
    /// For each load point, an earlier point at the same offset (located once for both).
    same_as: Vec<Option<usize>>,
    /// For each load point, the span it was found on last (a search hint).
    hints: Vec<usize>,
    /// Where each load point is this step.
    locations: Vec<Option<Location>>,
    /// The structure of each load point when the connectors were last built (magnets).
    layout: Vec<Option<usize>>,
    touched: Vec<bool>,
    /// DOF offset of each structure's modes in the system.
    structure_offsets: Vec<usize>,
    /// Structures active in the last step (all of them before the first), and a spare list.
    active: Vec<usize>,
    spare: Vec<usize>,
    /// The reference position (m) of the last gaps set over a surface that is not flat, and
    /// where the row of the surface under the magnets there starts in `ahead.values`, for
    /// recording without evaluating the profile again.
    under_magnets: (f64, usize),
    /// The magnets' points grouped by rail, so that the surface is sampled once per rail.
    rail_points: Vec<RailPoints>,
    /// The surface under every magnet at the time steps ahead.
    ahead: Ahead,
}

/// Rows of the surface under the magnets sampled in one pass, [`Ahead::ROWS`] time steps at
/// a time ([`Interaction::prepare_step`]): the time loop's step `k` ends at `k dt` and the
/// motion is prescribed, so where every magnet will be is known in advance. The sampling runs
/// as one loop per load point along the rows (four rows at a time where the CPU has AVX2), not
/// as a few points at every step among the solver's work; the values are the same bit for bit.
#[derive(Debug, Default)]
struct Ahead {
    /// Magnets in a row.
    n: usize,
    /// The time step (s) and the index of the step of the first row.
    dt: f64,
    first: u64,
    /// The rows held (0 before the first pass).
    rows: u64,
    /// `(elevation (m), slope (-))` under magnet `j` in row `r`: `values[r * n_magnets + j]`.
    values: Vec<(f64, f64)>,
    /// The reference point's position (m) in each row.
    x_refs: Vec<f64>,
}

impl Ahead {
    /// Time steps sampled in one pass.
    const ROWS: u64 = 32;

    /// Where the row of step `step` starts in `values`, if it is held.
    #[inline(always)]
    fn row(&self, step: u64, dt: f64) -> Option<usize> {
        let r = step.wrapping_sub(self.first);
        (r < self.rows && dt == self.dt).then_some(r as usize * self.n)
    }
}

/// The load points of the magnets on one rail.
#[derive(Debug)]
struct RailPoints {
    rail: Rail,
    /// Offsets from the reference point (m), magnet by magnet.
    offsets: Vec<f64>,
    /// Each magnet on the rail, the range of its points in `offsets` and their weight.
    magnets: Vec<(usize, std::ops::Range<usize>, f64)>,
    /// `(elevation, slope)` at each point, last sampled (at several reference positions: row
    /// by row).
    values: Vec<(f64, f64)>,
    /// Every magnet is one point of weight 1 (its value is the point's).
    single: bool,
}

impl RailPoints {
    /// The points of `magnets`, rail by rail (in order of first appearance).
    fn of(magnets: &[MagnetPoints]) -> Vec<Self> {
        let mut groups: Vec<RailPoints> = Vec::new();
        for (j, p) in magnets.iter().enumerate() {
            let at = match groups.iter().position(|g| g.rail == p.rail) {
                Some(at) => at,
                None => {
                    groups.push(RailPoints {
                        rail: p.rail,
                        offsets: Vec::new(),
                        magnets: Vec::new(),
                        values: Vec::new(),
                        single: true,
                    });
                    groups.len() - 1
                }
            };
            let g = &mut groups[at];
            let at = g.offsets.len();
            g.magnets.push((j, at..at + p.offsets.len(), p.weight));
            g.offsets.extend(&p.offsets);
            g.single &= p.offsets.len() == 1 && p.weight == 1.0;
        }
        groups
    }
}

impl Interaction {
    /// The interaction of `coupling` with a guideway whose structure `s` has its modes at DOF
    /// `structure_offsets[s]` of the system, on the surface `surface`.
    pub fn new(mut coupling: Coupling, surface: Surface, structure_offsets: Vec<usize>) -> Self {
        let n_structures = structure_offsets.len();
        if let Coupling::Magnets { magnets, .. } = &mut coupling {
            for j in 0..magnets.len() {
                let p = &magnets[j];
                let same = magnets[..j]
                    .iter()
                    .position(|q| q.same_as.is_none() && q.offsets == p.offsets && q.weight == p.weight);
                magnets[j].same_as = same;
            }
        }
        let offsets: Vec<f64> = match &coupling {
            Coupling::Forces(forces) => forces.iter().map(|f| f.offset).collect(),
            Coupling::Contact { .. } => vec![0.0],
            Coupling::Magnets { magnets, .. } => {
                magnets.iter().flat_map(|p| p.offsets.iter().copied()).collect()
            }
        };
        let n = offsets.len();
        let (rail_points, n_magnets) = match &coupling {
            Coupling::Magnets { magnets, .. } => (RailPoints::of(magnets), magnets.len()),
            _ => (Vec::new(), 0),
        };
        Self {
            coupling,
            surface,
            same_as: (0..n)
                .map(|i| offsets[..i].iter().position(|&o| o == offsets[i]))
                .collect(),
            offsets,
            hints: vec![0; n],
            locations: vec![None; n],
            layout: Vec::new(),
            touched: vec![false; n_structures],
            structure_offsets,
            active: (0..n_structures).collect(),
            spare: Vec::new(),
            under_magnets: (f64::NAN, 0),
            rail_points,
            ahead: Ahead {
                n: n_magnets,
                ..Ahead::default()
            },
        }
    }

    /// How the vehicle acts on the guideway.
    pub fn coupling(&self) -> &Coupling {
        &self.coupling
    }

    /// The magnets' load points (empty unless the coupling is by magnets).
    pub fn magnets(&self) -> &[MagnetPoints] {
        match &self.coupling {
            Coupling::Magnets { magnets, .. } => magnets,
            _ => &[],
        }
    }

    /// The rear-most and front-most offsets of the load points from the reference point (m).
    pub fn offset_range(&self) -> (f64, f64) {
        range_of(&self.offsets)
    }

    /// The levitation surface's elevation (m, up) and slope (-) on `rail` at `x` (m).
    pub fn surface_at(&self, rail: Rail, x: f64) -> (f64, f64) {
        self.surface.at(rail, x)
    }

    /// The levitation surface.
    pub fn surface(&self) -> &Surface {
        &self.surface
    }

    /// [`Interaction::surface_under_magnet`] of magnets `first..first + out.len()`.
    pub fn surface_under_magnets(&self, first: usize, x_ref: f64, out: &mut [f64]) {
        match self
            .last_row(x_ref)
            .and_then(|row| row.get(first..first + out.len()))
        {
            Some(row) => out.iter_mut().zip(row).for_each(|(o, &(h, _))| *o = h),
            None => {
                for (j, o) in out.iter_mut().enumerate() {
                    *o = self.surface_under_magnet(first + j, x_ref);
                }
            }
        }
    }

    /// The surface `(elevation, slope)` under each magnet as the last gaps were set, if that
    /// was with the reference point at `x_ref` (m).
    fn last_row(&self, x_ref: f64) -> Option<&[(f64, f64)]> {
        let (x_last, start) = self.under_magnets;
        (x_last == x_ref)
            .then(|| self.ahead.values.get(start..start + self.ahead.n))
            .flatten()
    }

    /// The surface elevation under magnet `j` (m, up), the mean over its points, with the
    /// reference point at `x_ref` (m).
    pub fn surface_under_magnet(&self, j: usize, x_ref: f64) -> f64 {
        if let Some(&(h, _)) = self.last_row(x_ref).and_then(|row| row.get(j)) {
            return h;
        }
        let p = &self.magnets()[j];
        let mut h = 0.0;
        for &o in &p.offsets {
            h += p.weight * self.surface.at(p.rail, x_ref + o).0;
        }
        h
    }

    /// Set the loads, connectors and active structures of `sys` for time `t` (s), the vehicle's
    /// reference point moving by `motion` over guideway `g`.
    ///
    /// Marked `#[inline(always)]` so that a caller inside [`crate::solver::kernels::Simd::run`]
    /// gets it compiled for AVX2.
    #[inline(always)]
    pub fn prepare<L: ConnectorLaws>(
        &mut self,
        t: f64,
        motion: &Motion,
        g: &Guideway,
        sys: &mut CoupledSystem<L>,
    ) {
        self.prepare_at(t, None, motion, g, sys)
    }

    /// [`Interaction::prepare`] for the time loop's next step, which ends at
    /// `sys.next_time()`: the surface under the magnets is read from rows sampled ahead along
    /// `motion` (32 steps in one pass), which must be the same motion at every step of the run.
    /// The same values as `prepare` at that time, bit for bit.
    #[inline(always)]
    pub fn prepare_step<L: ConnectorLaws>(
        &mut self,
        motion: &Motion,
        g: &Guideway,
        sys: &mut CoupledSystem<L>,
    ) {
        let step = (sys.steps() + 1, sys.dt());
        self.prepare_at(sys.next_time(), Some(step), motion, g, sys)
    }

    /// [`Interaction::prepare`] at `t`, which is the end of step `step = (k, dt)` of the time
    /// loop if given (`t = k dt`).
    #[inline(always)]
    fn prepare_at<L: ConnectorLaws>(
        &mut self,
        t: f64,
        step: Option<(u64, f64)>,
        motion: &Motion,
        g: &Guideway,
        sys: &mut CoupledSystem<L>,
    ) {
        let x_ref = motion.position(t);
        let v = motion.speed_at(t);
        self.locate(x_ref, g, sys);
        match &self.coupling {
            Coupling::Forces(forces) => {
                sys.edit_connectors().clear();
                for (f, loc) in forces.iter().zip(&self.locations) {
                    if let Some(l) = loc {
                        let o = self.structure_offsets[l.structure];
                        let n = g.structures[l.structure].n_modes();
                        g.add_mode_values(l, f.force, &mut sys.f_ext[o..o + n]);
                    }
                }
            }
            &Coupling::Contact { dof } => {
                // r = z - (s - w) = z - s + sum phi q (spring elongation), tension positive.
                let mut e = sys.edit_connectors();
                e.clear();
                e.begin(0.0, 0);
                e.term(dof, 1.0);
                if !self.surface.is_flat() {
                    let (h, slope) = self.surface.at(Rail::Centre, x_ref);
                    e.set_offsets(0, -h, -v * slope);
                }
                if let Some(l) = &self.locations[0] {
                    let o = self.structure_offsets[l.structure];
                    let n = g.structures[l.structure].n_modes();
                    let (val, rate) = e.runs_mut(o, n);
                    g.add_mode_values_and_slopes(l, 1.0, val, v, rate);
                }
            }
            Coupling::Magnets { .. } => {
                let ahead = step.map(|(k, dt)| (k, dt, motion));
                self.magnet_gaps(x_ref, v, ahead, g, sys)
            }
        }
    }

    /// Locate every load point once; a structure is active while a point is on it. Only the
    /// structures active last step or touched now are visited (long routes).
    #[inline(always)]
    fn locate<L: ConnectorLaws>(&mut self, x_ref: f64, g: &Guideway, sys: &mut CoupledSystem<L>) {
        let mut now = std::mem::take(&mut self.spare);
        now.clear();
        for i in 0..self.locations.len() {
            if self.same_as[i].is_some() {
                continue;
            }
            let loc = g.locate_near(x_ref + self.offsets[i], &mut self.hints[i]);
            if let Some(l) = &loc {
                if !self.touched[l.structure] {
                    self.touched[l.structure] = true;
                    now.push(l.structure);
                }
            }
            self.locations[i] = loc;
        }
        // Points at the offset of an earlier one share its location (copied after all are
        // written, not read back just after each write).
        for i in 0..self.locations.len() {
            if let Some(k) = self.same_as[i] {
                self.locations[i] = self.locations[k];
            }
        }
        for &s in &self.active {
            if !self.touched[s] {
                sys.set_active(s, false);
            }
        }
        for &s in &now {
            sys.set_active(s, true);
            let o = self.structure_offsets[s];
            let n = g.structures[s].n_modes();
            sys.f_ext[o..o + n].iter_mut().for_each(|f| *f = 0.0);
            self.touched[s] = false;
        }
        self.spare = std::mem::replace(&mut self.active, now);
    }

    /// The magnets' gap connectors: while every point stays on the structure it was on, the
    /// guideway coefficients are rewritten in place; otherwise the connectors are rebuilt.
    #[inline(always)]
    fn magnet_gaps<L: ConnectorLaws>(
        &mut self,
        x_ref: f64,
        v: f64,
        ahead: Option<(u64, f64, &Motion)>,
        g: &Guideway,
        sys: &mut CoupledSystem<L>,
    ) {
        let Coupling::Magnets {
            magnets,
            dof,
            nominal_gap: g0,
        } = &self.coupling
        else {
            return;
        };
        let offsets = &self.structure_offsets;
        let structure_of = |l: &Option<Location>| l.as_ref().map(|l| l.structure);
        let same_layout = self.layout.len() == self.locations.len()
            && self
                .locations
                .iter()
                .zip(&self.layout)
                .all(|(l, s)| structure_of(l) == *s);
        let mut e = sys.edit_connectors();
        let mut rewritten = same_layout;
        if same_layout {
            let mut first = 0;
            'magnets: for (j, p) in magnets.iter().enumerate() {
                let points = &self.locations[first..first + p.offsets.len()];
                first += p.offsets.len();
                if p.same_as.is_some() {
                    continue;
                }
                for (i, l) in points.iter().enumerate() {
                    let Some(l) = l else { continue };
                    let (o, n) = (offsets[l.structure], g.structures[l.structure].n_modes());
                    let Some((val, rate)) = e.own_runs_mut(j, o, n) else {
                        rewritten = false;
                        break 'magnets;
                    };
                    // Points on one structure share its runs: written by the first, added
                    // to by the others.
                    if points[..i].iter().flatten().any(|q| q.structure == l.structure) {
                        g.add_mode_values_and_slopes(l, -p.weight, val, -p.weight * v, rate);
                    } else {
                        g.set_mode_values_and_slopes(l, -p.weight, val, -p.weight * v, rate);
                    }
                }
            }
        }
        if !rewritten {
            e.clear();
            let mut locs = self.locations.iter();
            for (j, p) in magnets.iter().enumerate() {
                e.begin(*g0, j);
                e.term(dof + j, -1.0);
                for l in locs.by_ref().take(p.offsets.len()).flatten() {
                    let (o, n) = (offsets[l.structure], g.structures[l.structure].n_modes());
                    if let Some(k) = p.same_as {
                        e.share(k, o, n);
                    } else {
                        let (val, rate) = e.runs_mut(o, n);
                        g.add_mode_values_and_slopes(l, -p.weight, val, -p.weight * v, rate);
                    }
                }
            }
            self.layout.clear();
            self.layout.extend(self.locations.iter().map(structure_of));
        }
        if !self.surface.is_flat() {
            let g0 = *g0;
            self.surface_offsets(x_ref, v, ahead, g0, &mut e);
        }
    }

    /// Set the gap connectors' offsets to `g0 + h` (m) and `v h'` (m/s), with `h` the surface
    /// under each magnet with the reference point at `x_ref` (m), moving at `v` (m/s).
    #[inline(always)]
    fn surface_offsets(
        &mut self,
        x_ref: f64,
        v: f64,
        ahead: Option<(u64, f64, &Motion)>,
        g0: f64,
        e: &mut ConnectorEditor,
    ) {
        let start = self.surface_row(x_ref, ahead);
        self.under_magnets = (x_ref, start);
        let a = &self.ahead;
        for (j, &(h, slope)) in a.values[start..start + a.n].iter().enumerate() {
            e.set_offsets(j, g0 + h, v * slope);
        }
    }

    /// Where the row of the surface under the magnets with the reference point at `x_ref` (m)
    /// starts in `ahead.values`. With `ahead = (k, dt, motion)`, `x_ref` is
    /// `motion.position(k dt)`: the row sampled ahead (the next 32 sampled now if step `k` is
    /// not held). Without, `x_ref` alone is sampled, in place of the rows held.
    #[inline(always)]
    fn surface_row(&mut self, x_ref: f64, ahead: Option<(u64, f64, &Motion)>) -> usize {
        let Some((step, dt, motion)) = ahead else {
            self.sample_rows(&[x_ref], (0, 0, 0.0));
            return 0;
        };
        match self.ahead.row(step, dt) {
            Some(start) => start,
            None => {
                self.sample_ahead(step, dt, motion);
                0
            }
        }
    }

    /// Sample the surface under the magnets for [`Ahead::ROWS`] steps from step `first`.
    #[inline(never)]
    fn sample_ahead(&mut self, first: u64, dt: f64, motion: &Motion) {
        let mut x_refs = std::mem::take(&mut self.ahead.x_refs);
        x_refs.clear();
        x_refs.extend((first..first + Ahead::ROWS).map(|k| motion.position(k as f64 * dt)));
        self.sample_rows(&x_refs, (first, Ahead::ROWS, dt));
        self.ahead.x_refs = x_refs;
    }

    /// Sample the surface under the magnets with the reference point at each of `x_refs` into
    /// the rows of `ahead`, held as `(first step, rows, dt)`.
    fn sample_rows(&mut self, x_refs: &[f64], (first, rows, dt): (u64, u64, f64)) {
        let a = &mut self.ahead;
        a.values.resize(x_refs.len() * a.n, (0.0, 0.0));
        sample_magnets(&self.surface, &mut self.rail_points, x_refs, &mut a.values);
        (a.first, a.rows, a.dt) = (first, rows, dt);
    }
}

/// The surface `(elevation (m), slope (-))` under every magnet, the weighted mean over its
/// points, with the reference point at `x_refs[r]` (m): magnet `j` into `out[r * n + j]`, with
/// `n` magnets.
#[inline(always)]
fn sample_magnets(surface: &Surface, rail_points: &mut [RailPoints], x_refs: &[f64], out: &mut [(f64, f64)]) {
    let n = out.len() / x_refs.len().max(1);
    for g in rail_points {
        let np = g.offsets.len().max(1);
        g.values.resize(x_refs.len() * np, (0.0, 0.0));
        surface.sample(g.rail, x_refs, &g.offsets, &mut g.values);
        for (values, row) in g.values.chunks_exact(np).zip(out.chunks_exact_mut(n.max(1))) {
            if g.single {
                for (&(j, ..), &v) in g.magnets.iter().zip(values) {
                    row[j] = v;
                }
                continue;
            }
            for (j, points, w) in &g.magnets {
                let (mut h, mut slope) = (0.0, 0.0);
                for &(hi, si) in &values[points.clone()] {
                    h += w * hi;
                    slope += w * si;
                }
                row[*j] = (h, slope);
            }
        }
    }
}
