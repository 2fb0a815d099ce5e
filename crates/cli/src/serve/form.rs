//! What the page's form is built from: the names each named field takes, and a scene's numeric
//! fields with their units, values and ranges.

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::http::HeaderMap;
use serde::Serialize;
use siloflow::core::Scene;
use siloflow::core::fields::field_unit;

use super::api::{scene_text, to_json};
use super::reply::{ApiError, Json};

/// The names each named field of a scene takes, by dotted field: the registered laws and shapes,
/// the silo's sections, the material presets and wall surfaces.
pub(super) async fn choices() -> Result<Json, ApiError> {
    use siloflow::input::registered_names;
    use strum::VariantNames;
    let listed = serde_json::json!({
        "silo.type": ["cylinder", "rectangular"],
        "orifice.type": registered_names::<dyn siloflow::core::Orifice>("type"),
        "pressure.type": registered_names::<dyn siloflow::pressure::PressureLaw>("type"),
        "dissipation.type": registered_names::<dyn siloflow::dissipation::DissipationLaw>("type"),
        "load.type": registered_names::<dyn siloflow::core::Load>("type"),
        "material.preset": siloflow::core::material_preset::MaterialPreset::VARIANTS,
        "material.wall_surface": siloflow::core::material_preset::WallSurface::VARIANTS,
    });
    to_json(&listed)
}

/// One numeric field of a scene, for the page's form.
#[derive(Debug, Serialize)]
struct Field {
    /// Dotted, `orifice.diameter`.
    field: String,
    /// Its SI unit (`1` for a pure number).
    unit: Option<&'static str>,
    /// Its value; `None` for an optional field not given.
    value: Option<f64>,
    /// Its allowed range, as the scene's check states it (in this scene: a range may depend on
    /// other fields); `None` where no check names it alone.
    allowed: Option<String>,
}

/// The range the scene's own checks give `field`: the message of the check that refuses it a
/// value no range holds (NaN).
fn allowed_range(scene: &Scene, field: &str) -> Option<String> {
    let probed = scene.with_fields(&[field], &[f64::NAN]).ok()?;
    match probed.resolve() {
        Err(error) if error.field == field => Some(error.allowed),
        _ => None,
    }
}

pub(super) async fn fields(
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json, ApiError> {
    let text = scene_text(&headers, body)?;
    // The fields of the scene as written, its values unchecked (the solve checks them).
    let scene = Scene::from_toml(&text).map_err(|e| ApiError::scene(&e))?;
    let listed: Vec<Field> = scene
        .numeric_fields()
        .into_iter()
        .map(|field| Field {
            unit: field_unit(&field),
            value: scene.field_value(&field).ok().flatten(),
            allowed: allowed_range(&scene, &field),
            field,
        })
        .collect();
    serde_json::to_vec(&listed)
        .map(Json)
        .map_err(|e| crate::failure::Failure::Internal(format!("cannot write JSON: {e}")).into())
}
