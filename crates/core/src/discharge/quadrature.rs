//! t(M) by quadrature of the regularised time density (docs/model.md §6), inverted for M(t).
//!
//! The discharge time alone comes from adaptive Gauss-Kronrod quadrature, a few dozen
//! evaluations of the density; the representation of the running integral that M(t) and t(M)
//! need is built on the first such question ([`RunningTime`]).

use super::Trajectory;
use super::regularisation::Regularisation;
use super::running_time::RunningTime;
use crate::SolveError;
use crate::ode::Evaluations;

/// The discharge as the running integral of dt/dv in the smooth variable v.
#[derive(Debug, Clone)]
pub struct Quadrature {
    map: Regularisation,
    time: RunningTime,
}

impl Quadrature {
    /// Integrate the time density of `map` to relative `tolerance`.
    pub fn solve(map: Regularisation, tolerance: f64) -> Result<Self, SolveError> {
        let (a, b) = Self::interval(&map);
        let time = RunningTime::new(|v| map.time_density(v), a, b, tolerance)?;
        Ok(Self { map, time })
    }

    fn interval(map: &Regularisation) -> (f64, f64) {
        if map.increases() {
            (map.start(), map.end())
        } else {
            (map.end(), map.start())
        }
    }

    fn density(&self) -> impl Fn(f64) -> f64 + '_ {
        |v| self.map.time_density(v)
    }
}

impl Trajectory for Quadrature {
    fn duration(&self) -> f64 {
        self.time.total()
    }

    fn evaluations(&self) -> Evaluations {
        Evaluations::rates(self.time.evaluations())
    }

    fn height_at(&self, time: f64) -> f64 {
        let v = if self.map.increases() {
            self.time.invert(self.density(), time)
        } else {
            self.time.invert(self.density(), self.time.total() - time)
        };
        self.map.height(v)
    }

    fn time_at(&self, height: f64) -> f64 {
        let running = self
            .time
            .running(self.density(), self.map.variable_at(height));
        if self.map.increases() {
            running
        } else {
            self.time.total() - running
        }
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        self.map.flow_rate(self.height_at(time))
    }
}
