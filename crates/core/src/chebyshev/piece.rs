//! One piece of a Chebyshev representation: the series of an integrand, of its derivative and of
//! its running integral on `[lo, hi]`, and the inversion of the running integral by Halley's
//! method from a piecewise cubic Hermite guess (docs/model.md §6).

use super::NODES;
use crate::bracket;

/// Iterations of an inversion before it falls back to the safeguarded bracket.
const HALLEY_STEPS: usize = 8;

/// The error in x on [-1, 1] at which an inversion stops: a quarter of an ulp of 1.
const INVERSION_TARGET: f64 = 0.25 * f64::EPSILON;

/// Segments of the inverse's guide, evenly spaced in x.
const GUIDE_SEGMENTS: usize = 4;

/// Rows of [`Series`]: two coefficients of each series a row, the running integral's
/// `NODES + 1` the longest.
const ROWS: usize = NODES / 2 + 1;

/// The three series of a piece (running integral, integrand, its derivative), evaluated together
/// by Clenshaw's recurrence in u = T_2(x) = 2x^2 - 1: with x = cos(theta),
/// T_2j(x) = T_j(u) and T_2j+1(x) = x V_j(u), where V_j(cos 2 theta) = cos((2j+1) theta)/cos(theta)
/// are the third-kind polynomials (V_0 = 1, V_1 = 2u - 1, the same three-term recurrence as T;
/// Mason & Handscomb, *Chebyshev Polynomials*, ch. 1). Each sum is then two recurrences of half
/// the length, six in all, independent of each other: half the latency of the recurrence in x.
#[derive(Debug, Clone, PartialEq)]
struct Series {
    /// Row j: the coefficients 2j and 2j + 1 of each of the three series, zero past their end.
    terms: [[f64; 6]; ROWS],
}

impl Series {
    /// The three series, of at most `2 ROWS` coefficients each.
    fn new(series: [&[f64]; 3]) -> Self {
        let mut terms = [[0.0; 6]; ROWS];
        for (s, coefficients) in series.iter().enumerate() {
            for (k, &c) in coefficients.iter().enumerate() {
                terms[k / 2][2 * s + k % 2] = c;
            }
        }
        Self { terms }
    }

    /// The three sums at `x` in [-1, 1].
    fn at(&self, x: f64) -> [f64; 3] {
        let u = 2.0 * x * x - 1.0;
        let two_u = 2.0 * u;
        let (mut b1, mut b2) = ([0.0; 6], [0.0; 6]);
        for row in self.terms[1..].iter().rev() {
            // row - b2 first: it does not wait for b1, so each step's latency is one multiply
            // and one add.
            let b0: [f64; 6] =
                std::array::from_fn(|lane| two_u * b1[lane] + (row[lane] - b2[lane]));
            b2 = b1;
            b1 = b0;
        }
        // The last step, closed for each kind: sum = c_0 + u b1 - b2 for T (T_1(u) = u), and
        // c_0 + (2u - 1) b1 - b2 for V.
        let first = &self.terms[0];
        std::array::from_fn(|s| {
            let (even, odd) = (2 * s, 2 * s + 1);
            let t_sum = first[even] + u * b1[even] - b2[even];
            let v_sum = first[odd] + (two_u - 1.0) * b1[odd] - b2[odd];
            t_sum + x * v_sum
        })
    }
}

/// The Chebyshev coefficients of the derivative of `sum_k a_k T_k` (one fewer):
/// b_{k-1} = b_{k+1} + 2 k a_k from the top, b_0 halved (Mason & Handscomb, *Chebyshev
/// Polynomials*, ch. 2).
fn derivative(a: &[f64; NODES]) -> [f64; NODES] {
    let mut b = [0.0; NODES + 1];
    for k in (1..NODES).rev() {
        b[k - 1] = b[k + 1] + 2.0 * k as f64 * a[k];
    }
    b[0] *= 0.5;
    std::array::from_fn(|k| b[k])
}

/// The coefficients of the running integral from x = -1 of `sum_k a_k T_k` (one more):
/// A_1 = a_0 - a_2/2, A_k = (a_{k-1} - a_{k+1})/(2k), A_0 such that the sum vanishes at -1.
fn antiderivative(a: &[f64; NODES]) -> [f64; NODES + 1] {
    let at = |k: usize| a.get(k).copied().unwrap_or(0.0);
    let mut big: [f64; NODES + 1] = std::array::from_fn(|k| match k {
        0 => 0.0,
        1 => at(0) - 0.5 * at(2),
        _ => (at(k - 1) - at(k + 1)) / (2.0 * k as f64),
    });
    big[0] = -big
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, c)| if k % 2 == 0 { *c } else { -c })
        .sum::<f64>();
    big
}

/// One segment of the inverse's guide: the cubic Hermite interpolant of x(F) through the values
/// and slopes dx/dF = 1/f at its ends, as a cubic in the segment's unit coordinate
/// u = (F - start)/width (precomputed, so that a guess costs no division).
#[derive(Debug, Clone, Copy, PartialEq)]
struct GuideSegment {
    /// F at the segment's left end, in units of the half-width.
    start: f64,
    /// 1/width, 0 for a segment of no width (the guess is then its left end).
    inverse_width: f64,
    /// x(u) = c0 + c1 u + c2 u^2 + c3 u^3.
    cubic: [f64; 4],
}

