//! A funnel flow's stagnant zone in a hopper (docs/model.md §24): the grains between the channel,
//! rising at cot(theta_n) from the orifice's edge, and the walls. Its mass, and its depth: the
//! largest distance of a point of it from the walls, which must exceed a grain layer for the zone
//! to stand.

use crate::heap::{self, HeapSplit};
use crate::hole::Outline;
use crate::hopper::Hopper;
use crate::hopper_flow::{HopperFlow, Regime};

/// The depth, in grain diameters, a zone must exceed to stand: a layer of grains on a wall has
/// its centres at d/2 and a second at about 1.3 d, so a thinner zone is a layer that slides with
/// the flow (the criterion tests/data/dem/hopper reads its runs by).
pub const STANDING_DEPTH: f64 = 1.5;

/// A hopper's stagnant zone when the orifice opens.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zone {
    /// Its volume (m^3).
    pub volume: f64,
    /// The largest distance of a point of it from the walls (m).
    pub depth: f64,
}

/// The zone of `flow` around a hole of outline `outline` below a fill `fill` (m); `None` where
/// the hole has no heap shape (§15: a square hole, a slot short of the plates).
pub fn zone(flow: &HopperFlow, outline: Outline, fill: f64) -> Option<Zone> {
    let slope = flow.channel_angle.to_radians().tan().recip();
    let HeapSplit { stagnant, .. } = heap::split_in_hopper(&flow.geometry, outline, slope, fill)?;
    let half_hole = heap::half_hole(&flow.geometry, outline)?;
    Some(Zone {
        volume: stagnant,
        depth: depth(&flow.geometry, half_hole, slope, fill),
    })
}

/// The regime of `flow` with its zone (§24): a funnel flow by the channel (walls shallower than
/// theta_n) whose zone is no deeper than [`STANDING_DEPTH`] grain diameters `grain` (m) is a
/// mass flow: its grains slide with the flow. Jenike's funnel flows and zones of no known shape
/// keep the boundary's regime.
pub fn regime(flow: &HopperFlow, zone: Option<Zone>, grain: f64) -> Regime {
    match (flow.regime(), zone) {
        (Regime::FunnelFlow, Some(zone))
            if flow.beyond_channel() && zone.depth <= STANDING_DEPTH * grain =>
        {
            Regime::MassFlow
        }
        (regime, _) => regime,
    }
}

/// The largest distance (m) from the walls of a point of the zone under the channel z = t (rho -
/// a) (`slope` t, `half_hole` a), in the section through the axis (a cone) or across W (a
/// wedge): the walls are the outlet's ring (z = 0 from a to r_o), the hopper's wall (from r_o at
/// cot(theta)) and the vertical wall at R above the transition. The farthest point lies on the
/// channel (the walls are on the zone's other sides), where the distance to the vertical wall
/// falls and the distance to the ring and the hopper's wall rises along it: a golden-section
/// search on their smaller, cut by the fill.
fn depth(hopper: &Hopper, half_hole: f64, slope: f64, fill: f64) -> f64 {
    let (a, r_o, r) = (half_hole, 0.5 * hopper.outlet, 0.5 * hopper.span);
    let c = hopper.tan_half_angle.recip();
    // The vertical wall runs from the transition up past anything the channel reaches.
    let transition = hopper.height();
    let above = transition + slope * (r - a) + fill;
    let walls = [
        ((a, 0.0), (r_o, 0.0)),
        ((r_o, 0.0), (r, transition)),
        ((r, transition), (r, above)),
    ];
    let reach = (r - a).min(if slope > 0.0 { fill / slope } else { 0.0 });
    if !(reach > 0.0) || slope <= c {
        return 0.0;
    }
    let clearance = |s: f64| {
        let point = (a + s, slope * s);
        walls
            .iter()
            .map(|&(p, q)| segment_distance(point, p, q))
            .fold(f64::INFINITY, f64::min)
    };
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0, reach);
    for _ in 0..200 {
        let (x1, x2) = (hi - golden * (hi - lo), lo + golden * (hi - lo));
        if clearance(x1) < clearance(x2) {
            lo = x1;
        } else {
            hi = x2;
        }
    }
    clearance(0.5 * (lo + hi)).max(0.0)
}

