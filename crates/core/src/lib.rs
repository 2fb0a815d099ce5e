//! The core of siloflow: scenes, the energy balance of Eq. (8), the end point of a discharge and
//! the discharge solver.
//!
//! Data flow: [`Scene`] (TOML or code) -> [`Model`] (laws resolved once) -> [`Balance`] (the
//! driving head and Q(M)) -> [`EndPoint`] -> [`Discharge`] (duration and M(t)) -> [`Summary`].
//!
//! ```
//! use siloflow_core::{Discharge, Scene, DEFAULT_TOLERANCE};
//! let model = Scene::paper().resolve()?;
//! let q0 = model.flow_rate(model.initial_flowing_mass());
//! assert!((q0 - 0.003011).abs() < 5e-7); // docs/model.md §9
//! let discharge = Discharge::solve(&model, DEFAULT_TOLERANCE)?;
//! assert!((discharge.discharge_time() - 116.9).abs() < 0.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod balance;
pub mod bands;
pub mod bracket;
pub mod budget;
pub mod builder;
pub mod calibration;
pub mod chebyshev;
pub mod curve;
pub mod design;
pub mod discharge;
pub mod endpoint;
pub mod error;
pub mod fields;
pub mod friction_head;
mod gauss_kronrod;
pub mod geometry;
pub mod heap;
pub mod hole;
pub mod hopper;
pub mod hopper_flow;
pub mod hopper_stress;
pub mod inertia;
pub mod load;
pub mod material_preset;
pub mod model;
pub mod ode;
pub mod orifice;
mod preset_fill;
pub mod reach_load;
pub mod reference;
mod resolve;
pub mod rheology;
pub mod scene;
mod scene_schema;
mod scene_text;
pub mod solver_options;
pub mod stagnant_zone;
pub mod summary;
pub mod sweep;
pub mod units;
pub mod validity;
pub mod walls;

pub use balance::{Balance, HeadExpansion};
pub use budget::PowerBudget;
pub use builder::SceneBuilder;
pub use curve::{CurvePoint, evenly_spaced};
pub use discharge::Discharge;
pub use endpoint::{ASYMPTOTIC_RESIDUAL_FRACTION, EndPoint, Outcome};
pub use error::{SceneError, SolveError};
pub use geometry::ConvergingZoneKind;
pub use inertia::{BalanceOptions, KineticEnergy};
pub use load::{AppliedPressure, Load, Overweight, ThroughReach, Transmission};
pub use material_preset::{MaterialPreset, WallSurface};
pub use model::{FILL_HEIGHT_RANGE, Model};
pub use ode::DEFAULT_MAX_STEPS;
pub use orifice::{Circle, EffectiveOrifice, Orifice, Slot, Square};
pub use scene::{DEFAULT_SCENE, Material, Scene, Silo, SiloShape};
pub use siloflow_input::{Location, locate};
pub use solver_options::{
    DEFAULT_TOLERANCE, MAX_STEP_BUDGET, Method, SolverOptions, TOLERANCE_RANGE,
};
pub use summary::{Cell, CellKind, Summary};
