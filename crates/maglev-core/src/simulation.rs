//! Model assembly, the time loop and the recorded signals.
//!
//! Data flow: [`Scenario`] -> [`Model::new`] (guideway FE and modes, vehicle matrices, bias
//! currents, coupled system) -> [`Model::run`] (static equilibrium at t = 0, then Newmark steps)
//! -> [`Record`] (named signals) -> [`Summary`] (post-processing).

use crate::diagnostics::{self, Derived, PsdRequest, Warning};
use crate::guideway::{Guideway, GuidewaySpec, Location, Structure};
use crate::levitation::{Levitation, MagnetBank, OperatingPoint};
use crate::motion::SpeedProfile;
use crate::problem::{Checker, Problem};
use crate::solver::{BlockSpec, CoupledSystem, SpringDamper, StepError};
use crate::vehicle::{MaglevVehicle, PointForce, Vehicle, G};

mod failure;
pub use failure::Failure;

/// A structure in free vibration is set to rest once its deflection bound falls below this (m):
/// a nanometre, a millionth of the deflections of interest.
pub const REST_DEFLECTION: f64 = 1e-9;

/// Time stepping and output settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// Simulated duration (s).
    pub duration: f64,
    /// Integration time step (s).
    pub time_step: f64,
    /// Interval between recorded rows (s); a whole multiple of the time step.
    pub output_interval: f64,
}

/// Everything a run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name (used for the default output folder).
    pub name: String,
    /// Guideway.
    pub guideway: GuidewaySpec,
    /// Vehicle.
    pub vehicle: Vehicle,
    /// Motion of the vehicle's reference point.
    pub motion: SpeedProfile,
    /// Time stepping.
    pub run: RunSettings,
}

impl RunSettings {
    /// Check the settings, adding each problem to `c`.
    pub fn validate(&self, c: &mut Checker) {
        c.positive("run.duration", self.duration);
        c.positive("run.time_step", self.time_step);
        c.positive("run.output_interval", self.output_interval);
        let (dt, oi) = (self.time_step, self.output_interval);
        if dt.is_finite() && oi.is_finite() && dt > 0.0 && oi > 0.0 {
            let ratio = oi / dt;
            if ratio.round() < 1.0 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
                c.push(
                    "run.output_interval",
                    format!("must be a whole multiple of run.time_step ({dt} s)"),
                );
            }
            if self.duration.is_finite() && self.duration / dt > 1e9 {
                c.push(
                    "run.time_step",
                    "gives more than 1e9 steps for run.duration: use a larger step",
                );
            }
        }
    }
}

impl Scenario {
    /// Every problem with the scenario's physical quantities, each naming its key.
    pub fn validate(&self) -> Vec<Problem> {
        let mut c = Checker::default();
        self.guideway.validate(&mut c);
        self.vehicle.validate(&mut c);
        self.motion.validate(&mut c);
        self.run.validate(&mut c);
        c.problems
    }
}

/// Why a model could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A quantity that cannot describe a physical system, named by its scenario key.
    #[error(transparent)]
    Invalid(#[from] Problem),
    /// No static equilibrium could be found at t = 0.
    #[error("no static equilibrium at t = 0 ({0}): look for extreme values among guideway.*, vehicle.* and levitation.*")]
    Equilibrium(StepError),
}

/// Recorded signals: one row per output instant, columns named by [`Record::channels`].
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Column names.
    pub channels: Vec<String>,
    /// Row-major values, `rows * channels.len()`.
    pub data: Vec<f64>,
}

impl Record {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        if self.channels.is_empty() {
            0
        } else {
            self.data.len() / self.channels.len()
        }
    }
    /// Index of a channel.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c == name)
    }
    /// A column as a vector, if present.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.index(name)?;
        let n = self.channels.len();
        Some(self.data.chunks_exact(n).map(|r| r[i]).collect())
    }
}

