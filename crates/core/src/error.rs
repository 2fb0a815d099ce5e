//! Typed errors of the core crate.

use siloflow_check::FieldError;
use siloflow_input::Location;

use crate::Method;
use crate::ode::OdeError;

/// A scene that cannot be used: bad TOML, an unknown or missing field, or a value out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The text is not valid TOML or does not have the scene's shape.
    #[error("{message}")]
    Syntax {
        /// What the parser found, naming the field, with the closest valid name for a misspelled
        /// key or type.
        message: String,
        /// Where, when known.
        location: Option<Location>,
        /// The dotted path of the key or value at that place, when known.
        field: Option<String>,
    },
    /// A field is out of its physical range.
    #[error("{error}")]
    Field {
        /// The field, its value and the allowed range.
        error: FieldError,
        /// Where the field (or its table) is written, when the scene came from text.
        location: Option<Location>,
    },
}

impl SceneError {
    /// Where in the scene text the error is, when known.
    pub fn location(&self) -> Option<Location> {
        match self {
            Self::Syntax { location, .. } | Self::Field { location, .. } => *location,
        }
    }
}

impl From<FieldError> for SceneError {
    fn from(error: FieldError) -> Self {
        Self::Field {
            error,
            location: None,
        }
    }
}

/// Why a numerical method stopped before the end of the discharge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The adaptive representation of t(M) needed more pieces than allowed.
    #[error(
        "the discharge-time integral did not reach the relative tolerance {tolerance:e} within \
         {max_pieces} pieces (estimated error {estimate:e})"
    )]
    NotConverged {
        /// Requested relative tolerance.
        tolerance: f64,
        /// Work limit.
        max_pieces: usize,
        /// Best error estimate reached.
        estimate: f64,
    },
    /// A time-stepping method used up its step budget (`[solver] max_steps`) before the end of
    /// the discharge.
    #[error("{method} took its {steps} steps (solver.max_steps) and reached only t = {time} s")]
    StepLimit {
        /// The method.
        method: Method,
        /// Steps taken.
        steps: usize,
        /// Where it stopped (s).
        time: f64,
    },
    /// A time-stepping method's step size fell below what floating point resolves.
    #[error("{method}'s step size fell to {step:e} s at t = {time} s")]
    StepSizeUnderflow {
        /// The method.
        method: Method,
        /// The last step size tried (s).
        step: f64,
        /// Where it stopped (s).
        time: f64,
    },
    /// An explicit method stalled at a spurious fixed point of its discrete map (its stages
    /// straddle the kink Q = 0 past the end and cancel).
    #[error("{method} stalled at a spurious fixed point at t = {time} s")]
    SpuriousFixedPoint {
        /// The method.
        method: Method,
        /// Where it stopped (s).
        time: f64,
    },
    /// A linear system of an implicit step was singular.
    #[error("singular matrix: {what}")]
    Singular {
        /// Which matrix.
        what: &'static str,
    },
    /// The requested method does not apply to this scene (a bad input, not a failure).
    #[error("solver.method = {method} does not apply to this scene: {reason}")]
    MethodNotApplicable {
        /// The method.
        method: Method,
        /// Why.
        reason: &'static str,
    },
}

impl SolveError {
    /// The stop of an integration by `method`, as a solve error that names it.
    pub fn from_ode(error: OdeError, method: Method) -> Self {
        match error {
            OdeError::StepLimit { steps, time } => Self::StepLimit {
                method,
                steps,
                time,
            },
            OdeError::StepSizeUnderflow { step, time } => {
                Self::StepSizeUnderflow { method, step, time }
            }
            OdeError::SpuriousFixedPoint { time } => Self::SpuriousFixedPoint { method, time },
            OdeError::Singular { what } => Self::Singular { what },
        }
    }

    /// The method that stopped, for the errors a chosen method's own limits cause.
    pub fn stopped_method(&self) -> Option<Method> {
        match self {
            Self::StepLimit { method, .. }
            | Self::StepSizeUnderflow { method, .. }
            | Self::SpuriousFixedPoint { method, .. } => Some(*method),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_count_lines_and_characters() {
        let text = "a = 1\n[silo]\ndiameter = -1\n";
        let offset = text.find("-1").unwrap();
        assert_eq!(
            Location::of_offset(text, offset),
            Location {
                line: 3,
                column: 12
            }
        );
        assert_eq!(
            Location::of_offset(text, 0),
            Location { line: 1, column: 1 }
        );
        assert_eq!(
            Location::of_offset(text, 10_000),
            Location { line: 4, column: 1 }
        );
    }
}
