//! Why an integration stopped short of its event: the ODE layer's stop reasons, with no method
//! name in them (the discharge layer, which chose the method, names it in its
//! [`crate::SolveError`]).

/// A failed integration.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum OdeError {
    /// The step budget ran out before the event.
    #[error("{steps} steps without reaching the event, at t = {time}")]
    StepLimit {
        /// Steps taken.
        steps: usize,
        /// Where it stopped.
        time: f64,
    },
    /// The step size fell below the resolution of the time.
    #[error("the step size fell to {step} at t = {time}")]
    StepSizeUnderflow {
        /// The last step size tried.
        step: f64,
        /// Where it stopped.
        time: f64,
    },
    /// An accepted step changed nothing where the rate does not vanish: a fixed point of the
    /// discrete map, not of the equation.
    #[error("a spurious fixed point of the discrete map at t = {time}")]
    SpuriousFixedPoint {
        /// Where it stopped.
        time: f64,
    },
    /// A linear system of an implicit step was singular.
    #[error("{what} is singular")]
    Singular {
        /// Which matrix.
        what: &'static str,
    },
}
