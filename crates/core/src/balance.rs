//! The quasi-static energy balance: the driving head beta(z) and the flow rate Q (docs/model.md §6).
//!
//! Eq. (8), generalised by docs/model.md §6, is `Q = sqrt(2) rho_o A_o sqrt(g beta)` with
//! `beta = z + P_t/(rho_b g) - F_d/(g rho_b A_s)`. With the slice stresses of §3 and a constant
//! mu_eff, and writing `x = b z`, `b = 4B/D_h`, `q = mu alpha A_2/A_s`,
//! `kappa = (4/D_h)(mu K_w - q B)` and `p = P_t/(rho_b g)` (in a cylinder D_h = D_s and
//! `q = 2 mu alpha (1 - h/D_s)`), it takes the form
//!
//! ```text
//! beta(z) = (1 - q) z - kappa z^2 phi2(x) + p [(1 - q) - kappa z phi1(x)]
//! ```
//!
//! which needs no division by B (B = 0 is the frictionless wall) and whose second derivative
//! `beta'' = kappa e^{-x} (p b - 1)` is a pure exponential, so that exactly
//! `beta(z0 + w) = beta(z0) + beta'(z0) w + beta''(z0) w^2 phi2(b w)` ([`Balance::expand`]).
//!
//! Deep in a tall column (x > 1) the two terms of that form cancel down to the slope of Eq. (17),
//! so there the same function is evaluated as
//! `beta = s z + (kappa/b^2)(1 - e^{-x}) + p [s + (kappa/b) e^{-x}]` with the tall-column slope
//! `s = 1 - mu K_w/B = (B - mu K_w)/B` (Eq. 17) computed once from nearly equal terms.

use siloflow_dissipation::Friction;
use siloflow_pressure::{SliceSolution, phi1, phi2};

use crate::geometry::ConvergingZone;
use crate::orifice::EffectiveOrifice;
use crate::rheology::RateDependence;
use crate::walls::WallShares;

/// The energy balance of one scene, reduced to plain numbers once.
#[derive(Debug, Clone)]
pub struct Balance {
    /// 1 - q, with q = mu alpha A_2/A_s (= 2 mu alpha (1 - h/D_s) in a cylinder, docs/model.md §6).
    pub one_minus_q: f64,
    /// kappa = (4/D_h)(mu K_d - q B) (1/m), K_d = K_w on alike walls (docs/model.md §4).
    pub kappa: f64,
    /// b = 4 B / D_h (1/m).
    pub decay_rate: f64,
    /// s = 1 - mu K_d/B, the slope of beta in a tall column (Eq. 17); 0 when B = 0, where
    /// x = 0 and the tall form is never used.
    pub tall_column_slope: f64,
    /// p = P_t/(rho_b g), the surcharge as a head of bulk material (m).
    pub load_head: f64,
    /// sqrt(2 g) rho_o A_o (kg/(s m^{1/2})): Q = flow_scale sqrt(beta).
    pub flow_scale: f64,
    /// The rate dependence of mu(I) rheology; the coefficients above are then those of mu_s.
    pub rate_dependence: Option<RateDependence>,
}

/// beta near a point z0: `beta(z0 + w) = value + slope w + curvature w^2 phi2(decay_rate w)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadExpansion {
    /// beta(z0) (m).
    pub value: f64,
    /// beta'(z0) (dimensionless).
    pub slope: f64,
    /// beta''(z0) (1/m).
    pub curvature: f64,
    /// b = 4B/D_h (1/m).
    pub decay_rate: f64,
}

impl HeadExpansion {
    /// (beta(z0 + w) - value)/w, exact for either sign of w: `slope + curvature w phi2(b w)`.
    pub fn secant_slope(&self, w: f64) -> f64 {
        self.curvature * w * phi2(self.decay_rate * w) + self.slope
    }
}

impl Balance {
    /// The coefficients of beta (docs/model.md §6) for a constant friction; a rate dependence
    /// is added by the caller.
    pub fn new(
        gravity: f64,
        bulk_density: f64,
        orifice: &EffectiveOrifice,
        stresses: &SliceSolution,
        friction: &Friction,
        zone: &ConvergingZone,
        walls: &WallShares,
    ) -> Self {
        let Friction { mu, alpha, .. } = *friction;
        let flow_scale =
            (2.0 * gravity).sqrt() * orifice.density_ratio * bulk_density * orifice.area;
        let b = stresses.coefficients.redirection_factor;
        // K_d: the upper column's friction wall by wall (docs/model.md §4), K_w for alike walls.
        let k_d = walls.dissipative_stress_ratio;
        // 1 - q = (1 - 2 mu alpha) + 2 mu alpha h/D_s in a cylinder: one rounding near q = 1.
        let one_minus_q = zone.one_minus_q(mu * alpha);
        // mu K_d - q B = (mu K_d - B) + B (1 - q).
        let kappa = 4.0 / stresses.hydraulic_diameter * (mu.mul_add(k_d, -b) + b * one_minus_q);
        // s = 1 - mu K_d/B = (B - mu K_d)/B, the tall-column slope of Eq. (17).
        let tall_column_slope = if b > 0.0 {
            (-mu).mul_add(k_d, b) / b
        } else {
            0.0
        };
        Self {
            one_minus_q,
            kappa,
            tall_column_slope,
            decay_rate: stresses.decay_rate(),
            load_head: stresses.top_pressure / (bulk_density * gravity),
            flow_scale,
            rate_dependence: None,
        }
    }

    /// beta(z), the driving head at column height `z` (m), docs/model.md §6.
    pub fn head(&self, z: f64) -> f64 {
        self.head_under(z, self.load_head)
    }

