//! The inertial discharge integrated in time (docs/model.md §7): start-up from rest, relaxation
//! onto the slow manifold, and the end, with the stiff two-state balance of [`crate::inertia`].
//!
//! Used where the closed form of [`super::squared_flow`] does not apply (a rate-dependent
//! friction, an arrest, a very wide orifice) and for comparison (`rosenbrock`,
//! `dormand_prince`). The integration stops where Q returns to 0 with the grains held (an arrest)
//! or at 1e-9 M0. From there to the base the squared flow rate Y = Q^2 is affine in the mass to
//! O(M/M0), between Y_s at the stop and Y(0) = Y_s (Q_qs(0)/Q_qs(M_s))^2 (on the slow manifold
//! Q/Q_qs is constant to that order; Y(0) = 0 without a load), so sqrt(Y) falls linearly in time
//! and the tail is closed-form, T_tail = 2 M_s/(Q_s + sqrt(Y(0))) (docs/model.md §7): its
//! relative error is O(1e-9) of a tail that is itself about 3e-5 of the discharge.

use nalgebra::Vector2;

use super::Trajectory;
use super::inertial_system::InertialSystem;
use crate::inertia::Inertia;
use crate::ode::Evaluations;
use crate::ode::radau::{self, Controls};
use crate::ode::stepping::{self, DenseStep, Event, Integration};
use crate::{ASYMPTOTIC_RESIDUAL_FRACTION, EndPoint, Method, Model, Outcome, SolveError, bracket};

/// The local error bound per step as a fraction of the tolerance: local errors accumulate over
/// the steps, and this keeps the global errors of T within the tolerance on the inertial
/// references (`tests/inertia.rs`).
pub const INERTIAL_LOCAL_FRACTION: f64 = 0.03;

/// Radau's local error bound is this factor times tolerance^(2/3): its error estimate is of
/// order 3 for a method of order 5, so a bound proportional to the tolerance would be far too
/// strict (Hairer & Wanner's code makes the same transformation with the factor 0.1); the
/// factor keeps the global errors of T within the tolerance on the inertial references.
pub const RADAU_LOCAL_FACTOR: f64 = 0.1;

/// Start-up ends when Q first reaches this fraction of the quasi-static Q(M).
pub use super::squared_flow::STARTUP_FRACTION;

/// The closed-form end of an emptying discharge below the stop mass: Y = Q^2 affine in M.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tail {
    /// When the integration stopped (s).
    start: f64,
    /// M there (kg).
    mass: f64,
    /// Q there (kg/s).
    flow_rate: f64,
    /// sqrt(Y(0)), the flow rate as the base empties (kg/s).
    final_flow_rate: f64,
    /// Its duration (s).
    duration: f64,
}

impl Tail {
    /// (M, Q) at `time` after the stop: Q falls linearly in time from Q_s to sqrt(Y(0)).
    fn state_at(&self, time: f64) -> (f64, f64) {
        let remaining = (self.start + self.duration - time).clamp(0.0, self.duration);
        let fraction = remaining / self.duration;
        let q = self.final_flow_rate + (self.flow_rate - self.final_flow_rate) * fraction;
        // M = M_s (Y - Y(0))/(Y_s - Y(0)), written without subtraction of nearly equal terms.
        let mass = self.mass * fraction * (q + self.final_flow_rate)
            / (self.flow_rate + self.final_flow_rate);
        (mass, q)
    }

    /// The time after the stop at which the mass is `mass` < M_s (s).
    fn time_to_reach(&self, mass: f64) -> f64 {
        let (q_s, q_e) = (self.flow_rate, self.final_flow_rate);
        // Y(M) = q_e^2 + (q_s^2 - q_e^2) M/M_s, and Q falls linearly in time at Y'/2, so that
        // t - t_s = 2 (Q_s - Q)/Y' = 2 (M_s - M)/(Q_s + Q).
        let q = (q_e * q_e + (q_s - q_e) * (q_s + q_e) * (mass / self.mass)).sqrt();
        self.start + 2.0 * (self.mass - mass) / (q_s + q)
    }
}

