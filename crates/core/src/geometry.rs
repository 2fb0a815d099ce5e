//! The silo's geometry, one home for each formula: the cross-sections of docs/model.md §1, the
//! orifice areas of §2 and the converging zone of §4 (its areas enter through
//! [`crate::friction_head`]).

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

/// pi D^2/4 (m^2), the area of a circle of diameter `diameter` (m): a cylinder's cross-section
/// A_s (docs/model.md §1) and a circular orifice's effective area A_o (§2).
pub fn circle_area(diameter: f64) -> f64 {
    PI * diameter * diameter / 4.0
}

/// pi d^3 rho/6 (kg), the mass of a sphere of diameter `diameter` (m) and density `density`
/// (kg/m^3): a DEM grain's, from d and rho_p (docs/model.md §1, §14).
pub fn sphere_mass(diameter: f64, density: f64) -> f64 {
    PI * diameter * diameter * diameter / 6.0 * density
}

/// A silo's horizontal cross-section (docs/model.md §1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Section {
    /// A cylinder of inner diameter D_s (m).
    Circle {
        /// D_s (m).
        diameter: f64,
    },
    /// A rectangle of inner width W by depth D (m); the two walls of length W are the plates (the
    /// faces of a quasi-two-dimensional cell when D is small), or, periodic across its depth, a
    /// slab without plates whose only walls are the two of length D.
    Rectangle {
        /// W (m).
        width: f64,
        /// D (m).
        depth: f64,
        /// Periodic across the depth: no plates (docs/model.md §1).
        periodic: bool,
    },
}

impl Section {
    /// A_s (m^2): pi D_s^2/4 or W D.
    pub fn area(&self) -> f64 {
        match *self {
            Self::Circle { diameter } => circle_area(diameter),
            Self::Rectangle { width, depth, .. } => width * depth,
        }
    }

    /// P, the wetted perimeter (m): pi D_s, 2 (W + D), or 2 D for a slab periodic in depth.
    pub fn perimeter(&self) -> f64 {
        match *self {
            Self::Circle { diameter } => PI * diameter,
            Self::Rectangle {
                width,
                depth,
                periodic,
            } => 2.0 * if periodic { depth } else { width + depth },
        }
    }

    /// D_h = 4 A_s/P (m), which takes the place of D_s in the slice balance (§3): D_s itself for a
    /// cylinder (no rounding), 2 W D/(W + D) for a rectangle, 2 W for a periodic slab.
    pub fn hydraulic_diameter(&self) -> f64 {
        match *self {
            Self::Circle { diameter } => diameter,
            Self::Rectangle {
                width,
                periodic: true,
                ..
            } => 2.0 * width,
            Self::Rectangle { width, depth, .. } => 2.0 * width * depth / (width + depth),
        }
    }

    /// The plates' share of the perimeter, 2W/P = W/(W + D); 0 for a cylinder and a periodic
    /// slab (§3).
    pub fn plate_share(&self) -> f64 {
        match *self {
            Self::Circle { .. } | Self::Rectangle { periodic: true, .. } => 0.0,
            Self::Rectangle { width, depth, .. } => width / (width + depth),
        }
    }

    /// Whether this is a slab periodic across its depth (§1).
    pub fn is_periodic(&self) -> bool {
        matches!(self, Self::Rectangle { periodic: true, .. })
    }

    /// The narrowest horizontal span (m): D_s, or min(W, D). A grain must be smaller.
    pub fn narrowest_span(&self) -> f64 {
        match *self {
            Self::Circle { diameter } => diameter,
            Self::Rectangle { width, depth, .. } => width.min(depth),
        }
    }

    /// The narrowest span as its scene fields name it, for messages.
    pub fn narrowest_span_name(&self) -> &'static str {
        match *self {
            Self::Circle { .. } => "silo.diameter",
            Self::Rectangle { .. } => "min(silo.width, silo.depth)",
        }
    }

    /// The converging zone above an orifice of effective width `across` (along W, or its size in
    /// a cylinder) and effective length `along` (along D) (§4): the flow converges over the height
    /// H_c = (L - h)/2 from the span L of the section to the orifice's extent h in the direction
    /// where that height is the larger.
    pub fn converging_zone(&self, across: f64, along: f64) -> ConvergingZone {
        let (span, extent, wall_factor) = match *self {
            Self::Circle { diameter } => (diameter, across, 2.0),
            // A periodic slab converges across W only, from its two walls: c = 2 D W/(2 W D).
            Self::Rectangle {
                width,
                periodic: true,
                ..
            } => (width, across, 1.0),
            Self::Rectangle { width, depth, .. } => {
                if width - across >= depth - along {
                    (width, across, (width + depth) / depth)
                } else {
                    (depth, along, (width + depth) / width)
                }
            }
        };
        ConvergingZone {
            wall_factor,
            extent_ratio: extent / span,
        }
    }
}

/// Whose converging zone the dissipation charges (`[balance] converging_zone`, docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConvergingZoneKind {
    /// The silo's band of wall, H_c = (L - h)/2 tall: the paper's, A_2/A_s = c (1 - h/L).
    #[default]
    Silo,
    /// A funnel of the orifice's section, charged at its own speed: A_2/A_s = c_o.
    Orifice,
}

