//! The subcommands.

use serde::Serialize;
use siloflow::core::{
    CurvePoint, DEFAULT_SCENE, Discharge, EndPoint, Model, Summary, evenly_spaced,
};

use crate::args::{Cli, Command, SceneArg, SolverArgs, SummaryFormat};
use crate::failure::Failure;
use crate::{accuracy, input, output};

/// One row of `siloflow discharge`.
#[derive(Debug, Serialize)]
struct DischargeRow {
    time: f64,
    mass: f64,
    flow_rate: f64,
}

/// Load the scene and solve its discharge with the scene's and the command line's options.
fn solve(scene: &SceneArg, solver: &SolverArgs) -> Result<Discharge, Failure> {
    let (scene, model) = input::load_scene(scene.scene.as_deref())?;
    let options = input::solver_options(&scene, solver)?;
    Ok(Discharge::solve_with(&model, options)?)
}

fn scene_name(scene: &SceneArg) -> String {
    scene
        .scene
        .as_ref()
        .map_or_else(|| "<default scene>".to_owned(), |p| p.display().to_string())
}

/// Run the command line.
pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Example => {
            print!("{DEFAULT_SCENE}");
            Ok(())
        }
        Command::Accuracy {
            cases,
            tolerances,
            plot,
            plot_case,
            min_time_ms,
            json,
        } => {
            for &tolerance in &tolerances {
                input::check_tolerance(tolerance)?;
            }
            accuracy::run(&accuracy::Options {
                cases,
                tolerances,
                plot,
                plot_case,
                json,
                min_time: std::time::Duration::from_millis(min_time_ms),
            })
        }
        Command::Run {
            scene,
            solver,
            format,
        } => {
            let summary = Summary::new(&solve(&scene, &solver)?);
            match format {
                SummaryFormat::Json => output::json(&summary),
                SummaryFormat::Text => output::summary_text(&scene_name(&scene), &summary),
            }
        }
        Command::Curve {
            scene,
            masses,
            points,
            format,
        } => {
            let (_, model): (_, Model) = input::load_scene(scene.scene.as_deref())?;
            let masses = match points {
                Some(count) => {
                    let end = model.mass_at_height(EndPoint::of(&model).height);
                    evenly_spaced(model.initial_mass(), end, input::point_count(count)?)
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
            let discharge = solve(&scene, &solver)?;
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
