//! Parameter sweeps: a Cartesian grid of scenes that differ in a few dotted numeric fields.
//!
//! Each grid point sets its fields on a copy of the typed base scene ([`Scene::set_field`]), so
//! any numeric field of any law can be swept by its dotted path, e.g. `orifice.diameter` or
//! `dissipation.mu`. Axes are computed point by point, never stored: a grid of 10^12 points, or
//! one shard of it, costs the memory of its rows in flight only.

use std::ops::Range;
use std::str::FromStr;

use crate::fields::UnknownField;
use crate::{Discharge, Scene, SolveError, Summary};
use siloflow_check::FieldError;

/// The most points a grid may have.
pub const MAX_POINTS: u64 = 1 << 40;

/// A sweep that cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// The field is not a numeric field of the scene.
    #[error(transparent)]
    UnknownField(#[from] UnknownField),
    /// Two variations set one quantity: the same field twice, or both ways of giving the fill.
    #[error("{first} and {second}: {reason}")]
    Conflict {
        /// The first field.
        first: String,
        /// The second field.
        second: String,
        /// Why they cannot both vary.
        reason: &'static str,
    },
    /// The values cannot be read.
    #[error("`{spec}`: {reason}")]
    BadSpec {
        /// The whole `FIELD=SPEC`.
        spec: String,
        /// What is wrong and what is expected.
        reason: String,
    },
    /// The grid has more points than can be indexed.
    #[error("the grid has {points} points, more than {MAX_POINTS}")]
    TooLarge {
        /// Its size (saturating).
        points: u128,
    },
    /// The shard is out of range.
    #[error("`{spec}`: {reason}")]
    BadShard {
        /// The spec given.
        spec: String,
        /// What is expected.
        reason: String,
    },
}

/// Why one grid point has no summary.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PointError {
    /// The scene at that point is not valid.
    #[error(transparent)]
    Scene(#[from] FieldError),
    /// Its discharge could not be solved.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// The values of one swept field.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// `count` values from `start` to `stop`, both exact, evenly spaced or (log) geometrically.
    Range {
        /// First value.
        start: f64,
        /// Last value.
        stop: f64,
        /// How many (>= 1).
        count: u64,
        /// Geometric spacing.
        log: bool,
    },
    /// Values listed one by one.
    List(Vec<f64>),
}

impl Values {
    /// How many values.
    pub fn len(&self) -> u64 {
        match self {
            Self::Range { count, .. } => *count,
            Self::List(values) => values.len() as u64,
        }
    }

    /// Whether there are none (never, once parsed).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The `i`-th value: the ends are exact; between them a + f (b - a), or for a log range
    /// 10^(lg a + f (lg b - lg a)) (which neither overflows nor loses subnormal ends, and hits
    /// the decades of a range such as 1e-3:1e3 exactly).
    pub fn value(&self, i: u64) -> f64 {
        match self {
            Self::List(values) => values[i as usize],
            Self::Range {
                start, stop, count, ..
            } if i == 0 || *count == 1 => {
                let _ = stop;
                *start
            }
            Self::Range { stop, count, .. } if i + 1 == *count => *stop,
            Self::Range {
                start,
                stop,
                count,
                log,
            } => {
                let f = i as f64 / (count - 1) as f64;
                if *log {
                    let (a, b) = (start.log10(), stop.log10());
                    10f64.powf(a + f * (b - a))
                } else {
                    start + f * (stop - start)
                }
            }
        }
    }
}

/// One swept field and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Variation {
    /// Dotted path, e.g. `orifice.diameter`.
    pub field: String,
    /// The values, in order.
    pub values: Values,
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
            let count: u64 = parts[2].trim().parse().map_err(|_| {
                bad(&format!(
                    "the count must be a whole number in [1, {MAX_POINTS}]"
                ))
            })?;
            if count == 0 || count > MAX_POINTS {
                return Err(bad(&format!("the count must be in [1, {MAX_POINTS}]")));
            }
            if log && !(start > 0.0 && stop > 0.0) {
                return Err(bad("a log range needs start > 0 and stop > 0"));
            }
            Values::Range {
                start,
                stop,
                count,
                log,
            }
        } else {
            let list = values
                .split(',')
                .map(number)
                .collect::<Result<Vec<f64>, _>>()?;
            if list.is_empty() {
                return Err(bad("no values"));
            }
            Values::List(list)
        };
        Ok(Self {
            field: field.trim().to_owned(),
            values,
        })
    }
}

