//! Building a scene in code, no TOML needed, starting from the paper's silo.

use siloflow_check::FieldError;
use siloflow_dissipation::DissipationLaw;
use siloflow_pressure::PressureLaw;

use crate::load::Load;
use crate::orifice::Orifice;
use crate::scene::Silo;
use crate::{BalanceOptions, Model, Scene, SolverOptions};

/// A [`Scene`] under construction; every field starts at the paper's value ([`Scene::paper`]).
///
/// ```
/// use siloflow_core::{Circle, Discharge, Scene};
/// use siloflow_dissipation::QuasiStatic;
///
/// let model = Scene::builder()
///     .silo_diameter(0.1)                  // m
///     .fill_height(0.5)                    // m
///     .orifice(Circle::new(0.02))          // m
///     .dissipation(QuasiStatic { mu: 0.2, alpha: 2.5 })
///     .resolve()?;
/// let discharge = Discharge::solve(&model, 1e-10)?;
/// let q = model.flow_rate(0.5 * model.initial_flowing_mass());     // kg/s, Eq. (8)
/// let t = discharge.discharge_time();                      // s
/// let grid: Vec<f64> = (0..=10).map(|i| discharge.mass_at(t * i as f64 / 10.0)).collect();
/// assert!(q > 0.0 && grid[0] == model.initial_flowing_mass() && grid[10] == 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// A quasi-two-dimensional cell, 80 mm wide and 5 mm deep, with a slot across its depth
/// (docs/model.md §1-§4): M0 = rho_b W D z0.
///
/// ```
/// use siloflow_core::{BalanceOptions, ConvergingZoneKind, Discharge, Scene, Slot};
/// use siloflow_dissipation::QuasiStatic;
///
/// let model = Scene::builder()
///     .rectangular_silo(0.08, 0.005)       // W, D (m)
///     .plate_friction(0.15)                // glass plates
///     .fill_height(0.15)                   // m
///     .orifice(Slot::across(0.008))        // w (m)
///     .balance(BalanceOptions {            // the chosen closure (docs/model.md §4, §16)
///         head_reach: Some(1.43),
///         converging_zone: ConvergingZoneKind::Orifice,
///         ..BalanceOptions::default()
///     })
///     .dissipation(QuasiStatic { mu: 0.08, alpha: 5.003 })
///     .resolve()?;
/// assert!((model.initial_flowing_mass() - 1475.0 * 0.08 * 0.005 * 0.15).abs() < 1e-15);
/// assert!(Discharge::solve(&model, 1e-12)?.discharge_time() > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct SceneBuilder {
    scene: Scene,
}

impl Scene {
    /// A builder starting from the paper's silo.
    pub fn builder() -> SceneBuilder {
        SceneBuilder {
            scene: Scene::paper(),
        }
    }
}

impl SceneBuilder {
    /// D_s, the diameter of a cylindrical silo (m).
    pub fn silo_diameter(mut self, diameter: f64) -> Self {
        let fill = self.scene.silo;
        self.scene.silo = Silo {
            fill_height: fill.fill_height,
            initial_mass: fill.initial_mass,
            ..Silo::cylinder(diameter, 0.0)
        };
        self
    }

    /// A rectangular silo of `width` W by `depth` D (m), its walls all of the pressure law's
    /// friction.
    pub fn rectangular_silo(mut self, width: f64, depth: f64) -> Self {
        let fill = self.scene.silo;
        self.scene.silo = Silo {
            fill_height: fill.fill_height,
            initial_mass: fill.initial_mass,
            ..Silo::rectangular(width, depth, 0.0)
        };
        self
    }

    /// mu_wall of a rectangular silo's two plates, where it differs from the pressure law's.
    pub fn plate_friction(mut self, friction: f64) -> Self {
        self.scene.silo.plate_friction = Some(friction);
        self
    }

    /// A rectangular silo periodic across its depth: a slab without plates (docs/model.md §1).
    pub fn periodic_depth(mut self) -> Self {
        self.scene.silo.periodic_depth = true;
        self
    }

    /// z(0), the fill height (m); replaces an initial mass.
    pub fn fill_height(mut self, height: f64) -> Self {
        self.scene.silo.fill_height = Some(height);
        self.scene.silo.initial_mass = None;
        self
    }

    /// M(0), the initial mass (kg); replaces a fill height.
    pub fn initial_mass(mut self, mass: f64) -> Self {
        self.scene.silo.initial_mass = Some(mass);
        self.scene.silo.fill_height = None;
        self
    }

    /// d, the grain diameter (m).
    pub fn grain_diameter(mut self, diameter: f64) -> Self {
        self.scene.material.grain_diameter = diameter;
        self
    }

    /// rho_b, the bulk density (kg/m^3).
    pub fn bulk_density(mut self, density: f64) -> Self {
        self.scene.material.bulk_density = density;
        self
    }

    /// rho_p, the particle density (kg/m^3), or `None`.
    pub fn particle_density(mut self, density: Option<f64>) -> Self {
        self.scene.material.particle_density = density;
        self
    }

    /// g (m/s^2).
    pub fn gravity(mut self, gravity: f64) -> Self {
        self.scene.material.gravity = gravity;
        self
    }

    /// The orifice shape.
    pub fn orifice(mut self, orifice: impl Orifice + 'static) -> Self {
        self.scene.orifice = Box::new(orifice);
        self
    }

    /// The pressure law.
    pub fn pressure(mut self, law: impl PressureLaw + 'static) -> Self {
        self.scene.pressure = Box::new(law);
        self
    }

    /// The dissipation law.
    pub fn dissipation(mut self, law: impl DissipationLaw + 'static) -> Self {
        self.scene.dissipation = Box::new(law);
        self
    }

    /// A top load.
    pub fn load(mut self, load: impl Load + 'static) -> Self {
        self.scene.load = Some(Box::new(load));
        self
    }

    /// Solver method and tolerance.
    pub fn solver(mut self, options: SolverOptions) -> Self {
        self.scene.solver = options;
        self
    }

    /// The balance's options: inertia, the head's reach, the converging zone (`[balance]`).
    pub fn balance(mut self, options: BalanceOptions) -> Self {
        self.scene.balance = options;
        self
    }

    /// The scene.
    pub fn build(self) -> Scene {
        self.scene
    }

    /// The scene checked and resolved.
    pub fn resolve(self) -> Result<Model, FieldError> {
        self.scene.resolve()
    }
}
