//! Finding a dotted field path in scene text, for error locations.

use toml::de::{DeTable, DeValue};

use crate::Location;

/// Where `path` (e.g. `silo.diameter`) is written in `text`: the value if present, else the
/// deepest enclosing table that is. `None` if the text does not parse or nothing matches.
pub fn locate(text: &str, path: &str) -> Option<Location> {
    let document = DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    let mut found = None;
    for key in path.split('.') {
        let Some(value) = table.get(key) else { break };
        found = Some(value.span().start);
        match value.get_ref() {
            DeValue::Table(inner) => table = inner,
            _ => break,
        }
    }
    found.map(|offset| Location::of_offset(text, offset))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_values_and_falls_back_to_tables() {
        let text = "[silo]\ndiameter = 0.03\n\n[orifice]\ntype = \"circle\"\ndiameter = 0.006\n";
        assert_eq!(
            locate(text, "orifice.diameter"),
            Some(Location {
                line: 6,
                column: 12
            })
        );
        assert_eq!(
            locate(text, "silo.diameter"),
            Some(Location {
                line: 2,
                column: 12
            })
        );
        assert_eq!(locate(text, "silo.fill_height").map(|l| l.line), Some(1));
        assert_eq!(locate(text, "material.gravity"), None);
        assert_eq!(locate("not = [toml", "a"), None);
    }
}
