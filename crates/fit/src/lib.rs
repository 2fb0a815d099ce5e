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
//! a measured discharge; [`run_name`] holds the numbers in a run's file name, which the deck
//! writer (the siloflow-deck crate) writes and these readers parse.

pub mod data;
pub mod discharge;
pub mod friction_groups;
pub mod least_squares;
pub mod orifice;
pub mod pressure;
pub mod run_name;
pub mod validate;

pub use least_squares::{Fit, FitError, FittedParameter, ModelError, Uncertainty};
