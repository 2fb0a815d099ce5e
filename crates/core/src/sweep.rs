//! Parameter sweeps: a Cartesian grid of scenes that differ in a few dotted fields.
//!
//! The base scene is serialised once to a TOML value (every field, defaults included); each grid
//! point sets its fields in a copy and deserialises it back, so any numeric field of any law can
//! be swept by its dotted path, e.g. `orifice.diameter` or `dissipation.mu`.

use std::ops::Range;
use std::str::FromStr;

use crate::{Discharge, Scene, Summary};

/// A sweep that cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// The field is not in the scene.
    #[error("--vary {field}: no such field in the scene; fields of `{table}` are: {known}")]
    UnknownField {
        /// The dotted path given.
        field: String,
        /// The deepest table that exists.
        table: String,
        /// Its fields.
        known: String,
    },
    /// The field holds something other than a number.
    #[error("--vary {field}: the field holds {value}, not a number")]
    NotNumeric {
        /// The dotted path.
        field: String,
        /// What it holds.
        value: String,
    },
    /// The values cannot be read.
    #[error("--vary {spec}: {reason}")]
    BadSpec {
        /// The whole `FIELD=SPEC`.
        spec: String,
        /// What is wrong and what is expected.
        reason: String,
    },
    /// The grid has more points than can be indexed.
    #[error("the grid has more than {max} points")]
    TooLarge {
        /// The limit.
        max: usize,
    },
    /// The shard is out of range.
    #[error("--shard {spec}: {reason}")]
    BadShard {
        /// The spec given.
        spec: String,
        /// What is expected.
        reason: String,
    },
}

/// One swept field and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Variation {
    /// Dotted path, e.g. `orifice.diameter`.
    pub field: String,
    /// The values, in order.
    pub values: Vec<f64>,
}

impl FromStr for Variation {
    type Err = SweepError;

    /// `FIELD=start:stop:count`, `FIELD=start:stop:count:log` or `FIELD=v1,v2,...`.
    fn from_str(spec: &str) -> Result<Self, SweepError> {
        let bad = |reason: &str| SweepError::BadSpec {
            spec: spec.to_owned(),
            reason: reason.to_owned(),
        };
        let (field, values) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected FIELD=SPEC"))?;
        let number = |text: &str| -> Result<f64, SweepError> {
            text.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("`{text}` is not a finite number")))
        };
        let values = if values.contains(':') {
            let parts: Vec<&str> = values.split(':').collect();
            let log = match parts.len() {
                3 => false,
                4 if parts[3] == "log" => true,
                _ => return Err(bad("a range is start:stop:count or start:stop:count:log")),
            };
            let (start, stop) = (number(parts[0])?, number(parts[1])?);
            let count: usize = parts[2]
                .trim()
                .parse()
                .map_err(|_| bad("the count must be a whole number >= 1"))?;
            if count == 0 {
                return Err(bad("the range is empty: the count must be >= 1"));
            }
            if log && !(start > 0.0 && stop > 0.0) {
                return Err(bad("a log range needs start > 0 and stop > 0"));
            }
            (0..count)
                .map(|i| {
                    let f = if count == 1 {
                        0.0
                    } else {
                        i as f64 / (count - 1) as f64
                    };
                    if log {
                        (start.ln() + f * (stop / start).ln()).exp()
                    } else {
                        start + f * (stop - start)
                    }
                })
                .collect()
        } else {
            values
                .split(',')
                .map(number)
                .collect::<Result<Vec<f64>, _>>()?
        };
        if values.is_empty() {
            return Err(bad("no values"));
        }
        Ok(Self {
            field: field.trim().to_owned(),
            values,
        })
    }
}

/// The Cartesian grid of a sweep, the last variation varying fastest.
#[derive(Debug, Clone)]
pub struct Grid {
    base: toml::Table,
    variations: Vec<Variation>,
    len: usize,
}

