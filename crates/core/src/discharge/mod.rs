//! The discharge M(t): its duration, the mass at any time, by the method a question needs.
//!
//! The end point comes first, with no scan ([`EndPoint`]). Then t(M) is singular at a
//! square-root end point (Q ~ sqrt(M - M_end)); the default methods work in the variable that
//! removes the singularity ([`Regularisation`]): the closed form when beta is affine, otherwise
//! adaptive Chebyshev quadrature of dt/dv, inverted for M(t). The classic explicit methods on
//! dM/dt = -Q(M) are offered for comparison.

mod affine;
pub mod inertial;
mod options;
mod quadrature;
pub mod regularisation;
pub mod stepping;

use inertial::InertialSolution;
pub use options::{DEFAULT_TOLERANCE, Method, SolverOptions, TOLERANCE_RANGE};
use regularisation::{Regularisation, Variable};
use stepping::{ErrorNorm, Event, Integration};

use crate::{EndPoint, Model, Outcome, SolveError};

/// The mass above the end mass, relative to M0, at which the classic methods stop: a square-root
/// end point is approached, never crossed, so their event sits just above it.
pub const CLASSIC_EVENT_FRACTION: f64 = 1e-12;

/// The regularised method's local error bound per step, as a fraction of the tolerance: local
/// errors accumulate over the steps, and this keeps the global errors of T and M(t) below the
/// tolerance on the reference cases (`siloflow accuracy`).
pub const REGULARISED_LOCAL_FRACTION: f64 = 1e-1;

/// How M(t) is represented.
#[derive(Debug, Clone, PartialEq)]
enum Solution {
    /// Nothing flows.
    Still,
    /// Closed form (affine head).
    Affine(affine::Affine),
    /// Chebyshev quadrature in the regularised variable.
    Quadrature(Box<quadrature::Quadrature>),
    /// The inertial balance (model notes §7).
    Inertial(Box<InertialSolution>),
    /// Time stepping of y(t) with dense output; z = height(y).
    Stepped {
        integration: Integration<f64>,
        variable: SteppedVariable,
    },
}

/// What a stepping method integrates.
#[derive(Debug, Clone, PartialEq)]
enum SteppedVariable {
    /// The mass M itself (kg).
    Mass,
    /// The regularised variable.
    Regularised(Box<Regularisation>),
}

/// A solved discharge: end point, duration, and M(t) at any time.
#[derive(Debug, Clone, PartialEq)]
pub struct Discharge {
    model: Model,
    end: EndPoint,
    map: Regularisation,
    method: Method,
    solution: Solution,
}

impl Discharge {
    /// Solve the discharge of `model` to relative `tolerance` with the default method.
    pub fn solve(model: &Model, tolerance: f64) -> Result<Self, SolveError> {
        Self::solve_with(
            model,
            SolverOptions {
                method: Method::Auto,
                tolerance,
            },
        )
    }

