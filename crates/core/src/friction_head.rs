//! The head a unit of effective friction removes, D = F_d/(mu_eff rho_b g A_s) (docs/model.md
//! §4): the one place where the stresses become the dissipated force of Eq. (5).
//!
//! With A_1 = P z, A_2 = P H_c (docs/model.md §4; in a cylinder A_1 = pi D_s z and
//! A_2 = 2 pi R_s (R_s - h/2) = 2 A_s (1 - h/D_s)), x = b z, p = P_t/(rho_b g), P/A_s = 4/D_h
//! and the slice stresses of §3,
//!
//! ```text
//! upper column:    <sigma_rr> A_1 / (rho_b g A_s)        = (4/D_h) K_w z (z phi2(x) + p phi1(x))
//! converging zone: alpha sigma_zz_bott A_2 / (rho_b g A_s) = alpha (A_2/A_s) (z phi1(x) + p e^{-x})
//! ```
//!
//! The constant-friction head of [`crate::Balance`] is z + p - mu_eff D with these terms expanded
//! into its coefficients 1 - q and kappa (§6); mu(I) evaluates D itself ([`crate::rheology`]), and
//! the energy budget charges mu_eff D rho_b g A_s ([`crate::budget`]).

use siloflow_pressure::{SliceSolution, phi1, phi2};

use crate::geometry::ConvergingZone;
use crate::walls::WallShares;

/// D(z) of one scene, in plain numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionHead {
    /// (4/D_h) K_d (1/m): K_w when the walls are alike (§4).
    wall_weight: f64,
    /// alpha A_2/A_s (2 alpha (1 - h/D_s) in a cylinder).
    converging_weight: f64,
    /// b = 4B/D_h (1/m).
    decay_rate: f64,
    /// p = P_t/(rho_b g) (m).
    load_head: f64,
}

/// The two terms of D at one height (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionHeadParts {
    /// The upper column's wall friction, <sigma_rr> A_1/(rho_b g A_s).
    pub upper: f64,
    /// The converging zone's, alpha sigma_zz_bott A_2/(rho_b g A_s).
    pub converging: f64,
}

impl FrictionHead {
    /// D for the stresses `stresses`, the converging-zone factor `alpha`, the converging zone
    /// `zone` and the walls' shares `walls` (the upper column charged at K_d, §4).
    pub fn new(
        stresses: &SliceSolution,
        alpha: f64,
        zone: &ConvergingZone,
        walls: &WallShares,
    ) -> Self {
        Self {
            wall_weight: 4.0 / stresses.hydraulic_diameter * walls.dissipative_stress_ratio,
            converging_weight: zone.wall_factor * alpha * zone.share(),
            decay_rate: stresses.decay_rate(),
            load_head: stresses.top_pressure / stresses.unit_weight,
        }
    }

    /// This D under the load head `load_head` = P/(rho_b g) (m) on the column's top instead.
    pub fn under(self, load_head: f64) -> Self {
        Self { load_head, ..self }
    }

    /// Both terms at column height `z` (m).
    pub fn parts(&self, z: f64) -> FrictionHeadParts {
        let x = self.decay_rate * z;
        let p = self.load_head;
        FrictionHeadParts {
            upper: self.wall_weight * z * (z * phi2(x) + p * phi1(x)),
            converging: self.converging_weight * (z * phi1(x) + p * (-x).exp()),
        }
    }

    /// D(z) (m).
    pub fn at(&self, z: f64) -> f64 {
        let parts = self.parts(z);
        parts.upper + parts.converging
    }

