//! What an integration cost, by kind of work.

use std::ops::{Add, AddAssign};

/// Evaluations made by an integration (or a whole solve), by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Evaluations {
    /// Right-hand sides f(y).
    pub rate: usize,
    /// Jacobians df/dy.
    pub jacobian: usize,
    /// Factorisations of an iteration matrix (Rosenbrock's W = I - d h J, Radau's Newton matrix).
    pub factorisations: usize,
}

impl Evaluations {
    /// `rate` right-hand sides and nothing else.
    pub fn rates(rate: usize) -> Self {
        Self {
            rate,
            ..Self::default()
        }
    }

    /// Calls into the system: right-hand sides and Jacobians.
    pub fn system_calls(&self) -> usize {
        self.rate + self.jacobian
    }
}

impl Add for Evaluations {
    type Output = Self;

    fn add(self, other: Self) -> Self {
        Self {
            rate: self.rate + other.rate,
            jacobian: self.jacobian + other.jacobian,
            factorisations: self.factorisations + other.factorisations,
        }
    }
}

impl AddAssign for Evaluations {
    fn add_assign(&mut self, other: Self) {
        *self = *self + other;
    }
}
