//! `siloflow plot`: the paper's figures for one scene or several, with measured data on top.

use std::path::{Path, PathBuf};

use siloflow::core::bands::{discharge_bands, flow_rate_bands};
use siloflow::core::{CurvePoint, Discharge, EndPoint, Model, PowerBudget, Scene};

use crate::args::{Figure, PageArgs};
use crate::failure::Failure;
use crate::input;
use crate::page::Page;
use crate::plot::{self, Axes, Scale, Series};
use crate::sampling::adaptive;

/// The largest data file overlaid on a figure (bytes).
const MAX_DATA_BYTES: u64 = 1 << 28;

/// The largest magnitude of a data value drawn (SI units): far beyond any silo, and far enough
/// from the largest double that an axis spanning the data stays finite.
const MAX_DATA_VALUE: f64 = 1e100;

/// A scene to draw and its legend label.
pub struct Drawn {
    pub label: String,
    pub model: Model,
    /// The scene itself: its solver options, and its `[calibration]` for the bands.
    pub scene: Scene,
}

/// Refuse more `--label`s than the `scenes` drawn, or an empty one.
pub fn check_labels(labels: &[String], scenes: usize) -> Result<(), Failure> {
    if labels.len() > scenes {
        return Err(Failure::BadInput(format!(
            "--label given {} times for {scenes} scene(s): one label per scene at most (the main \
             scene's, then each --compare's)",
            labels.len()
        )));
    }
    if let Some(i) = labels.iter().position(|l| l.trim().is_empty()) {
        return Err(Failure::BadInput(format!(
            "--label number {} is empty: a legend entry needs words",
            i + 1
        )));
    }
    Ok(())
}

/// Load the scenes: the main one, then each `--compare`.
pub fn scenes(main: Option<&Path>, compare: &[PathBuf]) -> Result<Vec<Drawn>, Failure> {
    // A legend reads words: a file stem's underscores as spaces.
    let label = |p: Option<&Path>| {
        p.and_then(|p| p.file_stem()).map_or_else(
            || "default scene".to_owned(),
            |s| plot::legend_name(&s.to_string_lossy()),
        )
    };
    let mut drawn = Vec::new();
    for path in std::iter::once(main).chain(compare.iter().map(|p| Some(p.as_path()))) {
        let (scene, model) = input::load_scene(path)?;
        drawn.push(Drawn {
            label: label(path),
            model,
            scene,
        });
    }
    Ok(drawn)
}

fn end_mass(model: &Model) -> f64 {
    model.silo_mass(EndPoint::of(model).height)
}

/// The figure's axes: title, x (label, CSV column), y (label), and the series of one scene.
fn series(figure: Figure, d: &Drawn, several: bool) -> Result<Vec<Series>, Failure> {
    let name = |what: &str| {
        if several {
            format!("{}: {what}", d.label)
        } else {
            what.to_owned()
        }
    };
    let m = &d.model;
    if matches!(figure, Figure::PressuresVsMass | Figure::Budget) {
        input::vertical_walls_only(m, "this figure")?;
    }
    Ok(match figure {
        Figure::FlowVsMass => vec![flow_against_mass(d)],
        Figure::MassVsTime => vec![mass_against_time(d)?],
        Figure::PressuresVsMass => {
            let masses = adaptive(m.initial_silo_mass(), 0.0, |mass| {
                let p = CurvePoint::at(m, mass);
                vec![p.sigma_zz_bottom, p.sigma_rr_mean]
            });
            let points: Vec<CurvePoint> =
                masses.iter().map(|&mass| CurvePoint::at(m, mass)).collect();
            let pick = |f: fn(&CurvePoint) -> f64| points.iter().map(|p| (p.mass, f(p))).collect();
            vec![
                Series::line(name("σ_{zz} on the base"), pick(|p| p.sigma_zz_bottom)),
                Series::line(name("⟨σ_{rr}⟩ on the wall"), pick(|p| p.sigma_rr_mean)),
            ]
        }
        Figure::Budget => budget(m, name),
        Figure::PressureProfile => {
            // Through both sections of a hopper (docs/model.md §24): refused by field without
            // the grains' effective friction.
            let height = m.initial_height;
            m.stresses_at(height, height)
                .map_err(|e| Failure::BadInput(e.to_string()))?;
            let at = |z: f64| m.stresses_at(height, z).unwrap_or_default();
            let depths = adaptive(0.0, height, |z| {
                let (zz, rr) = at(z);
                vec![zz, rr]
            });
            let pick = |f: &dyn Fn(f64) -> f64| depths.iter().map(|&z| (z, f(z))).collect();
            let wall = if m.hopper.is_some() {
                "σ_{rr}, and the hopper wall's normal stress"
            } else {
                "σ_{rr}"
            };
            vec![
                Series::line(name("σ_{zz}"), pick(&|z| at(z).0)),
                Series::line(name(wall), pick(&|z| at(z).1)),
            ]
        }
    })
}

