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

/// The dotted path of the deepest key or value whose span holds byte `offset` of `text`.
pub fn path_at(text: &str, offset: usize) -> Option<String> {
    /// The path of the key or value at `offset` within `table`; a `[table]`'s span is only its
    /// header, so every sub-table is searched.
    fn search(table: &DeTable, offset: usize) -> Option<Vec<String>> {
        for (key, value) in table.iter() {
            let name = key.get_ref().to_string();
            if let DeValue::Table(inner) = value.get_ref() {
                if let Some(mut path) = search(inner, offset) {
                    path.insert(0, name);
                    return Some(path);
                }
            }
            if key.span().contains(&offset) || value.span().contains(&offset) {
                return Some(vec![name]);
            }
        }
        None
    }
    let document = DeTable::parse(text).ok()?;
    search(document.get_ref(), offset).map(|path| path.join("."))
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" (or variant), the closest valid name.
pub fn closest_name(message: &str) -> Option<String> {
    let rest = message
        .strip_prefix("unknown field `")
        .or_else(|| message.strip_prefix("unknown variant `"))?;
    let (given, expected) = rest.split_once('`')?;
    let candidates = expected.split('`').skip(1).step_by(2);
    candidates
        .map(|c| (strsim::jaro_winkler(given, c), c))
        .filter(|(similarity, _)| *similarity >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c.to_owned())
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

    #[test]
    fn paths_and_suggestions() {
        let text = "[silo]\ndiameter = 0.03\n\n[orifice]\ntype = \"circle\"\ndiameter = 0.006\n";
        let offset = text.find("0.006").unwrap();
        assert_eq!(path_at(text, offset).as_deref(), Some("orifice.diameter"));
        assert_eq!(
            closest_name(
                "unknown field `grain_diamter`, expected one of `grain_diameter`, `bulk_density`"
            )
            .as_deref(),
            Some("grain_diameter")
        );
        assert_eq!(
            closest_name("unknown variant `walter`, expected one of `walters`, `walker`")
                .as_deref(),
            Some("walters")
        );
        assert_eq!(
            closest_name("unknown field `zzz`, expected `diameter`"),
            None
        );
        assert_eq!(closest_name("invalid type"), None);
    }
}
