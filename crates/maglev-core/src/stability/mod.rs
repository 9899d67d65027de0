//! Linear stability of the levitated vehicle: mechanics, magnets, coils and controllers (and
//! the flexible guideway) linearised about a static equilibrium at rest, and the eigenvalues
//! of the closed loop.
//!
//! Per magnet `j` at its equilibrium gap `g_s` and force `F_s = C (I_s / g_s)^2`:
//!
//! ```text
//! gap        dg = a_j . x                      (the magnet's connector; at rest its rate is a_j . x')
//! force      dF = k_i dI - k_n dg,             k_i = 2 C I_s / g_s^2, k_n = 2 C I_s^2 / g_s^3
//! command    dc = kp dg + kd dy + ki dz + kv v_abs + ka a_abs,   v_abs = -u_j', a_abs = -u_j''
//! filter     tau dy' = dg' - dy  (tau > 0),    dy = dg' otherwise
//! integral   dz' = dg            (ki > 0)
//! delay      dI_ref = Pade_n(D) dc (D > 0),    dI_ref = dc otherwise
//! coil       ideal current: dI = dI_ref
//!            voltage: L dI' = k_I (dI_ref - dI) + k_i dg',   L = L_s + 2 C / g_s
//! mechanics  M x'' + C x' + K x = -sum_j a_j dF_j
//! ```
//!
//! `u_j` is the magnet's own upward heave. The coil row's `k_i dg'` is the back-EMF of the
//! moving gap, `-I_s L'(g_s) dg'`; the resistance drops out (the current loop feeds it
//! forward), and the supply limit and `I >= 0` are inactive in the linearisation. The delay is
//! the `[n/n]` Padé approximant ([`pade`]). A magnet whose force law is not `F = C (I/g)^2` (the
//! `linearized` and `paper` laws, ideal current sources under PD only) enters by its tangent
//! `dF = k dg + c dg'` ([`MagnetForce::Tangent`]).
//!
//! The acceleration feedback, and the direct term of the Padé approximant, make the command
//! depend on `x''`: the system is assembled as `E s' = A s` and reduced with `E` invertible
//! ([`Plant::new`]).
//!
//! | module | holds |
//! |---|---|
//! | [`pade`] | the Padé approximant of a delay as a cascade of all-pass sections |
//! | `plant` | the descriptor system and its reduction |
//! | [`standstill`] | a [`crate::model::Model`] at rest at a position: its equilibrium and its plant, on the flexible or a rigid guideway |
//!
//! Participation: the share of a mode in the vehicle, guideway and electrical states is the
//! participation factor `p_k = |l_k r_k| / sum_i |l_i r_i|` summed over each group (Pérez-Arriaga,
//! Verghese, Schweppe, IEEE Trans. PAS 101 (1982) 3117), with `r`, `l` the right and left
//! eigenvectors of the state matrix. It does not depend on the units or scaling of the states
//! (metres or millimetres, modal or physical coordinates), so it measures where the mode lives
//! physically, not where its numbers are large. The vehicle's (and guideway's) states are its
//! displacements and velocities; the electrical states are the coil currents and the
//! controllers' filter, integral and delay states.

pub mod pade;
mod plant;
pub mod standstill;

pub use plant::Electromechanics;

use crate::levitation::{ForceLaw, Levitation, OperatingPoint};
use crate::linear::{eigenvalues, participation};
use crate::vehicle::{MaglevVehicle, VehicleMatrices};
use nalgebra::{Complex, DMatrix};
use std::f64::consts::PI;

/// The Padé order used unless asked otherwise.
pub const DEFAULT_PADE_ORDER: usize = 4;

/// Where a mechanical DOF belongs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// A vehicle DOF (magnet, bogie, body).
    Vehicle,
    /// A guideway mode.
    Guideway,
}

/// A linear mechanical system `M x'' + C x' + K x = f` (SI units of its DOFs).
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanics {
    /// Mass matrix.
    pub m: DMatrix<f64>,
    /// Damping matrix.
    pub c: DMatrix<f64>,
    /// Stiffness matrix.
    pub k: DMatrix<f64>,
    /// What each DOF belongs to.
    pub parts: Vec<Part>,
}

/// How a magnet's force answers its gap.
#[derive(Debug, Clone, PartialEq)]
pub enum MagnetForce {
    /// `F = C (I / g)^2` with the coil and controller of `levitation`, at equilibrium gap
    /// `gap` (m) and force `force` (N).
    Electromagnet {
        /// Magnet constant, gains, coil and controller.
        levitation: Levitation,
        /// Equilibrium gap `g_s` (m).
        gap: f64,
        /// Equilibrium force `F_s` (N).
        force: f64,
    },
    /// A law without internal state, by its tangent `dF = k dg + c dg'`.
    Tangent {
        /// `k = dF/dg` (N/m).
        stiffness: f64,
        /// `c = dF/dg'` (N s/m).
        damping: f64,
    },
}

