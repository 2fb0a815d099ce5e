//! `[material] preset`: the preset's values written into every field the scene leaves out, and
//! its closure where the scene gives no `[dissipation]` (docs/model.md §17). Explicit fields win.

use std::ops::Range;

use serde::Deserialize;
use siloflow_check::FieldError;
use strum::VariantNames;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::material_preset::{
    FRICTION_TO_WALL_YIELD, HEAD_REACH, MaterialPreset, MaterialProperties, WallSurface,
};
use crate::scene_schema::{explain_in_scene, syntax_error};
use crate::{Scene, SceneError, locate};

/// The scene of `text` with its preset's values filled in; `None` when it names no preset (or
/// does not parse, which the plain reader reports).
pub fn scene_with_preset(text: &str) -> Option<Result<Scene, SceneError>> {
    let document = DeTable::parse(text).ok()?;
    let material = document.get_ref().get("material")?.get_ref().as_table()?;
    let preset = material.get("preset");
    let surface = material.get("wall_surface");
    let filled = match (preset, surface) {
        (None, None) => return None,
        (None, Some(surface)) => Err(located(
            text,
            "`material.wall_surface` is given only with `material.preset`: without a preset, \
             write pressure.wall_friction",
            surface.span(),
        )),
        (Some(preset), surface) => {
            let span = preset.span();
            named::<MaterialPreset>(text, "material.preset", preset).and_then(|preset| {
                let surface = surface
                    .map(|s| named::<WallSurface>(text, "material.wall_surface", s))
                    .transpose()?;
                fill(document.get_ref(), preset, surface, span.start)
                    .map_err(|error| in_text(text, error))
            })
        }
    };
    Some(filled.and_then(|addition| with_addition(text, &addition)))
}

/// A value of `field` that must be one of `T`'s names.
fn named<T: std::str::FromStr + VariantNames>(
    text: &str,
    field: &str,
    value: &Spanned<DeValue<'_>>,
) -> Result<T, SceneError> {
    let expected = T::VARIANTS
        .iter()
        .map(|name| format!("`{name}`"))
        .collect::<Vec<_>>()
        .join(", ");
    match value.get_ref().as_str() {
        Some(name) => name.parse().map_err(|_| {
            let message = format!("unknown variant `{name}`, expected one of {expected}");
            syntax_error(
                explain_in_scene(text, &message, Some(value.span().start)),
                text,
            )
        }),
        None => Err(located(
            text,
            &format!("`{field}` is a name, one of {expected}"),
            value.span(),
        )),
    }
}

/// A message located at `span` of `text`, naming its field.
fn located(text: &str, message: &str, span: Range<usize>) -> SceneError {
    let mut explained = explain_in_scene(text, message, Some(span.start));
    explained.message = message.to_owned();
    syntax_error(explained, text)
}

/// A field error located where its field (or the nearest table) is written in `text`.
fn in_text(text: &str, error: FieldError) -> SceneError {
    let location = locate(text, &error.field);
    SceneError::Field { error, location }
}

/// The preset's fields as TOML text, every one the scene leaves out (with its offset in `text`).
struct Addition {
    toml: String,
    at: usize,
}

/// The wall friction of `preset` on walls of `surface` (EN 1991-4 Table 4.1's category, §17), or
/// the refusal of a surface for a preset whose wall friction is the paper's DEM value.
fn preset_wall_friction(
    preset: MaterialPreset,
    surface: Option<WallSurface>,
) -> Result<f64, FieldError> {
    preset
        .properties()
        .wall_friction
        .on(surface)
        .ok_or_else(|| {
            FieldError::not_allowed(
                "material.wall_surface",
                format!(
                    "\"{}\"",
                    <&str>::from(surface.unwrap_or(WallSurface::Smooth))
                ),
                &format!(
                    "absent for preset \"{}\", whose wall friction is the paper's DEM value: give \
                 pressure.wall_friction instead",
                    preset.name()
                ),
            )
        })
}

