//! Scene parse errors in the user's words: serde's and toml's messages rewritten to name the
//! table or key, what it must be, and where it is written; no Rust type name reaches the user.

use toml::de::{DeTable, DeValue};

use crate::locate::{closest_name, path_at};
use crate::{Location, SceneError};

/// The tables of a scene: its name and what it holds, for "missing table" messages.
const TABLES: [(&str, &str); 8] = [
    (
        "silo",
        "diameter (m), or type = \"rectangular\" with width and depth (m), and fill_height (m) \
         or initial_mass (kg)",
    ),
    (
        "material",
        "grain_diameter (m), bulk_density (kg/m^3), and optionally particle_density (kg/m^3), \
         gravity (m/s^2), tan_repose (dimensionless), or preset (a named material) with \
         wall_surface",
    ),
    ("orifice", ""),
    ("pressure", ""),
    ("dissipation", ""),
    ("load", ""),
    ("solver", "method, tolerance and max_steps"),
    (
        "balance",
        "inertia (true or false), kinetic_energy (\"plug_flow\" or \"centre_of_mass\") and \
         head_reach (dimensionless)",
    ),
];

/// The model tables, chosen by `type`.
const MODEL_TABLES: [&str; 4] = ["orifice", "pressure", "dissipation", "load"];

/// The `type` names registered for model table `table` (as typetag lists them).
fn type_names(table: &str) -> Vec<String> {
    let probe: toml::Table = toml::from_str("type = \"?\"").unwrap_or_default();
    let value = toml::Value::Table(probe);
    let error = match table {
        "orifice" => value.try_into::<Box<dyn crate::Orifice>>().err(),
        "pressure" => value
            .try_into::<Box<dyn siloflow_pressure::PressureLaw>>()
            .err(),
        "dissipation" => value
            .try_into::<Box<dyn siloflow_dissipation::DissipationLaw>>()
            .err(),
        "load" => value.try_into::<Box<dyn crate::Load>>().err(),
        _ => None,
    };
    error.map_or_else(Vec::new, |e| {
        let message = e.to_string();
        let listed = message.split_once("expected").map_or("", |(_, list)| list);
        let listed = listed.lines().next().unwrap_or(listed);
        backquoted(listed).collect()
    })
}

/// The names between backquotes in `text`, in order.
fn backquoted(text: &str) -> impl Iterator<Item = String> + '_ {
    text.split('`').skip(1).step_by(2).map(str::to_owned)
}

/// `type = "a"`, `"b"` or `"c"` for model table `table`.
fn type_choices(table: &str) -> String {
    let names: Vec<String> = type_names(table)
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect();
    debug_assert!(!names.is_empty(), "no registered types for [{table}]");
    format!("type = {}", names.join(" | "))
}

/// What a table holds, for a message.
fn table_contents(table: &str) -> String {
    if MODEL_TABLES.contains(&table) {
        type_choices(table)
    } else {
        TABLES
            .iter()
            .find(|(name, _)| *name == table)
            .map_or_else(String::new, |(_, what)| (*what).to_owned())
    }
}

/// A parse error, rewritten: the message, the dotted field it concerns and where it is.
pub struct Explained {
    /// What is wrong and what is expected, in the user's words.
    pub message: String,
    /// The dotted field or table.
    pub field: Option<String>,
    /// Byte offset in the text.
    pub offset: Option<usize>,
}

impl Explained {
    /// As a scene error located in `text`.
    pub fn into_error(self, text: &str) -> SceneError {
        SceneError::Syntax {
            message: self.message,
            location: self.offset.map(|o| Location::of_offset(text, o)),
            field: self.field,
        }
    }
}

/// A scene-level shape error the parser does not see as such: an array of tables (`[[silo]]`)
/// where the scene has one table.
pub fn array_of_tables(text: &str) -> Option<Explained> {
    let document = DeTable::parse(text).ok()?;
    document.get_ref().iter().find_map(|(key, value)| {
        let name = key.get_ref().to_string();
        match value.get_ref() {
            DeValue::Array(items)
                if items
                    .iter()
                    .any(|item| matches!(item.get_ref(), DeValue::Table(_))) =>
            {
                Some(Explained {
                    message: format!(
                        "`[[{name}]]` declares an array of tables, but a scene has one `[{name}]` \
                         table: write `[{name}]`"
                    ),
                    field: Some(name),
                    offset: Some(key.span().start),
                })
            }
            _ => None,
        }
    })
}