/// A magnet acting on a [`Mechanics`]: its gap `dg = sum coef x[dof]` (the connector's
/// coefficients `a_j`; its force acts on the DOFs as `-a_j F`), the DOF of its own upward heave
/// (for the absolute velocity and acceleration feedback), and its force.
#[derive(Debug, Clone, PartialEq)]
pub struct MagnetLoop {
    /// `(dof, coef)`: the gap's change per displacement (m/m or m per modal unit).
    pub gap: Vec<(usize, f64)>,
    /// DOF of the magnet's upward heave.
    pub heave: usize,
    /// Its force.
    pub force: MagnetForce,
}

/// One state of a [`Plant`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// Displacement of mechanical DOF `dof` (m, rad or modal).
    Displacement {
        /// The DOF.
        dof: usize,
        /// Where it belongs.
        part: Part,
    },
    /// Velocity of mechanical DOF `dof`.
    Velocity {
        /// The DOF.
        dof: usize,
        /// Where it belongs.
        part: Part,
    },
    /// Magnet `magnet`'s filtered gap rate (m/s).
    RateFilter {
        /// Magnet index.
        magnet: usize,
    },
    /// Magnet `magnet`'s integral of the gap error (m s).
    Integral {
        /// Magnet index.
        magnet: usize,
    },
    /// One state of magnet `magnet`'s delay approximant (A).
    Delay {
        /// Magnet index.
        magnet: usize,
    },
    /// Magnet `magnet`'s coil current (A).
    Current {
        /// Magnet index.
        magnet: usize,
    },
}

/// Why a plant could not be formed or analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A magnet names a DOF the mechanics does not have.
    #[error("magnet {magnet} acts on DOF {dof}, but the mechanics has {dofs}")]
    Dof {
        /// Magnet index.
        magnet: usize,
        /// The DOF named.
        dof: usize,
        /// DOFs of the mechanics.
        dofs: usize,
    },
    /// The Padé order is outside 1 ..= [`pade::MAX_ORDER`].
    #[error("the Padé order must be 1 to {} (got {order})", pade::MAX_ORDER)]
    PadeOrder {
        /// The order asked for.
        order: usize,
    },
    /// `E` is singular: the acceleration feedback cancels a mass.
    #[error("the acceleration feedback cancels a magnet's mass (levitation.acceleration_gain times dF/dI equals the mass the magnet moves): the linear system has no state form")]
    Singular,
    /// The eigenvalues did not converge, or a value is not finite.
    #[error("the eigenvalues of the linearised system could not be computed (extreme or non-finite values)")]
    Eigen,
}

/// The closed loop linearised: `s' = A s` over [`Plant::states`].
#[derive(Debug, Clone)]
pub struct Plant {
    a: DMatrix<f64>,
    states: Vec<State>,
}

/// One eigenvalue of a plant (`Im >= 0`: one of each conjugate pair).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// The eigenvalue `lambda` (1/s).
    pub value: Complex<f64>,
}

impl Mode {
    /// Growth rate `Re lambda` (1/s): positive grows.
    pub fn growth_rate(&self) -> f64 {
        self.value.re
    }
    /// Frequency `|Im lambda| / 2 pi` (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.value.im.abs() / (2.0 * PI)
    }
    /// Damping ratio `-Re lambda / |lambda|` (-).
    pub fn damping_ratio(&self) -> f64 {
        let m = self.value.norm();
        if m > 0.0 {
            -self.value.re / m
        } else {
            0.0
        }
    }
}

/// Shares of a mode in the vehicle, guideway and electrical states (sum 1; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Participation {
    /// Vehicle displacements and velocities (-).
    pub vehicle: f64,
    /// Guideway modal displacements and velocities (-).
    pub guideway: f64,
    /// Coil currents and controller states (-).
    pub electrical: f64,
}

/// Whether a plant is stable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Every eigenvalue decays.
    Stable,
    /// The least stable eigenvalue is on the imaginary axis (to round-off).
    Marginal,
    /// An eigenvalue grows.
    Unstable,
}

impl Verdict {
    /// `stable`, `marginal`, `unstable`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Stable => "stable",
            Verdict::Marginal => "marginal",
            Verdict::Unstable => "unstable",
        }
    }
}

/// The eigenvalues of a plant, least stable first.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// One of each conjugate pair and every real eigenvalue, by growth rate descending (then
    /// by frequency).
    pub modes: Vec<Mode>,
    /// Largest `|lambda|` (1/s): the scale of the round-off in the growth rates.
    pub scale: f64,
}

