//! Command-line arguments.

use std::path::PathBuf;

use crate::page::Style;
use crate::plot::Scale;
use clap::{Args, Parser, Subcommand, ValueEnum};
use siloflow::core::Method;

/// Predict the discharge of a granular material from a silo with the energy balance of Darias,
/// Madrid & Pugnaloni (Eq. 8). All inputs and outputs are SI: m, kg, s, Pa; flow rates in kg/s.
#[derive(Debug, Parser)]
#[command(
    name = "siloflow",
    version,
    after_help = "Examples:\n  siloflow run\n  siloflow example > my_silo.toml\n  siloflow run my_silo.toml --format json\n  siloflow curve --points 50\n  siloflow discharge my_silo.toml --times 0,10,60"
)]
pub struct Cli {
    /// What to compute.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Summarise a scene: flow rates (kg/s), time to empty (s), residual mass (kg), outcome.
    #[command(
        after_help = "Examples:\n  siloflow run\n  siloflow run my_silo.toml --format json\n  siloflow run --fractions 0.1,0.5,0.9,0.95"
    )]
    Run {
        #[command(flatten)]
        scene: SceneArg,
        #[command(flatten)]
        solver: SolverArgs,
        /// Report the times (s) at which these shares of the initial mass have left the silo,
        /// each in (0, 1] (t50 and t95 by default).
        #[arg(long, value_delimiter = ',', default_values_t = [0.5, 0.95])]
        fractions: Vec<f64>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
        format: SummaryFormat,
        /// Refuse a scene outside what its models were derived or validated for (the warnings
        /// become an error, exit 2).
        #[arg(long)]
        strict: bool,
    },
    /// Q(M) (kg/s) and the base and mean wall stresses (Pa) at given masses (kg), without time
    /// integration: columns mass [kg], height [m], flow_rate [kg/s], sigma_zz_bottom [Pa],
    /// sigma_rr_mean [Pa].
    #[command(
        after_help = "Examples:\n  siloflow curve --points 50\n  siloflow curve my_silo.toml --masses 0.3,0.1,0.01 --format json"
    )]
    Curve {
        #[command(flatten)]
        scene: SceneArg,
        #[command(flatten)]
        masses: MassSelection,
        /// Output format.
        #[arg(long, value_enum, default_value_t = TableFormat::Csv)]
        format: TableFormat,
    },
    /// M(t) (kg) and Q (kg/s) at given times (s): columns time [s], mass [kg], flow_rate [kg/s].
    #[command(
        after_help = "Examples:\n  siloflow discharge --points 11\n  siloflow discharge my_silo.toml --times 0,30,60,120 --format json"
    )]
    Discharge {
        #[command(flatten)]
        scene: SceneArg,
        #[command(flatten)]
        solver: SolverArgs,
        /// Times (s, comma-separated, each >= 0); a time past the end gives the end mass.
        #[arg(
            long,
            value_delimiter = ',',
            conflicts_with_all = ["points", "times_file"],
            required_unless_present_any = ["points", "times_file"],
            allow_negative_numbers = true
        )]
        times: Vec<f64>,
        /// Number of times evenly spaced on [0, discharge_time] (s), both included; at most 10^7.
        #[arg(long, conflicts_with = "times_file")]
        points: Option<u64>,
        /// Read the times (s) from a file: numbers separated by commas, spaces or line breaks
        /// (`#` starts a comment), or a CSV whose header names a `time` column.
        #[arg(long)]
        times_file: Option<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = TableFormat::Csv)]
        format: TableFormat,
    },
    /// The energy budget (Appendix B) at given masses: every power (W) and each power per unit
    /// flow rate (J/kg): columns mass [kg], flow_rate [kg/s], gravity_power, load_power,
    /// outflow_power, dissipated_power, dissipated_upper, dissipated_converging,
    /// dissipated_above_reach, dissipated_below_floor, dissipated_off_footprint,
    /// dissipated_screened_load, kinetic_power [W],
    /// and the same names + `_per_flow_rate` [J/kg].
    #[command(
        after_help = "Examples:\n  siloflow budget --points 20\n  siloflow budget my_silo.toml --masses 0.3,0.1 --format json"
    )]
    Budget {
        #[command(flatten)]
        scene: SceneArg,
        #[command(flatten)]
        masses: MassSelection,
        /// Output format.
        #[arg(long, value_enum, default_value_t = TableFormat::Csv)]
        format: TableFormat,
    },
    /// Stress profiles down the column with a given mass in the silo: columns depth [m] below the
    /// free surface, sigma_zz [Pa], sigma_rr [Pa] (docs/model.md §3).
    #[command(
        after_help = "Examples:\n  siloflow pressure --mass 0.2\n  siloflow pressure my_silo.toml --mass 0.2 --points 50 --format json"
    )]
    Pressure {
        #[command(flatten)]
        scene: SceneArg,
        /// Mass in the silo (kg, in [0, the mass of a 1e5 m column]).
        #[arg(long, allow_negative_numbers = true)]
        mass: f64,
        /// Number of depths evenly spaced from the free surface to the base, both included; at
        /// most 10^7.
        #[arg(long, default_value_t = 11)]
        points: u64,
        /// Output format.
        #[arg(long, value_enum, default_value_t = TableFormat::Csv)]
        format: TableFormat,
    },
    /// Draw a figure as SVG or PNG: flow-vs-mass (Fig. 6a), mass-vs-time (Fig. 6b), pressures-vs-mass
    /// (Fig. 3), budget (Figs. 4, 8) or pressure-profile; axes in SI units.
    #[command(
        after_help = "Examples:\n  siloflow plot --figure flow-vs-mass --out flow.svg\n  siloflow plot a.toml --figure mass-vs-time --compare b.toml c.toml --out m.svg\n  siloflow plot --figure mass-vs-time --data measured.csv --out m.svg   # CSV columns time,mass (s, kg)"
    )]
    Plot {
        #[command(flatten)]
        scene: SceneArg,
        /// Which figure.
        #[arg(long, value_enum)]
        figure: Figure,
        /// Output file, written whole or not at all: `.svg`, `.png` (rasterised) or `.pdf`
        /// (vector), each with its text in an embedded font, the same on every machine.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        page: PageArgs,
        /// The x axis's scale: auto is logarithmic where the values spread over decades (a
        /// quarter of them 2 decades or more below the largest, none negative).
        #[arg(long, value_enum, default_value_t = Scale::Auto)]
        x_scale: Scale,
        /// The y axis's scale, as --x-scale.
        #[arg(long, value_enum, default_value_t = Scale::Auto)]
        y_scale: Scale,
        /// More scenes to overlay, each labelled by its file name.
        #[arg(long, num_args = 1..)]
        compare: Vec<PathBuf>,
        /// Legend labels instead of the file names, one per scene in order (the main scene's,
        /// then each --compare's), repeated: --label "paper's silo" --label "with a lid";
        /// `_{..}` and `^{..}` set sub- and superscripts.
        #[arg(long = "label")]
        labels: Vec<String>,
        /// Measured data to overlay (CSV, SI units): the figure's x column (mass, time or depth)
        /// and any of its y columns (flow_rate, mass, sigma_zz_bottom, sigma_rr_mean, sigma_zz,
        /// sigma_rr, *_per_flow_rate).
        #[arg(long)]
        data: Option<PathBuf>,
    },
    /// Run a Cartesian grid of scenes in parallel, streamed in grid order: per point, the varied
    /// fields, every output of `run` (SI units: kg, m, m^2, s, kg/s) and an error column.
    #[command(
        after_help = "Examples:\n  siloflow sweep --vary orifice.diameter=0.004:0.012:100 --out sweep.csv\n  siloflow sweep --vary dissipation.mu=0.1,0.15,0.2 --vary silo.fill_height=0.01:10:50:log --out grid.csv\n  siloflow sweep --vary orifice.diameter=0.004:0.012:1000 --shard 2/8 --out part2.csv   # Slurm: --shard $SLURM_ARRAY_TASK_ID/8\n  siloflow merge part*.csv --out all.csv"
    )]
    Sweep(SweepArgs),
    /// Join the outputs of sweep shards (all .csv, all .jsonl or all .parquet) back in grid order;
    /// refuses overlaps, gaps and mismatched columns.
    #[command(
        after_help = "Example:\n  siloflow merge part1.csv part2.csv part3.csv --out all.csv"
    )]
    Merge {
        /// Shard outputs, in any order.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output file, written whole or not at all, in the shards' format.
        #[arg(long)]
        out: PathBuf,
    },
    /// Calibrate the model against measurements or DEM runs (Levenberg-Marquardt): fitted values
    /// with standard errors and the RMS residual.
    #[command(
        subcommand,
        after_help = "Examples:\n  siloflow fit orifice rates.csv --free k,C\n  siloflow fit discharge --scene examples/scenes/dem_16mm.toml --dem tests/data/dem/liggghts_mu0.5_Do6mm.txt --free mu"
    )]
    Fit(FitCommand),
    /// The model of a scene against measured discharges: per run, the plateau flow rate (kg/s),
    /// the times to 50 % and 95 % discharged (s), the RMS of M(t) (of M0) and the residual mass
    /// (kg), data, model and relative error.
    #[command(
        after_help = "Examples:\n  siloflow validate examples/scenes/dem_16mm.toml --dem tests/data/dem/liggghts_mu0.5_Do6mm.txt --dem tests/data/dem/liggghts_mu0.5_Do8mm.txt\n  siloflow validate calibrated.toml --data run.csv --format csv --plot mass.svg --plot-flow flow.svg"
    )]
    Validate(ValidateArgs),
    /// Print a shell completion script.
    #[command(
        after_help = "Example:\n  siloflow completions bash > /etc/bash_completion.d/siloflow"
    )]
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print the default scene (the paper's silo) as commented TOML: a template to edit.
    #[command(
        after_help = "Example:\n  siloflow example > my_silo.toml && siloflow run my_silo.toml"
    )]
    Example,
    /// Serve the JSON API of run, discharge and curve over HTTP on this machine (POST a scene's
    /// TOML or JSON to /api/solve, /api/discharge?points=N, /api/curve?points=N); Ctrl-C stops.
    #[command(
        after_help = "Example:\n  siloflow serve --port 8080\n  curl --data-binary @examples/scenes/dem_16mm.toml http://127.0.0.1:8080/api/solve"
    )]
    Serve(ServeArgs),
    /// Write a LIGGGHTS deck that simulates the scene (settle, then discharge, with the base
    /// meshes): the silo (a cylinder, or a box walled or periodic in depth), the orifice
    /// (circle, square or slot), the fill as a grain count, the grains' diameter and density
    /// (material.particle_density, kg/m^3, is needed), a `[load]` as a rigid lid laid on the
    /// settled column (an applied pressure, Pa, or a free overweight, kg; docs/model.md §14);
    /// the DEM-only contact parameters as options. The discharge series it writes is what
    /// `validate --dem` reads.
    #[command(
        after_help = "Example:\n  siloflow dem-deck my_silo.toml --out deck/ --friction 0.5\n  cd deck && mpirun -np 2 liggghts -in settle.in && mpirun -np 2 liggghts -in discharge.in\n  siloflow validate my_silo.toml --dem deck/liggghts_mu0.5_Do6mm.txt"
    )]
    DemDeck(DemDeckArgs),
    /// Speed against error of every discharge method on the reference scenes (the hard cases),
    /// against 40-digit mpmath references: a markdown table (times in us, errors relative), and
    /// optionally the work-precision plot as SVG or PNG.
    #[command(
        after_help = "Examples:\n  siloflow accuracy\n  siloflow accuracy --cases default,arrest_midway --plot docs/work_precision.svg"
    )]
    Accuracy(AccuracyArgs),
    /// The value of one numeric field at which a discharge measure meets a target, solved on the
    /// model itself (docs/model.md §21): the field's usable range scanned from the scene's value,
    /// the answer bracketed and closed by regula falsi. Measures: initial_flow_rate and
    /// plateau_flow_rate (kg/s), discharge_time, time_to_50_percent and time_to_95_percent (s).
    #[command(
        after_help = "Examples:\n  siloflow design --target plateau_flow_rate=0.005 --vary orifice.diameter\n  siloflow design my_silo.toml --target discharge_time=60 --vary orifice.diameter --within 0.004,0.02 --format json"
    )]
    Design(DesignArgs),
}

