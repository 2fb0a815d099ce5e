//! The change of variable that makes t(M) and M(t) smooth near the end point (docs/model.md §6).
//!
//! With `beta(z_e + w) = value + w S(w)` ([`HeadExpansion`]), dz/dt = -sqrt(beta)/tau where
//! `tau = rho_b A_s/(sqrt(2 g) rho_o A_o)` (s/m^{1/2}). Three variables cover every end point:
//!
//! - square root, `z = z_e + s^2` (a simple root, `value = 0`): `dt/ds = 2 tau / sqrt(S(s^2))`;
//! - height, `z = z_e + w` (`value > 0`, the silo empties under a load): `dt/dw = tau/sqrt(beta)`;
//! - logarithm, `z = z0 e^{-u}` (asymptotic, beta ~ z^2): `dt/du = tau sqrt(z/S(z))`.
//!
//! Each time density is smooth and finite on the whole interval, the end point included. Near the
//! end (b w <= 1) S comes from the exact expansion; farther away, from beta itself, in the form
//! that does not cancel in a tall column ([`Balance::head`]), shifted by the same `offset` so that
//! both describe one function.

use siloflow_pressure::phi2;

use crate::{
    ASYMPTOTIC_RESIDUAL_FRACTION, Balance, EndPoint, HeadExpansion, Model, Outcome, bracket,
};

/// The variable v in which the discharge is smooth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Variable {
    /// z = z_r + s^2 about a root z_r <= z_e of beta; s runs from sqrt(z0 - z_r) down to
    /// sqrt(z_e - z_r).
    SquareRoot,
    /// z = z_e + w; w runs from w0 down to 0 at the end.
    Height,
    /// z = z0 e^{-u}; u runs from 0 up to ln(z0/z_e) at the end.
    Logarithm,
    /// z = z_e + (z0 - z_e) e^{-u}; u runs from 0 up to ln(1/ASYMPTOTIC_RESIDUAL_FRACTION): the
    /// exponential approach to an arrest under rate-dependent friction, where Q ~ (z - z_e).
    LogarithmAbove,
}

/// A discharge written in its smooth variable.
#[derive(Debug, Clone)]
pub struct Regularisation {
    /// The variable.
    pub variable: Variable,
    /// The balance, for beta away from the end point.
    pub balance: Balance,
    /// beta about `origin`, with `value` set to 0 at a root of beta.
    pub expansion: HeadExpansion,
    /// `balance.head(origin) - expansion.value`: the few-ulp residual of beta at a computed root
    /// (0 otherwise), removed from beta far from the end as the expansion removes it near it.
    pub offset: f64,
    /// The height about which beta is expanded (m): z_e, or 0 for the logarithm.
    pub origin: f64,
    /// z0 (m).
    pub initial_height: f64,
    /// z_e, where the discharge ends (m).
    pub end_height: f64,
    /// tau = rho_b A_s/(sqrt(2 g) rho_o A_o) (s/m^{1/2}).
    pub time_scale: f64,
}

impl Regularisation {
    /// The regularising variable of `model` for its end point `end` (docs/model.md §6).
    pub fn of(model: &Model, end: &EndPoint) -> Self {
        let balance = &model.balance;
        let (variable, origin) = match end.outcome {
            Outcome::Asymptotic => (Variable::Logarithm, 0.0),
            Outcome::Arrested if balance.rate_dependence.is_some() => {
                (Variable::LogarithmAbove, end.height)
            }
            _ if balance.head_at_base() > 0.0 && end.height == 0.0 => {
                match Self::virtual_root(balance, model.initial_height) {
                    Some(root) => (Variable::SquareRoot, root),
                    None => (Variable::Height, 0.0),
                }
            }
            _ => (Variable::SquareRoot, end.height),
        };
        let mut expansion = balance.expand(origin);
        if variable != Variable::Height {
            // A root of beta by construction; its few-ulp residual would otherwise dominate the
            // head next to the end point.
            expansion.value = 0.0;
        }
        Self {
            variable,
            balance: balance.clone(),
            expansion,
            offset: balance.head(origin) - expansion.value,
            origin,
            initial_height: model.initial_height,
            end_height: end.height,
            time_scale: model.mass_per_height() / balance.flow_scale,
        }
    }

    /// Under a load that leaves beta(0) > 0 small, the root z_r < 0 of beta's continuation below
    /// the base, within one decay length 1/b and one fill height of it (docs/model.md §6): the
    /// variable z = z_r + s^2 then removes the near-singularity 1/sqrt(z - z_r) that a vanishing
    /// load leaves at the base. `None` when beta does not rise from below zero there.
    fn virtual_root(balance: &Balance, initial_height: f64) -> Option<f64> {
        let base = balance.head_at_base();
        let slope = balance.head_slope(0.0);
        if slope.is_nan() || slope <= 0.0 {
            return None;
        }
        let reach = initial_height.min(if balance.decay_rate > 0.0 {
            1.0 / balance.decay_rate
        } else {
            f64::INFINITY
        });
        let mut depth = 2.0 * base / slope;
        while depth <= reach {
            if balance.head(-depth) <= 0.0 {
                let root =
                    bracket::solve(|z| (balance.head(z), balance.head_slope(z)), -depth, 0.0);
                return (root < 0.0).then_some(root);
            }
            depth *= 2.0;
        }
        None
    }

    /// Q at height `z` (kg/s): the quasi-static flow rate with beta from [`Self::head`].
    pub fn flow_rate(&self, z: f64) -> f64 {
        self.balance.flow_rate_at(z, self.head(z))
    }