/// The serde or toml `message` at byte `offset` of `text`, in the user's words.
pub fn explain(text: &str, message: &str, offset: Option<usize>) -> Explained {
    let field = offset.and_then(|o| path_at(text, o));
    let mut explained = if let Some(missing) = message.strip_prefix("missing field `") {
        let key = missing.split('`').next().unwrap_or_default();
        missing_field(field.as_deref(), key, offset)
    } else if message.starts_with("duplicate key") {
        duplicate(text, offset)
    } else if let Some(rest) = message
        .strip_prefix("invalid type: ")
        .or_else(|| message.strip_prefix("invalid value: "))
    {
        wrong_type(text, field.as_deref(), rest, offset)
    } else if message.starts_with("unknown field `") {
        unknown_field(text, field.as_deref(), message, offset)
    } else {
        Explained {
            message: message.to_owned(),
            field,
            offset,
        }
    };
    if let Some(name) = closest_name(message) {
        explained
            .message
            .push_str(&format!(" (did you mean `{name}`?)"));
    }
    if let Some(field) = &explained.field {
        if !explained.message.contains(&format!("`{field}`"))
            && !explained.message.contains(&format!("`[{field}]`"))
        {
            explained.message = format!("`{field}`: {}", explained.message);
        }
    }
    explained
}

fn missing_field(table: Option<&str>, key: &str, offset: Option<usize>) -> Explained {
    // A missing table is reported at the document's start, inside whichever table comes first.
    let is_table = TABLES.iter().any(|(name, _)| *name == key);
    match table {
        Some(table) if !is_table => {
            let choices = if key == "type" && MODEL_TABLES.contains(&table) {
                format!(": {}", type_choices(table))
            } else {
                String::new()
            };
            Explained {
                message: format!("`{table}.{key}` is missing: add it to `[{table}]`{choices}"),
                field: Some(format!("{table}.{key}")),
                offset,
            }
        }
        _ => {
            let contents = table_contents(key);
            Explained {
                message: format!(
                    "the scene has no `[{key}]` table: add one{}",
                    if contents.is_empty() {
                        String::new()
                    } else {
                        format!(" with {contents}")
                    }
                ),
                field: Some(key.to_owned()),
                offset: None,
            }
        }
    }
}

/// The `[table]` header in force at byte `offset` of `text` (`None` at the top).
fn table_at(text: &str, offset: usize) -> Option<String> {
    text[..offset.min(text.len())]
        .lines()
        .filter_map(|line| {
            let line = line.trim();
            let inner = line.strip_prefix('[')?.split(']').next()?;
            Some(inner.trim_matches(['[', ' ']).to_owned())
        })
        .next_back()
}

fn duplicate(text: &str, offset: Option<usize>) -> Explained {
    let Some(at) = offset.filter(|o| *o < text.len()) else {
        return Explained {
            message: "a key or table is given twice".into(),
            field: None,
            offset,
        };
    };
    let line = text[at..].lines().next().unwrap_or_default();
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let whole_line = text[start..].lines().next().unwrap_or_default().trim();
    if whole_line.starts_with('[') {
        let name = whole_line.trim_matches(['[', ']', ' ']);
        return Explained {
            message: format!(
                "the table `[{name}]` appears twice: give each of its keys under one `[{name}]`"
            ),
            field: Some(name.to_owned()),
            offset: Some(start),
        };
    }
    let key = line
        .split('=')
        .next()
        .unwrap_or_default()
        .trim()
        .trim_matches('"');
    let field = match table_at(text, start) {
        Some(table) => format!("{table}.{key}"),
        None => key.to_owned(),
    };
    Explained {
        message: format!("`{field}` is given twice: keep one"),
        field: Some(field),
        offset: Some(at),
    }
}

/// `found` (serde's "string \"x\"", "map", "integer `3`", "integer `3` as i128") in words.
fn found_in_words(found: &str) -> (String, Option<String>) {
    // toml names the width it read an out-of-range integer in: no Rust type reaches the user.
    let found = found.rsplit_once(" as i").map_or(found, |(value, _)| value);
    let quoted = |prefix: &str| {
        found
            .strip_prefix(prefix)
            .and_then(|r| r.strip_prefix('`'))
            .and_then(|r| r.strip_suffix('`'))
            .map(str::to_owned)
    };
    if let Some(s) = found.strip_prefix("string ") {
        let value = s.trim_matches('"').to_owned();
        (format!("the text {s}"), Some(value))
    } else if found == "map" {
        ("a table".into(), None)
    } else if found == "sequence" {
        ("an array".into(), None)
    } else if let Some(v) = quoted("boolean ")
        .or_else(|| quoted("integer "))
        .or_else(|| quoted("floating point "))
    {
        (v.clone(), Some(v))
    } else {
        (found.to_owned(), None)
    }
}

