//! Scene -> Model: every field checked against its physical range, the laws evaluated once
//! (docs/model.md §1-§4). The data flow one way: a [`Scene`] knows nothing of its resolution.

use siloflow_check::{self as check, FieldError};
use siloflow_dissipation::Friction;
use siloflow_pressure::{SectionAverage, SliceCoefficients, SliceSolution};

use crate::discharge::Plan;
use crate::friction_head::FrictionHead;
use crate::geometry::{ConvergingZone, ConvergingZoneKind, Section};
use crate::hopper_flow::HopperFlow;
use crate::inertia::Inertia;
use crate::reach_load::ReachLoad;
use crate::rheology::RateDependence;
use crate::walls::WallShares;
use crate::{Balance, EffectiveOrifice, Model, Scene, SceneError, SolveError, heap, locate};

impl Scene {
    /// Check every field against its physical range and reduce the scene to plain numbers.
    pub fn resolve(&self) -> Result<Model, FieldError> {
        let grains = Grains::of(self)?;
        let fill_height = fill(self, &grains)?;
        let Grains {
            section,
            grain_diameter,
            bulk_density,
            gravity,
            particle_density,
        } = grains;
        let scene = self;
        let (orifice, coefficients, wall_shares) =
            effective_orifice(scene, grain_diameter, &section)?;
        let hopper = hopper_flow(scene)?;
        let friction = scene
            .dissipation
            .friction()
            .and_then(Friction::checked)
            .map_err(|e| e.within("dissipation"))?;
        check_solver_and_balance(scene)?;
        if let Some(calibration) = &scene.calibration {
            calibration
                .checked(|field| scene.field_value(field).ok().flatten().is_some())
                .map_err(|e| e.within("calibration"))?;
        }
        let silo_area = section.area();
        let (load_pressure, transmitted, overweight_mass) = applied_load(scene, &section, gravity)?;
        let stresses = SliceSolution {
            coefficients,
            hydraulic_diameter: section.hydraulic_diameter(),
            unit_weight: bulk_density * gravity,
            // The surcharge the flowing column feels (docs/model.md §19): P_t, or its footprint's.
            top_pressure: transmitted * load_pressure,
        };
        let converging_zone = match scene.balance.converging_zone {
            ConvergingZoneKind::Silo => section
                .converging_zone(orifice.effective_size, orifice.effective_length)
                .on_walls(wall_shares.band_share),
            ConvergingZoneKind::Orifice => ConvergingZone::funnel(orifice.funnel_factor),
        };
        let (initial_height, stagnant_mass) =
            stagnant_heap(scene, &section, hopper.as_ref(), fill_height, bulk_density)?;
        let reach_height = reach_height(scene, orifice.effective_size)?;
        // Under the bounded head a slot's exit is two-dimensional, its effective density
        // sqrt(2/c_o) r (docs/model.md §16); the paper's balance keeps r for every shape.
        let exit = if reach_height.is_finite() {
            EffectiveOrifice {
                density_ratio: orifice.exit_density_ratio(),
                ..orifice
            }
        } else {
            orifice
        };
        let mut balance = Balance::new(
            gravity,
            bulk_density,
            &exit,
            &stresses,
            &friction,
            &converging_zone,
            &wall_shares,
        );
        // A hopper's convergence speeds the flow by F^e, F = tan(theta_n)/tan(theta_f) (§24).
        if let Some(hopper) = &hopper {
            balance.flow_scale *= hopper.flow_factor();
        }
        let reach_load = reach_load(scene, &stresses, &friction, reach_height)?;
        if let Some(load) = &reach_load {
            // The reach column's top pressure P_r(0) is the load head below the reach (§20).
            balance.load_head = load.pressure(0.0) / (bulk_density * gravity);
        }
        if let Some(hopper) = &hopper {
            check_hopper_scene(scene, hopper, reach_height, &friction)?;
        }
        if friction.rheology.is_some() {
            let particle_density = particle_density.ok_or_else(|| {
                FieldError::missing(
                    "material.particle_density",
                    "given (kg/m^3): a rate-dependent dissipation law (mu_i) needs it for the inertial number",
                )
            })?;
            balance.rate_dependence = Some(RateDependence::new(
                friction.clone(),
                stresses,
                FrictionHead::new(&stresses, friction.alpha, &converging_zone, &wall_shares),
                grain_diameter,
                particle_density,
                bulk_density * silo_area,
                balance.flow_scale,
            ));
        }
        Ok(Model {
            section,
            silo_area,
            converging_zone,
            wall_shares,
            grain_diameter,
            bulk_density,
            particle_density,
            gravity,
            orifice,
            hole: scene.orifice.hole(&section),
            stresses,
            friction,
            initial_height,
            fill_height,
            stagnant_mass,
            hopper,
            reach_height,
            reach_load,
            overweight_mass,
            load_pressure,
            inertia: scene
                .balance
                .inertia
                .then(|| Inertia::new(scene.balance.kinetic_energy.unwrap_or_default())),
            balance,
            extrapolation: scene.dissipation.extrapolation(),
            calibration_domain: scene.calibration.as_ref().and_then(|c| c.domain.clone()),
        })
    }

