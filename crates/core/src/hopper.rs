//! A hopper below the vertical walls (`[hopper]`, docs/model.md §24): a cone below a cylinder, a
//! wedge converging across W below a box (plane flow), its walls at a half-angle theta from the
//! vertical, from the vertical section's span L down to its outlet. This module holds its
//! geometry only: the heights, spans and volumes of §24.

use serde::{Deserialize, Serialize};
use siloflow_check::{self as check, FieldError};

use crate::geometry::Section;
use crate::hole::{NominalHole, Outline};

/// The flat base's half-angle (degrees): a hopper of 90 degrees is no hopper.
pub const FLAT_BASE_ANGLE: f64 = 90.0;

/// The steepest hopper (degrees from the vertical): below, its height exceeds 57 spans.
pub const STEEPEST_ANGLE: f64 = 1.0;

/// `[hopper]` as written in a scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HopperSpec {
    /// theta, the hopper walls' half-angle from the vertical (degrees), in [1, 90]; 90 is the flat
    /// base.
    pub half_angle: f64,
    /// The span of the hopper's bottom (m): a cone's outlet diameter, a wedge's outlet width
    /// across W, where a flat ring (strips) around the orifice closes it (a truncated hopper);
    /// absent, the hopper ends at the orifice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outlet: Option<f64>,
    /// phi_e, the effective angle of internal friction (degrees, in [20, 70]): with the walls'
    /// friction it sets Jenike's mass-flow boundary for a cone, where it is steeper than the
    /// channel's (docs/model.md §24); absent, the channel's angle alone bounds mass flow.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effective_friction_angle: Option<f64>,
    /// theta_n, the half-angle of the channel the grains converge in above a flat base (degrees,
    /// in (0, 90)); default 45, the converging zone of docs/model.md §4.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel_angle: Option<f64>,
    /// e, the exponent of the convergence factor on the flow rate, Q ~ F^e (in (0, 1]); default
    /// 0.35, Rose & Tanaka's (docs/model.md §24).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub convergence_exponent: Option<f64>,
}

/// A cone or a wedge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HopperShape {
    /// A cone below a cylinder: circular sections of diameter s(z).
    Cone,
    /// A wedge below a box: sections s(z) wide across W, the box's depth D deep.
    Wedge {
        /// Whether the box is periodic across its depth (no plates).
        periodic: bool,
    },
}

/// A hopper, resolved against its silo and orifice (docs/model.md §24); heights z are above the
/// orifice's plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hopper {
    /// Cone or wedge.
    pub shape: HopperShape,
    /// theta (degrees).
    pub half_angle: f64,
    /// tan(theta).
    pub tan_half_angle: f64,
    /// l_o, the outlet's span (m).
    pub outlet: f64,
    /// L, the vertical section's span the walls reach (m): D_s, or W.
    pub span: f64,
    /// D, a wedge's depth (m); 0 for a cone.
    pub depth: f64,
}

impl HopperSpec {
    /// A flat base: 90 degrees, nothing else given.
    pub fn flat() -> Self {
        Self {
            half_angle: FLAT_BASE_ANGLE,
            outlet: None,
            effective_friction_angle: None,
            channel_angle: None,
            convergence_exponent: None,
        }
    }

