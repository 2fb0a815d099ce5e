//! Calibration of the silo discharge model against measurements and DEM simulations.
//!
//! Four fits, each by Levenberg-Marquardt ([`least_squares`]) with the parameters kept physical
//! by reparameterisation (log of positive parameters) and standard errors from s^2 (J^T J)^-1
//! carried to the physical parameters by the delta method:
//!
//! - [`orifice`]: k (and optionally C) from flow rates against orifice size (the paper's Fig. 5);
//! - [`pressure`]: tan(delta) from base or wall stresses against mass (Fig. 3);
//! - [`discharge`]: mu, alpha, k, tan_repose, head_reach and/or a friction law's numbers from
//!   discharge curves M(t), one time offset per data set;
//! - [`friction_groups`]: mu_eff per particle friction, a friction table (Fig. 7b).
//!
//! [`data`] reads the CSV files and LIGGGHTS time series; [`validate`] compares the model with
//! a measured discharge; [`dem_deck`] writes a LIGGGHTS deck that simulates a scene (free, or
//! forced by a lid).

pub mod data;
pub mod dem_deck;
pub mod discharge;
pub mod friction_groups;
pub mod least_squares;
pub mod orifice;
pub mod pressure;
pub mod run_name;
pub mod validate;

pub use least_squares::{Fit, FitError, FittedParameter, ModelError, Uncertainty};
