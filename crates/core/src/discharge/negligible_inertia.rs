//! The inertial balance where inertia is below the tolerance (docs/model.md §7): the
//! quasi-static discharge, with the start-up of the flow from rest as its own quadrature.
//!
//! The inertial terms change the discharge by the relative amounts theta (the slow manifold's
//! and the fixed point's shifts, theta = lambda a/(2 (1 - c lambda))) and tau/T (the delay of the
//! start-up, about tau ln 2 with tau = lambda m0/((1 - c lambda) Q_f)). When both are below a
//! thousandth of the tolerance, the quasi-static solution is the inertial one to the tolerance,
//! and solving the stiff two-state balance (stiffness T/tau, up to 1e30 for a tiny orifice in a
//! wide silo) would only add rounding. The start-up itself lasts a few tau, during which M stays
//! M0 to O(tau/T): t_s = int_0^{0.99 Q_qs(M0)} (a M0 + m_w) dQ/(rho_b A_s F(M0, Q)), with F the
//! balance's drive, a quadrature.

use super::Trajectory;
use super::inertial_system::InertialSystem;
use super::quadrature::Quadrature;
use super::regularisation::Regularisation;
use super::squared_flow::STARTUP_FRACTION;
use crate::chebyshev::PiecewiseIntegral;
use crate::inertia::Inertia;
use crate::ode::Evaluations;
use crate::{Model, SolveError};
use nalgebra::Vector2;

/// The share of the tolerance below which inertial corrections are neglected: the corrections
/// are about 2 theta and tau ln 2/T, so neglecting them costs at most a tenth of the tolerance.
const NEGLIGIBLE: f64 = 0.05;

/// A quasi-static discharge standing for an inertial one.
#[derive(Debug, Clone)]
pub struct NegligibleInertia {
    quasi_static: Quadrature,
    /// t(Q) during the start-up, from Q = 0 to 0.99 Q_qs(M0).
    startup: PiecewiseIntegral,
    startup_time: f64,
    peak_flow_rate: f64,
}

impl NegligibleInertia {
    /// The inertial discharge of `model` if its inertial corrections are below the tolerance;
    /// `None` otherwise.
    pub fn solve(
        model: &Model,
        inertia: Inertia,
        map: Regularisation,
        tolerance: f64,
    ) -> Result<Option<Self>, SolveError> {
        let column = model.mass_per_height();
        let k = model.balance.flow_scale;
        let lambda = k * k / (model.gravity * column * column);
        let share = 1.0 - inertia.momentum_factor * lambda;
        let theta = 0.5 * lambda * inertia.mass_factor / share;
        if !(theta <= NEGLIGIBLE * tolerance) {
            return Ok(None);
        }
        let m0 = model.initial_flowing_mass();
        let q0 = model.flow_rate(m0);
        let moving = inertia.mass_factor * m0 + model.overweight_mass;
        let tau = lambda * moving / (share * q0);
        let quasi_static = Quadrature::solve(map, tolerance)?;
        if !(tau <= NEGLIGIBLE * tolerance * quasi_static.duration()) {
            return Ok(None);
        }
        let mut system = InertialSystem::new(model, inertia);
        let target = STARTUP_FRACTION * q0;
        let startup = PiecewiseIntegral::build(
            |q| 1.0 / system.velocity(Vector2::new(m0, q))[1],
            0.0,
            target,
            tolerance,
        )?;
        let mut solution = Self {
            quasi_static,
            startup_time: startup.total(),
            startup,
            peak_flow_rate: 0.0,
        };
        solution.peak_flow_rate = solution.locate_peak();
        Ok(Some(solution))
    }

    /// The largest quasi-static Q over the discharge: the largest of 64 samples in time, refined
    /// by golden section between its neighbours.
    fn locate_peak(&self) -> f64 {
        let end = self.quasi_static.duration();
        let q = |t: f64| {
            if t <= 0.0 {
                self.quasi_static
                    .flow_rate_at(1e-12 * end)
                    .max(self.quasi_static.flow_rate_at(0.0))
            } else {
                self.quasi_static.flow_rate_at(t.min(end))
            }
        };
        let samples: Vec<f64> = (0..=64).map(|i| q(end * f64::from(i) / 64.0)).collect();
        let best = (0..samples.len())
            .max_by(|&i, &j| samples[i].total_cmp(&samples[j]))
            .unwrap_or(0);
        let (mut a, mut b) = (
            end * best.saturating_sub(1) as f64 / 64.0,
            end * (best + 1).min(64) as f64 / 64.0,
        );
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
        let (mut fc, mut fd) = (q(c), q(d));
        for _ in 0..80 {
            if fc >= fd {
                (b, d, fd) = (d, c, fc);
                c = b - ratio * (b - a);
                fc = q(c);
            } else {
                (a, c, fc) = (c, d, fd);
                d = a + ratio * (b - a);
                fd = q(d);
            }
        }
        fc.max(fd).max(samples[best])
    }
}

impl Trajectory for NegligibleInertia {
    fn duration(&self) -> f64 {
        self.quasi_static.duration()
    }

    fn height_at(&self, time: f64) -> f64 {
        self.quasi_static.height_at(time)
    }

    fn time_at(&self, height: f64) -> f64 {
        self.quasi_static.time_at(height)
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        // Within the start-up, Q from its own quadrature t(Q); after it, the quasi-static Q (the
        // last percent of the transient decays within a few tau more).
        if time < self.startup_time {
            return self.startup.invert(time);
        }
        self.quasi_static.flow_rate_at(time)
    }

    fn evaluations(&self) -> Evaluations {
        self.quasi_static.evaluations()
    }

    fn peak_flow_rate(&self) -> Option<f64> {
        Some(self.peak_flow_rate)
    }

    fn startup_time(&self) -> Option<f64> {
        Some(self.startup_time)
    }
}