/// The most points a grid may have.
pub const MAX_POINTS: usize = 1 << 40;

impl Grid {
    /// The grid of `variations` around `scene`, after checking that each field exists and is a
    /// number.
    pub fn new(scene: &Scene, variations: Vec<Variation>) -> Result<Self, SweepError> {
        let base = toml::Table::try_from(scene).map_err(|e| SweepError::BadSpec {
            spec: "scene".into(),
            reason: e.to_string(),
        })?;
        for variation in &variations {
            Self::check_field(&base, &variation.field)?;
        }
        let len = variations
            .iter()
            .try_fold(1usize, |n, v| {
                n.checked_mul(v.values.len()).filter(|&n| n <= MAX_POINTS)
            })
            .ok_or(SweepError::TooLarge { max: MAX_POINTS })?;
        Ok(Self {
            base,
            variations,
            len,
        })
    }

    fn check_field(base: &toml::Table, field: &str) -> Result<(), SweepError> {
        let mut table = base;
        let mut path = Vec::new();
        let keys: Vec<&str> = field.split('.').collect();
        for (i, key) in keys.iter().enumerate() {
            let unknown = |table: &toml::Table, path: &[&str]| SweepError::UnknownField {
                field: field.to_owned(),
                table: if path.is_empty() {
                    "the scene".to_owned()
                } else {
                    path.join(".")
                },
                known: table.keys().cloned().collect::<Vec<_>>().join(", "),
            };
            let value = table.get(*key).ok_or_else(|| unknown(table, &path))?;
            let last = i + 1 == keys.len();
            match value {
                toml::Value::Table(inner) if !last => {
                    path.push(*key);
                    table = inner;
                }
                toml::Value::Float(_) | toml::Value::Integer(_) if last => return Ok(()),
                other if last => {
                    return Err(SweepError::NotNumeric {
                        field: field.to_owned(),
                        value: other.to_string(),
                    });
                }
                _ => return Err(unknown(table, &path)),
            }
        }
        Err(SweepError::BadSpec {
            spec: field.to_owned(),
            reason: "an empty field path".to_owned(),
        })
    }

    /// The number of grid points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the grid is empty (it never is: every variation has a value).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The variations.
    pub fn variations(&self) -> &[Variation] {
        &self.variations
    }

    /// The varied values at grid point `index`.
    pub fn point(&self, index: usize) -> Vec<f64> {
        let mut rest = index;
        let mut values = vec![0.0; self.variations.len()];
        for (slot, variation) in values.iter_mut().zip(&self.variations).rev() {
            let n = variation.values.len();
            *slot = variation.values[rest % n];
            rest /= n;
        }
        values
    }

    /// The scene at grid point `index`.
    pub fn scene(&self, index: usize) -> Result<Scene, String> {
        let fields: Vec<&str> = self.variations.iter().map(|v| v.field.as_str()).collect();
        scene_with(&self.base, &fields, &self.point(index))
    }

    /// The summary of grid point `index`, or why the scene there cannot be solved.
    pub fn run(&self, index: usize) -> Result<Summary, String> {
        let scene = self.scene(index)?;
        let model = scene.resolve().map_err(|e| e.to_string())?;
        let discharge = Discharge::solve_with(&model, scene.solver).map_err(|e| e.to_string())?;
        Ok(Summary::new(&discharge))
    }
}

/// A scene as a TOML table with every field written out, defaults included: the base that
/// [`scene_with`] edits.
pub fn scene_table(scene: &Scene) -> Result<toml::Table, SweepError> {
    toml::Table::try_from(scene).map_err(|e| SweepError::BadSpec {
        spec: "scene".into(),
        reason: e.to_string(),
    })
}

/// Check that every dotted field exists in `base` and holds a number.
pub fn check_fields(base: &toml::Table, fields: &[&str]) -> Result<(), SweepError> {
    fields
        .iter()
        .try_for_each(|field| Grid::check_field(base, field))
}

