//! The lid of a forced discharge (docs/model.md §14): a rigid disc (or plate) of grains laid on
//! the settled free surface, loaded to the scene's top pressure before the orifice opens.
//!
//! The lid is a lattice of spheres of the grains' diameter, half a diameter apart (no grain
//! passes between them), moved by LIGGGHTS' `fix rigid` as one body that only translates along
//! z. An applied pressure is a lid of grain-sized atoms pushed by a constant force with its own
//! weight taken off, so that the free surface carries P_a A_s; an overweight is a free lid of
//! mass m_w under gravity alone. Either load is ramped up over [`RAMP_TIME`] and held for
//! [`HOLD_TIME`] on the closed base, then the orifice opens.

use siloflow_check::{self as check, FieldError};
use siloflow_core::{Model, Scene};

/// The time over which the lid's load rises from nothing to its value on the closed base (s).
pub const RAMP_TIME: f64 = 0.1;

/// The time the full load is held on the closed base before the orifice opens (s).
pub const HOLD_TIME: f64 = 0.1;

/// The load a forced deck's lid puts on the free surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lid {
    /// P_t (Pa): the scene's top pressure, m_w g/A_s for an overweight (docs/model.md §5).
    pub top_pressure: f64,
    /// F = P_t A_s (N), the lid's total push on the free surface.
    pub force: f64,
    /// m_w (kg) of a free overweight; `None` for an applied pressure (a pushed lid).
    pub overweight: Option<f64>,
}

impl Lid {
    /// The lid of `scene`'s `[load]` (resolved as `model`), or none without a load.
    pub fn of(scene: &Scene, model: &Model) -> Result<Option<Self>, FieldError> {
        let Some(load) = scene.load.as_deref() else {
            return Ok(None);
        };
        let area = model.section.area();
        let top_pressure = load
            .top_pressure(area, model.gravity)
            .map_err(|e| e.within("load"))?;
        if !(top_pressure > 0.0) {
            return Err(FieldError::new(
                "load",
                top_pressure,
                "a top pressure > 0 (Pa): a deck without a load is written without `[load]`",
            ));
        }
        let mass = load.moving_mass();
        Ok(Some(Self {
            top_pressure,
            force: top_pressure * area,
            overweight: (mass > 0.0).then_some(mass),
        }))
    }

    /// The lines that lay the lid on the settled column, before the settled restart is written:
    /// `lattice` points `d/2` apart, in a slab one spacing thick whose centres stand 1.1 d above
    /// the highest grain, inside the walls less a grain radius (`region`, from
    /// the deck's `Geometry::lid_region`); grain diameter `d` and density `density`.
    pub fn settle_lines(region: &str, d: f64, density: f64) -> String {
        let n = check::number;
        let spacing = d / 2.0;
        format!(
            "group           grains type 1\n\
             variable        ztop equal bound(grains,zmax)\n\
             variable        zlid equal ceil((${{ztop}}+{})/{s})*{s}\n\
             lattice         sc {s} origin 0.5 0.5 0.0\n\
             {region}\n\
             create_atoms    1 region lidslab units box\n\
             group           lid subtract all grains\n\
             set             group lid diameter {} density {}\n",
            n(1.1 * d),
            n(d),
            n(density),
            s = n(spacing),
        )
    }

    /// The discharge deck's press, on the closed base: the lid made one rigid body moving along
    /// z only, its atoms' mass (an overweight's m_w shared out; else `grain_mass`), the push
    /// ramped over [`RAMP_TIME`] and held for [`HOLD_TIME`], then the closed base removed.
    /// Steps of `time_step` (s) under `gravity` (m/s^2).
    pub fn press_lines(&self, grain_mass: f64, gravity: f64, time_step: f64) -> String {
        let n = check::number;
        let atom_mass = match self.overweight {
            Some(mass) => format!("{}/count(lid)", n(mass)),
            None => n(grain_mass),
        };
        let steps = |time: f64| (time / time_step).round().max(1.0) as u64;
        // The push per lid atom, z up: its weight given back, less the lid's share of F, so
        // that the lid bears on the grains with F whatever it weighs.
        format!(
            "neigh_modify    exclude group lid lid\n\
             variable        nlid equal count(lid)\n\
             variable        mlid equal {atom_mass}\n\
             set             group lid mass ${{mlid}}\n\
             variable        wlid equal ${{mlid}}*{g}\n\
             variable        fpush equal ramp(${{wlid}},${{wlid}}-{f}/${{nlid}})\n\
             fix             closed all mesh/surface/stress file closed_base.stl type 1\n\
             fix             floor all wall/gran model hertz tangential history mesh n_meshes 1 meshes closed\n\
             fix             integr grains nve/sphere\n\
             fix             push lid addforce 0.0 0.0 v_fpush\n\
             fix             piston lid rigid single force * off off on torque * off off off\n\
             thermo_style    custom step atoms f_closed[3]\nthermo          {ramp}\n\
             thermo_modify   lost ignore norm no\n\
             run             {ramp}\n\
             variable        fpush delete\n\
             variable        fpush equal ${{wlid}}-{f}/${{nlid}}\n\
             run             {hold}\n\
             unfix           floor\n\
             unfix           closed\n",
            g = n(gravity),
            f = n(self.force),
            ramp = steps(RAMP_TIME),
            hold = steps(HOLD_TIME),
        )
    }
}
