//! The stagnant heap a flat base keeps around its orifice (docs/model.md §15): the grains below
//! a surface that rises at the angle of repose from the orifice's edge never flow. The flowing
//! column stands on a false floor of the heap's volume.

use std::f64::consts::PI;

use crate::geometry::Section;
use crate::hole::Outline;
use crate::hopper::{Hopper, HopperShape};

/// The fill of a flat base split at the heap's surface (m^3): the stagnant volume under it and
/// the flowing volume above it, each written without a difference of the two.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeapSplit {
    /// V_h, the grains at rest for good (m^3).
    pub stagnant: f64,
    /// A_s z0 - V_h, the grains that leave (m^3).
    pub flowing: f64,
}

/// The fill `fill` (m) of `section` around a hole of outline `outline` split under a heap of slope `slope` =
/// tan(theta_r) (§15); `None` where the pair of shapes has no closed form here (a square hole,
/// a circle in a box, a slot short of the plates).
pub fn split(section: &Section, outline: Outline, slope: f64, fill: f64) -> Option<HeapSplit> {
    match (*section, outline) {
        (Section::Circle { diameter }, Outline::Circle { diameter: hole }) => {
            Some(round(0.5 * diameter, 0.5 * hole, slope, fill))
        }
        (
            Section::Rectangle { width, depth, .. },
            Outline::Slot {
                width: slot,
                spans_depth: true,
                ..
            },
        ) => Some(slab(width, depth, slot, slope, fill)),
        _ => None,
    }
}

/// A circle of radius `a` in a cylinder of radius `r` (§15): the heap's surface t (rho - a) meets
/// the wall at t L, L = R - a; below the fill, V_h = pi t L^2 (2R + a)/3 and
/// V_f = pi a^2 z0 + pi (z0 - t L)(R^2 - a^2) + pi t L^2 (R + 2a)/3; cut by the fill at
/// l = z0/t < L, V_h = pi t l^2 (2 r_c + a)/3 + pi z0 (R^2 - r_c^2), V_f = pi a^2 z0 + pi t l^2 (a + l/3).
fn round(r: f64, a: f64, t: f64, z0: f64) -> HeapSplit {
    let foot = r - a;
    if t * foot <= z0 {
        HeapSplit {
            stagnant: PI * t * foot * foot * (2.0 * r + a) / 3.0,
            flowing: PI
                * (a * a * z0
                    + (z0 - t * foot) * foot * (r + a)
                    + t * foot * foot * (r + 2.0 * a) / 3.0),
        }
    } else {
        let l = z0 / t;
        let reach = a + l;
        HeapSplit {
            stagnant: PI * (t * l * l * (2.0 * reach + a) / 3.0 + z0 * (r - reach) * (r + reach)),
            flowing: PI * (a * a * z0 + t * l * l * (a + l / 3.0)),
        }
    }
}

/// A slot of width w across the depth D of a box of width W (§15): two wedges of foot
/// L = (W - w)/2; below the fill V_h = D t L^2 and V_f = D [w z0 + 2 (z0 - t L) L + t L^2]; cut by
/// the fill at l = z0/t < L, V_h = 2 D z0 (L - l/2) and V_f = D z0 (w + l).
fn slab(width: f64, depth: f64, slot: f64, t: f64, z0: f64) -> HeapSplit {
    let foot = 0.5 * (width - slot);
    if t * foot <= z0 {
        HeapSplit {
            stagnant: depth * t * foot * foot,
            flowing: depth * (slot * z0 + 2.0 * (z0 - t * foot) * foot + t * foot * foot),
        }
    } else {
        let l = z0 / t;
        HeapSplit {
            stagnant: 2.0 * depth * z0 * (foot - 0.5 * l),
            flowing: depth * z0 * (slot + l),
        }
    }
}

/// The fill `fill` (m) of `hopper` around a hole of outline `outline` split under a surface of
/// slope `slope` rising from the hole's edge (docs/model.md §15, §24): the heap a hopper keeps
/// where its walls are shallower than the slope, or a funnel flow's stagnant zone outside its
/// channel. `None` where the pair of shapes has no heap here (a square hole, a slot short of the
/// plates).
pub fn split_in_hopper(
    hopper: &Hopper,
    outline: Outline,
    slope: f64,
    fill: f64,
) -> Option<HeapSplit> {
    let half_hole = half_hole(hopper, outline)?;
    let weight = |rho: f64| match hopper.shape {
        HopperShape::Cone => 2.0 * PI * rho,
        HopperShape::Wedge { .. } => 2.0 * hopper.depth,
    };
    Some(HopperProfile::new(hopper, half_hole, slope, fill).split(weight))
}

