//! t(M) by adaptive Chebyshev quadrature of the regularised time density, inverted for M(t).

use super::regularisation::Regularisation;
use crate::SolveError;
use crate::chebyshev::PiecewiseIntegral;

/// The discharge as the running integral of dt/dv in the smooth variable v.
#[derive(Debug, Clone, PartialEq)]
pub struct Quadrature {
    map: Regularisation,
    integral: PiecewiseIntegral,
}

impl Quadrature {
    /// Integrate the time density of `map` to relative `tolerance`.
    pub fn solve(map: Regularisation, tolerance: f64) -> Result<Self, SolveError> {
        let (a, b) = if map.increases() {
            (map.start(), map.end())
        } else {
            (map.end(), map.start())
        };
        let integral = PiecewiseIntegral::build(|v| map.time_density(v), a, b, tolerance)?;
        Ok(Self { map, integral })
    }

    /// The discharge time (s).
    pub fn discharge_time(&self) -> f64 {
        self.integral.total()
    }

    /// Flow-rate evaluations made.
    pub fn evaluations(&self) -> usize {
        self.integral.evaluations()
    }

    /// The column height at time `time` in (0, T) (m).
    pub fn height_at(&self, time: f64) -> f64 {
        let v = if self.map.increases() {
            self.integral.invert(time)
        } else {
            self.integral.invert(self.integral.total() - time)
        };
        self.map.height(v)
    }

    /// The time at which the column height is `height`, between z_e and z0 (s).
    pub fn time_at(&self, height: f64) -> f64 {
        let v = self.map.variable_at(height);
        if self.map.increases() {
            self.integral.running(v)
        } else {
            self.integral.total() - self.integral.running(v)
        }
    }
}