    /// Parse and resolve TOML text, and check that `[solver] method` applies to the scene; a
    /// range error carries the location of its field in `text`.
    pub fn load(text: &str) -> Result<(Self, Model), SceneError> {
        let scene = Self::from_toml(text)?;
        let located = |error: FieldError| SceneError::Field {
            location: locate(text, &error.field),
            error,
        };
        let model = scene.resolve().map_err(located)?;
        if let Err(SolveError::MethodNotApplicable { method, reason }) =
            Plan::resolve(scene.solver.method, &model)
        {
            return Err(located(FieldError::not_allowed(
                "solver.method",
                format!("\"{method}\""),
                &format!("a method that applies to this scene: {reason}"),
            )));
        }
        Ok((scene, model))
    }
}

impl Scene {
    /// Parse TOML text and check every field as [`Scene::load`] does, a hopper's against its
    /// silo and orifice but the discharge on the flat base of the same silo (the models do not
    /// yet carry the balance into a hopper, docs/model.md §24): the scene of a DEM deck.
    pub fn load_for_deck(text: &str) -> Result<Self, SceneError> {
        let scene = Self::from_toml(text)?;
        let located = |error: FieldError| SceneError::Field {
            location: locate(text, &error.field),
            error,
        };
        scene.hopper().map_err(located)?;
        let flat = Self {
            hopper: None,
            ..scene.clone()
        };
        flat.resolve().map_err(located)?;
        Ok(scene)
    }
}

/// The scene's orifice with Beverloo's k of the dissipation law, where the law sets one (the
/// friction law, docs/model.md §18); `None` otherwise.
fn orifice_with_law_k(scene: &Scene) -> Option<Box<dyn crate::Orifice>> {
    scene.dissipation.boundary_correction().map(|k| {
        let mut orifice = dyn_clone::clone_box(&*scene.orifice);
        orifice.set_numeric("k", k);
        orifice
    })
}