/// Per-span figures of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SpanSummary {
    /// Largest mid-span deflection (m, downward).
    pub midspan_max_deflection: f64,
    /// Smallest (most upward) mid-span deflection (m, downward positive).
    pub midspan_min_deflection: f64,
    /// Largest static mid-span deflection under the same loads at any vehicle position (m).
    pub static_midspan_deflection: f64,
    /// Dynamic amplification factor `midspan_max_deflection / static_midspan_deflection`.
    pub dynamic_amplification: f64,
}

/// Scalar results of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Simulated time reached (s).
    pub simulated_time: f64,
    /// Per span, in travel order.
    pub spans: Vec<SpanSummary>,
    /// Largest |vertical body acceleration| (m/s^2), when the vehicle has a body.
    pub max_abs_body_accel: Option<f64>,
    /// Smallest and largest air gap over all magnets (m), for a maglev.
    pub gap_range: Option<(f64, f64)>,
    /// Number of time steps taken.
    pub steps: u64,
    /// Settings that make the results suspect ([`diagnostics::warnings`]).
    pub warnings: Vec<Warning>,
}

/// Result of a run: the signals, the summary, and the failure if the run stopped early.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput {
    /// Signals.
    pub record: Record,
    /// Scalars.
    pub summary: Summary,
    /// `None` if the run completed.
    pub failure: Option<Failure>,
}

/// Progress report passed to the observer of [`Model::run_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Simulated time (s).
    pub time: f64,
    /// Run duration (s).
    pub duration: f64,
    /// Vehicle speed (m/s).
    pub speed: f64,
}

/// A magnet's load points: offsets from the reference point and weights (sum 1).
#[derive(Debug, Clone)]
struct MagnetPoints {
    offsets: Vec<f64>,
    weight: f64,
    /// An earlier magnet with the same points (side by side over the beam): its guideway
    /// coefficients are shared instead of recomputed.
    same_as: Option<usize>,
}

/// The assembled model, ready to run.
pub struct Model {
    /// The scenario it was built from.
    pub scenario: Scenario,
    /// Guideway FE model and modes.
    pub guideway: Guideway,
    system: CoupledSystem,
    vehicle_offset: usize,
    stride: u64,
    n_steps: u64,
    /// Operating points of the magnets (maglev only).
    pub operating_points: Vec<OperatingPoint>,
    laws: MagnetBank,
    magnet_points: Vec<MagnetPoints>,
    midspan: Vec<(Location, Vec<f64>)>,
    /// Per structure, `max |phi_m|` of each mode (m), for the rest test of spans left behind.
    mode_peaks: Vec<Vec<f64>>,
    /// Output rows written so far.
    rows_written: u64,
    /// Offsets of every load point from the reference point, in the order `prepare` uses them:
    /// the forces, the sprung mass's contact, or each magnet's points magnet by magnet.
    point_offsets: Vec<f64>,
    /// For each load point, the span it was found on last (a search hint).
    span_hints: Vec<usize>,
    /// For each load point, an earlier point at the same offset (located once for both).
    point_same_as: Vec<Option<usize>>,
    /// Figures derived from the model (modes, levitation, time step), computed once on demand.
    derived: std::cell::OnceCell<Derived>,
    /// Where each load point is this step (scratch).
    locations: Vec<Option<Location>>,
    /// The structure of each load point when the connectors were last built (maglev).
    connector_layout: Vec<Option<usize>>,
    touched: Vec<bool>,
    /// Structures active in the last step (all of them before the first), and a spare list.
    active_structures: Vec<usize>,
    spare_structures: Vec<usize>,
}

