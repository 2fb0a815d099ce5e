//! The subcommands.

use serde::Serialize;
use siloflow::core::{
    CurvePoint, DEFAULT_SCENE, Discharge, EndPoint, Model, PowerBudget, Summary, evenly_spaced,
};

use crate::args::{
    Cli, Command, FitCommand, MassSelection, OrificeModelArg, SceneArg, SolverArgs, SummaryFormat,
};
use crate::failure::Failure;
use crate::{accuracy, figures, fit, input, output, sweep};

/// One row of `siloflow discharge`.
#[derive(Debug, Serialize)]
struct DischargeRow {
    time: f64,
    mass: f64,
    flow_rate: f64,
}

/// One row of `siloflow pressure`.
#[derive(Debug, Serialize)]
struct StressRow {
    depth: f64,
    sigma_zz: f64,
    sigma_rr: f64,
}

/// The masses of `--masses`, or `--points` masses from M0 down to the end mass.
fn masses(model: &Model, selection: MassSelection) -> Result<Vec<f64>, Failure> {
    let MassSelection {
        given: masses,
        points,
    } = selection;
    match points {
        Some(count) => {
            let end = model.mass_at_height(EndPoint::of(model).height);
            Ok(evenly_spaced(
                model.initial_mass(),
                end,
                input::point_count(count)?,
            ))
        }
        None => {
            input::non_negative_list("masses", &masses, "kg")?;
            Ok(masses)
        }
    }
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

fn common(args: crate::args::FitArgs) -> fit::Common {
    fit::Common {
        data: args.data,
        dem: args.dem,
        scene: args.scene,
        format: args.format,
        plot: args.plot,
    }
}

fn run_fit(command: FitCommand) -> Result<(), Failure> {
    match command {
        FitCommand::Orifice {
            common: args,
            free,
            model,
        } => {
            let free_c = match free
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>()
                .as_slice()
            {
                ["k"] => false,
                ["k", "C"] | ["C", "k"] => true,
                other => {
                    return Err(Failure::BadInput(format!(
                        "--free {}: expected k or k,C",
                        other.join(",")
                    )));
                }
            };
            let model = match model {
                OrificeModelArg::Beverloo => siloflow::fit::orifice::OrificeModel::Beverloo,
                OrificeModelArg::Eq8 => siloflow::fit::orifice::OrificeModel::Eq8,
            };
            fit::orifice(&common(args), model, free_c)
        }
        FitCommand::Pressure { common: args } => fit::pressure(&common(args)),
        FitCommand::Discharge {
            common: args,
            free,
            window,
        } => fit::discharge(&common(args), &free, (window[0], window[1])),
    }
}

/// Run the command line.
pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Plot {
            scene,
            figure,
            out,
            compare,
            data,
        } => {
            let drawn = figures::scenes(scene.scene.as_deref(), &compare)?;
            figures::plot(figure, &drawn, data.as_deref(), &out)
        }
        Command::Sweep {
            scene,
            vary,
            out,
            format,
            shard,
        } => sweep::run(&sweep::Options {
            scene: scene.scene,
            vary,
            out,
            format,
            shard,
        }),
        Command::Merge { files, out } => sweep::merge(&files, &out),
        Command::Fit(command) => run_fit(command),
        Command::Completions { shell } => {
            let mut command = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut command, "siloflow", &mut std::io::stdout());
            Ok(())
        }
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
            no_inertial,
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
                inertial: !no_inertial,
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
            masses: selection,
            format,
        } => {
            let (_, model) = input::load_scene(scene.scene.as_deref())?;
            let rows: Vec<CurvePoint> = masses(&model, selection)?
                .iter()
                .map(|&m| CurvePoint::at(&model, m))
                .collect();
            output::table(&rows, format)
        }
        Command::Budget {
            scene,
            masses: selection,
            format,
        } => {
            let (_, model) = input::load_scene(scene.scene.as_deref())?;
            let rows: Vec<PowerBudget> = masses(&model, selection)?
                .iter()
                .map(|&m| PowerBudget::at(&model, m))
                .collect();
            output::table(&rows, format)
        }
        Command::Pressure {
            scene,
            mass,
            points,
            format,
        } => {
            let (_, model) = input::load_scene(scene.scene.as_deref())?;
            input::non_negative_list("mass", &[mass], "kg")?;
            let height = model.height_of_mass(mass);
            let rows: Vec<StressRow> = evenly_spaced(0.0, height, input::point_count(points)?)
                .into_iter()
                .map(|depth| StressRow {
                    depth,
                    sigma_zz: model.stresses.sigma_zz(depth),
                    sigma_rr: model.stresses.sigma_rr(depth),
                })
                .collect();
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
