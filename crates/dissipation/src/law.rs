//! The dissipation-law trait.

use siloflow_check::{FieldError, NumericFields};

/// The effective friction and converging-zone weight, as they enter Eq. (5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// mu_eff at rest (I -> 0): the constant friction of the quasi-static law (>= 0).
    pub mu: f64,
    /// alpha, the weight of the converging zone's dissipation (>= 0).
    pub alpha: f64,
    /// The rate dependence of mu(I) rheology, if any.
    pub rheology: Option<Rheology>,
}

/// mu(I) = mu_s + (mu_2 - mu_s)/(I_0/I + 1) (docs/model.md §4; Jop, Forterre & Pouliquen 2006),
/// with mu_s = [`Friction::mu`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rheology {
    /// mu_2 >= mu_s, the friction as I -> infinity.
    pub mu_2: f64,
    /// I_0 > 0.
    pub i0: f64,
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

    /// mu_eff at inertial number `inertial_number` >= 0: mu_s + [`Self::excess`].
    pub fn effective(&self, inertial_number: f64) -> f64 {
        self.mu + self.excess(inertial_number)
    }

    /// mu_eff - mu_s = (mu_2 - mu_s) I/(I + I_0), computed without subtracting mu_s back (it is
    /// tiny in a silo, I ~ 1e-4, and would lose its digits); 0 for a constant friction.
    pub fn excess(&self, inertial_number: f64) -> f64 {
        match self.rheology {
            None => 0.0,
            Some(Rheology { mu_2, i0 }) => {
                (mu_2 - self.mu) * inertial_number / (inertial_number + i0)
            }
        }
    }

    /// d mu_eff/dI at `inertial_number`: (mu_2 - mu_s) I_0/(I + I_0)^2, 0 for a constant friction.
    pub fn effective_slope(&self, inertial_number: f64) -> f64 {
        match self.rheology {
            None => 0.0,
            Some(Rheology { mu_2, i0 }) => {
                let sum = inertial_number + i0;
                (mu_2 - self.mu) * i0 / (sum * sum)
            }
        }
    }

    /// mu_eff as I -> infinity: mu_2, or the constant friction.
    pub fn saturated(&self) -> f64 {
        self.rheology.map_or(self.mu, |r| r.mu_2)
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
