//! Adaptive piecewise Chebyshev representation of a smooth, positive integrand and of its
//! running integral, with inversion.
//!
//! Each piece interpolates the integrand at [`NODES`] Chebyshev points of the first kind (interior
//! points only, so an integrand that is 0/0 at an end of the interval is never evaluated there),
//! integrates the interpolant exactly, and is bisected until its trailing coefficients fall below
//! the tolerance relative to its largest one. The running integral and its inverse (Halley's
//! method on the piece, `piece.rs`) then cost no further integrand evaluations.

use std::sync::LazyLock;

use crate::SolveError;

mod piece;
use piece::Piece;

/// Chebyshev points per piece.
pub const NODES: usize = 16;

/// Cosine table `T_k(x_j) = cos(pi k (j + 1/2) / N)`.
static CHEBYSHEV_TABLE: LazyLock<[[f64; NODES]; NODES]> = LazyLock::new(|| {
    let mut table = [[0.0; NODES]; NODES];
    for (k, row) in table.iter_mut().enumerate() {
        for (j, entry) in row.iter_mut().enumerate() {
            *entry = (std::f64::consts::PI * k as f64 * (j as f64 + 0.5) / NODES as f64).cos();
        }
    }
    table
});

/// The integral of a positive integrand over `[lo, hi]`, piecewise, with its running integral.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseIntegral {
    pieces: Vec<Piece>,
    /// Integral from the left end up to the start of each piece.
    cumulative: Vec<f64>,
    total: f64,
    evaluations: usize,
}

/// Relative Chebyshev tails below this are treated as rounding noise when they stop shrinking.
const NOISE_CEILING: f64 = 1e-8;

/// Pieces one solve may create before it gives up.
pub const MAX_PIECES: usize = 4096;

impl PiecewiseIntegral {
    /// Build the representation of `integrand` on `[lo, hi]` to relative `tolerance`.
    pub fn build<F: FnMut(f64) -> f64>(
        mut integrand: F,
        lo: f64,
        hi: f64,
        tolerance: f64,
    ) -> Result<Self, SolveError> {
        let min_width = 64.0 * f64::EPSILON * (hi - lo).abs().max(hi.abs());
        // Each pending interval carries its parent's relative tail, to detect a noise floor.
        let mut pending = vec![(lo, hi, f64::INFINITY)];
        let mut pieces = Vec::new();
        let mut evaluations = 0;
        let mut error_sum = 0.0;
        // The whole interval's integral, from the first piece: the scale of a piece's share of
        // the error budget.
        let mut whole: Option<f64> = None;
        while let Some((a, b, parent_tail)) = pending.pop() {
            if pieces.len() + pending.len() >= MAX_PIECES {
                let total: f64 = pieces.iter().map(|p: &Piece| p.integral).sum();
                return Err(SolveError::NotConverged {
                    tolerance,
                    max_pieces: MAX_PIECES,
                    estimate: error_sum / total.max(f64::MIN_POSITIVE),
                });
            }
            let half = 0.5 * (b - a);
            let (coefficients, finite) = Self::interpolate(&mut integrand, a, b);
            evaluations += NODES;
            let scale = coefficients.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
            let tail = coefficients[NODES - 1].abs() + coefficients[NODES - 2].abs();
            let relative_tail = tail / scale;
            // A piece's error, half its width times its tail, against its share (by width) of a
            // tenth of the tolerance on the whole integral.
            let whole = *whole.get_or_insert(2.0 * half * coefficients[0].abs());
            let share = 0.1 * tolerance * whole * (b - a).abs() / (hi - lo).abs();
            let converged = finite && (tail <= tolerance * scale || half.abs() * tail <= share);
            // Halving a smooth piece shrinks its tail by orders of magnitude; a small tail that
            // does not shrink is the rounding noise of the integrand, which no refinement removes.
            let noise_limited =
                finite && relative_tail <= NOISE_CEILING && relative_tail >= 0.25 * parent_tail;
            if noise_limited {
                pieces.push(Piece::new(a, b, coefficients));
                continue;
            }
            if !converged && (b - a) > min_width {
                let mid = a + half;
                pending.push((mid, b, relative_tail));
                pending.push((a, mid, relative_tail));
                continue;
            }
            if !finite {
                return Err(SolveError::NotConverged {
                    tolerance,
                    max_pieces: MAX_PIECES,
                    estimate: f64::MAX,
                });
            }
            error_sum += half * tail;
            pieces.push(Piece::new(a, b, coefficients));
        }
        Self::from_pieces(pieces, evaluations, error_sum, tolerance)
    }

