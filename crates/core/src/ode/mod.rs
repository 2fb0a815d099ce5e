//! General ODE integrators, with nothing of silos in them: explicit Runge-Kutta pairs and the
//! Rosenbrock pair ([`stepping`]), and Radau IIA of order 5 ([`radau`]). The discharge solvers and
//! the inertial system use them; they use neither, and report their stops as [`OdeError`].

mod error;
mod evaluations;
pub mod radau;
pub mod stepping;

pub use error::OdeError;
pub use evaluations::Evaluations;

/// The steps one integration may take by default before it gives up: with two states and dense
/// output, about 50 MB.
pub const DEFAULT_MAX_STEPS: usize = 500_000;
