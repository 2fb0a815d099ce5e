//! The result of `siloflow run`: one scene's predictions in one flat record (SI units).

use serde::Serialize;

use crate::{Discharge, Method, Model, Outcome, PowerBudget};

/// One value of a summary, typed for table writers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell {
    /// A finite number in the field's SI unit.
    Number(f64),
    /// A yes/no field.
    Flag(bool),
    /// A name (outcome, method).
    Name(&'static str),
    /// A count.
    Count(u64),
    /// An optional field that does not apply.
    Absent,
}

/// The type of a [`Summary`] field, for writers of typed columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellKind {
    /// [`Cell::Number`], or [`Cell::Absent`] where the field is optional.
    Number,
    /// [`Cell::Flag`].
    Flag,
    /// [`Cell::Name`].
    Name,
    /// [`Cell::Count`].
    Count,
}

impl Cell {
    /// The kind of this cell; `None` for [`Cell::Absent`].
    pub fn kind(&self) -> Option<CellKind> {
        match self {
            Self::Number(_) => Some(CellKind::Number),
            Self::Flag(_) => Some(CellKind::Flag),
            Self::Name(_) => Some(CellKind::Name),
            Self::Count(_) => Some(CellKind::Count),
            Self::Absent => None,
        }
    }
}

/// A scene's predictions, as `siloflow run --format json` prints them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// M(0) (kg).
    pub initial_mass: f64,
    /// z(0) (m).
    pub fill_height: f64,
    /// h = D_o - k d or L - k d (m), signed: <= 0 means blocked.
    pub effective_orifice_size: f64,
    /// A_o, the effective orifice area (m^2).
    pub orifice_area: f64,
    /// tan(phi) of the wall yield locus, Eq. (13).
    pub tan_phi: f64,
    /// B, Eq. (12).
    pub redirection_factor: f64,
    /// K_w = sigma_rr/sigma_zz at the wall.
    pub wall_stress_ratio: f64,
    /// q = mu alpha A_2/A_s (2 mu alpha (1 - h/D_s) in a cylinder): the silo empties if q < 1
    /// (docs/model.md §6).
    pub converging_friction_number: f64,
    /// Q(M0), Eq. (8) (kg/s).
    pub initial_flow_rate: f64,
    /// Beverloo's rule with the theory's C, docs/model.md §8 (kg/s).
    pub beverloo_flow_rate: f64,
    /// Beverloo's C for this shape and density ratio.
    pub beverloo_prefactor: f64,
    /// Hagen's rate rho_o A_o sqrt(g h) (kg/s).
    pub hagen_flow_rate: f64,
    /// The inviscid rate at M0, Eq. (9) (kg/s).
    pub inviscid_flow_rate: f64,
    /// The tall-column limit of Eq. (8) at M0, Eq. (17) (kg/s); absent for a frictionless wall.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tall_column_flow_rate: Option<f64>,
    /// d beta/dz in a tall column, s = 1 - mu K_d/B (Eq. 17, K_d = K_w on alike walls, §4), 0 under a reach (docs/model.md
    /// §16): the flow rate of a tall column grows with its fill when positive; absent on a
    /// frictionless wall whose head falls without bound.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tall_column_head_slope: Option<f64>,
    /// Time to empty, to the arrest, or (asymptotic) to 1e-9 M0 (s); 0 if nothing flows.
    pub discharge_time: f64,
    /// Mass left at the end (kg).
    pub residual_mass: f64,
    /// True when grains stay at rest for good (arrested, no_flow, blocked, heaped).
    pub arrested: bool,
    /// `emptied`, `arrested`, `no_flow`, `blocked`, `asymptotic` or `heaped`.
    pub outcome: Outcome,
    /// Under a load, Q at the end of the discharge (kg/s): Q(0) > 0 when it empties
    /// (docs/model.md §6, §19).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_flow_rate: Option<f64>,
    /// Under a load, its share of the work done on the grains over the discharge (1): the load
    /// per kilogram, P_t/rho_b, over that plus gravity's g (z + z_h) averaged between M0 and
    /// the end (docs/model.md §19).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_energy_share: Option<f64>,
    /// The largest flow rate reached (kg/s), with `[balance] inertia = true`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_flow_rate: Option<f64>,
    /// Time for Q to reach 99 % of the quasi-static Q(M) after the orifice opens (s), with inertia.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub startup_time: Option<f64>,
    /// `flat_base`, or through a hopper `mass_flow` or `funnel_flow` (docs/model.md §24).
    pub flow_regime: &'static str,
    /// theta_b, a hopper's mass-flow boundary (degrees from the vertical, docs/model.md §24): the
    /// channel's angle, or Jenike's boundary where it is steeper.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hopper_critical_angle: Option<f64>,
    /// A hopper's stagnant zone when the orifice opens (kg): the grains between the channel
    /// rising at theta_n from the orifice's edge and the walls, 0 in mass flow (a zone no deeper
    /// than 1.5 d included; a truncated hopper's flat ring aside); absent where its
    /// shape has no heap (§15) or Jenike's boundary alone makes the flow a funnel (§24).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stagnant_zone_mass: Option<f64>,
    /// The discharge method used (`auto` resolved).
    pub method: Method,
    /// Right-hand sides and Jacobians the discharge solve evaluated.
    pub evaluations: usize,
}

