//! Solver choice and tolerance, from a scene's `[solver]` table or the command line.

use serde::{Deserialize, Serialize};
use siloflow_check::FieldError;

use crate::ode::DEFAULT_MAX_STEPS;

/// Default relative tolerance of the discharge time and of M(t) (relative to M0).
pub const DEFAULT_TOLERANCE: f64 = 1e-12;

/// The smallest and largest tolerances accepted.
pub const TOLERANCE_RANGE: (f64, f64) = (1e-15, 1e-2);

/// The largest step budget accepted: ten times the default, about 500 MB of dense output.
pub const MAX_STEP_BUDGET: usize = 10 * DEFAULT_MAX_STEPS;

/// How the discharge M(t) is computed. The names (`snake_case`) are those of scenes, the command
/// line and the outputs.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    Default,
    Serialize,
    Deserialize,
    strum::Display,
    strum::EnumString,
    strum::EnumIter,
    strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Method {
    /// The exact method for the scene: the closed form or the quadrature, and for the inertial
    /// balance the quadrature of its exact squared flow rate, or `radau` where that does not apply.
    #[default]
    Auto,
    /// Classic fixed-step RK4 on dM/dt = -Q(M), stopped at M = M_end + 1e-12 M0.
    FixedStep,
    /// Classic adaptive Dormand-Prince 5(4) on dM/dt = -Q(M) with an event at M = M_end + 1e-12 M0:
    /// the baseline most users know.
    DormandPrince,
    /// Adaptive Dormand-Prince 5(4) on the regularised variable s = sqrt(z - z_end), whose
    /// equation is smooth, with an event at s = 0.
    Regularised,
    /// t(M) by adaptive Chebyshev quadrature after the substitution z = z_end + s^2, inverted for
    /// M(t); with inertia, the same for the exact squared flow rate (docs/model.md §7).
    Quadrature,
    /// sqrt(beta) falling linearly in time: exact when beta is affine in z (docs/model.md §6).
    ClosedForm,
    /// The L-stable Rosenbrock 2(3) pair for the stiff inertial balance (`[balance] inertia = true`).
    Rosenbrock,
    /// Radau IIA of order 5, L-stable and stiffly accurate, for the inertial balance.
    Radau,
}

fn default_tolerance() -> f64 {
    DEFAULT_TOLERANCE
}

fn default_max_steps() -> usize {
    DEFAULT_MAX_STEPS
}

/// The `[solver]` table of a scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverOptions {
    /// The method (default `auto`).
    #[serde(default)]
    pub method: Method,
    /// Relative tolerance of the discharge time and of M(t) (relative to M0), in [1e-15, 1e-2].
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// The steps a stepping method may take before it stops with `step_limit`, in
    /// [1, 5 000 000] (default 500 000); the quadratures and closed forms take none.
    #[serde(default = "default_max_steps")]
    pub max_steps: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            tolerance: DEFAULT_TOLERANCE,
            max_steps: DEFAULT_MAX_STEPS,
        }
    }
}

impl SolverOptions {
    /// The options after checking the tolerance and the step budget (field paths relative to
    /// `[solver]`).
    pub fn checked(self) -> Result<Self, FieldError> {
        let (lo, hi) = TOLERANCE_RANGE;
        if !(self.tolerance >= lo && self.tolerance <= hi) {
            return Err(FieldError::new(
                "tolerance",
                self.tolerance,
                &format!("in [{lo:e}, {hi:e}] (relative)"),
            ));
        }
        if !(1..=MAX_STEP_BUDGET).contains(&self.max_steps) {
            return Err(FieldError::new(
                "max_steps",
                self.max_steps as f64,
                &format!("in [1, {MAX_STEP_BUDGET}] (steps)"),
            ));
        }
        Ok(self)
    }
}
