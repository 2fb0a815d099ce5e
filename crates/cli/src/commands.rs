//! The subcommands: each reads its scene, computes, and streams its output.

use serde::Serialize;
use siloflow::core::{DEFAULT_SCENE, Discharge, EndPoint, Model, PowerBudget, evenly_spaced};
use std::io::Write as _;

use crate::args::{
    Cli, Command, FitCommand, MassSelection, OrificeModelArg, SceneArg, SolverArgs, SummaryFormat,
    TableFormat,
};
use crate::failure::Failure;
use crate::{
    accuracy, dem_deck, design, figures, fit, fit_report, input, output, reports, serve, sweep,
    validate,
};

/// One row of `siloflow pressure`.
#[derive(Debug, Serialize)]
struct StressRow {
    depth: f64,
    sigma_zz: f64,
    sigma_rr: f64,
}

/// The masses of `--masses`, or `--points` masses from M0 down to the end mass.
fn masses(model: &Model, selection: MassSelection) -> Result<Vec<f64>, Failure> {
    match selection.points {
        Some(count) => {
            let end = model.silo_mass(EndPoint::of(model).height);
            Ok(evenly_spaced(
                model.initial_silo_mass(),
                end,
                input::point_count(count)?,
            ))
        }
        None => {
            input::bounded_list("masses", &selection.given, model.largest_mass(), "kg")?;
            Ok(selection.given)
        }
    }
}

fn scene_name(scene: &SceneArg) -> String {
    scene
        .scene
        .as_ref()
        .map_or_else(|| "<default scene>".to_owned(), |p| p.display().to_string())
}

fn common(args: crate::args::FitArgs) -> fit_report::Common {
    fit_report::Common {
        data: args.data,
        dem: args.dem,
        scene: args.scene,
        format: args.format,
        plot: args.plot,
        write_scene: args.write_scene,
    }
}

fn run_fit(command: FitCommand) -> Result<(), Failure> {
    let (FitCommand::Orifice { common: args, .. }
    | FitCommand::Pressure { common: args }
    | FitCommand::Discharge { common: args, .. }) = &command;
    common(args.clone()).check_outputs()?;
    match command {
        FitCommand::Orifice {
            common: args,
            free,
            model,
        } => {
            let names: Vec<&str> = free.iter().map(String::as_str).collect();
            let free_c = match names.as_slice() {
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
        } => match window[..] {
            [high, low] => fit::discharge(&common(args), &free, (high, low)),
            _ => Err(Failure::BadInput(format!(
                "--window takes two fractions of the initial mass, HIGH,LOW (e.g. 0.95,0.05); \
                 got {} values",
                window.len()
            ))),
        },
    }
}

fn completions(shell: clap_complete::Shell) -> Result<(), Failure> {
    let mut command = <Cli as clap::CommandFactory>::command();
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut command, "siloflow", &mut script);
    output::text(&script)
}

fn run_summary(
    scene: &SceneArg,
    solver: &SolverArgs,
    fractions: &[f64],
    format: SummaryFormat,
    strict: bool,
) -> Result<(), Failure> {
    reports::check_fractions(fractions)?;
    let (loaded, model) = input::load_scene(scene.scene.as_deref())?;
    let options = input::solver_options(&loaded, solver.method, solver.tolerance)?;
    let discharge = Discharge::solve_with(&model, options)
        .map_err(|e| Failure::from_solve(e, options.method))?;
    let report = reports::RunReport::new(&loaded, &discharge, fractions);
    if strict && !report.warnings.is_empty() {
        let listed: Vec<String> = report
            .warnings
            .iter()
            .map(|w| format!("{} ({})", w.message, w.source))
            .collect();
        return Err(Failure::BadInput(format!(
            "--strict: the scene is outside what its models were validated for: {}",
            listed.join("; ")
        )));
    }
    for warning in &report.warnings {
        // A closed or full standard error must not stop the run.
        let _ = writeln!(
            std::io::stderr(),
            "siloflow: warning: {} ({})",
            warning.message,
            warning.source
        );
    }
    match format {
        SummaryFormat::Json => output::json(&report.json()?),
        SummaryFormat::Text => {
            output::summary_text(&scene_name(scene), &report.summary, &report.times)?;
            match &report.bands {
                Some(bands) => output::bands_text(bands),
                None => Ok(()),
            }
        }
    }
}

fn curve(scene: &SceneArg, selection: MassSelection, format: TableFormat) -> Result<(), Failure> {
    let (loaded, model) = input::load_scene(scene.scene.as_deref())?;
    input::vertical_walls_only(&model, "`siloflow curve` (its stress columns)")?;
    let masses = masses(&model, selection)?;
    output::to_stdout(|out| reports::write_curve(out, &loaded, &model, &masses, format))
}

