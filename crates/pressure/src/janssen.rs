//! Janssen's static stresses (model notes §3): B = K mu_wall, K_w = K.

use serde::{Deserialize, Serialize};

use crate::{FieldError, InternalFriction, PressureLaw, SliceCoefficients, check};

/// The name that selects Jaky's rule in a scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralRule {
    /// K = 1 - sin(delta) (Jaky).
    Jaky,
}

/// Janssen's K: a number, or `"jaky"` for 1 - sin(delta).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LateralRatio {
    /// K given (> 0).
    Value(f64),
    /// K from a rule.
    Rule(LateralRule),
}

/// Janssen's static slice law: B = K mu_wall with `wall_friction` as given (no Jenike cap),
/// K_w = K; `tan_phi` is still reported by Jenike's rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Janssen {
    /// tan(delta), the effective internal friction (> 0).
    pub tan_delta: f64,
    /// mu_wall (>= 0).
    pub wall_friction: f64,
    /// K = sigma_rr/sigma_zz: a number > 0, or `"jaky"`.
    pub lateral_ratio: LateralRatio,
}

#[typetag::serde(name = "janssen")]
impl PressureLaw for Janssen {
    fn coefficients(&self) -> Result<SliceCoefficients, FieldError> {
        check::positive_at_most("tan_delta", self.tan_delta, 1e6, "dimensionless")?;
        check::non_negative_at_most("wall_friction", self.wall_friction, 1e3, "dimensionless")?;
        let friction = InternalFriction::new(self.tan_delta);
        let k = match self.lateral_ratio {
            LateralRatio::Value(k) => {
                check::positive_at_most("lateral_ratio", k, 1e6, "dimensionless, or \"jaky\"")?
            }
            LateralRatio::Rule(LateralRule::Jaky) => friction.one_minus_sin,
        };
        Ok(SliceCoefficients {
            redirection_factor: k * self.wall_friction,
            wall_stress_ratio: k,
            tan_phi: friction.wall_yield_tan_phi(self.wall_friction),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jaky_rule_and_values() {
        let law: Box<dyn PressureLaw> = toml::from_str(
            "type = \"janssen\"\ntan_delta = 0.75\nwall_friction = 0.3\nlateral_ratio = \"jaky\"",
        )
        .unwrap();
        let c = law.coefficients().unwrap();
        assert!((c.wall_stress_ratio - 0.4).abs() < 1e-16);
        assert!((c.redirection_factor - 0.12).abs() < 1e-16);
        assert_eq!(c.tan_phi, 0.3);
        let law: Box<dyn PressureLaw> = toml::from_str(
            "type = \"janssen\"\ntan_delta = 0.75\nwall_friction = 0.3\nlateral_ratio = 0.5",
        )
        .unwrap();
        assert_eq!(law.coefficients().unwrap().redirection_factor, 0.15);
        let bad = Janssen {
            tan_delta: 0.75,
            wall_friction: 0.3,
            lateral_ratio: LateralRatio::Value(0.0),
        };
        assert_eq!(bad.coefficients().unwrap_err().field, "lateral_ratio");
        assert!(toml::from_str::<Box<dyn PressureLaw>>("type = \"janssen\"\ntan_delta = 0.75\nwall_friction = 0.3\nlateral_ratio = \"rankine\"").is_err());
    }
}
