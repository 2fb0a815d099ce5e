//! The stress state of a slice law: passive (discharge) or active (filling), docs/model.md §3.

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

/// Serde helper: whether `state` is the default, to omit it when writing a scene.
pub fn is_passive(state: &StressState) -> bool {
    *state == StressState::Passive
}