    /// The Chebyshev coefficients of the interpolant of `integrand` at the [`NODES`] interior
    /// points of `[a, b]`, and whether every value was finite.
    fn interpolate(integrand: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> ([f64; NODES], bool) {
        let table = &*CHEBYSHEV_TABLE;
        let half = 0.5 * (b - a);
        let values: [f64; NODES] =
            std::array::from_fn(|j| integrand(a + half * (table[1][j] + 1.0)));
        let mut coefficients: [f64; NODES] = std::array::from_fn(|k| {
            2.0 * table[k]
                .iter()
                .zip(&values)
                .map(|(t, v)| t * v)
                .sum::<f64>()
                / NODES as f64
        });
        coefficients[0] *= 0.5;
        (coefficients, values.iter().all(|v| v.is_finite()))
    }

    /// The representation from its accepted `pieces`, left to right, unless their summed error
    /// estimate `error_sum` exceeds ten times the `tolerance` on the total.
    fn from_pieces(
        pieces: Vec<Piece>,
        evaluations: usize,
        error_sum: f64,
        tolerance: f64,
    ) -> Result<Self, SolveError> {
        let mut cumulative = Vec::with_capacity(pieces.len());
        let mut total = 0.0;
        for piece in &pieces {
            cumulative.push(total);
            total += piece.integral;
        }
        let truncation = error_sum / total.max(f64::MIN_POSITIVE);
        // Pieces accepted at the minimum width without converging show up here.
        if truncation.is_nan() || truncation > 10.0 * tolerance {
            return Err(SolveError::NotConverged {
                tolerance,
                max_pieces: MAX_PIECES,
                estimate: truncation,
            });
        }
        Ok(Self {
            pieces,
            cumulative,
            total,
            evaluations,
        })
    }

    /// A constant integrand on `[lo, hi]` whose integral is `total`.
    pub fn constant(lo: f64, hi: f64, total: f64) -> Self {
        let mut integrand = [0.0; NODES];
        integrand[0] = total / (hi - lo);
        let piece = Piece::new(lo, hi, integrand);
        Self {
            total: piece.integral,
            pieces: vec![piece],
            cumulative: vec![0.0],
            evaluations: 0,
        }
    }

    /// The integral over the whole interval.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// The ends of the pieces, from the left end of the interval to its right end.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut points: Vec<f64> = self.pieces.iter().map(|p| p.lo).collect();
        points.extend(self.pieces.last().map(|p| p.hi));
        points
    }

    /// Integrand evaluations made while building.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The running integral from the left end to `t` (clamped to the interval).
    pub fn running(&self, t: f64) -> f64 {
        let i = self
            .pieces
            .partition_point(|p| p.hi < t)
            .min(self.pieces.len() - 1);
        let piece = &self.pieces[i];
        self.cumulative[i] + piece.half_width() * piece.running_unit(piece.to_unit(t))
    }

    /// The point `t` where the running integral equals `target`, for `0 <= target <= total`.
    pub fn invert(&self, target: f64) -> f64 {
        self.invert_counted(target).0
    }

