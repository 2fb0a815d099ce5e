//! `/api/validate`: a scene against one measured run sent as text, as `siloflow validate` checks
//! a file.

use axum::body::Bytes;
use axum::extract::State;
use axum::extract::rejection::BytesRejection;
use serde::Deserialize;
use siloflow::fit::validate::{MeasuredRun, validated};

use super::api::{MAX_RUN_BODY_BYTES, Pool, body_error, load, pooled};
use super::reply::{ApiError, Json};

/// `/api/validate`'s body: a scene and one measured run.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Validation {
    /// The scene: its TOML, or its tables as JSON.
    scene: serde_json::Value,
    /// A LIGGGHTS run's series, as `siloflow validate --dem` reads it from a file.
    dem: Option<String>,
    /// A `time,mass` CSV table, as `siloflow validate --data` reads it.
    data: Option<String>,
    /// The run's name in the reply (its file's name); `run` by default.
    name: Option<String>,
}

pub(super) async fn validate(
    State(pool): State<Pool>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json, ApiError> {
    let body = body.map_err(|e| body_error(&e, MAX_RUN_BODY_BYTES))?;
    let asked: Validation = serde_json::from_slice(&body).map_err(|e| {
        ApiError::bad_input(format!(
            "the request's JSON: {e} (it takes {{\"scene\": TOML or tables, \"dem\": a \
             LIGGGHTS run's text or \"data\": a time,mass CSV, \"name\": optional}})"
        ))
    })?;
    let scene_text = match asked.scene {
        serde_json::Value::String(text) => text,
        tables => toml::to_string(&tables).map_err(|e| {
            ApiError::bad_input(format!("the scene's JSON is not a scene's tables: {e}"))
        })?,
    };
    pooled(pool, move || {
        let (scene, _) = load(&scene_text)?;
        let name = asked.name.unwrap_or_else(|| "run".to_owned());
        let path = std::path::Path::new(&name);
        let run = match (&asked.dem, &asked.data) {
            (Some(dem), None) => MeasuredRun::dem_text(path, dem, &scene),
            (None, Some(data)) => MeasuredRun::table_text(path, data, &scene),
            _ => {
                return Err(ApiError::bad_input(
                    "give one run: \"dem\" (a LIGGGHTS run's text) or \"data\" (a time,mass \
                     CSV)"
                        .into(),
                ));
            }
        }
        .map_err(|e| ApiError::bad_input(e.to_string()))?;
        let checked = validated(&run).map_err(|e| ApiError::bad_input(e.to_string()))?;
        serde_json::to_vec_pretty(&[checked])
            .map(Json)
            .map_err(|e| {
                crate::failure::Failure::Internal(format!("cannot write JSON: {e}")).into()
            })
    })
    .await
}