impl Model {
    /// Build the guideway, the vehicle and the coupled system.
    pub fn new(scenario: Scenario) -> Result<Self, ModelError> {
        if let Some(p) = scenario.validate().into_iter().next() {
            return Err(p.into());
        }
        let run = scenario.run;
        let stride = (run.output_interval / run.time_step).round();
        let n_steps = (run.duration / run.time_step - 1e-9).ceil().max(1.0) as u64;
        let guideway = Guideway::new(scenario.guideway.clone())?;
        let mode_peaks = guideway.structures.iter().map(|st| st.mode_peaks()).collect();
        let mut blocks: Vec<BlockSpec> = guideway
            .structures
            .iter()
            .map(|s| BlockSpec::Modal {
                omega: s.omega.clone(),
                zeta: scenario.guideway.damping_ratio,
            })
            .collect();
        let vehicle_offset = guideway.n_modes();
        let mut spring_laws = Vec::new();
        let mut gravity = Vec::new();
        let mut operating_points = Vec::new();
        let mut magnet_laws = Vec::new();
        let mut magnet_points = Vec::new();
        match &scenario.vehicle {
            Vehicle::MovingForce(_) => {}
            Vehicle::SprungMass(s) => {
                blocks.push(BlockSpec::Dense {
                    m: nalgebra::DMatrix::from_element(1, 1, s.mass),
                    c: nalgebra::DMatrix::zeros(1, 1),
                    k: nalgebra::DMatrix::zeros(1, 1),
                });
                gravity = vec![-s.mass * G];
                spring_laws.push(SpringDamper {
                    k: s.stiffness,
                    c: s.damping,
                    r_free: 0.0,
                });
            }
            Vehicle::Maglev(v, lev) => {
                let mats = v.matrices()?;
                let shares = static_shares(v, &mats)?;
                for (j, &f0) in shares.iter().enumerate() {
                    let op = lev.operating_point(f0);
                    let law = lev.magnet_law(&op);
                    magnet_laws.push(law);
                    operating_points.push(op);
                    let mut p = magnet_points_of(v, j, lev);
                    p.same_as = magnet_points.iter().position(|q: &MagnetPoints| {
                        q.same_as.is_none() && q.offsets == p.offsets && q.weight == p.weight
                    });
                    magnet_points.push(p);
                }
                gravity = mats.gravity.clone();
                blocks.push(BlockSpec::Dense {
                    m: mats.m,
                    c: mats.c,
                    k: mats.k,
                });
            }
        }
        let dt = run.time_step;
        let laws = MagnetBank::new(magnet_laws);
        let mut system = if laws.is_empty() {
            CoupledSystem::new(blocks, spring_laws, dt, stride as u64)
        } else {
            CoupledSystem::new(blocks, laws.clone(), dt, stride as u64)
        };
        for (i, g) in gravity.iter().enumerate() {
            system.f_ext[vehicle_offset + i] = *g;
        }
        let max_modes = guideway.structures.iter().map(|s| s.n_modes()).max().unwrap_or(0);
        let midspan = guideway
            .spans
            .iter()
            .map(|sp| {
                let loc = guideway.locate(sp.middle()).expect("mid-span is on the guideway");
                let mut v = vec![0.0; max_modes];
                guideway.mode_values(&loc, &mut v, None);
                (loc, v)
            })
            .collect();
        let n_struct = guideway.structures.len();
        let point_offsets: Vec<f64> = match &scenario.vehicle {
            Vehicle::MovingForce(forces) => forces.iter().map(|f| f.offset).collect(),
            Vehicle::SprungMass(_) => vec![0.0],
            Vehicle::Maglev(..) => magnet_points
                .iter()
                .flat_map(|p| p.offsets.iter().copied())
                .collect(),
        };
        let mut model = Self {
            scenario,
            guideway,
            system,
            vehicle_offset,
            stride: stride as u64,
            n_steps,
            operating_points,
            laws,
            magnet_points,
            midspan,
            mode_peaks,
            rows_written: 0,
            derived: std::cell::OnceCell::new(),
            locations: vec![None; point_offsets.len()],
            connector_layout: Vec::new(),
            span_hints: vec![0; point_offsets.len()],
            point_same_as: (0..point_offsets.len())
                .map(|i| point_offsets[..i].iter().position(|&o| o == point_offsets[i]))
                .collect(),
            point_offsets,
            touched: vec![false; n_struct],
            active_structures: (0..n_struct).collect(),
            spare_structures: Vec::new(),
        };
        model.prepare(0.0);
        model.system.solve_static().map_err(ModelError::Equilibrium)?;
        // Extreme values (a mass of 1e-300 kg) can leave round-off accelerations that overflow:
        // the first recorded row must be finite like every other.
        let mut row = vec![0.0; model.channels().len()];
        model.snapshot(&mut row);
        if !row.iter().all(|v| v.is_finite()) {
            return Err(ModelError::Equilibrium(StepError::NonFinite { time: 0.0 }));
        }
        Ok(model)
    }

