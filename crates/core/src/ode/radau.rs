//! Radau IIA of order 5 (three stages) for the two-state inertial balance, with its collocation
//! polynomial as dense output and an event.
//!
//! The method and its controls follow Hairer & Wanner, *Solving ODEs II* (2nd ed.), Sec. IV.8:
//! stages Y_i = y0 + Z_i at c = ((4 - sqrt 6)/10, (4 + sqrt 6)/10, 1) with
//! Z = h (A (x) I) F(Y), solved by a simplified Newton iteration on the 6 x 6 matrix
//! I - h (A (x) J) (one LU per step: the system is small enough that Hairer's transformation to a
//! real and a complex 2 x 2 solve would save nothing); y1 = y0 + Z_3 (stiffly accurate, hence
//! L-stable). The error estimate is Hairer's: the embedded formula of order 3 with weight
//! gamma_0 = 3 + 3^(2/3) - 3^(1/3) on f(y0) (the real eigenvalue of A^-1) gives
//! err = (I - h gamma_0 J)^-1 (gamma_0 h f(y0) + e . Z) with
//! e = (gamma_0/3)(-13 - 7 sqrt 6, -13 + 7 sqrt 6, -1), and after a rejection f(y0) is replaced
//! by f(y0 + err), which keeps the estimate bounded for very stiff components. The dense output
//! is the cubic through (0, y0), (c_1, Y_1), (c_2, Y_2), (1, Y_3).

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use super::stepping::{DenseStep, Event, Integration};
use super::{Evaluations, OdeError};

const SQRT_6: f64 = 2.449_489_742_783_178;

/// The nodes c_i.
pub const NODES: [f64; 3] = [(4.0 - SQRT_6) / 10.0, (4.0 + SQRT_6) / 10.0, 1.0];

/// The Butcher matrix A of Radau IIA(5).
pub const A: [[f64; 3]; 3] = [
    [
        (88.0 - 7.0 * SQRT_6) / 360.0,
        (296.0 - 169.0 * SQRT_6) / 1800.0,
        (-2.0 + 3.0 * SQRT_6) / 225.0,
    ],
    [
        (296.0 + 169.0 * SQRT_6) / 1800.0,
        (88.0 + 7.0 * SQRT_6) / 360.0,
        (-2.0 - 3.0 * SQRT_6) / 225.0,
    ],
    [(16.0 - SQRT_6) / 36.0, (16.0 + SQRT_6) / 36.0, 1.0 / 9.0],
];

/// gamma_0 = 3 + 3^(2/3) - 3^(1/3), the real eigenvalue of A^-1.
pub const GAMMA_0: f64 = 3.637_834_252_744_496;

/// Newton iterations per step before the step is retried at half the size.
const NEWTON_ITERATIONS: usize = 7;

/// The right-hand side of a two-state system and its Jacobian.
pub trait ImplicitSystem {
    /// dy/dt.
    fn rate(&mut self, y: Vector2<f64>) -> Vector2<f64>;
    /// d(dy/dt)/dy.
    fn jacobian(&mut self, y: Vector2<f64>) -> Matrix2<f64>;
}

/// How a Radau integration is controlled.
pub struct Controls<'a> {
    /// The local error scale of each component at a state: a step is accepted when
    /// max_i |err_i|/scale_i <= 1.
    pub scale: &'a dyn Fn(Vector2<f64>) -> Vector2<f64>,
    /// The largest step allowed from a state (s); infinity for none.
    pub max_step: &'a dyn Fn(Vector2<f64>) -> f64,
    /// The first step (s).
    pub initial_step: f64,
    /// The step budget.
    pub max_steps: usize,
    /// Whether the integration may end at time t and state y when the step size has fallen to
    /// the resolution of t (what remains is then shorter than the caller's tolerance of it).
    pub resolved_end: &'a dyn Fn(f64, Vector2<f64>) -> bool,
}

