//! A resolved scene: every law evaluated once, every field checked, plain numbers only (built by
//! [`crate::Scene::resolve`], `resolve.rs`).

use siloflow_dissipation::Friction;
use siloflow_pressure::SliceSolution;

use crate::Balance;
use crate::calibration::Domain;
use crate::friction_head::FrictionHead;
use crate::geometry::{ConvergingZone, Section};
use crate::hole::NominalHole;
use crate::hopper_flow::{HopperFlow, Regime};
use crate::hopper_stress::HopperStresses;
use crate::inertia::Inertia;
use crate::orifice::EffectiveOrifice;
use crate::reach_load::ReachLoad;
use crate::walls::WallShares;

/// The fill heights a scene may have (m): from well below a grain to far above any silo.
pub const FILL_HEIGHT_RANGE: (f64, f64) = (1e-12, 1e5);

/// The numbers the balance and the solvers need, in SI units. Heights and masses are those of
/// the flowing column; with a stagnant heap (docs/model.md §15) it stands on a false floor, and
/// the `silo_*` methods count the heap in.
#[derive(Debug, Clone)]
pub struct Model {
    /// The silo's cross-section (docs/model.md §1).
    pub section: Section,
    /// A_s (m^2): pi D_s^2/4, or W D.
    pub silo_area: f64,
    /// The converging zone above the orifice (docs/model.md §4).
    pub converging_zone: ConvergingZone,
    /// Each wall's share of the dissipation (docs/model.md §4).
    pub wall_shares: WallShares,
    /// d (m).
    pub grain_diameter: f64,
    /// rho_b (kg/m^3).
    pub bulk_density: f64,
    /// rho_p (kg/m^3), when given.
    pub particle_density: Option<f64>,
    /// g (m/s^2).
    pub gravity: f64,
    /// The effective orifice (docs/model.md §2).
    pub orifice: EffectiveOrifice,
    /// The orifice's nominal hole in the base (docs/model.md §2).
    pub hole: NominalHole,
    /// The stresses of the pressure law (docs/model.md §3).
    pub stresses: SliceSolution,
    /// The effective friction of the dissipation law (docs/model.md §4).
    pub friction: Friction,
    /// z(0) of the flowing column (m): the fill height, less the false floor V_h/A_s of a
    /// stagnant heap (§15).
    pub initial_height: f64,
    /// z(0) as the scene gives it (m).
    pub fill_height: f64,
    /// M_h = rho_b V_h, the stagnant heap (kg): 0 without one (§15).
    pub stagnant_mass: f64,
    /// The hopper below the vertical walls and the flow it carries (docs/model.md §24); heights
    /// are then the free surface's above the orifice's plane.
    pub hopper: Option<HopperFlow>,
    /// z_r = lambda h, the tallest flowing column whose head the orifice feels (m, docs/model.md
    /// §16): infinite without `balance.head_reach`.
    pub reach_height: f64,
    /// How a load reaches the orifice through the bounded head (docs/model.md §20), when both
    /// are given; the balance's load head is then that of the reach column, P_r(0)/(rho_b g).
    pub reach_load: Option<ReachLoad>,
    /// m_w, the mass of a free overweight moving with the column (kg); 0 without one.
    pub overweight_mass: f64,
    /// P_t, the load's whole surcharge (Pa, docs/model.md §5); `stresses.top_pressure` is the
    /// share of it the flowing column feels (§19), all of it unless `[load] transmission` says.
    pub load_pressure: f64,
    /// The inertial balance (docs/model.md §7), when `[balance] inertia = true`.
    pub inertia: Option<Inertia>,
    /// The energy balance in plain coefficients (docs/model.md §6).
    pub balance: Balance,
    /// Why the dissipation law's values are extrapolated, where they are (docs/model.md §18).
    pub extrapolation: Option<String>,
    /// The ranges of the runs the scene's `[calibration]` was fitted on, where it says
    /// (docs/model.md §22).
    pub calibration_domain: Option<Domain>,
}

impl Model {
    /// The part of the load's surcharge P_t the flowing column does not feel (Pa,
    /// docs/model.md §19): 0 under the paper's transmission, (1 - A_f/A_s) P_t over a footprint.
    pub fn load_off_footprint(&self) -> f64 {
        self.load_pressure - self.stresses.top_pressure
    }

    /// D(z), the head a unit of effective friction removes (docs/model.md §4), under the load
    /// head of the balance.
    pub fn friction_head(&self) -> FrictionHead {
        self.friction_head_under(self.balance.load_head)
    }

    /// D(z) under the load head `load_head` (m) on the flowing column's top (§4, §20).
    pub fn friction_head_under(&self, load_head: f64) -> FrictionHead {
        FrictionHead::new(
            &self.stresses,
            self.friction.alpha,
            &self.converging_zone,
            &self.wall_shares,
        )
        .under(load_head)
    }

    /// The largest mass a question about this model may name (kg): that of the tallest column a
    /// scene may hold, [`FILL_HEIGHT_RANGE`]'s upper end.
    pub fn largest_mass(&self) -> f64 {
        self.silo_mass(FILL_HEIGHT_RANGE.1)
    }

