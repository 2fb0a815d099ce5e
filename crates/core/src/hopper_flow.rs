//! How grains flow through a hopper (docs/model.md §24): the flow regime by Jenike's mass-flow
//! boundary, the angle the flow converges at, and the factor its convergence puts on the rate.

use siloflow_check::{self as check, FieldError};

use crate::hopper::{Hopper, HopperShape, HopperSpec};

/// The flat base's converging channel (degrees from the vertical): the band of docs/model.md §4,
/// H_c = (L - h)/2, converges at 45 degrees.
pub const DEFAULT_CHANNEL_ANGLE: f64 = 45.0;

/// Rose & Tanaka's exponent of the hopper factor, (tan(theta) tan(phi_d))^(-0.35) (Rose, H. E.
/// and Tanaka, T., The Engineer 208 (1959) 465-469): the default of e in Q ~ F^e.
pub const ROSE_TANAKA_EXPONENT: f64 = 0.35;

/// The range of the effective angle of internal friction (degrees) where the mass-flow boundary's
/// approximation is defined: (1 - sin phi_e)/(2 sin phi_e) <= 1 needs phi_e >= 19.47 degrees.
pub const EFFECTIVE_FRICTION_RANGE: (f64, f64) = (20.0, 70.0);

/// Mass flow or funnel flow (docs/model.md §24).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// Every grain moves; the grains slide on the hopper's walls.
    MassFlow,
    /// The grains flow in a channel; those outside it, against the walls, stand still until the
    /// channel has drained past them.
    FunnelFlow,
}

impl Regime {
    /// The regime's name in outputs.
    pub fn name(&self) -> &'static str {
        match self {
            Self::MassFlow => "mass_flow",
            Self::FunnelFlow => "funnel_flow",
        }
    }
}

/// A hopper with the flow it carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HopperFlow {
    /// Its geometry.
    pub geometry: Hopper,
    /// theta_n, the half-angle of the channel the grains converge in above a flat base
    /// (degrees).
    pub channel_angle: f64,
    /// e, the exponent of the convergence factor on the flow rate.
    pub convergence_exponent: f64,
    /// phi_e, the effective angle of internal friction (degrees), when given.
    pub effective_friction_angle: Option<f64>,
    /// mu_h, the hopper walls' friction (the pressure law's `wall_friction`).
    pub wall_friction: f64,
}

impl HopperFlow {
    /// The flow through `geometry` for the table `spec` on walls of friction `wall_friction`
    /// (mu_w): the channel angle in (0, 90) degrees and the effective friction in
    /// [`EFFECTIVE_FRICTION_RANGE`], checked by field.
    pub fn new(
        geometry: Hopper,
        spec: &HopperSpec,
        wall_friction: f64,
    ) -> Result<Self, FieldError> {
        let channel_angle = match spec.channel_angle {
            None => DEFAULT_CHANNEL_ANGLE,
            Some(angle) => {
                if !(angle > 0.0 && angle < 90.0) {
                    return Err(FieldError::new(
                        "hopper.channel_angle",
                        angle,
                        "in (0, 90) (degrees from the vertical)",
                    ));
                }
                angle
            }
        };
        let (lo, hi) = EFFECTIVE_FRICTION_RANGE;
        let effective_friction_angle = spec
            .effective_friction_angle
            .map(|angle| {
                check::in_range("hopper.effective_friction_angle", angle, lo, hi, "degrees")
            })
            .transpose()?;
        let convergence_exponent = match spec.convergence_exponent {
            None => ROSE_TANAKA_EXPONENT,
            Some(e) => {
                if !(e > 0.0 && e <= 1.0) {
                    return Err(FieldError::new(
                        "hopper.convergence_exponent",
                        e,
                        "in (0, 1] (dimensionless)",
                    ));
                }
                e
            }
        };
        Ok(Self {
            geometry,
            channel_angle,
            convergence_exponent,
            effective_friction_angle,
            wall_friction,
        })
    }

    /// Jenike's mass-flow boundary for a cone (degrees from the vertical): the steepest
    /// half-angle at which the walls no longer slide; `None` for a wedge or without an effective
    /// friction.
    pub fn jenike_limit(&self) -> Option<f64> {
        match (self.effective_friction_angle, self.geometry.shape) {
            (Some(phi_e), HopperShape::Cone) => Some(conical_mass_flow_limit(
                phi_e,
                self.wall_friction.atan().to_degrees(),
            )),
            _ => None,
        }
    }

