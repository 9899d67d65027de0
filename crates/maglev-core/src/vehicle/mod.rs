//! Vehicles: constant moving forces, a moving sprung mass, and EMS maglev vehicles (car body,
//! bogies, magnets, secondary springs).
//!
//! Vertical displacements are positive **upward** for vehicle bodies. Longitudinal
//! coordinates `x` are positive in the direction of travel, measured from the vehicle's
//! reference point (the car body's centre of gravity for a maglev); lateral `y` is positive
//! to the left. Pitch is positive nose-up (a point ahead of the centre rises), roll positive
//! left-side-up: a point `(x, y)` of a rigid body with heave `z`, pitch `theta` and roll `phi`
//! moves up by `z + x theta + y phi` (x, y relative to the body's centre).

pub mod modes;
pub mod train;

pub use train::{Car, Coupler, Train};

use crate::problem::{Checker, Problem};
use nalgebra::DMatrix;

/// Standard gravity (m/s^2).
pub const G: f64 = 9.80665;

/// A constant vertical force at a fixed offset from the vehicle's reference point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// Longitudinal offset from the reference point, positive ahead (m).
    pub offset: f64,
    /// Force on the guideway, positive downward (N).
    pub force: f64,
}

/// A single mass on a spring and damper whose lower end follows the guideway surface at the
/// reference point (quarter-car).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SprungMass {
    /// Mass (kg).
    pub mass: f64,
    /// Spring stiffness (N/m).
    pub stiffness: f64,
    /// Damping coefficient (N s/m).
    pub damping: f64,
}

/// Rigid car body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarBody {
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about the lateral axis (kg m^2).
    pub pitch_inertia: f64,
    /// Moment of inertia about the longitudinal axis (kg m^2).
    pub roll_inertia: f64,
    /// Heave above the static equilibrium at t = 0 (m), the rest of the system static: a
    /// disturbance, to see whether the levitation settles or vibrates by itself; 0: none.
    pub initial_heave: f64,
}

/// Rigid bogie (magnet carrier).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bogie {
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about the lateral axis (kg m^2).
    pub pitch_inertia: f64,
    /// Moment of inertia about the longitudinal axis (kg m^2).
    pub roll_inertia: f64,
    /// Longitudinal position of the bogie centre from the body's centre of gravity (m).
    pub position: f64,
}

/// An electromagnet hung from a bogie by a spring and damper (the "hockey stick").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Magnet {
    /// Index of the bogie it hangs from.
    pub bogie: usize,
    /// Longitudinal offset of the magnet centre from the bogie centre (m).
    pub x: f64,
    /// Lateral offset from the vehicle centre line (m).
    pub y: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Magnet-to-bogie stiffness (N/m).
    pub stiffness: f64,
    /// Magnet-to-bogie damping (N s/m).
    pub damping: f64,
    /// Pole length along the guideway (m), used when forces are spread over the magnet.
    pub length: f64,
    /// This magnet's own levitation (coil, controller, gains), when it differs from the
    /// vehicle's (`vehicle.magnets[j].levitation.*`).
    pub levitation: Option<crate::levitation::Levitation>,
}

/// Damping of a secondary spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpringDamping {
    /// Damping coefficient (N s/m).
    Coefficient(f64),
    /// Damping ratio (-): `c = 2 zeta sqrt(k m)` with `m` the body mass times the spring's
    /// share of the total secondary stiffness.
    Ratio(f64),
}

/// Vertical secondary spring between a bogie and the car body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondarySpring {
    /// Bogie index.
    pub bogie: usize,
    /// Longitudinal position from the body's centre of gravity (m); the bogie end is at the
    /// same point.
    pub x: f64,
    /// Lateral position (m).
    pub y: f64,
    /// Stiffness (N/m).
    pub stiffness: f64,
    /// Damping.
    pub damping: SpringDamping,
}

/// An EMS maglev vehicle: body, bogies, magnets and secondary springs.
#[derive(Debug, Clone, PartialEq)]
pub struct MaglevVehicle {
    /// Car body.
    pub body: CarBody,
    /// Bogies.
    pub bogies: Vec<Bogie>,
    /// Magnets.
    pub magnets: Vec<Magnet>,
    /// Secondary springs.
    pub springs: Vec<SecondarySpring>,
}

/// Linear multibody model of a maglev vehicle: `M u'' + C u' + K u = f_gravity + B F`, with
/// `F` the magnet forces (upward on magnets) and `u` ordered as magnet heaves, then (heave,
/// pitch, roll) of each bogie, then of the body.
#[derive(Debug, Clone)]
pub struct VehicleMatrices {
    /// Mass matrix.
    pub m: DMatrix<f64>,
    /// Damping matrix.
    pub c: DMatrix<f64>,
    /// Stiffness matrix.
    pub k: DMatrix<f64>,
    /// Gravity load (N, N m).
    pub gravity: Vec<f64>,
    /// Resolved secondary damping coefficients (N s/m), one per spring.
    pub spring_damping: Vec<f64>,
}