/// serde's expected type in words.
fn expected_in_words(expected: &str, field: Option<&str>) -> String {
    match expected {
        "f64" | "f32" => "a number (SI units, no quotes)".into(),
        "u64" | "usize" | "u32" if field == Some("solver.max_steps") => format!(
            "a whole number of steps in [1, {}]",
            crate::solver_options::MAX_STEP_BUDGET
        ),
        "u64" | "usize" | "u32" => "a whole number, no decimal point".into(),
        "a boolean" => "true or false".into(),
        other => match other.strip_prefix("dyn ") {
            Some(_) => {
                let table = field
                    .and_then(|f| f.split('.').next())
                    .unwrap_or("the model");
                if field.is_some_and(|f| f.ends_with(".type")) {
                    format!("a name in quotes: {}", type_choices(table))
                } else {
                    format!("a `[{table}]` table with {}", type_choices(table))
                }
            }
            None => other.to_owned(),
        },
    }
}

fn wrong_type(text: &str, field: Option<&str>, rest: &str, offset: Option<usize>) -> Explained {
    let (found, expected) = rest.rsplit_once(", expected ").unwrap_or((rest, "?"));
    let (found_words, value) = found_in_words(found);
    let expected_words = expected_in_words(expected, field);
    // A model table loses its keys' positions (typetag buffers it): find the key by its value.
    let (field, offset) = match (field, &value) {
        (Some(table), Some(value)) if !table.contains('.') => key_with_value(text, table, value)
            .map_or((Some(table.to_owned()), offset), |(key, at)| {
                (Some(key), Some(at))
            }),
        _ => (field.map(str::to_owned), offset),
    };
    Explained {
        message: format!("expected {expected_words}, found {found_words}"),
        field,
        offset,
    }
}

/// The key of table `table_path` whose value is written `value`, and where its value starts.
fn key_with_value(text: &str, table_path: &str, value: &str) -> Option<(String, usize)> {
    let document = DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    for key in table_path.split('.') {
        match table.get(key)?.get_ref() {
            DeValue::Table(inner) => table = inner,
            _ => return None,
        }
    }
    table.iter().find_map(|(key, v)| {
        let written = match v.get_ref() {
            DeValue::String(s) => s.to_string(),
            DeValue::Boolean(b) => b.to_string(),
            DeValue::Integer(i) => i.to_string(),
            DeValue::Float(f) => f.to_string(),
            _ => return None,
        };
        let same = written == value
            || written
                .parse::<f64>()
                .ok()
                .zip(value.parse::<f64>().ok())
                .is_some_and(|(a, b)| a == b);
        same.then(|| (format!("{table_path}.{}", key.get_ref()), v.span().start))
    })
}

/// The line of key `key` in table `table_path`, for unknown keys of model tables.
fn key_offset(text: &str, table_path: &str, key: &str) -> Option<usize> {
    let document = DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    for name in table_path.split('.') {
        match table.get(name)?.get_ref() {
            DeValue::Table(inner) => table = inner,
            _ => return None,
        }
    }
    table
        .iter()
        .find(|(k, _)| k.get_ref().as_ref() == key)
        .map(|(k, _)| k.span().start)
}

fn unknown_field(
    text: &str,
    field: Option<&str>,
    message: &str,
    offset: Option<usize>,
) -> Explained {
    let key = backquoted(message).next().unwrap_or_default();
    let expected: Vec<String> = backquoted(message).skip(1).collect();
    match field {
        Some(path) if path == key => {
            let is_table = offset.is_some_and(|o| text[o.min(text.len())..].starts_with('['))
                || offset.is_some_and(|o| text[..o.min(text.len())].ends_with('['));
            let what = if is_table { "table" } else { "top-level key" };
            let written = if is_table {
                format!("[{key}]")
            } else {
                key.clone()
            };
            Explained {
                message: format!(
                    "unknown {what} `{written}`: a scene has the tables {}",
                    expected.join(", ")
                ),
                field: Some(key),
                offset,
            }
        }
        Some(table) => {
            let table = table.split('.').next().unwrap_or(table).to_owned();
            let hint = match (table.as_str(), key.as_str()) {
                ("orifice", "diameter") if expected.iter().any(|e| e == "side") => {
                    " (a square orifice takes `side`, its edge length in m)"
                }
                ("orifice", "side") if expected.iter().any(|e| e == "diameter") => {
                    " (a circular orifice takes `diameter` in m; a square one takes `side`)"
                }
                ("orifice", "diameter" | "side") if expected.iter().any(|e| e == "length") => {
                    " (a slot takes `width` and optionally `length`, in m)"
                }
                ("orifice", "width" | "length") if expected.iter().any(|e| e == "diameter") => {
                    " (a slot is `type = \"slot\"`, in a box of `[silo] type = \"rectangular\"`)"
                }
                _ => "",
            };
            Explained {
                message: format!(
                    "`{table}.{key}` is not a key of this `[{table}]` table: its keys are {}{hint}",
                    expected.join(", ")
                ),
                offset: key_offset(text, &table, &key).or(offset),
                field: Some(format!("{table}.{key}")),
            }
        }
        None => Explained {
            message: message.to_owned(),
            field: None,
            offset,
        },
    }
}
