//! k (and C) from flow rates against orifice size: Beverloo's Eq. (1), or Eq. (8) at the fill.

use siloflow_core::Scene;
use siloflow_core::hole::Outline;
use siloflow_core::orifice::{less_boundary_layer, slot_effective_length};
use siloflow_core::reference::beverloo_rule;

use crate::least_squares::{ModelError, Parameter, Transform, fit};
use crate::{Fit, FitError};

/// The model fitted to flow rate against orifice size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrificeModel {
    /// Beverloo's rule Q = C rho_b sqrt(g) (D - k d)^{5/2} (Eq. 1), for a slot its
    /// two-dimensional form C rho_b sqrt(g) (w - k d)^{3/2} l_e; C is the theory's for the
    /// scene's shape and density ratio (docs/model.md §8) unless freed.
    Beverloo,
    /// Eq. (8) at the scene's fill, with the orifice size and k varied.
    Eq8,
}

/// The flow rate a scene predicts for a given orifice size, k and C.
#[derive(Debug, Clone)]
pub struct OrificeRates {
    base: Scene,
    /// The scene's nominal size field, `orifice.<field>` (its shape's, docs/model.md §2).
    size_field: String,
    model: OrificeModel,
    /// The theory's C for the scene's shape and density ratio (docs/model.md §8).
    pub prefactor: f64,
    bulk_density: f64,
    gravity: f64,
    grain_diameter: f64,
    /// A slot's nominal length along the depth (m), whether it spans the depth, and the plates'
    /// share of the boundary layer (docs/model.md §2: 0 across a periodic depth).
    slot: Option<(f64, bool, f64)>,
    /// The largest size the orifice may have (m): the bound its shape sets in the base.
    largest_size: f64,
}

impl OrificeRates {
    /// The predictor of `scene` under `model`.
    pub fn new(scene: &Scene, model: OrificeModel) -> Result<Self, FitError> {
        let base = scene.clone();
        let section = base
            .silo
            .section()
            .map_err(|e| FitError::Model(e.to_string()))?;
        // The nominal size field of the scene's shape, from the shape itself (its hole).
        let hole = base.orifice.hole(&section);
        let reference = base
            .with_fields(&["orifice.k"], &[0.0])
            .map_err(|e| e.to_string())
            .and_then(|s| s.resolve().map_err(|e| e.to_string()))
            .map_err(FitError::Model)?;
        let slot = match hole.outline {
            Outline::Slot {
                length,
                spans_depth,
                ..
            } => {
                let plates = if section.is_periodic() {
                    0.0
                } else {
                    reference.wall_shares.plate_share
                };
                Some((length, spans_depth, plates))
            }
            _ => None,
        };
        Ok(Self {
            size_field: hole.size_path(),
            model,
            prefactor: reference.beverloo_prefactor(),
            bulk_density: reference.bulk_density,
            gravity: reference.gravity,
            grain_diameter: reference.grain_diameter,
            slot,
            largest_size: hole.largest_size,
            base,
        })
    }

    /// Q (kg/s) through an orifice of nominal `size` (m) with Beverloo's `k` and prefactor `c`
    /// (used by Eq. 1 only): Eq. (1) with h = size - k d, or Eq. (8) at the scene's fill.
    pub fn rate(&self, size: f64, k: f64, c: f64) -> Result<f64, ModelError> {
        match self.model {
            OrificeModel::Beverloo => Ok(self.beverloo(size, k, c)),
            OrificeModel::Eq8 => {
                let model = self
                    .base
                    .with_fields(&[self.size_field.as_str(), "orifice.k"], &[size, k])?
                    .resolve()?;
                Ok(model.flow_rate(model.initial_flowing_mass()))
            }
        }
    }
}

impl OrificeRates {
    /// Beverloo's rule with `k` and prefactor `c` at nominal `size` (m): h^{5/2}, or h^{3/2} l_e
    /// for a slot (docs/model.md §8); 0 when the boundary layer closes the orifice.
    fn beverloo(&self, size: f64, k: f64, c: f64) -> f64 {
        let h = less_boundary_layer(size, k, self.grain_diameter);
        let length = match self.slot {
            None => h,
            Some((length, spans_depth, plates)) => {
                slot_effective_length(length, spans_depth, k, self.grain_diameter, plates)
            }
        };
        beverloo_rule(c, self.bulk_density, self.gravity, h, length)
    }
}

/// The most a measured rate may exceed Beverloo's rate with k = 0 (a factor), and the least it
/// may be of it: outside, the row is not a flow rate through that orifice in SI units.
const RATE_FACTORS: (f64, f64) = (1e-6, 10.0);

/// Each orifice size inside (d, the largest the base admits) and each rate within [`RATE_FACTORS`] of Beverloo's rate
/// with k = 0 (Eq. 1) at that size.
fn check_data(
    scene: &Scene,
    predictor: &OrificeRates,
    sizes: &[f64],
    rates: &[f64],
) -> Result<(), FitError> {
    let d = scene.material.grain_diameter;
    let silo = predictor.largest_size;
    let number = siloflow_check::number;
    for (row, (&size, &rate)) in sizes.iter().zip(rates).enumerate() {
        if !(size > d && size < silo) {
            return Err(FitError::BadData(format!(
                "row {}: orifice_size {} m must be larger than a grain ({} m) and smaller than \
                 the largest hole the silo's base admits ({} m)",
                row + 2,
                number(size),
                number(d),
                number(silo)
            )));
        }
        let open = predictor.beverloo(size, 0.0, predictor.prefactor);
        let (lo, hi) = (RATE_FACTORS.0 * open, RATE_FACTORS.1 * open);
        if !(rate >= lo && rate <= hi) {
            return Err(FitError::BadData(format!(
                "row {}: flow_rate {} kg/s is not a flow rate through an orifice of {} m: it must \
                 be in [{:.2e}, {:.2e}] kg/s ({:e} to {} times Beverloo's rate with k = 0)",
                row + 2,
                number(rate),
                number(size),
                lo,
                hi,
                RATE_FACTORS.0,
                RATE_FACTORS.1
            )));
        }
    }
    Ok(())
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
    let predictor = OrificeRates::new(scene, model)?;
    check_data(scene, &predictor, sizes, rates)?;
    let mut parameters = vec![Parameter {
        name: "k".into(),
        start: 1.5,
        transform: Transform::Positive,
    }];
    if free_c {
        if model == OrificeModel::Eq8 {
            return Err(FitError::BadData(
                "C can be free in the Beverloo model only: Eq. (8) predicts C".into(),
            ));
        }
        parameters.push(Parameter {
            name: "C".into(),
            start: predictor.prefactor,
            transform: Transform::Positive,
        });
    }
    let residuals = |p: &[f64]| -> Result<Vec<f64>, ModelError> {
        let (k, c) = (p[0], if free_c { p[1] } else { predictor.prefactor });
        sizes
            .iter()
            .zip(rates)
            .map(|(&size, &q)| Ok(predictor.rate(size, k, c)? / q - 1.0))
            .collect()
    };
    fit(&parameters, &residuals, &[sizes.len()]).map_err(|e| match e {
        FitError::Model(m) => {
            FitError::Model(format!("{m} (an orifice size must fit in the silo)"))
        }
        other => other,
    })
}