impl Summary {
    /// The number of fields.
    pub const COUNT: usize = 28;

    /// Every field name, in output order (optional fields included).
    pub const FIELDS: [&'static str; Self::COUNT] = [
        "initial_mass",
        "fill_height",
        "effective_orifice_size",
        "orifice_area",
        "tan_phi",
        "redirection_factor",
        "wall_stress_ratio",
        "converging_friction_number",
        "initial_flow_rate",
        "beverloo_flow_rate",
        "beverloo_prefactor",
        "hagen_flow_rate",
        "inviscid_flow_rate",
        "tall_column_flow_rate",
        "tall_column_head_slope",
        "discharge_time",
        "residual_mass",
        "arrested",
        "outcome",
        "end_flow_rate",
        "load_energy_share",
        "peak_flow_rate",
        "startup_time",
        "flow_regime",
        "hopper_critical_angle",
        "stagnant_zone_mass",
        "method",
        "evaluations",
    ];

    /// The SI unit of each field of [`Summary::FIELDS`], as UDUNITS and pint write it (`1` for a
    /// pure number or a count); `None` for a name or a flag, which has none.
    pub const UNITS: [Option<&'static str>; Self::COUNT] = [
        Some("kg"),
        Some("m"),
        Some("m"),
        Some("m^2"),
        Some("1"),
        Some("1"),
        Some("1"),
        Some("1"),
        Some("kg/s"),
        Some("kg/s"),
        Some("1"),
        Some("kg/s"),
        Some("kg/s"),
        Some("kg/s"),
        Some("1"),
        Some("s"),
        Some("kg"),
        None,
        None,
        Some("kg/s"),
        Some("1"),
        Some("kg/s"),
        Some("s"),
        None,
        Some("degree"),
        Some("kg"),
        None,
        Some("1"),
    ];

    /// The kind of each field of [`Summary::FIELDS`].
    pub const KINDS: [CellKind; Self::COUNT] = {
        use CellKind::{Count, Flag, Name, Number};
        [
            Number, Number, Number, Number, Number, Number, Number, Number, Number, Number, Number,
            Number, Number, Number, Number, Number, Number, Flag, Name, Number, Number, Number,
            Number, Name, Number, Number, Name, Count,
        ]
    };

    /// The value of each field of [`Summary::FIELDS`], in order, with -0 written as 0.
    pub fn cells(&self) -> [Cell; Self::COUNT] {
        let number = |v: f64| Cell::Number(v + 0.0);
        let optional = |v: Option<f64>| v.map_or(Cell::Absent, number);
        [
            number(self.initial_mass),
            number(self.fill_height),
            number(self.effective_orifice_size),
            number(self.orifice_area),
            number(self.tan_phi),
            number(self.redirection_factor),
            number(self.wall_stress_ratio),
            number(self.converging_friction_number),
            number(self.initial_flow_rate),
            number(self.beverloo_flow_rate),
            number(self.beverloo_prefactor),
            number(self.hagen_flow_rate),
            number(self.inviscid_flow_rate),
            optional(self.tall_column_flow_rate),
            optional(self.tall_column_head_slope),
            number(self.discharge_time),
            number(self.residual_mass),
            Cell::Flag(self.arrested),
            Cell::Name(self.outcome.into()),
            optional(self.end_flow_rate),
            optional(self.load_energy_share),
            optional(self.peak_flow_rate),
            optional(self.startup_time),
            Cell::Name(self.flow_regime),
            optional(self.hopper_critical_angle),
            optional(self.stagnant_zone_mass),
            Cell::Name(self.method.into()),
            Cell::Count(self.evaluations as u64),
        ]
    }

