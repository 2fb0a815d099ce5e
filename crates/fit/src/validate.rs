//! The model against a measured discharge, by the measures a researcher reads off M(t)
//! (docs/model.md §13): the plateau flow rate, the times to 50 % and 95 % discharged, the RMS of
//! M(t) over the discharge and the residual mass, each computed the same way on the data and on
//! the model sampled at the data's times.

use std::path::Path;

use serde::Serialize;
use siloflow_core::bands::{Spreads, linearised};
use siloflow_core::{Discharge, Scene};

use crate::FitError;
use crate::data::{DemRun, Table, discharge_series};

/// The plateau is the straight-line fit of M(t) between these fractions of M0.
pub const PLATEAU: (f64, f64) = (0.8, 0.4);

/// The discharged fractions whose times are reported.
pub const FRACTIONS: [f64; 2] = [0.5, 0.95];

/// The discharge, for the RMS of M(t), lasts until the data have lost this share of what they
/// lose in all.
pub const DISCHARGE_SHARE: f64 = 0.99;

/// One measure on the data and on the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Comparison {
    /// The measured value (`None` where the data never get there, such as a time to a fraction
    /// a run that arrests does not reach).
    pub data: Option<f64>,
    /// The model's value (`None` where the model never gets there, such as a time to a fraction
    /// beyond its arrest).
    pub model: Option<f64>,
}

impl Comparison {
    /// (model - data)/data, where both exist and the data are not 0.
    pub fn relative_error(&self) -> Option<f64> {
        let data = self.data.filter(|d| *d != 0.0)?;
        self.model.map(|m| (m - data) / data)
    }
}

/// The validation of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Validation {
    /// The run's name.
    pub run: String,
    /// M0 (kg).
    pub initial_mass: f64,
    /// The plateau flow rate (kg/s): minus the slope of the least-squares line through M(t)
    /// between 80 % and 40 % of M0.
    pub plateau_flow_rate: Comparison,
    /// The times to each of `fractions` discharged, from the opening (s).
    pub times_to_fractions: Vec<(f64, Comparison)>,
    /// The RMS over the discharge of M_model(t) - M_data(t), relative to M0 (`model` holds it;
    /// `data` is 0).
    pub rms_mass_error: f64,
    /// The mass left at the end (kg): the data's last row, the model's residual mass.
    pub residual_mass: Comparison,
}

/// One measure of a validation: its name, SI unit and the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasureRow {
    /// `plateau_flow_rate`, `time_to_<P>_percent` or `residual_mass`.
    pub measure: String,
    /// Its SI unit.
    pub unit: &'static str,
    /// The data's and the model's values.
    pub comparison: Comparison,
}

impl Validation {
    /// The measures as rows, in the order the command line prints them.
    pub fn rows(&self) -> Vec<MeasureRow> {
        let row = |measure: String, unit, comparison| MeasureRow {
            measure,
            unit,
            comparison,
        };
        let mut rows = vec![row(
            "plateau_flow_rate".to_owned(),
            "kg/s",
            self.plateau_flow_rate,
        )];
        for (fraction, comparison) in &self.times_to_fractions {
            let percent = siloflow_check::number(fraction * 100.0);
            rows.push(row(format!("time_to_{percent}_percent"), "s", *comparison));
        }
        rows.push(row("residual_mass".to_owned(), "kg", self.residual_mass));
        rows
    }
}

/// A measured discharge to validate against: its name, the scene of its run (the data's initial
/// mass, and for a LIGGGHTS run its bulk density and orifice), times from the opening (s) and
/// masses (kg).
#[derive(Debug, Clone)]
pub struct MeasuredRun {
    /// The file's stem.
    pub name: String,
    /// The scene derived for the run.
    pub scene: Scene,
    /// t (s), from the opening.
    pub times: Vec<f64>,
    /// M (kg) inside.
    pub masses: Vec<f64>,
    /// The grains' friction written in a LIGGGHTS run's file name as `mu<N>`, if any.
    pub particle_friction: Option<f64>,
}

