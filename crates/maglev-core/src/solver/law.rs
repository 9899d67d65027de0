//! Connector force laws, with optional internal state committed only when a step is accepted.
//!
//! A law gives the force `lambda` (N) that tends to reduce its connector's coordinate `r`, and
//! its derivatives `d lambda / d r`, `d lambda / d r'`, as a [`Force`]. A law may carry internal
//! state (a filter output, a coil current, an integrator): the solver then
//!
//! 1. puts the state in equilibrium with the static solution ([`ConnectorLaws::settle`]);
//! 2. evaluates, within a step, the force at trial end values `(r, r')` reached over `dt` from the
//!    last committed state ([`ConnectorLaws::trial`], `&self`: a trial cannot change the state);
//! 3. commits the state at the accepted end values once the step has converged
//!    ([`ConnectorLaws::commit`]). A step that fails, or is repeated, leaves the committed state
//!    as it was.
//!
//! The derivatives of a trial are those of the discrete map from `(r, r')` to the force over
//! the step (the consistent tangent), so that Newton's method converges quadratically.
//!
//! Law `k` of a system is the law of every connector that names index `k`. A law with internal
//! state describes one physical device (a magnet): it must be used by one connector at a time.

/// Force `lambda` (N) and its derivatives `d lambda / d r`, `d lambda / d r'`.
pub type Force = (f64, f64, f64);

/// A force law without internal state.
pub trait ConnectorLaw {
    /// `(lambda, d lambda / d r, d lambda / d r')` at `(r, r')`.
    fn force(&self, r: f64, rdot: f64) -> Force;
}

impl<L: ConnectorLaw + ?Sized> ConnectorLaw for Box<L> {
    fn force(&self, r: f64, rdot: f64) -> Force {
        (**self).force(r, rdot)
    }
}

/// The force laws of a system's connectors, numbered from 0 (each connector names its law).
///
/// Any `Vec` of [`ConnectorLaw`]s is one (without state). The solver evaluates all connectors in
/// one call per Newton iteration ([`ConnectorLaws::trials`]), so that a set of laws can
/// evaluate them together (vectorised) and a `Vec` of one concrete law type runs without
/// dynamic dispatch.
pub trait ConnectorLaws {
    /// Law `k`'s force at `(r, r')` in its committed state (no time elapsed): the force acting
    /// now, for accelerations from the equations of motion.
    fn force(&self, k: usize, r: f64, rdot: f64) -> Force;

    /// Law `k`'s force at `(r, r')` with its internal state settled there (static equilibrium);
    /// the law itself for laws without state.
    fn steady(&self, k: usize, r: f64, rdot: f64) -> Force {
        self.force(k, r, rdot)
    }

    /// Law `k`'s force at the end of a step of `dt` (s) from its committed state, for trial end
    /// values `(r, r')`.
    fn trial(&self, k: usize, r: f64, rdot: f64, dt: f64) -> Force {
        let _ = dt;
        self.force(k, r, rdot)
    }

    /// `(f[j], kr[j], kv[j]) = trial(law[j], r[j], rdot[j], dt)` for every connector `j`.
    fn trials(
        &self,
        law: &[usize],
        r: &[f64],
        rdot: &[f64],
        dt: f64,
        out: (&mut [f64], &mut [f64], &mut [f64]),
    ) {
        let (f, kr, kv) = out;
        for (j, &k) in law.iter().enumerate() {
            (f[j], kr[j], kv[j]) = self.trial(k, r[j], rdot[j], dt);
        }
    }

    /// Whether any law carries internal state (if not, [`ConnectorLaws::commit`] and
    /// [`ConnectorLaws::settle`] are never called).
    fn has_state(&self) -> bool {
        false
    }

    /// The step of `dt` (s) is accepted with end values `(r[j], rdot[j])` for the connector `j`
    /// of law `law[j]`: commit each law's state there.
    fn commit(&mut self, law: &[usize], r: &[f64], rdot: &[f64], dt: f64) {
        let _ = (law, r, rdot, dt);
    }

    /// Set each law's state to its steady state at `(r[j], rdot[j])` (after a static solution).
    fn settle(&mut self, law: &[usize], r: &[f64], rdot: &[f64]) {
        let _ = (law, r, rdot);
    }

    /// After each commit: the system's displacements, velocities and accelerations at the
    /// step's end, for laws that sense more than their connector (a magnet's own motion).
    fn sense(&mut self, x: &[f64], v: &[f64], a: &[f64]) {
        let _ = (x, v, a);
    }
}

impl<L: ConnectorLaw> ConnectorLaws for Vec<L> {
    fn force(&self, k: usize, r: f64, rdot: f64) -> Force {
        self[k].force(r, rdot)
    }
}

/// Linear spring-damper law `lambda = k (r - r_free) + c r'` (N; tension positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringDamper {
    /// Stiffness (N/m).
    pub k: f64,
    /// Damping (N s/m).
    pub c: f64,
    /// Value of `r` at which the spring is unloaded.
    pub r_free: f64,
}

impl ConnectorLaw for SpringDamper {
    fn force(&self, r: f64, rdot: f64) -> Force {
        (self.k * (r - self.r_free) + self.c * rdot, self.k, self.c)
    }
}
