//! `siloflow fit`: calibrate the model against measurements or DEM runs.

use std::path::{Path, PathBuf};

use siloflow::core::Scene;
use siloflow::core::sweep::{scene_table, scene_with};
use siloflow::fit::data::{DemRun, Table, increasing, non_negative};
use siloflow::fit::discharge::{Curve, fit_discharge};
use siloflow::fit::orifice::{OrificeModel, OrificeRates, fit_orifice};
use siloflow::fit::pressure::{StressData, fit_pressure};
use siloflow::fit::{Fit, FitError};

use crate::args::SummaryFormat;
use crate::failure::Failure;
use crate::plot::{self, Axes, Series};
use crate::{input, output};

/// What every fit takes besides its own flags.
pub struct Common {
    pub data: Vec<PathBuf>,
    pub dem: Vec<PathBuf>,
    pub scene: Option<PathBuf>,
    pub format: SummaryFormat,
    pub plot: Option<PathBuf>,
}

impl Common {
    /// The data files, for messages.
    fn sources(&self) -> String {
        let names: Vec<String> = self
            .data
            .iter()
            .chain(&self.dem)
            .map(|p| p.display().to_string())
            .collect();
        names.join(", ")
    }
}

fn failure(error: FitError) -> Failure {
    match error {
        FitError::BadData(_) => Failure::BadInput(error.to_string()),
        _ => Failure::Internal(error.to_string()),
    }
}

/// A fit's bad-data error, naming the file it came from.
fn failure_in(source: &str) -> impl Fn(FitError) -> Failure + '_ {
    move |error| match error {
        FitError::BadData(message) if !message.starts_with(source) => {
            Failure::BadInput(format!("{source}: {message}"))
        }
        other => failure(other),
    }
}

fn model_failure(e: String) -> Failure {
    Failure::BadInput(e)
}

/// The grain mass pi d^3 rho_p/6 (kg) of a scene, for DEM grain counts.
fn grain_mass(scene: &Scene) -> Result<f64, Failure> {
    let d = scene.material.grain_diameter;
    let rho = scene.material.particle_density.ok_or_else(|| {
        Failure::BadInput(
            "--dem needs material.particle_density in the scene, for the grain mass".into(),
        )
    })?;
    Ok(std::f64::consts::PI * d * d * d / 6.0 * rho)
}

fn dem_runs(scene: &Scene, paths: &[PathBuf]) -> Result<Vec<DemRun>, Failure> {
    let area = std::f64::consts::PI * scene.silo.diameter * scene.silo.diameter / 4.0;
    let mass = grain_mass(scene)?;
    paths
        .iter()
        .map(|p| DemRun::read(p, mass, area, scene.material.gravity).map_err(failure))
        .collect()
}

/// The scene of a DEM run: its initial mass, its bulk density, and the orifice of its file name.
fn dem_scene(scene: &Scene, run: &DemRun) -> Result<toml::Table, Failure> {
    let mut table = scene_table(scene).map_err(|e| Failure::Internal(e.to_string()))?;
    if let Some(toml::Value::Table(silo)) = table.get_mut("silo") {
        silo.remove("fill_height");
        silo.insert("initial_mass".into(), toml::Value::Float(run.masses[0]));
    }
    let diameter = run.orifice_size_from_name();
    let mut fields = vec!["material.bulk_density"];
    let mut values = vec![run.bulk_density];
    if let Some(d) = diameter {
        fields.push("orifice.diameter");
        values.push(d);
    }
    let edited = scene_with(&table, &fields, &values).map_err(model_failure)?;
    scene_table(&edited).map_err(|e| Failure::Internal(e.to_string()))
}

fn report(fit: &Fit, format: SummaryFormat, residual_unit: &str) -> Result<(), Failure> {
    match format {
        SummaryFormat::Json => {
            let parameters: serde_json::Map<String, serde_json::Value> = fit
                .parameters
                .iter()
                .map(|(name, p)| {
                    (
                        name.clone(),
                        serde_json::json!({ "value": p.value, "stderr": p.stderr }),
                    )
                })
                .collect();
            output::json(&serde_json::json!({
                "parameters": parameters,
                "rms_residual": fit.rms_residual,
                "n_points": fit.n_points,
            }))
        }
        SummaryFormat::Text => {
            let mut text = format!("{:<24} {:>16} {:>14}\n", "parameter", "value", "stderr");
            for (name, p) in &fit.parameters {
                text.push_str(&format!(
                    "{name:<24} {:>16.8e} {:>14.3e}\n",
                    p.value, p.stderr
                ));
            }
            text.push_str(&format!(
                "rms residual: {:.3e} {residual_unit}\npoints: {}\n",
                fit.rms_residual, fit.n_points
            ));
            print!("{text}");
            Ok(())
        }
    }
}