/// Q at the base reached from (M, Q) on the slow manifold, where Q/Q_qs(M) is constant to
/// O(M/M0) (docs/model.md §7): Q Q_qs(0)/Q_qs(M); `None` where the quasi-static balance does not
/// flow at M (a heavy overweight drives the flow off the manifold).
fn slow_manifold_end_rate(model: &Model, mass: f64, q: f64) -> Option<f64> {
    let quasi_static = model.flow_rate(mass);
    (quasi_static > 0.0).then(|| q * model.flow_rate(0.0) / quasi_static)
}

/// Where an integration stops when Q has not returned to 0.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stop {
    /// At 1e-9 M0, to finish with the closed-form tail.
    Emptied,
    /// At the asymptotic end mass (q = 1).
    Asymptotic,
    /// Within 1e-9 (M0 - M*) of the static arrest M* (kg), approached without overshoot.
    Approached(f64),
}

/// A solved inertial discharge by time integration.
#[derive(Debug, Clone)]
pub struct InertialIntegration {
    integration: Integration<Vector2<f64>>,
    tail: Option<Tail>,
    end: EndPoint,
    duration: f64,
    peak_flow_rate: f64,
    startup_time: f64,
    evaluations: Evaluations,
    /// C = rho_b A_s (kg/m).
    column: f64,
    /// For Radau: full-order states at any time (its dense output is of third order).
    refiner: Option<Refiner>,
}

/// Radau's error scale, and its full-order states at any time: sub-steps from the start of
/// the step that holds the time (the dense output reproduces a step's start exactly).
#[derive(Debug, Clone)]
struct Refiner {
    model: Model,
    inertia: Inertia,
    /// The local error bound, relative.
    local: f64,
    /// The mass where the integration stops (kg).
    stop_mass: f64,
    /// Q(M0) (kg/s).
    q_scale: f64,
}

/// Sub-steps of a refined state: each has (1/4)^6 of the step's own error.
const REFINING_STEPS: u32 = 4;

impl Refiner {
    /// The error scale of state `y`: relative, with the balance's own noise of Q added.
    fn scale(&self, noise: &InertialSystem, y: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(
            self.local * y[0].abs().max(self.stop_mass),
            self.local * (y[1].abs() + 1e-3 * self.q_scale) + noise.flow_noise(y),
        )
    }

    /// The state at `time` on `integration`, to the method's full order.
    fn state(&self, integration: &Integration<Vector2<f64>>, time: f64) -> Option<Vector2<f64>> {
        let steps = integration.steps();
        let i = steps
            .partition_point(|s| s.start() <= time)
            .checked_sub(1)?;
        let step = &steps[i];
        let mut y = step.value(0.0);
        let h = (time - step.start()) / f64::from(REFINING_STEPS);
        if h <= 0.0 {
            return Some(y);
        }
        let mut system = InertialSystem::new(&self.model, self.inertia);
        for _ in 0..REFINING_STEPS {
            // Newton to well below the local error bound: this value is an output, not a step.
            let scale = self.scale(&system, y) * 1e-3;
            y = radau::single_step(&mut system, y, h, scale)?;
        }
        Some(y)
    }
}

impl InertialIntegration {
    /// Integrate the inertial balance of `model` from rest with `method` (`radau`, `rosenbrock`
    /// or the explicit `dormand_prince`) to `tolerance` in at most `max_steps` steps;
    /// `quasi_static_end` is the quasi-static end point.
    pub fn solve(
        model: &Model,
        inertia: Inertia,
        quasi_static_end: &EndPoint,
        method: Method,
        tolerance: f64,
        max_steps: usize,
    ) -> Result<Self, SolveError> {
        let m0 = model.initial_flowing_mass();
        let q_scale = model.flow_rate(m0);
        let mut system = InertialSystem::new(model, inertia);
        let (stop_mass, stop) = Self::stop(model, quasi_static_end);
        let refiner = Refiner {
            model: model.clone(),
            inertia,
            local: RADAU_LOCAL_FACTOR * tolerance.powf(2.0 / 3.0),
            stop_mass,
            q_scale,
        };
        let integration =
            Self::integrate(&mut system, &refiner, method, (tolerance, max_steps), stop)?;
        let event_time = integration.end_time();
        let (outcome, residual, tail) = Self::ending(&refiner, &mut system, &integration, stop);
        let duration = event_time + tail.map_or(0.0, |t| t.duration);
        let tail_peak = tail.map_or(0.0, |t| t.flow_rate.max(t.final_flow_rate));
        let (startup_time, peak_flow_rate) =
            Self::events(&refiner, &mut system, &integration, method == Method::Radau);
        // The system saw every call (the integrator's and the events'); the integrator alone
        // knows its factorisations.
        let evaluations = Evaluations {
            factorisations: integration.evaluations().factorisations,
            ..system.evaluations
        };
        Ok(Self {
            integration,
            tail,
            end: EndPoint {
                outcome,
                height: model.height_of_mass(residual),
            },
            duration,
            peak_flow_rate: peak_flow_rate.max(tail_peak),
            startup_time,
            evaluations,
            column: model.mass_per_height(),
            refiner: (method == Method::Radau).then_some(refiner),
        })
    }

