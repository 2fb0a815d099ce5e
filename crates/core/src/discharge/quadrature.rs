//! t(M) by quadrature of the regularised time density (docs/model.md §6), inverted for M(t).
//!
//! The discharge time alone comes from adaptive Gauss-Kronrod quadrature, a few dozen
//! evaluations of the density; the piecewise Chebyshev representation of the running integral,
//! which M(t) and t(M) need, is built on the first such question only. A summary or a sweep row
//! never pays for it.

use std::sync::OnceLock;

use super::Trajectory;
use super::regularisation::Regularisation;
use crate::SolveError;
use crate::chebyshev::PiecewiseIntegral;
use crate::gauss_kronrod;

/// The discharge as the running integral of dt/dv in the smooth variable v.
#[derive(Debug, Clone)]
pub struct Quadrature {
    map: Regularisation,
    tolerance: f64,
    /// T (s).
    total: f64,
    /// Evaluations made for T.
    total_evaluations: usize,
    /// The running integral, built when first needed.
    integral: OnceLock<PiecewiseIntegral>,
}

impl Quadrature {
    /// Integrate the time density of `map` to relative `tolerance`.
    pub fn solve(map: Regularisation, tolerance: f64) -> Result<Self, SolveError> {
        let (a, b) = Self::interval(&map);
        let fast = gauss_kronrod::integrate(|v| map.time_density(v), a, b, tolerance)
            .filter(|(total, _)| *total > 0.0);
        let integral = OnceLock::new();
        let (total, total_evaluations) = match fast {
            Some(found) => found,
            None => {
                // Not smooth enough for one rule: the adaptive representation gives T itself.
                let built = Self::build(&map, tolerance)?;
                let total = built.total();
                let _ = integral.set(built);
                (total, 0)
            }
        };
        Ok(Self {
            map,
            tolerance,
            total,
            total_evaluations,
            integral,
        })
    }

    fn interval(map: &Regularisation) -> (f64, f64) {
        if map.increases() {
            (map.start(), map.end())
        } else {
            (map.end(), map.start())
        }
    }

    fn build(map: &Regularisation, tolerance: f64) -> Result<PiecewiseIntegral, SolveError> {
        let (a, b) = Self::interval(map);
        PiecewiseIntegral::build(|v| map.time_density(v), a, b, tolerance)
    }

    /// The running integral. The density passed the Gauss-Kronrod test at the tolerance, so its
    /// representation converges; were it not to, a looser tolerance is taken, and as a last
    /// resort a constant density with the same total (M(t) then linear in v), rather than none.
    fn integral(&self) -> &PiecewiseIntegral {
        self.integral.get_or_init(|| {
            let mut tolerance = self.tolerance;
            while tolerance <= 1e-2 {
                if let Ok(built) = Self::build(&self.map, tolerance) {
                    return built;
                }
                tolerance *= 10.0;
            }
            let (a, b) = Self::interval(&self.map);
            PiecewiseIntegral::constant(a, b, self.total)
        })
    }
}

impl Trajectory for Quadrature {
    fn duration(&self) -> f64 {
        self.total
    }

    fn evaluations(&self) -> usize {
        self.total_evaluations
            + self
                .integral
                .get()
                .map_or(0, PiecewiseIntegral::evaluations)
    }

    fn height_at(&self, time: f64) -> f64 {
        let integral = self.integral();
        // Times in the units of the representation's own total (which agrees with T to the
        // tolerance), so that t = T is the end exactly.
        let scaled = time * (integral.total() / self.total);
        let v = if self.map.increases() {
            integral.invert(scaled)
        } else {
            integral.invert(integral.total() - scaled)
        };
        self.map.height(v)
    }

    fn time_at(&self, height: f64) -> f64 {
        let integral = self.integral();
        let v = self.map.variable_at(height);
        let running = if self.map.increases() {
            integral.running(v)
        } else {
            integral.total() - integral.running(v)
        };
        running * (self.total / integral.total())
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        self.map.flow_rate(self.height_at(time))
    }
}