impl GuideSegment {
    /// The segment from (x0, F0) to (x1, F1) with the integrand f0, f1 at its ends.
    fn new((x0, value0, f0): (f64, f64, f64), (x1, value1, f1): (f64, f64, f64)) -> Self {
        let width = value1 - value0;
        if !(width > 0.0) {
            return Self {
                start: value0,
                inverse_width: 0.0,
                cubic: [x0, 0.0, 0.0, 0.0],
            };
        }
        // Hermite on [0, 1] with the slopes dx/du = width/f in monomial form:
        // x0 + s0 u + (3 dx - 2 s0 - s1) u^2 + (s0 + s1 - 2 dx) u^3.
        let (s0, s1, dx) = (width / f0, width / f1, x1 - x0);
        Self {
            start: value0,
            inverse_width: 1.0 / width,
            cubic: [x0, s0, 3.0 * dx - 2.0 * s0 - s1, s0 + s1 - 2.0 * dx],
        }
    }

    fn guess(&self, local: f64) -> f64 {
        let u = ((local - self.start) * self.inverse_width).clamp(0.0, 1.0);
        let [c0, c1, c2, c3] = self.cubic;
        (c0 + u * (c1 + u * (c2 + u * c3))).clamp(-1.0, 1.0)
    }
}

/// One accepted piece on `[lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Piece {
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// In x in [-1, 1]: the running integral from lo, F = (hi - lo)/2 sum A_k T_k with
    /// F(-1) = 0; the integrand f = sum a_k T_k; its derivative df/dx.
    series: Series,
    /// Integral over the piece.
    pub(super) integral: f64,
    /// 2/(hi - lo).
    inverse_half_width: f64,
    /// The inverse's guide, x increasing from -1 to 1.
    guide: [GuideSegment; GUIDE_SEGMENTS],
    /// After a Halley step s the error in x is at most `cubic` |s|^3 (see [`Piece::new`]).
    cubic: f64,
}

impl Piece {
    /// The piece of the integrand `sum_k integrand_k T_k` on `[lo, hi]`.
    pub(super) fn new(lo: f64, hi: f64, integrand: [f64; NODES]) -> Self {
        let antiderivative = antiderivative(&integrand);
        let series = Series::new([&antiderivative, &integrand, &derivative(&integrand)]);
        let half = 0.5 * (hi - lo);
        let integral = half * antiderivative.iter().sum::<f64>();
        let points: [(f64, f64, f64); GUIDE_SEGMENTS + 1] = std::array::from_fn(|j| {
            let x = -1.0 + 2.0 * j as f64 / GUIDE_SEGMENTS as f64;
            let [value, f, _] = series.at(x);
            (x, value, f)
        });
        let guide = std::array::from_fn(|j| GuideSegment::new(points[j], points[j + 1]));
        // Halley's error after a step s is at most (f'^2/(4 f^2) + |f''|/(6 f)) s^3 to leading
        // order (its error constant g''^2/(4 g'^2) - g'''/(6 g') for g = F - target; Traub 1964);
        // the bound takes |f'| <= sum k^2 |a_k| and |f''| <= sum k^2 (k^2 - 1)/3 |a_k|
        // (Markov), f at its smallest guide value for min f, and a factor 2 for the next order.
        let (mut steepest, mut most_curved) = (0.0, 0.0);
        for (k, a) in integrand.iter().enumerate() {
            let k2 = (k * k) as f64;
            steepest += k2 * a.abs();
            most_curved += k2 * (k2 - 1.0) / 3.0 * a.abs();
        }
        let smallest = points.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
        let ratio = steepest / smallest;
        let cubic = 2.0 * (0.25 * ratio * ratio + most_curved / (6.0 * smallest));
        Piece {
            lo,
            hi,
            series,
            integral,
            inverse_half_width: 1.0 / half,
            guide,
            cubic: if cubic.is_finite() { cubic } else { f64::MAX },
        }
    }

    pub(super) fn half_width(&self) -> f64 {
        0.5 * (self.hi - self.lo)
    }

    pub(super) fn to_unit(&self, t: f64) -> f64 {
        ((t - self.lo) * self.inverse_half_width - 1.0).clamp(-1.0, 1.0)
    }

    fn at_unit(&self, x: f64) -> f64 {
        self.lo + self.half_width() * (x + 1.0)
    }

    /// The running integral from lo to the unit point `x`, in units of the half-width.
    pub(super) fn running_unit(&self, x: f64) -> f64 {
        self.series.at(x)[0]
    }

    /// `target` (an integral from lo) in units of the half-width.
    pub(super) fn to_local(&self, target: f64) -> f64 {
        target * self.inverse_half_width
    }

