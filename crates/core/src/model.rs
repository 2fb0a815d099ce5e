//! A resolved scene: every law evaluated once, every field checked, plain numbers only.

use std::f64::consts::PI;

use siloflow_check::{self as check, FieldError};
use siloflow_dissipation::Friction;
use siloflow_pressure::SliceSolution;

use crate::inertia::Inertia;
use crate::orifice::EffectiveOrifice;
use crate::rheology::RateDependence;
use crate::{Balance, Scene, geometry};

/// The numbers the balance and the solvers need, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    /// D_s (m).
    pub silo_diameter: f64,
    /// A_s = pi D_s^2/4 (m^2).
    pub silo_area: f64,
    /// d (m).
    pub grain_diameter: f64,
    /// rho_b (kg/m^3).
    pub bulk_density: f64,
    /// rho_p (kg/m^3), when given.
    pub particle_density: Option<f64>,
    /// g (m/s^2).
    pub gravity: f64,
    /// The effective orifice (docs/model.md §2).
    pub orifice: EffectiveOrifice,
    /// The stresses of the pressure law (docs/model.md §3).
    pub stresses: SliceSolution,
    /// The effective friction of the dissipation law (docs/model.md §4).
    pub friction: Friction,
    /// z(0) (m).
    pub initial_height: f64,
    /// m_w, the mass of a free overweight moving with the column (kg); 0 without one.
    pub overweight_mass: f64,
    /// The inertial balance (docs/model.md §7), when `[balance] inertia = true`.
    pub inertia: Option<Inertia>,
    /// The energy balance in plain coefficients (docs/model.md §6).
    pub balance: Balance,
}

impl Model {
    /// Check `scene` and resolve its laws.
    pub fn new(scene: &Scene) -> Result<Self, FieldError> {
        let silo_diameter = check::in_range("silo.diameter", scene.silo.diameter, 1e-6, 1e4, "m")?;
        let material = &scene.material;
        let grain_diameter = check::in_range(
            "material.grain_diameter",
            material.grain_diameter,
            1e-9,
            10.0,
            "m",
        )?;
        let bulk_density = check::in_range(
            "material.bulk_density",
            material.bulk_density,
            1e-3,
            1e5,
            "kg/m^3",
        )?;
        if grain_diameter >= silo_diameter {
            return Err(FieldError::new(
                "material.grain_diameter",
                grain_diameter,
                &format!("< silo.diameter = {silo_diameter} (m): a grain must fit in the silo"),
            ));
        }
        let gravity = check::in_range("material.gravity", material.gravity, 1e-6, 1e4, "m/s^2")?;
        let particle_density = match material.particle_density {
            None => None,
            Some(rho) => {
                let rho = check::in_range("material.particle_density", rho, 1e-3, 1e5, "kg/m^3")?;
                if rho < bulk_density {
                    return Err(FieldError::new(
                        "material.particle_density",
                        rho,
                        &format!(">= material.bulk_density = {bulk_density} (kg/m^3)"),
                    ));
                }
                Some(rho)
            }
        };
        let initial_height = scene.silo.initial_height(bulk_density)?;
        if initial_height < grain_diameter {
            let (field, value) = match scene.silo.initial_mass {
                Some(mass) => ("silo.initial_mass", mass),
                None => ("silo.fill_height", initial_height),
            };
            return Err(FieldError::new(
                field,
                value,
                &format!(
                    "a column at least one grain deep: fill height >= material.grain_diameter = \
                     {grain_diameter} (m)"
                ),
            ));
        }
        let orifice = scene
            .orifice
            .effective(grain_diameter, silo_diameter)
            .map_err(|e| e.within("orifice"))?;
        let coefficients = scene
            .pressure
            .coefficients()
            .map_err(|e| e.within("pressure"))?;
        let friction = scene
            .dissipation
            .friction()
            .map_err(|e| e.within("dissipation"))?;
        scene.solver.checked().map_err(|e| e.within("solver"))?;
        let silo_area = geometry::circle_area(silo_diameter);
        let (top_pressure, overweight_mass) = match &scene.load {
            None => (0.0, 0.0),
            Some(load) => (
                load.top_pressure(silo_area, gravity)
                    .map_err(|e| e.within("load"))?,
                load.moving_mass(),
            ),
        };
        let stresses = SliceSolution {
            coefficients,
            silo_diameter,
            unit_weight: bulk_density * gravity,
            top_pressure,
        };
        let mut balance = Self::balance(
            silo_diameter,
            gravity,
            bulk_density,
            &orifice,
            &stresses,
            &friction,
        );
        if friction.rheology.is_some() {
            let particle_density = particle_density.ok_or_else(|| {
                FieldError::missing(
                    "material.particle_density",
                    "given (kg/m^3): dissipation type mu_i needs it for the inertial number",
                )
            })?;
            balance.rate_dependence = Some(RateDependence {
                friction,
                wall_weight: 4.0 / silo_diameter * stresses.coefficients.wall_stress_ratio,
                converging_weight: 2.0
                    * friction.alpha
                    * geometry::converging_share(orifice.effective_size, silo_diameter),
                stresses,
                // I = v d sqrt(rho_p)/(R_s sqrt(<sigma_rr>)) with v = Q/(rho_b A_s), §4.
                inertial_scale: grain_diameter * particle_density.sqrt()
                    / (bulk_density * PI * silo_diameter.powi(3) / 8.0),
                flow_scale: balance.flow_scale,
            });
        }
        Ok(Self {
            silo_diameter,
            silo_area,
            grain_diameter,
            bulk_density,
            particle_density,
            gravity,
            orifice,
            stresses,
            friction,
            initial_height,
            overweight_mass,
            inertia: scene
                .balance
                .inertia
                .then(|| Inertia::new(scene.balance.kinetic_energy)),
            balance,
        })
    }

