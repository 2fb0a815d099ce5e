//! The inertial discharge (model notes §7): start-up from rest, relaxation onto the quasi-static
//! flow, and the end, with the stiff two-state balance of [`crate::inertia`].

use nalgebra::Vector2;

use super::stepping::{self, Event, Integration, StiffSystem};
use super::{Discharge, Method, SolverOptions};
use crate::inertia::{Inertia, InertialSystem};
use crate::{ASYMPTOTIC_RESIDUAL_FRACTION, EndPoint, Model, Outcome, SolveError};

/// The local error bound per step as a fraction of the tolerance: the Rosenbrock pair is second
/// order, and its local errors accumulate to about 13 times the local bound at 1e-10 on the
/// inertial comparison of `siloflow accuracy`; this fraction keeps the global error of T below
/// the tolerance there.
pub const INERTIAL_LOCAL_FRACTION: f64 = 0.03;

/// Start-up ends when Q first reaches this fraction of the quasi-static Q(M).
pub const STARTUP_FRACTION: f64 = 0.99;

/// The quasi-static continuation of an emptying discharge below the mass where the inertial
/// integration stops (1e-9 M0): there tau Q/M -> 0 and Q is the quasi-static Q times the
/// fixed-point factor of model notes §7, so the remaining time is the quasi-static one divided by it.
#[derive(Debug, Clone, PartialEq)]
struct Tail {
    quasi_static: Box<Discharge>,
    /// Quasi-static time at the stop mass (s).
    offset: f64,
    /// Fixed-point factor Q_inertial/Q_quasi-static.
    factor: f64,
}

/// A solved inertial discharge.
#[derive(Debug, Clone, PartialEq)]
pub struct InertialSolution {
    integration: Integration<Vector2<f64>>,
    tail: Option<Tail>,
    end: EndPoint,
    duration: f64,
    peak_flow_rate: f64,
    startup_time: f64,
    evaluations: usize,
}

