//! Every channel a model records, described once: its quantity, name, unit and meaning. The
//! header of the time series, the values of each row, the summary and the figures all come
//! from this one list ([`catalog`], [`Model::write_row`]).

use super::Model;
use super::REST_DEFLECTION;
use crate::interaction::Laws;
use crate::levitation::CoilModel;
use crate::scenario::Scenario;
use crate::solver::kernels::dot;
use crate::vehicle::Vehicle;

/// What a channel measures. Indices (`span`, `magnet`, `bogie`) count from 0; channel names
/// count from 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Simulated time (s).
    Time,
    /// Position of the vehicle's reference point (m).
    Position,
    /// Speed of the reference point (m/s).
    Speed,
    /// Mid-span deflection of a span (m, positive downward).
    MidspanDeflection,
    /// Air gap of a magnet (m).
    Gap,
    /// Coil current of a magnet (A).
    Current,
    /// Supply voltage of a magnet's coil, mean over the last step (V); recorded when a coil is
    /// voltage-driven.
    Voltage,
    /// Attractive force of a magnet (N).
    Force,
    /// Elevation of the levitation surface under a magnet (mean over its points), or under a
    /// sprung mass's contact (m, positive upward); recorded when the surface is not flat.
    Surface,
    /// Vertical acceleration of the car body (or sprung mass) (m/s2, upward, gravity excluded).
    BodyAccel,
    /// Vertical displacement of the sprung mass (m, upward, from the static position).
    BodyDisplacement,
    /// Contact force of the sprung mass on the guideway (N, compression positive).
    ContactForce,
    /// Heave of the car body (m, upward).
    BodyHeave,
    /// Pitch of the car body (rad, nose up).
    BodyPitch,
    /// Roll of the car body (rad, left side up).
    BodyRoll,
    /// Heave of a bogie (m, upward).
    BogieHeave,
    /// Pitch of a bogie (rad, nose up).
    BogiePitch,
    /// Roll of a bogie (rad, left side up).
    BogieRoll,
}

impl Quantity {
    /// Unit of the quantity.
    pub fn unit(self) -> &'static str {
        use Quantity::*;
        match self {
            Time => "s",
            Position | MidspanDeflection | Gap | Surface | BodyDisplacement | BodyHeave | BogieHeave => "m",
            Speed => "m/s",
            Current => "A",
            Voltage => "V",
            Force | ContactForce => "N",
            BodyAccel => "m/s2",
            BodyPitch | BodyRoll | BogiePitch | BogieRoll => "rad",
        }
    }

    /// Channel name of item `i` (from 0) of the quantity.
    fn name(self, i: usize) -> String {
        use Quantity::*;
        let n = i + 1;
        match self {
            Time => "time".into(),
            Position => "position".into(),
            Speed => "speed".into(),
            MidspanDeflection => format!("deflection_mid_{n}"),
            Gap => format!("gap_{n}"),
            Current => format!("current_{n}"),
            Voltage => format!("voltage_{n}"),
            Force => format!("force_{n}"),
            Surface => format!("surface_{n}"),
            BodyAccel => "body_accel".into(),
            BodyDisplacement => "body_displacement".into(),
            ContactForce => "contact_force".into(),
            BodyHeave => "body_heave".into(),
            BodyPitch => "body_pitch".into(),
            BodyRoll => "body_roll".into(),
            BogieHeave => format!("bogie_{n}_heave"),
            BogiePitch => format!("bogie_{n}_pitch"),
            BogieRoll => format!("bogie_{n}_roll"),
        }
    }

    /// What item `i` (from 0) of the quantity means.
    fn meaning(self, i: usize) -> String {
        use Quantity::*;
        let n = i + 1;
        match self {
            Time => "simulated time".into(),
            Position => "position of the vehicle's reference point along the route".into(),
            Speed => "speed of the vehicle's reference point".into(),
            MidspanDeflection => format!("deflection at mid-span of span {n}, positive downward"),
            Gap => format!("air gap of magnet {n}"),
            Current => format!("coil current of magnet {n}"),
            Voltage => format!("supply voltage of magnet {n}'s coil (mean over the last time step)"),
            Force => format!("attractive force of magnet {n} (up on the magnet, down on the guideway)"),
            Surface => format!("elevation of the levitation surface under load point {n} (magnet {n}, or the contact), positive upward"),
            BodyAccel => "vertical acceleration of the car body, upward, gravity excluded".into(),
            BodyDisplacement => {
                "vertical displacement of the sprung mass, upward, from its static position".into()
            }
            ContactForce => "contact force on the guideway, compression positive".into(),
            BodyHeave => "heave of the car body, upward".into(),
            BodyPitch => "pitch of the car body, nose up".into(),
            BodyRoll => "roll of the car body, left side up".into(),
            BogieHeave => format!("heave of bogie {n}, upward"),
            BogiePitch => format!("pitch of bogie {n}, nose up"),
            BogieRoll => format!("roll of bogie {n}, left side up"),
        }
    }
}