    /// Number of output rows of a complete run (the initial state included).
    pub fn output_rows(&self) -> u64 {
        self.n_steps / self.stride + 1
    }

    /// Figures derived from the model ([`Derived::of`]), computed on first use and kept.
    pub fn derived(&self) -> &Derived {
        self.derived.get_or_init(|| Derived::of(self))
    }

    /// Settings that make the results suspect ([`diagnostics::warnings`] with the default PSD
    /// request).
    pub fn warnings(&self) -> Vec<Warning> {
        diagnostics::warnings(self, self.derived(), &PsdRequest::default())
    }

    /// The coupled system (state, forces) at the current time.
    pub fn system(&self) -> &CoupledSystem {
        &self.system
    }

    /// Static point loads of the vehicle, `(offset from reference point, force down)`.
    pub fn static_loads(&self) -> Vec<PointForce> {
        match &self.scenario.vehicle {
            Vehicle::MovingForce(f) => f.clone(),
            Vehicle::SprungMass(s) => vec![PointForce {
                offset: 0.0,
                force: s.mass * G,
            }],
            Vehicle::Maglev(..) => self
                .magnet_points
                .iter()
                .zip(&self.operating_points)
                .flat_map(|(p, op)| {
                    p.offsets.iter().map(move |&o| PointForce {
                        offset: o,
                        force: op.static_force * p.weight,
                    })
                })
                .collect(),
        }
    }

