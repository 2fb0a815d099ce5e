//! siloflow: the discharge of granular material from a silo, by the energy balance of
//! Darias, Madrid & Pugnaloni.
pub use siloflow_core as core;
pub use siloflow_dissipation as dissipation;
pub use siloflow_pressure as pressure;
