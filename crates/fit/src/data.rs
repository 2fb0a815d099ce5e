//! Reading data: CSV tables with named columns, and LIGGGHTS `fix print` time series.

use std::path::Path;

use siloflow_core::Scene;
use siloflow_core::geometry::Section;

use crate::FitError;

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
        let source = path.display().to_string();
        let text = siloflow_core::text_file::read_text(path, MAX_DATA_BYTES, "a data table")
            .map_err(|e| bad(e.to_string()))?;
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
    let masses = if let Some(masses) = table.column("mass") {
        masses
    } else if let Some(out) = table.column("discharged_mass") {
        non_negative(&table.source, "discharged_mass", &out)?;
        let first = out.first().copied().unwrap_or(0.0);
        out.iter().map(|d| initial_mass - (d - first)).collect()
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
    Ok((times, masses))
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
        let text = siloflow_core::text_file::read_text(path, MAX_DATA_BYTES, "a LIGGGHTS run")
            .map_err(|e| bad(e.to_string()))?;
        Self::from_print(path, &text, grain_mass, silo_area, gravity)
    }

    /// The deck's `fix print` series `text` of `path` (see [`Self::read`]).
    fn from_print(
        path: &Path,
        text: &str,
        grain_mass: f64,
        silo_area: f64,
        gravity: f64,
    ) -> Result<Self, FitError> {
        let source = path.display().to_string();
        let (mut times, mut masses, mut base_force) = (Vec::new(), Vec::new(), Vec::new());
        let mut first_pe = None;
        for item in data_lines(&source, text) {
            let (i, line) = item?;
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
            if fields.len() < 6 {
                return Err(bad(format!(
                    "{source}: line {}: {} columns, expected 6 (t, grains_inside, base_force_z, ke_trans, ke_rot, pe_grav)",
                    i + 1,
                    fields.len()
                )));
            }
            first_pe.get_or_insert(fields[5]);
            times.push(fields[0]);
            if fields[1] < 0.0 {
                return Err(bad(format!(
                    "{source}: line {}, column `grains_inside`: {} grains is negative",
                    i + 1,
                    siloflow_check::number(fields[1])
                )));
            }
            masses.push(fields[1] * grain_mass);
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
        let height = 2.0 * first_pe.unwrap_or(0.0) / (m0 * gravity);
        let bulk_density = m0 / (silo_area * height);
        if !(bulk_density.is_finite() && bulk_density > 0.0) {
            return Err(bad(format!(
                "{source}: the first row gives no positive column height"
            )));
        }
        Ok(Self {
            source,
            times,
            masses,
            base_force,
            bulk_density,
        })
    }

    /// Read `path` as a run of the grains of `scene` in its silo, in either LIGGGHTS format its
    /// `#` title line names: the `fix print` series of the project's deck (`t grains_inside
    /// base_force_z ke_trans ke_rot pe_grav`; also without a title), whose grain counts need
    /// `material.particle_density` for the grain mass pi d^3 rho_p/6, or a `fix massflow/mesh`
    /// series (`t mass_crossed count_crossed ...`, the fix's global vector after the time),
    /// where M = M0 - mass crossed with the scene's M0 and bulk density.
    pub fn read_for(path: &Path, scene: &Scene) -> Result<Self, FitError> {
        let text = siloflow_core::text_file::read_text(path, MAX_DATA_BYTES, "a LIGGGHTS run")
            .map_err(|e| bad(e.to_string()))?;
        let title = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty())
            .filter(|l| l.starts_with('#'))
            .unwrap_or_default()
            .to_ascii_lowercase();
        let silo_area = scene.silo.section().map_err(|e| bad(e.to_string()))?.area();
        if title.contains("mass_crossed") || title.contains("massflow") {
            return Self::from_massflow(path, &text, scene);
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
        let grain_mass = std::f64::consts::PI * d * d * d / 6.0 * rho;
        Self::from_print(path, &text, grain_mass, silo_area, scene.material.gravity)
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
        })
    }

    /// The orifice diameter written in the file name as `Do<number>mm` (m): digits with an
    /// optional decimal point, no sign, between 0 and the silo's narrowest span `silo_diameter`
    /// (m) exclusive.
    pub fn orifice_size(&self, silo_diameter: f64) -> Result<f64, FitError> {
        let name = Path::new(&self.source)
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let written: Vec<&str> = name
            .match_indices("Do")
            .filter_map(|(at, _)| {
                let rest = &name[at + 2..];
                rest.find("mm").map(|end| &rest[..end])
            })
            .collect();
        let plain = |number: &&&str| {
            !number.is_empty()
                && number.chars().all(|c| c.is_ascii_digit() || c == '.')
                && number.chars().filter(|c| *c == '.').count() <= 1
        };
        let size = match (written.iter().find(plain), written.first()) {
            (Some(number), _) => number.parse::<f64>().unwrap_or(f64::NAN) * 1e-3,
            (None, Some(number)) => {
                return Err(bad(format!(
                    "{}: `Do{number}mm` in the file name: `{number}` is not a plain number of \
                     millimetres (digits and at most one decimal point, no sign)",
                    self.source
                )));
            }
            (None, None) => {
                return Err(bad(format!(
                    "{}: the file name carries no orifice diameter `Do<N>mm` (e.g. \
                     liggghts_mu0.5_Do6mm.txt): rename the file so that each run's orifice is \
                     known",
                    self.source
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
                siloflow_check::number(size * 1e3),
                siloflow_check::number(silo_diameter * 1e3)
            )))
        }
    }

    /// The particle friction written in the file name as `mu<number>` (e.g. `mu0.5`), if any:
    /// the grain-grain friction of the DEM contacts, which groups runs for a friction table.
    pub fn particle_friction(&self) -> Option<f64> {
        let name = Path::new(&self.source).file_name()?.to_str()?;
        name.match_indices("mu").find_map(|(at, _)| {
            let rest = &name[at + 2..];
            let end = rest
                .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                .unwrap_or(rest.len());
            let number = rest[..end].trim_end_matches('.');
            number
                .parse::<f64>()
                .ok()
                .filter(|mu| *mu >= 0.0 && mu.is_finite())
        })
    }

    /// The scene of this run: `base` with the run's initial mass, its bulk density and the
    /// orifice diameter of its file name.
    pub fn scene(&self, base: &Scene) -> Result<Scene, FitError> {
        let mut scene = base.clone();
        let section = scene.silo.section().map_err(|e| bad(e.to_string()))?;
        // `Do<N>mm` is a circle's diameter, or the width of a slot (as `dem-deck` names a box's
        // run): it must fit across the narrower side, or along the box's width.
        let slot = scene.field_value("orifice.width").is_ok();
        let span = match section {
            Section::Rectangle { width, .. } if slot => width,
            _ => section.narrowest_span(),
        };
        let diameter = self.orifice_size(span)?;
        scene.silo.initial_mass = Some(self.masses[0]);
        scene.silo.fill_height = None;
        scene.material.bulk_density = self.bulk_density;
        let field = if slot {
            "orifice.width"
        } else {
            "orifice.diameter"
        };
        scene.set_field(field, diameter).map_err(|_| {
            bad(format!(
                "{}: the run's orifice is a circle (or a slot) of {} mm, but the scene's orifice \
                 is neither",
                self.source,
                siloflow_check::number(diameter * 1e3)
            ))
        })?;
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