/// The hole's half-extent across the hopper's converging direction (m): a circle's radius in a
/// cone, half a slot's width across a box's depth in a wedge; `None` for other pairs (§15).
pub fn half_hole(hopper: &Hopper, outline: Outline) -> Option<f64> {
    match (hopper.shape, outline) {
        (HopperShape::Cone, Outline::Circle { diameter }) => Some(0.5 * diameter),
        (
            HopperShape::Wedge { .. },
            Outline::Slot {
                width,
                spans_depth: true,
                ..
            },
        ) => Some(0.5 * width),
        _ => None,
    }
}

/// The heights over the base of a hopper that bound its heap (§24), as functions of the distance
/// rho from the axis (a cone) or the mid-plane (a wedge): the wall w(rho) = cot(theta) (rho -
/// r_o)_+, the heap's surface h(rho) = t (rho - a)_+ and the fill z0, out to the vertical walls R.
struct HopperProfile {
    /// a, the hole's half-extent (m).
    half_hole: f64,
    /// r_o, the outlet's half-span (m).
    half_outlet: f64,
    /// R, the vertical section's half-span (m).
    half_span: f64,
    /// cot(theta), the wall's rise per unit run.
    wall_slope: f64,
    /// t, the heap's.
    slope: f64,
    /// z0 (m).
    fill: f64,
}

impl HopperProfile {
    fn new(hopper: &Hopper, half_hole: f64, slope: f64, fill: f64) -> Self {
        Self {
            half_hole,
            half_outlet: 0.5 * hopper.outlet,
            half_span: 0.5 * hopper.span,
            wall_slope: hopper.tan_half_angle.recip(),
            slope,
            fill,
        }
    }

    fn wall(&self, rho: f64) -> f64 {
        self.wall_slope * (rho - self.half_outlet).max(0.0)
    }

    fn surface(&self, rho: f64) -> f64 {
        self.slope * (rho - self.half_hole).max(0.0)
    }