fn one_table(common: &Common) -> Result<Option<Table>, Failure> {
    match common.data.as_slice() {
        [] => Ok(None),
        [path] => Table::read(path).map(Some).map_err(failure),
        _ => Err(Failure::BadInput(
            "give one DATA.csv file for this fit".into(),
        )),
    }
}

/// `fit orifice`: columns orifice_size (m), flow_rate (kg/s), or `--dem` files named `...Do<N>mm...`.
pub fn orifice(common: &Common, model: OrificeModel, free_c: bool) -> Result<(), Failure> {
    let (scene, _) = input::load_scene(common.scene.as_deref())?;
    let (mut sizes, mut rates) = (Vec::new(), Vec::new());
    if let Some(table) = one_table(common)? {
        sizes = table.require("orifice_size").map_err(failure)?;
        rates = table.require("flow_rate").map_err(failure)?;
        non_negative(&table.source, "orifice_size", &sizes).map_err(failure)?;
    }
    for run in dem_runs(&scene, &common.dem)? {
        let size = run.orifice_size_from_name().ok_or_else(|| {
            Failure::BadInput(format!(
                "{}: no `Do<N>mm` orifice size in the file name",
                run.source
            ))
        })?;
        sizes.push(size);
        rates.push(run.steady_flow_rate().map_err(failure)?);
    }
    if sizes.is_empty() {
        return Err(Failure::BadInput("give DATA.csv or --dem files".into()));
    }
    let sources = common.sources();
    let fit = fit_orifice(&scene, &sizes, &rates, model, free_c).map_err(failure_in(&sources))?;
    if let Some(path) = &common.plot {
        let k = fit.parameter("k").map_or(0.0, |p| p.value);
        let predictor = OrificeRates::new(&scene, model).map_err(failure)?;
        let c = fit.parameter("C").map_or(predictor.prefactor, |p| p.value);
        let model_at = |size: f64| predictor.rate(size, k, c).unwrap_or(0.0);
        let (lo, hi) = sizes
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), s| (a.min(*s), b.max(*s)));
        let curve = siloflow::core::evenly_spaced(0.8 * lo, 1.1 * hi, 100)
            .into_iter()
            .map(|s| (s, model_at(s)))
            .collect();
        plot_fit(
            path,
            "flow rate against orifice size (Fig. 5)",
            "orifice size (m)",
            "flow rate Q (kg/s)",
            curve,
            sizes.iter().copied().zip(rates.iter().copied()).collect(),
        )?;
    }
    report(&fit, common.format, "(relative)")
}

/// `fit pressure`: columns mass (kg), sigma_zz_bottom and/or sigma_rr_mean (Pa), or `--dem`.
pub fn pressure(common: &Common) -> Result<(), Failure> {
    let (scene, model) = input::load_scene(common.scene.as_deref())?;
    let mut data = StressData::default();
    if let Some(table) = one_table(common)? {
        data.masses = table.require("mass").map_err(failure)?;
        non_negative(&table.source, "mass", &data.masses).map_err(failure)?;
        data.sigma_zz_bottom = table.column("sigma_zz_bottom");
        data.sigma_rr_mean = table.column("sigma_rr_mean");
    }
    // The DEM base stress: -base_force_z/(A_s - geometric orifice area), a proxy for the paper's
    // sigma_zz_bott averaged over the base.
    let nominal = scene_table(&scene)
        .ok()
        .and_then(|t| {
            t.get("orifice")
                .and_then(|o| o.get("diameter"))
                .and_then(|d| d.as_float())
        })
        .unwrap_or(0.0);
    let base_area = model.silo_area - std::f64::consts::PI * nominal * nominal / 4.0;
    for run in dem_runs(&scene, &common.dem)? {
        data.masses.extend(&run.masses);
        data.sigma_zz_bottom
            .get_or_insert_with(Vec::new)
            .extend(run.base_force.iter().map(|f| f / base_area));
    }
    if data.masses.is_empty() {
        return Err(Failure::BadInput("give DATA.csv or --dem files".into()));
    }
    let sources = common.sources();
    let fit = fit_pressure(&scene, &data).map_err(failure_in(&sources))?;
    if let Some(path) = &common.plot {
        let tan_delta = fit.parameter("tan_delta").map_or(0.0, |p| p.value);
        let base = scene_table(&scene).map_err(|e| Failure::Internal(e.to_string()))?;
        let fitted = scene_with(&base, &["pressure.tan_delta"], &[tan_delta])
            .map_err(model_failure)?
            .resolve()
            .map_err(|e| model_failure(e.to_string()))?;
        let top = data.masses.iter().fold(0.0f64, |a, m| a.max(*m));
        let masses = siloflow::core::evenly_spaced(top, 0.0, 100);
        let curve = masses
            .iter()
            .map(|&m| (m, fitted.stresses.sigma_zz_bottom(fitted.height_of_mass(m))))
            .collect();
        let points = data.sigma_zz_bottom.as_ref().map_or_else(Vec::new, |s| {
            data.masses.iter().copied().zip(s.iter().copied()).collect()
        });
        plot_fit(
            path,
            "base stress against mass (Fig. 3b)",
            "mass in the silo M (kg)",
            "sigma_zz_bottom (Pa)",
            curve,
            points,
        )?;
    }
    report(&fit, common.format, "(relative)")
}

