//! Time stepping with dense output and an event, for the scalar discharge equation and the
//! two-state inertial balance alike.
//!
//! Three integrators: classic fixed-step RK4, adaptive Dormand-Prince 5(4) (Dormand & Prince 1980;
//! dense output of Hairer, Norsett & Wanner, *Solving ODEs I*, Sec. II.6), and, for stiff systems,
//! the L-stable Rosenbrock 2(3) pair of Shampine & Reichelt (*The MATLAB ODE suite*, 1997;
//! `ode23s`). Each stops at the first step across which its event function turns from positive to
//! not positive, and locates the crossing on the step's dense output, so no output lies past the
//! end.

use std::ops::{Add, Mul, Sub};

use super::{Evaluations, OdeError};
use crate::bracket;

/// A state the integrators can step: f64, or a nalgebra vector.
pub trait State: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<f64, Output = Self> {}

impl<T: Copy + Add<Output = T> + Sub<Output = T> + Mul<f64, Output = T>> State for T {}

/// One step's continuous extension in Hairer's form,
/// y(t0 + theta h) = r1 + theta (r2 + (1 - theta)(r3 + theta (r4 + (1 - theta) r5))).
/// RK4 uses it with r5 = 0 (cubic Hermite), ode23s with r4 = r5 = 0 (its quadratic extension).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseStep<T> {
    t0: f64,
    h: f64,
    r: [T; 5],
}

impl<T: State> DenseStep<T> {
    /// y at fraction `theta` of the step.
    pub fn value(&self, theta: f64) -> T {
        let [r1, r2, r3, r4, r5] = self.r;
        let one = 1.0 - theta;
        r1 + (r2 + (r3 + (r4 + r5 * one) * theta) * one) * theta
    }

    /// d/dtheta of [`Self::value`].
    pub fn slope(&self, theta: f64) -> T {
        let [_, r2, r3, r4, r5] = self.r;
        let one = 1.0 - theta;
        r2 + r3 * (1.0 - 2.0 * theta)
            + r4 * (theta * (2.0 - 3.0 * theta))
            + r5 * (2.0 * theta * one * (1.0 - 2.0 * theta))
    }

    /// A step on [t0, t0 + h] with the coefficients r1..r5 of Hairer's form.
    pub fn from_coefficients(t0: f64, h: f64, r: [T; 5]) -> Self {
        Self { t0, h, r }
    }

    /// The step size (s).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The start of the step (s).
    pub fn start(&self) -> f64 {
        self.t0
    }

    /// Cubic Hermite extension from the end values and slopes of a step.
    fn hermite(t0: f64, h: f64, y0: T, y1: T, f0: T, f1: T) -> Self {
        let ydiff = y1 - y0;
        let bspl = f0 * h - ydiff;
        Self {
            t0,
            h,
            r: [y0, ydiff, bspl, ydiff - f1 * h - bspl, y0 * 0.0],
        }
    }
}

/// A finished integration: dense output up to the event time.
#[derive(Debug, Clone, PartialEq)]
pub struct Integration<T> {
    steps: Vec<DenseStep<T>>,
    end_time: f64,
    evaluations: Evaluations,
}

impl<T: State> Integration<T> {
    /// The event time (s).
    pub fn end_time(&self) -> f64 {
        self.end_time
    }

    /// The evaluations made, by kind.
    pub fn evaluations(&self) -> Evaluations {
        self.evaluations
    }

    /// The accepted steps.
    pub fn steps(&self) -> &[DenseStep<T>] {
        &self.steps
    }

    /// y at `time` in [0, end_time].
    pub fn value_at(&self, time: f64) -> T {
        let i = self
            .steps
            .partition_point(|s| s.t0 <= time)
            .saturating_sub(1);
        let step = &self.steps[i];
        step.value(((time - step.t0) / step.h).clamp(0.0, 1.0))
    }

