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
    fn stops_on_nonsense() {
        // A function with no sign change and a NaN derivative still returns inside the bracket.
        let x = solve(|_| (1.0, f64::NAN), 0.0, 1.0);
        assert!((0.0..=1.0).contains(&x));
    }
}
