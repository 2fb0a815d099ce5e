//! The discharge when a reach bounds the head (docs/model.md §16): while the flowing column is
//! taller than z_r the orifice feels the head beta(z_r), so Q is constant and z falls linearly;
//! from z_r on the discharge is the paper's, of a column filled to z_r.
//!
//! ```text
//! t_r = rho_b A_s (z0 - z_r)/Q_r,    z(t) = z_r + (z0 - z_r)(1 - t/t_r)    (t <= t_r)
//! z(t) = z_below(t - t_r)                                                   (t > t_r)
//! ```

use std::sync::Arc;

use super::Trajectory;
use crate::ode::Evaluations;

/// A constant-rate plateau down to z_r, then the discharge below the reach.
#[derive(Debug)]
pub struct BoundedHead {
    /// z0 (m).
    initial_height: f64,
    /// z_r (m).
    reach_height: f64,
    /// Q_r = Q(z_r) (kg/s).
    plateau_flow_rate: f64,
    /// t_r, when the free surface reaches z_r (s).
    plateau_time: f64,
    /// The discharge of the column filled to z_r.
    below: Arc<dyn Trajectory>,
}

impl BoundedHead {
    /// The plateau from `initial_height` down to `reach_height` at `plateau_flow_rate` > 0 for a
    /// column of `mass_per_height` = rho_b A_s (kg/m), followed by `below`.
    pub fn new(
        initial_height: f64,
        reach_height: f64,
        plateau_flow_rate: f64,
        mass_per_height: f64,
        below: Arc<dyn Trajectory>,
    ) -> Self {
        Self {
            initial_height,
            reach_height,
            plateau_flow_rate,
            plateau_time: mass_per_height * (initial_height - reach_height) / plateau_flow_rate,
            below,
        }
    }
}

impl Trajectory for BoundedHead {
    fn duration(&self) -> f64 {
        self.plateau_time + self.below.duration()
    }

    fn height_at(&self, time: f64) -> f64 {
        if time < self.plateau_time {
            let left = 1.0 - time / self.plateau_time;
            left.mul_add(self.initial_height - self.reach_height, self.reach_height)
        } else if time == self.plateau_time {
            self.reach_height
        } else {
            self.below.height_at(time - self.plateau_time)
        }
    }

    fn time_at(&self, height: f64) -> f64 {
        if height >= self.reach_height {
            let fallen = (self.initial_height - height) / (self.initial_height - self.reach_height);
            fallen * self.plateau_time
        } else {
            self.plateau_time + self.below.time_at(height)
        }
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        if time <= self.plateau_time {
            self.plateau_flow_rate
        } else {
            self.below.flow_rate_at(time - self.plateau_time)
        }
    }

    fn evaluations(&self) -> Evaluations {
        Evaluations::rates(1) + self.below.evaluations()
    }
}