impl InertialSolution {
    /// Integrate the inertial balance of `model` from rest with `method` (`rosenbrock` or the
    /// explicit `dormand_prince`) to `tolerance`; `quasi_static_end` is the quasi-static end point.
    pub fn solve(
        model: &Model,
        inertia: Inertia,
        quasi_static_end: &EndPoint,
        method: Method,
        tolerance: f64,
    ) -> Result<Self, SolveError> {
        let m0 = model.initial_mass();
        let q_scale = model.flow_rate(m0);
        // Without a load the mass reaches 0 tangentially (Q ~ sqrt(M)): stop at 1e-9 M0 and
        // finish with the quasi-static tail. Under a load Q(0) > 0 and M crosses 0.
        let loaded_empty = model.balance.head_at_base() > 0.0;
        let stop_mass = match quasi_static_end.outcome {
            Outcome::Emptied if !loaded_empty => ASYMPTOTIC_RESIDUAL_FRACTION * m0,
            Outcome::Asymptotic => model.mass_at_height(quasi_static_end.height),
            _ => 0.0,
        };
        let event = Event::<Vector2<f64>> {
            value: Box::new(move |y| ((y[0] - stop_mass) / m0).min(y[1] / q_scale)),
            slope: Box::new(move |y, dy| {
                if (y[0] - stop_mass) / m0 < y[1] / q_scale {
                    dy[0] / m0
                } else {
                    dy[1] / q_scale
                }
            }),
        };
        let local = INERTIAL_LOCAL_FRACTION * tolerance;
        let error_ratio = move |y0: Vector2<f64>, y1: Vector2<f64>, e: Vector2<f64>| {
            let mass = e[0].abs() / (local * (m0 + y0[0].abs().max(y1[0].abs())));
            let flow = e[1].abs() / (local * (q_scale + y0[1].abs().max(y1[1].abs())));
            mass.max(flow)
        };
        let y0 = Vector2::new(m0, 0.0);
        let mut system = InertialSystem::new(model, inertia);
        // The first step resolves the start-up: a fraction of the relaxation time at M0.
        let ratio = model.orifice.density_ratio * model.orifice.area / model.silo_area;
        let tau = (m0 + model.overweight_mass) * ratio * ratio / q_scale;
        let h0 = 1e-3 * tau;
        let integration = match method {
            Method::DormandPrince => {
                stepping::dormand_prince(|y| system.rate(y), y0, error_ratio, h0, &event)?
            }
            _ => stepping::rosenbrock(&mut system, y0, error_ratio, h0, &event)?,
        };
        let last = integration.value_at(integration.end_time());
        let event_time = integration.end_time();
        let (outcome, residual, tail) = if last[1] / q_scale <= (last[0] - stop_mass) / m0 {
            // Q returned to 0 with friction holding the grains: arrested where they stopped.
            (Outcome::Arrested, last[0].max(0.0), None)
        } else if stop_mass > 0.0 && quasi_static_end.outcome == Outcome::Emptied {
            let quasi_static_model = Model {
                inertia: None,
                ..*model
            };
            let quasi_static = Discharge::solve_with(
                &quasi_static_model,
                SolverOptions {
                    method: Method::Auto,
                    tolerance,
                },
            )?;
            let offset = quasi_static.time_to_reach(stop_mass);
            (
                Outcome::Emptied,
                0.0,
                Some(Tail {
                    quasi_static: Box::new(quasi_static),
                    offset,
                    factor: inertia.fixed_point_factor(model),
                }),
            )
        } else {
            (quasi_static_end.outcome, stop_mass, None)
        };
        let duration = event_time
            + tail.as_ref().map_or(0.0, |t| {
                (t.quasi_static.discharge_time() - t.offset) / t.factor
            });
        let peak_flow_rate = integration
            .steps()
            .iter()
            .map(|s| s.value(1.0)[1])
            .fold(0.0, f64::max);
        let column = model.bulk_density * model.silo_area;
        let startup_time = integration.first_crossing(
            |y| STARTUP_FRACTION * model.flow_rate(y[0].max(0.0)) - y[1],
            |y, dy| {
                STARTUP_FRACTION * model.flow_rate_slope(y[0].max(0.0) / column) / column * dy[0]
                    - dy[1]
            },
        );
        let evaluations = system.evaluations;
        Ok(Self {
            integration,
            tail,
            end: EndPoint {
                outcome,
                height: model.height_of_mass(residual),
            },
            duration,
            peak_flow_rate,
            startup_time,
            evaluations,
        })
    }

    /// How and where the inertial discharge ends.
    pub fn end(&self) -> EndPoint {
        self.end
    }

    /// Time to empty, to stop, or (asymptotic) to 1e-9 M0 (s).
    pub fn discharge_time(&self) -> f64 {
        self.duration
    }

    /// Evaluations of the right-hand side (Jacobian columns included).
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The largest Q reached (kg/s).
    pub fn peak_flow_rate(&self) -> f64 {
        self.peak_flow_rate
    }

    /// When Q first reaches 99 % of the quasi-static Q(M) (s).
    pub fn startup_time(&self) -> f64 {
        self.startup_time
    }

    /// (M, Q) at `time` in (0, T).
    pub fn state_at(&self, time: f64) -> (f64, f64) {
        let event_time = self.integration.end_time();
        match &self.tail {
            Some(tail) if time > event_time => {
                let t = tail.offset + (time - event_time) * tail.factor;
                (
                    tail.quasi_static.mass_at(t),
                    tail.quasi_static.flow_rate_at(t) * tail.factor,
                )
            }
            _ => {
                let y = self.integration.value_at(time.min(event_time));
                (y[0].max(0.0), y[1].max(0.0))
            }
        }
    }

    /// The first time the mass falls to `mass` (s), for masses the discharge passes.
    pub fn time_to_reach(&self, mass: f64) -> f64 {
        let event_time = self.integration.end_time();
        let stop = self.integration.value_at(event_time)[0];
        match &self.tail {
            Some(tail) if mass < stop => {
                event_time + (tail.quasi_static.time_to_reach(mass) - tail.offset) / tail.factor
            }
            _ => self
                .integration
                .first_crossing(|y| y[0] - mass, |_, dy| dy[0]),
        }
    }
}
