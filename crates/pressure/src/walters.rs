//! Walters' dynamic (discharge) stresses, Eq. (12), in the cancellation-free forms of docs/model.md §3.

use serde::{Deserialize, Serialize};

use crate::state::is_passive;
use siloflow_check as check;

use crate::{FieldError, InternalFriction, PressureLaw, SliceCoefficients, StressState};

/// Walters' dynamic stresses for a discharging silo (Eq. 12); passive unless `state = "active"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Walters {
    /// tan(delta), the effective internal friction (> 0).
    pub tan_delta: f64,
    /// mu_wall, the grain-wall friction coefficient (>= 0; 0 is a frictionless wall).
    pub wall_friction: f64,
    /// Passive (discharge, default) or active (filling).
    #[serde(default, skip_serializing_if = "is_passive")]
    pub state: StressState,
}

/// Walters' y and 1 - y at c = tan^2(phi)/tan^2(delta) in [0, 1], given `one_minus_c` = 1 - c
/// (docs/model.md §3): with t = sqrt(1 - c), y = (2/3)(1 + t + t^2)/(1 + t) and
/// 1 - y = c (1 + 2t)/(3 (1 + t)^2), both free of the cancellation of Eq. (12)'s y as c -> 0.
pub fn walters_y(c: f64, one_minus_c: f64) -> (f64, f64) {
    let t = one_minus_c.sqrt();
    let y = (2.0 / 3.0) * (1.0 + t + t * t) / (1.0 + t);
    let one_minus_y = c * (1.0 + 2.0 * t) / (3.0 * (1.0 + t) * (1.0 + t));
    (y, one_minus_y)
}

impl Walters {
    /// Passive Walters stresses for `tan_delta` and `wall_friction`.
    pub fn new(tan_delta: f64, wall_friction: f64) -> Self {
        Self {
            tan_delta,
            wall_friction,
            state: StressState::Passive,
        }
    }

    /// Eq. (12) for the given internal friction and tan(phi) <= sin(delta):
    /// B = tan(phi) cos^2(delta)/den and K_w = cos^2(delta)/den, with the passive
    /// den = (1 - s)^2 + 2 s (1 - y) and the active den = (1 + s^2) + 2 y s (docs/model.md §3).
    pub fn slice_coefficients(
        friction: &InternalFriction,
        tan_phi: f64,
        state: StressState,
    ) -> SliceCoefficients {
        // rho = tan(phi)/tan(delta) < 1 since tan(phi) <= sin(delta) < tan(delta).
        let rho = tan_phi / friction.tan_delta;
        let (y, one_minus_y) = walters_y(rho * rho, (1.0 - rho) * (1.0 + rho));
        let s = friction.sin_delta;
        let den = match state {
            StressState::Passive => friction.one_minus_sin.powi(2) + 2.0 * s * one_minus_y,
            StressState::Active => (1.0 + s * s) + 2.0 * y * s,
        };
        SliceCoefficients {
            redirection_factor: tan_phi * friction.cos2_delta / den,
            wall_stress_ratio: friction.cos2_delta / den,
            tan_phi,
        }
    }
}

siloflow_check::numeric_fields!(Walters {
    tan_delta,
    wall_friction
});

#[typetag::serde(name = "walters")]
impl PressureLaw for Walters {
    fn wall_friction(&self) -> f64 {
        self.wall_friction
    }