    /// The first time at which `g(y)` turns from positive to not positive, with `slope(y, y')` its
    /// derivative along a step; the end time if it never does.
    pub fn first_crossing(&self, g: impl Fn(T) -> f64, slope: impl Fn(T, T) -> f64) -> f64 {
        match self.steps.iter().position(|s| g(s.value(1.0)) <= 0.0) {
            None => self.end_time,
            Some(i) => {
                let step = &self.steps[i];
                let theta = bracket::solve(
                    |th| (-g(step.value(th)), -slope(step.value(th), step.slope(th))),
                    0.0,
                    1.0,
                );
                (step.t0 + theta * step.h).min(self.end_time)
            }
        }
    }

    /// Close the integration at the end of its last step, `end_time`, with no event crossed.
    pub(super) fn ended(steps: Vec<DenseStep<T>>, end_time: f64, evaluations: Evaluations) -> Self {
        Self {
            steps,
            end_time,
            evaluations,
        }
    }

    /// Close the integration on `step`, across which `event` crosses zero.
    pub(super) fn finish(
        mut steps: Vec<DenseStep<T>>,
        step: DenseStep<T>,
        event: &Event<T>,
        evaluations: Evaluations,
    ) -> Self {
        let theta = bracket::solve(
            |th| {
                (
                    -(event.value)(step.value(th)),
                    -(event.slope)(step.value(th), step.slope(th)),
                )
            },
            0.0,
            1.0,
        );
        let end_time = step.t0 + theta * step.h;
        steps.push(step);
        Self {
            steps,
            end_time,
            evaluations,
        }
    }
}

impl Integration<f64> {
    /// y at `time` for a solution known to be monotone: the step's own dense output where it
    /// resolves the step (its end slopes within the Fritsch-Carlson region, alpha, beta in
    /// [0, 3], and its slope of one sign at nine points of the step) and lies between the step's
    /// ends; elsewhere the monotone cubic Hermite of
    /// Fritsch & Carlson (1980) through the step's ends, with its slopes limited. An
    /// under-resolved step of a loose tolerance then cannot make the mass rise.
    /// `bounds` are [`Self::monotone_bounds`].
    pub fn monotone_value_at(&self, time: f64, bounds: &[f64]) -> f64 {
        let i = self
            .steps
            .partition_point(|s| s.t0 <= time)
            .saturating_sub(1);
        let value = self.step_monotone_value(&self.steps[i], time);
        let decreasing = self.decreasing();
        match bounds.get(i) {
            Some(&bound) if decreasing => value.min(bound),
            Some(&bound) => value.max(bound),
            None => value,
        }
    }

    fn decreasing(&self) -> bool {
        let first = self.steps[0].value(0.0);
        self.steps.last().map_or(first, |s| s.value(1.0)) <= first
    }

    /// The running extremum of the step starts (the minimum for a falling solution): an explicit
    /// step across a kink of the right-hand side (Q = 0 past an arrest) can end on the wrong side
    /// of its start (negative weights), and bounding every step by it keeps the output monotone.
    pub fn monotone_bounds(&self) -> Vec<f64> {
        let decreasing = self.decreasing();
        let mut bound = self.steps[0].value(0.0);
        self.steps
            .iter()
            .map(|s| {
                let v = s.value(0.0);
                bound = if decreasing {
                    bound.min(v)
                } else {
                    bound.max(v)
                };
                bound
            })
            .collect()
    }