impl MaglevVehicle {
    /// The levitation of magnet `j`: its own, or the vehicle's `lev`.
    pub fn levitation_of<'a>(
        &'a self,
        j: usize,
        lev: &'a crate::levitation::Levitation,
    ) -> &'a crate::levitation::Levitation {
        self.magnets[j].levitation.as_ref().unwrap_or(lev)
    }
    /// Number of degrees of freedom: one per magnet, three per bogie, three for the body.
    pub fn n_dofs(&self) -> usize {
        self.magnets.len() + 3 * self.bogies.len() + 3
    }
    /// DOF index of bogie `b`'s heave (pitch, roll follow).
    pub fn bogie_dof(&self, b: usize) -> usize {
        self.magnets.len() + 3 * b
    }
    /// DOF index of the body heave (pitch, roll follow).
    pub fn body_dof(&self) -> usize {
        self.magnets.len() + 3 * self.bogies.len()
    }
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.body.mass
            + self.bogies.iter().map(|b| b.mass).sum::<f64>()
            + self.magnets.iter().map(|m| m.mass).sum::<f64>()
    }
    /// Longitudinal position of magnet `j` from the vehicle reference point (m).
    pub fn magnet_offset(&self, j: usize) -> f64 {
        let m = &self.magnets[j];
        self.bogies[m.bogie].position + m.x
    }

    /// Check every physical quantity, adding each problem to `c`.
    pub fn validate(&self, c: &mut Checker) {
        c.positive("vehicle.body.mass", self.body.mass);
        c.positive("vehicle.body.pitch_inertia", self.body.pitch_inertia);
        c.positive("vehicle.body.roll_inertia", self.body.roll_inertia);
        c.finite("vehicle.body.initial_heave", self.body.initial_heave);
        let nb = self.bogies.len();
        if nb == 0 {
            c.push("vehicle.bogies", "must list at least one bogie");
        }
        for (i, b) in self.bogies.iter().enumerate() {
            c.positive(format!("vehicle.bogies[{i}].mass"), b.mass);
            c.positive(format!("vehicle.bogies[{i}].pitch_inertia"), b.pitch_inertia);
            c.positive(format!("vehicle.bogies[{i}].roll_inertia"), b.roll_inertia);
            c.finite(format!("vehicle.bogies[{i}].position"), b.position);
        }
        let bogie = |c: &mut Checker, key: String, b: usize| {
            if b >= nb {
                c.push(
                    key,
                    format!("bogie {b} does not exist (there are {nb} bogies, numbered from 0)"),
                );
            }
        };
        if self.magnets.is_empty() {
            c.push("vehicle.magnets", "must list at least one magnet");
        }
        for (i, m) in self.magnets.iter().enumerate() {
            let k = |f: &str| format!("vehicle.magnets[{i}].{f}");
            bogie(c, k("bogie"), m.bogie);
            c.finite(k("x"), m.x);
            c.finite(k("y"), m.y);
            c.positive(k("mass"), m.mass);
            c.positive(k("stiffness"), m.stiffness);
            c.non_negative(k("damping"), m.damping);
            c.positive(k("length"), m.length);
        }
        if self.springs.is_empty() {
            c.push("vehicle.springs", "must list at least one secondary spring");
        }
        for (i, s) in self.springs.iter().enumerate() {
            let k = |f: &str| format!("vehicle.springs[{i}].{f}");
            bogie(c, k("bogie"), s.bogie);
            c.finite(k("x"), s.x);
            c.finite(k("y"), s.y);
            c.positive(k("stiffness"), s.stiffness);
            match s.damping {
                SpringDamping::Coefficient(v) => c.non_negative(k("damping"), v),
                SpringDamping::Ratio(z) => c.non_negative(k("damping_ratio"), z),
            }
        }
    }

    /// Assemble mass, damping and stiffness matrices and the gravity load.
    pub fn matrices(&self) -> Result<VehicleMatrices, Problem> {
        let mut c = Checker::default();
        self.validate(&mut c);
        c.first()?;
        let n = self.n_dofs();
        let mut m = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        let mut k = DMatrix::zeros(n, n);
        let mut gravity = vec![0.0; n];
        for (j, mg) in self.magnets.iter().enumerate() {
            m[(j, j)] = mg.mass;
            gravity[j] = -mg.mass * G;
        }
        for (b, bg) in self.bogies.iter().enumerate() {
            let d = self.bogie_dof(b);
            m[(d, d)] = bg.mass;
            m[(d + 1, d + 1)] = bg.pitch_inertia;
            m[(d + 2, d + 2)] = bg.roll_inertia;
            gravity[d] = -bg.mass * G;
        }
        let d = self.body_dof();
        m[(d, d)] = self.body.mass;
        m[(d + 1, d + 1)] = self.body.pitch_inertia;
        m[(d + 2, d + 2)] = self.body.roll_inertia;
        gravity[d] = -self.body.mass * G;
        let mut add = |row: &[(usize, f64)], kk: f64, cc: f64| {
            for &(a, va) in row {
                for &(b, vb) in row {
                    k[(a, b)] += kk * va * vb;
                    c[(a, b)] += cc * va * vb;
                }
            }
        };
        for (j, mg) in self.magnets.iter().enumerate() {
            let bd = self.bogie_dof(mg.bogie);
            // elongation = u_magnet - (bogie point displacement)
            add(
                &[(j, 1.0), (bd, -1.0), (bd + 1, -mg.x), (bd + 2, -mg.y)],
                mg.stiffness,
                mg.damping,
            );
        }
        let k_sum: f64 = self.springs.iter().map(|s| s.stiffness).sum();
        let mut spring_damping = Vec::new();
        for s in &self.springs {
            let bg = &self.bogies[s.bogie];
            let bd = self.bogie_dof(s.bogie);
            let cs = match s.damping {
                SpringDamping::Coefficient(c) => c,
                SpringDamping::Ratio(z) => {
                    2.0 * z * (s.stiffness * self.body.mass * s.stiffness / k_sum).sqrt()
                }
            };
            spring_damping.push(cs);
            add(
                &[
                    (d, 1.0),
                    (d + 1, s.x),
                    (d + 2, s.y),
                    (bd, -1.0),
                    (bd + 1, -(s.x - bg.position)),
                    (bd + 2, -s.y),
                ],
                s.stiffness,
                cs,
            );
        }
        Ok(VehicleMatrices {
            m,
            c,
            k,
            gravity,
            spring_damping,
        })
    }
}