    /// V_h = int g [min(h, z0) - w]_+ and V_f = int g [z0 - max(w, h)]_+ over rho in [0, R], g
    /// the section's weight (2 pi rho, or 2 D). Between the points where one of w, h, z0 changes
    /// form or two of them cross, each integrand is a straight line times g, a quadratic at most,
    /// so two-point Gauss-Legendre on each piece is exact; each volume is summed directly, with
    /// no difference of the two.
    fn split(&self, weight: impl Fn(f64) -> f64) -> HeapSplit {
        let (a, r_o, r) = (self.half_hole, self.half_outlet, self.half_span);
        let (t, c, z0) = (self.slope, self.wall_slope, self.fill);
        let mut points = vec![0.0, a, r_o, r, r_o + z0 / c];
        if t > 0.0 {
            points.push(a + z0 / t);
        }
        if t != c {
            points.push(t.mul_add(a, -c * r_o) / (t - c));
        }
        points.retain(|p| p.is_finite() && (0.0..=r).contains(p));
        points.sort_by(f64::total_cmp);
        let stagnant = |rho: f64| (self.surface(rho).min(z0) - self.wall(rho)).max(0.0);
        let flowing = |rho: f64| (z0 - self.wall(rho).max(self.surface(rho))).max(0.0);
        let node = 0.5 / 3f64.sqrt();
        let (mut v_h, mut v_f) = (0.0, 0.0);
        for piece in points.windows(2) {
            let (mid, length) = (0.5 * (piece[0] + piece[1]), piece[1] - piece[0]);
            for rho in [mid - node * length, mid + node * length] {
                let g = 0.5 * length * weight(rho);
                v_h += g * stagnant(rho);
                v_f += g * flowing(rho);
            }
        }
        HeapSplit {
            stagnant: v_h,
            flowing: v_f,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The volume under min(z0, t dist) by a midpoint sum over the base (a second method).
    fn by_sum(section: &Section, opening: Outline, t: f64, z0: f64) -> f64 {
        let n = 4000;
        match (*section, opening) {
            (Section::Circle { diameter }, Outline::Circle { diameter: hole }) => {
                let (r, a) = (0.5 * diameter, 0.5 * hole);
                let dr = (r - a) / f64::from(n);
                (0..n)
                    .map(|i| {
                        let rho = a + (f64::from(i) + 0.5) * dr;
                        2.0 * PI * rho * dr * z0.min(t * (rho - a))
                    })
                    .sum()
            }
            (Section::Rectangle { width, depth, .. }, Outline::Slot { width: w, .. }) => {
                let du = 0.5 * (width - w) / f64::from(n);
                2.0 * depth
                    * (0..n)
                        .map(|i| du * z0.min(t * (f64::from(i) + 0.5) * du))
                        .sum::<f64>()
            }
            _ => unreachable!(),
        }
    }

    /// The DEM runs' 16 mm cylinder and the quasi-2D run's 30 x 4 mm box.
    const CYLINDER: Section = Section::Circle { diameter: 0.016 };
    const BOX: Section = Section::Rectangle {
        width: 0.03,
        depth: 0.004,
        periodic: false,
    };

    #[test]
    fn the_heap_under_a_cone_and_under_a_wedge() {
        let (cylinder, box_) = (CYLINDER, BOX);
        let hole = Outline::Circle { diameter: 0.006 };
        let slot = Outline::Slot {
            width: 0.006,
            length: 0.004,
            spans_depth: true,
        };
        // The formula for a full heap: 2 pi t [R^3/3 - a R^2/2 + a^3/6].
        let (r, a, t) = (0.008f64, 0.003f64, 0.5f64);
        let full = 2.0 * PI * t * (r.powi(3) / 3.0 - a * r * r / 2.0 + a.powi(3) / 6.0);
        let heap = split(&cylinder, hole, t, 0.05).unwrap();
        assert!((heap.stagnant / full - 1.0).abs() < 1e-14);
        for (section, opening) in [(cylinder, hole), (box_, slot)] {
            // Full heaps and heaps cut by a low fill (t L = 2.5 mm and 6 mm against z0 = 1 mm).
            for (t, z0) in [(0.5, 0.05), (0.5, 0.001), (1e-3, 1e-6), (3.0, 0.01)] {
                let s = split(&section, opening, t, z0).unwrap();
                let sum = by_sum(&section, opening, t, z0);
                assert!((s.stagnant / sum - 1.0).abs() < 1e-6, "{s:?} vs {sum}");
                let whole = section.area() * z0;
                assert!(
                    (s.stagnant + s.flowing - whole).abs() < 1e-14 * whole,
                    "{s:?}"
                );
            }
            // No slope, no heap: exactly nothing stagnant, exactly the fill flowing.
            let s = split(&section, opening, 0.0, 0.02).unwrap();
            assert_eq!(s.stagnant, 0.0);
            assert!((s.flowing / (section.area() * 0.02) - 1.0).abs() < 4.0 * f64::EPSILON);
        }
        // The wedge by hand: D t L^2 with L = 12 mm.
        let s = split(&box_, slot, 0.5, 0.05).unwrap();
        assert!((s.stagnant - 0.004 * 0.5 * 0.012 * 0.012).abs() < 1e-20);
    }

    /// A cone of `theta` degrees from the 16 mm cylinder down to `outlet` (m).
    fn cone(theta: f64, outlet: f64) -> Hopper {
        Hopper {
            shape: HopperShape::Cone,
            half_angle: theta,
            tan_half_angle: theta.to_radians().tan(),
            outlet,
            span: 0.016,
            depth: 0.0,
        }
    }

    /// The 30 x 4 mm box's wedge of `theta` degrees down to `outlet` (m).
    fn wedge(theta: f64, outlet: f64) -> Hopper {
        Hopper {
            shape: HopperShape::Wedge { periodic: false },
            span: 0.03,
            depth: 0.004,
            ..cone(theta, outlet)
        }
    }

    const HOLE: Outline = Outline::Circle { diameter: 0.006 };
    const SLOT: Outline = Outline::Slot {
        width: 0.006,
        length: 0.004,
        spans_depth: true,
    };

    #[test]
    fn a_hopper_of_ninety_degrees_keeps_the_flat_bases_heap() {
        // cot(90 degrees) = 0 exactly with an infinite tangent: the walls lie on the base.
        let flat = |h: Hopper| Hopper {
            tan_half_angle: f64::INFINITY,
            ..h
        };
        for (t, z0) in [(0.5, 0.05), (0.5, 0.001), (3.0, 0.01), (1e-3, 1e-6)] {
            for (hopper, section, outline) in [
                (flat(cone(90.0, 0.006)), CYLINDER, HOLE),
                (flat(wedge(90.0, 0.006)), BOX, SLOT),
            ] {
                let by_pieces = split_in_hopper(&hopper, outline, t, z0).unwrap();
                let closed = split(&section, outline, t, z0).unwrap();
                assert!((by_pieces.stagnant / closed.stagnant - 1.0).abs() < 1e-13);
                assert!((by_pieces.flowing / closed.flowing - 1.0).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn the_heap_in_a_hopper() {
        // A cone ending at the hole: between the heap t (rho - a) and the wall c (rho - a) lies
        // the flat base's heap of slope t - c, pi (t - c) L^2 (2R + a)/3 below the fill.
        let (r, a, t) = (0.008f64, 0.003f64, 0.6f64);
        let hopper = cone(75.0, 0.006);
        let c = 1.0 / 75f64.to_radians().tan();
        let expected = PI * (t - c) * (r - a).powi(2) * (2.0 * r + a) / 3.0;
        let heap = split_in_hopper(&hopper, HOLE, t, 0.05).unwrap();
        assert!((heap.stagnant / expected - 1.0).abs() < 1e-13, "{heap:?}");
        // Walls steeper than the slope keep nothing.
        assert_eq!(
            split_in_hopper(&cone(45.0, 0.006), HOLE, 0.6, 0.05)
                .unwrap()
                .stagnant,
            0.0
        );
        // Truncated hoppers (a ring around the hole), fills above and within the hopper: the
        // heap against a midpoint sum of the same heights, the two volumes against V(z0).
        for (hopper, outline) in [
            (cone(75.0, 0.01), HOLE),
            (cone(60.0, 0.006), HOLE),
            (wedge(70.0, 0.012), SLOT),
            (wedge(30.0, 0.006), SLOT),
        ] {
            for (t, z0) in [(0.6, 0.05), (0.6, 0.0008), (2.0, 0.004), (0.1, 0.02)] {
                let s = split_in_hopper(&hopper, outline, t, z0).unwrap();
                let whole = hopper.volume_below(z0);
                assert!(
                    (s.stagnant + s.flowing - whole).abs() < 1e-13 * whole,
                    "{s:?}"
                );
                let profile = HopperProfile::new(&hopper, 0.003, t, z0);
                let n = 20_000;
                let step = 0.5 * hopper.span / f64::from(n);
                let sum: f64 = (0..n)
                    .map(|i| {
                        let rho = (f64::from(i) + 0.5) * step;
                        let g = match hopper.shape {
                            HopperShape::Cone => 2.0 * PI * rho,
                            HopperShape::Wedge { .. } => 2.0 * hopper.depth,
                        };
                        let height = profile.surface(rho).min(z0) - profile.wall(rho);
                        g * step * height.max(0.0)
                    })
                    .sum();
                assert!((s.stagnant - sum).abs() <= 1e-6 * whole, "{s:?} vs {sum}");
            }
        }
        assert!(
            split_in_hopper(
                &cone(60.0, 0.008),
                Outline::Square { side: 0.004 },
                0.5,
                0.05
            )
            .is_none()
        );
    }

    #[test]
    fn shapes_without_a_closed_form_are_none() {
        assert!(split(&CYLINDER, Outline::Square { side: 0.004 }, 0.5, 0.05).is_none());
        let short = Outline::Slot {
            width: 0.006,
            length: 0.003,
            spans_depth: false,
        };
        assert!(split(&BOX, short, 0.5, 0.05).is_none());
        let hole = Outline::Circle { diameter: 0.002 };
        assert!(split(&BOX, hole, 0.5, 0.05).is_none());
        assert!(split(&CYLINDER, Outline::Other, 0.5, 0.05).is_none());
    }
}
