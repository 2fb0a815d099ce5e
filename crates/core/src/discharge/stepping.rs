//! Explicit time stepping for the scalar discharge equation, with dense output and an event.
//!
//! Two integrators: classic fixed-step RK4 and adaptive Dormand-Prince 5(4) (Dormand & Prince
//! 1980; dense output of Hairer, Norsett & Wanner, *Solving ODEs I*, Sec. II.6). Both stop at the
//! first step that crosses `event` and locate the crossing on the step's dense output, so no output
//! lies past the end.

use crate::{SolveError, bracket};

/// Steps one integration may take before it gives up.
pub const MAX_STEPS: usize = 2_000_000;

/// One step's continuous extension: y(t0 + theta h) = r1 + theta (r2 + (1 - theta)(r3 + theta (r4
/// + (1 - theta) r5))), Hairer's form; RK4 uses it with r5 = 0 (cubic Hermite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseStep {
    t0: f64,
    h: f64,
    r: [f64; 5],
}

impl DenseStep {
    fn value(&self, theta: f64) -> f64 {
        let [r1, r2, r3, r4, r5] = self.r;
        let one = 1.0 - theta;
        r1 + theta * (r2 + one * (r3 + theta * (r4 + one * r5)))
    }

    /// d/dtheta of [`Self::value`].
    fn slope(&self, theta: f64) -> f64 {
        let [_, r2, r3, r4, r5] = self.r;
        let one = 1.0 - theta;
        r2 + (1.0 - 2.0 * theta) * r3
            + theta * (2.0 - 3.0 * theta) * r4
            + 2.0 * theta * one * (1.0 - 2.0 * theta) * r5
    }

    /// Cubic Hermite extension from the end values and slopes of a step.
    fn hermite(t0: f64, h: f64, y0: f64, y1: f64, f0: f64, f1: f64) -> Self {
        let ydiff = y1 - y0;
        let bspl = h * f0 - ydiff;
        Self {
            t0,
            h,
            r: [y0, ydiff, bspl, ydiff - h * f1 - bspl, 0.0],
        }
    }
}

/// Where the integration stops: the first time y reaches `target` going `down` (or up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// The value of y that ends the integration.
    pub target: f64,
    /// True if y decreases towards the target.
    pub down: bool,
}

impl Event {
    fn crossed(&self, y: f64) -> bool {
        if self.down {
            y <= self.target
        } else {
            y >= self.target
        }
    }
}

/// A finished integration: dense output up to the event time.
#[derive(Debug, Clone, PartialEq)]
pub struct Integration {
    steps: Vec<DenseStep>,
    end_time: f64,
    evaluations: usize,
}

impl Integration {
    /// The event time (s).
    pub fn end_time(&self) -> f64 {
        self.end_time
    }

    /// Right-hand-side evaluations made.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// y at `time` in [0, end_time].
    pub fn value_at(&self, time: f64) -> f64 {
        let i = self
            .steps
            .partition_point(|s| s.t0 <= time)
            .saturating_sub(1);
        let step = &self.steps[i];
        step.value(((time - step.t0) / step.h).clamp(0.0, 1.0))
    }

    /// The first time at which y reaches `y`, for y between the initial value and the event's.
    pub fn time_of(&self, y: f64, down: bool) -> f64 {
        let reached = |value: f64| if down { value <= y } else { value >= y };
        let i = self
            .steps
            .partition_point(|s| !reached(s.value(1.0)))
            .min(self.steps.len() - 1);
        let step = &self.steps[i];
        let sign = if down { -1.0 } else { 1.0 };
        let theta = bracket::solve(
            |th| (sign * (step.value(th) - y), sign * step.slope(th)),
            0.0,
            1.0,
        );
        (step.t0 + theta * step.h).min(self.end_time)
    }

