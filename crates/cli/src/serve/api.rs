//! The routes. POST a scene (its TOML, or its tables as JSON with `Content-Type:
//! application/json`) and get what the command's `--format json` prints:
//!
//! - `/api/solve`: `siloflow run`'s object (the summary, the times to half and 95 % of M0, the
//!   warnings, the bands of a calibrated scene);
//! - `/api/discharge?points=N`: `siloflow discharge --points N`'s rows, t from 0 to the end;
//! - `/api/curve?points=N`: `siloflow curve --points N`'s rows, M from M0 to the end;
//! - `/api/fields`: the scene's numeric fields (dotted), each with its SI unit and value, for the
//!   page's form;
//! - `/api/validate`: `{"scene": TOML or tables, "dem": a LIGGGHTS run's text (or "data": a
//!   time,mass CSV), "name": optional}`, and `siloflow validate --format json`'s array back;
//! - `/api/figure?name=FIGURE`: `{"scenes": [TOML, ...], "labels": [...]}` (or one scene's TOML),
//!   and `siloflow plot --figure FIGURE`'s SVG back.
//!
//! `GET /` is the page (`page.html`, embedded: it needs no other resource), `GET /api/default`
//! the default scene's TOML and `GET /api/choices` the names each named field takes (the laws and
//! shapes registered, the material presets).
//!
//! Errors are JSON (`reply::ErrorBody`). The work of a request runs on a bounded pool of
//! [`SOLVERS`] threads, each reply within [`REPLY_TIME`].