    /// beta(z) of a column of height `z` (m) under the load head `load_head` = P/(rho_b g) (m)
    /// instead of this balance's p: beta is linear in p (docs/model.md §6, §20).
    pub fn head_under(&self, z: f64, load_head: f64) -> f64 {
        let x = self.decay_rate * z;
        if x <= 1.0 {
            let column = self.one_minus_q * z - self.kappa * z * z * phi2(x);
            let load = self.one_minus_q - self.kappa * z * phi1(x);
            load_head * load + column
        } else {
            // For x > 1, e^{-x} < 0.37, so 1 - e^{-x} loses under one bit: one exp serves both.
            let (s, b) = (self.tall_column_slope, self.decay_rate);
            let excess = self.wall_excess();
            let decay = (-x).exp();
            let column = s * z + excess / b * (1.0 - decay);
            let load = excess * decay + s;
            load_head * load + column
        }
    }

    /// d beta/dp at column height `z` (m): `(1 - q) - kappa z phi1(x)`, or for x > 1 the same
    /// as `s + (kappa/b) e^{-x}`, the share of a load head the head keeps (docs/model.md §6).
    pub fn load_factor(&self, z: f64) -> f64 {
        let x = self.decay_rate * z;
        if x <= 1.0 {
            self.one_minus_q - self.kappa * z * phi1(x)
        } else {
            self.wall_excess() * (-x).exp() + self.tall_column_slope
        }
    }

    /// The size of the terms [`Self::head`] sums at height `z` (m): its rounding error is a few
    /// ulp of this.
    pub fn head_magnitude(&self, z: f64) -> f64 {
        let x = self.decay_rate * z;
        let load = self.load_head.abs();
        if x <= 1.0 {
            (self.one_minus_q.abs() + self.kappa.abs() * z) * (z + load)
        } else {
            let excess = self.wall_excess().abs() / self.decay_rate;
            (self.tall_column_slope.abs() * z + excess)
                + load * (self.tall_column_slope.abs() + excess * self.decay_rate)
        }
    }

    /// kappa/b = mu K_w/B - q = (1 - q) - s: how far wall friction exceeds the converging-zone
    /// share (only meaningful for B > 0).
    fn wall_excess(&self) -> f64 {
        self.one_minus_q - self.tall_column_slope
    }

    /// beta'(z) = (1 - q) - kappa z phi1(x) - p kappa e^{-x}, or for x > 1 the same as
    /// s + (kappa/b) e^{-x} (1 - p b).
    pub fn head_slope(&self, z: f64) -> f64 {
        let x = self.decay_rate * z;
        if x <= 1.0 {
            self.one_minus_q - self.kappa * (z * phi1(x) + self.load_head * (-x).exp())
        } else {
            let decay = (1.0 - self.load_head * self.decay_rate) * (-x).exp();
            self.wall_excess() * decay + self.tall_column_slope
        }
    }

    /// beta''(z) = kappa e^{-x} (p b - 1).
    pub fn head_curvature(&self, z: f64) -> f64 {
        let x = self.decay_rate * z;
        self.kappa * (-x).exp() * (self.load_head * self.decay_rate - 1.0)
    }

    /// The exact expansion of beta about height `z0`.
    pub fn expand(&self, z0: f64) -> HeadExpansion {
        HeadExpansion {
            value: if z0 == 0.0 {
                self.head_at_base()
            } else {
                self.head(z0)
            },
            slope: self.head_slope(z0),
            curvature: self.head_curvature(z0),
            decay_rate: self.decay_rate,
        }
    }

    /// beta(0) = p (1 - q): the head of an empty silo, non-zero only under a load.
    pub fn head_at_base(&self) -> f64 {
        self.load_head * self.one_minus_q
    }

    /// beta(z)/z where beta(0) = 0: `(1 - q) - kappa z phi2(x) - p kappa phi1(x)`, which tends to
    /// beta'(0) as z -> 0.
    pub fn reduced_head(&self, z: f64) -> f64 {
        let x = self.decay_rate * z;
        self.one_minus_q - self.kappa * (z * phi2(x) + self.load_head * phi1(x))
    }

    /// d/dz of [`Balance::reduced_head`]: `-kappa (phi1(x) - phi2(x)) (1 - p b)`, from
    /// d[z phi2(bz)]/dz = phi1 - phi2 and d[phi1(bz)]/dz = b (phi2 - phi1).
    pub fn reduced_head_slope(&self, z: f64) -> f64 {
        let x = self.decay_rate * z;
        -self.kappa * (phi1(x) - phi2(x)) * (1.0 - self.load_head * self.decay_rate)
    }

    /// Q = sqrt(2) rho_o A_o sqrt(g beta) for a given head (kg/s); 0 where beta <= 0 (Eq. 8).
    pub fn flow_rate_for_head(&self, head: f64) -> f64 {
        if head > 0.0 {
            self.flow_scale * head.sqrt()
        } else {
            0.0
        }
    }

    /// Q(z), the quasi-static flow rate at column height `z` (kg/s), Eq. (8).
    pub fn flow_rate(&self, z: f64) -> f64 {
        self.flow_rate_at(z, self.head(z))
    }

    /// Q at height `z` where the head at the resting friction is `head` (kg/s): K sqrt(head) for
    /// a constant friction, the root of the mu(I) equation otherwise.
    pub fn flow_rate_at(&self, z: f64, head: f64) -> f64 {
        match &self.rate_dependence {
            None => self.flow_rate_for_head(head),
            Some(rate) => rate.flow_rate(z, head),
        }
    }
}