    /// Where the integration stops, and why: near the empty base, on the asymptotic approach, or
    /// (under mu(I)) within 1e-9 (M0 - M*) of the static arrest M*.
    fn stop(model: &Model, quasi_static_end: &EndPoint) -> (f64, Stop) {
        let m0 = model.initial_flowing_mass();
        let resting = model.mass_at_height(quasi_static_end.height);
        match quasi_static_end.outcome {
            Outcome::Asymptotic => (resting, Stop::Asymptotic),
            // Under mu(I) the friction excess vanishes with Q, so the flow creeps onto the
            // static arrest M*, Q decaying exponentially (and, once Q is small enough for the
            // outflow term to fade, perhaps oscillating by amounts below any tolerance): stop
            // within 1e-9 (M0 - M*) of it, as the quasi-static balance does.
            Outcome::Arrested if model.balance.rate_dependence.is_some() => (
                resting + ASYMPTOTIC_RESIDUAL_FRACTION * (m0 - resting),
                Stop::Approached(resting),
            ),
            _ => (ASYMPTOTIC_RESIDUAL_FRACTION * m0, Stop::Emptied),
        }
    }

    /// Integrate from rest until the mass reaches the stop mass or Q returns to 0.
    fn integrate(
        system: &mut InertialSystem,
        refiner: &Refiner,
        method: Method,
        (tolerance, max_steps): (f64, usize),
        stop: Stop,
    ) -> Result<Integration<Vector2<f64>>, SolveError> {
        let model = &refiner.model;
        let (stop_mass, q_scale) = (refiner.stop_mass, refiner.q_scale);
        let m0 = model.initial_flowing_mass();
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
        let y0 = Vector2::new(m0, 0.0);
        // The first step resolves the start-up: a fraction of the shortest of the relaxation time
        // at M0, the quasi-static drain time and the time to drain at the initial acceleration
        // (a heavy overweight drains the silo before the flow relaxes).
        let ratio = model.orifice.density_ratio * model.orifice.area / model.silo_area;
        let tau = (m0 + model.overweight_mass) * ratio * ratio / q_scale;
        let acceleration = system.velocity(y0)[1];
        let h0 = 1e-3 * tau.min(m0 / q_scale).min((2.0 * m0 / acceleration).sqrt());
        if method == Method::Radau {
            // Mass errors relative to the mass left, so that the stop near the base is located
            // to the tolerance of the time left; no step drains more than a tenth of it (the
            // stiffness grows like 1/M without an overweight, and Newton keeps the Jacobian of
            // the step start).
            let noise = InertialSystem::new(model, refiner.inertia);
            let scale = |y: Vector2<f64>| refiner.scale(&noise, y);
            let max_step = move |y: Vector2<f64>| {
                if y[1] > 0.0 {
                    0.1 * y[0].max(stop_mass) / y[1]
                } else {
                    f64::INFINITY
                }
            };
            // Near the base the steps shrink with the time left, M/Q; once they reach the
            // resolution of t (a discharge of 1e12 s whose last seconds are a rush under a load,
            // or a free discharge of 1e11 s), the rest is left to the tail if its time is known to
            // the tolerance of T: on the slow manifold it lies between M/Q and M/Q(0), and the
            // tail's is within half of that; without a load (Q(0) = 0) the tail lasts 2 M/Q, all
            // of which must be below the tolerance of T (docs/model.md §7).
            let resolved_end = move |t: f64, y: Vector2<f64>| {
                let (mass, q) = (y[0], y[1]);
                stop == Stop::Emptied
                    && q > 0.0
                    && slow_manifold_end_rate(model, mass, q).is_some_and(|end| {
                        let uncertain = if end > 0.0 {
                            0.5 * mass * (1.0 / q - 1.0 / end).abs()
                        } else {
                            2.0 * mass / q
                        };
                        uncertain <= tolerance * t
                    })
            };
            let controls = Controls {
                scale: &scale,
                max_step: &max_step,
                initial_step: h0,
                max_steps,
                resolved_end: &resolved_end,
            };
            return radau::radau5(system, y0, &controls, &event)
                .map_err(|e| SolveError::from_ode(e, Method::Radau));
        }
        let local = INERTIAL_LOCAL_FRACTION * tolerance;
        let error_ratio = move |y0: Vector2<f64>, y1: Vector2<f64>, e: Vector2<f64>| {
            let mass = e[0].abs() / (local * (m0 + y0[0].abs().max(y1[0].abs())));
            let flow = e[1].abs() / (local * (q_scale + y0[1].abs().max(y1[1].abs())));
            mass.max(flow)
        };
        if method == Method::DormandPrince {
            stepping::dormand_prince(
                |y| system.velocity(y),
                y0,
                error_ratio,
                h0,
                max_steps,
                &event,
            )
            .map_err(|e| SolveError::from_ode(e, Method::DormandPrince))
        } else {
            stepping::rosenbrock(system, y0, error_ratio, h0, max_steps, &event)
                .map_err(|e| SolveError::from_ode(e, Method::Rosenbrock))
        }
    }