/// Q(M) over Beverloo's rate (Q itself where that is 0), M0 down to the end mass (Fig. 6a), with
/// its 95 % band for a calibrated scene.
fn flow_against_mass(d: &Drawn) -> Series {
    let m = &d.model;
    let beverloo = m.beverloo_flow_rate();
    let scale = if beverloo > 0.0 { beverloo } else { 1.0 };
    let masses = adaptive(m.initial_silo_mass(), end_mass(m), |mass| {
        vec![m.silo_flow_rate(mass) / scale]
    });
    let points: Vec<(f64, f64)> = masses
        .iter()
        .map(|&mass| (mass, m.silo_flow_rate(mass) / scale))
        .collect();
    let band = flow_rate_bands(&d.scene, &masses)
        .map(|spreads| plot::band(&points, &spreads, scale))
        .unwrap_or_default();
    Series::line(d.label.clone(), points).with_band(band)
}

/// M(t) from the opening to the end of the discharge, with the scene's solver (Fig. 6b), with
/// its 95 % band for a calibrated scene.
fn mass_against_time(d: &Drawn) -> Result<Series, Failure> {
    let discharge = Discharge::solve_with(&d.model, d.scene.solver)?;
    let times = adaptive(0.0, discharge.discharge_time(), |t| {
        vec![discharge.mass_at(t)]
    });
    let points: Vec<(f64, f64)> = times.iter().map(|&t| (t, discharge.mass_at(t))).collect();
    let band = discharge_bands(&d.scene, &times)
        .map(|(masses, _)| plot::band(&points, &masses, 1.0))
        .unwrap_or_default();
    Ok(Series::line(d.label.clone(), points).with_band(band))
}

/// The energy budget's terms per unit flow rate against M (Figs. 4, 8), labelled by `name`.
fn budget(m: &siloflow::core::Model, name: impl Fn(&str) -> String) -> Vec<Series> {
    let budgets: Vec<PowerBudget> = adaptive(m.initial_silo_mass(), end_mass(m), |mass| {
        let b = PowerBudget::at(m, mass);
        vec![
            b.gravity_power_per_flow_rate,
            b.load_power_per_flow_rate,
            b.outflow_power_per_flow_rate,
            b.dissipated_power_per_flow_rate,
            b.dissipated_upper_per_flow_rate,
            b.dissipated_converging_per_flow_rate,
        ]
    })
    .into_iter()
    .map(|mass| PowerBudget::at(m, mass))
    .collect();
    let pick = |f: fn(&PowerBudget) -> f64| budgets.iter().map(|b| (b.mass, f(b))).collect();
    let mut lines = vec![Series::line(
        name("gravity"),
        pick(|b| b.gravity_power_per_flow_rate),
    )];
    // A silo without a load draws no load line (a line at 0 over the outflow's hides it).
    if m.load_pressure > 0.0 || m.overweight_mass > 0.0 {
        lines.push(Series::line(
            name("load"),
            pick(|b| b.load_power_per_flow_rate),
        ));
    }
    lines.extend([
        Series::line(name("outflow"), pick(|b| b.outflow_power_per_flow_rate)),
        Series::line(
            name("dissipated"),
            pick(|b| b.dissipated_power_per_flow_rate),
        ),
        Series::line(
            name("dissipated, upper column"),
            pick(|b| b.dissipated_upper_per_flow_rate),
        ),
        Series::line(
            name("dissipated, converging zone"),
            pick(|b| b.dissipated_converging_per_flow_rate),
        ),
    ]);
    if m.reach_bounds_head() {
        lines.push(Series::line(
            name("dissipated, plug above the reach"),
            pick(|b| b.dissipated_above_reach_per_flow_rate),
        ));
    }
    if m.stagnant_mass > 0.0 {
        lines.push(Series::line(
            name("dissipated, fall below the heap's floor"),
            pick(|b| b.dissipated_below_floor_per_flow_rate),
        ));
    }
    if m.reach_load.is_some() {
        lines.push(Series::line(
            name("dissipated, load the reach does not pass"),
            pick(|b| b.dissipated_screened_load_per_flow_rate),
        ));
    }
    if m.load_off_footprint() > 0.0 {
        lines.push(Series::line(
            name("dissipated, load off the orifice's footprint"),
            pick(|b| b.dissipated_off_footprint_per_flow_rate),
        ));
    }
    lines
}