/// Why the fields `a` and `b` cannot both vary: one field twice would write two columns of one
/// name and solve only the last value; `silo.fill_height` and `silo.initial_mass` each clear the
/// other ([`Scene::set_field`]), so a row would be labelled with a fill it does not solve.
fn conflict(a: &str, b: &str) -> Option<&'static str> {
    let fill = ["silo.fill_height", "silo.initial_mass"];
    if a == b {
        Some("a field varies once; list every value in one --vary (v1,v2,...)")
    } else if fill.contains(&a) && fill.contains(&b) {
        Some("both give the fill (each clears the other): vary one of them")
    } else {
        None
    }
}

/// The Cartesian grid of a sweep, the last variation varying fastest.
#[derive(Debug, Clone)]
pub struct Grid {
    base: Scene,
    variations: Vec<Variation>,
    len: u64,
}

impl Grid {
    /// The grid of `variations` around `scene`, after checking that each field is a numeric
    /// field of the scene.
    pub fn new(scene: &Scene, variations: Vec<Variation>) -> Result<Self, SweepError> {
        let base = scene.clone();
        for (i, variation) in variations.iter().enumerate() {
            base.check_field(&variation.field)?;
            for earlier in &variations[..i] {
                if let Some(reason) = conflict(&earlier.field, &variation.field) {
                    return Err(SweepError::Conflict {
                        first: earlier.field.clone(),
                        second: variation.field.clone(),
                        reason,
                    });
                }
            }
        }
        let size = variations
            .iter()
            .fold(1u128, |n, v| n.saturating_mul(u128::from(v.values.len())));
        if size > u128::from(MAX_POINTS) {
            return Err(SweepError::TooLarge { points: size });
        }
        Ok(Self {
            base,
            variations,
            len: size as u64,
        })
    }