    /// How the integration ended: the outcome, the residual mass (kg) and, where the silo
    /// empties, the tail from the stop mass to the base.
    fn ending(
        refiner: &Refiner,
        system: &mut InertialSystem,
        integration: &Integration<Vector2<f64>>,
        stop: Stop,
    ) -> (Outcome, f64, Option<Tail>) {
        let model = &refiner.model;
        let (stop_mass, q_scale) = (refiner.stop_mass, refiner.q_scale);
        let m0 = model.initial_flowing_mass();
        let event_time = integration.end_time();
        let last = integration.value_at(event_time);
        if last[1] / q_scale <= (last[0] - stop_mass) / m0 {
            // Q returned to 0 with friction holding the grains: arrested where they stopped.
            return (Outcome::Arrested, last[0].max(0.0), None);
        }
        match stop {
            Stop::Asymptotic => (Outcome::Asymptotic, stop_mass, None),
            Stop::Approached(resting) => (Outcome::Arrested, resting, None),
            Stop::Emptied => {
                let (mass, q) = (last[0], last[1]);
                // On the slow manifold Q/Q_qs(M) is constant to O(M/M0) near the base, so that
                // Q(0) = Q_s Q_qs(0)/Q_qs(M_s): 0 without a load. Off it (a heavy overweight
                // drives the flow where the quasi-static balance would arrest), Y is affine in M
                // with dY/dM = -2 dQ/dt from the balance itself.
                let final_flow_rate = slow_manifold_end_rate(model, mass, q).unwrap_or_else(|| {
                    (q * q + 2.0 * system.velocity(last)[1] * mass)
                        .max(0.0)
                        .sqrt()
                });
                let tail = Tail {
                    start: event_time,
                    mass,
                    flow_rate: q,
                    final_flow_rate,
                    duration: 2.0 * mass / (q + final_flow_rate),
                };
                (Outcome::Emptied, 0.0, Some(tail))
            }
        }
    }