/// One recorded channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// What it measures.
    pub quantity: Quantity,
    /// Which span, magnet or bogie (from 0; 0 for the single ones).
    pub index: usize,
    /// Column name, e.g. `gap_3`.
    pub name: String,
    /// Unit, e.g. `m`.
    pub unit: &'static str,
    /// Meaning, e.g. `air gap of magnet 3`.
    pub meaning: String,
    /// The car (from 0) of a train's channel, named `car_<car+1>_...`; `None` otherwise.
    pub car: Option<usize>,
}

impl Channel {
    /// Item `index` (from 0) of `quantity`, with its name, unit and meaning.
    pub fn new(quantity: Quantity, index: usize) -> Self {
        Self {
            quantity,
            index,
            name: quantity.name(index),
            unit: quantity.unit(),
            meaning: quantity.meaning(index),
            car: None,
        }
    }
    /// Item `index` (from 0, over the whole train) of `quantity`, item `local` of car `car`
    /// (from 0): named `car_<car+1>_<name of local>`, e.g. `car_2_gap_3`.
    pub fn of_car(quantity: Quantity, index: usize, car: usize, local: usize) -> Self {
        Self {
            quantity,
            index,
            name: format!("car_{}_{}", car + 1, quantity.name(local)),
            unit: quantity.unit(),
            meaning: format!("car {}: {}", car + 1, quantity.meaning(local)),
            car: Some(car),
        }
    }
}

/// The channels of `catalog` as runs of one quantity: `(quantity, index of the first, first
/// column, columns)`, for writing rows run by run.
pub(crate) fn groups(channels: &[Channel]) -> Vec<(Quantity, usize, usize, usize)> {
    let mut g: Vec<(Quantity, usize, usize, usize)> = Vec::new();
    for (col, ch) in channels.iter().enumerate() {
        match g.last_mut() {
            Some(last) if last.0 == ch.quantity && ch.index == last.1 + last.3 => last.3 += 1,
            _ => g.push((ch.quantity, ch.index, col, 1)),
        }
    }
    g
}

/// The channels of a run of `scenario` over a guideway of `spans` spans, in column order:
/// time, position, speed, the mid-span deflections, then per vehicle kind its channels (with
/// the surface under the load points when `surface`: a surface that is not flat).
pub fn catalog(scenario: &Scenario, spans: usize, surface: bool) -> Vec<Channel> {
    use Quantity::*;
    let mut c = Vec::new();
    let mut group = |q: Quantity, n: usize| c.extend((0..n).map(|i| Channel::new(q, i)));
    group(Time, 1);
    group(Position, 1);
    group(Speed, 1);
    group(MidspanDeflection, spans);
    // The surface under the load points, only when it is not flat (flat runs keep their columns).
    match &scenario.vehicle {
        Vehicle::MovingForce(_) => {}
        Vehicle::SprungMass(_) => {
            group(BodyAccel, 1);
            group(BodyDisplacement, 1);
            group(ContactForce, 1);
            if surface {
                group(Surface, 1);
            }
        }
        Vehicle::Maglev(v, lev) => {
            let n = v.magnets.len();
            group(Gap, n);
            group(Current, n);
            let voltage = |j| v.levitation_of(j, lev).coil.model == CoilModel::Voltage;
            if (0..n).any(voltage) {
                group(Voltage, n);
            }
            group(Force, n);
            if surface {
                group(Surface, n);
            }
            group(BodyAccel, 1);
            group(BodyHeave, 1);
            group(BodyPitch, 1);
            group(BodyRoll, 1);
            for b in 0..v.bogies.len() {
                c.push(Channel::new(BogieHeave, b));
                c.push(Channel::new(BogiePitch, b));
                c.push(Channel::new(BogieRoll, b));
            }
        }
        Vehicle::Train(t) => {
            // Car by car, each with the channels of a car alone, prefixed `car_<c>_`.
            let voltage = (0..t.n_magnets()).any(|j| t.levitation_of(j).coil.model == CoilModel::Voltage);
            let mut bogie0 = 0;
            for (k, car) in t.cars.iter().enumerate() {
                let (j0, n) = (t.first_magnet(k), car.vehicle.magnets.len());
                let mut of = |q: Quantity, first: usize, n: usize| {
                    c.extend((0..n).map(|i| Channel::of_car(q, first + i, k, i)));
                };
                of(Gap, j0, n);
                of(Current, j0, n);
                if voltage {
                    of(Voltage, j0, n);
                }
                of(Force, j0, n);
                if surface {
                    of(Surface, j0, n);
                }
                for q in [BodyAccel, BodyHeave, BodyPitch, BodyRoll] {
                    c.push(Channel::of_car(q, k, k, 0));
                }
                for b in 0..car.vehicle.bogies.len() {
                    for q in [BogieHeave, BogiePitch, BogieRoll] {
                        c.push(Channel::of_car(q, bogie0 + b, k, b));
                    }
                }
                bogie0 += car.vehicle.bogies.len();
            }
        }
    }
    c
}