/// The scene `base` with each dotted field of `fields` set to the matching value of `values`.
pub fn scene_with(base: &toml::Table, fields: &[&str], values: &[f64]) -> Result<Scene, String> {
    let mut table = base.clone();
    for (field, value) in fields.iter().zip(values) {
        let mut inner = &mut table;
        let keys: Vec<&str> = field.split('.').collect();
        for key in &keys[..keys.len() - 1] {
            match inner.get_mut(*key) {
                Some(toml::Value::Table(t)) => inner = t,
                _ => return Err(format!("{field}: not a table")),
            }
        }
        inner.insert(keys[keys.len() - 1].to_owned(), toml::Value::Float(*value));
    }
    table.try_into::<Scene>().map_err(|e| e.to_string())
}

/// The `k`-th (from 1) of `n` contiguous blocks of `0..len`: block sizes differ by at most one.
pub fn shard(len: usize, spec: &str) -> Result<Range<usize>, SweepError> {
    let bad = |reason: &str| SweepError::BadShard {
        spec: spec.to_owned(),
        reason: reason.to_owned(),
    };
    let (k, n) = spec.split_once('/').ok_or_else(|| bad("expected K/N"))?;
    let k: usize = k
        .trim()
        .parse()
        .map_err(|_| bad("K must be a whole number"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| bad("N must be a whole number"))?;
    if n == 0 || k == 0 || k > n {
        return Err(bad("need 1 <= K <= N"));
    }
    let start = len * (k - 1) / n;
    let end = len * k / n;
    Ok(start..end)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs() {
        let v: Variation = "orifice.diameter=0.004:0.012:5".parse().unwrap();
        assert_eq!(v.field, "orifice.diameter");
        assert_eq!(v.values.len(), 5);
        assert_eq!((v.values[0], v.values[4]), (0.004, 0.012));
        let v: Variation = "dissipation.mu=1e-3:1e-1:3:log".parse().unwrap();
        assert!((v.values[1] - 1e-2).abs() < 1e-17);
        let v: Variation = "a.b=1,2.5,3".parse().unwrap();
        assert_eq!(v.values, vec![1.0, 2.5, 3.0]);
        assert!(
            "a.b=1:2:0"
                .parse::<Variation>()
                .unwrap_err()
                .to_string()
                .contains("empty")
        );
        assert!("a.b=0:2:3:log".parse::<Variation>().is_err());
        assert!("a.b=x".parse::<Variation>().is_err());
        assert!("a.b".parse::<Variation>().is_err());
    }

    #[test]
    fn shards_partition_the_grid() {
        for len in [0, 1, 7, 100, 101] {
            for n in 1..=9 {
                let mut next = 0;
                for k in 1..=n {
                    let r = shard(len, &format!("{k}/{n}")).unwrap();
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, len);
            }
        }
        assert!(
            shard(10, "0/3").is_err() && shard(10, "4/3").is_err() && shard(10, "1-3").is_err()
        );
    }

    #[test]
    fn fields_are_checked() {
        let scene = Scene::paper();
        let grid = Grid::new(
            &scene,
            vec!["orifice.diameter=0.005,0.007".parse().unwrap()],
        )
        .unwrap();
        assert_eq!(grid.len(), 2);
        let err = Grid::new(&scene, vec!["orifice.diamter=1".parse().unwrap()]).unwrap_err();
        assert!(err.to_string().contains("diameter"), "{err}");
        let err = Grid::new(&scene, vec!["orifice.type=1".parse().unwrap()]).unwrap_err();
        assert!(matches!(err, SweepError::NotNumeric { .. }), "{err}");
        let err = Grid::new(&scene, vec!["nothing.here=1".parse().unwrap()]).unwrap_err();
        assert!(matches!(err, SweepError::UnknownField { .. }), "{err}");
    }
}
