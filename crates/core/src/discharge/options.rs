//! Solver choice and tolerance, from a scene's `[solver]` table or the command line.

use serde::{Deserialize, Serialize};
use siloflow_pressure::FieldError;

/// Default relative tolerance of the discharge time and of M(t) (relative to M0).
pub const DEFAULT_TOLERANCE: f64 = 1e-12;

/// The smallest and largest tolerances accepted.
pub const TOLERANCE_RANGE: (f64, f64) = (1e-15, 1e-2);

/// How the discharge M(t) is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The closed form when the head is affine in the height, the quadrature otherwise.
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
    /// M(t).
    Quadrature,
    /// sqrt(beta) falling linearly in time: exact when beta is affine in z (model notes §6).
    ClosedForm,
    /// The L-stable Rosenbrock 2(3) pair for the stiff inertial balance (`[balance] inertia = true`).
    Rosenbrock,
}

impl Method {
    /// Every method, in the order the accuracy report lists them.
    pub const ALL: [Method; 7] = [
        Method::Auto,
        Method::FixedStep,
        Method::DormandPrince,
        Method::Regularised,
        Method::Quadrature,
        Method::ClosedForm,
        Method::Rosenbrock,
    ];

    /// The snake_case name used in scenes and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::FixedStep => "fixed_step",
            Self::DormandPrince => "dormand_prince",
            Self::Regularised => "regularised",
            Self::Quadrature => "quadrature",
            Self::ClosedForm => "closed_form",
            Self::Rosenbrock => "rosenbrock",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;

    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|m| m.name()).collect();
                format!(
                    "unknown method `{name}`: expected one of {}",
                    names.join(", ")
                )
            })
    }
}

fn default_tolerance() -> f64 {
    DEFAULT_TOLERANCE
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
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            tolerance: DEFAULT_TOLERANCE,
        }
    }
}

impl SolverOptions {
    /// The options after checking the tolerance range (field path relative to `[solver]`).
    pub fn checked(self) -> Result<Self, FieldError> {
        let (lo, hi) = TOLERANCE_RANGE;
        if self.tolerance >= lo && self.tolerance <= hi {
            Ok(self)
        } else {
            Err(FieldError::new(
                "tolerance",
                self.tolerance,
                &format!("in [{lo:e}, {hi:e}] (relative)"),
            ))
        }
    }
}
