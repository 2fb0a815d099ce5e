//! What `run`, `discharge` and `curve` report, written to any stream: the command line's standard
//! output and the server's responses (`siloflow serve`) share them, so that both give the same
//! numbers under the same names.

use std::io::Write;

use serde::Serialize;
use siloflow::core::{CurvePoint, Discharge, Model, Scene, Summary, bands, validity};

use crate::args::TableFormat;
use crate::failure::Failure;
use crate::output::{self, FractionTime};

/// One row of `siloflow discharge`.
#[derive(Debug, Serialize)]
struct DischargeRow {
    time: f64,
    mass: f64,
    flow_rate: f64,
}

/// The 95 % band of a row's flow rate, where the scene carries a `[calibration]`
/// (docs/model.md §23): empty where it is not defined.
#[derive(Debug, Serialize)]
struct FlowRateBand {
    flow_rate_low: Option<f64>,
    flow_rate_high: Option<f64>,
}

/// The 95 % bands of a `siloflow discharge` row (docs/model.md §23).
#[derive(Debug, Serialize)]
struct DischargeBand {
    mass_low: Option<f64>,
    mass_high: Option<f64>,
    flow_rate_low: Option<f64>,
    flow_rate_high: Option<f64>,
}

/// A band's ends about `value`, cut at 0 (a mass or a flow rate); `None` where it has no band.
fn ends(value: f64, spread: Option<bands::Spread>) -> (Option<f64>, Option<f64>) {
    spread.map_or((None, None), |s| {
        let (low, high) = s.about(value, 0.0);
        (Some(low), Some(high))
    })
}

/// Every share in `fractions` in (0, 1], as `--fractions` takes them.
pub fn check_fractions(fractions: &[f64]) -> Result<(), Failure> {
    for &fraction in fractions {
        if !(fraction > 0.0 && fraction <= 1.0) {
            return Err(Failure::BadInput(format!(
                "--fractions: {} is not a share of the initial mass in (0, 1]",
                siloflow::check::number(fraction)
            )));
        }
    }
    Ok(())
}

/// What `siloflow run` reports on a solved discharge.
pub struct RunReport {
    /// The summary (the solve's evaluation count, before any M(t) question).
    pub summary: Summary,
    /// The times at which each share of M0 has left.
    pub times: Vec<FractionTime>,
    /// Where the scene leaves what its models were validated for.
    pub warnings: Vec<validity::Warning>,
    /// 95 % bands where the scene carries its calibration's covariance (docs/model.md §23).
    pub bands: Option<Vec<bands::Band>>,
}

impl RunReport {
    /// The report on `discharge`, solved from `scene`, with the times to each of `fractions`.
    pub fn new(scene: &Scene, discharge: &Discharge, fractions: &[f64]) -> Self {
        let summary = Summary::new(discharge);
        let warnings = validity::warnings(discharge, &summary);
        let bands = bands::bands(scene, &bands::REPORTED_MEASURES);
        let times = fractions
            .iter()
            .map(|&fraction| FractionTime {
                fraction,
                time: discharge.time_to_discharge(fraction),
            })
            .collect();
        Self {
            summary,
            times,
            warnings,
            bands,
        }
    }

    /// `run --format json`'s object: the summary's fields, `times_to_fractions`, `warnings` and,
    /// with a calibration, `bands`.
    pub fn json(&self) -> Result<serde_json::Value, Failure> {
        let mut object = match value(&self.summary)? {
            serde_json::Value::Object(object) => object,
            other => return Ok(other),
        };
        object.insert("times_to_fractions".into(), value(&self.times)?);
        object.insert("warnings".into(), value(&self.warnings)?);
        if let Some(bands) = &self.bands {
            object.insert("bands".into(), value(bands)?);
        }
        Ok(serde_json::Value::Object(object))
    }
}

/// `v` as a JSON value.
fn value<T: Serialize + ?Sized>(v: &T) -> Result<serde_json::Value, Failure> {
    serde_json::to_value(v).map_err(|e| Failure::Internal(format!("cannot write JSON: {e}")))
}

/// The rows of `siloflow discharge` at `times` (s) to `out`, with their 95 % bands where `scene`
/// carries a calibration (solved as `scene.solver` says).
pub fn write_discharge(
    out: &mut dyn Write,
    scene: &Scene,
    discharge: &Discharge,
    times: &[f64],
    format: TableFormat,
) -> Result<(), Failure> {
    let rows = times.iter().map(|&time| DischargeRow {
        time,
        mass: discharge.mass_at(time),
        flow_rate: discharge.flow_rate_at(time),
    });
    match bands::discharge_bands(scene, times) {
        None => output::write_table(out, rows, format),
        Some((masses, rates)) => output::write_table(
            out,
            rows.zip(masses.into_iter().zip(rates))
                .map(|(row, (mass, rate))| {
                    let (mass_low, mass_high) = ends(row.mass, mass);
                    let (flow_rate_low, flow_rate_high) = ends(row.flow_rate, rate);
                    let band = DischargeBand {
                        mass_low,
                        mass_high,
                        flow_rate_low,
                        flow_rate_high,
                    };
                    (row, band)
                }),
            format,
        ),
    }
}

/// The rows of `siloflow curve` at `masses` (kg) to `out`, with the flow rate's 95 % band where
/// `scene` carries a calibration.
pub fn write_curve(
    out: &mut dyn Write,
    scene: &Scene,
    model: &Model,
    masses: &[f64],
    format: TableFormat,
) -> Result<(), Failure> {
    let points = masses.iter().map(|&m| CurvePoint::at(model, m));
    match bands::flow_rate_bands(scene, masses) {
        None => output::write_table(out, points, format),
        Some(spreads) => output::write_table(
            out,
            points.zip(spreads).map(|(point, spread)| {
                let (flow_rate_low, flow_rate_high) = ends(point.flow_rate, spread);
                let band = FlowRateBand {
                    flow_rate_low,
                    flow_rate_high,
                };
                (point, band)
            }),
            format,
        ),
    }
}