/// Title, x label, y label, and the data columns: x, then the y columns it may hold.
fn layout(
    figure: Figure,
    ratio: bool,
) -> (
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static [&'static str],
) {
    match figure {
        Figure::FlowVsMass => (
            "flow rate against mass (Fig. 6a)",
            "mass in the silo M (kg)",
            if ratio {
                "Q / Q_{Beverloo}"
            } else {
                "flow rate Q (kg/s)"
            },
            "mass",
            &["flow_rate"],
        ),
        Figure::MassVsTime => (
            "mass against time (Fig. 6b)",
            "time t (s)",
            "mass in the silo M (kg)",
            "time",
            &["mass"],
        ),
        Figure::PressuresVsMass => (
            "base and mean wall stresses (Fig. 3)",
            "mass in the silo M (kg)",
            "stress σ (Pa)",
            "mass",
            &["sigma_zz_bottom", "sigma_rr_mean"],
        ),
        Figure::Budget => (
            "energy budget per unit flow rate (Figs. 4, 8)",
            "mass in the silo M (kg)",
            "power / flow rate (J/kg)",
            "mass",
            &[
                "gravity_power_per_flow_rate",
                "outflow_power_per_flow_rate",
                "dissipated_power_per_flow_rate",
                "dissipated_upper_per_flow_rate",
                "dissipated_converging_per_flow_rate",
            ],
        ),
        Figure::PressureProfile => (
            "stresses down the column at the initial fill",
            "depth below the free surface (m)",
            "stress σ (Pa)",
            "depth",
            &["sigma_zz", "sigma_rr"],
        ),
    }
}

/// Measured points from `path`: the figure's x column against each y column present.
fn data_series(path: &Path, x: &str, ys: &[&str], y_scale: f64) -> Result<Vec<Series>, Failure> {
    let bad = |e: &dyn std::fmt::Display| Failure::BadInput(format!("{}: {e}", path.display()));
    let text = input::read(path, MAX_DATA_BYTES, "a data file")?;
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| bad(&e))?.clone();
    let column = |name: &str| headers.iter().position(|h| h.trim() == name);
    let xi = column(x).ok_or_else(|| {
        bad(&format!(
            "no `{x}` column (columns: {})",
            headers.iter().collect::<Vec<_>>().join(",")
        ))
    })?;
    let present: Vec<(usize, &str)> = ys
        .iter()
        .filter_map(|y| column(y).map(|i| (i, *y)))
        .collect();
    if present.is_empty() {
        return Err(bad(&format!(
            "this figure draws the column{} {}, and the file has none of them (its columns: {})",
            if ys.len() == 1 { "" } else { "s" },
            ys.join(", "),
            headers.iter().collect::<Vec<_>>().join(",")
        )));
    }
    let mut series: Vec<Series> = present
        .iter()
        .map(|(_, y)| Series::markers(format!("data: {y}"), Vec::new()))
        .collect();
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(&e))?;
        let number = |i: usize| -> Result<f64, Failure> {
            record
                .get(i)
                .and_then(|v| v.trim().parse::<f64>().ok())
                .filter(|v| v.abs() <= MAX_DATA_VALUE)
                .ok_or_else(|| {
                    bad(&format!(
                        "row {}, column `{}`: not a finite number of at most {MAX_DATA_VALUE:e} \
                         in magnitude (SI units)",
                        row + 2,
                        headers.get(i).unwrap_or("?")
                    ))
                })
        };
        let xv = number(xi)?;
        for (s, (i, _)) in series.iter_mut().zip(&present) {
            s.points.push((xv, number(*i)? / y_scale));
        }
    }
    Ok(series)
}

/// How a figure is set: its page, its title (`None` for the figure's own, `Some("")` for none)
/// and its axes' scales.
pub struct Look<'a> {
    pub page: &'a Page,
    pub title: Option<&'a str>,
    pub scales: [Scale; 2],
}

/// The page and the title `--size`, `--dpi`, `--width`, `--height`, `--style`, `--title` and
/// `--no-title` ask for: the title `None` for the figure's own, `Some("")` for none (also the
/// default at `--size`).
pub fn page_of(args: &PageArgs) -> Result<(Page, Option<String>), Failure> {
    let page = match &args.size {
        Some(size) => {
            let millimetres = crate::page::parse_size(size)
                .map_err(|e| Failure::BadInput(format!("--size {e}")))?;
            if !(args.dpi >= 50.0 && args.dpi <= 2400.0) {
                return Err(Failure::BadInput(format!(
                    "--dpi {}: dots per inch in [50, 2400]",
                    siloflow::check::number(args.dpi)
                )));
            }
            Page::of_millimetres(millimetres, args.dpi, args.style)?
        }
        None => Page::of_pixels((args.width, args.height), args.style),
    };
    // A figure sized for print has no title unless one is given: its caption says what it is.
    let title = if args.no_title || (args.size.is_some() && args.title.is_none()) {
        Some(String::new())
    } else {
        args.title.clone()
    };
    Ok((page, title))
}