fn name_of(path: &Path) -> String {
    path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

impl MeasuredRun {
    /// A LIGGGHTS run (`fix print` output of a `dem-deck` deck, or the seed runs' format), its
    /// scene derived from `scene` (docs/model.md §13).
    pub fn dem(path: &Path, scene: &Scene) -> Result<Self, FitError> {
        Self::of_dem(path, DemRun::read_for(path, scene)?, scene)
    }

    /// A LIGGGHTS run's text `text` (see [`Self::dem`]), named `path` in messages.
    pub fn dem_text(path: &Path, text: &str, scene: &Scene) -> Result<Self, FitError> {
        Self::of_dem(path, DemRun::parse_for(path, text, scene)?, scene)
    }

    fn of_dem(path: &Path, run: DemRun, scene: &Scene) -> Result<Self, FitError> {
        Ok(Self {
            name: name_of(path),
            scene: run.scene(scene)?,
            particle_friction: run.particle_friction()?,
            times: run.times,
            masses: run.masses,
        })
    }

    /// A `time,mass` (or `time,discharged_mass`) CSV file, its times from its first row and
    /// its scene `scene` starting from its first mass.
    pub fn table(path: &Path, scene: &Scene) -> Result<Self, FitError> {
        Self::of_table(path, Table::read(path)?, scene)
    }

    /// A `time,mass` table's text `text` (see [`Self::table`]), named `path` in messages.
    pub fn table_text(path: &Path, text: &str, scene: &Scene) -> Result<Self, FitError> {
        Self::of_table(path, Table::parse(path, text)?, scene)
    }

    fn of_table(path: &Path, table: Table, scene: &Scene) -> Result<Self, FitError> {
        let scene_mass = scene
            .resolve()
            .map_err(|e| FitError::Model(e.to_string()))?
            .initial_silo_mass();
        let (mut times, masses) = discharge_series(&table, scene_mass)?;
        let (Some(&t0), Some(&m0)) = (times.first(), masses.first()) else {
            return Err(FitError::BadData(format!("{}: no rows", table.source)));
        };
        times.iter_mut().for_each(|t| *t -= t0);
        let mut run_scene = scene.clone();
        run_scene.silo.initial_mass = Some(m0);
        run_scene.silo.fill_height = None;
        Ok(Self {
            name: name_of(path),
            scene: run_scene,
            times,
            masses,
            particle_friction: None,
        })
    }
}

/// The 95 % band of one of a validation's model measures (docs/model.md §23).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasureBand {
    /// The measure, as in [`Validation::rows`].
    pub measure: String,
    /// Its SI unit.
    pub unit: &'static str,
    /// The band's lower end, cut at 0; `None` where the measure has no band.
    pub low: Option<f64>,
    /// Its upper end.
    pub high: Option<f64>,
    /// Whether the data lie within it.
    pub data_within: Option<bool>,
}

/// A run's validation and, for a scene with a `[calibration]`, the model's 95 % band of each of
/// its measures (the JSON of `siloflow validate` and Python's `validate`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Validated {
    /// The validation.
    #[serde(flatten)]
    pub validation: Validation,
    /// The bands, one per row of [`Validation::rows`]; `None` without a calibration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bands: Option<Vec<MeasureBand>>,
}