    /// The start-up time (s) and the peak flow rate (kg/s) from the dense output; after Radau,
    /// whose dense output is of third order, refined by full-order steps to both events.
    fn events(
        refiner: &Refiner,
        system: &mut InertialSystem,
        integration: &Integration<Vector2<f64>>,
        refine: bool,
    ) -> (f64, f64) {
        let model = &refiner.model;
        let column = model.mass_per_height();
        let event_time = integration.end_time();
        let startup_gap =
            |y: Vector2<f64>| STARTUP_FRACTION * model.flow_rate(y[0].max(0.0)) - y[1];
        let mut startup_time = integration.first_crossing(startup_gap, |y, dy| {
            STARTUP_FRACTION * model.flow_rate_slope(y[0].max(0.0) / column) / column * dy[0]
                - dy[1]
        });
        let (peak_time, mut peak_flow_rate) = peak(integration);
        if !refine {
            return (startup_time, peak_flow_rate);
        }
        if let Some(y) = refiner.state(integration, peak_time) {
            peak_flow_rate = y[1];
        }
        for _ in 0..4 {
            let Some(y) = refiner.state(integration, startup_time) else {
                break;
            };
            let rate = system.velocity(y);
            let slope =
                -STARTUP_FRACTION * model.flow_rate_slope(y[0] / column) / column * y[1] - rate[1];
            let step = startup_gap(y) / slope;
            if !step.is_finite() {
                break;
            }
            startup_time = (startup_time - step).clamp(0.0, event_time);
            if step.abs() <= 1e-15 * startup_time {
                break;
            }
        }
        (startup_time, peak_flow_rate)
    }

    /// How and where the inertial discharge ends.
    pub fn end(&self) -> EndPoint {
        self.end
    }

    /// (M, Q) at `time` in (0, T).
    pub fn state_at(&self, time: f64) -> (f64, f64) {
        let event_time = self.integration.end_time();
        match &self.tail {
            Some(tail) if time > event_time => tail.state_at(time),
            _ => {
                let time = time.min(event_time);
                let y = self
                    .refiner
                    .as_ref()
                    .and_then(|r| r.state(&self.integration, time))
                    .unwrap_or_else(|| self.integration.value_at(time));
                (y[0].max(0.0), y[1].max(0.0))
            }
        }
    }

    /// The first time the mass falls to `mass` (s), for masses the discharge passes: located on
    /// the dense output, then (Radau) refined by Newton on the full-order M(t), dM/dt = -Q.
    pub fn time_to_reach(&self, mass: f64) -> f64 {
        if let Some(tail) = self.tail.as_ref().filter(|t| mass < t.mass) {
            return tail.time_to_reach(mass);
        }
        let mut time = self
            .integration
            .first_crossing(|y| y[0] - mass, |_, dy| dy[0]);
        for _ in 0..3 {
            let Some(y) = self
                .refiner
                .as_ref()
                .and_then(|r| r.state(&self.integration, time))
            else {
                break;
            };
            if !(y[1] > 0.0) {
                break;
            }
            let step = (y[0] - mass) / y[1];
            time = (time + step).clamp(0.0, self.integration.end_time());
            if step.abs() <= 1e-15 * time {
                break;
            }
        }
        time
    }
}

impl Trajectory for InertialIntegration {
    fn duration(&self) -> f64 {
        self.duration
    }

    fn height_at(&self, time: f64) -> f64 {
        self.state_at(time).0 / self.column
    }

    fn time_at(&self, height: f64) -> f64 {
        self.time_to_reach(height * self.column)
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        self.state_at(time).1
    }

    fn evaluations(&self) -> Evaluations {
        self.evaluations
    }

    fn peak_flow_rate(&self) -> Option<f64> {
        Some(self.peak_flow_rate)
    }

    fn startup_time(&self) -> Option<f64> {
        Some(self.startup_time)
    }
}

/// The largest Q on the dense output and its time: at step ends, and inside a step where the
/// slope of Q turns from positive to negative (located on the step's polynomial).
fn peak(integration: &Integration<Vector2<f64>>) -> (f64, f64) {
    let end = integration.end_time();
    let mut best = (0.0, 0.0);
    let mut consider = |step: &DenseStep<Vector2<f64>>, theta: f64| {
        let q = step.value(theta)[1];
        if q > best.1 {
            best = (step.start() + theta * step.h(), q);
        }
    };
    for step in integration.steps() {
        let last = ((end - step.start()) / step.h()).clamp(0.0, 1.0);
        consider(step, 0.0);
        consider(step, last);
        let (rise, fall) = (step.slope(0.0)[1], step.slope(last)[1]);
        if rise > 0.0 && fall < 0.0 {
            let theta = bracket::solve_unsloped(|th| -step.slope(th)[1], 0.0, last);
            consider(step, theta);
        }
    }
    best
}