fn weighted(z: &SVector<f64, 6>, scale: Vector2<f64>) -> f64 {
    (0..6).fold(0.0_f64, |m, i| m.max((z[i] / scale[i % 2]).abs()))
}

fn stage(z: &SVector<f64, 6>, i: usize) -> Vector2<f64> {
    Vector2::new(z[2 * i], z[2 * i + 1])
}

/// The collocation cubic as a [`DenseStep`]: p(theta) = y0 + theta (Y3 - y0)
/// + theta (1 - theta)(r3 + theta r4), with r3, r4 fixed by p(c_1) = Y_1 and p(c_2) = Y_2.
fn collocation(t0: f64, h: f64, y0: Vector2<f64>, z: &SVector<f64, 6>) -> DenseStep<Vector2<f64>> {
    let [c1, c2, _] = NODES;
    let z3 = stage(z, 2);
    let d = |i: usize, c: f64| (stage(z, i) - z3 * c) / (c * (1.0 - c));
    let (d1, d2) = (d(0, c1), d(1, c2));
    let r4 = (d2 - d1) / (c2 - c1);
    let r3 = d1 - r4 * c1;
    DenseStep::from_coefficients(t0, h, [y0, z3, r3, r4, Vector2::zeros()])
}

/// The LU factors of S^-1 (I - h (A (x) J)) S with S = diag(scale) per stage, or `None` if it
/// is singular. The equilibration matters: on the slow manifold of a stiff balance dQ/dt
/// depends on M through the huge -J_QQ dQ_qs/dM, and partial pivoting on the unscaled matrix
/// loses the mass increments in that entry's rounding.
fn newton_matrix(h: f64, jacobian: &Matrix2<f64>, scale: Vector2<f64>) -> Option<Lu6> {
    let mut matrix = SMatrix::<f64, 6, 6>::identity();
    for (i, row) in A.iter().enumerate() {
        for (j, a) in row.iter().enumerate() {
            for k in 0..2 {
                for l in 0..2 {
                    matrix[(2 * i + k, 2 * j + l)] -=
                        h * a * jacobian[(k, l)] * scale[l] / scale[k];
                }
            }
        }
    }
    Some(matrix.lu()).filter(|lu| lu.is_invertible())
}

type Lu6 = nalgebra::LU<f64, nalgebra::Const<6>, nalgebra::Const<6>>;

/// The simplified Newton iteration for the stages Z of a step of size `h` from `y`, starting from
/// `guess`: (Z, iterations, right-hand-side calls), or `None` if it does not converge.
fn newton<S: ImplicitSystem>(
    system: &mut S,
    y: Vector2<f64>,
    h: f64,
    lu: &Lu6,
    guess: SVector<f64, 6>,
    scale: Vector2<f64>,
) -> Option<(SVector<f64, 6>, usize, usize)> {
    // Newton's stopping threshold relative to the error scale (Hairer's fnewt for tight
    // tolerances).
    let newton_tolerance = 0.03;
    let mut z = guess;
    let mut last_norm = f64::INFINITY;
    for k in 0..NEWTON_ITERATIONS {
        let f: [Vector2<f64>; 3] = std::array::from_fn(|i| system.rate(y + stage(&z, i)));
        let mut residual = z;
        for (i, row) in A.iter().enumerate() {
            let combined = f[0] * row[0] + f[1] * row[1] + f[2] * row[2];
            residual[2 * i] -= h * combined[0];
            residual[2 * i + 1] -= h * combined[1];
        }
        let stages_scale = SVector::<f64, 6>::from_fn(|r, _| scale[r % 2]);
        let delta = lu
            .solve(&(-residual).component_div(&stages_scale))?
            .component_mul(&stages_scale);
        z += delta;
        let norm = weighted(&delta, scale);
        if !norm.is_finite() {
            return None;
        }
        let calls = 3 * (k + 1);
        if k > 0 {
            let rate = norm / last_norm;
            if rate >= 0.99 {
                // No contraction: the increments are rounding noise. Accept them if they are
                // already well within the error scale (the balance's own noise floor), else give
                // up on this step size.
                return (norm <= 0.1 * newton_tolerance).then_some((z, k + 1, calls));
            }
            if rate / (1.0 - rate) * norm <= newton_tolerance {
                return Some((z, k + 1, calls));
            }
        } else if norm <= 1e-3 * newton_tolerance {
            return Some((z, 1, calls));
        }
        last_norm = norm;
    }
    None
}