/// The law's slice coefficients for the walls of `section` and the walls' shares of the
/// dissipation: on a rectangle whose plates have their own friction, the means of the plates'
/// and the other walls' coefficients weighted by their shares of the perimeter (docs/model.md
/// §3), and each wall charged at its own shear (§4).
fn wall_coefficients(
    scene: &Scene,
    section: &Section,
) -> Result<(SliceCoefficients, WallShares), FieldError> {
    // Walters' stresses are averaged across a plane section in a slab periodic across its depth,
    // over a circle where the walls are alike (docs/model.md §3).
    let average = if section.is_periodic() {
        SectionAverage::PLANE
    } else {
        SectionAverage::CIRCLE
    };
    let walls = scene
        .pressure
        .coefficients_over(average)
        .map_err(|e| e.within("pressure"))?;
    let Some(plate_friction) = scene.silo.plate_friction else {
        return Ok((walls, WallShares::alike(walls.wall_stress_ratio)));
    };
    let plates = scene
        .pressure
        .coefficients_on_wall(plate_friction)
        .map_err(|e| e.within("pressure"))?;
    // Each pair of walls averaged between the plane and the circle by the other pair's share of
    // the shear: frictionless plates leave the slab between mirror planes (§3).
    let (walls, plates) = match WallShares::shear_shares(&plates, &walls) {
        None => (walls, plates),
        Some((s_plates, s_walls)) => (
            scene
                .pressure
                .coefficients_over(SectionAverage {
                    circle_weight: s_plates,
                })
                .map_err(|e| e.within("pressure"))?,
            scene
                .pressure
                .coefficients_on_wall_over(
                    plate_friction,
                    SectionAverage {
                        circle_weight: s_walls,
                    },
                )
                .map_err(|e| e.within("pressure"))?,
        ),
    };
    let share = section.plate_share();
    let mean = |plate: f64, wall: f64| share.mul_add(plate - wall, wall);
    let coefficients = SliceCoefficients {
        redirection_factor: mean(plates.redirection_factor, walls.redirection_factor),
        wall_stress_ratio: mean(plates.wall_stress_ratio, walls.wall_stress_ratio),
        tan_phi: mean(plates.tan_phi, walls.tan_phi),
    };
    let shares = WallShares::of_plates(&plates, &walls, share, &coefficients);
    Ok((coefficients, shares))
}

/// The silo's and the grains' numbers, checked.
struct Grains {
    section: Section,
    grain_diameter: f64,
    bulk_density: f64,
    gravity: f64,
    particle_density: Option<f64>,
}

impl Grains {
    fn of(scene: &Scene) -> Result<Self, FieldError> {
        let section = scene.silo.section()?;
        let material = &scene.material;
        let grain_diameter = check::in_range(
            "material.grain_diameter",
            material.grain_diameter,
            1e-9,
            10.0,
            "m",
        )?;
        let bulk_density = check::in_range(
            "material.bulk_density",
            material.bulk_density,
            1e-3,
            1e5,
            "kg/m^3",
        )?;
        let span = section.narrowest_span();
        if grain_diameter >= span {
            return Err(FieldError::new(
                "material.grain_diameter",
                grain_diameter,
                &format!(
                    "< {} = {span} (m): a grain must fit in the silo",
                    section.narrowest_span_name()
                ),
            ));
        }
        let gravity = check::in_range("material.gravity", material.gravity, 1e-6, 1e4, "m/s^2")?;
        let particle_density = match material.particle_density {
            None => None,
            Some(rho) => {
                let rho = check::in_range("material.particle_density", rho, 1e-3, 1e5, "kg/m^3")?;
                if rho < bulk_density {
                    return Err(FieldError::new(
                        "material.particle_density",
                        rho,
                        &format!(">= material.bulk_density = {bulk_density} (kg/m^3)"),
                    ));
                }
                Some(rho)
            }
        };
        Ok(Self {
            section,
            grain_diameter,
            bulk_density,
            gravity,
            particle_density,
        })
    }
}

/// The scene's orifice as the balance sees it, with the wall coefficients and shares it depends
/// on: the friction law's k replaces the orifice's (docs/model.md §18; the orifice is cloned only
/// then), and a slot across the depth loses a boundary layer at plates of their own friction in
/// proportion to their shear share (§2).
fn effective_orifice(
    scene: &Scene,
    grain_diameter: f64,
    section: &Section,
) -> Result<(EffectiveOrifice, SliceCoefficients, WallShares), FieldError> {
    let with_law_k = orifice_with_law_k(scene);
    let scene_orifice: &dyn crate::Orifice = with_law_k.as_deref().unwrap_or(&*scene.orifice);
    let orifice = scene_orifice
        .effective(grain_diameter, section)
        .map_err(|e| e.within("orifice"))?;
    let (coefficients, wall_shares) = wall_coefficients(scene, section)?;
    let orifice = if wall_shares.plate_share == 1.0 {
        orifice
    } else {
        scene_orifice
            .effective_between_plates(grain_diameter, section, wall_shares.plate_share)
            .map_err(|e| e.within("orifice"))?
    };
    Ok((orifice, coefficients, wall_shares))
}

