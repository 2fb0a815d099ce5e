//! A bracketed, safeguarded Newton iteration for monotone scalar equations.
//!
//! The end point of a discharge and the inversion of t(M) both solve f(x) = 0 for an f that is
//! monotone on a known bracket and whose derivative is cheap. Newton steps that leave the bracket
//! are replaced by bisection, so the iteration never diverges, and it always stops: after at most
//! [`MAX_ITERATIONS`] steps (bisection alone halves a float bracket to one ulp in about 1100).

/// Iteration cap: enough for 64 halvings of the exponent range and mantissa together.
pub const MAX_ITERATIONS: usize = 1200;

/// The root of `f` on `[lo, hi]`, where `f(lo) <= 0 <= f(hi)` (the caller orients `f`).
///
/// `f` returns the value and the derivative. The result is within a few ulp of the root, or of
/// the bracket's end when the sign condition fails there.
pub fn solve<F: FnMut(f64) -> (f64, f64)>(mut f: F, mut lo: f64, mut hi: f64) -> f64 {
    let mut x = 0.5 * (lo + hi);
    for _ in 0..MAX_ITERATIONS {
        let (value, slope) = f(x);
        if value == 0.0 {
            return x;
        }
        if value < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - value / slope;
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if next == x || hi - lo <= 2.0 * f64::EPSILON * hi.abs().max(lo.abs()) {
            return next;
        }
        x = next;
    }
    x
}

/// The root of `f` on `[lo, hi]`, where `f(lo) <= 0 <= f(hi)`, without a derivative: the Illinois
/// variant of regula falsi (superlinear on smooth functions), with a bisection every third step so
/// that the bracket always shrinks; within a few ulp of the root after at most
/// [`MAX_ITERATIONS`] evaluations.
pub fn solve_unsloped<F: FnMut(f64) -> f64>(mut f: F, mut lo: f64, mut hi: f64) -> f64 {
    let (mut f_lo, mut f_hi) = (f(lo), f(hi));
    if !(f_lo < 0.0) {
        return lo;
    }
    if !(f_hi > 0.0) {
        return hi;
    }
    let mut side = 0i8;
    for iteration in 0..MAX_ITERATIONS {
        let secant = hi - f_hi * (hi - lo) / (f_hi - f_lo);
        let x = if iteration % 3 == 2 || !(secant > lo && secant < hi) {
            0.5 * (lo + hi)
        } else {
            secant
        };
        if hi - lo <= 2.0 * f64::EPSILON * hi.abs().max(lo.abs()) || x == lo || x == hi {
            return x;
        }
        let value = f(x);
        if value == 0.0 {
            return x;
        }
        if value < 0.0 {
            (lo, f_lo) = (x, value);
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            (hi, f_hi) = (x, value);
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_simple_roots_to_an_ulp() {
        let root = solve(|x| (x * x - 2.0, 2.0 * x), 0.0, 2.0);
        assert!((root - std::f64::consts::SQRT_2).abs() <= 2.0 * f64::EPSILON);
        // A flat derivative sends Newton outside the bracket; bisection takes over.
        let root = solve(|x| ((x - 1e-3).powi(3), 0.0), 0.0, 1.0);
        assert!((root - 1e-3).abs() < 1e-5);
    }

    #[test]
    fn finds_roots_without_a_derivative() {
        let root = solve_unsloped(|x| x * x - 2.0, 0.0, 2.0);
        assert!((root - std::f64::consts::SQRT_2).abs() <= 2.0 * f64::EPSILON);
        // A root at a steep, one-sided kink: the bisections keep the bracket shrinking.
        let root = solve_unsloped(|x| if x < 0.3 { -1.0 } else { (x - 0.3) * 1e9 }, 0.0, 1.0);
        assert!((root - 0.3).abs() < 1e-15, "{root}");
        assert_eq!(solve_unsloped(|_| f64::NAN, 0.0, 1.0), 0.0);
    }

    #[test]
    fn stops_on_nonsense() {
        // A function with no sign change and a NaN derivative still returns inside the bracket.
        let x = solve(|_| (1.0, f64::NAN), 0.0, 1.0);
        assert!((0.0..=1.0).contains(&x));
    }
}
