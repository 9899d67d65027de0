//! A [`Model`] at rest with its reference point at a position: its static equilibrium there,
//! on the flexible guideway or on rigid ground, and the linear plant about it.
//!
//! The flexible plant's mechanical DOFs are the modes of the structures under the vehicle
//! (modal mass 1, stiffness `omega^2`, damping `2 zeta omega`; the other structures' modes are
//! not coupled to the vehicle and are left out) and the vehicle's DOFs; each magnet's gap is
//! its connector as the interaction writes it (`-w phi_m(x)` on the modes, `-1` on the magnet,
//! over its points when spread over its length), whose rate part vanishes at rest. On rigid
//! ground the connectors keep their offsets (nominal gap and surface) and lose their guideway
//! terms, and the vehicle is put in static equilibrium there by the solver with the same laws.

use super::{MagnetForce, MagnetLoop, Mechanics, Part, Plant, PlantError};
use crate::levitation::ForceLaw;
use crate::model::{Model, ModelError};
use crate::motion::{Motion, SpeedProfile};
use crate::scenario::Scenario;
use crate::solver::{BlockSpec, ConnectorLaws, CoupledSystem, StepError, VALUE};
use crate::vehicle::Vehicle;

/// Why a standstill analysis could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StandstillError {
    /// Only a maglev vehicle levitates.
    #[error("the vehicle is not a maglev (vehicle.kind = \"maglev\"): nothing levitates")]
    NotMaglev,
    /// The analysis takes one car.
    #[error("the vehicle is a train: the standstill analysis takes one car; analyse each car alone (its vehicle as the scenario's [vehicle] and [levitation])")]
    Train,
    /// The reference point is not on the guideway.
    #[error("position {position} m is off the guideway (0 to {length} m)")]
    OffGuideway {
        /// The position asked for (m).
        position: f64,
        /// The guideway's length (m).
        length: f64,
    },
    /// The model could not be built.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// No static equilibrium at the position.
    #[error("no static equilibrium at rest at x = {position} m{}: {error}", if *.rigid { " on rigid ground" } else { "" })]
    Equilibrium {
        /// The position (m).
        position: f64,
        /// On rigid ground.
        rigid: bool,
        /// The solver's failure.
        error: StepError,
    },
    /// The plant could not be formed.
    #[error(transparent)]
    Plant(#[from] PlantError),
}

/// The vehicle levitated at rest at one position, linearised.
#[derive(Debug, Clone)]
pub struct AtRest {
    /// Position of the reference point (m).
    pub position: f64,
    /// On rigid ground (no guideway modes).
    pub rigid: bool,
    /// Each magnet's equilibrium gap (m).
    pub gaps: Vec<f64>,
    /// Each magnet's equilibrium force (N).
    pub forces: Vec<f64>,
    /// Guideway modes in the plant.
    pub guideway_modes: usize,
    /// The linear plant.
    pub plant: Plant,
}

/// A maglev model to be placed at rest at positions along its guideway. It keeps the
/// scenario's surface (built over the run's range) and moves the vehicle from position to
/// position; each static solution starts as the model's own does (the guideway undeflected,
/// every magnet at the nominal gap over the surface), so it does not depend on the positions
/// analysed before.
pub struct Standstill {
    model: Model,
}

impl Standstill {
    /// The model of `scenario` (a maglev).
    pub fn new(scenario: Scenario) -> Result<Self, StandstillError> {
        match scenario.vehicle {
            Vehicle::Maglev(..) => {}
            Vehicle::Train(_) => return Err(StandstillError::Train),
            _ => return Err(StandstillError::NotMaglev),
        }
        Ok(Self {
            model: Model::new(scenario)?,
        })
    }

    /// The model (in equilibrium at the last position analysed, or at the scenario's start).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Length of the guideway (m): positions from 0 to this are on it.
    pub fn guideway_length(&self) -> f64 {
        self.model.guideway.total_length()
    }

