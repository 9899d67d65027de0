//! Coupled time integration: linear second-order subsystems joined by nonlinear connectors.
//!
//! The system is `M x'' + C x' + K x = f(t) - sum_j a_j(t) lambda_j`, where `M, C, K` are
//! block-diagonal (each block a *linear subsystem*: a set of modal coordinates with diagonal
//! matrices, or a small dense multibody model), and each *connector* `j` couples blocks through
//! a scalar relative coordinate
//!
//! ```text
//! r_j = r0_j(t) + a_j(t) . x,      r_j' = r0_j'(t) + a_j(t) . x' + a_j'(t) . x
//! ```
//!
//! with a force `lambda_j = law_j(r_j, r_j')` that tends to reduce `r_j`; a law may carry
//! internal state, committed only when a step is accepted ([`law`]). The integrator knows
//! nothing of what the blocks or connectors stand for.
//!
//! ## Method
//! Newmark's method ([`newmark`], average acceleration by default). All blocks and connectors
//! are advanced together, implicitly: each step reduces the coupled equations to the connector
//! forces ([`condense`]), solved by Newton's method ([`newton`]) to a relative force residual of
//! [`NEWTON_TOL`]. Blocks without load or connector are left in exact free vibration until read
//! ([`blocks`]). [`kernels`] holds the arithmetic of the step.
//!
//! ## Files
//! | module | holds |
//! |---|---|
//! | [`blocks`] | block specifications, step matrices, lazy free vibration, the predictor |
//! | [`connectors`] | connector coordinates as runs of coefficients; the editor |
//! | [`law`] | force laws, with trial and commit of internal state |
//! | [`newmark`] | Newmark's coefficients and update formulas |
//! | [`condense`] | the Schur complement on the connector forces |
//! | [`newton`] | Newton's method on the connector forces |
//! | `statics` | static equilibrium and accelerations from the equations of motion |
//! | [`kernels`] | dot products, matrix products by column quads, the AVX2 dispatch |

pub mod blocks;
pub mod condense;
pub mod connectors;
mod error;
pub mod kernels;
pub mod law;
pub mod newmark;
pub mod newton;
mod statics;
#[cfg(test)]
mod tests;

pub use blocks::BlockSpec;
pub use connectors::{ConnectorEditor, Connectors, RATE, VALUE};
pub use error::StepError;
pub use law::{ConnectorLaw, ConnectorLaws, Force, SpringDamper};
pub use newmark::{Coefficients, Newmark};
pub use newton::{Accepted, NEWTON_TOL};

use blocks::{Blocks, Predictor};
use newton::Newton;

/// Displacements (x), velocities (v) and accelerations (a) of all DOFs.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Displacements.
    pub x: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
}

/// The coupled system and its integrator: blocks, connectors and their laws `L`.
///
/// Time is owned here: it is `steps() * dt()`, advanced by [`CoupledSystem::step`].
pub struct CoupledSystem<L = Vec<Box<dyn ConnectorLaw>>> {
    blocks: Blocks,
    /// Current state (valid for active blocks; call [`CoupledSystem::sync`] before reading
    /// inactive ones).
    pub state: State,
    /// External force at the end of the step being taken, set before each step.
    pub f_ext: Vec<f64>,
    connectors: Connectors,
    laws: L,
    accepted: Accepted,
    nm: Coefficients,
    steps: u64,
    last_iterations: usize,
    pred: Predictor,
    newton: Newton,
}

impl<L: ConnectorLaws> CoupledSystem<L> {
    /// Build the system from its blocks and laws, integrated by Newmark's average-acceleration
    /// rule; `dt` is the time step (s) and `stride` the number of steps between reads of inactive
    /// blocks (the output stride), used to precompute their free-vibration transition.
    pub fn new(blocks: Vec<BlockSpec>, laws: L, dt: f64, stride: u64) -> Self {
        Self::with_method(blocks, laws, Newmark::AVERAGE_ACCELERATION, dt, stride)
    }