    /// M(0) = rho_b A_s z(0), the flowing column's mass when the orifice opens, without a stagnant
    /// heap (kg, §15; [`Self::initial_silo_mass`] includes it).
    pub fn initial_flowing_mass(&self) -> f64 {
        self.mass_at_height(self.initial_height)
    }

    /// The mass in the silo, heap included, when the flowing column is `height` tall (kg, §15).
    pub fn silo_mass(&self, height: f64) -> f64 {
        self.stagnant_mass + self.mass_at_height(height)
    }

    /// M(0), the mass in the silo when the orifice opens, heap included (kg).
    pub fn initial_silo_mass(&self) -> f64 {
        self.silo_mass(self.initial_height)
    }

    /// The flowing column's height when the silo holds `mass`, heap included (m); negative below
    /// the heap.
    pub fn height_of_silo_mass(&self, mass: f64) -> f64 {
        self.height_of_mass(mass - self.stagnant_mass)
    }

    /// The flowing column's height when the silo holds `mass`, heap included (m): 0 at and
    /// within the heap, where the stresses and the budget are those of an empty column (§15).
    pub fn column_height(&self, mass: f64) -> f64 {
        self.height_of_silo_mass(mass).max(0.0)
    }

    /// Q with `mass` in the silo, heap included (kg/s): Eq. (8) on the flowing column, 0 at and
    /// below the heap (§15).
    pub fn silo_flow_rate(&self, mass: f64) -> f64 {
        if self.stagnant_mass > 0.0 && mass <= self.stagnant_mass {
            0.0
        } else {
            self.flow_rate(mass - self.stagnant_mass)
        }
    }

    /// rho_b A_s (kg/m), the vertical section's mass per unit height (Eq. 2).
    pub fn mass_per_height(&self) -> f64 {
        self.bulk_density * self.silo_area
    }

    /// M = rho_b A_s z (kg), Eq. (2); rho_b V(z) above a hopper (docs/model.md §24).
    pub fn mass_at_height(&self, height: f64) -> f64 {
        match &self.hopper {
            Some(hopper) if height > 0.0 => {
                self.bulk_density * hopper.geometry.volume_below(height)
            }
            _ => self.mass_per_height() * height,
        }
    }

    /// z = M/(rho_b A_s) (m), Eq. (2); the inverse of rho_b V(z) above a hopper (§24).
    pub fn height_of_mass(&self, mass: f64) -> f64 {
        match &self.hopper {
            Some(hopper) if mass > 0.0 => {
                hopper.geometry.height_of_volume(mass / self.bulk_density)
            }
            _ => mass / self.mass_per_height(),
        }
    }

    /// (sigma_zz, sigma_rr) (Pa) at `depth` (m) below the free surface of a flowing column
    /// `height` (m) tall: Walters' slice stresses of §3 in the vertical section; within a hopper
    /// the mean vertical stress and the wall's normal stress of its slice solution (§24), from
    /// the vertical section's sigma_zz at the transition (or 0 where the surface stands lower).
    /// A hopper without `effective_friction_angle` is refused by field.
    pub fn stresses_at(
        &self,
        height: f64,
        depth: f64,
    ) -> Result<(f64, f64), siloflow_check::FieldError> {
        let Some(hopper) = &self.hopper else {
            return Ok((self.stresses.sigma_zz(depth), self.stresses.sigma_rr(depth)));
        };
        let transition = hopper.geometry.height();
        let above = height - transition;
        if depth < above {
            return Ok((self.stresses.sigma_zz(depth), self.stresses.sigma_rr(depth)));
        }
        let law = HopperStresses::new(hopper, self.stresses.unit_weight)?;
        let (top, top_stress) = if above > 0.0 {
            (transition, self.stresses.sigma_zz(above))
        } else {
            (height, 0.0)
        };
        let sigma_v = law.vertical_stress(height - depth, top, top_stress);
        Ok((sigma_v, law.wall_stress(sigma_v)))
    }

    /// A hopper's stagnant zone when the orifice opens (docs/model.md §24): the grains under the
    /// channel's surface, rising at cot(theta_n) from the orifice's edge, and above the walls;
    /// `None` without a hopper or for a hole whose heap has no shape here (§15).
    pub fn stagnant_zone(&self) -> Option<crate::stagnant_zone::Zone> {
        let hopper = self.hopper?;
        crate::stagnant_zone::zone(&hopper, self.hole.outline, self.fill_height)
    }

    /// A hopper's regime (§24): its boundary's, a funnel flow whose zone is no deeper than a
    /// grain layer aside (a mass flow); `None` without a hopper.
    pub fn flow_regime(&self) -> Option<Regime> {
        let hopper = self.hopper?;
        Some(crate::stagnant_zone::regime(
            &hopper,
            self.stagnant_zone(),
            self.grain_diameter,
        ))
    }

