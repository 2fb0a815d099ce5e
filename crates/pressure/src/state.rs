//! The stress state of a slice law: passive (discharge) or active (filling), model notes §3.

use serde::{Deserialize, Serialize};

/// Whether the major principal stress is horizontal (passive: a discharging silo) or vertical
/// (active: filling).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StressState {
    /// Discharge (the default).
    #[default]
    Passive,
    /// Filling.
    Active,
}

impl StressState {
    /// Rankine's ratio for this state, K_p = (1 + s)/(1 - s) or K_a = 1/K_p, with s = sin(delta)
    /// and `one_minus_sin` = 1 - s.
    pub fn rankine_ratio(self, sin_delta: f64, one_minus_sin: f64) -> f64 {
        match self {
            Self::Passive => (1.0 + sin_delta) / one_minus_sin,
            Self::Active => one_minus_sin / (1.0 + sin_delta),
        }
    }
}

/// Serde helper: whether `state` is the default, to omit it when writing a scene.
pub fn is_passive(state: &StressState) -> bool {
    *state == StressState::Passive
}