    /// Set loads, connectors and active structures for time `t`.
    fn prepare(&mut self, t: f64) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.prepare_avx2(t) };
        }
        self.prepare_portable(t)
    }

    /// [`Model::prepare`] compiled for AVX2: the same results bit for bit (see
    /// [`CoupledSystem::step`]).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn prepare_avx2(&mut self, t: f64) {
        self.prepare_portable(t)
    }

    #[inline(always)]
    fn prepare_portable(&mut self, t: f64) {
        let motion = self.scenario.motion;
        let x_ref = motion.position(t);
        let v = motion.speed_at(t);
        let g = &self.guideway;
        let sys = &mut self.system;
        // Locate every load point once; a structure is active while a point is on it. Only the
        // structures active last step or touched now are visited (long routes).
        let mut now = std::mem::take(&mut self.spare_structures);
        now.clear();
        for i in 0..self.locations.len() {
            if self.point_same_as[i].is_some() {
                continue;
            }
            let loc = g.locate_near(x_ref + self.point_offsets[i], &mut self.span_hints[i]);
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
            if let Some(k) = self.point_same_as[i] {
                self.locations[i] = self.locations[k];
            }
        }
        for &s in &self.active_structures {
            if !self.touched[s] {
                sys.set_active(s, false);
            }
        }
        for &s in &now {
            sys.set_active(s, true);
            let o = sys.block_offset(s);
            let n = g.structures[s].n_modes();
            sys.f_ext[o..o + n].iter_mut().for_each(|f| *f = 0.0);
            self.touched[s] = false;
        }
        self.spare_structures = std::mem::replace(&mut self.active_structures, now);
        let mut locs = self.locations.iter();
        match &self.scenario.vehicle {
            Vehicle::MovingForce(forces) => {
                sys.connectors.clear();
                for (f, loc) in forces.iter().zip(locs) {
                    if let Some(l) = loc {
                        let o = sys.block_offset(l.structure);
                        let n = g.structures[l.structure].n_modes();
                        g.add_mode_values(l, f.force, &mut sys.f_ext[o..o + n]);
                    }
                }
            }
            Vehicle::SprungMass(_) => {
                // r = z - w_up = z + sum phi q (spring elongation), tension positive.
                sys.connectors.clear();
                sys.connectors.begin(0.0, 0);
                sys.connectors.term(self.vehicle_offset, 1.0);
                if let Some(Some(l)) = locs.next() {
                    let o = sys.block_offset(l.structure);
                    let n = g.structures[l.structure].n_modes();
                    let (val, rate) = sys.connectors.runs_mut(o, n);
                    g.add_mode_values_and_slopes(l, 1.0, val, v, rate);
                }
            }
            Vehicle::Maglev(..) => {
                // r = gap = g0 + w_up - u = g0 - sum phi q - u.
                let structure_of = |l: &Option<Location>| l.as_ref().map(|l| l.structure);
                let same_layout = self.connector_layout.len() == self.locations.len()
                    && self
                        .locations
                        .iter()
                        .zip(&self.connector_layout)
                        .all(|(l, s)| structure_of(l) == *s);
                // While every point stays on the structure it was on, the guideway coefficients
                // are rewritten in place; otherwise the connectors are rebuilt.
                let mut rewritten = same_layout;
                if same_layout {
                    let mut first = 0;
                    'magnets: for (j, p) in self.magnet_points.iter().enumerate() {
                        let points = &self.locations[first..first + p.offsets.len()];
                        first += p.offsets.len();
                        if p.same_as.is_some() {
                            continue;
                        }
                        for (i, l) in points.iter().enumerate() {
                            let Some(l) = l else { continue };
                            let o = sys.block_offset(l.structure);
                            let n = g.structures[l.structure].n_modes();
                            let Some((val, rate)) = sys.connectors.own_runs_mut(j, o, n) else {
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
                    sys.connectors.clear();
                    let g0 = self.laws.nominal_gap();
                    for (j, p) in self.magnet_points.iter().enumerate() {
                        sys.connectors.begin(g0, j);
                        sys.connectors.term(self.vehicle_offset + j, -1.0);
                        for l in locs.by_ref().take(p.offsets.len()).flatten() {
                            let o = sys.block_offset(l.structure);
                            let n = g.structures[l.structure].n_modes();
                            if let Some(k) = p.same_as {
                                sys.connectors.share(k, o, n);
                            } else {
                                let (val, rate) = sys.connectors.runs_mut(o, n);
                                g.add_mode_values_and_slopes(l, -p.weight, val, -p.weight * v, rate);
                            }
                        }
                    }
                    self.connector_layout.clear();
                    self.connector_layout
                        .extend(self.locations.iter().map(structure_of));
                }
            }
        }
    }

    /// Run to the end (or the first physical failure).
    pub fn run(self) -> RunOutput {
        self.run_with(|_| {})
    }

    /// Run, calling `observer` about every 1% of the duration.
    pub fn run_with(mut self, mut observer: impl FnMut(Progress)) -> RunOutput {
        let channels = self.channels();
        let width = channels.len();
        let mut data = Vec::with_capacity(width * (self.n_steps / self.stride + 2) as usize);
        self.append_row(&mut data, width);
        let mut failure = self.check_failure();
        let report_every = (self.n_steps / 100).max(1);
        let dt = self.scenario.run.time_step;
        let mut step = 0;
        // Steps to the next output row and the next progress report (no division per step).
        let (mut to_row, mut to_report) = (self.stride, report_every);
        while failure.is_none() && step < self.n_steps {
            let t_new = (step + 1) as f64 * dt;
            self.prepare(t_new);
            if let Err(e) = self.system.step() {
                failure = Some(self.step_failure(&e, t_new));
                break;
            }
            // Keep time an exact multiple of dt (no drift from repeated addition).
            self.system.time = t_new;
            step += 1;
            failure = self.check_failure();
            to_row -= 1;
            if to_row == 0 || failure.is_some() {
                to_row = self.stride;
                // A row that is not finite everywhere is dropped.
                let at = self.append_row(&mut data, width);
                if !data[at..].iter().fold(true, |ok, v| ok & v.is_finite()) {
                    data.truncate(at);
                }
            }
            to_report -= 1;
            if to_report == 0 {
                to_report = report_every;
                observer(Progress {
                    time: t_new,
                    duration: self.scenario.run.duration,
                    speed: self.scenario.motion.speed_at(t_new),
                });
            }
        }
        let record = Record { channels, data };
        let summary = self.summarize(&record);
        RunOutput {
            record,
            summary,
            failure,
        }
    }

    fn n_spans(&self) -> usize {
        self.guideway.spans.len()
    }

    /// Names of the recorded channels.
    pub fn channels(&self) -> Vec<String> {
        let mut c: Vec<String> = vec!["time".into(), "position".into(), "speed".into()];
        c.extend((1..=self.n_spans()).map(|k| format!("deflection_mid_{k}")));
        match &self.scenario.vehicle {
            Vehicle::MovingForce(_) => {}
            Vehicle::SprungMass(_) => {
                c.extend(["body_accel", "body_displacement", "contact_force"].map(String::from));
            }
            Vehicle::Maglev(v, _) => {
                let n = v.magnets.len();
                c.extend((1..=n).map(|j| format!("gap_{j}")));
                c.extend((1..=n).map(|j| format!("current_{j}")));
                c.extend((1..=n).map(|j| format!("force_{j}")));
                c.extend(["body_accel", "body_heave", "body_pitch", "body_roll"].map(String::from));
                for b in 1..=v.bogies.len() {
                    c.extend([
                        format!("bogie_{b}_heave"),
                        format!("bogie_{b}_pitch"),
                        format!("bogie_{b}_roll"),
                    ]);
                }
            }
        }
        c
    }

    /// Structures in free vibration whose deflection can no longer reach [`REST_DEFLECTION`]
    /// anywhere are set to rest, so that a long route costs the same per second as a short
    /// one. Bound: `sum_m max|phi_m| sqrt(q_m^2 + (q_m' / omega_m)^2)`.
    fn rest_spans_left_behind(&mut self) {
        for (s, st) in self.guideway.structures.iter().enumerate() {
            let sys = &self.system;
            if sys.is_active(s) || sys.is_at_rest(s) {
                continue;
            }
            let o = sys.block_offset(s);
            let (x, v) = (
                &sys.state.x[o..o + st.n_modes()],
                &sys.state.v[o..o + st.n_modes()],
            );
            let bound: f64 = (0..st.n_modes())
                .map(|m| self.mode_peaks[s][m] * (x[m] * x[m] + (v[m] / st.omega[m]).powi(2)).sqrt())
                .sum();
            if bound < REST_DEFLECTION {
                self.system.put_to_rest(s);
            }
        }
    }

    /// Append the current output row (`width` channels) to `data`, written in place; returns
    /// where it starts.
    fn append_row(&mut self, data: &mut Vec<f64>, width: usize) -> usize {
        let at = data.len();
        data.resize(at + width, 0.0);
        self.snapshot(&mut data[at..]);
        at
    }

    fn snapshot(&mut self, row: &mut [f64]) {
        let t = self.system.time;
        // The output reads displacements only.
        self.system.sync_displacements();
        // Every 16th row is often enough to find spans that have come to rest.
        if self.rows_written % 16 == 0 {
            self.rest_spans_left_behind();
        }
        self.rows_written += 1;
        let m = &self.scenario.motion;
        row[0] = t;
        row[1] = m.position(t);
        row[2] = m.speed_at(t);
        let x = &self.system.state.x;
        for (k, (loc, phi)) in self.midspan.iter().enumerate() {
            row[3 + k] = if self.system.is_at_rest(loc.structure) {
                0.0
            } else {
                let o = self.system.block_offset(loc.structure);
                let n = self.guideway.structures[loc.structure].n_modes();
                crate::solver::dot(&phi[..n], &x[o..o + n])
            };
        }
        let mut c = 3 + self.n_spans();
        let vo = self.vehicle_offset;
        let st = &self.system.state;
        match &self.scenario.vehicle {
            Vehicle::MovingForce(_) => {}
            Vehicle::SprungMass(_) => {
                row[c] = st.a[vo];
                row[c + 1] = st.x[vo];
                row[c + 2] = -self.system.lambda.first().copied().unwrap_or(0.0);
            }
            Vehicle::Maglev(v, _) => {
                let n = v.magnets.len();
                let sys = &self.system;
                row[c..c + n].copy_from_slice(&sys.r[..n]);
                self.laws
                    .currents(&sys.r[..n], &sys.rdot, &mut row[c + n..c + 2 * n]);
                row[c + 2 * n..c + 3 * n].copy_from_slice(&sys.lambda[..n]);
                c += 3 * n;
                let b = vo + v.body_dof();
                row[c] = st.a[b];
                row[c + 1] = st.x[b];
                row[c + 2] = st.x[b + 1];
                row[c + 3] = st.x[b + 2];
                c += 4;
                for bi in 0..v.bogies.len() {
                    let d = vo + v.bogie_dof(bi);
                    row[c + 3 * bi] = st.x[d];
                    row[c + 3 * bi + 1] = st.x[d + 1];
                    row[c + 3 * bi + 2] = st.x[d + 2];
                }
            }
        }
    }

    /// Largest static mid-span deflection of every span under the vehicle's static loads, over
    /// all vehicle positions (full FE stiffness, by reciprocity from unit loads at mid-span).
    pub fn static_midspan_deflections(&self) -> Vec<f64> {
        let loads = self.static_loads();
        let g = &self.guideway;
        let (lo, hi) = loads
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
                (a.min(f.offset), b.max(f.offset))
            });
        let h = g
            .spans
            .iter()
            .map(|s| s.element_length)
            .fold(f64::INFINITY, f64::min)
            / 8.0;
        // Identical structures (a route of equal simply supported spans) have the same
        // references: computed once, for all spans of a structure together.
        let mut done: Vec<(Vec<u64>, Vec<f64>)> = Vec::new();
        let mut out = vec![0.0; g.spans.len()];
        for st in &g.structures {
            let key: Vec<u64> = g.spans[st.spans.clone()]
                .iter()
                .map(|s| s.length.to_bits())
                .collect();
            let i = done.iter().position(|(k, _)| *k == key).unwrap_or_else(|| {
                done.push((key, self.static_midspan_deflections_of(st, &loads, lo, hi, h)));
                done.len() - 1
            });
            out[st.spans.clone()].copy_from_slice(&done[i].1);
        }
        out
    }

    /// The largest static mid-span deflection of each span of structure `st`, over the vehicle
    /// positions that put a load on it.
    fn static_midspan_deflections_of(
        &self,
        st: &Structure,
        loads: &[PointForce],
        lo: f64,
        hi: f64,
        h: f64,
    ) -> Vec<f64> {
        let g = &self.guideway;
        let infl: Vec<_> = g.spans[st.spans.clone()]
            .iter()
            .map(|sp| g.static_solution(&[(sp.middle(), 1.0)]))
            .collect();
        let first = &g.spans[st.spans.start];
        let last = &g.spans[st.spans.end - 1];
        let (x0, x1) = (first.start - hi, last.start + last.length - lo);
        // Each load located once per vehicle position (from where it was at the last), for all
        // the spans.
        let mut hints = vec![0; loads.len()];
        let mut total = vec![0.0; infl.len()];
        let mut best = vec![0.0f64; infl.len()];
        let mut visit = |xr: f64| {
            total.iter_mut().for_each(|t| *t = 0.0);
            for (f, hint) in loads.iter().zip(&mut hints) {
                if let Some(l) = g.locate_near(xr + f.offset, hint) {
                    g.add_static_deflections_at(&infl, &l, f.force, &mut total);
                }
            }
            for (b, t) in best.iter_mut().zip(&total) {
                *b = b.max(*t);
            }
        };
        let n = ((x1 - x0) / h).ceil().max(1.0);
        if n <= 1e6 {
            let n = n as usize;
            for i in 0..=n {
                visit(x0 + (x1 - x0) * i as f64 / n as f64);
            }
            return best;
        }
        // Loads far apart, or elements of very different lengths: put each load at 9
        // points of every element of the structure instead (bounded work).
        for f in loads {
            for span in &g.spans[st.spans.clone()] {
                let ne = (span.length / span.element_length).round() as usize;
                for k in 0..=8 * ne {
                    visit(span.start + span.element_length * k as f64 / 8.0 - f.offset);
                }
            }
        }
        best
    }

    fn summarize(&self, rec: &Record) -> Summary {
        let stat = self.static_midspan_deflections();
        // One pass over the rows for every span's range.
        let ns = self.n_spans();
        let mut hi = vec![f64::NEG_INFINITY; ns];
        let mut lo = vec![f64::INFINITY; ns];
        if let (Some(first), n) = (rec.index("deflection_mid_1"), rec.channels.len()) {
            for row in rec.data.chunks_exact(n) {
                for (k, &w) in row[first..first + ns].iter().enumerate() {
                    hi[k] = hi[k].max(w);
                    lo[k] = lo[k].min(w);
                }
            }
        }
        let spans = (0..ns)
            .map(|k| {
                let (max, min) = (hi[k], lo[k]);
                SpanSummary {
                    midspan_max_deflection: max,
                    midspan_min_deflection: min,
                    static_midspan_deflection: stat[k],
                    dynamic_amplification: if stat[k] > 0.0 { max / stat[k] } else { f64::NAN },
                }
            })
            .collect();
        let max_abs_body_accel = rec
            .column("body_accel")
            .map(|c| c.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let gap_range = match &self.scenario.vehicle {
            Vehicle::Maglev(v, _) => {
                let mut r = (f64::INFINITY, f64::NEG_INFINITY);
                for j in 1..=v.magnets.len() {
                    for g in rec.column(&format!("gap_{j}")).unwrap_or_default() {
                        r = (r.0.min(g), r.1.max(g));
                    }
                }
                Some(r)
            }
            _ => None,
        };
        Summary {
            simulated_time: self.system.time,
            spans,
            max_abs_body_accel,
            gap_range,
            steps: self.system.steps(),
            warnings: self.warnings(),
        }
    }
}

