//! The routes, the limits every request is held to, and what the routes share (reading a scene
//! from a body, solving it on the pool). POST a scene (its TOML, or its tables as JSON with `Content-Type:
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
use axum::extract::DefaultBodyLimit;
use axum::extract::rejection::BytesRejection;
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::Html;
use axum::routing::{get, post};
use siloflow::core::{DEFAULT_SCENE, Discharge, Model, Scene};
use tokio::sync::Semaphore;

use super::reply::{ApiError, Json};
use super::{SOLVERS, figure, form, results, validation};
use crate::input::{self, MAX_SCENE_BYTES};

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

/// The solves allowed to run at once, shared by the routes.
#[derive(Clone)]
pub(super) struct Pool(pub(super) Arc<Semaphore>);

/// The routes, their body limit and their pool.
pub fn router() -> Router {
    Router::new()
        .route("/", get(Html(include_str!("page.html"))))
        .route("/api/default", get(DEFAULT_SCENE))
        .route("/api/choices", get(form::choices))
        .route("/api/fields", post(form::fields))
        .route("/api/solve", post(results::solve))
        .route("/api/discharge", post(results::discharge))
        .route("/api/curve", post(results::curve))
        .route("/api/figure", post(figure::figure))
        .route(
            "/api/validate",
            post(validation::validate).layer(DefaultBodyLimit::max(MAX_RUN_BODY_BYTES)),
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

/// The scene's TOML: the body as it is, or its JSON tables written as TOML.
pub(super) fn scene_text(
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
pub(super) fn is_json(headers: &HeaderMap) -> bool {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"))
}

/// A body that could not be read: too large (413) or cut (400).
pub(super) fn body_error(error: &BytesRejection, limit: usize) -> ApiError {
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
pub(super) fn load(text: &str) -> Result<(Scene, Model), ApiError> {
    Scene::load(text).map_err(|e| ApiError::scene(&e))
}

/// The discharge by the scene's own solver table.
pub(super) fn solved(scene: &Scene, model: &Model) -> Result<Discharge, ApiError> {
    let options = input::solver_options(scene, None, None)?;
    Ok(Discharge::solve_with(model, options)
        .map_err(|e| crate::failure::Failure::from_solve(e, options.method))?)
}

pub(super) fn to_json(value: &serde_json::Value) -> Result<Json, ApiError> {
    serde_json::to_vec_pretty(value)
        .map(Json)
        .map_err(|e| crate::failure::Failure::Internal(format!("cannot write JSON: {e}")).into())
}

/// `work` on the pool: it waits for one of the [`SOLVERS`] permits and runs on a blocking
/// thread, the whole within [`REPLY_TIME`] (a reply that would take longer is `busy`, 503).
pub(super) async fn pooled(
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