impl ConvergingZoneKind {
    /// Whether this is the paper's choice (left out of a written scene).
    pub fn is_silo(&self) -> bool {
        *self == Self::Silo
    }
}

/// The converging zone of docs/model.md §4 as the dissipation sees it, A_2/A_s = c (1 - h/L):
/// the silo's, a band of the walls of height H_c = (L - h)/2 above the base (A_2 = P H_c,
/// c = P L/(2 A_s), 2 for a cylinder: A_2 = 2 pi R_s (R_s - h/2)); or the orifice's, a funnel of
/// the orifice's section whose faces are charged at the funnel's speed (A_2/A_s = c_o, h/L = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvergingZone {
    /// c = P L/(2 A_s), or the orifice's funnel factor c_o.
    pub wall_factor: f64,
    /// h/L, the orifice's extent over the span the flow converges from; 0 for the orifice's zone.
    pub extent_ratio: f64,
}

impl ConvergingZone {
    /// This band on the walls' share `band_share` of the perimeter, each wall at its own shear
    /// (§4; 1, the band itself, when the walls are alike).
    pub fn on_walls(self, band_share: f64) -> Self {
        Self {
            wall_factor: self.wall_factor * band_share,
            ..self
        }
    }

    /// The orifice's converging zone, a funnel of factor c_o (§4): A_2/A_s = c_o whatever the
    /// silo's size.
    pub fn funnel(funnel_factor: f64) -> Self {
        Self {
            wall_factor: funnel_factor,
            extent_ratio: 0.0,
        }
    }

    /// 1 - h/L, the share of the span the converging band stands on.
    pub fn share(&self) -> f64 {
        1.0 - self.extent_ratio
    }

    /// A_2/A_s = c (1 - h/L).
    pub fn area_ratio(&self) -> f64 {
        self.wall_factor * self.share()
    }

    /// 1 - q with q = mu alpha A_2/A_s for the product `mu_alpha` = mu alpha, written
    /// (1 - mu alpha c) + mu alpha c h/L: one rounding when q is close to 1 (docs/model.md §6).
    pub fn one_minus_q(&self, mu_alpha: f64) -> f64 {
        let weight = self.wall_factor * mu_alpha;
        weight.mul_add(self.extent_ratio, 1.0 - weight)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn areas_of_the_paper_silo() {
        // D_s = 30 mm: A_s = 7.0685834705770345e-4 m^2 (pi 0.03^2/4); h = 4.28 mm.
        assert!((circle_area(0.03) - 7.068_583_470_577_034_5e-4).abs() < 1e-19);
        let zone = Section::Circle { diameter: 0.03 }.converging_zone(0.00428, 0.00428);
        assert!((zone.share() - (1.0 - 0.00428 / 0.03)).abs() < 1e-16);
        // A_2 = 2 pi R_s (R_s - h/2) over A_s, written out.
        let a2 = 2.0 * PI * 0.015 * (0.015 - 0.00214);
        assert!((zone.area_ratio() - a2 / circle_area(0.03)).abs() < 1e-15);
    }

    /// A 40 x 10 mm box: A_s = 4e-4 m^2, P = 0.1 m, D_h = 4 A_s/P = 16 mm, plates 80 % of P; a
    /// 6 mm slot across the full depth converges along the width, H_c = 17 mm, A_2 = P H_c.
    #[test]
    fn a_rectangle_and_its_converging_zone() {
        let section = Section::Rectangle {
            width: 0.04,
            depth: 0.01,
            periodic: false,
        };
        assert!((section.area() - 4e-4).abs() < 1e-19);
        assert!((section.perimeter() - 0.1).abs() < 1e-16);
        assert!((section.hydraulic_diameter() - 0.016).abs() < 1e-17);
        assert!((section.plate_share() - 0.8).abs() < 2.3e-16);
        assert_eq!(section.narrowest_span(), 0.01);
        let zone = section.converging_zone(0.006, 0.01);
        assert!((zone.extent_ratio - 0.15).abs() < 1e-16);
        assert!((zone.area_ratio() - 0.1 * 0.017 / 4e-4).abs() < 1e-14);
        // A 2 mm by 2 mm hole in a 10 x 40 mm box converges along the 40 mm side.
        let turned = Section::Rectangle {
            width: 0.01,
            depth: 0.04,
            periodic: false,
        };
        let zone = turned.converging_zone(0.002, 0.002);
        assert!((zone.extent_ratio - 0.05).abs() < 1e-17);
        assert!((zone.area_ratio() - 0.1 * 0.019 / 4e-4).abs() < 1e-14);
        // 1 - q against q computed plainly.
        let q = 0.5 * zone.area_ratio();
        assert!((zone.one_minus_q(0.5) - (1.0 - q)).abs() < 1e-15);
    }

    /// A square of side D has the hydraulic diameter of the cylinder of diameter D.
    #[test]
    fn a_square_section_has_the_hydraulic_diameter_of_its_side() {
        let square = Section::Rectangle {
            width: 0.03,
            depth: 0.03,
            periodic: false,
        };
        assert!((square.hydraulic_diameter() - 0.03).abs() < 1e-17);
        let zone = square.converging_zone(0.004, 0.004);
        let cylinder = Section::Circle { diameter: 0.03 }.converging_zone(0.004, 0.004);
        assert!((zone.area_ratio() - cylinder.area_ratio()).abs() < 1e-15);
    }
}
