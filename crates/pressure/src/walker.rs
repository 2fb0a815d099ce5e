//! Walker's dynamic stresses with a uniform vertical stress across the slice (docs/model.md §3).

use serde::{Deserialize, Serialize};

use crate::state::is_passive;
use siloflow_check as check;

use crate::{FieldError, InternalFriction, PressureLaw, SliceCoefficients, StressState};

/// Walker's slice law (Walker 1966): sin(omega) = sin(phi)/sin(delta); passive
/// B = s sin(omega + phi)/(1 - s cos(omega + phi)), K_w = (1 + s cos(omega + phi))/(1 - s cos(omega + phi));
/// active B = s sin(omega - phi)/(1 + s cos(omega - phi)), K_w = (1 - s cos(omega - phi))/(1 + s cos(omega - phi)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Walker {
    /// tan(delta), the effective internal friction (> 0).
    pub tan_delta: f64,
    /// mu_wall, the grain-wall friction coefficient (>= 0).
    pub wall_friction: f64,
    /// Passive (discharge, default) or active (filling).
    #[serde(default, skip_serializing_if = "is_passive")]
    pub state: StressState,
}

impl Walker {
    /// Passive Walker stresses for `tan_delta` and `wall_friction`.
    pub fn new(tan_delta: f64, wall_friction: f64) -> Self {
        Self {
            tan_delta,
            wall_friction,
            state: StressState::Passive,
        }
    }
}

siloflow_check::numeric_fields!(Walker {
    tan_delta,
    wall_friction
});

#[typetag::serde(name = "walker")]
impl PressureLaw for Walker {
    fn wall_friction(&self) -> f64 {
        self.wall_friction
    }

    fn coefficients_on_wall(&self, wall_friction: f64) -> Result<SliceCoefficients, FieldError> {
        check::positive_at_most("tan_delta", self.tan_delta, 1e6, "dimensionless")?;
        check::non_negative_at_most("wall_friction", wall_friction, 1e3, "dimensionless")?;
        let friction = InternalFriction::new(self.tan_delta);
        let tan_phi = friction.wall_yield_tan_phi(wall_friction);
        let s = friction.sin_delta;
        let phi = tan_phi.atan();
        // In Jenike's cap branch sin(omega) = sin(phi)/s with tan(phi) = s gives omega + phi = pi/2
        // exactly (sin(omega) = cos(phi)); take it exactly there.
        let omega = if tan_phi == s {
            std::f64::consts::FRAC_PI_2 - phi
        } else {
            (phi.sin() / s).asin()
        };
        Ok(match self.state {
            StressState::Passive => {
                let angle = omega + phi;
                // 1 - s cos(omega + phi) = (1 - s) + 2 s sin^2((omega + phi)/2), free of
                // cancellation; exactly 1 in the cap branch.
                let (sin, cos, den) = if tan_phi == s {
                    (1.0, 0.0, 1.0)
                } else {
                    let (sin, cos) = angle.sin_cos();
                    (
                        sin,
                        cos,
                        friction.one_minus_sin + 2.0 * s * (0.5 * angle).sin().powi(2),
                    )
                };
                SliceCoefficients {
                    redirection_factor: s * sin / den,
                    wall_stress_ratio: (1.0 + s * cos) / den,
                    tan_phi,
                }
            }
            StressState::Active => {
                let (sin, cos) = (omega - phi).sin_cos();
                let den = 1.0 + s * cos;
                SliceCoefficients {
                    redirection_factor: s * sin / den,
                    wall_stress_ratio: (1.0 - s * cos) / den,
                    tan_phi,
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cap_branch_gives_b_equal_sin_delta_and_unit_ratio() {
        // Model notes §3: omega + phi = pi/2 exactly, so B = s and K_w = 1.
        let c = Walker::new(0.204, 0.5).coefficients().unwrap();
        let s = InternalFriction::new(0.204).sin_delta;
        assert_eq!(c.redirection_factor, s);
        assert_eq!(c.wall_stress_ratio, 1.0);
    }

    #[test]
    fn frictionless_wall_gives_rankine_ratios() {
        // tan(delta) = 3/4: s = 3/5, K_p = 4, K_a = 1/4.
        let passive = Walker::new(0.75, 0.0).coefficients().unwrap();
        assert_eq!(passive.redirection_factor, 0.0);
        assert!((passive.wall_stress_ratio - 4.0).abs() < 1e-15);
        let active = Walker {
            state: StressState::Active,
            ..Walker::new(0.75, 0.0)
        }
        .coefficients()
        .unwrap();
        assert!((active.wall_stress_ratio - 0.25).abs() < 1e-16);
    }

    /// (tan_delta, wall_friction, B, K_w) from 50-digit mpmath with Walker's textbook formulas
    /// (`tools/reference/special_functions.py`).
    const B_REFERENCE: [(f64, f64, f64, f64); 6] = [
        (0.204, 0.1, 0.1388329781418543, 1.3883297814185429),
        (1.0, 0.3, 0.99386293825228051, 3.3128764608409352),
        (10.0, 0.5, 1.9693436681666144, 3.9386873363332288),
        (100.0, 0.5, 1.9996875605348413, 3.9993751210696825),
        (100.0, 1e-3, 38.463313577641241, 3.846331357764124e+4),
        (0.01, 1e-3, 1.0200966629100058e-3, 1.0200966629100058),
    ];

    #[test]
    fn walker_matches_high_precision_values_up_to_tan_delta_100() {
        for (tan_delta, wall_friction, b, k) in B_REFERENCE {
            let c = Walker::new(tan_delta, wall_friction)
                .coefficients()
                .unwrap();
            assert!(
                (c.redirection_factor / b - 1.0).abs() < 64.0 * f64::EPSILON,
                "B({tan_delta}, {wall_friction}) = {}",
                c.redirection_factor
            );
            assert!(
                (c.wall_stress_ratio / k - 1.0).abs() < 64.0 * f64::EPSILON,
                "K_w({tan_delta}, {wall_friction}) = {}",
                c.wall_stress_ratio
            );
        }
    }
}
