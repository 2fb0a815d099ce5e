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

    /// How much of the surcharge reaches the flowing column (docs/model.md §19).
    fn transmission(&self) -> Transmission;

    /// How the footprint's share reaches the orifice through a bounded head (docs/model.md
    /// §20): the two pressures as the scene gives them, field paths relative to `[load]`.
    fn through_reach(&self) -> ThroughReach;
}

/// `[load] reach_reference_pressure`, `reach_threshold_pressure`, `reach_unscreened_share` and
/// `reach_screening_factor` as a scene gives them (docs/model.md §20): all absent unless the head
/// is bounded by a reach (§16).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ThroughReach {
    /// P_ref (Pa): the footprint stress in excess of P_c that doubles the weight of the column
    /// the orifice feels.
    pub reference_pressure: Option<f64>,
    /// P_c (Pa): the footprint stress that column bears before the load adds to it; 0 if absent.
    pub threshold_pressure: Option<f64>,
    /// phi: the share of the footprint stress the plug passes unscreened; 0 if absent.
    pub unscreened_share: Option<f64>,
    /// s: the screened part's decay rate over Walters' 4B/D_h; 1 if absent.
    pub screening_factor: Option<f64>,
}

/// How much of a top load's surcharge, and of its work, reaches the flowing column
/// (`[load] transmission = ...`, docs/model.md §19).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Transmission {
    /// All of it: the paper's balance (Appendix B), P_t on the whole free surface.
    #[default]
    Full,
    /// The share over the orifice's footprint, A_f/A_s (A_f the nominal orifice area, no
    /// boundary layer): the rest of the load's work is carried off in the grains beside the flow.
    Footprint,
}

impl<'de> Deserialize<'de> for Transmission {
    /// `"full"` or `"footprint"`; anything else is refused naming the field, which serde's
    /// message for an internally tagged table would not.
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        match name.as_str() {
            "full" => Ok(Self::Full),
            "footprint" => Ok(Self::Footprint),
            _ => Err(serde::de::Error::custom(format!(
                "transmission = {name:?} is not a transmission: it must be \"full\" (the paper's \
                 balance) or \"footprint\" (docs/model.md §19)"
            ))),
        }
    }
}

impl Transmission {
    /// The share of the surcharge the flowing column feels, for an orifice of nominal area
    /// `footprint` in a silo of cross-section `silo_area` (m^2): 1, or A_f/A_s.
    pub fn share(self, footprint: f64, silo_area: f64) -> f64 {
        match self {
            Self::Full => 1.0,
            Self::Footprint => footprint / silo_area,
        }
    }

    fn is_full(&self) -> bool {
        *self == Self::Full
    }
}

dyn_clone::clone_trait_object!(Load);

/// A free overweight of mass m_w resting on the column: P_t = m_w g / A_s (docs/model.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Overweight {
    /// m_w (kg), >= 0.
    pub mass: f64,
    /// How much of its weight reaches the flowing column; the paper's balance by default.
    #[serde(default, skip_serializing_if = "Transmission::is_full")]
    pub transmission: Transmission,
    /// P_ref (Pa) of the load through a bounded head (docs/model.md §20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_reference_pressure: Option<f64>,
    /// P_c (Pa) of the load through a bounded head (docs/model.md §20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_threshold_pressure: Option<f64>,
    /// phi, the share the plug passes unscreened (docs/model.md §20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_unscreened_share: Option<f64>,
    /// s, the screened part's decay rate over Walters' (docs/model.md §20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_screening_factor: Option<f64>,
}

impl Overweight {
    /// A free overweight of mass `mass` (kg), all of whose weight reaches the column.
    pub fn new(mass: f64) -> Self {
        Self {
            mass,
            transmission: Transmission::Full,
            reach_reference_pressure: None,
            reach_threshold_pressure: None,
            reach_unscreened_share: None,
            reach_screening_factor: None,
        }
    }
}

siloflow_check::numeric_fields!(Overweight { mass } optional {
    reach_reference_pressure,
    reach_threshold_pressure,
    reach_unscreened_share,
    reach_screening_factor,
});
siloflow_check::numeric_fields!(AppliedPressure { pressure } optional {
    reach_reference_pressure,
    reach_threshold_pressure,
    reach_unscreened_share,
    reach_screening_factor,
});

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

    fn transmission(&self) -> Transmission {
        self.transmission
    }

    fn through_reach(&self) -> ThroughReach {
        ThroughReach {
            reference_pressure: self.reach_reference_pressure,
            threshold_pressure: self.reach_threshold_pressure,
            unscreened_share: self.reach_unscreened_share,
            screening_factor: self.reach_screening_factor,
        }
    }
}

/// A constant pressure P_a applied to the free surface: P_t = P_a (docs/model.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AppliedPressure {
    /// P_a (Pa), >= 0.
    pub pressure: f64,
    /// How much of it reaches the flowing column; the paper's balance by default.
    #[serde(default, skip_serializing_if = "Transmission::is_full")]
    pub transmission: Transmission,
    /// P_ref (Pa) of the load through a bounded head (docs/model.md §20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_reference_pressure: Option<f64>,
    /// P_c (Pa) of the load through a bounded head (docs/model.md §20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_threshold_pressure: Option<f64>,
    /// phi, the share the plug passes unscreened (docs/model.md §20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_unscreened_share: Option<f64>,
    /// s, the screened part's decay rate over Walters' (docs/model.md §20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_screening_factor: Option<f64>,
}

impl AppliedPressure {
    /// A constant pressure `pressure` (Pa) on the free surface, all of which reaches the column.
    pub fn new(pressure: f64) -> Self {
        Self {
            pressure,
            transmission: Transmission::Full,
            reach_reference_pressure: None,
            reach_threshold_pressure: None,
            reach_unscreened_share: None,
            reach_screening_factor: None,
        }
    }
}

#[typetag::serde(name = "pressure")]
impl Load for AppliedPressure {
    fn top_pressure(&self, _silo_area: f64, _gravity: f64) -> Result<f64, FieldError> {
        check::non_negative_at_most("pressure", self.pressure, MAX_TOP_PRESSURE, "Pa")
    }

    fn moving_mass(&self) -> f64 {
        0.0
    }

    fn transmission(&self) -> Transmission {
        self.transmission
    }

    fn through_reach(&self) -> ThroughReach {
        ThroughReach {
            reference_pressure: self.reach_reference_pressure,
            threshold_pressure: self.reach_threshold_pressure,
            unscreened_share: self.reach_unscreened_share,
            screening_factor: self.reach_screening_factor,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surcharges() {
        assert_eq!(Overweight::new(2.0).top_pressure(0.5, 10.0), Ok(40.0));
        assert_eq!(
            AppliedPressure::new(300.0).top_pressure(0.5, 10.0),
            Ok(300.0)
        );
        assert_eq!(
            Overweight::new(-1.0)
                .top_pressure(0.5, 10.0)
                .unwrap_err()
                .field,
            "mass"
        );
        assert_eq!(
            AppliedPressure::new(f64::NAN)
                .top_pressure(0.5, 10.0)
                .unwrap_err()
                .field,
            "pressure"
        );
    }
}