/// The distance from `point` to the segment from `p` to `q` in the plane.
fn segment_distance(point: (f64, f64), p: (f64, f64), q: (f64, f64)) -> f64 {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let length = dx.mul_add(dx, dy * dy);
    let along = if length > 0.0 {
        (((point.0 - p.0) * dx + (point.1 - p.1) * dy) / length).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (x, y) = (p.0 + along * dx - point.0, p.1 + along * dy - point.1);
    x.hypot(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hopper::HopperShape;

    fn cone(theta: f64, outlet: f64, span: f64) -> Hopper {
        Hopper {
            shape: HopperShape::Cone,
            half_angle: theta,
            tan_half_angle: theta.to_radians().tan(),
            outlet,
            span,
            depth: 0.0,
        }
    }

    /// A cone ending at the hole: the zone is the triangle between the wall and the channel
    /// from the hole's edge up to the vertical wall, L = R - a wide. Along the channel the
    /// distance to the wall is s k, k = (t - c)/sqrt(1 + c^2), and to the vertical wall L - s:
    /// equal at s = L/(1 + k), so the depth is L k/(1 + k).
    #[test]
    fn the_depth_of_a_cones_zone() {
        let t = 1.0 / 61.22f64.to_radians().tan();
        let c = 1.0 / 75f64.to_radians().tan();
        let k = (t - c) / c.mul_add(c, 1.0).sqrt();
        for (span, hole) in [(0.016, 0.006), (0.024, 0.006), (0.024, 0.008), (1.0, 0.1)] {
            let l = 0.5 * (span - hole);
            let found = depth(&cone(75.0, hole, span), 0.5 * hole, t, 10.0);
            let expected = l * k / (1.0 + k);
            assert!(
                (found / expected - 1.0).abs() < 1e-9,
                "{found} vs {expected}"
            );
        }
        // Walls steeper than the channel hold none; a fill below the corner cuts it.
        assert_eq!(depth(&cone(45.0, 0.006, 0.016), 0.003, t, 10.0), 0.0);
        let low = depth(&cone(75.0, 0.006, 0.024), 0.003, t, 0.001);
        assert!(low < depth(&cone(75.0, 0.006, 0.024), 0.003, t, 10.0));
        // A flat ring around the hole deepens it: the wall starts further out.
        let ring = depth(&cone(75.0, 0.010, 0.024), 0.003, t, 10.0);
        assert!(ring > depth(&cone(75.0, 0.006, 0.024), 0.003, t, 10.0));
    }

    /// A second method: the largest distance from the walls over a grid of the zone's points
    /// (above the ring and the hopper's wall, right of nothing, below the channel and the fill,
    /// left of the vertical wall), each distance the nearest of many points along the walls.
    /// Truncated cones put the deepest point below the transition's height, where the vertical
    /// wall is only its foot.
    #[test]
    fn the_depth_against_a_grid_of_the_zone() {
        let t = 1.0 / 61.22f64.to_radians().tan();
        for (hopper, hole) in [
            (cone(75.0, 0.006, 0.024), 0.006),
            (cone(75.0, 0.016, 0.024), 0.006),
            (cone(80.0, 0.020, 0.024), 0.004),
        ] {
            let (a, r_o, r) = (0.5 * hole, 0.5 * hopper.outlet, 0.5 * hopper.span);
            let c = hopper.tan_half_angle.recip();
            let h = hopper.height();
            let wall = |x: f64| if x < r_o { 0.0 } else { c * (x - r_o) };
            let n = 2000;
            let mut wall_points = Vec::new();
            for i in 0..=n {
                let x = a + (r - a) * f64::from(i) / f64::from(n);
                wall_points.push((x, wall(x)));
                wall_points.push((r, h + 0.02 * f64::from(i) / f64::from(n)));
            }
            let mut deepest = 0.0f64;
            let m = 200;
            for i in 0..=m {
                for j in 0..=m {
                    let x = a + (r - a) * f64::from(i) / f64::from(m);
                    let z = 0.02 * f64::from(j) / f64::from(m);
                    if z < wall(x) || z > t * (x - a) {
                        continue;
                    }
                    let near = wall_points
                        .iter()
                        .map(|&(px, pz)| (px - x).hypot(pz - z))
                        .fold(f64::INFINITY, f64::min);
                    deepest = deepest.max(near);
                }
            }
            let found = depth(&hopper, a, t, 10.0);
            // The grid's spacing: 1e-4 m across, 1e-4 m up.
            assert!((found - deepest).abs() < 2e-4, "{found} vs {deepest}");
        }
    }

    #[test]
    fn the_distance_to_a_segment() {
        assert!((segment_distance((0.0, 1.0), (-1.0, 0.0), (1.0, 0.0)) - 1.0).abs() < 1e-15);
        assert!(
            (segment_distance((2.0, 1.0), (-1.0, 0.0), (1.0, 0.0)) - 2f64.sqrt()).abs() < 1e-15
        );
        assert_eq!(segment_distance((3.0, 4.0), (0.0, 0.0), (0.0, 0.0)), 5.0);
    }
}