impl Vehicle {
    /// Check every physical quantity of the vehicle (and of its levitation), adding each
    /// problem to `c`.
    pub fn validate(&self, c: &mut Checker) {
        match self {
            Vehicle::MovingForce(forces) => {
                if forces.is_empty() {
                    c.push(
                        "vehicle.forces",
                        "must list at least one force: [{ offset = 0.0, force = 1e5 }]",
                    );
                }
                for (i, f) in forces.iter().enumerate() {
                    c.finite(format!("vehicle.forces[{i}].offset"), f.offset);
                    c.finite(format!("vehicle.forces[{i}].force"), f.force);
                }
            }
            Vehicle::SprungMass(s) => {
                c.positive("vehicle.mass", s.mass);
                c.positive("vehicle.stiffness", s.stiffness);
                c.non_negative("vehicle.damping", s.damping);
            }
            Vehicle::Maglev(v, lev) => {
                v.validate(c);
                lev.validate(c);
                for (j, m) in v.magnets.iter().enumerate() {
                    if let Some(own) = &m.levitation {
                        own.validate_electrics(&format!("vehicle.magnets[{j}].levitation"), c);
                    }
                }
            }
            Vehicle::Train(t) => t.validate(c),
        }
    }
}

/// The vehicle crossing the guideway.
#[derive(Debug, Clone, PartialEq)]
pub enum Vehicle {
    /// Constant forces at fixed offsets (no vehicle dynamics).
    MovingForce(Vec<PointForce>),
    /// One sprung mass.
    SprungMass(SprungMass),
    /// EMS maglev vehicle with its levitation.
    Maglev(Box<MaglevVehicle>, crate::levitation::Levitation),
    /// Maglev cars joined by couplers ([`Train`]).
    Train(Box<Train>),
}

impl Vehicle {
    /// The maglev vehicle as a train: a train of one car for [`Vehicle::Maglev`] (its DOFs,
    /// matrices and magnets exactly the vehicle's), the train itself for [`Vehicle::Train`];
    /// `None` for the vehicles without magnets.
    pub fn train(&self) -> Option<std::borrow::Cow<'_, Train>> {
        match self {
            Vehicle::Maglev(v, lev) => Some(std::borrow::Cow::Owned(Train::single((**v).clone(), *lev))),
            Vehicle::Train(t) => Some(std::borrow::Cow::Borrowed(t)),
            _ => None,
        }
    }
    /// Whether the vehicle is a maglev (one car or a train).
    pub fn is_maglev(&self) -> bool {
        matches!(self, Vehicle::Maglev(..) | Vehicle::Train(_))
    }
    /// Number of cars (1 for every vehicle but a train).
    pub fn n_cars(&self) -> usize {
        match self {
            Vehicle::Train(t) => t.cars.len(),
            _ => 1,
        }
    }
}