    fn coefficients_on_wall(&self, wall_friction: f64) -> Result<SliceCoefficients, FieldError> {
        check::positive_at_most("tan_delta", self.tan_delta, 1e6, "dimensionless")?;
        check::non_negative_at_most("wall_friction", wall_friction, 1e3, "dimensionless")?;
        let friction = InternalFriction::new(self.tan_delta);
        let tan_phi = friction.wall_yield_tan_phi(wall_friction);
        Ok(Self::slice_coefficients(&friction, tan_phi, self.state))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// (c, y, 1 - y) from 50-digit mpmath (`tools/reference/special_functions.py`).
    const Y_REFERENCE: [(f64, f64, f64); 9] = [
        (1e-300, 1.0, 2.5000000000000001e-301),
        (1e-16, 0.99999999999999997, 2.5e-17),
        (1e-8, 0.9999999975, 2.5000000041666667e-9),
        (1e-3, 0.99974995831770052, 2.5004168229948373e-4),
        (0.1, 0.97456687836358387, 0.025433121636416132),
        (0.5, 0.86192881254230165, 0.13807118745769835),
        (0.9, 0.71731646177653051, 0.28268353822346949),
        (0.999999, 0.66666733266733269, 0.33333266733266731),
        (1.0, 0.66666666666666667, 0.33333333333333333),
    ];

    #[test]
    fn walters_y_matches_high_precision_values() {
        for (c, y, one_minus_y) in Y_REFERENCE {
            let (yc, omy) = walters_y(c, 1.0 - c);
            assert!(rel(yc, y) <= 4.0 * f64::EPSILON, "y({c})");
            // 1 - c itself is rounded for c < 1/2; that costs at most one more ulp.
            assert!(
                rel(omy, one_minus_y) <= 6.0 * f64::EPSILON,
                "1 - y({c}): {omy}"
            );
        }
        assert_eq!(walters_y(0.0, 1.0), (1.0, 0.0));
    }

    /// (tan_delta, wall_friction, B, K_w) from 50-digit mpmath with the textbook Eq. (12).
    const B_REFERENCE: [(f64, f64, f64, f64); 10] = [
        (0.01, 0.5, 0.010132594914637635, 1.0133101531718256),
        (0.01, 1e-3, 1.0201488724672167e-3, 1.0201488724672167),
        (0.204, 0.5, 0.25098773743926193, 1.2556718474290964),
        (0.204, 1e-3, 1.4996295034297327e-3, 1.4996295034297327),
        (1.0, 0.5, 1.4024964041224611, 2.8049928082449222),
        (1.0, 1e-3, 5.8284031040259037e-3, 5.8284031040259036),
        (10.0, 0.5, 3.9012693262121571, 7.8025386524243142),
        (10.0, 1e-3, 0.4019163248222761, 401.9163248222761),
        (100.0, 0.5, 3.9989836356557668, 7.9979672713115336),
        (100.0, 1e-3, 39.21757013662518, 3.921757013662518e+4),
    ];

    #[test]
    fn walters_b_matches_high_precision_values_up_to_tan_delta_100() {
        for (tan_delta, wall_friction, b, k) in B_REFERENCE {
            let c = Walters::new(tan_delta, wall_friction)
                .coefficients()
                .unwrap();
            assert!(
                rel(c.redirection_factor, b) <= 16.0 * f64::EPSILON,
                "B({tan_delta}, {wall_friction})"
            );
            assert!(
                rel(c.wall_stress_ratio, k) <= 16.0 * f64::EPSILON,
                "K_w({tan_delta}, {wall_friction})"
            );
        }
    }

    #[test]
    fn paper_anchor() {
        // Model notes §9: tan(delta) = 0.204, mu_wall = 0.5 give tan(phi) = sin(delta) = 0.19988
        // and B = 0.25099.
        let c = Walters::new(0.204, 0.5).coefficients().unwrap();
        assert!((c.tan_phi - 0.19988).abs() < 5e-6);
        assert!((c.redirection_factor - 0.25099).abs() < 5e-6);
    }

    #[test]
    fn frictionless_wall_gives_passive_rankine_ratio() {
        // mu_wall = 0: B = 0 and K_w = K_p = (1 + s)/(1 - s) (docs/model.md §3).
        let c = Walters::new(0.75, 0.0).coefficients().unwrap();
        assert_eq!(c.redirection_factor, 0.0);
        assert!(rel(c.wall_stress_ratio, 1.6 / 0.4) < 4.0 * f64::EPSILON);
    }

    #[test]
    fn rejects_out_of_range_parameters() {
        let err = Walters::new(0.0, 0.5).coefficients().unwrap_err();
        assert_eq!(err.field, "tan_delta");
        let err = Walters::new(0.2, -0.1).coefficients().unwrap_err();
        assert_eq!(err.field, "wall_friction");
        assert!(Walters::new(f64::NAN, 0.5).coefficients().is_err());
    }
}