    /// The monotone value within one step (see [`Self::monotone_value_at`]).
    fn step_monotone_value(&self, step: &DenseStep<f64>, time: f64) -> f64 {
        let theta = ((time - step.t0) / step.h).clamp(0.0, 1.0);
        let (y0, y1) = (step.value(0.0), step.value(1.0));
        let change = y1 - y0;
        if change == 0.0 {
            return y0;
        }
        let (alpha, beta) = (step.slope(0.0) / change, step.slope(1.0) / change);
        let native = step.value(theta);
        let (lo, hi) = (y0.min(y1), y0.max(y1));
        let resolved = (0.0..=3.0).contains(&alpha)
            && (0.0..=3.0).contains(&beta)
            && (0..=8).all(|j| step.slope(f64::from(j) / 8.0) * change >= 0.0);
        if resolved && (lo..=hi).contains(&native) {
            return native;
        }
        let (mut a, mut b) = (alpha.max(0.0), beta.max(0.0));
        let norm = a.hypot(b);
        if norm > 3.0 {
            (a, b) = (3.0 * a / norm, 3.0 * b / norm);
        }
        let hermite = DenseStep::hermite(0.0, 1.0, y0, y1, change * a, change * b);
        hermite.value(theta).clamp(lo, hi)
    }
}

/// The end of an integration: the first time `value(y)` turns from positive to not positive;
/// `slope(y, dy/dtheta)` is its derivative along a step, for locating it.
pub struct Event<T> {
    /// The event function.
    pub value: Box<dyn Fn(T) -> f64>,
    /// Its derivative along the dense output: (y, dy/dtheta) -> d value/dtheta.
    pub slope: Box<dyn Fn(T, T) -> f64>,
}

impl Event<f64> {
    /// y reaching `target` from above.
    pub fn falls_to(target: f64) -> Self {
        Self {
            value: Box::new(move |y| y - target),
            slope: Box::new(|_, dy| dy),
        }
    }

    /// y reaching `target` from below.
    pub fn rises_to(target: f64) -> Self {
        Self {
            value: Box::new(move |y| target - y),
            slope: Box::new(|_, dy| -dy),
        }
    }
}

impl<T> Event<T> {
    pub(super) fn crossed(&self, before: T, after: T) -> bool {
        (self.value)(before) > 0.0 && (self.value)(after) <= 0.0
    }
}

/// Classic RK4 with fixed step `h` from y(0) = `y0` until `event`, in at most `max_steps` steps.
pub fn fixed_rk4<T: State, F: FnMut(T) -> T>(
    mut f: F,
    y0: T,
    h: f64,
    max_steps: usize,
    event: &Event<T>,
) -> Result<Integration<T>, OdeError> {
    let mut steps = Vec::new();
    let (mut t, mut y) = (0.0, y0);
    let mut f0 = f(y);
    let mut evaluations = Evaluations::rates(1);
    for _ in 0..max_steps {
        let k2 = f(y + f0 * (0.5 * h));
        let k3 = f(y + k2 * (0.5 * h));
        let k4 = f(y + k3 * h);
        let y1 = y + (f0 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        let f1 = f(y1);
        evaluations.rate += 4;
        let step = DenseStep::hermite(t, h, y, y1, f0, f1);
        if event.crossed(y, y1) {
            return Ok(Integration::finish(steps, step, event, evaluations));
        }
        steps.push(step);
        (t, y, f0) = (t + h, y1, f1);
    }
    Err(OdeError::StepLimit {
        steps: max_steps,
        time: t,
    })
}

// Dormand-Prince 5(4) coefficients (the equations are autonomous, so the nodes c_i are not needed).
const A2: [f64; 1] = [1.0 / 5.0];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [
    19372.0 / 6561.0,
    -25360.0 / 2187.0,
    64448.0 / 6561.0,
    -212.0 / 729.0,
];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// sum_i a_i k_i.
fn combine<T: State>(a: &[f64], k: &[T]) -> T {
    a.iter()
        .zip(k)
        .skip(1)
        .fold(k[0] * a[0], |sum, (a, k)| sum + *k * *a)
}

/// How a step's local error is measured against the tolerance, for scalar states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ErrorNorm {
    /// The classic mixed test: error <= tol (scale + |y|).
    Mixed {
        /// The absolute scale of y.
        scale: f64,
    },
    /// Error per unit step: error <= tol |y1 - y0|. For a monotone solution the local errors
    /// then add up to at most tol times the total change, in y and in time alike.
    PerStep,
}

