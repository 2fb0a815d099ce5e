//! The dissipation-law trait, and what a law resolves to.

use std::sync::Arc;

use siloflow_check::{FieldError, NumericFields};

/// The effective friction and converging-zone weight, as they enter Eq. (5).
#[derive(Debug, Clone)]
pub struct Friction {
    /// mu_eff at rest (I -> 0): the constant friction of the quasi-static law (>= 0).
    pub mu: f64,
    /// alpha, the weight of the converging zone's dissipation (>= 0).
    pub alpha: f64,
    /// The rate dependence mu_eff(I) - mu, if any: any [`RateLaw`], from this crate or another.
    pub rheology: Option<Arc<dyn RateLaw>>,
}

/// How the effective friction grows with the inertial number I (docs/model.md §4):
/// mu_eff(I) = mu + excess(I). The solver finds the flow rate as the root of an equation that is
/// increasing in Q only if the excess is: a law must be non-negative, zero at I = 0 and
/// non-decreasing, with a finite limit as I -> infinity.
pub trait RateLaw: std::fmt::Debug + Send + Sync {
    /// mu_eff(I) - mu at `inertial_number` >= 0, computed without subtracting mu (it is tiny in
    /// a silo, I ~ 1e-4, and would lose its digits).
    fn excess(&self, inertial_number: f64) -> f64;

    /// d excess/dI at `inertial_number` >= 0.
    fn excess_slope(&self, inertial_number: f64) -> f64;

    /// The excess as I -> infinity (an empty column's limit).
    fn saturated_excess(&self) -> f64;
}

impl Friction {
    /// A rate-independent friction.
    pub fn constant(mu: f64, alpha: f64) -> Self {
        Self {
            mu,
            alpha,
            rheology: None,
        }
    }

    /// mu_eff at inertial number `inertial_number` >= 0: mu + [`Self::excess`].
    pub fn effective(&self, inertial_number: f64) -> f64 {
        self.mu + self.excess(inertial_number)
    }

    /// mu_eff - mu at `inertial_number`; 0 for a constant friction.
    pub fn excess(&self, inertial_number: f64) -> f64 {
        self.rheology
            .as_ref()
            .map_or(0.0, |law| law.excess(inertial_number))
    }

    /// d mu_eff/dI at `inertial_number`; 0 for a constant friction.
    pub fn effective_slope(&self, inertial_number: f64) -> f64 {
        self.rheology
            .as_ref()
            .map_or(0.0, |law| law.excess_slope(inertial_number))
    }

    /// mu_eff as I -> infinity.
    pub fn saturated(&self) -> f64 {
        self.mu
            + self
                .rheology
                .as_ref()
                .map_or(0.0, |law| law.saturated_excess())
    }
}

/// A dissipation law, selected in a scene by `[dissipation] type = "..."`.
#[typetag::serde(tag = "type")]
pub trait DissipationLaw:
    std::fmt::Debug + Send + Sync + NumericFields + dyn_clone::DynClone
{
    /// The friction this law gives, or the first parameter out of its range (field paths relative
    /// to the `[dissipation]` table).
    fn friction(&self) -> Result<Friction, FieldError>;
}

dyn_clone::clone_trait_object!(DissipationLaw);
