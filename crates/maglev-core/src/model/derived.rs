//! Figures derived from a built model without running it: masses, static loads, the magnets'
//! linearisation, natural frequencies of guideway and vehicle, and the time step against them.

use super::Model;
use crate::levitation::OperatingPoint;
use crate::stability::{rigid_vehicle, DEFAULT_PADE_ORDER};
use crate::vehicle::modes::{vehicle_modes, vehicle_modes_closed_loop, VehicleModes};
use crate::vehicle::{Vehicle, G};
use std::f64::consts::PI;

/// Masses of the vehicle (kg).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Masses {
    /// Everything the guideway carries (kg); for moving forces, their total over g.
    pub total: f64,
    /// Mass on the secondary suspension: the car body, or the sprung mass (kg).
    pub sprung: f64,
    /// All bogies (kg); 0 unless a maglev.
    pub bogies: f64,
    /// All magnets (kg); 0 unless a maglev.
    pub magnets: f64,
}

/// Figures derived from a built model.
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// Vehicle masses.
    pub masses: Masses,
    /// Static force on the guideway of every load point or magnet, positive down (N).
    pub static_loads: Vec<f64>,
    /// Levitation linearisation of every magnet (maglev only).
    pub magnets: Vec<OperatingPoint>,
    /// Retained guideway frequencies, ascending (Hz).
    pub guideway_hz: Vec<f64>,
    /// Natural frequencies of the vehicle on a rigid guideway, ascending (Hz); for a maglev
    /// with each magnet on its closed-loop levitation stiffness, for a sprung mass its
    /// spring-mass frequency; empty for moving forces.
    pub vehicle_hz: Vec<f64>,
    /// Maglev: modes, labels and the closed-loop stability verdict; for magnets with a voltage
    /// coil or controller terms beyond PD, the damped modes and the verdict of the full
    /// electrical model on rigid ground (`crate::stability::rigid_vehicle`, delays to Padé
    /// order [`DEFAULT_PADE_ORDER`]).
    pub vehicle_modes: Option<VehicleModes>,
    /// Integration time step (s).
    pub time_step: f64,
    /// Highest frequency in the time integration, guideway or vehicle (Hz).
    pub highest_hz: f64,
}

impl Derived {
    /// Figures of `model`.
    pub fn of(model: &Model) -> Self {
        let sc = &model.scenario;
        let static_loads: Vec<f64>;
        let mut vehicle_hz = Vec::new();
        let mut vehicle_modes_ = None;
        let masses = match &sc.vehicle {
            Vehicle::MovingForce(f) => {
                static_loads = f.iter().map(|f| f.force).collect();
                let total = static_loads.iter().sum::<f64>() / G;
                Masses {
                    total,
                    sprung: 0.0,
                    bogies: 0.0,
                    magnets: 0.0,
                }
            }
            Vehicle::SprungMass(s) => {
                static_loads = vec![s.mass * G];
                vehicle_hz.push((s.stiffness / s.mass).sqrt() / (2.0 * PI));
                Masses {
                    total: s.mass,
                    sprung: s.mass,
                    bogies: 0.0,
                    magnets: 0.0,
                }
            }
            Vehicle::Maglev(..) | Vehicle::Train(_) => {
                let t = sc.vehicle.train().expect("a maglev");
                static_loads = model.operating_points.iter().map(|op| op.static_force).collect();
                // Each car alone on rigid ground (the couplers join the bodies' slow motions;
                // the levitation verdict is each car's): the least stable car's modes.
                for (c, car) in t.cars.iter().enumerate() {
                    let (v, lev) = (&car.vehicle, &car.levitation);
                    let Ok(mats) = v.matrices() else { continue };
                    let j0 = t.first_magnet(c);
                    let ops = &model.operating_points[j0..j0 + v.magnets.len()];
                    let electrical =
                        (0..v.magnets.len()).any(|j| !v.levitation_of(j, lev).is_pd_current_source());
                    // Coils and controllers with states: the verdict of the full linear model
                    // on rigid ground (the paper's magnets: their stiffness and damping).
                    let vm = if electrical {
                        let plant = rigid_vehicle(v, &mats, lev, ops, DEFAULT_PADE_ORDER).ok();
                        vehicle_modes_closed_loop(v, &mats, ops, plant.as_ref().map(|p| p.state_matrix()))
                    } else {
                        vehicle_modes(v, &mats, ops)
                    };
                    vehicle_hz.extend(vm.modes.iter().map(|m| m.frequency_hz));
                    let worse = vehicle_modes_
                        .as_ref()
                        .is_none_or(|w: &VehicleModes| vm.max_real_part > w.max_real_part);
                    if worse {
                        vehicle_modes_ = Some(vm);
                    }
                }
                let cars = t.cars.iter().map(|c| &c.vehicle);
                Masses {
                    total: t.total_mass(),
                    sprung: cars.clone().map(|v| v.body.mass).sum(),
                    bogies: cars.clone().flat_map(|v| &v.bogies).map(|b| b.mass).sum(),
                    magnets: cars.flat_map(|v| &v.magnets).map(|m| m.mass).sum(),
                }
            }
        };
        let guideway_hz = model.guideway.frequencies_hz();
        let highest_hz = guideway_hz.iter().chain(&vehicle_hz).copied().fold(0.0, f64::max);
        Self {
            masses,
            static_loads,
            magnets: model.operating_points.clone(),
            guideway_hz,
            vehicle_hz,
            vehicle_modes: vehicle_modes_,
            time_step: sc.run.time_step,
            highest_hz,
        }
    }

    /// Time steps per period of the highest retained frequency (infinite with none).
    pub fn steps_per_period(&self) -> f64 {
        self.steps_per_period_at(self.highest_hz)
    }

    /// Newmark average-acceleration period error at the highest retained frequency,
    /// `(omega dt)^2 / 12` (fraction).
    pub fn period_error(&self) -> f64 {
        self.period_error_at(self.highest_hz)
    }

    /// Time steps per period of frequency `f` (Hz).
    pub fn steps_per_period_at(&self, f: f64) -> f64 {
        1.0 / (self.time_step * f)
    }

    /// Newmark average-acceleration period error `(omega dt)^2 / 12` at frequency `f` (Hz).
    pub fn period_error_at(&self, f: f64) -> f64 {
        let wdt = 2.0 * PI * f * self.time_step;
        wdt * wdt / 12.0
    }

    /// Highest vehicle frequency (Hz), 0 for moving forces.
    pub fn vehicle_max_hz(&self) -> f64 {
        self.vehicle_hz.iter().copied().fold(0.0, f64::max)
    }
}