/// The `[solver]` table's ranges, and a kinetic energy asked of the quasi-static balance refused
/// (docs/model.md §7).
fn check_solver_and_balance(scene: &Scene) -> Result<(), FieldError> {
    scene.solver.checked().map_err(|e| e.within("solver"))?;
    if let (Some(energy), false) = (scene.balance.kinetic_energy, scene.balance.inertia) {
        return Err(FieldError::not_allowed(
            "balance.kinetic_energy",
            format!("\"{}\"", energy.name()),
            "given only with inertia = true: the quasi-static balance (Eq. 8) carries no \
             kinetic energy (docs/model.md §7)",
        ));
    }
    Ok(())
}

/// The load's top pressure P_t (Pa), the share of it that reaches the flowing column
/// (docs/model.md §19) and the mass that moves with the grains (kg): 0, 1 and 0 without a load.
fn applied_load(
    scene: &Scene,
    section: &Section,
    gravity: f64,
) -> Result<(f64, f64, f64), FieldError> {
    let silo_area = section.area();
    Ok(match &scene.load {
        None => (0.0, 1.0, 0.0),
        Some(load) => (
            load.top_pressure(silo_area, gravity)
                .map_err(|e| e.within("load"))?,
            load.transmission()
                .share(scene.orifice.hole(section).area, silo_area),
            load.moving_mass(),
        ),
    })
}

/// The flowing column's initial height (m) and the stagnant heap's mass (kg) for the fill
/// `fill_height` (m) (docs/model.md §15; in a hopper §24): the whole fill and 0 without
/// `material.tan_repose`.
fn stagnant_heap(
    scene: &Scene,
    section: &Section,
    hopper: Option<&HopperFlow>,
    fill_height: f64,
    bulk_density: f64,
) -> Result<(f64, f64), FieldError> {
    let Some(slope) = scene.material.tan_repose else {
        return Ok((fill_height, 0.0));
    };
    let field = "material.tan_repose";
    let slope = check::non_negative_at_most(field, slope, 10.0, "tan(theta_r), dimensionless")?;
    if slope == 0.0 {
        return Ok((fill_height, 0.0));
    }
    let outline = scene.orifice.hole(section).outline;
    let split = match hopper {
        None => heap::split(section, outline, slope, fill_height),
        Some(hopper) => heap::split_in_hopper(&hopper.geometry, outline, slope, fill_height),
    };
    let split = split.ok_or_else(|| {
        FieldError::not_allowed(
            field,
            siloflow_check::number(slope),
            "absent or 0 unless the orifice is a circle in a cylinder or a slot across a box's \
             depth: the stagnant heap has no closed form for other shapes (docs/model.md §15)",
        )
    })?;
    let height = match hopper {
        None => split.flowing / section.area(),
        // The flowing column stands on a false floor of the heap's volume in the hopper (§24).
        Some(hopper) => hopper.geometry.height_of_volume(split.flowing),
    };
    Ok((height, bulk_density * split.stagnant))
}

/// The scene's hopper with its flow (docs/model.md §24), `None` without one or at 90 degrees.
fn hopper_flow(scene: &Scene) -> Result<Option<HopperFlow>, FieldError> {
    let (Some(spec), Some(geometry)) = (&scene.hopper, scene.hopper()?) else {
        return Ok(None);
    };
    HopperFlow::new(geometry, spec, scene.pressure.wall_friction()).map(Some)
}