/// One Radau IIA(5) step of size `h` from `y` with error scale `scale`: y(t + h), or `None` if
/// the Newton iteration fails. Events located on the dense output (third order) are refined
/// with it to the method's full order.
pub fn single_step<S: ImplicitSystem>(
    system: &mut S,
    y: Vector2<f64>,
    h: f64,
    scale: Vector2<f64>,
) -> Option<Vector2<f64>> {
    let jacobian = system.jacobian(y);
    let lu = newton_matrix(h, &jacobian, scale)?;
    let (z, _, _) = newton(system, y, h, &lu, SVector::zeros(), scale)?;
    Some(y + stage(&z, 2))
}

/// The stages of a step of size `h` from `y`, extrapolated from the previous step's collocation
/// polynomial: the Newton iteration's first guess.
fn extrapolated_stages(
    previous: &DenseStep<Vector2<f64>>,
    y: Vector2<f64>,
    h: f64,
) -> SVector<f64, 6> {
    SVector::<f64, 6>::from_fn(|r, _| {
        let (i, k) = (r / 2, r % 2);
        (previous.value(1.0 + NODES[i] * h / previous.h()) - y)[k]
    })
}

/// The embedded error estimate of a step (Hairer & Wanner, IV.8): the stages' defect
/// filtered by (I - h gamma_0 J)^-1, in units of the error scale.
struct ErrorEstimate<'a> {
    jacobian: &'a Matrix2<f64>,
    h: f64,
    scale: Vector2<f64>,
}

impl ErrorEstimate<'_> {
    /// The scaled error norm of the step from `y` (rate `f0`) with stages `z`, and the rate
    /// evaluations it took; after a rejection a norm above 1 is refined once with the rate at
    /// the estimate (ibid.). `None` when the filter is singular.
    fn norm<S: ImplicitSystem>(
        &self,
        system: &mut S,
        y: Vector2<f64>,
        f0: Vector2<f64>,
        z: &SVector<f64, 6>,
        rejected: bool,
    ) -> Option<(f64, usize)> {
        let e = [
            GAMMA_0 * (-13.0 - 7.0 * SQRT_6) / 3.0,
            GAMMA_0 * (-13.0 + 7.0 * SQRT_6) / 3.0,
            -GAMMA_0 / 3.0,
        ];
        let h = self.h;
        let filter = (Matrix2::identity() - self.jacobian * (h * GAMMA_0)).try_inverse()?;
        let combination = stage(z, 0) * e[0] + stage(z, 1) * e[1] + stage(z, 2) * e[2];
        let ratio = |err: Vector2<f64>| {
            (err[0] / self.scale[0])
                .abs()
                .max((err[1] / self.scale[1]).abs())
        };
        let error = filter * (f0 * (GAMMA_0 * h) + combination);
        let norm = ratio(error);
        if norm > 1.0 && rejected {
            let refined = system.rate(y + error);
            return Some((ratio(filter * (refined * (GAMMA_0 * h) + combination)), 1));
        }
        Some((norm, 0))
    }
}

