//! mu_eff against the particle friction (the paper's Fig. 7b): discharge curves grouped by the
//! grain-grain friction of their runs, mu_eff fitted per group by [`fit_discharge`], and the
//! resulting table with an uncertainty at any friction inside it (docs/model.md §12).

use crate::discharge::{Curve, fit_discharge};
use crate::{Fit, FitError};

/// One group: the particle friction its runs share, and mu_eff fitted to them.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionGroup {
    /// mu_p, the grain-grain (and grain-wall) friction of the runs.
    pub particle_friction: f64,
    /// The names of its runs.
    pub runs: Vec<String>,
    /// The fit of `mu` (and each run's time offset).
    pub fit: Fit,
}

/// The groups, in increasing particle friction.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionGroups {
    /// At least two groups.
    pub groups: Vec<FrictionGroup>,
}

impl FrictionGroups {
    /// The table nodes `[mu_p, mu_eff]`, as a `friction_table` scene takes them.
    pub fn table(&self) -> Vec<[f64; 2]> {
        self.groups
            .iter()
            .map(|g| [g.particle_friction, mu_of(&g.fit).0])
            .collect()
    }

    /// mu_eff at `particle_friction` by linear interpolation between the nodes, as the
    /// `friction_table` law does, and its standard error from the nodes' (fitted on separate
    /// runs, hence independent): (1 - w)^2 s_0^2 + w^2 s_1^2; `None` outside the table.
    pub fn predict(&self, particle_friction: f64) -> Option<(f64, f64)> {
        let nodes: Vec<(f64, (f64, f64))> = self
            .groups
            .iter()
            .map(|g| (g.particle_friction, mu_of(&g.fit)))
            .collect();
        let (first, last) = (nodes.first()?.0, nodes.last()?.0);
        if !(particle_friction >= first && particle_friction <= last) {
            return None;
        }
        let i = nodes
            .partition_point(|(mu_p, _)| *mu_p < particle_friction)
            .clamp(1, nodes.len() - 1);
        let ((x0, (y0, s0)), (x1, (y1, s1))) = (nodes[i - 1], nodes[i]);
        let w = (particle_friction - x0) / (x1 - x0);
        let value = y0 + (y1 - y0) * w;
        let spread = ((1.0 - w).powi(2) * s0 * s0 + w * w * s1 * s1).sqrt();
        Some((value, spread))
    }
}

/// mu and its standard error from a fit that has it.
fn mu_of(fit: &Fit) -> (f64, f64) {
    fit.parameter("mu")
        .map_or((f64::NAN, f64::NAN), |p| (p.value, p.stderr))
}

/// Fit mu_eff to each group of `curves` that share a particle friction (`frictions[i]` for
/// `curves[i]`), over the `window` of each curve's initial mass. At least two distinct
/// frictions.
pub fn fit_friction_groups(
    curves: &[Curve],
    frictions: &[f64],
    window: (f64, f64),
) -> Result<FrictionGroups, FitError> {
    let mut distinct: Vec<f64> = frictions.to_vec();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    if distinct.len() < 2 {
        return Err(FitError::BadData(
            "a friction table needs runs of at least two particle frictions".into(),
        ));
    }
    let groups = distinct
        .iter()
        .map(|&mu_p| {
            let members: Vec<Curve> = curves
                .iter()
                .zip(frictions)
                .filter(|(_, f)| **f == mu_p)
                .map(|(c, _)| c.clone())
                .collect();
            let fit = fit_discharge(&members, &["mu"], window)?;
            Ok(FrictionGroup {
                particle_friction: mu_p,
                runs: members.iter().map(|c| c.name.clone()).collect(),
                fit,
            })
        })
        .collect::<Result<Vec<_>, FitError>>()?;
    Ok(FrictionGroups { groups })
}

#[cfg(test)]
mod tests {
    use super::*;
    use siloflow_core::{Discharge, Scene};

    /// The default scene's M(t) with `mu`, sampled every 0.5 s: data the model fits exactly.
    fn curve(name: &str, mu: f64) -> Curve {
        let mut scene = Scene::paper();
        scene.set_field("dissipation.mu", mu).unwrap();
        let discharge = Discharge::solve(&scene.resolve().unwrap(), 1e-12).unwrap();
        let times: Vec<f64> = (0..240).map(|i| f64::from(i) * 0.5).collect();
        let masses = times.iter().map(|t| discharge.mass_at(*t)).collect();
        Curve {
            name: name.into(),
            scene: Scene::paper(),
            times,
            masses,
        }
    }

    #[test]
    fn groups_recover_their_mu_and_the_table_interpolates_between_them() {
        let curves = [curve("a", 0.12), curve("b", 0.18), curve("c", 0.18)];
        let groups = fit_friction_groups(&curves, &[0.2, 0.6, 0.6], (0.95, 0.05)).unwrap();
        assert_eq!(groups.groups.len(), 2);
        assert_eq!(groups.groups[1].runs, ["b", "c"]);
        let table = groups.table();
        assert!((table[0][1] - 0.12).abs() < 1e-6 && (table[1][1] - 0.18).abs() < 1e-6);
        assert_eq!((table[0][0], table[1][0]), (0.2, 0.6));
        // A quarter of the way from 0.2 to 0.6: 0.12 + 0.25 (0.18 - 0.12).
        let (mu, _) = groups.predict(0.3).unwrap();
        assert!((mu - 0.135).abs() < 1e-6, "{mu}");
        assert!(groups.predict(0.1).is_none() && groups.predict(0.7).is_none());
        // One friction only is no table.
        assert!(fit_friction_groups(&curves[1..], &[0.6, 0.6], (0.95, 0.05)).is_err());
    }
}
