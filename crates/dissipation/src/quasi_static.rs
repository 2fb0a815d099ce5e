//! The paper's quasi-static dissipation: a constant mu(I) = mu (Eq. 5, docs/model.md §4).

use serde::{Deserialize, Serialize};
use siloflow_check::{self as check, FieldError};

use crate::{DissipationLaw, Friction};

/// Constant effective friction: the quasi-static limit I -> 0 of mu(I) rheology (Eq. 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuasiStatic {
    /// mu_eff (>= 0; default 0.2, the paper's fit).
    #[serde(default = "default_mu")]
    pub mu: f64,
    /// alpha, the converging-zone weight (>= 0; default 2.5, the paper's fit).
    #[serde(default = "default_alpha")]
    pub alpha: f64,
}

fn default_mu() -> f64 {
    0.2
}

fn default_alpha() -> f64 {
    2.5
}

siloflow_check::numeric_fields!(QuasiStatic { mu, alpha });

#[typetag::serde(name = "quasi_static")]
impl DissipationLaw for QuasiStatic {
    fn friction(&self) -> Result<Friction, FieldError> {
        Ok(Friction::constant(
            check::non_negative_at_most("mu", self.mu, 1e3, "dimensionless")?,
            check::non_negative_at_most("alpha", self.alpha, 1e6, "dimensionless")?,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers_fit() {
        let law: Box<dyn DissipationLaw> = toml::from_str("type = \"quasi_static\"").unwrap();
        let friction = law.friction().unwrap();
        assert_eq!((friction.mu, friction.alpha), (0.2, 2.5));
        assert!(friction.rheology.is_none());
    }

    #[test]
    fn rejects_negative_friction() {
        let err = QuasiStatic {
            mu: -0.1,
            alpha: 2.5,
        }
        .friction()
        .unwrap_err();
        assert_eq!(err.field, "mu");
        let err = QuasiStatic {
            mu: 0.2,
            alpha: f64::INFINITY,
        }
        .friction()
        .unwrap_err();
        assert_eq!(err.field, "alpha");
    }
}
