//! What every `siloflow fit` command shares: its common arguments, the failure a fit error maps
//! to, and the report of a fit (a table or JSON).

use std::path::{Path, PathBuf};

use siloflow::fit::{Fit, FitError};

use crate::args::SummaryFormat;
use crate::failure::Failure;

/// What every fit takes besides its own flags.
pub struct Common {
    pub data: Vec<PathBuf>,
    pub dem: Vec<PathBuf>,
    pub scene: Option<PathBuf>,
    pub format: SummaryFormat,
    pub plot: Option<PathBuf>,
    pub write_scene: Option<PathBuf>,
}

impl Common {
    /// Every file the fit reads: a plot may not overwrite one.
    pub fn inputs(&self) -> Vec<&Path> {
        self.data
            .iter()
            .chain(&self.dem)
            .chain(&self.scene)
            .map(PathBuf::as_path)
            .collect()
    }

    /// The data files, for messages.
    pub fn sources(&self) -> String {
        let names: Vec<String> = self
            .data
            .iter()
            .chain(&self.dem)
            .map(|p| p.display().to_string())
            .collect();
        names.join(", ")
    }
}

/// A fit error as a failure: bad data or an unidentifiable parameter is bad input (exit 2).
pub fn failure(error: FitError) -> Failure {
    match error {
        FitError::UnknownParameter { name, allowed } => {
            Failure::BadInput(format!("--free {name}: expected {allowed}"))
        }
        FitError::BadData(_) | FitError::NotIdentifiable { .. } => {
            Failure::BadInput(error.to_string())
        }
        _ => Failure::Internal(error.to_string()),
    }
}

/// The fit as JSON: each parameter with its standard error and 95 % interval, the method that
/// produced them, the parameters' correlation and the residual.
pub fn fit_json(fit: &Fit) -> serde_json::Value {
    let names: Vec<&str> = fit.parameters.iter().map(|(n, _)| n.as_str()).collect();
    let parameters: serde_json::Map<String, serde_json::Value> = fit
        .parameters
        .iter()
        .map(|(name, p)| {
            (
                name.clone(),
                serde_json::json!({
                    "value": p.value,
                    "stderr": p.stderr,
                    "interval95": p.interval95,
                }),
            )
        })
        .collect();
    serde_json::json!({
        "parameters": parameters,
        "uncertainty": fit.uncertainty,
        "degrees_of_freedom": fit.degrees_of_freedom,
        "correlation": { "parameters": names, "matrix": fit.correlation },
        "rms_residual": fit.rms_residual,
        "n_points": fit.n_points,
    })
}

/// The fit as a table, the residual in `residual_unit`.
pub fn fit_text(fit: &Fit, residual_unit: &str) -> String {
    let names: Vec<&str> = fit.parameters.iter().map(|(n, _)| n.as_str()).collect();
    let mut text = format!(
        "{:<30} {:>16} {:>11} {:>29}\n",
        "parameter", "value", "stderr", "95 % interval"
    );
    for (name, p) in &fit.parameters {
        text.push_str(&format!(
            "{name:<30} {:>16.8e} {:>11.3e}  [{:>12.5e}, {:>12.5e}]\n",
            p.value, p.stderr, p.interval95[0], p.interval95[1]
        ));
    }
    text.push_str(&format!(
        "errors: {}; intervals: Student's t with {:.1} degrees of freedom\n",
        fit.uncertainty.describe(),
        fit.degrees_of_freedom
    ));
    if names.len() > 1 {
        text.push_str("correlation:\n");
        for (name, row) in names.iter().zip(&fit.correlation) {
            let cells: Vec<String> = row.iter().map(|c| format!("{c:>7.3}")).collect();
            text.push_str(&format!("  {name:<28} {}\n", cells.join(" ")));
        }
    }
    text.push_str(&format!(
        "rms residual: {:.3e} {residual_unit}\npoints: {}\n",
        fit.rms_residual, fit.n_points
    ));
    text
}
