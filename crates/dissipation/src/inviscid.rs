//! No dissipation: the inviscid limit of Eq. (9).

use serde::{Deserialize, Serialize};
use siloflow_check::FieldError;

use crate::{DissipationLaw, Friction};

/// No dissipation (`type = "none"`): the grains drain like an inviscid fluid, v_out = sqrt(2 g z)
/// (Eq. 9).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inviscid {}

siloflow_check::numeric_fields!(Inviscid {});

#[typetag::serde(name = "none")]
impl DissipationLaw for Inviscid {
    fn friction(&self) -> Result<Friction, FieldError> {
        Ok(Friction::constant(0.0, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_has_no_friction() {
        let law: Box<dyn DissipationLaw> = toml::from_str("type = \"none\"").unwrap();
        let friction = law.friction().unwrap();
        assert_eq!((friction.mu, friction.alpha), (0.0, 0.0));
        assert!(friction.rheology.is_none());
        assert!(toml::from_str::<Box<dyn DissipationLaw>>("type = \"none\"\nmu = 1.0").is_err());
    }
}