/// The page of a figure: its size, resolution, style and title.
#[derive(Debug, Clone, Args)]
pub struct PageArgs {
    /// Width of the chart (px; an SVG's user units), in [100, 10000]: a chart 170 mm wide,
    /// its text sized for that width (more pixels, larger text).
    #[arg(long, default_value_t = 900, value_parser = clap::value_parser!(u32).range(100..=10_000), conflicts_with = "size")]
    pub width: u32,
    /// Height of the chart (px), in [100, 10000].
    #[arg(long, default_value_t = 600, value_parser = clap::value_parser!(u32).range(100..=10_000), conflicts_with = "size")]
    pub height: u32,
    /// Physical size: WIDTH or WIDTHxHEIGHT in mm or in (e.g. 85mm, a journal column;
    /// 170x110mm; 3.5in); the height is two thirds of the width when not given. Text is then
    /// set at its size in points (8 pt tick labels in the paper style); an SVG and a PDF carry
    /// the size, a PNG has it at --dpi.
    #[arg(long)]
    pub size: Option<String>,
    /// Dots per inch of a PNG drawn at --size, in [50, 2400].
    #[arg(long, default_value_t = 300.0, requires = "size")]
    pub dpi: f64,
    /// The house style: paper (8 pt text, 1 pt lines) or slides (1.75 times larger).
    #[arg(long, value_enum, default_value_t = Style::Paper)]
    pub style: Style,
    /// The chart's title, instead of the figure's own (which names the scene; none at --size,
    /// where a caption says what the figure is).
    #[arg(long, conflicts_with = "no_title")]
    pub title: Option<String>,
    /// No title (a caption will say what the figure is).
    #[arg(long)]
    pub no_title: bool,
}