impl ErrorNorm {
    /// The error ratio of a step from `y0` to `y1` with local error `error` (<= 1 accepts).
    pub fn ratio(self, tolerance: f64, y0: f64, y1: f64, error: f64) -> f64 {
        let allowed = match self {
            Self::Mixed { scale } => tolerance * (scale + y0.abs().max(y1.abs())),
            Self::PerStep => tolerance * (y1 - y0).abs(),
        };
        error.abs() / allowed
    }
}

/// Adaptive Dormand-Prince 5(4) from y(0) = `y0` until `event`, initial step `h0`, in at most
/// `max_steps` steps; `error_ratio(y0, y1, local_error)` <= 1 accepts a step.
pub fn dormand_prince<T: State, F: FnMut(T) -> T, R: Fn(T, T, T) -> f64>(
    mut f: F,
    y0: T,
    error_ratio: R,
    h0: f64,
    max_steps: usize,
    event: &Event<T>,
) -> Result<Integration<T>, OdeError> {
    let mut steps = Vec::new();
    let (mut t, mut y, mut h) = (0.0, y0, h0);
    let mut k = [y0 * 0.0; 7];
    k[0] = f(y);
    let mut evaluations = Evaluations::rates(1);
    for _ in 0..max_steps {
        k[1] = f(y + combine(&A2, &k) * h);
        k[2] = f(y + combine(&A3, &k) * h);
        k[3] = f(y + combine(&A4, &k) * h);
        k[4] = f(y + combine(&A5, &k) * h);
        k[5] = f(y + combine(&A6, &k) * h);
        let y1 = y + combine(&B, &k) * h;
        k[6] = f(y1);
        evaluations.rate += 6;
        let error = error_ratio(y, y1, combine(&E, &k) * h);
        if error <= 1.0 {
            let ydiff = y1 - y;
            if error_ratio(y, y1, ydiff) == 0.0 && error_ratio(y, y1, k[0]) != 0.0 {
                // A spurious fixed point of the discrete map: the stages straddle a kink of the
                // right-hand side (Q = 0 past the end) and their weighted sum cancels.
                return Err(OdeError::SpuriousFixedPoint { time: t });
            }
            let bspl = k[0] * h - ydiff;
            let step = DenseStep {
                t0: t,
                h,
                r: [y, ydiff, bspl, ydiff - k[6] * h - bspl, combine(&D, &k) * h],
            };
            if event.crossed(y, y1) {
                return Ok(Integration::finish(steps, step, event, evaluations));
            }
            steps.push(step);
            (t, y) = (t + h, y1);
            k[0] = k[6];
        }
        let factor = if error == 0.0 {
            5.0
        } else {
            (0.9 * error.powf(-0.2)).clamp(0.2, 5.0)
        };
        h *= factor;
        if h.is_nan() || h <= 1e-14 * t.abs().max(h0) {
            return Err(OdeError::StepSizeUnderflow { step: h, time: t });
        }
    }
    Err(OdeError::StepLimit {
        steps: max_steps,
        time: t,
    })
}

/// The right-hand side of a stiff system and the linear solves its implicit steps need.
pub trait StiffSystem<T> {
    /// dy/dt.
    fn rate(&mut self, y: T) -> T;
    /// Prepare `W = I - gamma h J(y)` for [`Self::solve`].
    fn factor(&mut self, y: T, gamma_h: f64) -> Result<(), OdeError>;
    /// W^-1 b with the last factorisation.
    fn solve(&self, b: T) -> T;
}

