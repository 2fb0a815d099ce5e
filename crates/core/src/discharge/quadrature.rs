//! t(M) by adaptive Chebyshev quadrature of the regularised time density, inverted for M(t).

use super::Trajectory;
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
}

impl Trajectory for Quadrature {
    fn duration(&self) -> f64 {
        self.integral.total()
    }

    fn evaluations(&self) -> usize {
        self.integral.evaluations()
    }

    fn height_at(&self, time: f64) -> f64 {
        let v = if self.map.increases() {
            self.integral.invert(time)
        } else {
            self.integral.invert(self.integral.total() - time)
        };
        self.map.height(v)
    }

    fn time_at(&self, height: f64) -> f64 {
        let v = self.map.variable_at(height);
        if self.map.increases() {
            self.integral.running(v)
        } else {
            self.integral.total() - self.integral.running(v)
        }
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        self.map.flow_rate(self.height_at(time))
    }
}
