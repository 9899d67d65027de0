//! Trains: maglev cars one behind the other, their bodies joined by inter-car couplers.
//!
//! The train is one linear multibody model. Its DOFs are ordered as every car's magnet heaves
//! (car by car, so magnet `j` of the train is its `j`-th gap), then, car by car, the (heave,
//! pitch, roll) of each bogie and of the body: a train of one car has exactly the DOFs, matrices
//! and magnet order of that car alone.
//!
//! A coupler joins the bodies of two cars at one attachment point on each (longitudinal
//! positions from each body's centre of gravity, m): a vertical spring and damper on the
//! relative heave of the two points, `delta = (z_f + x_f theta_f) - (z_r + x_r theta_r)`, and a
//! rotational spring on the relative pitch `theta_f - theta_r`. The couplers are mounted on the
//! cars parked at nominal gap on rigid, flat ground, each car in its own static equilibrium:
//! their free length and angle are those, so that a parked train carries no coupler force
//! (even with cars of different weights), and any force they carry comes from the cars
//! moving relative to that state.

use super::{MaglevVehicle, VehicleMatrices};
use crate::levitation::Levitation;
use crate::problem::{Checker, Problem};
use nalgebra::DMatrix;

/// One car of a train.
#[derive(Debug, Clone, PartialEq)]
pub struct Car {
    /// The car's vehicle (body, bogies, magnets, springs).
    pub vehicle: MaglevVehicle,
    /// The car's levitation (each magnet may still have its own).
    pub levitation: Levitation,
    /// Distance of the car's reference point behind the first car's (m, >= 0; 0 for the first).
    pub offset: f64,
}

/// An inter-car coupler between the bodies of cars `front` and `rear` (indices from 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupler {
    /// Index of the car ahead.
    pub front: usize,
    /// Index of the car behind.
    pub rear: usize,
    /// Vertical stiffness (N/m).
    pub stiffness: f64,
    /// Vertical damping (N s/m).
    pub damping: f64,
    /// Pitch stiffness between the two bodies (N m/rad).
    pub pitch_stiffness: f64,
    /// Attachment on the front car's body, from its centre of gravity, positive ahead (m;
    /// usually negative: its rear end).
    pub front_x: f64,
    /// Attachment on the rear car's body, from its centre of gravity, positive ahead (m;
    /// usually positive: its front end).
    pub rear_x: f64,
}

/// Cars and the couplers between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Train {
    /// Cars, first (leading) car first.
    pub cars: Vec<Car>,
    /// Couplers between car bodies.
    pub couplers: Vec<Coupler>,
}

