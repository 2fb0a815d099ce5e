//! Writing summaries and tables to standard output.

use std::io::Write;

use serde::Serialize;
use siloflow::core::Summary;

use crate::args::TableFormat;
use crate::failure::Failure;

fn write_failure(error: impl std::fmt::Display) -> Failure {
    Failure::Internal(format!("cannot write the output: {error}"))
}

/// Rows as CSV with a header of field names, or as a JSON array.
pub fn table<T: Serialize>(rows: &[T], format: TableFormat) -> Result<(), Failure> {
    let stdout = std::io::stdout().lock();
    match format {
        TableFormat::Csv => {
            let mut writer = csv::Writer::from_writer(stdout);
            for row in rows {
                writer.serialize(row).map_err(write_failure)?;
            }
            writer.flush().map_err(write_failure)
        }
        TableFormat::Json => json(&rows),
    }
}

/// One value as pretty JSON.
pub fn json<T: Serialize + ?Sized>(value: &T) -> Result<(), Failure> {
    let mut stdout = std::io::stdout().lock();
    serde_json::to_writer_pretty(&mut stdout, value).map_err(write_failure)?;
    writeln!(stdout).map_err(write_failure)
}

/// The summary as readable text with units.
pub fn summary_text(name: &str, s: &Summary) -> Result<(), Failure> {
    let optional = |v: Option<f64>| {
        v.map_or_else(
            || "n/a (frictionless wall)".to_owned(),
            |v| format!("{v:.6e} kg/s"),
        )
    };
    let text = format!(
        "scene: {name}\n\
         outcome:                    {outcome}{arrested}\n\
         initial mass:               {m0:.6e} kg\n\
         fill height:                {z0:.6} m\n\
         effective orifice size:     {h:.6e} m\n\
         effective orifice area:     {a:.6e} m^2\n\
         tan(phi) (Jenike):          {tan_phi:.6}\n\
         redirection factor B:       {b:.6}\n\
         wall stress ratio K_w:      {kw:.6}\n\
         q = 2 mu alpha (1 - h/D_s): {q:.6}\n\
         initial flow rate (Eq. 8):  {q0:.6e} kg/s\n\
         Beverloo (C = {c:.4}):      {bev:.6e} kg/s\n\
         Hagen:                      {hagen:.6e} kg/s\n\
         inviscid at M0 (Eq. 9):     {inv:.6e} kg/s\n\
         tall column (Eq. 17):       {tall}\n\
         discharge time:             {t:.6} s\n\
         residual mass:              {mr:.6e} kg\n\
         flow-rate evaluations:      {n}\n",
        outcome = s.outcome,
        arrested = if s.arrested {
            " (grains stay in the silo)"
        } else {
            ""
        },
        m0 = s.initial_mass,
        z0 = s.fill_height,
        h = s.effective_orifice_size,
        a = s.orifice_area,
        tan_phi = s.tan_phi,
        b = s.redirection_factor,
        kw = s.wall_stress_ratio,
        q = s.converging_friction_number,
        q0 = s.initial_flow_rate,
        c = s.beverloo_prefactor,
        bev = s.beverloo_flow_rate,
        hagen = s.hagen_flow_rate,
        inv = s.inviscid_flow_rate,
        tall = optional(s.tall_column_flow_rate),
        t = s.discharge_time,
        mr = s.residual_mass,
        n = s.evaluations,
    );
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .map_err(write_failure)
}
