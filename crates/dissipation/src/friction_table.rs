//! An effective friction read off a table against the particle friction (the paper's Fig. 7b).

use serde::{Deserialize, Serialize};
use siloflow_check::{self as check, FieldError};

use crate::{DissipationLaw, Friction};

/// mu_eff interpolated linearly in `table`, a list of `[particle_friction, mu_eff]` nodes with
/// strictly increasing particle friction, at `particle_friction` (an error outside the table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionTable {
    /// Nodes `[mu_p, mu_eff]`, at least 2, mu_p strictly increasing, mu_eff >= 0.
    pub table: Vec<[f64; 2]>,
    /// mu_p, the grain-grain friction of the scene.
    pub particle_friction: f64,
    /// alpha, the converging-zone weight (>= 0).
    pub alpha: f64,
}

impl FrictionTable {
    /// mu_eff at `particle_friction`, after checking the table.
    pub fn interpolate(&self, particle_friction: f64) -> Result<f64, FieldError> {
        if self.table.len() < 2 {
            return Err(FieldError::not_allowed(
                "table",
                format!("{} nodes", self.table.len()),
                "at least 2 [particle_friction, mu_eff] nodes",
            ));
        }
        for (i, [mu_p, mu_eff]) in self.table.iter().enumerate() {
            check::non_negative_at_most(&format!("table[{i}][0]"), *mu_p, 1e3, "dimensionless")?;
            check::non_negative_at_most(&format!("table[{i}][1]"), *mu_eff, 1e3, "dimensionless")?;
            if i > 0 && *mu_p <= self.table[i - 1][0] {
                return Err(FieldError::new(
                    &format!("table[{i}][0]"),
                    *mu_p,
                    &format!(
                        "> table[{}][0] = {} (strictly increasing)",
                        i - 1,
                        self.table[i - 1][0]
                    ),
                ));
            }
        }
        let first = self.table[0][0];
        let last = self.table[self.table.len() - 1][0];
        if !(particle_friction >= first && particle_friction <= last) {
            return Err(FieldError::new(
                "particle_friction",
                particle_friction,
                &format!("in the table's range [{first}, {last}]"),
            ));
        }
        let i = self
            .table
            .partition_point(|node| node[0] < particle_friction)
            .max(1);
        Ok(interpolate_linearly(particle_friction, self.table[i - 1], self.table[i]).0)
    }
}

/// Linear interpolation between the nodes (x0, y0) and (x1, y1) at x (the paper's Fig. 7b read
/// as straight segments): y0 + (y1 - y0) w and the second node's weight w = (x - x0)/(x1 - x0);
/// y1 itself at x = x1.
pub fn interpolate_linearly(x: f64, [x0, y0]: [f64; 2], [x1, y1]: [f64; 2]) -> (f64, f64) {
    let w = (x - x0) / (x1 - x0);
    (if x == x1 { y1 } else { y0 + (y1 - y0) * w }, w)
}

siloflow_check::numeric_fields!(FrictionTable {
    particle_friction,
    alpha
});

#[typetag::serde(name = "friction_table")]
impl DissipationLaw for FrictionTable {
    fn friction(&self) -> Result<Friction, FieldError> {
        let alpha = check::non_negative_at_most("alpha", self.alpha, 1e6, "dimensionless")?;
        Ok(Friction::constant(
            self.interpolate(self.particle_friction)?,
            alpha,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> FrictionTable {
        FrictionTable {
            table: vec![[0.1, 0.12], [0.2, 0.16], [0.4, 0.2], [1.0, 0.2]],
            particle_friction: 0.3,
            alpha: 2.5,
        }
    }

    #[test]
    fn exact_at_nodes_and_monotone_between() {
        let t = table();
        for [mu_p, mu_eff] in t.table.clone() {
            assert_eq!(t.interpolate(mu_p).unwrap(), mu_eff);
        }
        let mut previous = 0.0;
        for i in 0..=900 {
            let v = t.interpolate(0.1 + 0.001 * f64::from(i)).unwrap();
            assert!(v >= previous - 1e-16, "not monotone at {i}");
            previous = v;
        }
        assert!((t.interpolate(0.3).unwrap() - 0.18).abs() < 1e-16);
    }

    #[test]
    fn errors_name_the_node() {
        let mut t = table();
        t.particle_friction = 1.5;
        assert_eq!(t.friction().unwrap_err().field, "particle_friction");
        let mut t = table();
        t.table[2][0] = 0.2;
        assert_eq!(t.friction().unwrap_err().field, "table[2][0]");
        let mut t = table();
        t.table.truncate(1);
        assert_eq!(t.friction().unwrap_err().field, "table");
        let mut t = table();
        t.table[1][1] = -0.1;
        assert_eq!(t.friction().unwrap_err().field, "table[1][1]");
    }
}