/// `run` validated against its scene's model, with the bands of a calibrated scene: each model
/// measure recomputed from the perturbed models as [`validate`] computes it.
pub fn validated(run: &MeasuredRun) -> Result<Validated, FitError> {
    let validation = validate(&run.name, &run.scene, &run.times, &run.masses)?;
    let spreads: Option<Spreads> = linearised(&run.scene, |set| {
        let (fields, values): (Vec<&str>, Vec<f64>) = set.iter().copied().unzip();
        let scene = run.scene.with_fields(&fields, &values).ok()?;
        let v = validate(&run.name, &scene, &run.times, &run.masses).ok()?;
        Some(v.rows().iter().map(|r| r.comparison.model).collect())
    });
    let bands = spreads.map(|spreads| {
        validation
            .rows()
            .into_iter()
            .zip(spreads)
            .map(|(row, spread)| {
                let c = row.comparison;
                let band = c.model.zip(spread).map(|(value, s)| s.about(value, 0.0));
                MeasureBand {
                    measure: row.measure,
                    unit: row.unit,
                    low: band.map(|b| b.0),
                    high: band.map(|b| b.1),
                    data_within: band
                        .zip(c.data)
                        .map(|((low, high), data)| data >= low && data <= high),
                }
            })
            .collect()
    });
    Ok(Validated { validation, bands })
}

/// Minus the slope of the least-squares line through the points (t, M) with M between
/// `PLATEAU.1` and `PLATEAU.0` of `m0`, or `None` with fewer than 3 such points.
fn plateau_rate(times: &[f64], masses: &[f64], m0: f64) -> Option<f64> {
    let (hi, lo) = (PLATEAU.0 * m0, PLATEAU.1 * m0);
    let points: Vec<(f64, f64)> = times
        .iter()
        .zip(masses)
        .filter(|(_, m)| **m <= hi && **m >= lo)
        .map(|(t, m)| (*t, *m))
        .collect();
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let t_mean = points.iter().map(|p| p.0).sum::<f64>() / n;
    let m_mean = points.iter().map(|p| p.1).sum::<f64>() / n;
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(sxy, sxx), (t, m)| {
        (
            sxy + (t - t_mean) * (m - m_mean),
            sxx + (t - t_mean).powi(2),
        )
    });
    (sxx > 0.0).then(|| -sxy / sxx)
}

/// The first time at which M falls to `mass`, linearly interpolated between rows; `None` if it
/// never does.
fn time_to_reach(times: &[f64], masses: &[f64], mass: f64) -> Option<f64> {
    let i = masses.iter().position(|m| *m <= mass)?;
    if i == 0 {
        return Some(times[0]);
    }
    let (t0, t1, m0, m1) = (times[i - 1], times[i], masses[i - 1], masses[i]);
    Some(t0 + (t1 - t0) * (m0 - mass) / (m0 - m1))
}