/// What a hopper's discharge is derived for (docs/model.md §24): the bounded head of §16 with a
/// constant friction, no load, no inertia; each refusal names its field.
fn check_hopper_scene(
    scene: &Scene,
    hopper: &HopperFlow,
    reach_height: f64,
    friction: &Friction,
) -> Result<(), FieldError> {
    let angle = check::number(hopper.geometry.half_angle);
    let refused = |allowed: &str| FieldError::not_allowed("hopper.half_angle", &angle, allowed);
    if reach_height.is_infinite() {
        return Err(refused(
            "90 (a flat base) without `balance.head_reach`: a hopper's discharge is derived for \
             the head bounded by a reach (docs/model.md §16, §24)",
        ));
    }
    if scene.load.is_some() {
        return Err(refused(
            "90 (a flat base) under a `[load]`: a forced discharge through a hopper is not \
             derived (docs/model.md §24)",
        ));
    }
    if friction.rheology.is_some() {
        return Err(refused(
            "90 (a flat base) with a rate-dependent dissipation (mu_i): a hopper's discharge is \
             derived for a constant friction (docs/model.md §24)",
        ));
    }
    Ok(())
}

/// z_r = lambda h (m) for `balance.head_reach` (or the friction law's) lambda and the orifice's
/// effective size `effective_size` (docs/model.md §16): infinite without it. Derived for the
/// quasi-static balance only; a load passes it as §20 says ([`reach_load`]).
fn reach_height(scene: &Scene, effective_size: f64) -> Result<f64, FieldError> {
    // The friction law's lambda replaces the scene's (docs/model.md §18).
    let (field, reach) = match (scene.dissipation.head_reach(), scene.balance.head_reach) {
        (Some(reach), _) => ("dissipation.reach_saturated", reach),
        (None, Some(reach)) => ("balance.head_reach", reach),
        (None, None) => return Ok(f64::INFINITY),
    };
    let reach = check::positive_at_most(field, reach, 1e4, "lambda, in effective orifice sizes h")?;
    let refused = |allowed| FieldError::not_allowed(field, check::number(reach), allowed);
    if scene.balance.inertia {
        return Err(refused(
            "absent with `balance.inertia = true`: the bounded head is derived for the \
             quasi-static balance only (docs/model.md §16)",
        ));
    }
    Ok(reach * effective_size.max(0.0))
}

/// How a load passes a bounded head (docs/model.md §20): `None` without a load or without a
/// reach; refused where either is given without the other's terms, and with mu(I), whose
/// inertial number is derived for the paper's load.
fn reach_load(
    scene: &Scene,
    stresses: &SliceSolution,
    friction: &Friction,
    reach_height: f64,
) -> Result<Option<ReachLoad>, FieldError> {
    let Some(load) = &scene.load else {
        return Ok(None);
    };
    let through = load.through_reach();
    if reach_height.is_infinite() {
        let given = [
            ("load.reach_reference_pressure", through.reference_pressure),
            ("load.reach_threshold_pressure", through.threshold_pressure),
            ("load.reach_unscreened_share", through.unscreened_share),
            ("load.reach_screening_factor", through.screening_factor),
        ];
        return match given.into_iter().find_map(|(f, v)| v.map(|v| (f, v))) {
            Some((field, value)) => Err(FieldError::not_allowed(
                field,
                check::number(value),
                "absent without `balance.head_reach`: it says how a load passes a bounded head \
                 (docs/model.md §20)",
            )),
            None => Ok(None),
        };
    }
    if friction.rheology.is_some() {
        return Err(FieldError::not_allowed(
            "balance.head_reach",
            check::number(scene.balance.head_reach.unwrap_or(f64::NAN)),
            "absent under a `[load]` with a rate-dependent dissipation (mu_i): the load through \
             a bounded head is derived for a constant friction (docs/model.md §20)",
        ));
    }
    let load = ReachLoad::new(
        through,
        stresses.top_pressure,
        stresses.decay_rate(),
        reach_height,
        stresses.unit_weight,
    )
    .map_err(|e| e.within("load"))?;
    Ok(Some(load))
}