    /// The variable at the start of the discharge.
    pub fn start(&self) -> f64 {
        match self.variable {
            Variable::SquareRoot => (self.initial_height - self.origin).sqrt(),
            Variable::Height => self.initial_height - self.end_height,
            Variable::Logarithm | Variable::LogarithmAbove => 0.0,
        }
    }

    /// The variable at the end of the discharge.
    pub fn end(&self) -> f64 {
        match self.variable {
            Variable::SquareRoot => (self.end_height - self.origin).sqrt(),
            Variable::Height => 0.0,
            Variable::Logarithm => (self.initial_height / self.end_height).ln(),
            Variable::LogarithmAbove => -ASYMPTOTIC_RESIDUAL_FRACTION.ln(),
        }
    }

    /// True when the variable grows during the discharge.
    pub fn increases(&self) -> bool {
        matches!(
            self.variable,
            Variable::Logarithm | Variable::LogarithmAbove
        )
    }

    /// The column height at variable `v` (m).
    pub fn height(&self, v: f64) -> f64 {
        match self.variable {
            Variable::SquareRoot => v * v + self.origin,
            Variable::Height => self.origin + v,
            Variable::Logarithm => self.initial_height * (-v).exp(),
            Variable::LogarithmAbove => {
                self.origin + (self.initial_height - self.origin) * (-v).exp()
            }
        }
    }

    /// The variable at height `z` (m), for z between z_e and z0.
    pub fn variable_at(&self, z: f64) -> f64 {
        match self.variable {
            Variable::SquareRoot => (z - self.origin).max(0.0).sqrt(),
            Variable::Height => z - self.origin,
            Variable::Logarithm => (self.initial_height / z).ln(),
            Variable::LogarithmAbove => {
                ((self.initial_height - self.origin) / (z - self.origin)).ln()
            }
        }
    }

    /// (beta(origin + w) - value)/w, the secant slope S(w) of beta from the origin, for w > 0.
    ///
    /// Of the two exact forms it takes the one with the smaller rounding error: the expansion,
    /// whose terms are slope w and curvature w^2 phi2(b w), or beta itself, whose terms are of
    /// the size of [`Balance::head_magnitude`] (large next to a root deep in a tall column,
    /// where the expansion is the accurate one; and the expansion cancels far from the origin in
    /// a tall column, where beta's tall form is).
    pub fn secant_slope(&self, w: f64) -> f64 {
        let e = &self.expansion;
        let x = e.decay_rate * w;
        // The expansion's terms are at most |slope| w and |curvature| w^2 phi2(x) <= |curvature| w/b
        // (phi2(x) < 1/x): the bound decides without evaluating phi2, an exp for x > 1.
        let expansion_size = (e.slope.abs() + e.curvature.abs() / e.decay_rate) * w;
        if x <= 1.0 || expansion_size <= self.balance.head_magnitude(self.origin + w) {
            e.curvature * w * phi2(x) + e.slope
        } else {
            (self.balance.head(self.origin + w) - self.offset - self.expansion.value) / w
        }
    }

    /// beta at height z (m), accurate next to the end point.
    pub fn head(&self, z: f64) -> f64 {
        let w = z - self.origin;
        if w <= 0.0 {
            return self.expansion.value;
        }
        w * self.secant_slope(w) + self.expansion.value
    }

    /// |dt/dv| (s per unit of v): finite and positive on the whole interval.
    pub fn time_density(&self, v: f64) -> f64 {
        if self.balance.rate_dependence.is_some() {
            return self.rate_dependent_time_density(v);
        }
        let value = self.expansion.value;
        match self.variable {
            Variable::SquareRoot => 2.0 * self.time_scale / self.secant_slope(v * v).sqrt(),
            Variable::Height => self.time_scale / (v * self.secant_slope(v) + value).sqrt(),
            Variable::Logarithm | Variable::LogarithmAbove => {
                let w = self.offset_at(v);
                self.time_scale * (w / self.secant_slope(w)).sqrt()
            }
        }
    }

    /// w = z - origin at variable `v`, computed from v itself: next to an arrest at a finite
    /// height, z - origin from the rounded z would be quantised to ulp(z*).
    fn offset_at(&self, v: f64) -> f64 {
        match self.variable {
            Variable::SquareRoot => v * v,
            Variable::Height => v,
            Variable::Logarithm => self.initial_height * (-v).exp(),
            Variable::LogarithmAbove => (self.initial_height - self.origin) * (-v).exp(),
        }
    }

    /// |dt/dv| = |dz/dv| rho_b A_s/Q(z) with Q the root of the mu(I) equation (docs/model.md §4).
    fn rate_dependent_time_density(&self, v: f64) -> f64 {
        let w = self.offset_at(v);
        let stretch = match self.variable {
            Variable::SquareRoot => 2.0 * v.abs(),
            Variable::Height => 1.0,
            Variable::Logarithm | Variable::LogarithmAbove => w,
        };
        let head = if w <= 0.0 {
            self.expansion.value
        } else {
            w * self.secant_slope(w) + self.expansion.value
        };
        let q = self.balance.flow_rate_at(self.origin + w, head);
        stretch * self.time_scale * self.balance.flow_scale / q
    }

    /// dv/dt along the discharge (its sign is the direction of v); 0 where the head vanishes.
    pub fn rate(&self, v: f64) -> f64 {
        let density = self.time_density(v);
        let speed = if density.is_finite() && density > 0.0 {
            1.0 / density
        } else {
            0.0
        };
        if self.increases() { speed } else { -speed }
    }
}
