//! Q(M) and the base and wall stresses at given masses, without time integration (Eq. 8, §3).

use serde::Serialize;

use crate::Model;

/// The state of the balance with a given mass in the silo, as `siloflow curve` prints it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurvePoint {
    /// M (kg), a stagnant heap included (docs/model.md §15).
    pub mass: f64,
    /// z = M/(rho_b A_s) (m), of the flowing column above a heap's false floor (0 within the
    /// heap).
    pub height: f64,
    /// Q(M), Eq. (8) (kg/s); 0 where beta <= 0.
    pub flow_rate: f64,
    /// sigma_zz on the base, Eq. (14) (Pa).
    pub sigma_zz_bottom: f64,
    /// <sigma_rr> over the column, Eq. (15) (Pa).
    pub sigma_rr_mean: f64,
}

impl CurvePoint {
    /// The balance of `model` evaluated as if the silo held `mass` (kg).
    pub fn at(model: &Model, mass: f64) -> Self {
        let height = model.column_height(mass);
        Self {
            mass,
            height,
            flow_rate: model.silo_flow_rate(mass),
            sigma_zz_bottom: model.stresses.sigma_zz_bottom(height),
            sigma_rr_mean: model.stresses.sigma_rr_mean(height),
        }
    }
}

/// `count` values evenly spaced from `from` to `to`, both included (one value, `from`, when
/// `count` is 1 or the ends coincide).
pub fn evenly_spaced(from: f64, to: f64, count: usize) -> Vec<f64> {
    if count <= 1 || from == to {
        return vec![from];
    }
    let last = (count - 1) as f64;
    (0..count)
        .map(|i| {
            if i + 1 == count {
                to
            } else {
                from + (to - from) * (i as f64 / last)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evenly_spaced_includes_both_ends() {
        assert_eq!(evenly_spaced(3.0, 1.0, 3), vec![3.0, 2.0, 1.0]);
        assert_eq!(evenly_spaced(3.0, 3.0, 5), vec![3.0]);
        assert_eq!(evenly_spaced(0.0, 1.0, 1), vec![0.0]);
        let v = evenly_spaced(0.3, 0.0, 7);
        assert_eq!((v[0], v[6], v.len()), (0.3, 0.0, 7));
    }
}