/// The arguments of `siloflow design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    #[command(flatten)]
    pub scene: SceneArg,
    /// MEASURE=VALUE: initial_flow_rate or plateau_flow_rate (kg/s), discharge_time,
    /// time_to_50_percent or time_to_95_percent (s).
    #[arg(long)]
    pub target: String,
    /// The numeric field to vary, dotted (e.g. orifice.diameter, silo.fill_height; SI units).
    #[arg(long)]
    pub vary: String,
    /// LO,HI: keep the field within these values (its SI unit); without it, the scan goes out
    /// from the scene's value by factors of 1.5 while the scene resolves.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub within: Option<Vec<f64>>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    pub format: SummaryFormat,
}

/// The fits.
#[derive(Debug, Subcommand)]
pub enum FitCommand {
    /// k (and C with --free k,C) from flow rates against orifice size (Fig. 5): CSV columns
    /// orifice_size [m], flow_rate [kg/s]; or --dem runs named ...Do<N>mm..., whose steady flow
    /// rate (between 80 % and 20 % of the initial mass) is used.
    #[command(
        after_help = "Examples:\n  siloflow fit orifice rates.csv\n  siloflow fit orifice rates.csv --free k,C --format json\n  siloflow fit orifice --scene examples/scenes/dem_16mm.toml --dem a_Do6mm.txt --dem b_Do8mm.txt --model eq8"
    )]
    Orifice {
        #[command(flatten)]
        common: FitArgs,
        /// Parameters to fit: k, or k,C (C only with --model beverloo).
        #[arg(long, value_delimiter = ',', default_value = "k")]
        free: Vec<String>,
        /// Beverloo's Eq. (1) with the theory's C, or Eq. (8) at the scene's fill.
        #[arg(long, value_enum, default_value_t = OrificeModelArg::Beverloo)]
        model: OrificeModelArg,
    },
    /// tan_delta (Jenike's rule applied) from stresses against mass (Fig. 3): CSV columns
    /// mass [kg], sigma_zz_bottom and/or sigma_rr_mean [Pa]; or --dem runs, whose base stress is
    /// -base_force_z/(A_s - pi D_o^2/4), a proxy for the paper's averaged sigma_zz_bott.
    #[command(
        after_help = "Examples:\n  siloflow fit pressure stresses.csv --scene my_silo.toml\n  siloflow fit pressure --scene examples/scenes/dem_16mm.toml --dem run_Do6mm.txt"
    )]
    Pressure {
        #[command(flatten)]
        common: FitArgs,
    },
    /// mu, alpha, k, tan_repose and/or head_reach from discharge curves M(t) (Fig. 7b), with a
    /// free time offset per data set: CSV columns time [s], mass [kg] (several files share the parameters); or --dem runs,
    /// whose fill and bulk density replace the scene's.
    #[command(
        after_help = "Examples:\n  siloflow fit discharge run1.csv run2.csv --scene my_silo.toml --free mu\n  siloflow fit discharge --scene examples/scenes/dem_16mm.toml --dem tests/data/dem/liggghts_mu0.5_Do6mm.txt --free mu,k --plot fit.svg"
    )]
    Discharge {
        #[command(flatten)]
        common: FitArgs,
        /// Parameters to fit: some of mu, alpha, k, tan_repose (the tangent of a stagnant heap's
        /// angle of repose, docs/model.md §15), head_reach (lambda: the head bounded at a column
        /// lambda h tall, §16); the scene must give a starting value for the last two. With a
        /// friction law (§18): any of mu_frictionless, mu_saturated, k_frictionless, k_saturated,
        /// reach_frictionless, reach_saturated, friction_scale, each run at its own friction.
        /// With a `[hopper]` (§24): channel_angle (degrees), convergence_exponent, half_angle
        /// (degrees), outlet (m; the scene must give it).
        #[arg(long, value_delimiter = ',', default_value = "mu")]
        free: Vec<String>,
        /// The window, as fractions of each data set's initial mass: HIGH,LOW (e.g. 0.95,0.05).
        #[arg(long, value_delimiter = ',', default_values_t = [0.95, 0.05])]
        window: Vec<f64>,
    },
}

