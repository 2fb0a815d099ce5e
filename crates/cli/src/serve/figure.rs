//! `/api/figure`: a figure of `siloflow plot` as SVG, for one scene or several compared.

use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, QueryRejection};
use axum::extract::{Query, State};
use axum::http::HeaderMap;
use serde::Deserialize;

use super::api::{MAX_BODY_BYTES, Pool, body_error, is_json, load, pooled};
use super::reply::{ApiError, Json, Svg};
use crate::args::Figure;
use crate::figures;

/// `?name=FIGURE`, a figure of `siloflow plot --figure`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FigureName {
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

pub(super) async fn figure(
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
