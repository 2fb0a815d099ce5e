//! The stagnant heap a flat base keeps around its orifice (docs/model.md §15): the grains below
//! a surface that rises at the angle of repose from the orifice's edge never flow. The flowing
//! column stands on a false floor of the heap's volume.

use std::f64::consts::PI;

use crate::geometry::Section;
use crate::hole::Outline;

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