/// t_max, the roughest walls' tan(phi) at Walters' `tan_delta`: the walls' of friction
/// `wall_friction`, or the plates' of `plate_friction` where a box's are rougher (§4, §17).
fn roughest_wall_yield(
    tan_delta: f64,
    wall_friction: f64,
    plate_friction: Option<f64>,
) -> Result<f64, FieldError> {
    let internal = siloflow_pressure::InternalFriction::new(tan_delta);
    let plates = plate_friction.map_or(0.0, |mu| internal.wall_yield_tan_phi(mu));
    let tan_phi = internal.wall_yield_tan_phi(wall_friction).max(plates);
    if !(tan_phi.is_finite() && tan_phi > 0.0) {
        return Err(FieldError::new(
            "pressure.wall_friction",
            wall_friction,
            "> 0 with tan_delta > 0 where material.preset sets the closure: its alpha is \
             1/(c_o tan(phi)) (docs/model.md §17); or give [dissipation]",
        ));
    }
    Ok(tan_phi)
}

/// What `preset` adds to `document` (docs/model.md §17).
fn fill(
    document: &DeTable<'_>,
    preset: MaterialPreset,
    surface: Option<WallSurface>,
    at: usize,
) -> Result<Addition, FieldError> {
    let properties = preset.properties();
    let wall_friction = preset_wall_friction(preset, surface)?;
    let table = |name: &str| {
        document
            .get(name)
            .and_then(|value| value.get_ref().as_table())
    };
    let given = |name: &str, key: &str| table(name).and_then(|t| t.get(key)).is_some();
    let number = |name: &str, key: &str| table(name).and_then(|t| t.get(key)).and_then(as_number);
    let mut toml = String::new();
    let mut section = |name: &str, pairs: &[(&str, String)]| {
        let missing: Vec<_> = pairs.iter().filter(|(key, _)| !given(name, key)).collect();
        if !missing.is_empty() {
            toml.push_str(&format!("[{name}]\n"));
            for (key, value) in missing {
                toml.push_str(&format!("{key} = {value}\n"));
            }
        }
    };
    let MaterialProperties {
        bulk_density,
        grain_diameter,
        particle_density,
        tan_delta,
        k,
        ..
    } = properties;
    if grain_diameter.is_none() && !given("material", "grain_diameter") {
        return Err(FieldError::missing(
            "material.grain_diameter",
            &format!(
                "given (m): the preset \"{}\" does not fix a grain size (docs/model.md §17)",
                preset.name()
            ),
        ));
    }
    let mut material = vec![("bulk_density", float(bulk_density))];
    material.extend(grain_diameter.map(|d| ("grain_diameter", float(d))));
    material.extend(particle_density.map(|rho| ("particle_density", float(rho))));
    section("material", &material);
    let pressure_type = (table("pressure").is_none()).then(|| ("type", "\"walters\"".to_owned()));
    let mut pressure: Vec<_> = pressure_type.into_iter().collect();
    pressure.push(("tan_delta", float(tan_delta)));
    pressure.push(("wall_friction", float(wall_friction)));
    section("pressure", &pressure);
    if table("orifice").is_some() {
        section("orifice", &[("k", float(k))]);
    }
    if table("dissipation").is_none() {
        let tan_phi = roughest_wall_yield(
            number("pressure", "tan_delta").unwrap_or(tan_delta),
            number("pressure", "wall_friction").unwrap_or(wall_friction),
            number("silo", "plate_friction"),
        )?;
        let grain = number("material", "grain_diameter").or(grain_diameter);
        let k = number("orifice", "k").unwrap_or(k);
        let c_o = funnel_factor(table("orifice"), table("silo"), grain, k);
        section(
            "dissipation",
            &[
                ("type", "\"quasi_static\"".to_owned()),
                ("mu", float(FRICTION_TO_WALL_YIELD * tan_phi)),
                ("alpha", float(1.0 / (c_o * tan_phi))),
            ],
        );
        let mut balance = vec![("converging_zone", "\"orifice\"".to_owned())];
        let inertial = table("balance")
            .and_then(|t| t.get("inertia"))
            .and_then(|v| v.get_ref().as_bool())
            .unwrap_or(false);
        if table("load").is_none() && !inertial {
            balance.push(("head_reach", float(HEAD_REACH)));
        }
        section("balance", &balance);
    }
    Ok(Addition { toml, at })
}