    /// The hopper this table describes below `section` around the orifice `hole`, or `None` at
    /// 90 degrees (the flat base, nothing changes); refusals name the field and its range (its
    /// height is bounded by [`crate::Scene::hopper`]).
    pub fn resolve(
        &self,
        section: &Section,
        hole: &NominalHole,
    ) -> Result<Option<Hopper>, FieldError> {
        let theta = check::in_range(
            "hopper.half_angle",
            self.half_angle,
            STEEPEST_ANGLE,
            FLAT_BASE_ANGLE,
            "degrees from the vertical",
        )?;
        if theta == FLAT_BASE_ANGLE {
            return match self.outlet {
                Some(outlet) => Err(FieldError::not_allowed(
                    "hopper.outlet",
                    check::number(outlet),
                    "absent at hopper.half_angle = 90 (a flat base has no outlet but its orifice)",
                )),
                None => Ok(None),
            };
        }
        let (shape, span, depth) = match *section {
            Section::Circle { diameter } => (HopperShape::Cone, diameter, 0.0),
            Section::Rectangle {
                width,
                depth,
                periodic,
            } => (HopperShape::Wedge { periodic }, width, depth),
        };
        // The orifice's extent in the outlet's plane, across the converging direction.
        let extent = match (shape, hole.outline) {
            (HopperShape::Cone, Outline::Square { side }) => side * std::f64::consts::SQRT_2,
            (HopperShape::Cone, Outline::Circle { diameter }) => diameter,
            (HopperShape::Wedge { .. }, Outline::Square { side }) => side,
            (HopperShape::Wedge { .. }, Outline::Slot { width, .. }) => width,
            _ => {
                return Err(FieldError::not_allowed(
                    "orifice.type",
                    "this shape",
                    "\"circle\" or \"square\" below a cone, \"square\" or \"slot\" below a wedge",
                ));
            }
        };
        let outlet = match self.outlet {
            None => extent,
            Some(outlet) => {
                if !(outlet >= extent && outlet < span) {
                    return Err(FieldError::new(
                        "hopper.outlet",
                        outlet,
                        &format!(
                            "in [{}, {}) (m): at least the orifice's extent across it, less than \
                             the silo's span",
                            check::number(extent),
                            check::number(span)
                        ),
                    ));
                }
                outlet
            }
        };
        let hopper = Hopper {
            shape,
            half_angle: theta,
            tan_half_angle: theta.to_radians().tan(),
            outlet,
            span,
            depth,
        };
        Ok(Some(hopper))
    }
}

impl Hopper {
    /// H_h = (L - l_o)/(2 tan theta) (m), the transition's height above the outlet (§24).
    pub fn height(&self) -> f64 {
        (self.span - self.outlet) / (2.0 * self.tan_half_angle)
    }

    /// s(z) = l_o + 2 z tan(theta) (m), the span at height `z` (m) inside the hopper; L above it.
    pub fn span_at(&self, z: f64) -> f64 {
        if z >= self.height() {
            self.span
        } else {
            (2.0 * z).mul_add(self.tan_half_angle, self.outlet)
        }
    }

    /// The section's area at height `z` (m^2): pi s^2/4 in a cone, s D in a wedge.
    pub fn area_at(&self, z: f64) -> f64 {
        let s = self.span_at(z);
        match self.shape {
            HopperShape::Cone => crate::geometry::circle_area(s),
            HopperShape::Wedge { .. } => s * self.depth,
        }
    }

    /// V(z), the volume below height `z` (m^3) inside the hopper (z <= H_h): pi (s^3 - l_o^3)/(24
    /// tan theta) in a cone, D (s^2 - l_o^2)/(4 tan theta) in a wedge (§24).
    fn volume_inside(&self, z: f64) -> f64 {
        let (s, l) = (self.span_at(z), self.outlet);
        // (s^3 - l^3)/(24 t) = z (s^2 + s l + l^2)/12 and (s^2 - l^2)/(4 t) = z (s + l)/2, since
        // s - l = 2 z t: no cancellation as z -> 0.
        match self.shape {
            HopperShape::Cone => std::f64::consts::PI * z * s.mul_add(s + l, l * l) / 12.0,
            HopperShape::Wedge { .. } => self.depth * z * (s + l) / 2.0,
        }
    }

    /// V(z), the volume below height `z` >= 0 (m^3): the hopper's part, and above the
    /// transition the vertical section's A_s (z - H_h).
    pub fn volume_below(&self, z: f64) -> f64 {
        let h = self.height();
        if z <= h {
            self.volume_inside(z)
        } else {
            self.volume_inside(h) + self.area_at(h) * (z - h)
        }
    }

