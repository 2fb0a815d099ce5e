//! The discharge M(t): its duration and the mass at any time (model notes §6).
//!
//! t = int_{M_end}^{M0} dM/Q(M) is singular at a square-root end point (Q ~ sqrt(M - M_end)).
//! The substitution z = z_end + s^2 removes the singularity: with the exact expansion of beta
//! about z_end ([`HeadExpansion`]), dt/ds = 2 rho_b A_s / (K sqrt(beta(z_end)/s^2 + S(s^2))), with
//! S the secant slope, is smooth on [0, s0] and never evaluated at s = 0. An asymptotic end
//! (beta ~ z^2) uses z = z0 e^{-u} instead, where dt/du = (rho_b A_s/K) sqrt(z/S(z)) is smooth.
//! Both are represented by a [`PiecewiseIntegral`], which also inverts t(M) for M(t).

use crate::balance::HeadExpansion;
use crate::chebyshev::PiecewiseIntegral;
use crate::{EndPoint, Model, Outcome, SolveError};

/// Default relative tolerance of the discharge time and of M(t) (relative to M0).
pub const DEFAULT_TOLERANCE: f64 = 1e-12;

/// How the time integral was parameterised.
#[derive(Debug, Clone, PartialEq)]
enum TimeMap {
    /// Nothing flows.
    Still,
    /// z = z_end + s^2; the integral runs from the end (s = 0) to the start (s = s0).
    SquareRoot {
        expansion: HeadExpansion,
        integral: PiecewiseIntegral,
    },
    /// z = z0 e^{-u}; the integral runs from the start (u = 0) to the end.
    Logarithmic {
        expansion: HeadExpansion,
        integral: PiecewiseIntegral,
    },
}

/// A solved discharge: end point, duration, and M(t) at any time.
#[derive(Debug, Clone, PartialEq)]
pub struct Discharge {
    model: Model,
    end: EndPoint,
    map: TimeMap,
}

impl Discharge {
    /// Solve the discharge of `model` to relative `tolerance`.
    pub fn solve(model: &Model, tolerance: f64) -> Result<Self, SolveError> {
        let end = EndPoint::of(model);
        let balance = model.balance;
        let scale = model.bulk_density * model.silo_area / balance.flow_scale;
        let z0 = model.initial_height;
        let map = match end.outcome {
            Outcome::NoFlow | Outcome::Blocked => TimeMap::Still,
            Outcome::Emptied | Outcome::Arrested => {
                let mut expansion = balance.expand(end.height);
                if end.outcome == Outcome::Arrested {
                    // The root of beta, by construction; its few-ulp residual would otherwise
                    // dominate the head near s = 0.
                    expansion.value = 0.0;
                }
                let s0 = (z0 - end.height).sqrt();
                let integrand = |s: f64| {
                    let w = s * s;
                    2.0 * scale / (expansion.value / w + expansion.secant_slope(w)).sqrt()
                };
                let integral = PiecewiseIntegral::build(integrand, 0.0, s0, tolerance)?;
                TimeMap::SquareRoot {
                    expansion,
                    integral,
                }
            }
            Outcome::Asymptotic => {
                let expansion = balance.expand(0.0);
                let span = (z0 / end.height).ln();
                let integrand = |u: f64| {
                    let z = z0 * (-u).exp();
                    scale * (z / expansion.secant_slope(z)).sqrt()
                };
                let integral = PiecewiseIntegral::build(integrand, 0.0, span, tolerance)?;
                TimeMap::Logarithmic {
                    expansion,
                    integral,
                }
            }
        };
        Ok(Self {
            model: *model,
            end,
            map,
        })
    }

    /// The end point of this discharge.
    pub fn end(&self) -> EndPoint {
        self.end
    }

    /// The model this discharge was solved for.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Time to empty, to the arrest, or (asymptotic) to 1e-9 M0 (s); 0 if nothing flows.
    pub fn discharge_time(&self) -> f64 {
        match &self.map {
            TimeMap::Still => 0.0,
            TimeMap::SquareRoot { integral, .. } | TimeMap::Logarithmic { integral, .. } => {
                integral.total()
            }
        }
    }

    /// The mass left when the discharge ends (kg).
    pub fn residual_mass(&self) -> f64 {
        self.model.mass_at_height(self.end.height)
    }

    /// Evaluations of the flow rate made by the solve.
    pub fn evaluations(&self) -> usize {
        match &self.map {
            TimeMap::Still => 0,
            TimeMap::SquareRoot { integral, .. } | TimeMap::Logarithmic { integral, .. } => {
                integral.evaluations()
            }
        }
    }

    /// The column height at time `time` (m): z0 before the start, z_end after the end.
    pub fn height_at(&self, time: f64) -> f64 {
        let z0 = self.model.initial_height;
        if time <= 0.0 {
            return z0;
        }
        match &self.map {
            TimeMap::Still => z0,
            TimeMap::SquareRoot { integral, .. } => {
                let remaining = integral.total() - time;
                if remaining <= 0.0 {
                    return self.end.height;
                }
                let s = integral.invert(remaining);
                self.end.height + s * s
            }
            TimeMap::Logarithmic { integral, .. } => {
                if time >= integral.total() {
                    return self.end.height;
                }
                z0 * (-integral.invert(time)).exp()
            }
        }
    }

    /// M(t), the mass in the silo at time `time` (kg).
    pub fn mass_at(&self, time: f64) -> f64 {
        self.model.mass_at_height(self.height_at(time))
    }

    /// Q at time `time` (kg/s): the quasi-static flow rate at M(t), and 0 once the discharge has
    /// ended (except for the asymptotic decay, which never ends).
    pub fn flow_rate_at(&self, time: f64) -> f64 {
        let balance = &self.model.balance;
        match &self.map {
            TimeMap::Still => 0.0,
            TimeMap::SquareRoot { expansion, .. } => {
                if time >= self.discharge_time() {
                    return 0.0;
                }
                let w = self.height_at(time) - self.end.height;
                balance.flow_rate_for_head(w.mul_add(expansion.secant_slope(w), expansion.value))
            }
            TimeMap::Logarithmic { expansion, .. } => {
                let z = self.height_at(time);
                balance.flow_rate_for_head(z * expansion.secant_slope(z))
            }
        }
    }

    /// The time at which the mass has fallen to `mass` (s); 0 at or above M0, the discharge time
    /// at or below the residual mass.
    pub fn time_to_reach(&self, mass: f64) -> f64 {
        let z = self.model.height_of_mass(mass);
        let z0 = self.model.initial_height;
        if z >= z0 {
            return 0.0;
        }
        match &self.map {
            TimeMap::Still => 0.0,
            TimeMap::SquareRoot { integral, .. } => {
                let s = (z - self.end.height).max(0.0).sqrt();
                integral.total() - integral.running(s)
            }
            TimeMap::Logarithmic { integral, .. } => {
                if z <= self.end.height {
                    integral.total()
                } else {
                    integral.running((z0 / z).ln())
                }
            }
        }
    }
}