    /// Close the integration on `step`, whose end crosses `event`.
    fn finish(
        mut steps: Vec<DenseStep>,
        step: DenseStep,
        event: Event,
        evaluations: usize,
    ) -> Self {
        let sign = if event.down { -1.0 } else { 1.0 };
        let theta = bracket::solve(
            |th| {
                (
                    sign * (step.value(th) - event.target),
                    sign * step.slope(th),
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

/// Classic RK4 with fixed step `h` from y(0) = `y0` until `event`.
pub fn fixed_rk4<F: FnMut(f64) -> f64>(
    mut f: F,
    y0: f64,
    h: f64,
    event: Event,
) -> Result<Integration, SolveError> {
    let mut steps = Vec::new();
    let (mut t, mut y) = (0.0, y0);
    let mut f0 = f(y);
    let mut evaluations = 1;
    for _ in 0..MAX_STEPS {
        let k2 = f(y + 0.5 * h * f0);
        let k3 = f(y + 0.5 * h * k2);
        let k4 = f(y + h * k3);
        let y1 = y + h / 6.0 * (f0 + 2.0 * k2 + 2.0 * k3 + k4);
        let f1 = f(y1);
        evaluations += 4;
        let step = DenseStep::hermite(t, h, y, y1, f0, f1);
        if event.crossed(y1) {
            return Ok(Integration::finish(steps, step, event, evaluations));
        }
        steps.push(step);
        (t, y, f0) = (t + h, y1, f1);
    }
    Err(SolveError::StepLimit {
        method: "fixed_step",
        steps: MAX_STEPS,
        time: t,
    })
}

// Dormand-Prince 5(4) coefficients (the equation is autonomous, so the nodes c_i are not needed).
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

fn dot<const N: usize>(a: &[f64; N], k: &[f64]) -> f64 {
    a.iter().zip(k).map(|(a, k)| a * k).sum()
}

/// How a step's local error is measured against the tolerance.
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

/// Adaptive Dormand-Prince 5(4) from y(0) = `y0` until `event`, with the local error per step
/// bounded by `tolerance` in the `norm`, initial step `h0`.
pub fn dormand_prince<F: FnMut(f64) -> f64>(
    mut f: F,
    y0: f64,
    tolerance: f64,
    norm: ErrorNorm,
    h0: f64,
    event: Event,
) -> Result<Integration, SolveError> {
    let mut steps = Vec::new();
    let (mut t, mut y, mut h) = (0.0, y0, h0);
    let mut k = [0.0; 7];
    k[0] = f(y);
    let mut evaluations = 1;
    for _ in 0..MAX_STEPS {
        k[1] = f(y + h * dot(&A2, &k));
        k[2] = f(y + h * dot(&A3, &k));
        k[3] = f(y + h * dot(&A4, &k));
        k[4] = f(y + h * dot(&A5, &k));
        k[5] = f(y + h * dot(&A6, &k));
        let y1 = y + h * dot(&B, &k);
        k[6] = f(y1);
        evaluations += 6;
        let allowed = match norm {
            ErrorNorm::Mixed { scale } => tolerance * (scale + y.abs().max(y1.abs())),
            ErrorNorm::PerStep => tolerance * (y1 - y).abs(),
        };
        let error = (h * dot(&E, &k)).abs() / allowed;
        if error <= 1.0 {
            if y1 == y && k[0] != 0.0 {
                // A spurious fixed point of the discrete map: the stages straddle a kink of the
                // right-hand side (Q = 0 past the end) and their weighted sum cancels.
                return Err(SolveError::StepLimit {
                    method: "dormand_prince",
                    steps: steps.len(),
                    time: t,
                });
            }
            let ydiff = y1 - y;
            let bspl = h * k[0] - ydiff;
            let step = DenseStep {
                t0: t,
                h,
                r: [y, ydiff, bspl, ydiff - h * k[6] - bspl, h * dot(&D, &k)],
            };
            if event.crossed(y1) {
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
            return Err(SolveError::StepLimit {
                method: "dormand_prince",
                steps: steps.len(),
                time: t,
            });
        }
    }
    Err(SolveError::StepLimit {
        method: "dormand_prince",
        steps: MAX_STEPS,
        time: t,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dormand_prince_solves_exponential_decay_and_locates_the_event() {
        // y' = -y, y(0) = 1: the event y = 1/e is at t = 1.
        let run = dormand_prince(
            |y| -y,
            1.0,
            1e-10,
            ErrorNorm::Mixed { scale: 0.0 },
            0.01,
            Event {
                target: (-1f64).exp(),
                down: true,
            },
        )
        .unwrap();
        assert!((run.end_time() - 1.0).abs() < 1e-8);
        assert!((run.value_at(0.5) - (-0.5f64).exp()).abs() < 1e-9);
        assert!((run.time_of((-0.25f64).exp(), true) - 0.25).abs() < 1e-8);
    }

    #[test]
    fn per_step_norm_bounds_the_global_error() {
        // y' = -1 - y^2 from y(0) = 1: y = tan(pi/4 - t), which reaches 0 at t = pi/4.
        let run = dormand_prince(
            |y| -1.0 - y * y,
            1.0,
            1e-10,
            ErrorNorm::PerStep,
            0.01,
            Event {
                target: 0.0,
                down: true,
            },
        )
        .unwrap();
        assert!((run.end_time() - std::f64::consts::FRAC_PI_4).abs() < 1e-10);
        assert!((run.value_at(0.3) - (std::f64::consts::FRAC_PI_4 - 0.3).tan()).abs() < 1e-10);
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        let error = |h: f64| {
            let run = fixed_rk4(
                |y| -y,
                1.0,
                h,
                Event {
                    target: (-1f64).exp(),
                    down: true,
                },
            )
            .unwrap();
            (run.end_time() - 1.0).abs()
        };
        let ratio = error(0.02) / error(0.01);
        assert!((ratio.log2() - 4.0).abs() < 0.3, "order {}", ratio.log2());
    }
}