/// c_o = P_f h/(2 A_o) of the orifice (docs/model.md §4): 2 for a circle or a square, 1 for a
/// slot across the depth, 1 + h/l_e for a shorter slot (2 where its sizes are not numbers: the
/// orifice is then refused when the scene is resolved).
fn funnel_factor(
    orifice: Option<&DeTable<'_>>,
    silo: Option<&DeTable<'_>>,
    grain: Option<f64>,
    k: f64,
) -> f64 {
    let Some(orifice) = orifice else { return 2.0 };
    if orifice.get("type").and_then(|t| t.get_ref().as_str()) != Some("slot") {
        return 2.0;
    }
    let width = orifice.get("width").and_then(as_number);
    let length = orifice.get("length").and_then(as_number);
    let depth = silo.and_then(|s| s.get("depth")).and_then(as_number);
    match (length, width, grain) {
        (None, _, _) => 1.0,
        (Some(length), _, _) if Some(length) == depth => 1.0,
        (Some(length), Some(width), Some(grain)) => {
            let h = crate::orifice::less_boundary_layer(width, k, grain);
            let l = crate::orifice::less_boundary_layer(length, k, grain);
            if h > 0.0 && l > 0.0 && (h / l).is_finite() {
                1.0 + h / l
            } else {
                2.0
            }
        }
        _ => 2.0,
    }
}

/// A TOML float or integer as f64.
fn as_number(value: &Spanned<DeValue<'_>>) -> Option<f64> {
    match value.get_ref() {
        DeValue::Float(x) => x.as_str().replace('_', "").parse().ok(),
        DeValue::Integer(n) if n.radix() == 10 => n.as_str().replace('_', "").parse().ok(),
        _ => None,
    }
}

/// `x` as a TOML float that reads back to the same f64.
fn float(x: f64) -> String {
    format!("{x:?}")
}

/// The scene of `text` with `addition`'s fields, each located at the preset, and without the
/// preset's own keys.
fn with_addition(text: &str, addition: &Addition) -> Result<Scene, SceneError> {
    let extra = DeTable::parse(&addition.toml).map_err(|e| SceneError::Syntax {
        message: format!("material.preset: its values do not form TOML ({e})"),
        location: None,
        field: Some("material.preset".to_owned()),
    })?;
    let mut document = DeTable::parse(text).map_err(|e| SceneError::Syntax {
        message: e.to_string(),
        location: None,
        field: None,
    })?;
    let at = addition.at..addition.at;
    let root = document.get_mut();
    if let Some(DeValue::Table(material)) = root.get_mut("material").map(Spanned::get_mut) {
        material.remove("preset");
        material.remove("wall_surface");
    }
    for (name, values) in extra.into_inner() {
        let DeValue::Table(values) = values.into_inner() else {
            continue;
        };
        let name = name.into_inner();
        let relocated = values
            .into_iter()
            .map(|(key, value)| {
                (
                    Spanned::new(at.clone(), key.into_inner()),
                    Spanned::new(at.clone(), value.into_inner()),
                )
            })
            .collect::<Vec<_>>();
        match root.get_mut(name.as_ref()).map(Spanned::get_mut) {
            Some(DeValue::Table(table)) => table.extend(relocated),
            _ => {
                let table: DeTable<'_> = relocated.into_iter().collect();
                root.insert(
                    Spanned::new(at.clone(), name),
                    Spanned::new(at.clone(), DeValue::Table(table)),
                );
            }
        }
    }
    Scene::deserialize(toml::de::Deserializer::from(document)).map_err(|error| {
        let start = error.span().map(|span| span.start);
        syntax_error(
            explain_in_scene(text, error.message().trim_end(), start),
            text,
        )
    })
}
