//! The error every model parameter check returns.

use std::fmt;

/// The value of a [`FieldError`] for a field that is not given at all.
pub const MISSING: &str = "missing";

/// A parameter outside its physical range: its dotted path, its value and the allowed range.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct FieldError {
    /// Dotted path of the field, e.g. `pressure.tan_delta`.
    pub field: String,
    /// The offending value as written.
    pub value: String,
    /// The allowed range, with units, e.g. `> 0 (m)`.
    pub allowed: String,
}

impl FieldError {
    /// A field error for `field` with `value` and the `allowed` range.
    pub fn new(field: &str, value: impl fmt::Display, allowed: &str) -> Self {
        Self {
            field: field.to_owned(),
            value: value.to_string(),
            allowed: allowed.to_owned(),
        }
    }

    /// The same error with its path placed under the table `prefix`.
    #[must_use]
    pub fn within(mut self, prefix: &str) -> Self {
        self.field = format!("{prefix}.{}", self.field);
        self
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.value == MISSING {
            return write!(
                f,
                "`{}` is missing: it must be {}",
                self.field, self.allowed
            );
        }
        write!(
            f,
            "`{}` = {} is out of range: it must be {}",
            self.field, self.value, self.allowed
        )
    }
}
