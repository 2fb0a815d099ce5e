//! Janssen's static stresses (docs/model.md §3): B = K mu_wall, K_w = K.

use serde::{Deserialize, Serialize};

use siloflow_check as check;

use crate::{FieldError, InternalFriction, PressureLaw, SliceCoefficients};

/// The name that selects Jaky's rule in a scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralRule {
    /// K = 1 - sin(delta) (Jaky).
    Jaky,
}

/// Janssen's K: a number, or `"jaky"` for 1 - sin(delta).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum LateralRatio {
    /// K given (> 0).
    Value(f64),
    /// K from a rule.
    Rule(LateralRule),
}

impl<'de> Deserialize<'de> for LateralRatio {
    /// A number, or the name `"jaky"`; anything else is reported in those words.
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Ratio;
        impl serde::de::Visitor<'_> for Ratio {
            type Value = LateralRatio;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number > 0 or \"jaky\"")
            }

            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<LateralRatio, E> {
                Ok(LateralRatio::Value(v))
            }

            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<LateralRatio, E> {
                Ok(LateralRatio::Value(v as f64))
            }

            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<LateralRatio, E> {
                Ok(LateralRatio::Value(v as f64))
            }

            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<LateralRatio, E> {
                match v {
                    "jaky" => Ok(LateralRatio::Rule(LateralRule::Jaky)),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        deserializer.deserialize_any(Ratio)
    }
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

impl siloflow_check::NumericFields for Janssen {
    fn numeric_fields(&self) -> Vec<&'static str> {
        vec!["tan_delta", "wall_friction", "lateral_ratio"]
    }

    fn numeric_value(&self, name: &str) -> Option<f64> {
        match (name, self.lateral_ratio) {
            ("tan_delta", _) => Some(self.tan_delta),
            ("wall_friction", _) => Some(self.wall_friction),
            ("lateral_ratio", LateralRatio::Value(k)) => Some(k),
            _ => None,
        }
    }

    fn set_numeric(&mut self, name: &str, value: f64) -> bool {
        match name {
            "tan_delta" => self.tan_delta = value,
            "wall_friction" => self.wall_friction = value,
            "lateral_ratio" => self.lateral_ratio = LateralRatio::Value(value),
            _ => return false,
        }
        true
    }
}

#[typetag::serde(name = "janssen")]
impl PressureLaw for Janssen {
    fn wall_friction(&self) -> f64 {
        self.wall_friction
    }

    fn coefficients_on_wall(&self, wall_friction: f64) -> Result<SliceCoefficients, FieldError> {
        check::positive_at_most("tan_delta", self.tan_delta, 1e6, "dimensionless")?;
        check::non_negative_at_most("wall_friction", wall_friction, 1e3, "dimensionless")?;
        let friction = InternalFriction::new(self.tan_delta);
        let k = match self.lateral_ratio {
            LateralRatio::Value(k) => {
                check::positive_at_most("lateral_ratio", k, 1e6, "dimensionless, or \"jaky\"")?
            }
            LateralRatio::Rule(LateralRule::Jaky) => friction.one_minus_sin,
        };
        Ok(SliceCoefficients {
            redirection_factor: k * wall_friction,
            wall_stress_ratio: k,
            tan_phi: friction.wall_yield_tan_phi(wall_friction),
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