/// `fit discharge`: columns time (s), mass (kg) per file, or `--dem` runs.
pub fn discharge(common: &Common, free: &[String], window: (f64, f64)) -> Result<(), Failure> {
    let (scene, _) = input::load_scene(common.scene.as_deref())?;
    let base = scene_table(&scene).map_err(|e| Failure::Internal(e.to_string()))?;
    let mut curves = Vec::new();
    for path in &common.data {
        let table = Table::read(path).map_err(failure)?;
        let (times, masses) = (
            table.require("time").map_err(failure)?,
            table.require("mass").map_err(failure)?,
        );
        increasing(&table.source, "time", &times).map_err(failure)?;
        non_negative(&table.source, "mass", &masses).map_err(failure)?;
        curves.push(Curve {
            name: name_of(path),
            scene: base.clone(),
            times,
            masses,
        });
    }
    for run in dem_runs(&scene, &common.dem)? {
        let table = dem_scene(&scene, &run)?;
        curves.push(Curve {
            name: name_of(Path::new(&run.source)),
            scene: table,
            times: run.times,
            masses: run.masses,
        });
    }
    if curves.is_empty() {
        return Err(Failure::BadInput(
            "give DATA.csv files or --dem runs".into(),
        ));
    }
    let free: Vec<&str> = free.iter().map(String::as_str).collect();
    let fit = fit_discharge(&curves, &free, window).map_err(failure)?;
    if let Some(path) = &common.plot {
        let fields: Vec<&str> = free
            .iter()
            .filter_map(|n| {
                siloflow::fit::discharge::FREE_PARAMETERS
                    .iter()
                    .find(|(name, _)| name == n)
                    .map(|(_, f)| *f)
            })
            .collect();
        let values: Vec<f64> = free
            .iter()
            .filter_map(|n| fit.parameter(n))
            .map(|p| p.value)
            .collect();
        let mut series = Vec::new();
        for curve in &curves {
            let offset = fit
                .parameter(&format!("offset[{}]", curve.name))
                .map_or(0.0, |p| p.value);
            let model = scene_with(&curve.scene, &fields, &values)
                .map_err(model_failure)?
                .resolve()
                .map_err(|e| model_failure(e.to_string()))?;
            let solved = siloflow::core::Discharge::solve(&model, 1e-10)
                .map_err(|e| Failure::Internal(e.to_string()))?;
            let end = solved.discharge_time();
            let points = siloflow::core::evenly_spaced(0.0, end, 200)
                .into_iter()
                .map(|t| (t + offset, solved.mass_at(t)))
                .collect();
            series.push(Series {
                label: format!("model, {}", curve.name),
                points,
                markers_only: false,
            });
            let step = (curve.times.len() / 200).max(1);
            let data = curve
                .times
                .iter()
                .zip(&curve.masses)
                .step_by(step)
                .map(|(t, m)| (*t, *m))
                .collect();
            series.push(Series {
                label: format!("data, {}", curve.name),
                points: data,
                markers_only: true,
            });
        }
        let axes = Axes {
            title: "mass against time: data and fit",
            x_label: "time t (s)",
            y_label: "mass in the silo M (kg)",
            log_x: false,
            log_y: false,
        };
        plot::write(path, &axes, &series)?;
    }
    report(&fit, common.format, "(of the initial mass)")
}

fn name_of(path: &Path) -> String {
    path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

fn plot_fit(
    path: &Path,
    title: &str,
    x: &str,
    y: &str,
    curve: Vec<(f64, f64)>,
    points: Vec<(f64, f64)>,
) -> Result<(), Failure> {
    let axes = Axes {
        title,
        x_label: x,
        y_label: y,
        log_x: false,
        log_y: false,
    };
    plot::write(
        path,
        &axes,
        &[
            Series {
                label: "fit".into(),
                points: curve,
                markers_only: false,
            },
            Series {
                label: "data".into(),
                points,
                markers_only: true,
            },
        ],
    )
}
