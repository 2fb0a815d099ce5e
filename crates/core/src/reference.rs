//! Reference flow rates to compare Eq. (8) with (docs/model.md §8 and Eq. 17).

use std::f64::consts::SQRT_2;

use crate::Model;

/// Beverloo's rule, Eq. (1), in its one spelling (docs/model.md §8): Q = C rho_b sqrt(g) h^{3/2} l
/// (kg/s) for prefactor `prefactor` C, bulk density (kg/m^3), gravity (m/s^2), effective size h
/// and effective length l (m): h^{5/2} where l = h, the two-dimensional rule for a slot; 0 when
/// the boundary layer closes the orifice.
pub fn beverloo_rule(prefactor: f64, bulk_density: f64, gravity: f64, h: f64, l: f64) -> f64 {
    if h > 0.0 && l > 0.0 {
        prefactor * bulk_density * gravity.sqrt() * h.powf(1.5) * l
    } else {
        0.0
    }
}

impl Model {
    /// C of Beverloo's rule as the theory sets it (docs/model.md §8): sqrt(2) r A_o/h^2, i.e.
    /// sqrt(2) r pi/4 (= pi sqrt(2)/8 for r = 0.5) for a circle and sqrt(2) r for a square.
    pub fn beverloo_prefactor(&self) -> f64 {
        if self.orifice.is_blocked() {
            0.0
        } else {
            SQRT_2 * self.orifice.density_ratio * self.orifice.area_factor()
        }
    }

    /// Beverloo's rule, Eq. (1), with the theory's C (kg/s), 0 when blocked.
    pub fn beverloo_flow_rate(&self) -> f64 {
        beverloo_rule(
            self.beverloo_prefactor(),
            self.bulk_density,
            self.gravity,
            self.orifice.effective_size,
            self.orifice.effective_length,
        )
    }

    /// Hagen's rate: Q = rho_o A_o sqrt(g h) (kg/s), docs/model.md §8; 0 when blocked.
    pub fn hagen_flow_rate(&self) -> f64 {
        let h = self.orifice.effective_size.max(0.0);
        self.orifice.density_ratio
            * self.bulk_density
            * self.orifice.area
            * (self.gravity * h).sqrt()
    }

    /// The inviscid rate at column height `height`, Eq. (9): Q = rho_o A_o sqrt(2 g z) (kg/s).
    pub fn inviscid_flow_rate(&self, height: f64) -> f64 {
        self.orifice.density_ratio
            * self.bulk_density
            * self.orifice.area
            * (2.0 * self.gravity * height).sqrt()
    }

    /// The tall-column limit of Eq. (8) at height `height`, Eq. (17) (kg/s):
    /// beta -> (1 - mu K_w/B) z + (mu K_w/B - q)/b + p (1 - mu K_w/B) (docs/model.md §6); under a
    /// reach the head stops at z_r, so the limit is Q(z_r) at any height (§16), without the load
    /// the plug screens off (§20).
    /// `None` without a reach for a frictionless wall (B = 0), where the stresses never saturate,
    /// and where B is so small that the limit overflows.
    pub fn tall_column_flow_rate(&self, height: f64) -> Option<f64> {
        let balance = &self.balance;
        if self.reach_height.is_finite() {
            // A load through the reach is screened off in a tall column (§20).
            let load_head = if self.reach_load.is_some() {
                0.0
            } else {
                balance.load_head
            };
            let head = balance.head_under(self.reach_height, load_head);
            return Some(balance.flow_rate_at(self.reach_height, head));
        }
        let b = balance.decay_rate;
        if b <= 0.0 {
            return None;
        }
        let slope = balance.tall_column_slope;
        // mu K_w/B - q = kappa/b = (1 - q) - s.
        let excess = balance.one_minus_q - slope;
        let head = slope.mul_add(height, excess / b) + balance.load_head * slope;
        // A nearly frictionless wall (B -> 0) puts the limit beyond floating point: none.
        head.is_finite().then(|| balance.flow_rate_for_head(head))
    }

    /// d beta/dz in a tall column (dimensionless): s = 1 - mu K_d/B of Eq. (17) (docs/model.md §6;
    /// K_d = K_w on alike walls, §4),
    /// 0 under a reach, whose head stops growing above z_r (§16). A tall column's flow rate
    /// grows with the fill when this is positive, falls when it is negative. On a frictionless
    /// wall (B = 0) without a reach beta = (1 - q) z - kappa z^2/2: the slope 1 - q when kappa = 0,
    /// else `None` (it falls without bound).
    pub fn tall_column_head_slope(&self) -> Option<f64> {
        let balance = &self.balance;
        if self.reach_height.is_finite() {
            Some(0.0)
        } else if balance.decay_rate > 0.0 {
            Some(balance.tall_column_slope)
        } else {
            (balance.kappa == 0.0).then_some(balance.one_minus_q)
        }
    }
}