    /// The vehicle at rest with its reference point at `position` (m), in static equilibrium on
    /// the flexible guideway (or on rigid ground when `rigid`), linearised with delays to Padé
    /// order `pade_order`.
    pub fn at(&mut self, position: f64, rigid: bool, pade_order: usize) -> Result<AtRest, StandstillError> {
        let length = self.guideway_length();
        if !(position.is_finite() && (0.0..=length).contains(&position)) {
            return Err(StandstillError::OffGuideway { position, length });
        }
        let Vehicle::Maglev(v, lev) = &self.model.scenario.vehicle else {
            return Err(StandstillError::NotMaglev);
        };
        let (v, lev) = (v.clone(), *lev);
        let mats = v.matrices().map_err(ModelError::from)?;
        let m = &mut self.model;
        let rest = Motion::from(SpeedProfile {
            start: position,
            speed: 0.0,
            hold_time: 0.0,
            ramp_time: 0.0,
        });
        m.interaction.prepare(0.0, &rest, &m.guideway, &mut m.system);
        let vo = m.vehicle_offset;
        let nv = v.n_dofs();
        // Every magnet at the nominal gap over the surface, the guideway undeflected: where
        // the model's own static solution starts, and so do both here.
        m.system.state.x.iter_mut().for_each(|x| *x = 0.0);
        let start = if m.interaction.surface().is_flat() {
            None
        } else {
            let h: Vec<f64> = (0..v.magnets.len())
                .map(|j| m.interaction.surface_under_magnet(j, position))
                .collect();
            crate::model::follow_surface(&mats.k, &h)
        };
        if let Some(u) = &start {
            m.system.state.x[vo..vo + nv].copy_from_slice(u);
        }
        let failed = |rigid, error| StandstillError::Equilibrium {
            position,
            rigid,
            error,
        };
        m.system.solve_static().map_err(|e| failed(false, e))?;
        let sys = &m.system;
        let conn = sys.connectors();
        let nc = conn.len();
        // Mechanical DOFs: the active structures' modes, then the vehicle's.
        let mut local = vec![usize::MAX; sys.n_dofs()];
        let mut parts = Vec::new();
        let mut modal = Vec::new();
        if !rigid {
            for (s, st) in m.guideway.structures.iter().enumerate() {
                if !sys.is_active(s) {
                    continue;
                }
                let o = sys.block_offset(s);
                for (k, &w) in st.omega.iter().enumerate() {
                    local[o + k] = parts.len();
                    parts.push(Part::Guideway);
                    modal.push((w, st.damping_ratio));
                }
            }
        }
        let ng = parts.len();
        for i in 0..nv {
            local[vo + i] = parts.len();
            parts.push(Part::Vehicle);
        }
        let n = parts.len();
        let mut mech = Mechanics {
            m: nalgebra::DMatrix::zeros(n, n),
            c: nalgebra::DMatrix::zeros(n, n),
            k: nalgebra::DMatrix::zeros(n, n),
            parts,
        };
        for (i, &(w, zeta)) in modal.iter().enumerate() {
            mech.m[(i, i)] = 1.0;
            mech.c[(i, i)] = 2.0 * zeta * w;
            mech.k[(i, i)] = w * w;
        }
        mech.m.view_mut((ng, ng), (nv, nv)).copy_from(&mats.m);
        mech.c.view_mut((ng, ng), (nv, nv)).copy_from(&mats.c);
        mech.k.view_mut((ng, ng), (nv, nv)).copy_from(&mats.k);
        // Each magnet's gap on the DOFs kept.
        let gap_terms: Vec<Vec<(usize, f64)>> = (0..nc)
            .map(|j| {
                conn.terms_of(VALUE, j)
                    .filter(|&(d, _)| local[d] != usize::MAX)
                    .map(|(d, c)| (local[d], c))
                    .collect()
            })
            .collect();
        let (gaps, forces): (Vec<f64>, Vec<f64>) = if rigid {
            // The vehicle alone, the connectors' offsets kept (r0 = r - a . x).
            let mut rig = CoupledSystem::new(
                vec![BlockSpec::Dense {
                    m: mats.m.clone(),
                    c: mats.c.clone(),
                    k: mats.k.clone(),
                }],
                sys.laws().clone(),
                sys.dt(),
                1,
            );
            {
                let mut e = rig.edit_connectors();
                for j in 0..nc {
                    let r0 = sys.r()[j]
                        - conn
                            .terms_of(VALUE, j)
                            .map(|(d, c)| c * sys.state.x[d])
                            .sum::<f64>();
                    e.begin(r0, conn.law(j));
                    for &(d, c) in &gap_terms[j] {
                        e.term(d, c);
                    }
                }
            }
            rig.f_ext.copy_from_slice(&mats.gravity);
            // Started as the model starts: magnets at the nominal gap over the surface.
            if let Some(u) = &start {
                rig.state.x.copy_from_slice(u);
            }
            rig.solve_static().map_err(|e| failed(true, e))?;
            (rig.r().to_vec(), rig.lambda().to_vec())
        } else {
            (sys.r().to_vec(), sys.lambda().to_vec())
        };
        let magnets: Vec<MagnetLoop> = (0..nc)
            .map(|j| {
                let law = conn.law(j);
                let l = v.levitation_of(law, &lev);
                let force = match l.force_law {
                    ForceLaw::Nonlinear => MagnetForce::Electromagnet {
                        levitation: *l,
                        gap: gaps[j],
                        force: forces[j],
                    },
                    _ => {
                        let (_, stiffness, damping) = sys.laws().steady(law, gaps[j], 0.0);
                        MagnetForce::Tangent { stiffness, damping }
                    }
                };
                MagnetLoop {
                    gap: gap_terms[j].clone(),
                    heave: ng + law,
                    force,
                }
            })
            .collect();
        let plant = Plant::new(&mech, &magnets, pade_order)?;
        Ok(AtRest {
            position,
            rigid,
            gaps,
            forces,
            guideway_modes: ng,
            plant,
        })
    }
}