    /// The coefficients of beta (docs/model.md §6; see [`Balance`]).
    fn balance(
        silo_diameter: f64,
        gravity: f64,
        bulk_density: f64,
        orifice: &EffectiveOrifice,
        stresses: &SliceSolution,
        friction: &Friction,
    ) -> Balance {
        let Friction { mu, alpha, .. } = *friction;
        let flow_scale =
            (2.0 * gravity).sqrt() * orifice.density_ratio * bulk_density * orifice.area;
        let b = stresses.coefficients.redirection_factor;
        let k_w = stresses.coefficients.wall_stress_ratio;
        // 1 - q = (1 - 2 mu alpha) + 2 mu alpha h/D_s: one rounding when q is close to 1.
        let two_mu_alpha = 2.0 * mu * alpha;
        let one_minus_q =
            two_mu_alpha.mul_add(orifice.effective_size / silo_diameter, 1.0 - two_mu_alpha);
        // mu K_w - q B = (mu K_w - B) + B (1 - q).
        let kappa = 4.0 / silo_diameter * (mu.mul_add(k_w, -b) + b * one_minus_q);
        // s = 1 - mu K_w/B = (B - mu K_w)/B, the tall-column slope of Eq. (17).
        let tall_column_slope = if b > 0.0 {
            (-mu).mul_add(k_w, b) / b
        } else {
            0.0
        };
        Balance {
            one_minus_q,
            kappa,
            tall_column_slope,
            decay_rate: stresses.decay_rate(),
            load_head: stresses.top_pressure / (bulk_density * gravity),
            flow_scale,
            rate_dependence: None,
        }
    }

    /// The largest mass a question about this model may name (kg): that of the tallest column a
    /// scene may hold, [`crate::FILL_HEIGHT_RANGE`]'s upper end.
    pub fn largest_mass(&self) -> f64 {
        self.mass_at_height(crate::FILL_HEIGHT_RANGE.1)
    }

    /// M(0) = rho_b A_s z(0) (kg).
    pub fn initial_mass(&self) -> f64 {
        self.mass_at_height(self.initial_height)
    }

    /// M = rho_b A_s z (kg), Eq. (2).
    pub fn mass_at_height(&self, height: f64) -> f64 {
        self.bulk_density * self.silo_area * height
    }

    /// z = M/(rho_b A_s) (m), Eq. (2).
    pub fn height_of_mass(&self, mass: f64) -> f64 {
        mass / (self.bulk_density * self.silo_area)
    }

    /// Q(M), the quasi-static flow rate with mass `mass` in the silo (kg/s), Eq. (8).
    pub fn flow_rate(&self, mass: f64) -> f64 {
        self.balance.flow_rate(self.height_of_mass(mass))
    }

    /// q = 2 mu alpha (1 - h/D_s) (docs/model.md §6): the silo empties if q < 1.
    pub fn converging_friction_number(&self) -> f64 {
        1.0 - self.balance.one_minus_q
    }
}