/// Options every fit takes.
#[derive(Debug, Clone, Args)]
pub struct FitArgs {
    /// Data files (CSV with a header row, SI units).
    pub data: Vec<PathBuf>,
    /// LIGGGHTS time series (`fix print`: t, grains_inside, base_force_z, ke_trans, ke_rot, pe_grav).
    #[arg(long)]
    pub dem: Vec<PathBuf>,
    /// The scene whose other parameters the fit keeps; default: the embedded default scene.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    pub format: SummaryFormat,
    /// Write a data-against-fit plot (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Write the scene with the fitted values (TOML, written whole or not at all), the data,
    /// window, residual and uncertainties as comments: the input of the next command.
    #[arg(long)]
    pub write_scene: Option<PathBuf>,
}

/// The models of `fit orifice`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum OrificeModelArg {
    /// Beverloo's Eq. (1).
    Beverloo,
    /// Eq. (8) at the scene's fill.
    Eq8,
}

/// The figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Figure {
    /// Q/Q_Beverloo against M (the paper's Fig. 6a); Q itself where Q_Beverloo is 0.
    FlowVsMass,
    /// M against t (Fig. 6b).
    MassVsTime,
    /// sigma_zz on the base and the mean wall stress against M (Fig. 3).
    PressuresVsMass,
    /// Every power per unit flow rate against M (Figs. 4 and 8).
    Budget,
    /// sigma_zz and sigma_rr against depth at the initial fill.
    PressureProfile,
}

