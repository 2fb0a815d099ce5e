//! The inertial balance (docs/model.md §7): the two-state ODE for (M, Q), stiff, by Rosenbrock.
//!
//! With the column moving as a plug at v = Q/(rho_b A_s) and K = (a M + m_w) v^2/2 (a = 1 plug
//! flow, a = 1/4 the paper's centre-of-mass Eq. B2), the balance divided by v reads, while Q > 0,
//!
//! ```text
//! dM/dt = -Q,   (a M + m_w) dQ/dt = rho_b A_s [c Q^2/(rho_b A_s) + g rho_b A_s (beta(z, Q) - Q^2/K^2)]
//! ```
//!
//! with c = 1/2 (plug flow) or 1/8 (centre of mass), K = sqrt(2 g) rho_o A_o and beta the head of
//! docs/model.md §6 (at the flow's own mu(I) under rheology). Q(0) = 0 when the orifice opens. The
//! relaxation time onto the quasi-static Q is tau = (a M + m_w)(rho_o/rho_b)^2 (A_o/A_s)^2/Q,
//! about 11 ms against a 117 s discharge in the default scene, and it vanishes as M -> 0 without
//! an overweight: the system is stiff, hence the L-stable Rosenbrock pair of
//! [`stepping::rosenbrock`](crate::ode::stepping::rosenbrock).

use nalgebra::{Matrix2, Vector2};

use crate::Model;
use crate::inertia::Inertia;
use crate::ode::radau::ImplicitSystem;
use crate::ode::stepping::StiffSystem;
use crate::ode::{Evaluations, OdeError};

/// The two-state system y = (M, Q) for the integrators, counting its evaluations.
pub struct InertialSystem<'a> {
    model: &'a Model,
    inertia: Inertia,
    /// The smallest mass used in a(M) + m_w: guards stages that overshoot M = 0.
    mass_floor: f64,
    inverse: Matrix2<f64>,
    /// Its right-hand sides and Jacobians: every call, the integrators' and the events' alike
    /// (the factorisations are the integrators' to count).
    pub evaluations: Evaluations,
}

impl<'a> InertialSystem<'a> {
    /// The system of `model` with `inertia`.
    pub fn new(model: &'a Model, inertia: Inertia) -> Self {
        Self {
            model,
            inertia,
            mass_floor: 1e-12 * model.initial_flowing_mass(),
            inverse: Matrix2::identity(),
            evaluations: Evaluations::default(),
        }
    }

    fn column(&self) -> f64 {
        self.model.mass_per_height()
    }

    /// beta(z, Q) and d beta/dQ: the head at the friction the flow sets (docs/model.md §6, §4),
    /// with the friction of |Q| (the integration stops where Q returns to 0, but its stages may
    /// step just past it).
    fn head(&self, z: f64, q: f64) -> (f64, f64) {
        let balance = &self.model.balance;
        let head = balance.head(z);
        match &balance.rate_dependence {
            None => (head, 0.0),
            Some(rate) => {
                let (excess, slope) = rate.excess_and_slope(z, q.abs());
                let dissipation = rate.head.at(z);
                (
                    head - excess * dissipation,
                    -slope * dissipation * q.signum(),
                )
            }
        }
    }

    /// The driving force c Q^2/(rho_b A_s) + g rho_b A_s (beta - Q^2/K^2) (N) and its
    /// derivative in Q (N s/kg), and the moving mass a M + m_w (kg).
    fn drive(&self, y: Vector2<f64>) -> (f64, f64, f64) {
        let (m, q) = (y[0], y[1]);
        let column = self.column();
        let k = self.model.balance.flow_scale;
        let z = m / column;
        let g = self.model.gravity;
        let (head, head_slope) = self.head(z, q);
        let force =
            self.inertia.momentum_factor * q * q / column + g * column * (head - (q / k) * (q / k));
        let force_slope = 2.0 * self.inertia.momentum_factor * q / column
            + g * column * (head_slope - 2.0 * q / (k * k));
        let moving = self.inertia.mass_factor * m.max(self.mass_floor) + self.model.overweight_mass;
        (force, force_slope, moving)
    }

    /// The rounding noise of Q that the balance itself sets at state `y` (kg/s): the drive F is
    /// a sum of large terms (a load head, a friction times its stresses) known to a few ulp, and
    /// the stiff rate dF/dQ damps that noise of dQ/dt into this noise of Q. It is measured, not
    /// guessed: the second difference of F over a step of 64 ulp in Q is rounding noise alone
    /// (F's curvature contributes ~1e-28 of F there). To it adds the noise M's own rounding sets:
    /// the flow follows the Q where F vanishes, which moves by (dF/dM)/(dF/dQ) per kilogram, so
    /// that a few ulp of M are |dF/dM / dF/dQ| 2 eps M of Q (near a mu(I) arrest under a large
    /// load, 1e8 times the Q scale's share of a tight tolerance). Implicit steps cannot resolve Q
    /// below it.
    pub fn flow_noise(&self, y: Vector2<f64>) -> f64 {
        let (m, q) = (y[0], y[1]);
        let step = 64.0 * f64::EPSILON * q.abs().max(f64::MIN_POSITIVE);
        let force = |q: f64| self.drive(Vector2::new(m, q)).0;
        let (f0, slope, _) = self.drive(y);
        if slope == 0.0 {
            return 0.0;
        }
        let roughness = (force(q + step) + force(q - step) - 2.0 * f0).abs();
        let noise = roughness.max(4.0 * f64::EPSILON * f0.abs());
        let mass_slope = self.model.gravity * self.head_slope_in_height(m / self.column(), q);
        ((noise + 2.0 * f64::EPSILON * (mass_slope * m).abs()) / slope).abs()
    }

