//! The energy budget of the quasi-static balance (Appendix B, docs/model.md §5), per mass.

use serde::Serialize;

use crate::Model;

/// Every power of the balance at one mass (W), and each divided by Q (J/kg, the paper's Fig. 4).
///
/// In the quasi-static balance `gravity_power + load_power = outflow_power + dissipated_power`.
/// `kinetic_power` is dK/dt along the quasi-static solution with the plug-flow K = M v^2/2
/// (docs/model.md §7): -(Q^2/(rho_b A_s)^2)(Q/2 + M dQ/dM), not part of the balance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerBudget {
    /// M (kg).
    pub mass: f64,
    /// Q (kg/s), Eq. (8).
    pub flow_rate: f64,
    /// g M v (W), Eq. (B7): with a stagnant heap, the flowing column's g (M - M_h) v and the
    /// outflow's fall through the false floor, g M_h v (docs/model.md §15).
    pub gravity_power: f64,
    /// P_t A_s v = (g m_w + P_a A_s) v (W), docs/model.md §5.
    pub load_power: f64,
    /// Q^3/(2 rho_o^2 A_o^2) (W), Eq. (B9).
    pub outflow_power: f64,
    /// F_d v, both terms of Eq. (5), above a reach the plug's, and below a heap's false floor
    /// the outflow's fall (W).
    pub dissipated_power: f64,
    /// mu_eff <sigma_rr> A_1 v, the upper column (W).
    pub dissipated_upper: f64,
    /// mu_eff alpha sigma_zz_bott A_2 v, the converging zone (W).
    pub dissipated_converging: f64,
    /// g rho_b A_s (z - z_r) v, the plug above the reach (W, docs/model.md §16): 0 without one.
    pub dissipated_above_reach: f64,
    /// g M_h v, the outflow's fall from the heap's false floor to the orifice, which drives
    /// nothing (W, docs/model.md §15): 0 without a heap.
    pub dissipated_below_floor: f64,
    /// (1 - A_f/A_s) P_t A_s v, the load's work off the orifice's footprint, carried off in the
    /// grains beside the flow (W, docs/model.md §19): 0 unless `[load] transmission =
    /// "footprint"`.
    pub dissipated_off_footprint: f64,
    /// (P_f - P_r) A_s v, the footprint's load that the plug screens off or the reach column
    /// does not take (W, docs/model.md §20): 0 unless a load passes a bounded head.
    pub dissipated_screened_load: f64,
    /// dK/dt with K = M v^2/2 along the quasi-static solution (W).
    pub kinetic_power: f64,
    /// gravity_power/Q = g (z + z_h), z_h = M_h/(rho_b A_s) the false floor's height (J/kg).
    pub gravity_power_per_flow_rate: f64,
    /// load_power/Q = P_t/rho_b (J/kg).
    pub load_power_per_flow_rate: f64,
    /// outflow_power/Q = Q^2/(2 rho_o^2 A_o^2) (J/kg).
    pub outflow_power_per_flow_rate: f64,
    /// dissipated_power/Q = F_d/(rho_b A_s) (J/kg).
    pub dissipated_power_per_flow_rate: f64,
    /// dissipated_upper/Q (J/kg).
    pub dissipated_upper_per_flow_rate: f64,
    /// dissipated_converging/Q (J/kg).
    pub dissipated_converging_per_flow_rate: f64,
    /// dissipated_above_reach/Q = g (z - z_r) (J/kg).
    pub dissipated_above_reach_per_flow_rate: f64,
    /// dissipated_below_floor/Q = g z_h (J/kg).
    pub dissipated_below_floor_per_flow_rate: f64,
    /// dissipated_off_footprint/Q = (1 - A_f/A_s) P_t/rho_b (J/kg).
    pub dissipated_off_footprint_per_flow_rate: f64,
    /// dissipated_screened_load/Q = (P_f - P_r)/rho_b (J/kg).
    pub dissipated_screened_load_per_flow_rate: f64,
    /// kinetic_power/Q (J/kg).
    pub kinetic_power_per_flow_rate: f64,
}

impl PowerBudget {
    /// The budget with `mass` (kg) in the silo (a stagnant heap included, docs/model.md §15),
    /// the flow at its quasi-static rate.
    pub fn at(model: &Model, mass: f64) -> Self {
        let q = model.silo_flow_rate(mass);
        let z = model.column_height(mass);
        Self::at_state(model, mass, q, model.flow_rate_slope(z))
    }