/// Which masses a table is evaluated at.
#[derive(Debug, Args)]
pub struct MassSelection {
    /// Masses to evaluate at (kg, comma-separated, each in [0, the mass of a 1e5 m column]).
    #[arg(
        long = "masses",
        value_delimiter = ',',
        conflicts_with = "points",
        required_unless_present = "points",
        allow_negative_numbers = true
    )]
    pub given: Vec<f64>,
    /// Number of masses evenly spaced from M0 down to the end mass (kg), both included; at most
    /// 10^7.
    #[arg(long)]
    pub points: Option<u64>,
}

/// The scene to use.
#[derive(Debug, Args)]
pub struct SceneArg {
    /// Scene file (TOML, SI units); without it, the embedded default scene (the paper's silo).
    pub scene: Option<PathBuf>,
}

/// Options of the discharge solver; each overrides the scene's `[solver]` table.
#[derive(Debug, Args)]
pub struct SolverArgs {
    /// Discharge method: auto, quadrature, closed_form, regularised, dormand_prince, fixed_step;
    /// with inertia auto, quadrature, radau, rosenbrock, dormand_prince.
    #[arg(long, value_parser = parse_method)]
    pub method: Option<Method>,
    /// Relative tolerance of the discharge time (s) and of M(t) (relative to M0), in
    /// [1e-15, 1e-2]; default 1e-12.
    #[arg(long)]
    pub tolerance: Option<f64>,
}

fn parse_method(name: &str) -> Result<Method, String> {
    name.parse().map_err(|_| {
        let names: Vec<String> = <Method as strum::IntoEnumIterator>::iter()
            .map(|m| m.to_string())
            .collect();
        format!(
            "unknown method `{name}`: expected one of {}",
            names.join(", ")
        )
    })
}

/// Formats of the summary.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SummaryFormat {
    /// A readable summary with units.
    Text,
    /// One JSON object (SI units; see docs/guide.md for the fields).
    Json,
}

/// Formats of `siloflow validate`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ValidateFormat {
    /// A table with units.
    Text,
    /// One row per run and measure: run,measure,unit,data,model,relative_error.
    Csv,
    /// An array of one object per run.
    Json,
}

/// Formats of tables.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum TableFormat {
    /// Comma-separated values with a header row of column names (SI units).
    Csv,
    /// A JSON array of objects keyed by column name (SI units).
    Json,
}

