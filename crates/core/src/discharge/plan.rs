//! A scene's method choice resolved against the balance it solves: quasi-static and inertial
//! methods are separate types, so that no solver has an arm for the other's methods.

use super::Method;
use crate::inertia::Inertia;
use crate::{Model, SolveError};

/// Methods for the quasi-static balance (Eq. 8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuasiStaticMethod {
    /// sqrt(beta) linear in time (affine head).
    ClosedForm,
    /// Chebyshev quadrature of t(M) in the regularised variable.
    Quadrature,
    /// Dormand-Prince 5(4) on the regularised variable.
    Regularised,
    /// Dormand-Prince 5(4) on dM/dt = -Q(M).
    DormandPrince,
    /// RK4 on dM/dt = -Q(M).
    FixedStep,
}

/// Methods for the inertial balance (docs/model.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InertialMethod {
    /// The closed form of Q^2 and quadrature; with `fallback`, Radau where it does not apply.
    Quadrature {
        /// Integrate with Radau IIA where the closed form does not apply (`auto`).
        fallback: bool,
    },
    /// Time integration with `radau`, `rosenbrock` or `dormand_prince`.
    Stepping(Method),
}

/// What will solve a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Plan {
    /// The quasi-static balance with this method.
    QuasiStatic(QuasiStaticMethod),
    /// The inertial balance with this method.
    Inertial(InertialMethod, Inertia),
}

impl Plan {
    /// Resolve `method` (`auto` included) for `model`, or say why it does not apply.
    pub fn resolve(method: Method, model: &Model) -> Result<Self, SolveError> {
        let balance = &model.balance;
        let affine = balance.kappa == 0.0 && balance.rate_dependence.is_none();
        let not = |reason| Err(SolveError::MethodNotApplicable { method, reason });
        if let Some(inertia) = model.inertia {
            let inertial = |m| Ok(Self::Inertial(m, inertia));
            return match method {
                Method::Auto => inertial(InertialMethod::Quadrature { fallback: true }),
                Method::Quadrature => inertial(InertialMethod::Quadrature { fallback: false }),
                Method::Radau | Method::Rosenbrock | Method::DormandPrince => {
                    inertial(InertialMethod::Stepping(method))
                }
                Method::ClosedForm | Method::Regularised | Method::FixedStep => not(
                    "it solves the quasi-static balance; with [balance] inertia = true use auto, \
                     quadrature, radau, rosenbrock or dormand_prince",
                ),
            };
        }
        Ok(Self::QuasiStatic(match method {
            Method::Auto if affine => QuasiStaticMethod::ClosedForm,
            Method::Auto | Method::Quadrature => QuasiStaticMethod::Quadrature,
            Method::ClosedForm if affine => QuasiStaticMethod::ClosedForm,
            Method::ClosedForm => {
                return not(
                    "the head is not affine in the height (it is only when mu = 0 or mu K_w = q B)",
                );
            }
            Method::Regularised => QuasiStaticMethod::Regularised,
            Method::DormandPrince => QuasiStaticMethod::DormandPrince,
            Method::FixedStep => QuasiStaticMethod::FixedStep,
            Method::Rosenbrock | Method::Radau => {
                return not("it integrates the inertial balance: set [balance] inertia = true");
            }
        }))
    }

    /// The user-facing name of the planned method (`auto` resolved as far as the plan knows).
    pub fn method(self) -> Method {
        match self {
            Self::QuasiStatic(QuasiStaticMethod::ClosedForm) => Method::ClosedForm,
            Self::QuasiStatic(QuasiStaticMethod::Quadrature) => Method::Quadrature,
            Self::QuasiStatic(QuasiStaticMethod::Regularised) => Method::Regularised,
            Self::QuasiStatic(QuasiStaticMethod::DormandPrince) => Method::DormandPrince,
            Self::QuasiStatic(QuasiStaticMethod::FixedStep) => Method::FixedStep,
            Self::Inertial(InertialMethod::Quadrature { .. }, _) => Method::Quadrature,
            Self::Inertial(InertialMethod::Stepping(method), _) => method,
        }
    }
}