    /// The number of grid points.
    pub fn len(&self) -> u64 {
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

    /// The varied values at grid point `index`, into `values` (one per variation).
    pub fn point_into(&self, index: u64, values: &mut Vec<f64>) {
        values.clear();
        values.resize(self.variations.len(), 0.0);
        let mut rest = index;
        for (slot, variation) in values.iter_mut().zip(&self.variations).rev() {
            let n = variation.values.len();
            *slot = variation.values.value(rest % n);
            rest /= n;
        }
    }

    /// The varied values at grid point `index`.
    pub fn point(&self, index: u64) -> Vec<f64> {
        let mut values = Vec::new();
        self.point_into(index, &mut values);
        values
    }

    /// The scene at the grid point whose varied values are `values`.
    pub fn scene_at(&self, values: &[f64]) -> Scene {
        let mut scene = self.base.clone();
        for (variation, &value) in self.variations.iter().zip(values) {
            // Checked in `new`: every field exists.
            let _ = scene.set_field(&variation.field, value);
        }
        scene
    }

    /// The summary of the grid point whose varied values are `values`, or why there is none.
    pub fn run_at(&self, values: &[f64]) -> Result<Summary, PointError> {
        let scene = self.scene_at(values);
        let model = scene.resolve()?;
        let discharge = Discharge::solve_with(&model, scene.solver)?;
        Ok(Summary::new(&discharge))
    }
}

/// The `k`-th (from 1) of `n` contiguous blocks of `0..len`, given as `K/N`: block sizes differ by
/// at most one, and every index is in exactly one block (exact integer arithmetic).
pub fn shard(len: u64, spec: &str) -> Result<Range<u64>, SweepError> {
    let bad = |reason: &str| SweepError::BadShard {
        spec: spec.to_owned(),
        reason: reason.to_owned(),
    };
    let (k, n) = spec.split_once('/').ok_or_else(|| bad("expected K/N"))?;
    let k: u64 = k
        .trim()
        .parse()
        .map_err(|_| bad("K must be a whole number"))?;
    let n: u64 = n
        .trim()
        .parse()
        .map_err(|_| bad("N must be a whole number"))?;
    if n == 0 || k == 0 || k > n {
        return Err(bad("need 1 <= K <= N"));
    }
    let at = |k: u64| (u128::from(len) * u128::from(k) / u128::from(n)) as u64;
    Ok(at(k - 1)..at(k))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One field twice, or the fill given both ways, is refused: the rows would be labelled
    /// with values that were not solved.
    #[test]
    fn conflicting_variations_are_refused() {
        let scene = Scene::paper();
        let vary = |specs: &[&str]| {
            Grid::new(
                &scene,
                specs
                    .iter()
                    .map(|s| s.parse::<Variation>().unwrap())
                    .collect(),
            )
        };
        let both = vary(&["silo.initial_mass=0.1", "silo.fill_height=0.2"]).unwrap_err();
        assert!(matches!(both, SweepError::Conflict { .. }), "{both}");
        assert!(both.to_string().contains("both give the fill"), "{both}");
        let twice = vary(&["orifice.diameter=0.005", "orifice.diameter=0.006"]).unwrap_err();
        assert!(twice.to_string().contains("varies once"), "{twice}");
        assert!(vary(&["orifice.diameter=0.005", "silo.fill_height=0.2"]).is_ok());
    }

    #[test]
    fn specs() {
        let v: Variation = "orifice.diameter=0.004:0.012:5".parse().unwrap();
        assert_eq!(v.field, "orifice.diameter");
        assert_eq!(v.values.len(), 5);
        assert_eq!((v.values.value(0), v.values.value(4)), (0.004, 0.012));
        let v: Variation = "dissipation.mu=1e-3:1e3:7:log".parse().unwrap();
        // The decades of a decade-aligned log range are exact.
        let decades: Vec<f64> = (0..7).map(|i| v.values.value(i)).collect();
        assert_eq!(decades, [1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3]);
        // The ends are exact, the largest included.
        assert_eq!((v.values.value(0), v.values.value(6)), (1e-3, 1e3));
        // A subnormal start neither overflows nor turns into NaN.
        let v: Variation = "dissipation.mu=1e-310:1:3:log".parse().unwrap();
        assert!(v.values.value(1).is_finite() && v.values.value(1) > 0.0);
        assert_eq!(v.values.value(0), 1e-310);
        let v: Variation = "a.b=1,2.5,3".parse().unwrap();
        assert_eq!(v.values, Values::List(vec![1.0, 2.5, 3.0]));
        assert!(
            "a.b=1:2:0"
                .parse::<Variation>()
                .unwrap_err()
                .to_string()
                .contains("[1, ")
        );
        assert!("a.b=1:2:18446744073709551615".parse::<Variation>().is_err());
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
        // N near 2^64: the products do not overflow, and every index is in one shard.
        let huge = u64::MAX;
        assert_eq!(shard(100, &format!("{huge}/{huge}")).unwrap(), 99..100);
        assert_eq!(shard(100, &format!("1/{huge}")).unwrap(), 0..0);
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
        assert!(
            err.to_string().contains("did you mean `orifice.diameter`"),
            "{err}"
        );
        let err = Grid::new(&scene, vec!["orifice.type=1".parse().unwrap()]).unwrap_err();
        assert!(matches!(err, SweepError::UnknownField(_)), "{err}");
        let (big, other) = (
            "silo.diameter=1:2:1099511627776",
            "orifice.diameter=0.001:0.002:1099511627776",
        );
        let err =
            Grid::new(&scene, vec![big.parse().unwrap(), other.parse().unwrap()]).unwrap_err();
        assert!(matches!(err, SweepError::TooLarge { .. }), "{err}");
    }
}
