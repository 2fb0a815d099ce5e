//! The pressure-law trait: what a law supplies to the shared slice solution.

use siloflow_check::NumericFields;

use crate::FieldError;

/// The three numbers a slice law supplies (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliceCoefficients {
    /// B, the redirection factor: wall shear over vertical stress, times the wall friction.
    pub redirection_factor: f64,
    /// K_w = sigma_rr / sigma_zz at the wall.
    pub wall_stress_ratio: f64,
    /// tan(phi) of the wall yield locus by Jenike's rule (Eq. 13), reported by every law.
    pub tan_phi: f64,
}

/// A pressure law for a vertical-walled silo, selected in a scene by `[pressure] type = "..."`.
#[typetag::serde(tag = "type")]
pub trait PressureLaw: std::fmt::Debug + Send + Sync + NumericFields + dyn_clone::DynClone {
    /// mu_wall, the grain-wall friction the law is given.
    fn wall_friction(&self) -> f64;

    /// The slice coefficients of this law on a wall of friction `wall_friction` (its own, or the
    /// plates of a rectangular silo, docs/model.md §3), or the first parameter out of its range
    /// (field paths relative to the `[pressure]` table).
    fn coefficients_on_wall(&self, wall_friction: f64) -> Result<SliceCoefficients, FieldError>;

    /// The slice coefficients of this law on its own wall friction.
    fn coefficients(&self) -> Result<SliceCoefficients, FieldError> {
        self.coefficients_on_wall(self.wall_friction())
    }
}

dyn_clone::clone_trait_object!(PressureLaw);