impl Spectrum {
    /// The least stable eigenvalue.
    pub fn least_stable(&self) -> Mode {
        self.modes[0]
    }
    /// Round-off bound of a growth rate (1/s): `1e-9 max(|lambda|, 1)`.
    pub fn tolerance(&self) -> f64 {
        1e-9 * self.scale.max(1.0)
    }
    /// Stable, marginal or unstable, to [`Spectrum::tolerance`].
    pub fn verdict(&self) -> Verdict {
        let g = self.least_stable().growth_rate();
        if g < -self.tolerance() {
            Verdict::Stable
        } else if g > self.tolerance() {
            Verdict::Unstable
        } else {
            Verdict::Marginal
        }
    }
}

impl Plant {
    /// The linear plant of `magnets` acting on `mech`, with delays approximated to Padé order
    /// `pade_order` (used only by magnets with a delay).
    pub fn new(mech: &Mechanics, magnets: &[MagnetLoop], pade_order: usize) -> Result<Self, PlantError> {
        let d = plant::assemble(mech, magnets, pade_order)?;
        let lu = d.e.lu();
        let a = lu.solve(&d.a).ok_or(PlantError::Singular)?;
        if !a.iter().all(|v| v.is_finite()) {
            return Err(PlantError::Singular);
        }
        Ok(Self { a, states: d.states })
    }

    /// The state matrix `A` of `s' = A s`.
    pub fn state_matrix(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// The states, in the order of the state matrix: displacements, velocities, then each
    /// magnet's own.
    pub fn states(&self) -> &[State] {
        &self.states
    }

    /// The state matrix balanced (`D^-1 A D`, Parlett-Reinsch): the same eigenvalues and
    /// participation factors, better conditioned when the states' units differ by orders of
    /// magnitude.
    fn balanced(&self) -> DMatrix<f64> {
        let mut b = self.a.clone();
        crate::linear::balance(&mut b);
        b
    }

    /// The eigenvalues, least stable first.
    pub fn spectrum(&self) -> Result<Spectrum, PlantError> {
        if self.a.nrows() == 0 {
            return Err(PlantError::Eigen);
        }
        let values = eigenvalues(&self.a).ok_or(PlantError::Eigen)?;
        let scale = values.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let mut modes: Vec<Mode> = values
            .iter()
            .filter(|v| v.im >= 0.0)
            .map(|&value| Mode { value })
            .collect();
        modes.sort_by(|p, q| {
            q.value
                .re
                .total_cmp(&p.value.re)
                .then(p.value.im.total_cmp(&q.value.im))
        });
        Ok(Spectrum { modes, scale })
    }

    /// The participation of the mode of eigenvalue `value` (see the module docs), from its
    /// right and left eigenvectors by inverse iteration; `None` if they cannot be found.
    pub fn participation(&self, value: Complex<f64>) -> Option<Participation> {
        let p = participation(&self.balanced(), value)?;
        let mut share = Participation {
            vehicle: 0.0,
            guideway: 0.0,
            electrical: 0.0,
        };
        for (s, &w) in self.states.iter().zip(&p) {
            match plant::part_of(s) {
                Some(Part::Vehicle) => share.vehicle += w,
                Some(Part::Guideway) => share.guideway += w,
                None => share.electrical += w,
            }
        }
        Some(share)
    }
}

/// The maglev vehicle on a rigid, flat guideway at the nominal gaps: each magnet `j` at its
/// operating point `ops[j]`, its own levitation ([`MaglevVehicle::levitation_of`]) with the
/// vehicle's `lev`. The mechanical DOFs are the vehicle's (magnet heaves first), the gap of
/// magnet `j` is `g0 - u_j`.
pub fn rigid_vehicle(
    v: &MaglevVehicle,
    mats: &VehicleMatrices,
    lev: &Levitation,
    ops: &[OperatingPoint],
    pade_order: usize,
) -> Result<Plant, PlantError> {
    let n = v.n_dofs();
    let mech = Mechanics {
        m: mats.m.clone(),
        c: mats.c.clone(),
        k: mats.k.clone(),
        parts: vec![Part::Vehicle; n],
    };
    let magnets: Vec<MagnetLoop> = ops
        .iter()
        .enumerate()
        .map(|(j, op)| {
            let l = v.levitation_of(j, lev);
            MagnetLoop {
                gap: vec![(j, -1.0)],
                heave: j,
                force: match l.force_law {
                    ForceLaw::Nonlinear => MagnetForce::Electromagnet {
                        levitation: *l,
                        gap: l.nominal_gap,
                        force: op.static_force,
                    },
                    _ => MagnetForce::Tangent {
                        stiffness: op.stiffness,
                        damping: op.damping,
                    },
                },
            }
        })
        .collect();
    Plant::new(&mech, &magnets, pade_order)
}