impl Train {
    /// A train of one car: the vehicle alone, exactly.
    pub fn single(vehicle: MaglevVehicle, levitation: Levitation) -> Self {
        Self {
            cars: vec![Car {
                vehicle,
                levitation,
                offset: 0.0,
            }],
            couplers: Vec::new(),
        }
    }
    /// Number of magnets of all cars.
    pub fn n_magnets(&self) -> usize {
        self.cars.iter().map(|c| c.vehicle.magnets.len()).sum()
    }
    /// Index (in the train) of car `c`'s first magnet.
    pub fn first_magnet(&self, c: usize) -> usize {
        self.cars[..c].iter().map(|c| c.vehicle.magnets.len()).sum()
    }
    /// The car of train magnet `j` and its index within that car.
    pub fn magnet_car(&self, j: usize) -> (usize, usize) {
        let mut local = j;
        for (c, car) in self.cars.iter().enumerate() {
            let n = car.vehicle.magnets.len();
            if local < n {
                return (c, local);
            }
            local -= n;
        }
        panic!("magnet {j} is not in the train ({} magnets)", self.n_magnets())
    }
    /// The prefix of car `c`'s scenario keys: `train.cars[c].` in a train of several cars,
    /// nothing for a vehicle alone (its keys are `vehicle...`, `levitation...`).
    pub fn key_prefix(&self, c: usize) -> String {
        if self.cars.len() > 1 {
            format!("train.cars[{c}].")
        } else {
            String::new()
        }
    }
    /// The scenario key of field `field` of train magnet `j`, e.g. `vehicle.magnets[3].x`
    /// (`train.cars[1].vehicle.magnets[3].x` in a train).
    pub fn magnet_key(&self, j: usize, field: &str) -> String {
        let (c, l) = self.magnet_car(j);
        format!("{}vehicle.magnets[{l}].{field}", self.key_prefix(c))
    }
    /// Number of DOFs of the whole train.
    pub fn n_dofs(&self) -> usize {
        self.cars.iter().map(|c| c.vehicle.n_dofs()).sum()
    }
    /// DOF of car `c`'s first bogie heave in the train's numbering.
    fn car_rest_dof(&self, c: usize) -> usize {
        self.n_magnets()
            + self.cars[..c]
                .iter()
                .map(|c| c.vehicle.n_dofs() - c.vehicle.magnets.len())
                .sum::<usize>()
    }
    /// DOF (in the train's numbering) of car `c`'s own DOF `d` (its numbering alone).
    pub fn dof_of(&self, c: usize, d: usize) -> usize {
        let nm = self.cars[c].vehicle.magnets.len();
        if d < nm {
            self.first_magnet(c) + d
        } else {
            self.car_rest_dof(c) + d - nm
        }
    }
    /// DOF of car `c`'s body heave (pitch, roll follow).
    pub fn body_dof(&self, c: usize) -> usize {
        self.dof_of(c, self.cars[c].vehicle.body_dof())
    }
    /// DOF of bogie `b` (of car `c`)'s heave (pitch, roll follow).
    pub fn bogie_dof(&self, c: usize, b: usize) -> usize {
        self.dof_of(c, self.cars[c].vehicle.bogie_dof(b))
    }
    /// Number of bogies of all cars.
    pub fn n_bogies(&self) -> usize {
        self.cars.iter().map(|c| c.vehicle.bogies.len()).sum()
    }
    /// Longitudinal position of train magnet `j` from the first car's reference point (m).
    pub fn magnet_offset(&self, j: usize) -> f64 {
        let (c, l) = self.magnet_car(j);
        self.cars[c].vehicle.magnet_offset(l) - self.cars[c].offset
    }
    /// The levitation of train magnet `j`: its own, or its car's.
    pub fn levitation_of(&self, j: usize) -> &Levitation {
        let (c, l) = self.magnet_car(j);
        let car = &self.cars[c];
        car.vehicle.levitation_of(l, &car.levitation)
    }
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.cars.iter().map(|c| c.vehicle.total_mass()).sum()
    }
    /// Length over the cars' load points, from the rear-most magnet end to the front-most (m).
    pub fn magnet_span(&self) -> (f64, f64) {
        (0..self.n_magnets()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), j| {
            let (c, l) = self.magnet_car(j);
            let half = 0.5 * self.cars[c].vehicle.magnets[l].length;
            let x = self.magnet_offset(j);
            (a.min(x - half), b.max(x + half))
        })
    }

    /// Check the cars and couplers (keys `train.cars[c]...`, `train.couplers[i]...`; a train
    /// of one car with no coupler is checked as the vehicle alone, keys `vehicle...`).
    pub fn validate(&self, c: &mut Checker) {
        if self.cars.is_empty() {
            c.push("train.cars", "must list at least one car");
            return;
        }
        let single = self.cars.len() == 1 && self.couplers.is_empty();
        let g0 = self.cars[0].levitation.nominal_gap;
        for (i, car) in self.cars.iter().enumerate() {
            let mut own = Checker::default();
            car.vehicle.validate(&mut own);
            car.levitation.validate(&mut own);
            for (j, m) in car.vehicle.magnets.iter().enumerate() {
                if let Some(l) = &m.levitation {
                    l.validate_electrics(&format!("vehicle.magnets[{j}].levitation"), &mut own);
                }
            }
            let prefix = if single {
                String::new()
            } else {
                format!("train.cars[{i}].")
            };
            for p in own.problems {
                c.push(format!("{prefix}{}", p.key), p.reason);
            }
            let key = format!("train.cars[{i}].offset");
            if !single {
                c.finite(key.clone(), car.offset);
            }
            if i == 0 && car.offset != 0.0 {
                c.push(key, "the first car is the train's reference: its offset is 0");
            } else if i > 0 && car.offset.is_finite() && car.offset <= self.cars[i - 1].offset {
                c.push(key, format!("must be larger than car {}'s ({} m): cars are listed front to back, offsets behind the first car", i, self.cars[i - 1].offset));
            }
            if car.levitation.nominal_gap != g0 {
                c.push(
                    format!("train.cars[{i}].levitation.nominal_gap"),
                    format!("must equal the first car's ({g0} m): the train levitates at one nominal gap"),
                );
            }
        }
        // Cars must not overlap: each car's magnets lie behind the one ahead's.
        for i in 1..self.cars.len() {
            let span = |c: &Car| {
                let v = &c.vehicle;
                (0..v.magnets.len()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), j| {
                    let h = 0.5 * v.magnets[j].length;
                    let x = v.magnet_offset(j) - c.offset;
                    (a.min(x - h), b.max(x + h))
                })
            };
            let (rear_of_front, _) = span(&self.cars[i - 1]);
            let (_, front_of_rear) = span(&self.cars[i]);
            if front_of_rear.is_finite() && rear_of_front.is_finite() && front_of_rear > rear_of_front {
                c.push(
                    format!("train.cars[{i}].offset"),
                    format!("car {} overlaps car {}: its front magnet end is {:.3} m ahead of car {}'s rear magnet end; place it at least {:.3} m further back", i + 1, i, front_of_rear - rear_of_front, i, front_of_rear - rear_of_front),
                );
            }
        }
        let n = self.cars.len();
        for (i, cp) in self.couplers.iter().enumerate() {
            let k = |f: &str| format!("train.couplers[{i}].{f}");
            for (f, car) in [("front", cp.front), ("rear", cp.rear)] {
                if car >= n {
                    c.push(
                        k(f),
                        format!(
                            "car {} does not exist (the train has {n} cars, numbered from 1)",
                            car + 1
                        ),
                    );
                }
            }
            if cp.front == cp.rear {
                c.push(k("rear"), "a coupler joins two different cars");
            }
            c.non_negative(k("stiffness"), cp.stiffness);
            c.non_negative(k("damping"), cp.damping);
            c.non_negative(k("pitch_stiffness"), cp.pitch_stiffness);
            c.finite(k("front_x"), cp.front_x);
            c.finite(k("rear_x"), cp.rear_x);
        }
    }

    /// Mass, damping and stiffness matrices and gravity load of the whole train: each car's
    /// own (see [`MaglevVehicle::matrices`]) placed in the train's numbering, plus the couplers.
    pub fn matrices(&self) -> Result<VehicleMatrices, Problem> {
        let mut ck = Checker::default();
        self.validate(&mut ck);
        ck.first()?;
        if let [car] = self.cars.as_slice() {
            if self.couplers.is_empty() {
                return car.vehicle.matrices();
            }
        }
        let n = self.n_dofs();
        let mut m = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        let mut k = DMatrix::zeros(n, n);
        let mut gravity = vec![0.0; n];
        let mut spring_damping = Vec::new();
        for (ci, car) in self.cars.iter().enumerate() {
            let own = car.vehicle.matrices()?;
            let map: Vec<usize> = (0..car.vehicle.n_dofs()).map(|d| self.dof_of(ci, d)).collect();
            for (a, &ga) in map.iter().enumerate() {
                gravity[ga] = own.gravity[a];
                for (b, &gb) in map.iter().enumerate() {
                    m[(ga, gb)] = own.m[(a, b)];
                    c[(ga, gb)] = own.c[(a, b)];
                    k[(ga, gb)] = own.k[(a, b)];
                }
            }
            spring_damping.extend(own.spring_damping);
        }
        // Each car's body (heave, pitch) parked alone at nominal gaps: the couplers' free state.
        let parked: Vec<(f64, f64)> = self
            .cars
            .iter()
            .map(|car| parked_body(&car.vehicle))
            .collect::<Result<_, _>>()?;
        for cp in &self.couplers {
            let (f, r) = (self.body_dof(cp.front), self.body_dof(cp.rear));
            let row = [(f, 1.0), (f + 1, cp.front_x), (r, -1.0), (r + 1, -cp.rear_x)];
            let ((zf, pf), (zr, pr)) = (parked[cp.front], parked[cp.rear]);
            let free = zf + cp.front_x * pf - zr - cp.rear_x * pr;
            for &(a, va) in &row {
                // The free length's preload: the force k (delta - free) is zero when parked.
                gravity[a] += cp.stiffness * free * va;
                for &(b, vb) in &row {
                    k[(a, b)] += cp.stiffness * va * vb;
                    c[(a, b)] += cp.damping * va * vb;
                }
            }
            let pitch = [(f + 1, 1.0), (r + 1, -1.0)];
            for &(a, va) in &pitch {
                gravity[a] += cp.pitch_stiffness * (pf - pr) * va;
                for &(b, vb) in &pitch {
                    k[(a, b)] += cp.pitch_stiffness * va * vb;
                }
            }
        }
        Ok(VehicleMatrices {
            m,
            c,
            k,
            gravity,
            spring_damping,
        })
    }

    /// Each coupler's free state: the relative heave of its attachment points (m) and the
    /// relative pitch of the bodies (rad) with every car parked alone at nominal gaps.
    pub fn coupler_free_state(&self) -> Result<Vec<(f64, f64)>, Problem> {
        self.couplers
            .iter()
            .map(|cp| {
                let ((zf, pf), (zr, pr)) = (
                    parked_body(&self.cars[cp.front].vehicle)?,
                    parked_body(&self.cars[cp.rear].vehicle)?,
                );
                Ok((zf + cp.front_x * pf - zr - cp.rear_x * pr, pf - pr))
            })
            .collect()
    }
}

/// The body's (heave m, pitch rad) of `v` parked alone with every magnet held at nominal gap:
/// `K_rr u_r = gravity_r`.
fn parked_body(v: &MaglevVehicle) -> Result<(f64, f64), Problem> {
    let mats = v.matrices()?;
    let nm = v.magnets.len();
    let nr = v.n_dofs() - nm;
    let krr = mats.k.view((nm, nm), (nr, nr)).into_owned();
    let g = nalgebra::DVector::from_iterator(nr, mats.gravity[nm..].iter().copied());
    let u = krr.lu().solve(&g).ok_or_else(|| Problem {
        key: "vehicle".into(),
        reason: "the bogies and body are not held by the magnets and springs (singular stiffness)".into(),
    })?;
    let b = v.body_dof() - nm;
    Ok((u[b], u[b + 1]))
}