/// Static force each magnet must carry for all magnets to sit at the same height (nominal gap
/// on a rigid, flat guideway): magnet DOFs held, the rest of the vehicle in equilibrium.
pub fn static_shares(
    v: &MaglevVehicle,
    mats: &crate::vehicle::VehicleMatrices,
) -> Result<Vec<f64>, ModelError> {
    let nm = v.magnets.len();
    let n = v.n_dofs();
    let nr = n - nm;
    let krr = mats.k.view((nm, nm), (nr, nr)).into_owned();
    let gr = nalgebra::DVector::from_iterator(nr, mats.gravity[nm..].iter().copied());
    let ur = krr.lu().solve(&gr).ok_or_else(|| Problem {
        key: "vehicle".into(),
        reason: "the bogies and body are not held by the magnets and springs (singular stiffness): check that every bogie carries magnets that are not all on one line and that the springs support the body".into(),
    })?;
    let kmr = mats.k.view((0, nm), (nm, nr));
    // Magnet rows of K u = gravity + F with u_magnets = 0: F_m = K_mr u_r - gravity_m.
    let shares: Vec<f64> = (0..nm).map(|j| (kmr.row(j) * &ur)[0] - mats.gravity[j]).collect();
    for (j, &s) in shares.iter().enumerate() {
        if s.is_nan() || s <= 0.0 {
            return Err(ModelError::Invalid(Problem {
                key: format!("vehicle.magnets[{j}]"),
                reason: format!("would have to push the vehicle away from the guideway (static share {s:.1} N): move it or the springs"),
            }));
        }
    }
    Ok(shares)
}

fn magnet_points_of(v: &MaglevVehicle, j: usize, lev: &Levitation) -> MagnetPoints {
    let centre = v.magnet_offset(j);
    if !lev.spread_over_length {
        return MagnetPoints {
            offsets: vec![centre],
            weight: 1.0,
            same_as: None,
        };
    }
    // Midpoint rule over the pole length: 8 equal segments.
    let n = 8;
    let l = v.magnets[j].length;
    let offsets = (0..n)
        .map(|i| centre - 0.5 * l + l * (i as f64 + 0.5) / n as f64)
        .collect();
    MagnetPoints {
        offsets,
        weight: 1.0 / n as f64,
        same_as: None,
    }
}