/// The arguments of `siloflow sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scene: SceneArg,
    /// FIELD=SPEC: a dotted scene field (e.g. orifice.diameter, dissipation.mu) and
    /// start:stop:count, start:stop:count:log, or v1,v2,... (SI units). Repeat for a grid.
    #[arg(long, required = true)]
    pub vary: Vec<String>,
    /// Output file, written whole or not at all; its extension picks the format: `.csv`,
    /// `.jsonl` (one JSON object per line) or `.parquet` (typed columns, SI units in the
    /// metadata key `siloflow.units`; pandas and polars read it).
    #[arg(long)]
    pub out: PathBuf,
    /// Run only the K-th of N contiguous blocks of the grid (K from 1 to N), for job arrays.
    #[arg(long)]
    pub shard: Option<String>,
}

/// The arguments of `siloflow validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// The runs' scene (silo, grains, friction): each run's initial mass, and for a LIGGGHTS
    /// run its bulk density and orifice (`Do<N>mm` in the file name), replace the scene's.
    pub scene: PathBuf,
    /// LIGGGHTS time series (`fix print`: t, grains_inside, base_force_z, ke_trans, ke_rot,
    /// pe_grav).
    #[arg(long)]
    pub dem: Vec<PathBuf>,
    /// Measured discharges: CSV with columns time (s) and mass (kg), the opening at the
    /// first row.
    #[arg(long)]
    pub data: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = ValidateFormat::Text)]
    pub format: ValidateFormat,
    /// Draw M(t), data against model, for every run (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Draw Q against M, data (centred differences over 25 ms) against model (.svg or .png).
    #[arg(long)]
    pub plot_flow: Option<PathBuf>,
}

/// The arguments of `siloflow accuracy`.
#[derive(Debug, Args)]
pub struct AccuracyArgs {
    /// Reference cases to include (comma-separated names; default: all that flow).
    #[arg(long, value_delimiter = ',')]
    pub cases: Vec<String>,
    /// Tolerances to run each method at (relative, comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = [1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14])]
    pub tolerances: Vec<f64>,
    /// Write the work-precision plot (error against time per solve, log-log) to this file (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// The case the plot shows.
    #[arg(long, default_value = "default")]
    pub plot_case: String,
    /// Minimum timing loop per row (ms), at most 60000.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(0..=60_000))]
    pub min_time_ms: u64,
    /// Print JSON rows instead of markdown.
    #[arg(long)]
    pub json: bool,
    /// Skip the inertial-balance comparison (the exact solution, Radau, Rosenbrock and
    /// Dormand-Prince against 30-digit references).
    #[arg(long)]
    pub no_inertial: bool,
}

/// The arguments of `siloflow dem-deck`.
#[derive(Debug, Args)]
pub struct DemDeckArgs {
    #[command(flatten)]
    pub scene: SceneArg,
    /// Directory to write the deck into (created if missing; its deck files are replaced whole).
    #[arg(long)]
    pub out: PathBuf,
    /// Coulomb friction of grain-grain and grain-wall contacts, in [0, 10].
    #[arg(long, default_value_t = 0.5)]
    pub friction: f64,
    /// Young's modulus of the grains and walls (Pa), in [1e4, 1e12].
    #[arg(long, default_value_t = 5e6)]
    pub young_modulus: f64,
    /// Poisson's ratio, in [0, 0.49].
    #[arg(long, default_value_t = 0.25)]
    pub poisson_ratio: f64,
    /// Normal coefficient of restitution, in [0.01, 1].
    #[arg(long, default_value_t = 0.95)]
    pub restitution: f64,
    /// The time step as a fraction of the Rayleigh time, in [0.01, 0.5].
    #[arg(long, default_value_t = 0.2)]
    pub rayleigh_fraction: f64,
    /// MPI ranks the domain is split into (processors N 1 1), in [1, 1024].
    #[arg(long, default_value_t = 2)]
    pub ranks: u32,
    /// A box periodic across its depth instead of walled by its plates (a quasi-2D slab as DEM
    /// users set it up; the plates' friction is then not simulated): for a slot across the
    /// whole depth. A scene with `[silo] periodic_depth = true` is written periodic without it.
    #[arg(long)]
    pub periodic_depth: bool,
    /// A replicate of the run: pour another random packing (seeds: the three primes after
    /// N x 10^5), N an integer in [1, 10000]; without it, the packing of the project's runs.
    #[arg(long, value_name = "N")]
    pub replicate: Option<u32>,
}

/// `siloflow serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// The TCP port to listen on; 0 lets the system choose (the address is printed).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// The address to bind: this machine only by default; another address serves the network.
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: std::net::IpAddr,
}