impl Model {
    /// Write the current values of every channel into `row` (one entry per channel, in the
    /// catalog's order).
    ///
    /// The displacements of structures in free vibration are brought up to date first, and
    /// every 16th row those whose deflection can no longer reach [`REST_DEFLECTION`] are set to
    /// rest, so that a long route costs the same per second as a short one.
    pub fn write_row(&mut self, row: &mut [f64]) {
        let t = self.system.time();
        // The output reads displacements only.
        self.system.sync_displacements();
        // Every 16th row is often enough to find spans that have come to rest.
        if self.rows_written % 16 == 0 {
            self.rest_spans_left_behind();
        }
        self.rows_written += 1;
        let sys = &self.system;
        let st = &sys.state;
        let m = &self.scenario.motion;
        let vo = self.vehicle_offset;
        for &(quantity, index, col, len) in &self.groups {
            let out = &mut row[col..col + len];
            use Quantity::*;
            match quantity {
                Time => out[0] = t,
                Position => out[0] = m.position(t),
                Speed => out[0] = m.speed_at(t),
                MidspanDeflection => {
                    for (o, (loc, phi)) in out.iter_mut().zip(&self.midspan) {
                        *o = if sys.is_at_rest(loc.structure) {
                            0.0
                        } else {
                            let off = sys.block_offset(loc.structure);
                            let n = self.guideway.structures[loc.structure].n_modes();
                            dot(&phi[..n], &st.x[off..off + n])
                        };
                    }
                }
                Gap => out.copy_from_slice(&sys.r()[index..index + len]),
                Current => match sys.laws() {
                    Laws::Magnets(bank) => bank.currents(index, sys.r(), sys.rdot(), out),
                    Laws::Coils(bank) => {
                        for (o, s) in out.iter_mut().zip(&bank.states()[index..]) {
                            *o = s.current;
                        }
                    }
                    Laws::Springs(_) => {}
                },
                Voltage => {
                    if let Laws::Coils(bank) = sys.laws() {
                        for (o, s) in out.iter_mut().zip(&bank.states()[index..]) {
                            *o = s.voltage;
                        }
                    }
                }
                Force => out.copy_from_slice(&sys.lambda()[index..index + len]),
                Surface => {
                    let x = m.position(t);
                    let ia = &self.interaction;
                    if ia.magnets().is_empty() {
                        out[0] = ia.surface_at(crate::interaction::Rail::Centre, x).0;
                    } else {
                        ia.surface_under_magnets(index, x, out);
                    }
                }
                BodyAccel => out[0] = st.a[vo + self.body_dofs[index]],
                BodyDisplacement => out[0] = st.x[vo],
                ContactForce => out[0] = -sys.lambda().first().copied().unwrap_or(0.0),
                BodyHeave => out[0] = st.x[vo + self.body_dofs[index]],
                BodyPitch => out[0] = st.x[vo + self.body_dofs[index] + 1],
                BodyRoll => out[0] = st.x[vo + self.body_dofs[index] + 2],
                BogieHeave => out[0] = st.x[vo + self.bogie_dofs[index]],
                BogiePitch => out[0] = st.x[vo + self.bogie_dofs[index] + 1],
                BogieRoll => out[0] = st.x[vo + self.bogie_dofs[index] + 2],
            }
        }
    }

    /// Structures in free vibration whose deflection can no longer reach [`REST_DEFLECTION`]
    /// anywhere are set to rest. Bound: `sum_m max|phi_m| sqrt(q_m^2 + (q_m' / omega_m)^2)`.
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
}