    /// [`CoupledSystem::new`] with Newmark parameters `method`.
    pub fn with_method(blocks: Vec<BlockSpec>, laws: L, method: Newmark, dt: f64, stride: u64) -> Self {
        let nm = method.coefficients(dt);
        let (blocks, n) = Blocks::new(blocks, &nm, stride);
        Self {
            blocks,
            state: State {
                x: vec![0.0; n],
                v: vec![0.0; n],
                a: vec![0.0; n],
            },
            f_ext: vec![0.0; n],
            connectors: Connectors::default(),
            laws,
            accepted: Accepted::default(),
            nm,
            steps: 0,
            last_iterations: 0,
            pred: Predictor::default(),
            newton: Newton::default(),
        }
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.state.x.len()
    }
    /// Offset of block `b`'s first DOF in the global vectors.
    pub fn block_offset(&self, b: usize) -> usize {
        self.blocks.list[b].offset
    }
    /// Time step (s).
    pub fn dt(&self) -> f64 {
        self.nm.dt
    }
    /// Newmark's coefficients of the step.
    pub fn coefficients(&self) -> &Coefficients {
        &self.nm
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Simulated time (s): steps taken times the step.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.nm.dt
    }
    /// The time the next step ends at (s).
    pub fn next_time(&self) -> f64 {
        (self.steps + 1) as f64 * self.nm.dt
    }
    /// Newton iterations in the last step.
    pub fn last_iterations(&self) -> usize {
        self.last_iterations
    }
    /// The connectors of the last step.
    pub fn connectors(&self) -> &Connectors {
        &self.connectors
    }
    /// Edit the connectors for the next step.
    pub fn edit_connectors(&mut self) -> ConnectorEditor<'_> {
        ConnectorEditor {
            c: &mut self.connectors,
        }
    }
    /// The connectors' laws.
    pub fn laws(&self) -> &L {
        &self.laws
    }
    /// Connector forces of the last step (N), in connector order.
    pub fn lambda(&self) -> &[f64] {
        &self.accepted.lambda
    }
    /// Connector coordinates `r` of the last step.
    pub fn r(&self) -> &[f64] {
        &self.accepted.r
    }
    /// Connector rates `r'` of the last step.
    pub fn rdot(&self) -> &[f64] {
        &self.accepted.rdot
    }

    /// Mark block `b` active (stepped with loads and connectors) or inactive (free vibration,
    /// no force may act on it). Activating a block brings it up to date first.
    pub fn set_active(&mut self, b: usize, active: bool) {
        self.blocks.set_active(b, active, &mut self.state, self.steps);
    }
    /// Set inactive block `b` to rest (state exactly zero; it costs nothing until loaded again):
    /// for a model that knows the block's free vibration has become negligible.
    pub fn put_to_rest(&mut self, b: usize) {
        self.blocks.put_to_rest(b, &mut self.state);
    }
    /// Whether block `b` is inactive and exactly at rest.
    pub fn is_at_rest(&self, b: usize) -> bool {
        self.blocks.is_at_rest(b)
    }
    /// Whether block `b` is active.
    pub fn is_active(&self, b: usize) -> bool {
        self.blocks.list[b].active
    }
    /// Bring every inactive block's state up to the current step.
    pub fn sync(&mut self) {
        self.blocks.sync_all(true, &mut self.state, self.steps);
    }
    /// Like [`CoupledSystem::sync`] for displacements and velocities only: the accelerations of
    /// blocks in free vibration (`a = -c v - k x`) are filled in at the next full sync. For
    /// output that reads displacements.
    pub fn sync_displacements(&mut self) {
        self.blocks.sync_all(false, &mut self.state, self.steps);
    }
    /// Bring inactive block `b` up to the current step (free vibration, exact Newmark
    /// recurrence).
    pub fn sync_block(&mut self, b: usize) {
        self.blocks.advance(b, true, &mut self.state, self.steps);
    }

    /// Take one step of `dt`: `f_ext` and the connectors must describe the time
    /// [`CoupledSystem::next_time`]. On success the laws' state is committed at the step's end.
    ///
    /// Marked `#[inline(always)]` so that a caller inside [`kernels::Simd::run`] gets it
    /// compiled for AVX2.
    #[inline(always)]
    pub fn step(&mut self) -> Result<(), StepError> {
        let t_new = self.next_time();
        blocks::predict(
            &mut self.blocks,
            &self.nm,
            &self.state,
            &self.f_ext,
            &mut self.pred,
        );
        if self.connectors.is_empty() {
            let acc = &mut self.accepted;
            acc.lambda.clear();
            acc.r.clear();
            acc.rdot.clear();
        } else {
            self.last_iterations = self.newton.solve(
                &self.blocks,
                &mut self.connectors,
                &self.laws,
                &self.nm,
                &mut self.pred,
                &mut self.accepted,
                t_new,
            )?;
        }
        self.correct(t_new)?;
        if self.laws.has_state() && !self.connectors.is_empty() {
            let acc = &self.accepted;
            self.laws
                .commit(self.newton.law_of(), &acc.r, &acc.rdot, self.nm.dt);
            let st = &self.state;
            self.laws.sense(&st.x, &st.v, &st.a);
        }
        Ok(())
    }

    /// Newmark correctors: the new state of the active blocks from `a0`.
    #[inline(always)]
    fn correct(&mut self, t_new: f64) -> Result<(), StepError> {
        let p = &self.pred;
        let st = &mut self.state;
        let mut finite = true;
        for blk in self.blocks.active.iter().map(|&b| &self.blocks.list[b]) {
            let r = blk.range();
            finite &= self.nm.correct(
                &p.xt[r.clone()],
                &p.vt[r.clone()],
                &p.a0[r.clone()],
                &mut st.x[r.clone()],
                &mut st.v[r.clone()],
                &mut st.a[r],
            );
        }
        self.steps += 1;
        if !finite {
            return Err(StepError::NonFinite { time: t_new });
        }
        Ok(())
    }

    /// With `on`, Newton keeps the inverse of its matrix when the connectors' layout changes (a
    /// load point onto another structure) instead of forming it anew, and forms it only when
    /// the kept one needs more than five updates (two when off): the same solution to
    /// [`NEWTON_TOL`], far fewer inversions where many connectors see a changing guideway (a
    /// train's 36 magnets at 100 m/s over 500 joints, 40,000 steps: 9,477 inversions and 2.2
    /// updates a step with the default policy; 1 inversion and 2.7 updates with this one; 453
    /// and 3.0, and 11 % more instructions, if formed after four updates). Off by default.
    pub fn keep_newton_matrix_across_layouts(&mut self, on: bool) {
        self.newton.keep_across_layouts = on;
        self.newton.extra_updates = if on { 3 } else { 0 };
    }

    /// With `on`, Newton is set for connector offsets that move fast from step to step (an
    /// irregular surface under the magnets): it starts from the forces extrapolated cubically
    /// from the last four steps instead of quadratically from three, and corrects every update
    /// with a kept matrix to first order for the change of the laws' stiffness since it was
    /// formed. The same solution to [`NEWTON_TOL`]; on the ODU run over a `german_low` guideway,
    /// 1.10 updates a step instead of 1.76 and 25 matrices formed instead of 142. Off by
    /// default: over a flat surface both cost more than they save.
    pub fn expect_fast_offsets(&mut self, on: bool) {
        self.newton.correct_laws = on;
        self.newton.cubic_predictor = on;
    }

    /// Whether the connectors take the direct-index path of the common shape.
    #[cfg(test)]
    fn simple_layout(&self) -> bool {
        self.newton.layout.is_simple()
    }
}