/// Compare the measured discharge (`times` from the opening, s; `masses`, kg) of the run `run`
/// with the model of `scene` (whose initial mass is the data's).
pub fn validate(
    run: &str,
    scene: &Scene,
    times: &[f64],
    masses: &[f64],
) -> Result<Validation, FitError> {
    let bad = |message: String| FitError::BadData(format!("{run}: {message}"));
    let (Some(&m0), Some(&last)) = (masses.first(), masses.last()) else {
        return Err(bad("no rows".into()));
    };
    if !(m0 > 0.0) {
        return Err(bad("the first mass is not positive".into()));
    }
    let model = scene
        .resolve()
        .map_err(|e| FitError::Model(e.to_string()))?;
    let discharge =
        Discharge::solve_with(&model, scene.solver).map_err(|e| FitError::Model(e.to_string()))?;
    let modelled: Vec<f64> = times.iter().map(|t| discharge.mass_at(*t)).collect();
    let data_rate = plateau_rate(times, masses, m0).ok_or_else(|| {
        bad(format!(
            "fewer than 3 rows between {} % and {} % of the initial mass: no plateau",
            PLATEAU.0 * 100.0,
            PLATEAU.1 * 100.0
        ))
    })?;
    // Every fraction has its row: where the data or the model never get there, it says so.
    let times_to_fractions = FRACTIONS
        .iter()
        .map(|&f| {
            let target = (1.0 - f) * m0;
            let data = time_to_reach(times, masses, target);
            let model =
                (discharge.residual_mass() < target).then(|| discharge.time_to_reach(target));
            (f, Comparison { data, model })
        })
        .collect();
    // The discharge ends where the data have lost 99 % of all they lose.
    let end_mass = last + (1.0 - DISCHARGE_SHARE) * (m0 - last);
    let end = masses
        .iter()
        .position(|m| *m <= end_mass)
        .map_or(masses.len(), |i| i + 1);
    let squares: f64 = modelled[..end]
        .iter()
        .zip(&masses[..end])
        .map(|(m, d)| ((m - d) / m0).powi(2))
        .sum();
    Ok(Validation {
        run: run.to_owned(),
        initial_mass: m0,
        plateau_flow_rate: Comparison {
            data: Some(data_rate),
            model: plateau_rate(times, &modelled, m0),
        },
        times_to_fractions,
        rms_mass_error: (squares / end as f64).sqrt(),
        residual_mass: Comparison {
            data: Some(last),
            model: Some(discharge.residual_mass()),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plateau_rate_of_a_straight_discharge_is_its_slope() {
        // M = 1 - 0.1 t: the line through the rows between 0.8 and 0.4 has slope -0.1.
        let times: Vec<f64> = (0..=100).map(|i| f64::from(i) * 0.1).collect();
        let masses: Vec<f64> = times.iter().map(|t| 1.0 - 0.1 * t).collect();
        let rate = plateau_rate(&times, &masses, 1.0).unwrap();
        assert!((rate - 0.1).abs() < 1e-12, "{rate}");
        // Half-discharged at t = 5, 95 % at t = 9.5, between rows.
        assert!((time_to_reach(&times, &masses, 0.5).unwrap() - 5.0).abs() < 1e-9);
        assert!((time_to_reach(&times, &masses, 0.05).unwrap() - 9.5).abs() < 1e-9);
        assert_eq!(time_to_reach(&times, &masses, -1.0), None);
    }

    #[test]
    fn the_model_against_its_own_discharge_agrees() {
        // Data made from the default scene's own M(t) at 1 ms (an independent integrator would do
        // as well: the point is that each measure agrees with itself), then the model's
        // Beverloo-like plateau against Q(M) at 60 % of M0.
        let scene = Scene::paper();
        let model = scene.resolve().unwrap();
        let discharge = Discharge::solve_with(&model, scene.solver).unwrap();
        let end = discharge.discharge_time();
        let times: Vec<f64> = (0..=((end * 1000.0) as usize + 100))
            .map(|i| i as f64 * 1e-3)
            .collect();
        let masses: Vec<f64> = times.iter().map(|t| discharge.mass_at(*t)).collect();
        let v = validate("self", &scene, &times, &masses).unwrap();
        assert!(v.plateau_flow_rate.relative_error().unwrap().abs() < 1e-12);
        for (f, c) in &v.times_to_fractions {
            assert!(c.relative_error().unwrap().abs() < 1e-6, "{f}: {c:?}");
        }
        assert!(v.rms_mass_error < 1e-12);
        // Between 80 % and 40 % of M0, Q varies by a few per cent around Q(60 % M0).
        let q60 = model.flow_rate(0.6 * model.initial_flowing_mass());
        assert!((v.plateau_flow_rate.data.unwrap() / q60 - 1.0).abs() < 0.05);
        // Data that open 2 s late: every time to a fraction is 2 s longer than the model's,
        // the plateau and the residual unchanged.
        let delay = 2.0;
        let late: Vec<f64> = times
            .iter()
            .map(|t| discharge.mass_at((t - delay).max(0.0)))
            .collect();
        let v = validate("late", &scene, &times, &late).unwrap();
        for (f, c) in &v.times_to_fractions {
            assert!(
                (c.data.unwrap() - c.model.unwrap() - delay).abs() < 1e-6,
                "{f}: {c:?}"
            );
        }
        assert!(v.plateau_flow_rate.relative_error().unwrap().abs() < 1e-9);
        assert!(v.rms_mass_error > 0.01);
    }
}
