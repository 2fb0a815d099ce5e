//! The names a typetag trait object has registered, read from the registry itself: a probe
//! deserializer offers an unregistered tag, and the registry answers through serde's
//! `unknown_variant` with the list of the names it knows (no error message is parsed).

use serde::Deserialize;
use serde::de;
use serde::de::value::MapDeserializer;

/// The tag no registry holds: a NUL cannot be written in a TOML key's value by mistake.
const UNREGISTERED: &str = "\u{0}";

/// The error of the probe: the registry's names when it answered with `unknown_variant`.
#[derive(Debug)]
struct Probe(Option<Vec<&'static str>>);

impl std::fmt::Display for Probe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "registry probe")
    }
}

impl std::error::Error for Probe {}

impl de::Error for Probe {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        Self(None)
    }

    fn unknown_variant(_: &str, expected: &'static [&'static str]) -> Self {
        Self(Some(expected.to_vec()))
    }
}

/// The names registered for `T` (a trait object such as `dyn Orifice`, deserialized as a table
/// internally tagged by `tag`), in the registry's order; empty if `T` does not answer as a
/// typetag registry does.
pub fn registered_names<T: ?Sized>(tag: &'static str) -> Vec<&'static str>
where
    Box<T>: for<'de> Deserialize<'de>,
{
    let table = MapDeserializer::<_, Probe>::new(std::iter::once((tag, UNREGISTERED)));
    match Box::<T>::deserialize(table) {
        Err(Probe(Some(names))) => names,
        Err(Probe(None)) | Ok(_) => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[typetag::serde(tag = "type")]
    trait Shape: std::fmt::Debug {}

    #[derive(Debug, serde::Serialize, serde::Deserialize)]
    struct Round {}

    #[typetag::serde(name = "round")]
    impl Shape for Round {}

    #[derive(Debug, serde::Serialize, serde::Deserialize)]
    struct Flat {}

    #[typetag::serde(name = "flat")]
    impl Shape for Flat {}

    #[test]
    fn the_registry_lists_every_name_it_holds() {
        let mut names = registered_names::<dyn Shape>("type");
        names.sort_unstable();
        assert_eq!(names, ["flat", "round"]);
        // Probed by another tag, the registry answers with a missing field, not its names.
        assert!(registered_names::<dyn Shape>("kind").is_empty());
    }
}
