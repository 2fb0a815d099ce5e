//! The quasi-static trajectories by method: the closed form, the quadrature, and time stepping of
//! the mass (the classic methods) or of the regularised variable.

use std::sync::Arc;

use super::affine::Affine;
use super::quadrature::Quadrature;
use super::regularisation::Regularisation;
use super::{QuasiStaticMethod, Trajectory};
use crate::ode::Evaluations;
use crate::ode::stepping::{self, ErrorNorm, Event, Integration};
use crate::{Method, Model, SolveError, SolverOptions};

/// The regularised method's local error bound per step, as a fraction of the tolerance: local
/// errors accumulate over the steps, and this keeps the global errors of T and M(t) below the
/// tolerance on the reference cases (`siloflow accuracy`).
pub const REGULARISED_LOCAL_FRACTION: f64 = 1e-1;

/// What a stepping method integrates.
#[derive(Debug, Clone, Copy, PartialEq)]
enum SteppedVariable {
    /// The mass M itself (kg).
    Mass,
    /// The regularised variable.
    Regularised,
}

/// Time stepping of y(t) with dense output; z = height(y).
#[derive(Debug, Clone)]
struct Stepped {
    integration: Integration<f64>,
    /// The integration's monotone bounds (see [`Integration::monotone_bounds`]).
    bounds: Vec<f64>,
    variable: SteppedVariable,
    map: Regularisation,
    /// C = rho_b A_s (kg/m).
    column: f64,
}

impl Trajectory for Stepped {
    fn duration(&self) -> f64 {
        self.integration.end_time()
    }

    fn height_at(&self, time: f64) -> f64 {
        let y = self.integration.monotone_value_at(time, &self.bounds);
        match self.variable {
            SteppedVariable::Mass => y / self.column,
            SteppedVariable::Regularised => self.map.height(y),
        }
    }

    fn time_at(&self, height: f64) -> f64 {
        match self.variable {
            SteppedVariable::Mass => {
                let mass = height * self.column;
                self.integration.first_crossing(|y| y - mass, |_, dy| dy)
            }
            SteppedVariable::Regularised => {
                let target = self.map.variable_at(height);
                if self.map.increases() {
                    self.integration.first_crossing(|y| target - y, |_, dy| -dy)
                } else {
                    self.integration.first_crossing(|y| y - target, |_, dy| dy)
                }
            }
        }
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        self.map.flow_rate(self.height_at(time))
    }

    fn evaluations(&self) -> Evaluations {
        self.integration.evaluations()
    }
}

/// Solve the quasi-static discharge of `model` with `method` to the tolerance of `options`, the
/// stepping methods within its step budget; the classic methods stop at `event_mass` (kg).
pub fn quasi_static(
    model: &Model,
    map: Regularisation,
    method: QuasiStaticMethod,
    options: SolverOptions,
    event_mass: f64,
) -> Result<Arc<dyn Trajectory>, SolveError> {
    let SolverOptions {
        tolerance,
        max_steps,
        ..
    } = options;
    let balance = &model.balance;
    let column = model.mass_per_height();
    Ok(match method {
        QuasiStaticMethod::ClosedForm => Arc::new(Affine::new(
            balance.one_minus_q,
            balance.load_head,
            model.initial_height,
            map.time_scale,
            balance.flow_scale,
        )),
        QuasiStaticMethod::Quadrature => Arc::new(Quadrature::solve(map, tolerance)?),
        QuasiStaticMethod::Regularised => {
            let event = if map.increases() {
                Event::rises_to(map.end())
            } else {
                Event::falls_to(map.end())
            };
            let span = (map.end() - map.start()).abs();
            let h0 = 1e-2 * span * map.time_density(map.start());
            let integration = stepping::dormand_prince(
                |v| map.rate(v),
                map.start(),
                |y0, y1, e| {
                    ErrorNorm::PerStep.ratio(REGULARISED_LOCAL_FRACTION * tolerance, y0, y1, e)
                },
                h0,
                max_steps,
                &event,
            )
            .map_err(|e| SolveError::from_ode(e, Method::Regularised))?;
            Arc::new(Stepped {
                bounds: integration.monotone_bounds(),
                integration,
                variable: SteppedVariable::Regularised,
                map,
                column,
            })
        }
        QuasiStaticMethod::FixedStep | QuasiStaticMethod::DormandPrince => {
            let m0 = model.initial_flowing_mass();
            let m_end = model.mass_at_height(map.end_height);
            let event = Event::falls_to(event_mass);
            let rate = |m: f64| -model.flow_rate(m);
            let drain_time = (m0 - m_end) / model.flow_rate(m0);
            let integration = if method == QuasiStaticMethod::FixedStep {
                let steps = 4.0 * tolerance.powf(-0.25).ceil();
                stepping::fixed_rk4(rate, m0, drain_time / steps, max_steps, &event)
                    .map_err(|e| SolveError::from_ode(e, Method::FixedStep))?
            } else {
                stepping::dormand_prince(
                    rate,
                    m0,
                    |y0, y1, e| ErrorNorm::Mixed { scale: m0 }.ratio(tolerance, y0, y1, e),
                    1e-3 * drain_time,
                    max_steps,
                    &event,
                )
                .map_err(|e| SolveError::from_ode(e, Method::DormandPrince))?
            };
            Arc::new(Stepped {
                bounds: integration.monotone_bounds(),
                integration,
                variable: SteppedVariable::Mass,
                map,
                column,
            })
        }
    })
}
