//! What can go wrong in a command, and its exit code.

use std::fmt;

use siloflow::core::{DEFAULT_MAX_STEPS, MAX_STEP_BUDGET, Method, SolveError};

/// A failed command: bad input (exit 2), an internal failure (exit 1), or a closed output pipe
/// (exit 141, quietly, as a Unix tool that SIGPIPE ends).
#[derive(Debug)]
pub enum Failure {
    /// The user's input is wrong: the message names the file or flag, the value and the range.
    BadInput(String),
    /// siloflow itself failed, or its output could not be written (a full disk, a failing
    /// stream).
    Internal(String),
    /// The reader of standard output went away (`| head`): the program ends without a message.
    ClosedPipe,
}

/// The exit code of a closed output pipe: 128 + SIGPIPE, what a shell reports for a Unix tool
/// that SIGPIPE ended.
pub const CLOSED_PIPE: u8 = 141;

impl Failure {
    /// 2 for bad input, 1 for an internal failure, 141 for a closed pipe.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::BadInput(_) => 2,
            Self::Internal(_) => 1,
            Self::ClosedPipe => CLOSED_PIPE,
        }
    }

    /// A solver's error for a scene solved with the `requested` method: the user's choice of a
    /// method that cannot do the scene is bad input (with the way out); with `auto` it is ours.
    pub fn from_solve(error: SolveError, requested: Method) -> Self {
        match error {
            SolveError::MethodNotApplicable { .. } => Self::BadInput(error.to_string()),
            // A budget the scene set below the default is the scene's choice, not our failure.
            SolveError::StepLimit { steps, .. } if steps < DEFAULT_MAX_STEPS => {
                Self::BadInput(format!(
                    "{error}: raise `solver.max_steps` (at most {MAX_STEP_BUDGET}, default \
                     {DEFAULT_MAX_STEPS})"
                ))
            }
            _ if error.stopped_method().is_some() && requested != Method::Auto => {
                Self::BadInput(format!(
                    "{error}: the method chosen, {requested}, cannot finish this scene within its \
                     limits; method = \"auto\" (the default) solves every valid scene"
                ))
            }
            _ => Self::Internal(error.to_string()),
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadInput(message) => write!(f, "error: {message}"),
            Self::Internal(message) => write!(f, "internal error: {message}"),
            Self::ClosedPipe => Ok(()),
        }
    }
}

impl From<SolveError> for Failure {
    fn from(error: SolveError) -> Self {
        Self::from_solve(error, Method::Auto)
    }
}
