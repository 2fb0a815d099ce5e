//! The dissipation-law trait.

use siloflow_pressure::FieldError;

/// A constant effective friction and converging-zone weight, as they enter Eq. (5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// mu_eff, the effective friction of the flowing column (>= 0).
    pub mu: f64,
    /// alpha, the weight of the converging zone's dissipation (>= 0).
    pub alpha: f64,
}

/// A dissipation law, selected in a scene by `[dissipation] type = "..."`.
#[typetag::serde(tag = "type")]
pub trait DissipationLaw: std::fmt::Debug + Send + Sync {
    /// The friction this law gives, or the first parameter out of its range (field paths relative
    /// to the `[dissipation]` table).
    fn friction(&self) -> Result<Friction, FieldError>;
}
