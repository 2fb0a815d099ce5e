//! The internal friction angle delta and Jenike's rule for the wall yield locus (Eq. 13).

/// Trigonometric functions of the effective internal friction angle delta, in forms that keep
/// their accuracy as delta approaches 90 degrees (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InternalFriction {
    /// tan(delta) (> 0).
    pub tan_delta: f64,
    /// s = sin(delta).
    pub sin_delta: f64,
    /// cos^2(delta) = 1/(1 + tan^2 delta).
    pub cos2_delta: f64,
    /// 1 - s = cos^2(delta)/(1 + s), free of cancellation as s -> 1.
    pub one_minus_sin: f64,
}

impl InternalFriction {
    /// The functions of delta for a given `tan_delta > 0`.
    pub fn new(tan_delta: f64) -> Self {
        let sin_delta = tan_delta / tan_delta.hypot(1.0);
        let cos2_delta = 1.0 / tan_delta.mul_add(tan_delta, 1.0);
        Self {
            tan_delta,
            sin_delta,
            cos2_delta,
            one_minus_sin: cos2_delta / (1.0 + sin_delta),
        }
    }

    /// tan(phi) of the wall yield locus by Jenike's rule, Eq. (13):
    /// `mu_wall` if sin(delta) >= `mu_wall`, else sin(delta).
    pub fn wall_yield_tan_phi(&self, wall_friction: f64) -> f64 {
        if self.sin_delta >= wall_friction {
            wall_friction
        } else {
            self.sin_delta
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jenike_rule_both_branches() {
        // tan(delta) = 3/4 gives sin(delta) = 3/5 exactly (3-4-5 triangle).
        let f = InternalFriction::new(0.75);
        assert!((f.sin_delta - 0.6).abs() < 1e-16);
        assert!((f.cos2_delta - 0.64).abs() < 1e-16);
        assert!((f.one_minus_sin - 0.4).abs() < 1e-16);
        // Wall smoother than the material: tan(phi) = mu_wall.
        assert_eq!(f.wall_yield_tan_phi(0.3), 0.3);
        // Wall rougher than sin(delta): the cap, tan(phi) = sin(delta).
        assert_eq!(f.wall_yield_tan_phi(0.9), f.sin_delta);
        // At equality the first branch applies, and both give the same value.
        assert_eq!(f.wall_yield_tan_phi(f.sin_delta), f.sin_delta);
        // A frictionless wall.
        assert_eq!(f.wall_yield_tan_phi(0.0), 0.0);
    }

    #[test]
    fn one_minus_sin_keeps_precision_near_ninety_degrees() {
        // tan(delta) = 100: 1 - sin = 1 - 100/sqrt(10001); series 1/(2 t^2) - 3/(8 t^4) + 5/(16 t^6).
        let t: f64 = 100.0;
        let series = 1.0 / (2.0 * t * t) - 3.0 / (8.0 * t.powi(4)) + 5.0 / (16.0 * t.powi(6));
        let f = InternalFriction::new(t);
        assert!((f.one_minus_sin / series - 1.0).abs() < 1e-12);
    }
}