    /// The first guess of x(F) for `local` = F in units of the half-width: the guide's segment
    /// that holds it.
    fn inverse_guess(&self, local: f64) -> f64 {
        let j = self.guide[1..].partition_point(|segment| segment.start <= local);
        self.guide[j].guess(local)
    }

    /// The point where the running integral is `local` (in units of the half-width), with the
    /// Halley iterations it took. F is monotone with F' = f > 0.
    pub(super) fn invert_counted(&self, local: f64) -> (f64, usize) {
        let mut x = self.inverse_guess(local);
        for pass in 1..=HALLEY_STEPS {
            let [value, f, df] = self.series.at(x);
            // Halley: the Newton step r/f divided by 1 - r f'/(2 f^2), written with one division
            // as r f/(f^2 - r f'/2), unless the correction is large (then Newton's step).
            let residual = value - local;
            let f_squared = f * f;
            let denominator = f_squared - 0.5 * residual * df;
            let step = if denominator > 0.5 * f_squared {
                residual * f / denominator
            } else {
                residual / f
            };
            let next = x - step;
            if !(-1.0..=1.0).contains(&next) {
                break;
            }
            x = next;
            let step = step.abs();
            if self.cubic * step * step * step <= INVERSION_TARGET {
                return (self.at_unit(x), pass);
            }
        }
        let x = bracket::solve(
            |x| {
                let [value, f, _] = self.series.at(x);
                (value - local, f)
            },
            -1.0,
            1.0,
        );
        (self.at_unit(x), HALLEY_STEPS + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// T_0 + 2 T_1 + 3 T_2 + 4 T_3 = 1 + 2x + 3(2x^2 - 1) + 4(4x^3 - 3x) = 16x^3 + 6x^2 - 10x - 2:
    /// derivative 48x^2 + 12x - 10 = 14 T_0 + 12 T_1 + 24 T_2; running integral from -1
    /// 4x^4 + 2x^3 - 5x^2 - 2x + 1, checked at points.
    #[test]
    fn derivative_and_running_integral_of_a_cubic() {
        let mut a = [0.0; NODES];
        a[..4].copy_from_slice(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(derivative(&a)[..4], [14.0, 12.0, 24.0, 0.0]);
        let series = Series::new([&antiderivative(&a), &a, &derivative(&a)]);
        for x in [-1.0, -0.3, 0.0, 0.5, 1.0] {
            let exact = 4.0 * x * x * x * x + 2.0 * x * x * x - 5.0 * x * x - 2.0 * x + 1.0;
            let [value, f, df] = series.at(x);
            assert!((value - exact).abs() < 1e-14, "x = {x}");
            assert!((f - (16.0 * x * x * x + 6.0 * x * x - 10.0 * x - 2.0)).abs() < 1e-14);
            assert!((df - (48.0 * x * x + 12.0 * x - 10.0)).abs() < 1e-14);
        }
    }

    /// The sums in u = 2x^2 - 1 against T_k(x) = cos(k acos x) term by term, for series of every
    /// length parity, at points across [-1, 1] (the ends and the middle included).
    #[test]
    fn sums_in_the_half_angle_match_the_cosine_definition() {
        let coefficients: Vec<f64> = (0..19).map(|k| 1.0 / f64::from(k + 1).powi(2)).collect();
        for length in [2, 3, 8, 17, 18] {
            let first = &coefficients[..length];
            let second: Vec<f64> = first[..length - 1].iter().map(|c| -c).collect();
            let third = &first[1..length - 1];
            let series = Series::new([first, &second, third]);
            for i in 0..=40 {
                let x = -1.0 + f64::from(i) / 20.0;
                let direct = |c: &[f64]| -> f64 {
                    c.iter()
                        .enumerate()
                        .map(|(k, c)| c * (k as f64 * x.acos()).cos())
                        .sum()
                };
                let sums = series.at(x);
                for (sum, c) in sums.iter().zip([first, &second, third]) {
                    assert!((sum - direct(c)).abs() < 1e-14, "{length} terms at {x}");
                }
            }
        }
    }

    /// Halley converges cubically: on f = 2 + x (F = 2(x + 1) + (x^2 - 1)/2 from -1) every
    /// inversion from the guide ends within an ulp of the root of the quadratic, in at most two
    /// iterations.
    #[test]
    fn halley_inverts_in_at_most_two_iterations() {
        let mut integrand = [0.0; NODES];
        integrand[..2].copy_from_slice(&[2.0, 1.0]);
        let piece = Piece::new(0.0, 2.0, integrand);
        assert!((piece.integral - 4.0).abs() < 1e-15);
        for i in 0..=100 {
            let local = 4.0 * f64::from(i) / 100.0;
            // F = x^2/2 + 2x + 3/2 = local: x = -2 + sqrt(1 + 2 local).
            let exact = 1.0 + (-2.0 + (1.0 + 2.0 * local).sqrt());
            let (found, passes) = piece.invert_counted(local);
            assert!(
                (found - exact).abs() <= 2.0 * f64::EPSILON,
                "{local}: {found} {exact}"
            );
            assert!(passes <= 2, "{local}: {passes} iterations");
        }
    }
}
