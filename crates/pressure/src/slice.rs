//! The slice solution shared by every pressure law (docs/model.md §3).
//!
//! With a top surcharge `P_t`, `x' = 4 B z'/D_h` (D_h = 4 A_s/P, the hydraulic diameter: D_s for a
//! cylinder) and `sigma_rr = K_w sigma_zz`:
//! `sigma_zz(z') = rho_b g z' phi1(x') + P_t e^{-x'}`.

use crate::SliceCoefficients;

/// Number of terms kept in the series of [`phi2`] for `x < 1` (the next term is below 1e-21).
const PHI2_TERMS: usize = 20;

/// `1/(n+2)!` for `n = 0..PHI2_TERMS`, the coefficients of the series of [`phi2`].
const PHI2_SERIES: [f64; PHI2_TERMS] = {
    let mut coefficients = [0.0; PHI2_TERMS];
    let mut factorial = 2.0;
    let mut n = 0;
    while n < PHI2_TERMS {
        coefficients[n] = 1.0 / factorial;
        factorial *= (n + 3) as f64;
        n += 1;
    }
    coefficients
};

/// phi1(x) = (1 - e^{-x})/x = -expm1(-x)/x, with phi1(0) = 1 (docs/model.md §3).
pub fn phi1(x: f64) -> f64 {
    if x == 0.0 { 1.0 } else { -(-x).exp_m1() / x }
}

/// phi2(x) = (x - 1 + e^{-x})/x^2, with phi2(0) = 1/2 (docs/model.md §3).
///
/// For `|x| < 1` the series `sum_{n>=0} (-x)^n/(n+2)!`; above, `(1 + expm1(-x)/x)/x`, which
/// neither cancels nor overflows.
pub fn phi2(x: f64) -> f64 {
    if x.abs() < 1.0 {
        PHI2_SERIES
            .iter()
            .rev()
            .fold(0.0, |sum, &coefficient| coefficient - x * sum)
    } else {
        (1.0 + (-x).exp_m1() / x) / x
    }
}

/// Stresses in a column of bulk material in a vertical-walled silo (docs/model.md §3, Eqs. 10-15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliceSolution {
    /// The law's coefficients B, K_w and tan(phi); for walls of different friction, their
    /// means weighted by the walls' share of the perimeter (docs/model.md §3).
    pub coefficients: SliceCoefficients,
    /// D_h = 4 A_s/P, the hydraulic diameter of the cross-section (m): D_s for a cylinder.
    pub hydraulic_diameter: f64,
    /// rho_b g, the unit weight of the bulk material (N/m^3).
    pub unit_weight: f64,
    /// P_t, the surcharge on the free surface (Pa).
    pub top_pressure: f64,
}

impl SliceSolution {
    /// 4 B / D_h = B P/A_s (1/m): the rate at which the walls take up the weight, so that
    /// x = decay_rate z.
    pub fn decay_rate(&self) -> f64 {
        4.0 * self.coefficients.redirection_factor / self.hydraulic_diameter
    }

    /// sigma_zz at `depth` z' below the free surface (Pa): Eq. (10) with the surcharge.
    pub fn sigma_zz(&self, depth: f64) -> f64 {
        let x = self.decay_rate() * depth;
        self.unit_weight * depth * phi1(x) + self.top_pressure * (-x).exp()
    }

    /// sigma_rr = K_w sigma_zz at `depth` below the free surface (Pa): Eq. (11).
    pub fn sigma_rr(&self, depth: f64) -> f64 {
        self.coefficients.wall_stress_ratio * self.sigma_zz(depth)
    }

    /// sigma_zz on the base of a column of `height` z (Pa): Eq. (14).
    pub fn sigma_zz_bottom(&self, height: f64) -> f64 {
        self.sigma_zz(height)
    }

    /// <sigma_rr>, the wall normal stress averaged over a column of `height` z (Pa): Eq. (15),
    /// `K_w [rho_b g z phi2(x) + P_t phi1(x)]`.
    pub fn sigma_rr_mean(&self, height: f64) -> f64 {
        let x = self.decay_rate() * height;
        self.coefficients.wall_stress_ratio
            * (self.unit_weight * height * phi2(x) + self.top_pressure * phi1(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// phi1 and phi2 at points from 1e-300 to 1e6, against 40-digit mpmath values
    /// (`tools/reference/special_functions.py`).
    const PHI_REFERENCE: [(f64, f64, f64); 12] = [
        (1e-300, 1.0, 0.5),
        (1e-12, 0.9999999999995, 0.49999999999983333),
        (1e-8, 0.99999999500000002, 0.49999999833333334),
        (1e-3, 0.99950016662500833, 0.49983337499166806),
        (0.1, 0.95162581964040427, 0.48374180359595732),
        (0.5, 0.78693868057473315, 0.42612263885053369),
        (0.999, 0.63238488026660368, 0.36798310283623255),
        (1.0, 0.63212055882855768, 0.36787944117144232),
        (2.5, 0.36716600055044048, 0.25313359977982381),
        (30.0, 0.033333333333330214, 0.032222222222222326),
        (1e3, 1.0e-3, 9.99e-4),
        (1e6, 1.0e-6, 9.99999e-7),
    ];

    #[test]
    fn phi_functions_match_high_precision_values() {
        for (x, p1, p2) in PHI_REFERENCE {
            assert!((phi1(x) - p1).abs() <= 4.0 * f64::EPSILON * p1, "phi1({x})");
            assert!((phi2(x) - p2).abs() <= 4.0 * f64::EPSILON * p2, "phi2({x})");
        }
        assert_eq!(phi1(0.0), 1.0);
        assert_eq!(phi2(0.0), 0.5);
    }

    #[test]
    fn frictionless_wall_is_hydrostatic() {
        let solution = SliceSolution {
            coefficients: SliceCoefficients {
                redirection_factor: 0.0,
                wall_stress_ratio: 0.4,
                tan_phi: 0.0,
            },
            hydraulic_diameter: 0.03,
            unit_weight: 1000.0 * 9.81,
            top_pressure: 100.0,
        };
        let z = 2.0;
        assert_eq!(solution.sigma_zz_bottom(z), 9810.0 * z + 100.0);
        assert!((solution.sigma_rr_mean(z) - 0.4 * (9810.0 * z / 2.0 + 100.0)).abs() < 1e-9);
    }

    #[test]
    fn mean_wall_stress_is_the_depth_average() {
        // <sigma_rr> is the average of sigma_rr over the depth: check against a composite
        // Simpson rule on 2000 intervals.
        let solution = SliceSolution {
            coefficients: SliceCoefficients {
                redirection_factor: 0.25,
                wall_stress_ratio: 1.25,
                tan_phi: 0.2,
            },
            hydraulic_diameter: 0.03,
            unit_weight: 1475.0 * 9.81,
            top_pressure: 50.0,
        };
        let z = 0.2;
        let n = 2000;
        let h = z / n as f64;
        let simpson: f64 = (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * solution.sigma_rr(i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0;
        assert!((solution.sigma_rr_mean(z) / (simpson / z) - 1.0).abs() < 1e-12);
    }
}
