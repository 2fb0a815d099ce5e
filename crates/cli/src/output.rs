//! Writing summaries and tables to standard output: streamed, and a closed pipe ends the program
//! quietly.

use std::io::{self, BufWriter, Write};

use serde::Serialize;
use siloflow::core::Summary;

use crate::args::TableFormat;
use crate::failure::Failure;

/// A failed write to standard output: a closed pipe (`| head`) is not an error.
pub fn stream_failure(error: io::Error) -> Failure {
    if error.kind() == io::ErrorKind::BrokenPipe {
        Failure::ClosedPipe
    } else {
        Failure::Internal(format!("cannot write to standard output: {error}"))
    }
}

fn csv_failure(error: csv::Error) -> Failure {
    match error.into_kind() {
        csv::ErrorKind::Io(e) => stream_failure(e),
        other => Failure::Internal(format!("cannot write CSV: {other:?}")),
    }
}

fn json_failure(error: serde_json::Error) -> Failure {
    match error.io_error_kind() {
        Some(kind) => stream_failure(io::Error::from(kind)),
        None => Failure::Internal(format!("cannot write JSON: {error}")),
    }
}

/// Run `write` on buffered standard output and flush it.
pub fn to_stdout(write: impl FnOnce(&mut dyn Write) -> Result<(), Failure>) -> Result<(), Failure> {
    let mut out = BufWriter::new(io::stdout().lock());
    write(&mut out)?;
    out.flush().map_err(stream_failure)
}

/// Text (or bytes) to standard output.
pub fn text(text: &[u8]) -> Result<(), Failure> {
    to_stdout(|out| out.write_all(text).map_err(stream_failure))
}

/// Rows streamed as CSV with a header of field names, or as a JSON array, to `out`. A row may be
/// a tuple of structs (a row and its bands): one CSV record, and in JSON one object of all their
/// fields.
pub fn write_table<T: Serialize>(
    out: &mut dyn Write,
    rows: impl Iterator<Item = T>,
    format: TableFormat,
) -> Result<(), Failure> {
    match format {
        TableFormat::Csv => {
            let mut writer = csv::Writer::from_writer(out);
            for row in rows {
                writer.serialize(row).map_err(csv_failure)?;
            }
            writer.flush().map_err(stream_failure)
        }
        TableFormat::Json => {
            out.write_all(b"[").map_err(stream_failure)?;
            for (i, row) in rows.enumerate() {
                let separator: &[u8] = if i == 0 { b"\n  " } else { b",\n  " };
                out.write_all(separator).map_err(stream_failure)?;
                let value = serde_json::to_value(&row).map_err(json_failure)?;
                serde_json::to_writer(&mut *out, &merged(value)).map_err(json_failure)?;
            }
            out.write_all(b"\n]\n").map_err(stream_failure)
        }
    }
}

/// An array of objects (a tuple of structs) as one object of all their fields; any other value
/// as it is.
fn merged(value: serde_json::Value) -> serde_json::Value {
    match value {
        serde_json::Value::Array(parts) if parts.iter().all(serde_json::Value::is_object) => {
            serde_json::Value::Object(
                parts
                    .into_iter()
                    .filter_map(|part| match part {
                        serde_json::Value::Object(fields) => Some(fields),
                        _ => None,
                    })
                    .flatten()
                    .collect(),
            )
        }
        other => other,
    }
}

/// Rows to standard output (see [`write_table`]).
pub fn table<T: Serialize>(
    rows: impl Iterator<Item = T>,
    format: TableFormat,
) -> Result<(), Failure> {
    to_stdout(|out| write_table(out, rows, format))
}

/// One value as pretty JSON to standard output.
pub fn json<T: Serialize + ?Sized>(value: &T) -> Result<(), Failure> {
    to_stdout(|out| {
        serde_json::to_writer_pretty(&mut *out, value).map_err(json_failure)?;
        writeln!(out).map_err(stream_failure)
    })
}

/// The time at which one share of the initial mass has left the silo.
#[derive(Debug, Serialize)]
pub struct FractionTime {
    /// The share of M0 discharged.
    pub fraction: f64,
    /// When (s); `None` if the discharge ends before.
    pub time: Option<f64>,
}

