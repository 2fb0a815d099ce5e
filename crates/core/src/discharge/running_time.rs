//! The time integral of a positive density over one interval: its total by Gauss-Kronrod
//! quadrature (a few dozen evaluations), and the piecewise Chebyshev representation of its
//! running integral, which M(t) and t(M) need, built on the first such question only
//! (docs/model.md §6). A summary or a sweep row never pays for the representation.

use std::sync::OnceLock;

use crate::SolveError;
use crate::chebyshev::PiecewiseIntegral;
use crate::gauss_kronrod;

/// Tolerances a representation may fall back to when the requested one does not converge.
const LOOSEST_TOLERANCE: f64 = 1e-2;

/// The integral of a density over `[lo, hi]`: its total now, its running integral when asked.
///
/// The density is passed to every call that may evaluate it, so that the caller keeps owning
/// it (a method of the solution that holds this integral).
#[derive(Debug, Clone)]
pub struct RunningTime {
    lo: f64,
    hi: f64,
    tolerance: f64,
    /// The integral over [lo, hi] (s).
    total: f64,
    /// Evaluations made for the total.
    total_evaluations: usize,
    integral: OnceLock<PiecewiseIntegral>,
}

impl RunningTime {
    /// Integrate `density` over `[lo, hi]` to relative `tolerance`: by one adaptive Gauss-Kronrod
    /// rule, or, where the density is not smooth enough for it, by the adaptive representation.
    pub fn new(
        mut density: impl FnMut(f64) -> f64,
        lo: f64,
        hi: f64,
        tolerance: f64,
    ) -> Result<Self, SolveError> {
        let fast = gauss_kronrod::integrate(&mut density, lo, hi, tolerance)
            .filter(|(total, _)| *total > 0.0);
        let integral = OnceLock::new();
        let (total, total_evaluations) = match fast {
            Some(found) => found,
            None => {
                let built = PiecewiseIntegral::build(density, lo, hi, tolerance)?;
                let total = built.total();
                let _ = integral.set(built);
                (total, 0)
            }
        };
        Ok(Self {
            lo,
            hi,
            tolerance,
            total,
            total_evaluations,
            integral,
        })
    }

    /// The integral over the whole interval (s).
    pub fn total(&self) -> f64 {
        self.total
    }

    /// Density evaluations so far.
    pub fn evaluations(&self) -> usize {
        self.total_evaluations
            + self
                .integral
                .get()
                .map_or(0, PiecewiseIntegral::evaluations)
    }

    /// Whether the running integral's representation is built.
    pub fn is_built(&self) -> bool {
        self.integral.get().is_some()
    }

    /// The representation of the running integral. The density passed the quadrature's test at
    /// the tolerance, so its representation converges; were it not to, a looser tolerance is
    /// taken, and as a last resort a constant density with the same total (the running integral
    /// then linear), rather than none.
    pub fn integral(&self, mut density: impl FnMut(f64) -> f64) -> &PiecewiseIntegral {
        self.integral.get_or_init(|| {
            let mut tolerance = self.tolerance;
            while tolerance <= LOOSEST_TOLERANCE {
                if let Ok(built) =
                    PiecewiseIntegral::build(&mut density, self.lo, self.hi, tolerance)
                {
                    return built;
                }
                tolerance *= 10.0;
            }
            PiecewiseIntegral::constant(self.lo, self.hi, self.total)
        })
    }

    /// The integral from `lo` to `x` (s), in the units of [`Self::total`] (so that x = hi gives
    /// the total exactly).
    pub fn running(&self, density: impl FnMut(f64) -> f64, x: f64) -> f64 {
        let integral = self.integral(density);
        integral.running(x) * (self.total / integral.total())
    }

    /// The point where the running integral is `time` (s), for 0 <= time <= total.
    pub fn invert(&self, density: impl FnMut(f64) -> f64, time: f64) -> f64 {
        let integral = self.integral(density);
        integral.invert(time * (integral.total() / self.total))
    }

    /// The integral from `lo` to `x` (s) without building the representation when it is not
    /// built yet: by its own Gauss-Kronrod quadrature, with its evaluation count (0 when the
    /// representation answered).
    pub fn partial(&self, mut density: impl FnMut(f64) -> f64, x: f64) -> (f64, usize) {
        if x <= self.lo {
            return (0.0, 0);
        }
        if !self.is_built()
            && let Some(found) = gauss_kronrod::integrate(&mut density, self.lo, x, self.tolerance)
        {
            return found;
        }
        (self.running(density, x), 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// e^x on [0, 2]: the total e^2 - 1 by quadrature alone, the partial integral e^x - 1 without
    /// the representation, then the running integral and its inverse ln(1 + t) from it.
    #[test]
    fn totals_now_and_the_running_integral_on_demand() {
        let time = RunningTime::new(f64::exp, 0.0, 2.0, 1e-14).unwrap();
        assert!((time.total() / 2f64.exp_m1() - 1.0).abs() < 1e-15);
        assert_eq!(time.evaluations(), 31);
        assert!(!time.is_built());
        let (part, evaluations) = time.partial(f64::exp, 1.0);
        assert!((part / 1f64.exp_m1() - 1.0).abs() < 1e-15);
        assert_eq!(evaluations, 31);
        assert_eq!(time.partial(f64::exp, -1.0), (0.0, 0));
        assert!(!time.is_built());
        assert!((time.running(f64::exp, 1.0) / 1f64.exp_m1() - 1.0).abs() < 1e-14);
        assert!(time.is_built());
        assert!(time.evaluations() > 31);
        assert!((time.running(f64::exp, 2.0) / time.total() - 1.0).abs() < 4e-16);
        assert!((time.invert(f64::exp, 1.0) - 2f64.ln()).abs() < 1e-14);
        assert!((time.invert(f64::exp, time.total()) - 2.0).abs() < 1e-15);
        // Once built, the partial integral comes from the representation, at no cost.
        let (part, evaluations) = time.partial(f64::exp, 1.0);
        assert!((part / 1f64.exp_m1() - 1.0).abs() < 1e-14);
        assert_eq!(evaluations, 0);
    }

    /// A density too sharp for one Gauss-Kronrod rule within its interval budget: the total then
    /// comes from the adaptive representation (1/(1e-12 + x^2) on [0, 1]: atan(1e6)/1e-6).
    #[test]
    fn a_sharp_density_builds_the_representation_at_once() {
        let sharp = |x: f64| 1.0 / (1e-12 + x * x);
        let time = RunningTime::new(sharp, 0.0, 1.0, 1e-10).unwrap();
        assert!(time.is_built());
        let exact = 1e6f64.atan() / 1e-6;
        assert!((time.total() / exact - 1.0).abs() < 1e-10);
    }

    /// Where no tolerance converges, the running integral is linear with the same total.
    #[test]
    fn a_representation_that_never_converges_falls_back_to_a_line() {
        let time = RunningTime::new(|x: f64| 1.0 + x, 0.0, 1.0, 1e-12).unwrap();
        let noisy = |x: f64| if x > 0.5 { f64::NAN } else { 1.0 };
        assert!((time.running(noisy, 0.5) - 0.5 * time.total()).abs() < 1e-15);
    }
}
