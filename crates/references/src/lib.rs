//! The high-precision reference discharges that the tests and `siloflow accuracy` compare the
//! solvers with, made by the mpmath scripts of `tools/reference/` (which write `data/` here).
//! Each is JSON text: a list of cases, each with its scene as TOML and the reference values.

/// The hard cases: every end-point class and extreme size, with the discharge time, outcome and
/// M(t) samples at 40 digits (`tools/reference/hard_cases.py`).
pub const HARD_CASES: &str = include_str!("../data/hard_cases.json");

/// The inertial cases: the discharge time, start-up time, peak flow rate and M(t) samples of the
/// inertial balance at 30 digits (`tools/reference/inertial.py`).
pub const INERTIAL: &str = include_str!("../data/inertial.json");

/// A seeded random set of scenes (both cross-sections, every slice law, loads), with the
/// discharge time, outcome and M(t) samples at 40 digits (`tools/reference/random_scenes.py`).
pub const RANDOM_SCENES: &str = include_str!("../data/random_scenes.json");