    /// d beta/dz at height `z` (m) and flow rate `q` (kg/s), the friction that Q sets included
    /// (dimensionless): F changes with M by g d beta/dz (N/kg).
    fn head_slope_in_height(&self, z: f64, q: f64) -> f64 {
        let balance = &self.model.balance;
        balance.head_slope(z)
            - balance
                .rate_dependence
                .as_ref()
                .map_or(0.0, |rate| rate.friction_head_slope(z, q.abs()))
    }

    /// dy/dt = (-Q, rho_b A_s F/(a M + m_w)) (docs/model.md §7). The flow starts from rest with
    /// a positive drive (a scene where nothing flows is never integrated).
    pub fn velocity(&mut self, y: Vector2<f64>) -> Vector2<f64> {
        self.evaluations.rate += 1;
        let (force, _, moving) = self.drive(y);
        Vector2::new(-y[1], self.column() * force / moving)
    }

    /// The Jacobian of [`Self::velocity`], analytic: in Q through d mu/dQ under mu(I), in M
    /// through beta'(z) and, under mu(I), the friction term's slope (a difference quotient would
    /// drown in the rounding of a large load head).
    fn jacobian(&mut self, y: Vector2<f64>) -> Matrix2<f64> {
        self.evaluations.jacobian += 1;
        let model = self.model;
        let column = self.column();
        let m = y[0];
        let (force, force_slope, moving) = self.drive(y);
        let d_flow = column * force_slope / moving;
        let a = if m > self.mass_floor {
            self.inertia.mass_factor
        } else {
            0.0
        };
        // f2 = C F/m with m = a M + m_w: dF/dM = g d beta/dz.
        let head_slope = self.head_slope_in_height(m / column, y[1]);
        let d_mass = column * (model.gravity * head_slope / moving - force * a / (moving * moving));
        Matrix2::new(0.0, -1.0, d_mass, d_flow)
    }
}

impl ImplicitSystem for InertialSystem<'_> {
    fn rate(&mut self, y: Vector2<f64>) -> Vector2<f64> {
        self.velocity(y)
    }

    fn jacobian(&mut self, y: Vector2<f64>) -> Matrix2<f64> {
        InertialSystem::jacobian(self, y)
    }
}

impl StiffSystem<Vector2<f64>> for InertialSystem<'_> {
    fn rate(&mut self, y: Vector2<f64>) -> Vector2<f64> {
        self.velocity(y)
    }

    fn factor(&mut self, y: Vector2<f64>, gamma_h: f64) -> Result<(), OdeError> {
        let w = Matrix2::identity() - self.jacobian(y) * gamma_h;
        self.inverse = w.try_inverse().ok_or(OdeError::Singular {
            what: "I - gamma h J of the inertial balance",
        })?;
        Ok(())
    }

    fn solve(&self, b: Vector2<f64>) -> Vector2<f64> {
        self.inverse * b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::KineticEnergy;
    use crate::Scene;

    /// The paper's scene, the mu(I) example, and the mu(I) example under an applied pressure.
    fn jacobian_scenes() -> Vec<Model> {
        let mu_i = include_str!("../../../../examples/scenes/mu_i.toml");
        let loaded = format!("{mu_i}\n[load]\ntype = \"pressure\"\npressure = 300.0\n");
        vec![
            Scene::paper().resolve().unwrap(),
            Scene::load(mu_i).unwrap().1,
            Scene::load(&loaded).unwrap().1,
        ]
    }

    #[test]
    fn analytic_jacobian_matches_central_differences() {
        for model in jacobian_scenes() {
            jacobian_matches(&model);
        }
    }

    fn jacobian_matches(model: &Model) {
        let mut system = InertialSystem::new(model, Inertia::new(KineticEnergy::PlugFlow));
        let m0 = model.initial_flowing_mass();
        for (m, q) in [
            (m0, 0.5 * model.flow_rate(m0)),
            (0.1 * m0, 1.1 * model.flow_rate(0.1 * m0)),
            (1e-3 * m0, 0.9 * model.flow_rate(1e-3 * m0)),
        ] {
            let y = Vector2::new(m, q);
            let analytic = system.jacobian(y);
            for c in 0..2 {
                let h = 1e-6 * y[c];
                let mut step = Vector2::zeros();
                step[c] = h;
                let numeric = (system.velocity(y + step) - system.velocity(y - step)) / (2.0 * h);
                for r in 0..2 {
                    let scale = numeric[r].abs().max(analytic[(r, c)].abs()).max(1e-300);
                    assert!(
                        (numeric[r] - analytic[(r, c)]).abs() <= 1e-6 * scale,
                        "J[{r},{c}]: {} vs {}",
                        analytic[(r, c)],
                        numeric[r]
                    );
                }
            }
        }
    }
}
