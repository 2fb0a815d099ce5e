//! tan(delta) from stresses against mass (the paper's Fig. 3), Jenike's rule applied by the law.

use siloflow_core::Scene;

use crate::least_squares::{ModelError, Parameter, Transform, fit};
use crate::{Fit, FitError};

/// Measured stresses at given masses (kg): either column may be absent.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StressData {
    /// M (kg).
    pub masses: Vec<f64>,
    /// sigma_zz on the base (Pa).
    pub sigma_zz_bottom: Option<Vec<f64>>,
    /// <sigma_rr> over the column (Pa).
    pub sigma_rr_mean: Option<Vec<f64>>,
}

/// Fit `pressure.tan_delta` of `scene` to `data`, with relative residuals.
pub fn fit_pressure(scene: &Scene, data: &StressData) -> Result<Fit, FitError> {
    if data.sigma_zz_bottom.is_none() && data.sigma_rr_mean.is_none() {
        return Err(FitError::BadData(
            "give sigma_zz_bottom and/or sigma_rr_mean columns".into(),
        ));
    }
    for (name, values) in [
        ("sigma_zz_bottom", &data.sigma_zz_bottom),
        ("sigma_rr_mean", &data.sigma_rr_mean),
    ] {
        if let Some(values) = values.as_ref().filter(|v| v.len() != data.masses.len()) {
            return Err(FitError::BadData(format!(
                "{} {name} values for {} masses: one stress per mass",
                values.len(),
                data.masses.len()
            )));
        }
    }
    for values in [&data.sigma_zz_bottom, &data.sigma_rr_mean]
        .into_iter()
        .flatten()
    {
        if let Some(i) = values.iter().position(|s| *s <= 0.0) {
            return Err(FitError::BadData(format!(
                "row {}: a stress of {} is not positive",
                i + 2,
                values[i]
            )));
        }
    }
    let start = scene
        .field_value("pressure.tan_delta")
        .ok()
        .flatten()
        .ok_or_else(|| FitError::NotInScene {
            name: "tan_delta".into(),
            field: "pressure.tan_delta".into(),
            available: "fit pressure needs a [pressure] law with tan_delta (walters, walker or \
                        janssen)"
                .into(),
        })?;
    let residuals = |p: &[f64]| -> Result<Vec<f64>, ModelError> {
        let model = scene.with_fields(&["pressure.tan_delta"], p)?.resolve()?;
        let mut r = Vec::new();
        for (i, &mass) in data.masses.iter().enumerate() {
            let z = model.column_height(mass);
            if let Some(s) = &data.sigma_zz_bottom {
                r.push(model.stresses.sigma_zz_bottom(z) / s[i] - 1.0);
            }
            if let Some(s) = &data.sigma_rr_mean {
                r.push(model.stresses.sigma_rr_mean(z) / s[i] - 1.0);
            }
        }
        Ok(r)
    };
    // One series of residuals in the order of the masses (both stresses, where given, interleaved).
    let columns =
        usize::from(data.sigma_zz_bottom.is_some()) + usize::from(data.sigma_rr_mean.is_some());
    fit(
        &[Parameter {
            name: "tan_delta".into(),
            start,
            transform: Transform::Positive,
        }],
        &residuals,
        &[data.masses.len() * columns],
    )
}