/// The 95 % bands of a calibrated scene as readable text (docs/model.md §23).
pub fn bands_text(bands: &[siloflow::core::bands::Band]) -> Result<(), Failure> {
    let mut text = String::from("95 % bands (linearised, from [calibration]):\n");
    for b in bands {
        text.push_str(&format!(
            "  {:<22} {:.6e} {} in [{:.6e}, {:.6e}] (standard error {:.3e})\n",
            b.measure.to_string(),
            b.value,
            b.measure.unit(),
            b.low,
            b.high,
            b.stderr
        ));
    }
    self::text(text.as_bytes())
}

/// The summary as readable text with units.
pub fn summary_text(name: &str, s: &Summary, times: &[FractionTime]) -> Result<(), Failure> {
    let optional = |v: Option<f64>, unit: &str| {
        v.map_or_else(|| "n/a".to_owned(), |v| format!("{v:.6e} {unit}"))
    };
    let mut lines = vec![
        format!("scene: {name}"),
        format!(
            "outcome:                    {}{}",
            s.outcome,
            if s.arrested {
                " (grains stay in the silo)"
            } else {
                ""
            }
        ),
        format!("initial mass:               {:.6e} kg", s.initial_mass),
        format!("fill height:                {:.6e} m", s.fill_height),
        format!(
            "effective orifice size:     {:.6e} m",
            s.effective_orifice_size
        ),
        format!("effective orifice area:     {:.6e} m^2", s.orifice_area),
        format!("tan(phi) (Jenike):          {:.6}", s.tan_phi),
        format!("redirection factor B:       {:.6}", s.redirection_factor),
        format!("wall stress ratio K_w:      {:.6}", s.wall_stress_ratio),
        format!(
            "q = mu alpha A_2/A_s:       {:.6}",
            s.converging_friction_number
        ),
        format!(
            "initial flow rate (Eq. 8):  {:.6e} kg/s",
            s.initial_flow_rate
        ),
        format!(
            "Beverloo (C = {:.4}):      {:.6e} kg/s",
            s.beverloo_prefactor, s.beverloo_flow_rate
        ),
        format!("Hagen:                      {:.6e} kg/s", s.hagen_flow_rate),
        format!(
            "inviscid at M0 (Eq. 9):     {:.6e} kg/s",
            s.inviscid_flow_rate
        ),
        format!(
            "tall column (Eq. 17):       {}",
            if s.tall_column_flow_rate.is_some() {
                optional(s.tall_column_flow_rate, "kg/s")
            } else {
                "n/a (frictionless wall)".to_owned()
            }
        ),
        format!(
            "tall-column head slope:     {}",
            s.tall_column_head_slope.map_or_else(
                || "n/a (frictionless wall: the head falls without bound)".to_owned(),
                |slope| format!("{slope:.6} (d beta/dz; > 0: Q grows with the fill)")
            )
        ),
        format!("discharge time:             {:.6e} s", s.discharge_time),
        format!("residual mass:              {:.6e} kg", s.residual_mass),
    ];
    if let (Some(end), Some(share)) = (s.end_flow_rate, s.load_energy_share) {
        lines.push(format!("end flow rate (load):       {end:.6e} kg/s"));
        lines.push(format!(
            "load's share of the work:   {share:.6} (of the load's and gravity's, M0 to the end)"
        ));
    }
    for t in times {
        let label = format!(
            "time to {} % discharged:",
            siloflow::check::number(100.0 * t.fraction)
        );
        lines.push(format!(
            "{label:<28}{}",
            t.time.map_or_else(
                || "never (the discharge ends before)".to_owned(),
                |v| format!("{v:.6e} s")
            )
        ));
    }
    if s.peak_flow_rate.is_some() {
        lines.push(format!(
            "peak flow rate (inertia):   {}",
            optional(s.peak_flow_rate, "kg/s")
        ));
        lines.push(format!(
            "start-up time (inertia):    {}",
            optional(s.startup_time, "s")
        ));
    }
    if s.flow_regime != "flat_base" {
        let boundary = s.hopper_critical_angle.map_or_else(String::new, |angle| {
            format!(" (mass-flow boundary {angle:.2} degrees from the vertical)")
        });
        lines.push(format!(
            "flow regime (hopper):       {}{boundary}",
            s.flow_regime.replace('_', " ")
        ));
        if let Some(zone) = s.stagnant_zone_mass {
            lines.push(format!("stagnant zone (hopper):     {zone:.6e} kg"));
        }
    }
    lines.push(format!("method:                     {}", s.method));
    lines.push(format!("flow-rate evaluations:      {}", s.evaluations));
    let mut text = lines.join("\n");
    text.push('\n');
    self::text(text.as_bytes())
}
