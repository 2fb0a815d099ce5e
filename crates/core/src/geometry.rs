//! The silo's geometry, one home for each formula: the areas of docs/model.md §1 and §2, and the
//! converging zone's share of the base (§4; its areas enter through [`crate::friction_head`]).

use std::f64::consts::PI;

/// pi D^2/4 (m^2), the area of a circle of diameter `diameter` (m): the silo's cross-section A_s
/// (docs/model.md §1) and a circular orifice's effective area A_o (§2).
pub fn circle_area(diameter: f64) -> f64 {
    PI * diameter * diameter / 4.0
}

/// 1 - h/D_s, the share of the base the converging zone's cone stands on, for an effective
/// orifice size `effective_size` h (m) in a silo of diameter `silo_diameter` D_s (m): it scales
/// the converging-zone area A_2 and the converging-friction number q = 2 mu alpha (1 - h/D_s)
/// (docs/model.md §4).
pub fn converging_share(effective_size: f64, silo_diameter: f64) -> f64 {
    1.0 - effective_size / silo_diameter
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn areas_of_the_paper_silo() {
        // D_s = 30 mm: A_s = 7.0685834705770345e-4 m^2 (pi 0.03^2/4); h = 4.28 mm.
        assert!((circle_area(0.03) - 7.068_583_470_577_034_5e-4).abs() < 1e-19);
        assert!((converging_share(0.00428, 0.03) - (1.0 - 0.00428 / 0.03)).abs() < 1e-16);
    }
}
