//! Scenes: the silo, the grains, the orifice and the models, as written in TOML or built in code.

use serde::{Deserialize, Serialize};
use siloflow_check::{self as check, FieldError};
use siloflow_dissipation::{DissipationLaw, QuasiStatic};
use siloflow_pressure::{PressureLaw, Walters};

use crate::explain;
use crate::inertia::BalanceOptions;
use crate::load::Load;
use crate::orifice::{Circle, Orifice};
use crate::{SceneError, SolverOptions};

/// The embedded default scene: the paper's silo (Sections III and VII), as commented TOML.
pub const DEFAULT_SCENE: &str = include_str!("../scenes/default.toml");

/// The fill heights a scene may have (m): from well below a grain to far above any silo.
pub const FILL_HEIGHT_RANGE: (f64, f64) = (1e-12, 1e5);

/// Default gravity (m/s^2).
pub const DEFAULT_GRAVITY: f64 = 9.81;

fn default_gravity() -> f64 {
    DEFAULT_GRAVITY
}

/// A complete scene. Each model is a trait object chosen by its table's `type`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The silo and its fill.
    pub silo: Silo,
    /// The granular material.
    pub material: Material,
    /// The orifice shape (`[orifice] type = "circle" | "square"`).
    pub orifice: Box<dyn Orifice>,
    /// The pressure law (`[pressure] type = "walters"`).
    pub pressure: Box<dyn PressureLaw>,
    /// The dissipation law (`[dissipation] type = "quasi_static" | "none"`).
    pub dissipation: Box<dyn DissipationLaw>,
    /// An optional top load (`[load] type = "overweight" | "pressure"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<Box<dyn Load>>,
    /// Solver choice and tolerance (`[solver]`, optional).
    #[serde(default)]
    pub solver: SolverOptions,
    /// Quasi-static (default) or inertial balance (`[balance]`, optional).
    #[serde(default)]
    pub balance: BalanceOptions,
}

/// A cylindrical, flat-bottomed silo and its initial fill (docs/model.md §1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Silo {
    /// D_s, the inner diameter (m).
    pub diameter: f64,
    /// z(0), the initial column height (m); exactly one of this and `initial_mass`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fill_height: Option<f64>,
    /// M(0), the initial mass (kg); exactly one of this and `fill_height`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_mass: Option<f64>,
}

/// The granular material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// d, the grain diameter (m).
    pub grain_diameter: f64,
    /// rho_b, the bulk density of the packed column (kg/m^3).
    pub bulk_density: f64,
    /// rho_p, the density of the grain material (kg/m^3), >= rho_b; optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub particle_density: Option<f64>,
    /// g (m/s^2), default 9.81.
    #[serde(default = "default_gravity")]
    pub gravity: f64,
}

impl Silo {
    /// The initial column height (m) for bulk density `bulk_density`, after checking that exactly
    /// one of `fill_height` and `initial_mass` is given and positive.
    pub fn initial_height(&self, bulk_density: f64) -> Result<f64, FieldError> {
        let area = crate::geometry::circle_area(self.diameter);
        match (self.fill_height, self.initial_mass) {
            (Some(height), None) => {
                let (lo, hi) = FILL_HEIGHT_RANGE;
                check::in_range("silo.fill_height", height, lo, hi, "m")
            }
            (None, Some(mass)) => {
                let mass = check::positive_at_most("silo.initial_mass", mass, 1e15, "kg")?;
                let height = mass / (bulk_density * area);
                if (FILL_HEIGHT_RANGE.0..=FILL_HEIGHT_RANGE.1).contains(&height) {
                    Ok(height)
                } else {
                    Err(FieldError::new(
                        "silo.initial_mass",
                        mass,
                        "a mass whose column height M/(rho_b A_s) is in [1e-12, 1e5] m (kg)",
                    ))
                }
            }
            (Some(_), Some(mass)) => Err(FieldError::not_allowed(
                "silo.initial_mass",
                siloflow_check::number(mass),
                "absent when silo.fill_height is given: give exactly one of the two",
            )),
            (None, None) => Err(FieldError::missing(
                "silo.fill_height",
                "given (m), or silo.initial_mass (kg): exactly one of the two",
            )),
        }
    }
}

impl Scene {
    /// The paper's silo: the embedded default scene.
    pub fn paper() -> Self {
        Self {
            silo: Silo {
                diameter: 0.030,
                fill_height: Some(0.30),
                initial_mass: None,
            },
            material: Material {
                grain_diameter: 0.001,
                bulk_density: 1475.0,
                particle_density: Some(2500.0),
                gravity: DEFAULT_GRAVITY,
            },
            orifice: Box::new(Circle::new(0.006)),
            pressure: Box::new(Walters::new(0.204, 0.5)),
            dissipation: Box::new(QuasiStatic {
                mu: 0.2,
                alpha: 2.5,
            }),
            load: None,
            solver: SolverOptions::default(),
            balance: BalanceOptions::default(),
        }
    }

    /// Parse a scene from TOML text (shape only: ranges are checked by [`Scene::resolve`]).
    pub fn from_toml(text: &str) -> Result<Self, SceneError> {
        if let Some(explained) = explain::array_of_tables(text) {
            return Err(explained.into_error(text));
        }
        toml::from_str(text).map_err(|error| {
            let start = error.span().map(|span| span.start);
            explain::explain(text, error.message().trim_end(), start).into_error(text)
        })
    }
}