    /// The summary of a solved discharge.
    pub fn new(discharge: &Discharge) -> Self {
        let model: &Model = discharge.model();
        let coefficients = model.stresses.coefficients;
        let outcome = discharge.outcome();
        let loaded = model.load_pressure > 0.0;
        let residual = discharge.residual_mass();
        Self {
            initial_mass: model.initial_silo_mass(),
            fill_height: model.fill_height,
            effective_orifice_size: model.orifice.effective_size,
            orifice_area: model.orifice.area,
            tan_phi: coefficients.tan_phi,
            redirection_factor: coefficients.redirection_factor,
            wall_stress_ratio: coefficients.wall_stress_ratio,
            converging_friction_number: model.converging_friction_number(),
            initial_flow_rate: model.flow_rate(model.initial_flowing_mass()),
            beverloo_flow_rate: model.beverloo_flow_rate(),
            beverloo_prefactor: model.beverloo_prefactor(),
            hagen_flow_rate: model.hagen_flow_rate(),
            inviscid_flow_rate: model.inviscid_flow_rate(model.initial_height),
            tall_column_flow_rate: model.tall_column_flow_rate(model.initial_height),
            tall_column_head_slope: model.tall_column_head_slope(),
            discharge_time: discharge.discharge_time(),
            residual_mass: discharge.residual_mass(),
            arrested: outcome.is_arrested(),
            outcome,
            end_flow_rate: loaded.then(|| model.silo_flow_rate(residual)),
            load_energy_share: loaded.then(|| load_energy_share(model, residual)),
            peak_flow_rate: discharge.peak_flow_rate(),
            startup_time: discharge.startup_time(),
            flow_regime: model.flow_regime().map_or("flat_base", |r| r.name()),
            hopper_critical_angle: model.hopper.map(|h| h.mass_flow_limit()),
            stagnant_zone_mass: model.stagnant_zone_mass(),
            method: discharge.method(),
            evaluations: discharge.evaluations().system_calls(),
        }
    }
}

/// The load's share of the work done on the grains between M0 and `end` (kg) (docs/model.md
/// §19): per kilogram discharged the load gives P_t/rho_b and gravity g (z + z_h), linear in M,
/// so its mean is that of the two ends.
fn load_energy_share(model: &Model, end: f64) -> f64 {
    let start = PowerBudget::at(model, model.initial_silo_mass());
    let last = PowerBudget::at(model, end);
    let load = start.load_power_per_flow_rate;
    let gravity = 0.5 * (start.gravity_power_per_flow_rate + last.gravity_power_per_flow_rate);
    load / (load + gravity)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scene;

    #[test]
    fn field_list_matches_the_serialised_summary() {
        let mut scene = Scene::paper();
        scene.balance.inertia = true;
        scene.solver.tolerance = 1e-6;
        // Under a load, so that its fields are written too.
        scene.load = Some(Box::new(crate::AppliedPressure::new(100.0)));
        let discharge = Discharge::solve_with(&scene.resolve().unwrap(), scene.solver).unwrap();
        let value = serde_json::to_value(Summary::new(&discharge)).unwrap();
        let keys: Vec<&str> = value
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        // Every field but a hopper's (a hopper takes no inertia, no load: below).
        let flat: Vec<&str> = Summary::FIELDS
            .into_iter()
            .filter(|f| !["hopper_critical_angle", "stagnant_zone_mass"].contains(f))
            .collect();
        assert_eq!(keys, flat);
        let mut hopper = Scene::paper();
        hopper.balance.head_reach = Some(1.5);
        hopper.hopper = Some(crate::hopper::HopperSpec {
            half_angle: 20.0,
            effective_friction_angle: Some(40.0),
            ..crate::hopper::HopperSpec::flat()
        });
        let discharge = Discharge::solve_with(&hopper.resolve().unwrap(), hopper.solver).unwrap();
        let value = serde_json::to_value(Summary::new(&discharge)).unwrap();
        assert!(value["hopper_critical_angle"].as_f64().is_some());
        assert_eq!(value["flow_regime"], "funnel_flow");
    }

    #[test]
    fn cells_have_their_fields_kinds() {
        for inertia in [false, true] {
            let mut scene = Scene::paper();
            scene.balance.inertia = inertia;
            let discharge = Discharge::solve_with(&scene.resolve().unwrap(), scene.solver).unwrap();
            let cells = Summary::new(&discharge).cells();
            for ((field, kind), cell) in Summary::FIELDS.iter().zip(Summary::KINDS).zip(cells) {
                // Only numbers may be absent (the optional fields).
                let absent_number = kind == CellKind::Number && cell == Cell::Absent;
                assert!(
                    absent_number || cell.kind() == Some(kind),
                    "{field}: {cell:?}"
                );
            }
        }
    }

    #[test]
    fn cells_match_the_serialised_summary() {
        for inertia in [false, true] {
            let mut scene = Scene::paper();
            scene.balance.inertia = inertia;
            scene.solver.tolerance = 1e-6;
            let discharge = Discharge::solve_with(&scene.resolve().unwrap(), scene.solver).unwrap();
            let summary = Summary::new(&discharge);
            let value = serde_json::to_value(&summary).unwrap();
            for (field, cell) in Summary::FIELDS.iter().zip(summary.cells()) {
                let expected = value.get(*field);
                let matches = match cell {
                    Cell::Number(v) => expected.and_then(|e| e.as_f64()) == Some(v),
                    Cell::Flag(b) => expected.and_then(|e| e.as_bool()) == Some(b),
                    Cell::Name(n) => expected.and_then(|e| e.as_str()) == Some(n),
                    Cell::Count(c) => expected.and_then(|e| e.as_u64()) == Some(c),
                    Cell::Absent => expected.is_none(),
                };
                assert!(matches, "{field}: {cell:?} against {expected:?}");
            }
        }
    }
}