    /// Solve the discharge of `model` with the given method and tolerance.
    pub fn solve_with(model: &Model, options: SolverOptions) -> Result<Self, SolveError> {
        let end = EndPoint::of(model);
        let map = Self::regularisation(model, &end);
        let balance = &model.balance;
        let affine = balance.kappa == 0.0 && balance.rate_dependence.is_none();
        if let Some(inertia) = model.inertia {
            return Self::solve_inertial(model, inertia, end, map, options);
        }
        let method = match options.method {
            Method::Auto if affine => Method::ClosedForm,
            Method::Auto => Method::Quadrature,
            Method::Rosenbrock => {
                return Err(SolveError::MethodNotApplicable {
                    method: "rosenbrock",
                    reason: "it integrates the inertial balance: set [balance] inertia = true",
                });
            }
            Method::ClosedForm if !affine => {
                return Err(SolveError::MethodNotApplicable {
                    method: "closed_form",
                    reason: "the head is not affine in the height (it is only when mu = 0 or mu K_w = q B)",
                });
            }
            other => other,
        };
        let tolerance = options.tolerance;
        let solution = match (end.outcome, method) {
            (Outcome::NoFlow | Outcome::Blocked, _) => Solution::Still,
            (_, Method::ClosedForm) => Solution::Affine(affine::Affine::new(
                balance.one_minus_q,
                balance.load_head,
                model.initial_height,
                map.time_scale,
            )),
            (_, Method::Quadrature | Method::Auto | Method::Rosenbrock) => {
                Solution::Quadrature(Box::new(quadrature::Quadrature::solve(map, tolerance)?))
            }
            (_, Method::Regularised) => {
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
                    &event,
                )?;
                Solution::Stepped {
                    integration,
                    variable: SteppedVariable::Regularised(Box::new(map)),
                }
            }
            (_, Method::FixedStep | Method::DormandPrince) => {
                let m0 = model.initial_mass();
                let m_end = model.mass_at_height(end.height);
                let event = Event::falls_to(Self::classic_event_mass(model, &end, &map));
                let rate = |m: f64| -model.flow_rate(m);
                let drain_time = (m0 - m_end) / model.flow_rate(m0);
                let integration = if method == Method::FixedStep {
                    let steps = 4.0 * tolerance.powf(-0.25).ceil();
                    stepping::fixed_rk4(rate, m0, drain_time / steps, &event)?
                } else {
                    stepping::dormand_prince(
                        rate,
                        m0,
                        |y0, y1, e| ErrorNorm::Mixed { scale: m0 }.ratio(tolerance, y0, y1, e),
                        1e-3 * drain_time,
                        &event,
                    )?
                };
                Solution::Stepped {
                    integration,
                    variable: SteppedVariable::Mass,
                }
            }
        };
        Ok(Self {
            model: *model,
            end,
            map,
            method,
            solution,
        })
    }

    /// The inertial balance (model notes §7) with `rosenbrock` (default) or `dormand_prince`.
    fn solve_inertial(
        model: &Model,
        inertia: crate::inertia::Inertia,
        quasi_static_end: EndPoint,
        map: Regularisation,
        options: SolverOptions,
    ) -> Result<Self, SolveError> {
        let method = match options.method {
            Method::Auto | Method::Rosenbrock => Method::Rosenbrock,
            Method::DormandPrince => Method::DormandPrince,
            other => {
                return Err(SolveError::MethodNotApplicable {
                    method: other.name(),
                    reason: "the inertial balance is integrated by rosenbrock or dormand_prince",
                });
            }
        };
        let (end, solution) = match quasi_static_end.outcome {
            Outcome::NoFlow | Outcome::Blocked => (quasi_static_end, Solution::Still),
            _ => {
                let inertial = InertialSolution::solve(
                    model,
                    inertia,
                    &quasi_static_end,
                    method,
                    options.tolerance,
                )?;
                (inertial.end(), Solution::Inertial(Box::new(inertial)))
            }
        };
        Ok(Self {
            model: *model,
            end,
            map,
            method,
            solution,
        })
    }

    /// The largest flow rate of an inertial discharge (kg/s); `None` for the quasi-static balance.
    pub fn peak_flow_rate(&self) -> Option<f64> {
        match &self.solution {
            Solution::Inertial(inertial) => Some(inertial.peak_flow_rate()),
            _ => None,
        }
    }

    /// When an inertial discharge first reaches 99 % of the quasi-static Q (s); `None` for the
    /// quasi-static balance.
    pub fn startup_time(&self) -> Option<f64> {
        match &self.solution {
            Solution::Inertial(inertial) => Some(inertial.startup_time()),
            _ => None,
        }
    }

    /// Where the classic methods on dM/dt = -Q(M) stop (kg): at a square-root end point, which
    /// they approach but never cross, 1e-12 M0 above the end mass; elsewhere the end mass.
    fn classic_event_mass(model: &Model, end: &EndPoint, map: &Regularisation) -> f64 {
        let tangential = match map.variable {
            Variable::SquareRoot => map.origin == end.height,
            Variable::LogarithmAbove => true,
            Variable::Height | Variable::Logarithm => false,
        };
        let above = if tangential {
            CLASSIC_EVENT_FRACTION * model.initial_mass()
        } else {
            0.0
        };
        model.mass_at_height(end.height) + above
    }

    /// The mass at which the classic methods (`fixed_step`, `dormand_prince`) stop (kg); the time
    /// from there to the end is the error floor they cannot go below.
    pub fn classic_stop_mass(&self) -> f64 {
        Self::classic_event_mass(&self.model, &self.end, &self.map)
    }

    /// The regularising variable for this end point (model notes §6).
    fn regularisation(model: &Model, end: &EndPoint) -> Regularisation {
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
        Regularisation {
            variable,
            balance: *balance,
            expansion,
            offset: balance.head(origin) - expansion.value,
            origin,
            initial_height: model.initial_height,
            end_height: end.height,
            time_scale: model.bulk_density * model.silo_area / balance.flow_scale,
        }
    }

    /// Under a load that leaves beta(0) > 0 small, the root z_r < 0 of beta's continuation below
    /// the base, within one decay length 1/b and one fill height of it (docs/model.md §6): the
    /// variable z = z_r + s^2 then removes the near-singularity 1/sqrt(z - z_r) that a vanishing
    /// load leaves at the base. `None` when beta does not rise from below zero there.
    fn virtual_root(balance: &crate::Balance, initial_height: f64) -> Option<f64> {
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
        for _ in 0..crate::bracket::MAX_ITERATIONS {
            if depth > reach {
                return None;
            }
            if balance.head(-depth) <= 0.0 {
                let root = crate::bracket::solve(
                    |z| (balance.head(z), balance.head_slope(z)),
                    -depth,
                    0.0,
                );
                return (root < 0.0).then_some(root);
            }
            depth *= 2.0;
        }
        None
    }

    /// The end point of this discharge.
    pub fn end(&self) -> EndPoint {
        self.end
    }

    /// The model this discharge was solved for.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The method used (`auto` resolved).
    pub fn method(&self) -> Method {
        self.method
    }

    /// Time to empty, to the arrest, or (asymptotic) to 1e-9 M0 (s); 0 if nothing flows. For the
    /// classic methods, the time of their event just above the end mass.
    pub fn discharge_time(&self) -> f64 {
        match &self.solution {
            Solution::Still => 0.0,
            Solution::Affine(a) => a.discharge_time(),
            Solution::Quadrature(q) => q.discharge_time(),
            Solution::Stepped { integration, .. } => integration.end_time(),
            Solution::Inertial(inertial) => inertial.discharge_time(),
        }
    }

    /// The mass left when the discharge ends (kg).
    pub fn residual_mass(&self) -> f64 {
        self.model.mass_at_height(self.end.height)
    }

    /// Evaluations of the flow rate made by the solve.
    pub fn evaluations(&self) -> usize {
        match &self.solution {
            Solution::Still | Solution::Affine(_) => 0,
            Solution::Quadrature(q) => q.evaluations(),
            Solution::Stepped { integration, .. } => integration.evaluations(),
            Solution::Inertial(inertial) => inertial.evaluations(),
        }
    }

    /// The column height at time `time` (m): z0 before the start, z_end after the end.
    pub fn height_at(&self, time: f64) -> f64 {
        if time <= 0.0 {
            return self.model.initial_height;
        }
        if time >= self.discharge_time() {
            return if self.solution == Solution::Still {
                self.model.initial_height
            } else {
                self.end.height
            };
        }
        match &self.solution {
            Solution::Still => self.model.initial_height,
            Solution::Inertial(inertial) => self.model.height_of_mass(inertial.state_at(time).0),
            Solution::Affine(a) => a.height_at(time),
            Solution::Quadrature(q) => q.height_at(time),
            Solution::Stepped {
                integration,
                variable,
            } => {
                let y = integration.value_at(time);
                match variable {
                    SteppedVariable::Mass => self.model.height_of_mass(y).max(self.end.height),
                    SteppedVariable::Regularised(map) => map.height(y),
                }
            }
        }
    }

    /// M(t), the mass in the silo at time `time` (kg).
    pub fn mass_at(&self, time: f64) -> f64 {
        self.model.mass_at_height(self.height_at(time))
    }

    /// Q at time `time` (kg/s): the quasi-static flow rate at M(t), and 0 once the discharge has
    /// ended (the asymptotic decay excepted, which never ends).
    pub fn flow_rate_at(&self, time: f64) -> f64 {
        let ended = time >= self.discharge_time() && self.end.outcome != Outcome::Asymptotic;
        if self.solution == Solution::Still || ended {
            return 0.0;
        }
        if let Solution::Inertial(inertial) = &self.solution {
            return if time <= 0.0 {
                0.0
            } else {
                inertial.state_at(time).1
            };
        }
        let z = self.height_at(time);
        self.model.balance.flow_rate_at(z, self.map.head(z))
    }

    /// The time at which the mass has fallen to `mass` (s): 0 at or above M0, the discharge time
    /// at or below the residual mass.
    pub fn time_to_reach(&self, mass: f64) -> f64 {
        let z = self.model.height_of_mass(mass);
        if z >= self.model.initial_height {
            return 0.0;
        }
        if z <= self.end.height {
            return self.discharge_time();
        }
        match &self.solution {
            Solution::Still => 0.0,
            Solution::Inertial(inertial) => inertial.time_to_reach(mass),
            Solution::Affine(a) => a.time_at(z),
            Solution::Quadrature(q) => q.time_at(z),
            Solution::Stepped {
                integration,
                variable,
            } => match variable {
                SteppedVariable::Mass => integration.first_crossing(|y| y - mass, |_, dy| dy),
                SteppedVariable::Regularised(map) => {
                    let target = map.variable_at(z);
                    if map.increases() {
                        integration.first_crossing(|y| target - y, |_, dy| -dy)
                    } else {
                        integration.first_crossing(|y| y - target, |_, dy| dy)
                    }
                }
            },
        }
    }
}
