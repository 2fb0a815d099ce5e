//! Top loads: a free overweight or an applied pressure on the free surface (docs/model.md §5).

use serde::{Deserialize, Serialize};
use siloflow_check::{self as check, FieldError};

/// A load on the free surface, selected in a scene by `[load] type = "..."`.
#[typetag::serde(tag = "type")]
pub trait Load:
    std::fmt::Debug + Send + Sync + siloflow_check::NumericFields + dyn_clone::DynClone
{
    /// P_t, the surcharge the load puts on the free surface (Pa), for a silo of cross-section
    /// `silo_area` (m^2) under gravity `gravity` (m/s^2); field paths relative to `[load]`.
    fn top_pressure(&self, silo_area: f64, gravity: f64) -> Result<f64, FieldError>;

    /// m_w, the mass that moves with the column (kg): the overweight's, 0 for a pressure.
    fn moving_mass(&self) -> f64;
}

dyn_clone::clone_trait_object!(Load);

/// A free overweight of mass m_w resting on the column: P_t = m_w g / A_s (docs/model.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Overweight {
    /// m_w (kg), >= 0.
    pub mass: f64,
}

siloflow_check::numeric_fields!(Overweight { mass });
siloflow_check::numeric_fields!(AppliedPressure { pressure });

/// The largest surcharge a load may put on the free surface (Pa): an applied pressure's range,
/// and the bound on an overweight's m_w g/A_s.
pub const MAX_TOP_PRESSURE: f64 = 1e12;

#[typetag::serde(name = "overweight")]
impl Load for Overweight {
    fn top_pressure(&self, silo_area: f64, gravity: f64) -> Result<f64, FieldError> {
        let mass = check::non_negative_at_most("mass", self.mass, 1e15, "kg")?;
        let pressure = mass * gravity / silo_area;
        if pressure > MAX_TOP_PRESSURE {
            return Err(FieldError::new(
                "mass",
                mass,
                &format!(
                    "<= {:e} (kg) in this silo: its weight on the free surface, m_w g/A_s, must not \
                     exceed {MAX_TOP_PRESSURE:e} Pa",
                    MAX_TOP_PRESSURE * silo_area / gravity
                ),
            ));
        }
        Ok(pressure)
    }

    fn moving_mass(&self) -> f64 {
        self.mass
    }
}

/// A constant pressure P_a applied to the free surface: P_t = P_a (docs/model.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AppliedPressure {
    /// P_a (Pa), >= 0.
    pub pressure: f64,
}

#[typetag::serde(name = "pressure")]
impl Load for AppliedPressure {
    fn top_pressure(&self, _silo_area: f64, _gravity: f64) -> Result<f64, FieldError> {
        check::non_negative_at_most("pressure", self.pressure, MAX_TOP_PRESSURE, "Pa")
    }

    fn moving_mass(&self) -> f64 {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surcharges() {
        assert_eq!(Overweight { mass: 2.0 }.top_pressure(0.5, 10.0), Ok(40.0));
        assert_eq!(
            AppliedPressure { pressure: 300.0 }.top_pressure(0.5, 10.0),
            Ok(300.0)
        );
        assert_eq!(
            Overweight { mass: -1.0 }
                .top_pressure(0.5, 10.0)
                .unwrap_err()
                .field,
            "mass"
        );
        assert_eq!(
            AppliedPressure { pressure: f64::NAN }
                .top_pressure(0.5, 10.0)
                .unwrap_err()
                .field,
            "pressure"
        );
    }
}
