//! What can go wrong in a command, and its exit code.

use std::fmt;

/// A failed command: bad input (exit 2) or an internal failure (exit 1).
#[derive(Debug)]
pub enum Failure {
    /// The user's input is wrong: the message names the file or flag, the value and the range.
    BadInput(String),
    /// siloflow itself failed (a solver limit, an unwritable output).
    Internal(String),
}

impl Failure {
    /// 2 for bad input, 1 for an internal failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::BadInput(_) => 2,
            Self::Internal(_) => 1,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadInput(message) => write!(f, "error: {message}"),
            Self::Internal(message) => write!(f, "internal error: {message}"),
        }
    }
}

impl From<siloflow::core::SolveError> for Failure {
    fn from(error: siloflow::core::SolveError) -> Self {
        match error {
            siloflow::core::SolveError::MethodNotApplicable { .. } => {
                Self::BadInput(error.to_string())
            }
            _ => Self::Internal(error.to_string()),
        }
    }
}