/// The next step's size over this one's for error norm `norm` after `iterations` Newton
/// iterations: the fourth root rule with a safety factor that shrinks as Newton labours
/// (Hairer & Wanner, IV.8), within [0.2, 8].
fn step_factor(norm: f64, iterations: usize) -> f64 {
    let safety =
        0.9 * (2 * NEWTON_ITERATIONS + 1) as f64 / (2 * NEWTON_ITERATIONS + iterations) as f64;
    if norm.is_finite() {
        (safety * norm.max(1e-10).powf(-0.25)).clamp(0.2, 8.0)
    } else {
        0.2
    }
}

/// Integrate `system` from y(0) = `y0` with Radau IIA(5) until `event`.
pub fn radau5<S: ImplicitSystem>(
    system: &mut S,
    y0: Vector2<f64>,
    controls: &Controls,
    event: &Event<Vector2<f64>>,
) -> Result<Integration<Vector2<f64>>, OdeError> {
    let mut steps = Vec::new();
    let (mut t, mut y) = (0.0_f64, y0);
    let mut h = controls.initial_step.min((controls.max_step)(y));
    let mut f0 = system.rate(y);
    let mut evaluations = Evaluations::rates(1);
    let mut rejected = true;
    let mut previous: Option<DenseStep<Vector2<f64>>> = None;
    while steps.len() < controls.max_steps {
        if !(h > 16.0 * f64::EPSILON * t.abs().max(controls.initial_step)) {
            if !steps.is_empty() && (controls.resolved_end)(t, y) {
                return Ok(Integration::ended(steps, t, evaluations));
            }
            return Err(OdeError::StepSizeUnderflow { step: h, time: t });
        }
        let jacobian = system.jacobian(y);
        let scale = (controls.scale)(y);
        evaluations.jacobian += 1;
        evaluations.factorisations += 1;
        let Some(lu) = newton_matrix(h, &jacobian, scale) else {
            h *= 0.5;
            rejected = true;
            continue;
        };
        let guess = previous
            .as_ref()
            .map_or_else(SVector::zeros, |step| extrapolated_stages(step, y, h));
        let Some((z, iterations, calls)) = newton(system, y, h, &lu, guess, scale) else {
            evaluations.rate += 3 * NEWTON_ITERATIONS;
            h *= 0.5;
            rejected = true;
            continue;
        };
        evaluations.rate += calls;
        let y1 = y + stage(&z, 2);
        let error_scale = scale.zip_map(&(controls.scale)(y1), f64::max);
        let estimate = ErrorEstimate {
            jacobian: &jacobian,
            h,
            scale: error_scale,
        };
        let Some((norm, calls)) = estimate.norm(system, y, f0, &z, rejected) else {
            h *= 0.5;
            rejected = true;
            continue;
        };
        evaluations.rate += calls;
        let factor = step_factor(norm, iterations);
        if norm <= 1.0 {
            let step = collocation(t, h, y, &z);
            if event.crossed(y, y1) {
                return Ok(Integration::finish(steps, step, event, evaluations));
            }
            steps.push(step);
            previous = Some(step);
            t += h;
            y = y1;
            f0 = system.rate(y);
            evaluations.rate += 1;
            let limit = (controls.max_step)(y);
            h = (h * if rejected { factor.min(1.0) } else { factor }).min(limit);
            rejected = false;
        } else {
            h *= factor.min(0.9);
            rejected = true;
        }
    }
    Err(OdeError::StepLimit {
        steps: steps.len(),
        time: t,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = -y as a system: y = (cos t, -sin t); and a stiff linear pair with a known solution.
    struct Linear {
        matrix: Matrix2<f64>,
    }

    impl ImplicitSystem for Linear {
        fn rate(&mut self, y: Vector2<f64>) -> Vector2<f64> {
            self.matrix * y
        }
        fn jacobian(&mut self, _y: Vector2<f64>) -> Matrix2<f64> {
            self.matrix
        }
    }

    fn controls<'a>(
        scale: &'a dyn Fn(Vector2<f64>) -> Vector2<f64>,
        max_step: &'a dyn Fn(Vector2<f64>) -> f64,
    ) -> Controls<'a> {
        Controls {
            scale,
            max_step,
            initial_step: 1e-3,
            max_steps: 100_000,
            resolved_end: &|_, _| false,
        }
    }

    #[test]
    fn gamma_is_the_real_eigenvalue_of_the_inverse_butcher_matrix() {
        // det(A - I/gamma) = 0 (A has the eigenvalue 1/gamma); and gamma = 3 + 3^(2/3) - 3^(1/3).
        let a = nalgebra::Matrix3::from_fn(|i, j| A[i][j]);
        let det = (a - nalgebra::Matrix3::identity() / GAMMA_0).determinant();
        assert!(det.abs() < 1e-16, "{det}");
        let closed = 3.0 + 3f64.powf(2.0 / 3.0) - 3f64.cbrt();
        assert!((closed - GAMMA_0).abs() < 4.0 * f64::EPSILON);
        // Stiffly accurate: b = the last row of A, and the rows sum to c.
        for (row, c) in A.iter().zip(NODES) {
            assert!((row.iter().sum::<f64>() - c).abs() < 1e-15);
        }
    }

    #[test]
    fn oscillator_to_a_tight_tolerance_and_fifth_order_dense_output() {
        let mut system = Linear {
            matrix: Matrix2::new(0.0, 1.0, -1.0, 0.0),
        };
        // The error scale of Hairer's transformation for a tolerance of 1e-12: 0.1 tol^(2/3).
        let scale = |_: Vector2<f64>| Vector2::new(1e-9, 1e-9);
        let unlimited = |_: Vector2<f64>| f64::INFINITY;
        // sin t = -y_1 falls through 0 at t = pi.
        let event = Event {
            value: Box::new(|y: Vector2<f64>| -y[1]),
            slope: Box::new(|_, dy: Vector2<f64>| -dy[1]),
        };
        let run = radau5(
            &mut system,
            Vector2::new(1.0, 0.0),
            &controls(&scale, &unlimited),
            &event,
        )
        .unwrap();
        assert!(
            (run.end_time() - std::f64::consts::PI).abs() < 1e-11,
            "{}",
            run.end_time()
        );
        for i in 1..30 {
            let t = 0.1 * f64::from(i);
            let y = run.value_at(t);
            assert!((y[0] - t.cos()).abs() < 1e-10, "y({t}) = {y}");
            assert!((y[1] + t.sin()).abs() < 1e-10);
        }
    }

    #[test]
    fn very_stiff_decay_in_few_steps() {
        // y0' = -1e8 (y0 - y1), y1' = -y1: y1 = e^-t and y0 follows it after 1e-8 s.
        let mut system = Linear {
            matrix: Matrix2::new(-1e8, 1e8, 0.0, -1.0),
        };
        let scale = |_: Vector2<f64>| Vector2::new(1e-8, 1e-8);
        let unlimited = |_: Vector2<f64>| f64::INFINITY;
        let event = Event {
            value: Box::new(|y: Vector2<f64>| y[1] - (-5f64).exp()),
            slope: Box::new(|_, dy: Vector2<f64>| dy[1]),
        };
        let run = radau5(
            &mut system,
            Vector2::new(0.0, 1.0),
            &controls(&scale, &unlimited),
            &event,
        )
        .unwrap();
        assert!((run.end_time() - 5.0).abs() < 1e-9, "{}", run.end_time());
        // The slow solution y0 = e^-t/(1 - 1e-8) (1 - e^{-(1e8 - 1) t}), checked at t = 1.
        let exact = (-1f64).exp() / (1.0 - 1e-8);
        assert!((run.value_at(1.0)[0] / exact - 1.0).abs() < 1e-9);
        // L-stable: the 1e8 rate costs no steps once its transient has died (an explicit method
        // would need 5e8); the slow e^-t sets them.
        assert!(run.steps().len() < 500, "{} steps", run.steps().len());
    }
}