use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, QueryRejection};
use axum::extract::{DefaultBodyLimit, Query, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::Html;
use axum::routing::{get, post};
use serde::{Deserialize, Serialize};
use siloflow::core::fields::field_unit;
use siloflow::core::{DEFAULT_SCENE, Discharge, EndPoint, Model, Scene, evenly_spaced};
use tokio::sync::Semaphore;

use super::SOLVERS;
use super::reply::{ApiError, Json, Svg};
use crate::args::{Figure, TableFormat};
use crate::figures;
use crate::input::{self, MAX_SCENE_BYTES};
use crate::reports::{self, RunReport};
use siloflow::fit::validate::{MeasuredRun, validated};

/// The largest request body (bytes): a scene file's limit.
pub const MAX_BODY_BYTES: usize = MAX_SCENE_BYTES as usize;

/// The largest body of `/api/validate` (bytes): a scene and a LIGGGHTS run's series.
pub const MAX_RUN_BODY_BYTES: usize = 32 << 20;

/// The most rows a table reply holds.
pub const MAX_ROWS: u64 = 100_000;

/// The rows of a table reply unless `points` says otherwise.
pub const DEFAULT_ROWS: u64 = 200;

/// The longest a request waits for its reply, queueing included.
pub const REPLY_TIME: Duration = Duration::from_secs(20);

/// `run`'s default shares of M0 (t50 and t95).
const FRACTIONS: [f64; 2] = [0.5, 0.95];

/// The solves allowed to run at once, shared by the routes.
#[derive(Clone)]
struct Pool(Arc<Semaphore>);

/// The routes, their body limit and their pool.
pub fn router() -> Router {
    Router::new()
        .route("/", get(Html(include_str!("page.html"))))
        .route("/api/default", get(DEFAULT_SCENE))
        .route("/api/choices", get(choices))
        .route("/api/fields", post(fields))
        .route("/api/solve", post(solve))
        .route("/api/discharge", post(discharge))
        .route("/api/curve", post(curve))
        .route("/api/figure", post(figure))
        .route(
            "/api/validate",
            post(validate).layer(DefaultBodyLimit::max(MAX_RUN_BODY_BYTES)),
        )
        .fallback(not_found)
        .layer(DefaultBodyLimit::max(MAX_BODY_BYTES))
        .with_state(Pool(Arc::new(Semaphore::new(SOLVERS))))
}

async fn not_found() -> ApiError {
    ApiError::plain(
        StatusCode::NOT_FOUND,
        "not_found",
        "no such route: POST a scene to /api/solve, /api/discharge, /api/curve or /api/fields, \
         a scene and a run to /api/validate; GET / for the page"
            .into(),
    )
}

/// The names each named field of a scene takes, by dotted field: the registered laws and shapes,
/// the silo's sections, the material presets and wall surfaces.
async fn choices() -> Result<Json, ApiError> {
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

async fn fields(headers: HeaderMap, body: Result<Bytes, BytesRejection>) -> Result<Json, ApiError> {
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

async fn validate(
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

/// `?name=FIGURE`, a figure of `siloflow plot --figure`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FigureName {
    name: String,
}

/// `/api/figure`'s JSON body: the scenes drawn together and their legend labels.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Drawing {
    scenes: Vec<String>,
    #[serde(default)]
    labels: Vec<String>,
}

/// The most scenes one figure draws.
const MAX_FIGURE_SCENES: usize = 8;

async fn figure(
    State(pool): State<Pool>,
    headers: HeaderMap,
    name: Result<Query<FigureName>, QueryRejection>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Svg, ApiError> {
    use clap::ValueEnum;
    let Query(FigureName { name }) =
        name.map_err(|e| ApiError::bad_input(format!("the query: {e} (it takes name=FIGURE)")))?;
    let figure = Figure::from_str(&name, false).map_err(|_| {
        let names: Vec<String> = Figure::value_variants()
            .iter()
            .filter_map(|f| f.to_possible_value().map(|v| v.get_name().to_owned()))
            .collect();
        ApiError::bad_input(format!(
            "name = {name}: no such figure; the figures are {}",
            names.join(", ")
        ))
    })?;
    let json = is_json(&headers);
    let body = body.map_err(|e| body_error(&e, MAX_BODY_BYTES))?;
    let drawing = if json {
        serde_json::from_slice::<Drawing>(&body).map_err(|e| {
            ApiError::bad_input(format!(
                "the request's JSON: {e} (it takes {{\"scenes\": [TOML, ...], \"labels\": [...]}})"
            ))
        })?
    } else {
        let text = String::from_utf8(body.to_vec())
            .map_err(|e| ApiError::bad_input(format!("the scene is not UTF-8 text: {e}")))?;
        Drawing {
            scenes: vec![text],
            labels: Vec::new(),
        }
    };
    if drawing.scenes.is_empty() || drawing.scenes.len() > MAX_FIGURE_SCENES {
        return Err(ApiError::bad_input(format!(
            "{} scenes: a figure draws 1 to {MAX_FIGURE_SCENES}",
            drawing.scenes.len()
        )));
    }
    figures::check_labels(&drawing.labels, drawing.scenes.len())?;
    let drawn = pooled(pool, move || {
        let mut drawn = Vec::new();
        for (i, text) in drawing.scenes.iter().enumerate() {
            let (scene, model) = load(text)?;
            let label = drawing
                .labels
                .get(i)
                .cloned()
                .unwrap_or_else(|| format!("scene {}", i + 1));
            drawn.push(figures::Drawn {
                label,
                model,
                scene,
            });
        }
        Ok(Json(figures::svg(figure, &drawn)?.into_bytes()))
    })
    .await?;
    Ok(Svg(drawn.0))
}

/// `?points=N`, the rows of a table reply.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Rows {
    points: Option<u64>,
}

async fn solve(
    State(pool): State<Pool>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json, ApiError> {
    let text = scene_text(&headers, body)?;
    pooled(pool, move || {
        let (scene, model) = load(&text)?;
        let discharge = solved(&scene, &model)?;
        let report = RunReport::new(&scene, &discharge, &FRACTIONS);
        to_json(&report.json()?)
    })
    .await
}

async fn discharge(
    State(pool): State<Pool>,
    headers: HeaderMap,
    rows: Result<Query<Rows>, QueryRejection>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json, ApiError> {
    table(pool, &headers, rows, body, discharge_rows).await
}

async fn curve(
    State(pool): State<Pool>,
    headers: HeaderMap,
    rows: Result<Query<Rows>, QueryRejection>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json, ApiError> {
    table(pool, &headers, rows, body, curve_rows).await
}

/// A table reply: `write` the rows of the scene in the body, as many as the query asks, on the
/// pool.
async fn table(
    pool: Pool,
    headers: &HeaderMap,
    rows: Result<Query<Rows>, QueryRejection>,
    body: Result<Bytes, BytesRejection>,
    write: fn(&str, usize, &mut Vec<u8>) -> Result<(), ApiError>,
) -> Result<Json, ApiError> {
    let count = row_count(rows)?;
    let text = scene_text(headers, body)?;
    pooled(pool, move || {
        let mut out = Vec::new();
        write(&text, count, &mut out)?;
        Ok(Json(out))
    })
    .await
}

/// `discharge --points count`'s rows, t from 0 to the end.
fn discharge_rows(text: &str, count: usize, out: &mut Vec<u8>) -> Result<(), ApiError> {
    // The bands solve the perturbed scenes by the scene's own solver table, as the rows.
    let (scene, model) = load(text)?;
    let discharge = solved(&scene, &model)?;
    let times = evenly_spaced(0.0, discharge.discharge_time(), count);
    Ok(reports::write_discharge(
        out,
        &scene,
        &discharge,
        &times,
        TableFormat::Json,
    )?)
}

/// `curve --points count`'s rows, M from M0 to the end.
fn curve_rows(text: &str, count: usize, out: &mut Vec<u8>) -> Result<(), ApiError> {
    let (scene, model) = load(text)?;
    input::vertical_walls_only(&model, "/api/curve (its stress columns)")?;
    let end = model.silo_mass(EndPoint::of(&model).height);
    let masses = evenly_spaced(model.initial_silo_mass(), end, count);
    Ok(reports::write_curve(
        out,
        &scene,
        &model,
        &masses,
        TableFormat::Json,
    )?)
}

/// The rows asked for, in [1, MAX_ROWS].
fn row_count(rows: Result<Query<Rows>, QueryRejection>) -> Result<usize, ApiError> {
    let Query(rows) = rows.map_err(|e| {
        ApiError::bad_input(format!(
            "the query: {e} (it takes points=N, N in [1, {MAX_ROWS}])"
        ))
    })?;
    let count = rows.points.unwrap_or(DEFAULT_ROWS);
    if !(1..=MAX_ROWS).contains(&count) {
        return Err(ApiError::bad_input(format!(
            "points = {count} is out of range: it must be in [1, {MAX_ROWS}] (rows)"
        )));
    }
    usize::try_from(count).map_err(|_| ApiError::bad_input(format!("points = {count}")))
}

/// The scene's TOML: the body as it is, or its JSON tables written as TOML.
fn scene_text(
    headers: &HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<String, ApiError> {
    let body = body.map_err(|e| body_error(&e, MAX_BODY_BYTES))?;
    if is_json(headers) {
        let tables: serde_json::Value = serde_json::from_slice(&body)
            .map_err(|e| ApiError::bad_input(format!("the scene's JSON: {e}")))?;
        toml::to_string(&tables).map_err(|e| {
            ApiError::bad_input(format!("the scene's JSON is not a scene's tables: {e}"))
        })
    } else {
        String::from_utf8(body.to_vec())
            .map_err(|e| ApiError::bad_input(format!("the scene is not UTF-8 text: {e}")))
    }
}

/// Whether the body says it is JSON.
fn is_json(headers: &HeaderMap) -> bool {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"))
}

/// A body that could not be read: too large (413) or cut (400).
fn body_error(error: &BytesRejection, limit: usize) -> ApiError {
    let status = error.status();
    let kind = if status == StatusCode::PAYLOAD_TOO_LARGE {
        "too_large"
    } else {
        "bad_input"
    };
    ApiError::plain(
        status,
        kind,
        format!("the request's body: {error} (at most {limit} bytes)"),
    )
}

/// The scene of `text`, resolved; its errors with their field, value and place.
fn load(text: &str) -> Result<(Scene, Model), ApiError> {
    Scene::load(text).map_err(|e| ApiError::scene(&e))
}

/// The discharge by the scene's own solver table.
fn solved(scene: &Scene, model: &Model) -> Result<Discharge, ApiError> {
    let options = input::solver_options(scene, None, None)?;
    Ok(Discharge::solve_with(model, options)
        .map_err(|e| crate::failure::Failure::from_solve(e, options.method))?)
}

fn to_json(value: &serde_json::Value) -> Result<Json, ApiError> {
    serde_json::to_vec_pretty(value)
        .map(Json)
        .map_err(|e| crate::failure::Failure::Internal(format!("cannot write JSON: {e}")).into())
}

/// `work` on the pool: it waits for one of the [`SOLVERS`] permits and runs on a blocking
/// thread, the whole within [`REPLY_TIME`] (a reply that would take longer is `busy`, 503).
async fn pooled(
    pool: Pool,
    work: impl FnOnce() -> Result<Json, ApiError> + Send + 'static,
) -> Result<Json, ApiError> {
    let busy = || {
        ApiError::plain(
            StatusCode::SERVICE_UNAVAILABLE,
            "busy",
            format!(
                "no reply within {} s: the server is busy, try again",
                REPLY_TIME.as_secs()
            ),
        )
    };
    let run = async move {
        let permit = pool.0.acquire_owned().await.map_err(|_| busy())?;
        let done = tokio::task::spawn_blocking(move || {
            let reply = work();
            drop(permit);
            reply
        })
        .await;
        done.unwrap_or_else(|e| {
            Err(crate::failure::Failure::Internal(format!("the solve failed: {e}")).into())
        })
    };
    tokio::time::timeout(REPLY_TIME, run)
        .await
        .unwrap_or_else(|_| Err(busy()))
}
