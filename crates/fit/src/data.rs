//! Reading data: CSV tables with named columns, and LIGGGHTS `fix print` time series.

use std::path::Path;

use siloflow_core::Scene;
use siloflow_core::hole::Outline;
use siloflow_core::hopper::Hopper;

use crate::{FitError, run_name};

/// The largest LIGGGHTS file or CSV table read (bytes).
pub const MAX_DATA_BYTES: u64 = 1 << 28;

/// Rows one data file may hold.
pub const MAX_ROWS: usize = 10_000_000;

/// Columns of numbers read from a CSV file with a header row.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Where it came from, for messages.
    pub source: String,
    /// Column names.
    pub columns: Vec<String>,
    /// Rows of finite numbers.
    pub rows: Vec<Vec<f64>>,
}

fn bad(message: String) -> FitError {
    FitError::BadData(message)
}

impl Table {
    /// Read `path`: a header row, then rows of finite numbers (SI units).
    pub fn read(path: &Path) -> Result<Self, FitError> {
        let text = siloflow_input::text_file::read_text(path, MAX_DATA_BYTES, "a data table")
            .map_err(|e| bad(e.to_string()))?;
        Self::parse(path, &text)
    }

    /// [`Self::read`] on a table's text `text`, named `path` in messages.
    pub fn parse(path: &Path, text: &str) -> Result<Self, FitError> {
        let source = path.display().to_string();
        if text.len() as u64 > MAX_DATA_BYTES {
            return Err(bad(format!(
                "{source}: {} bytes, more than a data table's {MAX_DATA_BYTES}",
                text.len()
            )));
        }
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let columns: Vec<String> = reader
            .headers()
            .map_err(|e| bad(format!("{source}: {e}")))?
            .iter()
            .map(|h| h.trim().to_owned())
            .collect();
        let mut rows = Vec::new();
        for (i, record) in reader.records().enumerate() {
            if i >= MAX_ROWS {
                return Err(bad(format!("{source}: more than {MAX_ROWS} rows")));
            }
            let record = record.map_err(|e| bad(format!("{source}: row {}: {e}", i + 2)))?;
            let row = record
                .iter()
                .enumerate()
                .map(|(j, cell)| {
                    cell.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| {
                            bad(format!(
                                "{source}: row {}, column `{}`: `{cell}` is not a finite number",
                                i + 2,
                                columns.get(j).map_or("?", String::as_str)
                            ))
                        })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(row);
        }
        Ok(Self {
            source,
            columns,
            rows,
        })
    }

    /// The values of column `name`, if present.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }

    /// The values of column `name`, or an error naming the columns there are.
    pub fn require(&self, name: &str) -> Result<Vec<f64>, FitError> {
        self.column(name).ok_or_else(|| {
            bad(format!(
                "{}: no `{name}` column (columns: {})",
                self.source,
                self.columns.join(",")
            ))
        })
    }
}

/// An error unless `values` (column `name` of `source`) are all >= 0.
pub fn non_negative(source: &str, name: &str, values: &[f64]) -> Result<(), FitError> {
    match values.iter().position(|v| *v < 0.0) {
        Some(i) => Err(bad(format!(
            "{source}: row {}, column `{name}`: {} is negative",
            i + 2,
            values[i]
        ))),
        None => Ok(()),
    }
}

/// An error unless `values` strictly increase.
pub fn increasing(source: &str, name: &str, values: &[f64]) -> Result<(), FitError> {
    match values.windows(2).position(|w| w[1] <= w[0]) {
        Some(i) => Err(bad(format!(
            "{source}: row {}, column `{name}`: {} does not come after {}: the rows must be sorted",
            i + 3,
            values[i + 1],
            values[i]
        ))),
        None => Ok(()),
    }
}

/// The data lines of a LIGGGHTS series `text` (from `source`), trimmed, with their index from
/// 0: every line but the blank ones and `#` comments, streamed; an error past [`MAX_ROWS`].
fn data_lines<'a>(
    source: &'a str,
    text: &'a str,
) -> impl Iterator<Item = Result<(usize, &'a str), FitError>> + 'a {
    text.lines()
        .map(str::trim)
        .enumerate()
        .filter(|(_, l)| !(l.is_empty() || l.starts_with('#')))
        .enumerate()
        .map(move |(row, line)| {
            if row < MAX_ROWS {
                Ok(line)
            } else {
                Err(bad(format!("{source}: more than {MAX_ROWS} rows")))
            }
        })
}

/// A measured discharge from a CSV table: `time` (s) and either `mass` (kg inside) or
/// `discharged_mass` (kg out since the first row, M = M0 - discharged with M0 =
/// `initial_mass`, the scene's): (times, masses), times increasing and masses >= 0.
pub fn discharge_series(
    table: &Table,
    initial_mass: f64,
) -> Result<(Vec<f64>, Vec<f64>), FitError> {
    let times = table.require("time")?;
    increasing(&table.source, "time", &times)?;
    let from_discharged = |out: &[f64]| -> Result<Vec<f64>, FitError> {
        non_negative(&table.source, "discharged_mass", out)?;
        let first = out.first().copied().unwrap_or(0.0);
        Ok(out.iter().map(|d| initial_mass - (d - first)).collect())
    };
    let masses = if let Some(masses) = table.column("mass") {
        if let Some(out) = table.column("discharged_mass") {
            agree(&table.source, &masses, &from_discharged(&out)?)?;
        }
        masses
    } else if let Some(out) = table.column("discharged_mass") {
        from_discharged(&out)?
    } else {
        return Err(bad(format!(
            "{}: no `mass` or `discharged_mass` column: a discharge is read as time,mass (kg \
             inside) or time,discharged_mass (kg out, the scene's initial mass at the first row); \
             a LIGGGHTS run is read as a DEM run (columns: {})",
            table.source,
            table.columns.join(", ")
        )));
    };
    non_negative(&table.source, "mass", &masses)?;
    let m0 = masses.first().copied().unwrap_or(0.0);
    if let Some(i) = masses.iter().position(|m| *m > m0 * (1.0 + MASS_NOISE)) {
        return Err(bad(format!(
            "{}: row {}: a mass of {} kg, above the first row's {} kg by more than {} %: a \
             discharge's mass does not rise",
            table.source,
            i + 2,
            siloflow_check::number(masses[i]),
            siloflow_check::number(m0),
            MASS_NOISE * 100.0
        )));
    }
    Ok((times, masses))
}

/// How far a measured mass may stray above the first row's, or a `mass` column from what its
/// `discharged_mass` column gives, as a share of the first mass: a load cell's noise.
pub const MASS_NOISE: f64 = 0.01;

/// An error unless the mass lost by the `mass` column `masses` and the mass discharged by the
/// `discharged_mass` column, both since the first row, agree within [`MASS_NOISE`] of the first
/// mass at every row (`from_discharged` is any initial mass less the discharged mass).
fn agree(source: &str, masses: &[f64], from_discharged: &[f64]) -> Result<(), FitError> {
    let (m0, d0) = (masses[0], from_discharged[0]);
    match masses
        .iter()
        .zip(from_discharged)
        .position(|(m, d)| ((m0 - m) - (d0 - d)).abs() > MASS_NOISE * m0)
    {
        Some(i) => Err(bad(format!(
            "{source}: row {}: `mass` says {} kg left since the first row, `discharged_mass` {} \
             kg: give one of the two columns, or make them agree",
            i + 2,
            siloflow_check::number(m0 - masses[i]),
            siloflow_check::number(d0 - from_discharged[i])
        ))),
        None => Ok(()),
    }
}

/// Check a forced run's `applied_pressure` at line `i` (0-based) of `source`: >= 0 and the
/// same on every row (the deck prints the scene's P_t); the first row's is kept in `first`.
fn forced(source: &str, i: usize, pressure: f64, first: &mut Option<f64>) -> Result<(), FitError> {
    let kept = *first.get_or_insert(pressure);
    if pressure < 0.0 || pressure != kept {
        return Err(bad(format!(
            "{source}: line {}, column `applied_pressure`: {} Pa where the first row has {} Pa: \
             a forced run's lid bears a constant pressure >= 0",
            i + 1,
            siloflow_check::number(pressure),
            siloflow_check::number(kept)
        )));
    }
    Ok(())
}

/// A LIGGGHTS discharge: columns t, grains_inside, base_force_z, ke_trans, ke_rot, pe_grav
/// (`tests/data/dem/README.md`, a copy of the shared runs).
#[derive(Debug, Clone, PartialEq)]
pub struct DemRun {
    /// Where it came from.
    pub source: String,
    /// t (s), from the opening of the orifice.
    pub times: Vec<f64>,
    /// M = grains_inside x grain mass (kg).
    pub masses: Vec<f64>,
    /// -base_force_z (N), the weight on the base; empty for a `fix massflow/mesh` series.
    pub base_force: Vec<f64>,
    /// rho_b of the settled column (kg/m^3): M/(A_s H) with H = 2 pe/(M g) from the first row.
    pub bulk_density: f64,
    /// A forced run's top pressure P_t (Pa), its `applied_pressure` column; `None` for a free
    /// discharge.
    pub applied_pressure: Option<f64>,
    /// A forced run's lid height (m, its centre above the base) at each row; empty without a lid.
    pub lid_height: Vec<f64>,
}

impl DemRun {
    /// Read `path` for grains of `grain_mass` (kg) in a silo of cross-section `silo_area` (m^2)
    /// under gravity `gravity` (m/s^2).
    pub fn read(
        path: &Path,
        grain_mass: f64,
        silo_area: f64,
        gravity: f64,
    ) -> Result<Self, FitError> {
        let text = siloflow_input::text_file::read_text(path, MAX_DATA_BYTES, "a LIGGGHTS run")
            .map_err(|e| bad(e.to_string()))?;
        Self::from_print(path, &text, grain_mass, silo_area, None, gravity)
    }

    /// The deck's `fix print` series `text` of `path` (see [`Self::read`]).
    fn from_print(
        path: &Path,
        text: &str,
        grain_mass: f64,
        silo_area: f64,
        hopper: Option<Hopper>,
        gravity: f64,
    ) -> Result<Self, FitError> {
        let source = path.display().to_string();
        let (mut times, mut masses, mut base_force) = (Vec::new(), Vec::new(), Vec::new());
        let (mut first_pe, mut first_count) = (None, None);
        let (mut applied_pressure, mut lid_height) = (None, Vec::new());
        for item in data_lines(&source, text) {
            let (i, line) = item?;
            let fields = print_row(&source, i, line)?;
            if fields.len() == 8 {
                forced(&source, i, fields[6], &mut applied_pressure)?;
                lid_height.push(fields[7]);
            }
            if !lid_height.is_empty() && lid_height.len() != times.len() + 1 {
                return Err(bad(format!(
                    "{source}: line {}: {} columns where the rows before have {}: a series keeps \
                     its columns",
                    i + 1,
                    fields.len(),
                    if fields.len() == 6 { 8 } else { 6 }
                )));
            }
            first_pe.get_or_insert(fields[5]);
            times.push(fields[0]);
            let grains = grains_inside(&source, i, fields[1], &mut first_count)?;
            masses.push(grains * grain_mass);
            base_force.push(-fields[2]);
        }
        if times.len() < 3 {
            return Err(bad(format!(
                "{source}: {} rows, need at least 3",
                times.len()
            )));
        }
        increasing(&source, "t", &times)?;
        let t0 = times[0];
        times.iter_mut().for_each(|t| *t -= t0);
        let m0 = masses[0];
        let pe = first_pe.unwrap_or(0.0);
        if !(m0 > 0.0) {
            return Err(bad(format!(
                "{source}: the first row counts no grain: a discharge starts from a settled fill"
            )));
        }
        let bulk_density = settled_bulk_density(&source, pe, m0, (silo_area, hopper), gravity)?;
        Ok(Self {
            source,
            times,
            masses,
            base_force,
            bulk_density,
            applied_pressure,
            lid_height,
        })
    }

    /// Read `path` as a run of the grains of `scene` in its silo, in either LIGGGHTS format its
    /// `#` title line names: the `fix print` series of the project's deck (`t grains_inside
    /// base_force_z ke_trans ke_rot pe_grav`; also without a title), whose grain counts need
    /// `material.particle_density` for the grain mass pi d^3 rho_p/6, or a `fix massflow/mesh`
    /// series (`t mass_crossed count_crossed ...`, the fix's global vector after the time),
    /// where M = M0 - mass crossed with the scene's M0 and bulk density.
    pub fn read_for(path: &Path, scene: &Scene) -> Result<Self, FitError> {
        let text = siloflow_input::text_file::read_text(path, MAX_DATA_BYTES, "a LIGGGHTS run")
            .map_err(|e| bad(e.to_string()))?;
        Self::parse_for(path, &text, scene)
    }

    /// [`Self::read_for`] on a run's text `text`, named `path` in messages (a run sent to the
    /// server rather than read from a file).
    pub fn parse_for(path: &Path, text: &str, scene: &Scene) -> Result<Self, FitError> {
        if text.len() as u64 > MAX_DATA_BYTES {
            return Err(bad(format!(
                "{}: {} bytes, more than a LIGGGHTS run's {MAX_DATA_BYTES}",
                path.display(),
                text.len()
            )));
        }
        let title = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty())
            .filter(|l| l.starts_with('#'))
            .unwrap_or_default()
            .to_ascii_lowercase();
        let silo_area = scene.silo.section().map_err(|e| bad(e.to_string()))?.area();
        if title.contains("mass_crossed") || title.contains("massflow") {
            return Self::from_massflow(path, text, scene);
        }
        if !(title.is_empty() || title.contains("grains_inside")) {
            return Err(bad(format!(
                "{}: the title line `{}` names no known LIGGGHTS series: expected the deck's \
                 `fix print` (# t grains_inside base_force_z ke_trans ke_rot pe_grav) or a \
                 `fix massflow/mesh` series (# t mass_crossed count_crossed ...)",
                path.display(),
                title.chars().take(120).collect::<String>()
            )));
        }
        let d = scene.material.grain_diameter;
        let rho = scene.material.particle_density.ok_or_else(|| {
            bad(format!(
                "{}: a LIGGGHTS run counts grains: the scene needs material.particle_density \
                 (kg/m^3) for the grain mass",
                path.display()
            ))
        })?;
        let grain_mass = siloflow_core::geometry::sphere_mass(d, rho);
        let hopper = scene.hopper().map_err(|e| bad(e.to_string()))?;
        let run = Self::from_print(
            path,
            text,
            grain_mass,
            silo_area,
            hopper,
            scene.material.gravity,
        )?;
        run.same_load_as(scene, silo_area)?;
        if run.bulk_density > rho {
            return Err(bad(format!(
                "{}: read in the scene's silo (cross-section {} m^2), the settled column would \
                 have a bulk density of {} kg/m^3, more than the grains' own {} kg/m^3: the run's \
                 silo is wider than the scene's, or its grains differ; give the scene of the run",
                path.display(),
                siloflow_check::number(silo_area),
                siloflow_check::number(run.bulk_density),
                siloflow_check::number(rho)
            )));
        }
        Ok(run)
    }

    /// An error unless the run was loaded as `scene` (of cross-section `silo_area`, m^2) is: a
    /// free run for a scene without `[load]`, a forced run at the scene's top pressure (within
    /// 1e-9, the deck printing it to the last digit) for one with it.
    fn same_load_as(&self, scene: &Scene, silo_area: f64) -> Result<(), FitError> {
        let expected = match scene.load.as_deref() {
            Some(load) => Some(
                load.top_pressure(silo_area, scene.material.gravity)
                    .map_err(|e| {
                        bad(format!("{}: the scene: {}", self.source, e.within("load")))
                    })?,
            ),
            None => None,
        };
        let run = match self.applied_pressure {
            Some(p) => format!(
                "under a top pressure of {} Pa (its applied_pressure column)",
                siloflow_check::number(p)
            ),
            None => "without a load (it has no applied_pressure column)".to_owned(),
        };
        let scene_load = match expected {
            Some(p) => format!("a top pressure of {} Pa", siloflow_check::number(p)),
            None => "no load".to_owned(),
        };
        let same = match (expected, self.applied_pressure) {
            (Some(a), Some(b)) => (a - b).abs() <= 1e-9 * a.abs().max(b.abs()),
            (None, None) => true,
            _ => false,
        };
        if same {
            return Ok(());
        }
        Err(bad(format!(
            "{}: the run was made {run}, the scene's `load` gives {scene_load}: give the scene of \
             the run",
            self.source,
        )))
    }

    /// A `fix massflow/mesh` series (`text` of `path`): t (s), the mass crossed (kg), the count,
    /// then the fix's rates; the run starts with the scene's initial mass inside.
    fn from_massflow(path: &Path, text: &str, scene: &Scene) -> Result<Self, FitError> {
        let source = path.display().to_string();
        let initial = scene
            .resolve()
            .map_err(|e| bad(format!("{source}: the scene: {e}")))?
            .initial_silo_mass();
        let (mut times, mut crossed) = (Vec::new(), Vec::new());
        for item in data_lines(&source, text) {
            let (i, line) = item?;
            let fields: Vec<f64> = line
                .split_whitespace()
                .take(3)
                .map(|f| f.parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect::<Option<Vec<f64>>>()
                .filter(|f| f.len() == 3)
                .ok_or_else(|| {
                    bad(format!(
                        "{source}: line {}: expected t, mass_crossed and count_crossed as finite \
                         numbers",
                        i + 1
                    ))
                })?;
            times.push(fields[0]);
            crossed.push(fields[1]);
        }
        if times.len() < 3 {
            return Err(bad(format!(
                "{source}: {} rows, need at least 3",
                times.len()
            )));
        }
        increasing(&source, "t", &times)?;
        non_negative(&source, "mass_crossed", &crossed)?;
        if let Some(i) = crossed.windows(2).position(|w| w[1] < w[0]) {
            return Err(bad(format!(
                "{source}: row {}, column `mass_crossed`: {} kg after {} kg: the mass crossed is \
                 cumulative and never falls",
                i + 2,
                siloflow_check::number(crossed[i + 1]),
                siloflow_check::number(crossed[i])
            )));
        }
        let (t0, c0) = (times[0], crossed[0]);
        times.iter_mut().for_each(|t| *t -= t0);
        let masses: Vec<f64> = crossed.iter().map(|c| initial - (c - c0)).collect();
        if let Some(i) = masses.iter().position(|m| *m < 0.0) {
            return Err(bad(format!(
                "{source}: row {}: {} kg crossed, more than the scene's initial mass {} kg",
                i + 1,
                siloflow_check::number(crossed[i] - c0),
                siloflow_check::number(initial)
            )));
        }
        Ok(Self {
            source,
            times,
            base_force: Vec::new(),
            bulk_density: scene.material.bulk_density,
            masses,
            applied_pressure: None,
            lid_height: Vec::new(),
        })
    }

    /// The orifice diameter written in the file name as `Do<number>mm` (m): an unsigned decimal
    /// number (`6`, `4.5`, `1e-4`; [`crate::run_name`]), between 0 and the silo's narrowest
    /// span `silo_diameter` (m) exclusive; exactly one such tag.
    pub fn orifice_size(&self, silo_diameter: f64) -> Result<f64, FitError> {
        let name = Path::new(&self.source)
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let written = run_name::tagged(name, "Do", "mm");
        let size = match written.as_slice() {
            [number] => run_name::metres_of_millimetres(number).ok_or_else(|| {
                bad(format!(
                    "{}: `Do{number}mm` in the file name: `{number}` is not a plain number of \
                     millimetres (digits, at most one decimal point and an optional exponent, \
                     no sign)",
                    self.source
                ))
            })?,
            [] => {
                return Err(bad(format!(
                    "{}: the file name carries no orifice diameter `Do<N>mm` (e.g. \
                     liggghts_mu0.5_Do6mm.txt): rename the file so that each run's orifice is \
                     known",
                    self.source
                )));
            }
            several => {
                return Err(bad(format!(
                    "{}: the file name carries {} orifice tags ({}): name one `Do<N>mm`",
                    self.source,
                    several.len(),
                    several
                        .iter()
                        .map(|n| format!("Do{n}mm"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        };
        if size > 0.0 && size < silo_diameter {
            Ok(size)
        } else {
            Err(bad(format!(
                "{}: the orifice diameter in the file name, {} mm, must be > 0 and < the silo \
                 diameter {} mm",
                self.source,
                run_name::millimetres_text(size),
                run_name::millimetres_text(silo_diameter)
            )))
        }
    }

    /// The particle friction written in the file name as `mu<number>` (`mu0.5`, `mu1e-5`), if
    /// any: the grain-grain friction of the DEM contacts, which groups runs for a friction table.
    /// A name with two different `mu` tags, or one that is not a number, is an error.
    pub fn particle_friction(&self) -> Result<Option<f64>, FitError> {
        let name = Path::new(&self.source)
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let mut frictions = Vec::new();
        for token in run_name::friction_tokens(name) {
            let mu = run_name::friction_of(token).ok_or_else(|| {
                bad(format!(
                    "{}: `mu{token}` in the file name is not a plain number",
                    self.source
                ))
            })?;
            if !frictions.contains(&mu) {
                frictions.push(mu);
            }
        }
        match frictions.as_slice() {
            [] => Ok(None),
            [mu] => Ok(Some(*mu)),
            several => Err(bad(format!(
                "{}: the file name carries {} particle frictions ({}): name one `mu<N>`",
                self.source,
                several.len(),
                several
                    .iter()
                    .map(|m| format!("mu{}", run_name::friction_text(*m)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        }
    }

    /// The scene of this run: `base` with the run's initial mass, its bulk density, the
    /// orifice diameter of its file name and, where the scene's law takes a particle friction (a
    /// friction table), the `mu<N>` of its file name.
    pub fn scene(&self, base: &Scene) -> Result<Scene, FitError> {
        let mut scene = base.clone();
        let section = scene.silo.section().map_err(|e| bad(e.to_string()))?;
        // `Do<N>mm` is a circle's diameter, or the width of a slot (as `dem-deck` names a box's
        // run): it must fit as the scene's hole does.
        let hole = scene.orifice.hole(&section);
        let diameter = self.orifice_size(hole.largest_size)?;
        scene.silo.initial_mass = Some(self.masses[0]);
        scene.silo.fill_height = None;
        scene.material.bulk_density = self.bulk_density;
        if !matches!(hole.outline, Outline::Circle { .. } | Outline::Slot { .. }) {
            return Err(bad(format!(
                "{}: the run's orifice is a circle (or a slot) of {} mm, but the scene's orifice \
                 is neither",
                self.source,
                run_name::millimetres_text(diameter)
            )));
        }
        scene
            .set_field(&hole.size_path(), diameter)
            .map_err(|e| bad(format!("{}: {e}", self.source)))?;
        if let Some(mu) = self.particle_friction()? {
            if scene.check_field("dissipation.particle_friction").is_ok() {
                scene
                    .set_field("dissipation.particle_friction", mu)
                    .map_err(|e| bad(format!("{}: {e}", self.source)))?;
            }
        }
        Ok(scene)
    }

    /// The mean flow rate between 80 % and 20 % of the initial mass (kg/s): the steady part.
    pub fn steady_flow_rate(&self) -> Result<f64, FitError> {
        let m0 = self.masses[0];
        let at = |fraction: f64| self.masses.iter().position(|m| *m <= fraction * m0);
        match (at(0.8), at(0.2)) {
            (Some(i), Some(j)) if j > i => {
                Ok((self.masses[i] - self.masses[j]) / (self.times[j] - self.times[i]))
            }
            _ => Err(bad(format!(
                "{}: the mass never falls from 80 % to 20 % of its initial value",
                self.source
            ))),
        }
    }
}

/// Line `i` of the `fix print` series of `source`: 6 finite numbers (t, grains_inside,
/// base_force_z, ke_trans, ke_rot, pe_grav), or 8 for a forced run (and applied_pressure, lid_z).
fn print_row(source: &str, i: usize, line: &str) -> Result<Vec<f64>, FitError> {
    let fields: Vec<f64> = line
        .split_whitespace()
        .map(|f| f.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<Vec<f64>>>()
        .ok_or_else(|| {
            bad(format!(
                "{source}: line {}: not a row of finite numbers",
                i + 1
            ))
        })?;
    if !(fields.len() == 6 || fields.len() == 8) {
        return Err(bad(format!(
            "{source}: line {}: {} columns, expected 6 (t, grains_inside, base_force_z, \
             ke_trans, ke_rot, pe_grav) or, for a forced run, 8 (and applied_pressure, lid_z)",
            i + 1,
            fields.len()
        )));
    }
    Ok(fields)
}

/// The grain count `grains` of line `i`, checked: whole, not negative, at most the first row's
/// (`first`, set from the first row): grains only leave a discharging silo.
fn grains_inside(
    source: &str,
    i: usize,
    grains: f64,
    first: &mut Option<f64>,
) -> Result<f64, FitError> {
    if grains < 0.0 {
        return Err(bad(format!(
            "{source}: line {}, column `grains_inside`: {} grains is negative",
            i + 1,
            siloflow_check::number(grains)
        )));
    }
    let settled = *first.get_or_insert(grains);
    if grains.fract() != 0.0 || grains > settled {
        return Err(bad(format!(
            "{source}: line {}, column `grains_inside`: {} grains is not a whole count of at \
             most the first row's {} (grains only leave a discharging silo)",
            i + 1,
            siloflow_check::number(grains),
            siloflow_check::number(settled)
        )));
    }
    Ok(grains)
}

/// rho_b = M0/(A_s H) (kg/m^3) of the settled column of mass `m0` (kg) whose potential energy is
/// `pe` (J): H = 2 pe/(M0 g), its centre of mass at half its height.
fn settled_bulk_density(
    source: &str,
    pe: f64,
    m0: f64,
    (silo_area, hopper): (f64, Option<Hopper>),
    gravity: f64,
) -> Result<f64, FitError> {
    // The column's centre of mass stands at pe/(m0 g): half its height in a flat-based silo,
    // the fill whose first moment over its volume is that above a hopper (docs/model.md §24).
    let centroid = pe / (m0 * gravity);
    let (height, bulk_density) = match hopper {
        None => {
            let height = 2.0 * centroid;
            (height, m0 / (silo_area * height))
        }
        Some(hopper) => {
            let fill = hopper.fill_of_centroid(centroid);
            (2.0 * centroid, m0 / hopper.volume_below(fill))
        }
    };
    if !(pe > 0.0 && height.is_finite() && bulk_density.is_finite() && bulk_density > 0.0) {
        return Err(bad(format!(
            "{source}: the first row's pe_grav_inside = {} J over {} kg of grains puts the \
             column's centre of mass at {} m: a settled column has a positive, finite height",
            siloflow_check::number(pe),
            siloflow_check::number(m0),
            siloflow_check::number(height / 2.0)
        )));
    }
    Ok(bulk_density)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A forced run's series (8 columns): three rows under 1 kPa, the lid sinking.
    const FORCED: &str = "# t[s] grains_inside base_force_z[N] ke_trans_inside[J] ke_rot_inside[J] \
        pe_grav_inside[J] applied_pressure[Pa] lid_z[m]\n\
        0.5 1000 -0.04 1e-7 1e-8 8e-5 1000 0.0129\n\
        0.505 990 -0.04 1e-7 1e-8 7.9e-5 1000 0.0128\n\
        0.51 980 -0.04 1e-7 1e-8 7.8e-5 1000 0.0127\n";

    /// The applied pressure and the lid's heights are read as printed; a free series has none.
    #[test]
    fn a_forced_series_gives_its_pressure_and_lid() {
        let run = DemRun::from_print(Path::new("forced"), FORCED, 1e-6, 1e-4, None, 9.81).unwrap();
        assert_eq!(run.applied_pressure, Some(1000.0));
        assert_eq!(run.lid_height, vec![0.0129, 0.0128, 0.0127]);
        assert_eq!(run.masses, vec![1000e-6, 990e-6, 980e-6]);
        let free: String = FORCED
            .lines()
            .skip(1)
            .map(|l| l.split_whitespace().take(6).collect::<Vec<_>>().join(" ") + "\n")
            .collect();
        let run = DemRun::from_print(Path::new("free"), &free, 1e-6, 1e-4, None, 9.81).unwrap();
        assert_eq!(run.applied_pressure, None);
        assert!(run.lid_height.is_empty());
    }

    /// Seven columns are neither series; a negative pressure is no lid's.
    #[test]
    fn a_forced_series_keeps_its_shape() {
        let seven = FORCED.replace(" 0.0128\n", "\n");
        let error = DemRun::from_print(Path::new("x"), &seven, 1e-6, 1e-4, None, 9.81).unwrap_err();
        assert!(error.to_string().contains("line 3: 7 columns"), "{error}");
        let negative = FORCED.replace(" 1000 0.0129", " -5 0.0129");
        let error =
            DemRun::from_print(Path::new("x"), &negative, 1e-6, 1e-4, None, 9.81).unwrap_err();
        assert!(error.to_string().contains("applied_pressure"), "{error}");
    }
}