/// The L-stable Rosenbrock 2(3) pair of `ode23s` from y(0) = `y0` until `event`; `error_ratio`
/// and `max_steps` as for [`dormand_prince`]. Each step factors W = I - d h J once (d = 1/(2 + sqrt 2)).
pub fn rosenbrock<T: State, S: StiffSystem<T>, R: Fn(T, T, T) -> f64>(
    system: &mut S,
    y0: T,
    error_ratio: R,
    h0: f64,
    max_steps: usize,
    event: &Event<T>,
) -> Result<Integration<T>, OdeError> {
    let d = 1.0 / (2.0 + std::f64::consts::SQRT_2);
    let e32 = 6.0 + std::f64::consts::SQRT_2;
    let mut steps = Vec::new();
    let (mut t, mut y, mut h) = (0.0, y0, h0);
    let mut f0 = system.rate(y);
    let mut evaluations = Evaluations::rates(1);
    for _ in 0..max_steps {
        system.factor(y, d * h)?;
        let k1 = system.solve(f0);
        let f1 = system.rate(y + k1 * (0.5 * h));
        let k2 = system.solve(f1 - k1) + k1;
        let y1 = y + k2 * h;
        let f2 = system.rate(y1);
        let k3 = system.solve(f2 - (k2 - f1) * e32 - (k1 - f0) * 2.0);
        // W = I - d h J(y): one Jacobian and one factorisation a step.
        evaluations += Evaluations {
            rate: 2,
            jacobian: 1,
            factorisations: 1,
        };
        let error = error_ratio(y, y1, (k1 - k2 * 2.0 + k3) * (h / 6.0));
        if error <= 1.0 {
            let step = DenseStep {
                t0: t,
                h,
                r: [
                    y,
                    y1 - y,
                    (k1 - k2) * (h / (1.0 - 2.0 * d)),
                    y * 0.0,
                    y * 0.0,
                ],
            };
            if event.crossed(y, y1) {
                return Ok(Integration::finish(steps, step, event, evaluations));
            }
            steps.push(step);
            (t, y, f0) = (t + h, y1, f2);
        }
        let factor = if error == 0.0 {
            5.0
        } else {
            (0.8 * error.powf(-1.0 / 3.0)).clamp(0.2, 5.0)
        };
        h *= factor;
        if h.is_nan() || h <= 1e-14 * t.abs().max(h0) {
            return Err(OdeError::StepSizeUnderflow { step: h, time: t });
        }
    }
    Err(OdeError::StepLimit {
        steps: max_steps,
        time: t,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::DEFAULT_MAX_STEPS;

    fn mixed(tolerance: f64) -> impl Fn(f64, f64, f64) -> f64 {
        move |y0, y1, e| ErrorNorm::Mixed { scale: 0.0 }.ratio(tolerance, y0, y1, e)
    }

    #[test]
    fn dormand_prince_solves_exponential_decay_and_locates_the_event() {
        // y' = -y, y(0) = 1: the event y = 1/e is at t = 1.
        let run = dormand_prince(
            |y: f64| -y,
            1.0,
            mixed(1e-10),
            0.01,
            DEFAULT_MAX_STEPS,
            &Event::falls_to((-1f64).exp()),
        )
        .unwrap();
        assert!((run.end_time() - 1.0).abs() < 1e-8);
        assert!((run.value_at(0.5) - (-0.5f64).exp()).abs() < 1e-9);
        let t = run.first_crossing(|y| y - (-0.25f64).exp(), |_, dy| dy);
        assert!((t - 0.25).abs() < 1e-8);
    }

    #[test]
    fn per_step_norm_bounds_the_global_error() {
        // y' = -1 - y^2 from y(0) = 1: y = tan(pi/4 - t), which reaches 0 at t = pi/4.
        let norm = |y0, y1, e| ErrorNorm::PerStep.ratio(1e-10, y0, y1, e);
        let run = dormand_prince(
            |y: f64| -1.0 - y * y,
            1.0,
            norm,
            0.01,
            DEFAULT_MAX_STEPS,
            &Event::falls_to(0.0),
        )
        .unwrap();
        assert!((run.end_time() - std::f64::consts::FRAC_PI_4).abs() < 1e-10);
        assert!((run.value_at(0.3) - (std::f64::consts::FRAC_PI_4 - 0.3).tan()).abs() < 1e-10);
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        let error = |h: f64| {
            let event = Event::falls_to((-1f64).exp());
            let run = fixed_rk4(|y: f64| -y, 1.0, h, DEFAULT_MAX_STEPS, &event).unwrap();
            (run.end_time() - 1.0).abs()
        };
        let ratio = error(0.02) / error(0.01);
        assert!((ratio.log2() - 4.0).abs() < 0.3, "order {}", ratio.log2());
    }

    #[test]
    fn the_step_budget_stops_an_integration_where_it_runs_out() {
        // The event y = 1/e of y' = -y is at t = 1: 100 steps of 0.01, so 10 steps end at 0.1,
        // and 100 steps reach it.
        let event = Event::falls_to((-1f64).exp());
        match fixed_rk4(|y: f64| -y, 1.0, 0.01, 10, &event) {
            Err(OdeError::StepLimit { steps, time }) => {
                assert_eq!(steps, 10);
                assert!((time - 0.1).abs() < 1e-15, "{time}");
            }
            other => panic!("{other:?}"),
        }
        assert!(fixed_rk4(|y: f64| -y, 1.0, 0.01, 101, &event).is_ok());
        let adaptive = dormand_prince(|y: f64| -y, 1.0, mixed(1e-12), 1e-3, 3, &event);
        assert!(matches!(
            adaptive,
            Err(OdeError::StepLimit { steps: 3, .. })
        ));
    }

    /// y' = -lambda (y - cos t)... autonomous form: the stiff linear decay y' = -lambda y.
    struct Decay {
        lambda: f64,
        w: f64,
        /// The system's own count of its calls: (rates, factorisations).
        calls: (usize, usize),
    }

    impl StiffSystem<f64> for Decay {
        fn rate(&mut self, y: f64) -> f64 {
            self.calls.0 += 1;
            -self.lambda * y
        }
        fn factor(&mut self, _y: f64, gamma_h: f64) -> Result<(), OdeError> {
            self.calls.1 += 1;
            self.w = 1.0 + gamma_h * self.lambda;
            Ok(())
        }
        fn solve(&self, b: f64) -> f64 {
            b / self.w
        }
    }

    #[test]
    fn rosenbrock_is_stable_and_accurate_on_a_stiff_decay() {
        // lambda = 1e6: explicit methods need steps below 3e-6; the event y = e^-20 is at 2e-5.
        let mut system = Decay {
            lambda: 1e6,
            w: 1.0,
            calls: (0, 0),
        };
        let run = rosenbrock(
            &mut system,
            1.0,
            mixed(1e-6),
            1e-9,
            DEFAULT_MAX_STEPS,
            &Event::falls_to((-20f64).exp()),
        )
        .unwrap();
        assert!(
            (run.end_time() / 2e-5 - 1.0).abs() < 1e-4,
            "{}",
            run.end_time()
        );
        // The integration's counts by kind are the system's own: a Jacobian and a factorisation
        // for each step tried.
        let counted = run.evaluations();
        assert_eq!((counted.rate, counted.factorisations), system.calls);
        assert_eq!(counted.jacobian, counted.factorisations);
        assert!(counted.factorisations > 0);
        // And on a mild one it converges: local errors of 1e-9 over about 1e3 steps of a
        // second-order method leave the event time within 1e-6.
        let mut mild = Decay {
            lambda: 1.0,
            w: 1.0,
            calls: (0, 0),
        };
        let run = rosenbrock(
            &mut mild,
            1.0,
            mixed(1e-9),
            1e-3,
            DEFAULT_MAX_STEPS,
            &Event::falls_to((-1f64).exp()),
        )
        .unwrap();
        assert!((run.end_time() - 1.0).abs() < 1e-6, "{}", run.end_time());
    }
}