fn budget(scene: &SceneArg, selection: MassSelection, format: TableFormat) -> Result<(), Failure> {
    let (_, model) = input::load_scene(scene.scene.as_deref())?;
    input::vertical_walls_only(&model, "`siloflow budget`")?;
    let masses = masses(&model, selection)?;
    output::table(masses.iter().map(|&m| PowerBudget::at(&model, m)), format)
}

fn pressure(scene: &SceneArg, mass: f64, points: u64, format: TableFormat) -> Result<(), Failure> {
    let (_, model) = input::load_scene(scene.scene.as_deref())?;
    input::bounded_list("mass", &[mass], model.largest_mass(), "kg")?;
    let height = model.column_height(mass);
    let depths = evenly_spaced(0.0, height, input::point_count(points)?);
    // A hopper's stresses need its effective friction: refused by field before any row.
    model
        .stresses_at(height, height)
        .map_err(|e| Failure::BadInput(e.to_string()))?;
    output::table(
        depths.into_iter().map(|depth| {
            let (sigma_zz, sigma_rr) = model.stresses_at(height, depth).unwrap_or_default();
            StressRow {
                depth,
                sigma_zz,
                sigma_rr,
            }
        }),
        format,
    )
}

fn discharge(
    scene: &SceneArg,
    solver: &SolverArgs,
    times: Vec<f64>,
    points: Option<u64>,
    format: TableFormat,
) -> Result<(), Failure> {
    let (mut loaded, model) = input::load_scene(scene.scene.as_deref())?;
    let options = input::solver_options(&loaded, solver.method, solver.tolerance)?;
    let discharge = Discharge::solve_with(&model, options)
        .map_err(|e| Failure::from_solve(e, options.method))?;
    let times = match points {
        Some(count) => evenly_spaced(0.0, discharge.discharge_time(), input::point_count(count)?),
        None => {
            input::bounded_list("times", &times, f64::MAX, "s")?;
            times
        }
    };
    // The bands solve the perturbed scenes as the rows were solved.
    loaded.solver = options;
    output::to_stdout(|out| reports::write_discharge(out, &loaded, &discharge, &times, format))
}

/// Run the command line.
pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Run {
            scene,
            solver,
            fractions,
            format,
            strict,
        } => run_summary(&scene, &solver, &fractions, format, strict),
        Command::Curve {
            scene,
            masses: selection,
            format,
        } => curve(&scene, selection, format),
        Command::Budget {
            scene,
            masses: selection,
            format,
        } => budget(&scene, selection, format),
        Command::Pressure {
            scene,
            mass,
            points,
            format,
        } => pressure(&scene, mass, points, format),
        Command::Discharge {
            scene,
            solver,
            times,
            points,
            times_file,
            format,
        } => {
            let times = match times_file {
                Some(path) => input::times_file(&path)?,
                None => times,
            };
            discharge(&scene, &solver, times, points, format)
        }
        Command::Plot {
            scene,
            figure,
            out,
            page,
            x_scale,
            y_scale,
            compare,
            labels,
            data,
        } => {
            // The page's size, the title and the labels are checked before any scene is solved.
            let (on, title) = figures::page_of(&page)?;
            figures::check_labels(&labels, 1 + compare.len())?;
            let mut drawn = figures::scenes(scene.scene.as_deref(), &compare)?;
            for (scene, label) in drawn.iter_mut().zip(labels) {
                scene.label = label;
            }
            let mut inputs: Vec<&std::path::Path> = compare.iter().map(|p| p.as_path()).collect();
            inputs.extend(scene.scene.as_deref());
            inputs.extend(data.as_deref());
            figures::plot(
                figure,
                &drawn,
                data.as_deref(),
                &out,
                &inputs,
                &figures::Look {
                    page: &on,
                    title: title.as_deref(),
                    scales: [x_scale, y_scale],
                },
            )
        }
        Command::Sweep(args) => sweep::run(&args),
        Command::Merge { files, out } => sweep::merge(&files, &out),
        Command::Fit(command) => run_fit(command),
        Command::Validate(args) => validate::run(&args),
        Command::Completions { shell } => completions(shell),
        Command::Example => output::text(DEFAULT_SCENE.as_bytes()),
        Command::Serve(args) => serve::run(&args),
        Command::DemDeck(args) => dem_deck::run(&args),
        Command::Design(args) => design::run(&args),
        Command::Accuracy(args) => {
            for &tolerance in &args.tolerances {
                input::check_tolerance(tolerance)?;
            }
            accuracy::run(&args)
        }
    }
}
