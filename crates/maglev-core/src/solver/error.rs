//! Why a step could not be taken.

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// Newton's method on the connector forces did not converge.
    #[error("connector forces did not converge in {iterations} Newton iterations at t = {time} s (largest residual {residual} N on connector {connector})")]
    NotConverged {
        /// Simulated time (s).
        time: f64,
        /// Iterations made.
        iterations: usize,
        /// Largest force residual (N).
        residual: f64,
        /// Connector with the largest residual.
        connector: usize,
    },
    /// The Newton matrix is singular.
    #[error("singular coupled system at t = {time} s")]
    Singular {
        /// Simulated time (s).
        time: f64,
    },
    /// A state value became NaN or infinite.
    #[error("non-finite state at t = {time} s")]
    NonFinite {
        /// Simulated time (s).
        time: f64,
    },
}