    /// The first moment of the volume below `z` >= 0 about the outlet's plane (m^4), int_0^z u
    /// A(u) du: pi (l^2 z^2/2 + (4/3) l t z^3 + t^2 z^4)/4 in a cone, D (l z^2/2 + (2/3) t z^3)
    /// in a wedge, and above the transition A_s (z^2 - H_h^2)/2 more.
    pub fn first_moment_below(&self, z: f64) -> f64 {
        let h = self.height();
        let inside = |z: f64| {
            let (l, t) = (self.outlet, self.tan_half_angle);
            match self.shape {
                HopperShape::Cone => {
                    std::f64::consts::PI / 4.0
                        * z
                        * z
                        * (l * l / 2.0 + z * (4.0 / 3.0 * l * t + t * t * z))
                }
                HopperShape::Wedge { .. } => self.depth * z * z * (l / 2.0 + 2.0 / 3.0 * t * z),
            }
        };
        if z <= h {
            inside(z)
        } else {
            inside(h) + self.area_at(h) * (z - h) * (z + h) / 2.0
        }
    }

    /// The fill height (m) of a settled fill whose centre of mass stands `centroid` (m) above
    /// the outlet's plane, as a DEM run's potential energy gives it (docs/model.md §13, §24):
    /// the root of int_0^H u A du = centroid V(H), by bisection (the centre of mass rises with
    /// the fill); 0 for a centroid at or below 0.
    pub fn fill_of_centroid(&self, centroid: f64) -> f64 {
        if !(centroid > 0.0) {
            return 0.0;
        }
        let above = |z: f64| self.first_moment_below(z) > centroid * self.volume_below(z);
        // The centre of mass lies below the fill's top, at least half of it above a cone.
        let (mut lo, mut hi) = (centroid, 2.0 * centroid + self.height());
        while !above(hi) && hi.is_finite() {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if above(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The height z (m) below which the hopper holds the volume `volume` (m^3): the inverse of
    /// [`Self::volume_below`].
    pub fn height_of_volume(&self, volume: f64) -> f64 {
        let h = self.height();
        let full = self.volume_inside(h);
        if volume >= full {
            return h + (volume - full) / self.area_at(h);
        }
        let (l, t) = (self.outlet, self.tan_half_angle);
        let s = match self.shape {
            HopperShape::Cone => (24.0 * t * volume / std::f64::consts::PI + l * l * l).cbrt(),
            HopperShape::Wedge { .. } => (4.0 * t * volume / self.depth + l * l).sqrt(),
        };
        ((s - l) / (2.0 * t)).clamp(0.0, h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orifice::{Circle, Orifice};

    fn cone(theta: f64, outlet: Option<f64>) -> Result<Option<Hopper>, FieldError> {
        let section = Section::Circle { diameter: 0.016 };
        HopperSpec {
            half_angle: theta,
            outlet,
            ..HopperSpec::flat()
        }
        .resolve(&section, &Circle::new(0.006).hole(&section))
    }

    /// A 30 degree cone from a 6 mm orifice to a 16 mm cylinder: H_h = 5 mm/tan 30 = 8.660 mm;
    /// its volume the frustum's pi H (R^2 + R r + r^2)/3 (a closed form of school geometry).
    #[test]
    fn a_cone_has_the_frustum_volume() {
        let hopper = cone(30.0, None).unwrap().unwrap();
        let h = 0.005 / (30f64.to_radians().tan());
        assert!((hopper.height() - h).abs() < 1e-17);
        let frustum =
            std::f64::consts::PI * h * (0.008f64.powi(2) + 0.008 * 0.003 + 0.003f64.powi(2)) / 3.0;
        assert!((hopper.volume_below(hopper.height()) - frustum).abs() < 1e-20);
        // Above the transition the cylinder adds pi R^2 per metre.
        let above = hopper.volume_below(h + 0.01) - frustum;
        assert!((above - std::f64::consts::PI * 0.008f64.powi(2) * 0.01).abs() < 1e-19);
        assert!((hopper.span_at(h / 2.0) - 0.011).abs() < 1e-17);
    }

    /// V(z) is the integral of the section's area (Simpson's rule, exact for the cone's cubic
    /// and the wedge's quadratic), and height_of_volume inverts it to rounding.
    #[test]
    fn the_volume_integrates_the_area_and_inverts() {
        let wedge = HopperSpec {
            half_angle: 20.0,
            outlet: Some(0.008),
            ..HopperSpec::flat()
        }
        .resolve(
            &Section::Rectangle {
                width: 0.04,
                depth: 0.005,
                periodic: false,
            },
            &crate::orifice::Slot::across(0.006).hole(&Section::Rectangle {
                width: 0.04,
                depth: 0.005,
                periodic: false,
            }),
        )
        .unwrap()
        .unwrap();
        assert_eq!(wedge.shape, HopperShape::Wedge { periodic: false });
        for hopper in [cone(12.5, Some(0.007)).unwrap().unwrap(), wedge] {
            for share in [1e-9, 0.1, 0.5, 0.99, 1.0] {
                let z = share * hopper.height();
                let simpson = z / 6.0
                    * (hopper.area_at(0.0) + 4.0 * hopper.area_at(z / 2.0) + hopper.area_at(z));
                let v = hopper.volume_below(z);
                assert!(
                    (v - simpson).abs() <= 1e-13 * simpson,
                    "{share}: {v} {simpson}"
                );
                let back = hopper.height_of_volume(v);
                assert!(
                    (back - z).abs() <= 1e-12 * hopper.height(),
                    "{share}: {back} {z}"
                );
            }
            let z = 1.7 * hopper.height();
            assert!((hopper.height_of_volume(hopper.volume_below(z)) - z).abs() < 1e-15);
        }
    }

    /// The first moment is the integral of u A(u) (Simpson's rule, exact for the cone's cubic
    /// u A(u) below the transition), and the fill of a centroid inverts it: a
    /// column of H above the outlet has its centre of mass at M_1(H)/V(H).
    #[test]
    fn the_centre_of_mass_gives_back_the_fill() {
        let hopper = cone(20.0, None).unwrap().unwrap();
        let h = hopper.height();
        for z in [0.3 * h, h] {
            let simpson =
                z / 6.0 * (4.0 * (z / 2.0) * hopper.area_at(z / 2.0) + z * hopper.area_at(z));
            let moment = hopper.first_moment_below(z);
            assert!(
                (moment - simpson).abs() <= 1e-13 * simpson,
                "{moment} {simpson}"
            );
        }
        let above = hopper.first_moment_below(h + 0.01) - hopper.first_moment_below(h);
        let cylinder = std::f64::consts::PI * 0.008f64.powi(2) * ((h + 0.01).powi(2) - h * h) / 2.0;
        assert!((above - cylinder).abs() < 1e-18);
        for fill in [0.2 * h, h, 3.0 * h, 0.05] {
            let centroid = hopper.first_moment_below(fill) / hopper.volume_below(fill);
            let back = hopper.fill_of_centroid(centroid);
            assert!((back - fill).abs() < 1e-14, "{fill}: {back}");
        }
    }

    #[test]
    fn ninety_degrees_is_the_flat_base_and_bad_hoppers_are_refused_by_field() {
        assert_eq!(cone(90.0, None).unwrap(), None);
        let refused = |theta: f64, outlet: Option<f64>| cone(theta, outlet).unwrap_err().field;
        assert_eq!(refused(90.0, Some(0.008)), "hopper.outlet");
        assert_eq!(refused(0.5, None), "hopper.half_angle");
        assert_eq!(refused(91.0, None), "hopper.half_angle");
        assert_eq!(refused(f64::NAN, None), "hopper.half_angle");
        // The outlet must hold the orifice and be narrower than the silo.
        assert_eq!(refused(30.0, Some(0.005)), "hopper.outlet");
        assert_eq!(refused(30.0, Some(0.016)), "hopper.outlet");
        assert_eq!(refused(30.0, Some(f64::INFINITY)), "hopper.outlet");
        assert!(cone(30.0, Some(0.006)).unwrap().is_some());
    }
}