/// z(0) (m), at least one grain deep.
fn fill(scene: &Scene, grains: &Grains) -> Result<f64, FieldError> {
    let (bulk_density, grain_diameter) = (grains.bulk_density, grains.grain_diameter);
    let mut initial_height = scene
        .silo
        .initial_height(bulk_density, grains.section.area())?;
    // A mass above a hopper fills its volume V(z) (docs/model.md §24), not a column of A_s.
    if let (Some(mass), Some(hopper)) = (scene.silo.initial_mass, scene.hopper()?) {
        initial_height = hopper.height_of_volume(mass / bulk_density);
    }
    if initial_height < grain_diameter {
        let (field, value) = match scene.silo.initial_mass {
            Some(mass) => ("silo.initial_mass", mass),
            None => ("silo.fill_height", initial_height),
        };
        return Err(FieldError::new(
            field,
            value,
            &format!(
                "a column at least one grain deep: fill height >= material.grain_diameter = \
             {grain_diameter} (m)"
            ),
        ));
    }
    Ok(initial_height)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DEFAULT_SCENE;

    #[test]
    fn embedded_default_scene_is_the_paper_scene() {
        let (scene, model) = Scene::load(DEFAULT_SCENE).unwrap();
        let paper = Scene::paper().resolve().unwrap();
        // Debug prints every number to round trip: equal texts, equal models.
        assert_eq!(format!("{model:?}"), format!("{paper:?}"));
        assert_eq!(scene.silo, Scene::paper().silo);
        assert_eq!(scene.material, Scene::paper().material);
    }

    #[test]
    fn unknown_fields_and_types_are_errors() {
        let text = DEFAULT_SCENE.replace("grain_diameter", "grain_diamter");
        let SceneError::Syntax {
            message, location, ..
        } = Scene::from_toml(&text).unwrap_err()
        else {
            panic!("expected a syntax error")
        };
        assert!(message.contains("grain_diamter"), "{message}");
        assert!(location.is_some());

        let text = DEFAULT_SCENE.replace("type = \"walters\"", "type = \"walter\"");
        let message = Scene::from_toml(&text).unwrap_err().to_string();
        assert!(message.contains("walters"), "{message}");
    }

    #[test]
    fn fill_must_be_given_exactly_once() {
        let both = DEFAULT_SCENE.replace(
            "fill_height = 0.30",
            "fill_height = 0.30\ninitial_mass = 0.3",
        );
        let error = Scene::load(&both).unwrap_err();
        assert!(error.to_string().contains("exactly one"), "{error}");
        let neither = DEFAULT_SCENE.replace("fill_height = 0.30", "");
        let error = Scene::load(&neither).unwrap_err();
        assert!(error.to_string().contains("exactly one"), "{error}");
    }

    #[test]
    fn range_errors_point_at_the_field() {
        let text = DEFAULT_SCENE.replace("diameter = 0.030", "diameter = -0.030");
        let error = Scene::load(&text).unwrap_err();
        let SceneError::Field {
            error: field,
            location,
        } = &error
        else {
            panic!("{error}")
        };
        assert_eq!(field.field, "silo.diameter");
        let line = text.lines().position(|l| l.contains("-0.030")).unwrap() + 1;
        assert_eq!(location.map(|l| l.line), Some(line));
    }

    #[test]
    fn initial_mass_gives_the_same_column() {
        let mass = 1475.0 * std::f64::consts::PI * 0.03f64.powi(2) / 4.0 * 0.3;
        let text = DEFAULT_SCENE.replace("fill_height = 0.30", &format!("initial_mass = {mass}"));
        let (_, model) = Scene::load(&text).unwrap();
        assert!((model.initial_height / 0.3 - 1.0).abs() < 4.0 * f64::EPSILON);
    }
}