    /// The stagnant zone's mass (kg, §24): rho_b times its volume in a funnel flow by the
    /// channel, 0 in mass flow (a truncated hopper's flat ring aside); `None` without a hopper,
    /// for a hole whose heap has no shape here, or where Jenike's boundary alone makes the flow a
    /// funnel (walls steeper than the channel: a zone not sized).
    pub fn stagnant_zone_mass(&self) -> Option<f64> {
        let hopper = self.hopper?;
        let zone = self.stagnant_zone()?;
        let regime = crate::stagnant_zone::regime(&hopper, Some(zone), self.grain_diameter);
        match (regime, hopper.beyond_channel()) {
            (Regime::FunnelFlow, false) => None,
            (Regime::MassFlow, true) => Some(0.0),
            _ => Some(self.bulk_density * zone.volume),
        }
    }

    /// Refuses, naming `hopper.half_angle`, what gives the vertical walls' stresses or energy
    /// budget (`what`: a curve's mean wall stress, the budget), which a hopper's section does
    /// not have (docs/model.md §24).
    pub fn vertical_walls_only(&self, what: &str) -> Result<(), siloflow_check::FieldError> {
        match &self.hopper {
            None => Ok(()),
            Some(hopper) => Err(siloflow_check::FieldError::not_allowed(
                "hopper.half_angle",
                siloflow_check::number(hopper.geometry.half_angle),
                &format!(
                    "90 (a flat base) for {what}, whose columns are a vertical section's \
                     (docs/model.md §24): run and discharge solve a hopper, pressure gives its \
                     stresses"
                ),
            )),
        }
    }

    /// rho_b A(z) (kg/m), the mass per unit height at height `height` (m): rho_b A_s, or the
    /// hopper's section below its transition (§24).
    pub fn mass_per_height_at(&self, height: f64) -> f64 {
        match &self.hopper {
            Some(hopper) => self.bulk_density * hopper.geometry.area_at(height),
            None => self.mass_per_height(),
        }
    }

    /// Q(M), the quasi-static flow rate with mass `mass` in the flowing column (kg/s), Eq. (8)
    /// at the height the orifice feels (§16), under the load that reaches it (§20).
    pub fn flow_rate(&self, mass: f64) -> f64 {
        let z = self.height_of_mass(mass);
        self.balance
            .flow_rate_at(self.head_height(z), self.driving_head(z))
    }

    /// beta at flowing-column height `height` (m): the paper's at min(z, z_r) (§6, §16), under
    /// the load head P_r(z - z_r)/(rho_b g) above a reach a load passes (§20).
    pub fn driving_head(&self, height: f64) -> f64 {
        match self.reach_load_above(height) {
            Some(load_head) => self.balance.head_under(self.reach_height, load_head),
            None => self.balance.head(self.head_height(height)),
        }
    }

    /// d beta/dz at flowing-column height `height` (dimensionless): 0 above an unloaded reach,
    /// the load's dP_r/dz d beta/dp/(rho_b g) above a loaded one (§20).
    pub fn driving_head_slope(&self, height: f64) -> f64 {
        match (&self.reach_load, height > self.reach_height) {
            (_, false) => self.balance.head_slope(height),
            (None, true) => 0.0,
            (Some(load), true) => {
                let above = height - self.reach_height;
                load.pressure_slope(above) / self.stresses.unit_weight
                    * self.balance.load_factor(self.reach_height)
            }
        }
    }

    /// P_r(z - z_r)/(rho_b g), the load head on the reach column when the flowing column is
    /// `height` tall above the reach (m, §20); `None` at or below it, or without a passed load.
    pub fn reach_load_above(&self, height: f64) -> Option<f64> {
        let load = self.reach_load.as_ref()?;
        (height > self.reach_height)
            .then(|| load.pressure(height - self.reach_height) / self.stresses.unit_weight)
    }

    /// The load head the flowing column's balance feels at height `height` (m): the balance's,
    /// or above a loaded reach P_r(z - z_r)/(rho_b g) (§20).
    pub fn load_head_at(&self, height: f64) -> f64 {
        self.reach_load_above(height)
            .unwrap_or(self.balance.load_head)
    }

    /// min(z, z_r), the height of the column whose head drives the orifice when the flowing
    /// column is `height` tall (m, docs/model.md §16): `height` itself without a reach.
    pub fn head_height(&self, height: f64) -> f64 {
        height.min(self.reach_height)
    }

    /// Whether the head saturates below the fill: z_r < z0 (docs/model.md §16).
    pub fn reach_bounds_head(&self) -> bool {
        self.reach_height < self.initial_height
    }

    /// This model with the flowing column filled only to z_r (when the reach bounds the head):
    /// the part of the discharge below the reach, which is the paper's (§16).
    pub fn below_reach(&self) -> Self {
        let mut below = self.clone();
        below.initial_height = self.head_height(self.initial_height);
        below
    }

    /// q = mu alpha A_2/A_s (2 mu alpha (1 - h/D_s) in a cylinder, docs/model.md §6): the silo
    /// empties if q < 1.
    pub fn converging_friction_number(&self) -> f64 {
        1.0 - self.balance.one_minus_q
    }
}
