//! What `run`, `discharge` and `curve` report, as replies: `/api/solve`, `/api/discharge` and
//! `/api/curve`.

use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, QueryRejection};
use axum::extract::{Query, State};
use axum::http::HeaderMap;
use serde::Deserialize;
use siloflow::core::{EndPoint, evenly_spaced};

use super::api::{DEFAULT_ROWS, MAX_ROWS, Pool, load, pooled, scene_text, solved, to_json};
use super::reply::{ApiError, Json};
use crate::args::TableFormat;
use crate::input;
use crate::reports::{self, RunReport};

/// `run`'s default shares of M0 (t50 and t95).
const FRACTIONS: [f64; 2] = [0.5, 0.95];

/// `?points=N`, the rows of a table reply.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Rows {
    points: Option<u64>,
}

pub(super) async fn solve(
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

pub(super) async fn discharge(
    State(pool): State<Pool>,
    headers: HeaderMap,
    rows: Result<Query<Rows>, QueryRejection>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json, ApiError> {
    table(pool, &headers, rows, body, discharge_rows).await
}

pub(super) async fn curve(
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
