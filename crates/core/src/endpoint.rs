//! Where a discharge ends, found without a scan (docs/model.md §6).
//!
//! beta(z) is a line plus one exponential, hence convex or concave, so its sign at the base and
//! its slope there decide the outcome, and an arrest is the unique simple root of beta in
//! (0, z0), bracketed by construction.

use serde::{Deserialize, Serialize};

use crate::{Model, bracket};

/// The fraction of M0 at which an asymptotic discharge (q = 1, no load) is reported as ended.
pub const ASYMPTOTIC_RESIDUAL_FRACTION: f64 = 1e-9;

/// How a discharge ends (docs/model.md §2 and §6); the names (`snake_case`) are those of the
/// outputs.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Serialize,
    Deserialize,
    strum::Display,
    strum::EnumString,
    strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Outcome {
    /// The silo empties in finite time.
    Emptied,
    /// The flow stops at a residual mass M* in (0, M0).
    Arrested,
    /// Nothing flows: beta(M0) <= 0.
    NoFlow,
    /// The boundary layer closes the orifice: h <= 0.
    Blocked,
    /// The mass decays exponentially and never reaches 0 (q = 1 exactly, no load).
    Asymptotic,
    /// The flowing column has left and the stagnant heap around the orifice stays for good
    /// (docs/model.md §15): a [`crate::Discharge`]'s outcome, never an end point's.
    Heaped,
}

impl Outcome {
    /// True for the outcomes in which grains stay at rest in the silo for good (a heap's
    /// included).
    pub fn is_arrested(self) -> bool {
        matches!(
            self,
            Self::Arrested | Self::NoFlow | Self::Blocked | Self::Heaped
        )
    }
}

/// The end of a discharge: its outcome and the column height where it ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndPoint {
    /// How it ends.
    pub outcome: Outcome,
    /// z_end (m): 0 if emptied, z* if arrested, z0 if nothing flows, 1e-9 z0 if asymptotic.
    pub height: f64,
}

impl EndPoint {
    /// Classify the discharge of `model` from its initial height (docs/model.md §6); where a
    /// reach bounds the head (§16), beta is the paper's below z_r and beta(z_r) above, under the
    /// load the plug passes (§20).
    pub fn of(model: &Model) -> Self {
        let balance = &model.balance;
        let end = |outcome, height| Self { outcome, height };
        if model.orifice.is_blocked() {
            return end(Outcome::Blocked, model.initial_height);
        }
        if model.driving_head(model.initial_height) <= 0.0 {
            return end(Outcome::NoFlow, model.initial_height);
        }
        let z0 = model.head_height(model.initial_height);
        if model.reach_bounds_head() && balance.head(z0) <= 0.0 {
            // A load that lowers the head, passed through the reach (§20): beta rises with the
            // plug above z_r, so the flow stops at its root above the reach.
            let root = bracket::solve(
                |z| (model.driving_head(z), model.driving_head_slope(z)),
                z0,
                model.initial_height,
            );
            return end(Outcome::Arrested, root);
        }
        let base = balance.head_at_base();
        if base > 0.0 {
            return end(Outcome::Emptied, 0.0);
        }
        if base < 0.0 {
            // Under a load with q > 1: beta(0) < 0 < beta(z0).
            let root = bracket::solve(|z| (balance.head(z), balance.head_slope(z)), 0.0, z0);
            return end(Outcome::Arrested, root);
        }
        // beta(0) = 0: the sign of beta'(0) = beta(z)/z at z -> 0 decides.
        let slope = balance.reduced_head(0.0);
        if slope > 0.0 {
            end(Outcome::Emptied, 0.0)
        } else if slope < 0.0 {
            let root = bracket::solve(
                |z| (balance.reduced_head(z), balance.reduced_head_slope(z)),
                0.0,
                z0,
            );
            end(Outcome::Arrested, root)
        } else {
            end(Outcome::Asymptotic, ASYMPTOTIC_RESIDUAL_FRACTION * z0)
        }
    }
}