    /// The budget with `mass` (kg) in the silo (a stagnant heap included) flowing at `q`
    /// (kg/s), for a kinetic power along a solution whose Q changes with M at `slope` = dQ/dz
    /// (kg/s/m). Only the flowing column, z tall above the heap's false floor, moves; above a
    /// reach z_r the friction is that of the column z_r tall and the plug above it dissipates
    /// g (z - z_r) per kilogram (docs/model.md §16).
    pub fn at_state(model: &Model, mass: f64, q: f64, slope: f64) -> Self {
        let z = model.column_height(mass);
        let z_head = model.head_height(z);
        let column = model.mass_per_height();
        let v = q / column;
        let mu = model.effective_friction(z_head, q);
        // F_d = mu_eff rho_b g A_s D (docs/model.md §4), under the load the column feels (§20).
        let weight = column * model.gravity;
        let load_head = model.load_head_at(z);
        let parts = model.friction_head_under(load_head).parts(z_head);
        let (upper, converging) = (mu * weight * parts.upper, mu * weight * parts.converging);
        let above = weight * (z - z_head);
        // g M_h v: the heap's false floor stands z_h = M_h/(rho_b A_s) above the orifice (§15).
        let below = model.gravity * model.stagnant_mass;
        // The load's surcharge P_t, and the part the column does not feel (§19).
        let load = model.load_pressure * model.silo_area;
        let off_footprint = model.load_off_footprint() * model.silo_area;
        // P_f - P_r: what a bounded head does not pass of the footprint's load (§20).
        let screened = if model.reach_load.is_some() {
            (model.stresses.top_pressure - load_head * model.stresses.unit_weight) * model.silo_area
        } else {
            0.0
        };
        let dissipated = upper + converging + above + below + off_footprint + screened;
        let k = model.balance.flow_scale;
        let outflow_per_q = if k > 0.0 {
            model.gravity * (q / k) * (q / k)
        } else {
            0.0
        };
        // dK/dt = -(Q^2/(rho_b A_s)^2)(Q/2 + M dQ/dM), with M dQ/dM = z dQ/dz.
        let kinetic_per_q = 0.0 - (q / (column * column)) * (0.5 * q + z * slope);
        Self {
            mass,
            flow_rate: q,
            gravity_power: model.gravity * mass * v,
            load_power: load * v,
            outflow_power: outflow_per_q * q,
            dissipated_power: dissipated * v,
            dissipated_upper: upper * v,
            dissipated_converging: converging * v,
            dissipated_above_reach: above * v,
            dissipated_below_floor: below * v,
            dissipated_off_footprint: off_footprint * v,
            dissipated_screened_load: screened * v,
            kinetic_power: kinetic_per_q * q,
            gravity_power_per_flow_rate: model.gravity * z + below / column,
            load_power_per_flow_rate: load / column,
            outflow_power_per_flow_rate: outflow_per_q,
            dissipated_power_per_flow_rate: dissipated / column,
            dissipated_upper_per_flow_rate: upper / column,
            dissipated_converging_per_flow_rate: converging / column,
            dissipated_above_reach_per_flow_rate: above / column,
            dissipated_below_floor_per_flow_rate: below / column,
            dissipated_off_footprint_per_flow_rate: off_footprint / column,
            dissipated_screened_load_per_flow_rate: screened / column,
            kinetic_power_per_flow_rate: kinetic_per_q,
        }
    }
}

impl Model {
    /// mu_eff at height `z` (m) for flow rate `q` (kg/s): constant, or mu(I) (docs/model.md §4).
    pub fn effective_friction(&self, z: f64, q: f64) -> f64 {
        match &self.balance.rate_dependence {
            None => self.friction.mu,
            Some(rate) => rate.friction_at(z, q),
        }
    }

    /// dQ/dz (kg/s/m) of the quasi-static flow rate: K beta'/(2 sqrt(beta)) for a constant friction;
    /// for mu(I), a difference of step h = 1e-6 max(z, h_o), central where z > h and forward
    /// below, so that the empty silo (z = 0) has a finite slope (0 where nothing flows, and at
    /// and above a reach, docs/model.md §16, unless a load passes it, §20).
    pub fn flow_rate_slope(&self, z: f64) -> f64 {
        let balance = &self.balance;
        if self.reach_load.is_some() && z > self.reach_height {
            // Above a loaded reach (§20): K beta'/(2 sqrt(beta)) with the screened load's slope.
            let q = self.flow_rate(self.mass_at_height(z));
            return if q > 0.0 {
                balance.flow_scale * balance.flow_scale * self.driving_head_slope(z) / (2.0 * q)
            } else {
                0.0
            };
        }
        let q = balance.flow_rate(z);
        if q <= 0.0 || z >= self.reach_height {
            return 0.0;
        }
        match balance.rate_dependence {
            None => balance.flow_scale * balance.flow_scale * balance.head_slope(z) / (2.0 * q),
            Some(_) => {
                let h = 1e-6 * z.max(self.orifice.effective_size);
                if z > h {
                    (balance.flow_rate(z + h) - balance.flow_rate(z - h)) / (2.0 * h)
                } else {
                    (balance.flow_rate(z + h) - q) / h
                }
            }
        }
    }
}
