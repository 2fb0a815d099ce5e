//! mu(I) rheology (docs/model.md §4): an effective friction that grows with the inertial number.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use siloflow_check::{self as check, FieldError};

use crate::{DissipationLaw, Friction, RateLaw};

/// Named parameter sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// Jop, Forterre & Pouliquen (Nature 2006), glass beads in plane shear: mu_s = tan 20.9 deg,
    /// mu_2 = tan 32.76 deg, I_0 = 0.279. Plane-shear values, not a silo's effective friction
    /// (docs/model.md §4).
    GlassBeads,
}

impl Preset {
    /// (mu_s, mu_2, I_0).
    pub fn parameters(self) -> (f64, f64, f64) {
        match self {
            Self::GlassBeads => (
                20.9f64.to_radians().tan(),
                32.76f64.to_radians().tan(),
                0.279,
            ),
        }
    }
}

/// The rate dependence of Jop, Forterre & Pouliquen (2006): mu(I) - mu_s =
/// (mu_2 - mu_s) I/(I + I_0) (docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JopRheology {
    /// mu_2 - mu_s > 0.
    pub span: f64,
    /// I_0 > 0.
    pub i0: f64,
}

impl RateLaw for JopRheology {
    fn excess(&self, inertial_number: f64) -> f64 {
        self.span * inertial_number / (inertial_number + self.i0)
    }

    /// (mu_2 - mu_s) I_0/(I + I_0)^2.
    fn excess_slope(&self, inertial_number: f64) -> f64 {
        let sum = inertial_number + self.i0;
        self.span * self.i0 / (sum * sum)
    }

    fn saturated_excess(&self) -> f64 {
        self.span
    }
}

/// mu(I) = mu_s + (mu_2 - mu_s)/(I_0/I + 1), I = v d sqrt(rho_p)/(R_s sqrt(<sigma_rr>))
/// (docs/model.md §4). Give `mu_s`, `mu_2` and `i0`, or a `preset`, not both; `alpha` always. Needs the scene's
/// `particle_density`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuI {
    /// A named parameter set, instead of `mu_s`, `mu_2` and `i0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<Preset>,
    /// mu_s, the friction at I -> 0 (>= 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_s: Option<f64>,
    /// mu_2, the friction at I -> infinity (>= mu_s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_2: Option<f64>,
    /// I_0 (> 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub i0: Option<f64>,
    /// alpha, the converging-zone weight (>= 0).
    pub alpha: f64,
}

siloflow_check::numeric_fields!(MuI { alpha } optional { mu_s, mu_2, i0 });

#[typetag::serde(name = "mu_i")]
impl DissipationLaw for MuI {
    fn friction(&self) -> Result<Friction, FieldError> {
        let alpha = check::non_negative_at_most("alpha", self.alpha, 1e6, "dimensionless")?;
        let (mu_s, mu_2, i0) = match (self.preset, self.mu_s, self.mu_2, self.i0) {
            (Some(preset), None, None, None) => preset.parameters(),
            (Some(_), given_s, given_2, _) => {
                let (field, value) = match (given_s, given_2) {
                    (Some(v), _) => ("mu_s", v),
                    (None, Some(v)) => ("mu_2", v),
                    _ => ("i0", self.i0.unwrap_or(f64::NAN)),
                };
                return Err(FieldError::not_allowed(
                    field,
                    siloflow_check::number(value),
                    "absent when a preset is given: give a preset or explicit values, not both",
                ));
            }
            (None, mu_s, mu_2, i0) => {
                let missing = |field: &str| {
                    FieldError::missing(field, "given, or a preset such as \"glass_beads\"")
                };
                (
                    mu_s.ok_or_else(|| missing("mu_s"))?,
                    mu_2.ok_or_else(|| missing("mu_2"))?,
                    i0.ok_or_else(|| missing("i0"))?,
                )
            }
        };
        let mu_s = check::non_negative_at_most("mu_s", mu_s, 1e3, "dimensionless")?;
        let mu_2 = check::non_negative_at_most("mu_2", mu_2, 1e3, "dimensionless")?;
        if mu_2 < mu_s {
            return Err(FieldError::new("mu_2", mu_2, &format!(">= mu_s = {mu_s}")));
        }
        let i0 = check::positive_at_most("i0", i0, 1e6, "dimensionless")?;
        // mu_2 = mu_s leaves no rate dependence: a constant friction, solved as such.
        Ok(Friction {
            mu: mu_s,
            alpha,
            rheology: (mu_2 > mu_s).then(|| {
                Arc::new(JopRheology {
                    span: mu_2 - mu_s,
                    i0,
                }) as Arc<dyn RateLaw>
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(text: &str) -> Result<Friction, String> {
        let law: Box<dyn DissipationLaw> = toml::from_str(text).map_err(|e| e.to_string())?;
        law.friction().map_err(|e| e.to_string())
    }

    #[test]
    fn preset_is_jop_glass_beads() {
        let f = law("type = \"mu_i\"\npreset = \"glass_beads\"\nalpha = 1.0").unwrap();
        // tan 20.9 deg and tan 32.76 deg (Python's math.tan).
        assert!((f.mu - 0.3818628674187188).abs() < 1e-15);
        assert!((f.saturated() - 0.6434683848584607).abs() < 1e-15);
        // mu(I_0) is halfway between mu_s and mu_2; its slope there (mu_2 - mu_s)/(4 I_0).
        let mu_2 = f.saturated();
        assert!((f.effective(0.279) - 0.5 * (f.mu + mu_2)).abs() < 1e-15);
        assert!((f.effective_slope(0.279) - (mu_2 - f.mu) / (4.0 * 0.279)).abs() < 1e-14);
        assert_eq!(f.effective(0.0), f.mu);
    }

    #[test]
    fn preset_and_values_together_are_an_error() {
        let err =
            law("type = \"mu_i\"\npreset = \"glass_beads\"\nmu_s = 0.3\nalpha = 1.0").unwrap_err();
        assert!(err.contains("mu_s") && err.contains("not both"), "{err}");
        let err =
            law("type = \"mu_i\"\nmu_s = 0.3\nmu_2 = 0.2\ni0 = 0.3\nalpha = 1.0").unwrap_err();
        assert!(err.contains("mu_2"), "{err}");
        let err = law("type = \"mu_i\"\nmu_s = 0.3\nmu_2 = 0.4\nalpha = 1.0").unwrap_err();
        assert!(err.contains("i0") && err.contains("missing"), "{err}");
    }
}
