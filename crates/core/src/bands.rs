//! 95 % bands of a calibrated scene's predictions (docs/model.md §23), linearised through the
//! model itself: g_i = d measure/d x_i by central differences at a hundredth of each field's
//! standard error, s^2 = g C g^T with C the `[calibration]` covariance, and the band
//! value +- t s with Student's t at the fit's degrees of freedom.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::Scene;
use crate::design::{Measure, solved_at};

/// The measures `run` and Python's summary give bands of, in their order.
pub const REPORTED_MEASURES: [Measure; 4] = [
    Measure::InitialFlowRate,
    Measure::PlateauFlowRate,
    Measure::DischargeTime,
    Measure::TimeTo95Percent,
];

/// The step of the central differences, in standard errors of the field.
const STEP_IN_STDERRS: f64 = 1e-2;

/// Degrees of freedom beyond which the t quantile comes from its Cornish-Fisher expansion about
/// the normal one (statrs' inverse drifts by 1e-4 at 10^6).
const LARGE_DOF: f64 = 1e3;

/// The standard normal quantile at 0.975, 1.959963984540054 (to 16 digits; statrs' inverse is
/// 2e-9 off).
const NORMAL_975: f64 = 1.959_963_984_540_054;

/// Student's t quantile at 0.975 for `dof` degrees of freedom: statrs' inverse up to
/// [`LARGE_DOF`], beyond it z + (z^3 + z)/(4 nu) + (5 z^5 + 16 z^3 + 3 z)/(96 nu^2) (Abramowitz &
/// Stegun 26.7.5; error O(nu^-3), under 1e-9 there); NaN for dof < 1.
fn t_quantile_975(dof: f64) -> f64 {
    if !(dof >= 1.0) {
        return f64::NAN;
    }
    if dof <= LARGE_DOF {
        return StudentsT::new(0.0, 1.0, dof).map_or(f64::NAN, |t| t.inverse_cdf(0.975));
    }
    let z = NORMAL_975;
    let (z3, z5) = (z * z * z, z * z * z * z * z);
    z + (z3 + z) / (4.0 * dof) + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * dof * dof)
}

/// One measure's prediction with its 95 % band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Band {
    /// The measure.
    pub measure: Measure,
    /// Its value at the calibrated fields.
    pub value: f64,
    /// Its standard error, linearised.
    pub stderr: f64,
    /// The band's ends, value -+ t stderr.
    pub low: f64,
    /// The upper end.
    pub high: f64,
}

/// The measures of `scene` with the fields `set` ((dotted field, value)) replaced; `None` where
/// the scene does not solve, and each measure `None` where the discharge does not reach it.
pub fn measures_at(
    scene: &Scene,
    set: &[(&str, f64)],
    measures: &[Measure],
) -> Option<Vec<Option<f64>>> {
    let discharge = solved_at(scene, set)?;
    Some(measures.iter().map(|m| m.of(&discharge)).collect())
}

/// The bands of `measures` for a scene with a `[calibration]`; `None` without one. A measure the
/// scene or a perturbed one does not reach is left out.
pub fn bands(scene: &Scene, measures: &[Measure]) -> Option<Vec<Band>> {
    let calibration = scene.calibration.as_ref()?;
    let centre = measures_at(scene, &[], measures)?;
    let n = calibration.parameters.len();
    // gradients[k][i]: d measure_k / d x_i.
    let mut gradients = vec![vec![Some(0.0); n]; measures.len()];
    for (i, field) in calibration.parameters.iter().enumerate() {
        let x = scene.field_value(field).ok().flatten()?;
        let h = STEP_IN_STDERRS * calibration.covariance[i][i].sqrt();
        if h == 0.0 {
            continue;
        }
        let up = measures_at(scene, &[(field, x + h)], measures);
        let down = measures_at(scene, &[(field, x - h)], measures);
        for (k, gradient) in gradients.iter_mut().enumerate() {
            let slope = match (&up, &down) {
                (Some(u), Some(d)) => u[k].zip(d[k]).map(|(u, d)| (u - d) / (2.0 * h)),
                _ => None,
            };
            gradient[i] = slope;
        }
    }
    let t = t_quantile_975(calibration.degrees_of_freedom);
    let bands = measures
        .iter()
        .zip(&centre)
        .zip(&gradients)
        .filter_map(|((&measure, value), gradient)| {
            let value = (*value)?;
            let g: Vec<f64> = gradient.iter().copied().collect::<Option<_>>()?;
            let variance: f64 = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| g[i] * calibration.covariance[i][j] * g[j])
                        .sum::<f64>()
                })
                .sum();
            let stderr = variance.max(0.0).sqrt();
            (stderr.is_finite() && t.is_finite()).then_some(Band {
                measure,
                value,
                stderr,
                low: value - t * stderr,
                high: value + t * stderr,
            })
        })
        .collect();
    Some(bands)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tabled quantiles t_{0.975}: 12.706204736 (1), 4.302652730 (2), 2.228138852 (10),
    /// 2.000297822 (60), 1.962339 (1000, A&S 26.7); the expansion meets statrs at the switch.
    #[test]
    fn the_t_quantile_is_the_tables() {
        for (dof, t) in [
            (1.0, 12.706_204_736),
            (2.0, 4.302_652_730),
            (10.0, 2.228_138_852),
            (60.0, 2.000_297_822),
        ] {
            assert!((t_quantile_975(dof) / t - 1.0).abs() < 1e-8, "{dof}");
        }
        let below = t_quantile_975(LARGE_DOF);
        let above = t_quantile_975(LARGE_DOF * (1.0 + 1e-12));
        assert!((below - above).abs() < 1e-8, "{below} {above}");
        // Towards the normal quantile as (z^3 + z)/(4 nu): 2.37e-9 above it at 10^9.
        let excess = t_quantile_975(1e9) - 1.959_963_984_540_054;
        assert!(excess > 2.3e-9 && excess < 2.45e-9, "{excess}");
        assert!(t_quantile_975(0.5).is_nan());
    }
}
