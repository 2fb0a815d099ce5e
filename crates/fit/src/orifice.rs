//! k (and C) from flow rates against orifice size: Beverloo's Eq. (1), or Eq. (8) at the fill.

use siloflow_core::Scene;
use siloflow_core::sweep::{scene_table, scene_with};

use crate::least_squares::{Parameter, Transform, fit};
use crate::{Fit, FitError};

/// The model fitted to flow rate against orifice size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrificeModel {
    /// Beverloo's rule Q = C rho_b sqrt(g) (D - k d)^{5/2} (Eq. 1); C is the theory's for the
    /// scene's shape and density ratio (model notes §8) unless freed.
    Beverloo,
    /// Eq. (8) at the scene's fill, with the orifice size and k varied.
    Eq8,
}

/// The flow rate a scene predicts for a given orifice size, k and C.
#[derive(Debug, Clone)]
pub struct OrificeRates {
    base: toml::Table,
    size_field: &'static str,
    model: OrificeModel,
    /// The theory's C for the scene's shape and density ratio (model notes §8).
    pub prefactor: f64,
    bulk_density: f64,
    gravity: f64,
    grain_diameter: f64,
}

impl OrificeRates {
    /// The predictor of `scene` under `model`.
    pub fn new(scene: &Scene, model: OrificeModel) -> Result<Self, FitError> {
        let base = scene_table(scene).map_err(|e| FitError::Model(e.to_string()))?;
        let size_field = match base
            .get("orifice")
            .and_then(|o| o.get("type"))
            .and_then(|t| t.as_str())
        {
            Some("square") => "orifice.side",
            _ => "orifice.diameter",
        };
        let reference = scene_with(&base, &["orifice.k"], &[0.0])
            .and_then(|s| s.resolve().map_err(|e| e.to_string()))
            .map_err(FitError::Model)?;
        Ok(Self {
            size_field,
            model,
            prefactor: reference.beverloo_prefactor(),
            bulk_density: reference.bulk_density,
            gravity: reference.gravity,
            grain_diameter: reference.grain_diameter,
            base,
        })
    }

    /// Q (kg/s) through an orifice of nominal `size` (m) with Beverloo's `k` and prefactor `c`
    /// (used by Eq. 1 only): Eq. (1) with h = size - k d, or Eq. (8) at the scene's fill.
    pub fn rate(&self, size: f64, k: f64, c: f64) -> Result<f64, String> {
        match self.model {
            OrificeModel::Beverloo => {
                let h = size - k * self.grain_diameter;
                Ok(if h > 0.0 {
                    c * self.bulk_density * self.gravity.sqrt() * h.powf(2.5)
                } else {
                    0.0
                })
            }
            OrificeModel::Eq8 => {
                let model = scene_with(&self.base, &[self.size_field, "orifice.k"], &[size, k])?
                    .resolve()
                    .map_err(|e| e.to_string())?;
                Ok(model.flow_rate(model.initial_mass()))
            }
        }
    }
}

/// Fit k (and C with `free_c`, Beverloo only) to (`sizes` (m), `rates` (kg/s)), with relative
/// residuals Q_model/Q_data - 1.
pub fn fit_orifice(
    scene: &Scene,
    sizes: &[f64],
    rates: &[f64],
    model: OrificeModel,
    free_c: bool,
) -> Result<Fit, FitError> {
    if let Some(i) = rates.iter().position(|q| *q <= 0.0) {
        return Err(FitError::BadData(format!(
            "row {}: flow_rate {} is not positive",
            i + 2,
            rates[i]
        )));
    }
    let predictor = OrificeRates::new(scene, model)?;
    let mut parameters = vec![Parameter {
        name: "k".into(),
        start: 1.5,
        transform: Transform::Positive,
    }];
    if free_c {
        if model == OrificeModel::Eq8 {
            return Err(FitError::BadData(
                "--free C applies to --model beverloo only: Eq. (8) predicts C".into(),
            ));
        }
        parameters.push(Parameter {
            name: "C".into(),
            start: predictor.prefactor,
            transform: Transform::Positive,
        });
    }
    let residuals = |p: &[f64]| -> Result<Vec<f64>, String> {
        let (k, c) = (p[0], if free_c { p[1] } else { predictor.prefactor });
        sizes
            .iter()
            .zip(rates)
            .map(|(&size, &q)| Ok(predictor.rate(size, k, c)? / q - 1.0))
            .collect()
    };
    fit(&parameters, &residuals).map_err(|e| match e {
        FitError::Model(m) => {
            FitError::Model(format!("{m} (an orifice size must fit in the silo)"))
        }
        other => other,
    })
}