/// A figure ready to draw: its title, axis labels and series.
struct Figured {
    title: String,
    x_label: &'static str,
    y_label: &'static str,
    series: Vec<Series>,
}

/// `figure` for `drawn` scenes, with optional measured `data`; `given_title` replaces the
/// figure's own (an empty one leaves none).
fn figured(
    figure: Figure,
    drawn: &[Drawn],
    data: Option<&Path>,
    given_title: Option<&str>,
) -> Result<Figured, Failure> {
    let beverloo = drawn[0].model.beverloo_flow_rate();
    let ratio =
        figure == Figure::FlowVsMass && drawn.iter().all(|d| d.model.beverloo_flow_rate() > 0.0);
    let mut all = Vec::new();
    for d in drawn {
        all.extend(series(figure, d, drawn.len() > 1)?);
    }
    let (title, x_label, y_label, x_column, y_columns) = layout(figure, ratio);
    if let Some(path) = data {
        let scale = if ratio { beverloo } else { 1.0 };
        all.extend(data_series(path, x_column, y_columns, scale)?);
    }
    // The title names the scene drawn (its file's stem), or says how many are compared.
    let title = match (given_title, drawn) {
        (Some(given), _) => given.to_owned(),
        (None, [one]) => format!("{title}: {}", one.label),
        (None, many) => format!("{title}: {} scenes", many.len()),
    };
    Ok(Figured {
        title,
        x_label,
        y_label,
        series: all,
    })
}

impl Figured {
    fn axes(&self, [x_scale, y_scale]: [Scale; 2]) -> Axes<'_> {
        Axes {
            title: &self.title,
            x_label: self.x_label,
            y_label: self.y_label,
            x_scale,
            y_scale,
        }
    }
}

/// Draw `figure` for `drawn` scenes, with optional measured `data`, to `out`, which may be none
/// of `inputs`.
pub fn plot(
    figure: Figure,
    drawn: &[Drawn],
    data: Option<&Path>,
    out: &Path,
    inputs: &[&Path],
    look: &Look<'_>,
) -> Result<(), Failure> {
    let figured = figured(figure, drawn, data, look.title)?;
    plot::write_on(
        out,
        inputs,
        &figured.axes(look.scales),
        &figured.series,
        look.page,
    )
}

/// `figure` for `drawn` scenes as `siloflow plot` draws it by default (900 x 600 px, the axes'
/// scales chosen by the data), as SVG text.
pub fn svg(figure: Figure, drawn: &[Drawn]) -> Result<String, Failure> {
    let figured = figured(figure, drawn, None, None)?;
    let page = Page::of_pixels((900, 600), crate::page::Style::default());
    plot::render(&figured.axes([Scale::Auto; 2]), &figured.series, &page)
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    /// Fig. 6a of a silo that keeps a stagnant heap (docs/model.md §15): without dissipation
    /// Q = K sqrt((M - M_h)/(rho_b A_s)) with the heap of the formula, 0 at the end mass
    /// M_h (the curve once used the mass in the silo as the flowing column's).
    #[test]
    fn the_flow_curve_of_a_heaped_silo_counts_the_heap_out() {
        let text = "[silo]\ndiameter = 0.016\nfill_height = 0.049\n[material]\n\
                    grain_diameter = 0.001\nbulk_density = 1450.0\ntan_repose = 0.3\n[orifice]\n\
                    type = \"circle\"\ndiameter = 0.006\n[pressure]\ntype = \"walters\"\n\
                    tan_delta = 0.204\nwall_friction = 0.5\n[dissipation]\ntype = \"none\"\n";
        let (scene, model) = siloflow::core::Scene::load(text).unwrap();
        let drawn = Drawn {
            label: "heap".into(),
            model,
            scene,
        };
        let model = &drawn.model;
        let (r, a, slope) = (0.008f64, 0.003f64, 0.3);
        let heap =
            1450.0 * 2.0 * PI * slope * (r.powi(3) / 3.0 - a * r * r / 2.0 + a.powi(3) / 6.0);
        let h = 0.006 - 1.72e-3;
        let k = (2.0 * 9.81f64).sqrt() * 0.5 * 1450.0 * PI * h * h / 4.0;
        let beverloo = model.beverloo_flow_rate();
        let points = flow_against_mass(&drawn).points;
        let (first, last) = (points[0], points[points.len() - 1]);
        assert!((last.0 / heap - 1.0).abs() < 1e-13 && last.1 == 0.0);
        for (mass, ratio) in [first, points[points.len() / 2]] {
            let z = (mass - heap) / (1450.0 * PI * r * r);
            let expected = k * z.sqrt() / beverloo;
            assert!(
                (ratio / expected - 1.0).abs() < 1e-13,
                "{mass}: {ratio} vs {expected}"
            );
        }
    }
}
