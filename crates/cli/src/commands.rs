//! The subcommands.

use serde::Serialize;
use siloflow::core::{CurvePoint, DEFAULT_SCENE, Discharge, Summary, evenly_spaced};

use crate::args::{Cli, Command, SummaryFormat};
use crate::failure::Failure;
use crate::{input, output};

/// One row of `siloflow discharge`.
#[derive(Debug, Serialize)]
struct DischargeRow {
    time: f64,
    mass: f64,
    flow_rate: f64,
}

/// Run the command line.
pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Example => {
            print!("{DEFAULT_SCENE}");
            Ok(())
        }
        Command::Run {
            scene,
            solver,
            format,
        } => {
            let model = input::load_scene(scene.scene.as_deref())?;
            let discharge = Discharge::solve(&model, input::tolerance(solver.tolerance)?)?;
            let summary = Summary::new(&discharge);
            match format {
                SummaryFormat::Json => output::json(&summary),
                SummaryFormat::Text => {
                    let name = scene
                        .scene
                        .map_or_else(|| "<default scene>".to_owned(), |p| p.display().to_string());
                    output::summary_text(&name, &summary)
                }
            }
        }
        Command::Curve {
            scene,
            solver,
            masses,
            points,
            format,
        } => {
            let model = input::load_scene(scene.scene.as_deref())?;
            let masses = match points {
                Some(count) => {
                    let discharge = Discharge::solve(&model, input::tolerance(solver.tolerance)?)?;
                    evenly_spaced(
                        model.initial_mass(),
                        discharge.residual_mass(),
                        input::point_count(count)?,
                    )
                }
                None => {
                    input::non_negative_list("masses", &masses, "kg")?;
                    masses
                }
            };
            let rows: Vec<CurvePoint> = masses.iter().map(|&m| CurvePoint::at(&model, m)).collect();
            output::table(&rows, format)
        }
        Command::Discharge {
            scene,
            solver,
            times,
            points,
            format,
        } => {
            let model = input::load_scene(scene.scene.as_deref())?;
            let discharge = Discharge::solve(&model, input::tolerance(solver.tolerance)?)?;
            let times = match points {
                Some(count) => {
                    evenly_spaced(0.0, discharge.discharge_time(), input::point_count(count)?)
                }
                None => {
                    input::non_negative_list("times", &times, "s")?;
                    times
                }
            };
            let rows: Vec<DischargeRow> = times
                .iter()
                .map(|&time| DischargeRow {
                    time,
                    mass: discharge.mass_at(time),
                    flow_rate: discharge.flow_rate_at(time),
                })
                .collect();
            output::table(&rows, format)
        }
    }
}