    /// dD/dz (dimensionless), with d(z phi1(bz))/dz = e^{-bz}, d(z^2 phi2(bz))/dz = z phi1(bz)
    /// and d(p z phi1(bz))/dz = p e^{-bz}: `w (z phi1 + p e^{-x}) + c e^{-x} (1 - b p)`.
    pub fn slope(&self, z: f64) -> f64 {
        let (b, p) = (self.decay_rate, self.load_head);
        let x = b * z;
        let decay = (-x).exp();
        self.wall_weight * (z * phi1(x) + p * decay)
            + self.converging_weight * decay * (1.0 - b * p)
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use crate::Scene;
    use crate::geometry::Section;

    /// The scenes of every pressure law, with and without a load, a tall column among them.
    fn scenes() -> Vec<Scene> {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenes/");
        [
            "walker.toml",
            "janssen.toml",
            "applied_pressure.toml",
            "overweight.toml",
            "square.toml",
        ]
        .iter()
        .map(|name| {
            Scene::from_toml(&std::fs::read_to_string(format!("{dir}{name}")).unwrap()).unwrap()
        })
        .chain([Scene::paper()])
        .collect()
    }

    /// D against Eq. (5) written with the stresses and the areas themselves: mu_eff = 1,
    /// <sigma_rr> A_1 + alpha sigma_zz_bott A_2 over rho_b g A_s, with A_1 = pi D_s z and
    /// A_2 = 2 pi R_s (R_s - h/2) in a cylinder, A_1 = 2 (W + D) z and A_2 = 2 (W + D) H_c in a
    /// box, H_c the larger of (W - h)/2 and (D - l)/2 (docs/model.md §4).
    #[test]
    fn the_head_is_the_force_of_eq_5_over_the_column_weight() {
        for scene in scenes() {
            let model = scene.resolve().unwrap();
            let head = model.friction_head();
            let s = &model.stresses;
            let (h, l) = (model.orifice.effective_size, model.orifice.effective_length);
            let (area, perimeter, band) = match model.section {
                Section::Circle { diameter } => {
                    let r_s = diameter / 2.0;
                    (PI * r_s * r_s, PI * diameter, r_s - h / 2.0)
                }
                Section::Rectangle { width, depth, .. } => (
                    width * depth,
                    2.0 * (width + depth),
                    f64::max((width - h) / 2.0, (depth - l) / 2.0),
                ),
            };
            let weight = model.bulk_density * model.gravity * area;
            for i in 1..=40 {
                let z = model.initial_height * f64::from(i) / 10.0;
                let upper = s.sigma_rr_mean(z) * perimeter * z / weight;
                let converging =
                    model.friction.alpha * s.sigma_zz_bottom(z) * perimeter * band / weight;
                let parts = head.parts(z);
                assert!((parts.upper / upper - 1.0).abs() < 1e-13, "{z}: {parts:?}");
                assert!((parts.converging / converging - 1.0).abs() < 1e-13, "{z}");
            }
        }
    }

    /// The constant-friction head of the balance is z + p - mu_eff D (docs/model.md §6), at
    /// heights from a tenth of the fill to four fills (the tall-column form beyond x = 1).
    #[test]
    fn the_balance_is_the_column_and_load_heads_less_the_friction_head() {
        for scene in scenes() {
            let model = scene.resolve().unwrap();
            let head = model.friction_head();
            let balance = &model.balance;
            for i in 1..=40 {
                let z = model.initial_height * f64::from(i) / 10.0;
                let expected = z + balance.load_head - model.friction.mu * head.at(z);
                let scale = z + balance.load_head + model.friction.mu * head.at(z);
                let error = (balance.head(z) - expected).abs() / scale;
                assert!(error < 1e-13, "{z}: {} against {expected}", balance.head(z));
            }
        }
    }

    /// dD/dz against a central difference of D.
    #[test]
    fn the_slope_is_the_derivative_of_the_head() {
        for scene in scenes() {
            let model = scene.resolve().unwrap();
            let head = model.friction_head();
            for i in 1..=20 {
                let z = model.initial_height * f64::from(i) / 10.0;
                let dz = 1e-5 * z;
                let difference = (head.at(z + dz) - head.at(z - dz)) / (2.0 * dz);
                assert!((head.slope(z) / difference - 1.0).abs() < 1e-8, "{z}");
            }
        }
    }
}