    /// theta_b, the mass-flow boundary (degrees from the vertical, §24): the channel's angle
    /// theta_n (walls shallower than the flat base's own channel hold a stagnant zone), lowered to
    /// Jenike's boundary where it is given and steeper.
    pub fn mass_flow_limit(&self) -> f64 {
        self.jenike_limit()
            .map_or(self.channel_angle, |jenike| jenike.min(self.channel_angle))
    }

    /// Whether the walls are shallower than the channel (theta > theta_n): a stagnant zone
    /// stands inside the hopper (§24).
    pub fn beyond_channel(&self) -> bool {
        self.geometry.half_angle > self.channel_angle
    }

    /// Mass flow for theta <= theta_b, funnel flow beyond (§24).
    pub fn regime(&self) -> Regime {
        if self.geometry.half_angle <= self.mass_flow_limit() {
            Regime::MassFlow
        } else {
            Regime::FunnelFlow
        }
    }

    /// theta_f = min(theta, theta_n), the half-angle the flow converges at (degrees, §24): the
    /// walls' where they are steeper than the channel, the channel's where they are shallower.
    pub fn convergence_angle(&self) -> f64 {
        self.geometry.half_angle.min(self.channel_angle)
    }

    /// F = tan(theta_n)/tan(theta_f) >= 1, the hopper's convergence factor (§24): the length of
    /// the converging region over the flat base's, by which the head the orifice feels grows;
    /// 1 at and beyond the channel's angle.
    pub fn convergence_factor(&self) -> f64 {
        self.channel_angle.to_radians().tan() / self.convergence_angle().to_radians().tan()
    }

    /// F^e, the factor the hopper's convergence puts on the flow rate (§24).
    pub fn flow_factor(&self) -> f64 {
        self.convergence_factor().powf(self.convergence_exponent)
    }
}

/// theta_c (degrees), the conical hopper's mass-flow boundary for an effective angle of internal
/// friction `phi_e` and a wall friction angle `phi_w` (degrees): the approximation of Jenike's
/// design chart in Leung et al., J. Pharm. Sci. 108 (2019) 464-475, Eqs. (5)-(6),
///
/// ```text
/// theta_c = 90 - (1/2) arccos((1 - sin phi_e)/(2 sin phi_e)) - beta,
/// beta = (1/2) (phi_w + arcsin(sin phi_w/sin phi_e)),
/// ```
///
/// and 0 where the wall is as rough as the material (phi_w >= phi_e: it shears within itself
/// before it slides), or where the formula leaves no positive angle.
pub fn conical_mass_flow_limit(phi_e: f64, phi_w: f64) -> f64 {
    let (sin_e, sin_w) = (phi_e.to_radians().sin(), phi_w.to_radians().sin());
    if sin_w >= sin_e {
        return 0.0;
    }
    let beta = 0.5 * (phi_w + (sin_w / sin_e).asin().to_degrees());
    let opening = ((1.0 - sin_e) / (2.0 * sin_e))
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees();
    (90.0 - 0.5 * opening - beta).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Leung et al.'s Eqs. (5)-(6) by hand at phi_e = 40, phi_w = 20 degrees: sin 20/sin 40 =
    /// 0.532089, arcsin = 32.14670, beta = 26.07335; (1 - sin 40)/(2 sin 40) = 0.277862,
    /// arccos = 73.86736; theta_c = 90 - 36.93368 - 26.07335 = 26.99297 degrees.
    #[test]
    fn the_mass_flow_limit_of_a_cone() {
        let limit = conical_mass_flow_limit(40.0, 20.0);
        assert!((limit - 26.99297).abs() < 1e-5, "{limit}");
        // Rougher walls need steeper cones (the chart's trend); a wall as rough as the material
        // never slides.
        assert!(conical_mass_flow_limit(40.0, 30.0) < limit);
        assert_eq!(conical_mass_flow_limit(30.0, 30.0), 0.0);
        assert_eq!(conical_mass_flow_limit(30.0, 35.0), 0.0);
    }
}