    /// [`Self::invert`] with the Halley iterations it took (0 at the ends).
    fn invert_counted(&self, target: f64) -> (f64, usize) {
        // The ends exactly: the sums reproduce F = 0 and F = total only to rounding.
        if !(target > 0.0) {
            return (self.pieces[0].lo, 0);
        }
        if target >= self.total {
            return (self.pieces[self.pieces.len() - 1].hi, 0);
        }
        let i = self
            .cumulative
            .partition_point(|&c| c <= target)
            .saturating_sub(1);
        let piece = &self.pieces[i];
        piece.invert_counted(piece.to_local(target - self.cumulative[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_and_inverts_a_smooth_function() {
        // int_0^2 e^t dt = e^2 - 1; its running integral e^t - 1 inverts to ln(1 + c).
        let integral = PiecewiseIntegral::build(f64::exp, 0.0, 2.0, 1e-14).unwrap();
        let exact = 2f64.exp() - 1.0;
        assert!((integral.total() / exact - 1.0).abs() < 1e-14);
        assert!((integral.running(1.0) - (1f64.exp() - 1.0)).abs() < 1e-14);
        assert!((integral.invert(1.0) - 2f64.ln()).abs() < 1e-14);
        assert_eq!(integral.invert(0.0), 0.0);
        assert!((integral.invert(exact) - 2.0).abs() < 1e-14);
        assert_eq!(integral.invert(integral.total()), 2.0);
    }

    /// From the guide, Halley's method takes at most two iterations (Newton's, from the same
    /// guess, three), on e^t over several pieces.
    #[test]
    fn inversions_take_at_most_two_halley_iterations() {
        let integral = PiecewiseIntegral::build(f64::exp, 0.0, 8.0, 1e-13).unwrap();
        assert!(integral.breakpoints().len() > 2);
        for i in 1..1000 {
            let target = integral.total() * f64::from(i) / 1000.0;
            let (t, iterations) = integral.invert_counted(target);
            assert!((t.exp_m1() / target - 1.0).abs() < 1e-13);
            assert!((1..=2).contains(&iterations), "{target}: {iterations}");
        }
    }

    #[test]
    fn refines_towards_a_sharp_peak() {
        // 1/sqrt(eps + t^2) on [0, 1]: asinh(1/sqrt(eps)), a near-singular peak at t = 0.
        let eps: f64 = 1e-9;
        let integral =
            PiecewiseIntegral::build(|t| 1.0 / (eps + t * t).sqrt(), 0.0, 1.0, 1e-13).unwrap();
        let exact = (1.0 / eps.sqrt()).asinh();
        assert!(
            (integral.total() / exact - 1.0).abs() < 1e-12,
            "{}",
            integral.total() / exact - 1.0
        );
        assert!(integral.evaluations() < 2000);
    }

    /// The running integral starts at 0, ends at the total, matches the exact antiderivative
    /// everywhere (joints included) to a few ulps, and does not jump at the joints: an error in
    /// the nodes, the coefficients or the antiderivative shows here long before the tolerance.
    #[test]
    fn running_integral_is_exact_at_the_ends_and_continuous_at_joints() {
        let eps: f64 = 1e-9;
        let exact = |t: f64| (t / eps.sqrt()).asinh();
        let integral =
            PiecewiseIntegral::build(|t| 1.0 / (eps + t * t).sqrt(), 0.0, 1.0, 1e-13).unwrap();
        let total = exact(1.0);
        let joints = integral.breakpoints();
        assert!(
            joints.len() > 10,
            "the peak needs many pieces: {}",
            joints.len()
        );
        assert!(integral.running(0.0).abs() <= 4.0 * f64::EPSILON * total);
        assert_eq!(integral.running(1.0), integral.total());
        assert!((integral.total() / total - 1.0).abs() < 4.0 * f64::EPSILON);
        let samples = (0..=1000).map(|i| (f64::from(i) / 1000.0).powi(4));
        for t in samples.chain(joints.iter().copied()) {
            let error = (integral.running(t) - exact(t)).abs() / total;
            assert!(error < 8.0 * f64::EPSILON, "t = {t}: {error:e}");
        }
        for &joint in &joints[1..joints.len() - 1] {
            let jump = (integral.running(joint) - integral.running(joint.next_up())).abs();
            assert!(jump < 4.0 * f64::EPSILON * total, "joint {joint}: {jump:e}");
        }
        // A smooth integrand: e^t on [0, 2], everywhere to a few ulps.
        let integral = PiecewiseIntegral::build(f64::exp, 0.0, 2.0, 1e-14).unwrap();
        for i in 0..=200 {
            let t = 2.0 * f64::from(i) / 200.0;
            let error = (integral.running(t) - t.exp_m1()).abs() / 2f64.exp_m1();
            assert!(error < 4.0 * f64::EPSILON, "t = {t}: {error:e}");
        }
    }

    #[test]
    fn a_constant_integrand_has_a_linear_running_integral() {
        let integral = PiecewiseIntegral::constant(1.0, 3.0, 5.0);
        assert!((integral.total() - 5.0).abs() < 1e-15);
        assert!((integral.running(2.0) - 2.5).abs() < 1e-15);
        assert!((integral.invert(1.25) - 1.5).abs() < 1e-15);
    }

    #[test]
    fn gives_up_on_a_non_integrable_function_with_an_error() {
        let result = PiecewiseIntegral::build(|t| 1.0 / t, 0.0, 1.0, 1e-12);
        assert!(matches!(result, Err(SolveError::NotConverged { .. })));
        let result = PiecewiseIntegral::build(|_| f64::NAN, 0.0, 1.0, 1e-12);
        assert!(matches!(result, Err(SolveError::NotConverged { .. })));
    }
}
