//! The assembled model: the guideway's structures and modes, the vehicle's matrices, the
//! magnets' operating points and laws, the interaction between them, and the coupled system
//! in static equilibrium at t = 0, ready to be stepped by a [`crate::simulation::Simulation`].
//!
//! | module | holds |
//! |---|---|
//! | `assembly` | building the model from a [`Scenario`] |
//! | [`derived`] | figures derived without running: masses, static loads, frequencies |
//! | [`estimate`] | the memory and output size of a run, from the scenario alone |
//! | [`signals`] | every channel the model can record, described once |

mod assembly;
pub mod derived;
pub mod estimate;
pub mod signals;

use crate::guideway::{Guideway, Location};
use crate::interaction::{Interaction, Laws};
use crate::levitation::OperatingPoint;
use crate::problem::Problem;
use crate::scenario::Scenario;
use crate::solver::{CoupledSystem, StepError};
use crate::vehicle::{PointForce, Vehicle, G};
pub(crate) use assembly::follow_surface;
pub use assembly::{profile_range, static_shares, PROFILE_MARGIN};
pub use derived::{Derived, Masses};
pub use estimate::RunEstimate;
pub use signals::{Channel, Quantity};

/// A structure in free vibration is set to rest once its deflection bound falls below this (m):
/// a nanometre, a millionth of the deflections of interest.
pub const REST_DEFLECTION: f64 = 1e-9;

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

/// The assembled model (see the module docs).
pub struct Model {
    /// The scenario it was built from.
    pub scenario: Scenario,
    /// Guideway FE model and modes.
    pub guideway: Guideway,
    /// Operating points of the magnets (maglev only).
    pub operating_points: Vec<OperatingPoint>,
    /// The coupled system: its state is the model's state.
    pub(crate) system: CoupledSystem<Laws>,
    /// Where the vehicle meets the guideway.
    pub(crate) interaction: Interaction,
    /// First DOF of the vehicle's block.
    pub(crate) vehicle_offset: usize,
    /// Each span's mid-span location and the mode values there.
    pub(crate) midspan: Vec<(Location, Vec<f64>)>,
    /// Per structure, `max |phi_m|` of each mode (m), for the rest test of spans left behind.
    pub(crate) mode_peaks: Vec<Vec<f64>>,
    /// The channels recorded, in column order, and as runs of one quantity.
    channels: Vec<Channel>,
    groups: Vec<(Quantity, usize, usize, usize)>,
    /// DOF of each car body's heave (or of the sprung mass) within the vehicle block.
    body_dofs: Vec<usize>,
    /// DOF of each bogie's heave (over all cars) within the vehicle block.
    bogie_dofs: Vec<usize>,
    /// Output rows written so far (spans left behind are checked for rest every 16th).
    rows_written: u64,
    /// Figures derived from the model, computed once on demand.
    derived: std::cell::OnceCell<Derived>,
}

impl Model {
    /// Time steps between output rows.
    pub fn stride(&self) -> u64 {
        self.scenario.run.stride()
    }

    /// Time steps of a complete run.
    pub fn n_steps(&self) -> u64 {
        self.scenario.run.steps()
    }

    /// Number of output rows of a complete run (the initial state included).
    pub fn output_rows(&self) -> u64 {
        self.n_steps() / self.stride() + 1
    }

    /// The coupled system (state, forces) at the current time.
    pub fn system(&self) -> &CoupledSystem<Laws> {
        &self.system
    }

    /// Override Newton's setting for connector offsets that move fast, chosen when the model
    /// is built (on over a surface that is not flat; see
    /// [`CoupledSystem::expect_fast_offsets`]). It steers the iteration only: the solution is
    /// the same to the Newton tolerance either way, at a different cost.
    pub fn expect_fast_offsets(&mut self, on: bool) {
        self.system.expect_fast_offsets(on);
    }

    /// Where the vehicle meets the guideway.
    pub fn interaction(&self) -> &Interaction {
        &self.interaction
    }

    /// The recorded channels, in column order.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Figures derived from the model ([`Derived::of`]), computed on first use and kept.
    pub fn derived(&self) -> &Derived {
        self.derived.get_or_init(|| Derived::of(self))
    }

    /// Static point loads of the vehicle, `(offset from reference point, force down)`.
    pub fn static_loads(&self) -> Vec<PointForce> {
        match &self.scenario.vehicle {
            Vehicle::MovingForce(f) => f.clone(),
            Vehicle::SprungMass(s) => vec![PointForce {
                offset: 0.0,
                force: s.mass * G,
            }],
            Vehicle::Maglev(..) | Vehicle::Train(_) => self
                .interaction
                .magnets()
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
}
