//! `siloflow sweep` and `siloflow merge`: parameter grids in parallel, split across machines.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use indicatif::{ParallelProgressIterator, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde_json::{Map, Value};
use siloflow::core::Summary;
use siloflow::core::sweep::{Grid, Variation, shard};

use crate::args::TableFormat;
use crate::failure::Failure;
use crate::{files, input};

/// Options of a sweep.
pub struct Options {
    pub scene: Option<PathBuf>,
    pub vary: Vec<String>,
    pub out: PathBuf,
    pub format: TableFormat,
    pub shard: Option<String>,
}

fn bad(error: impl std::fmt::Display) -> Failure {
    Failure::BadInput(error.to_string())
}

/// One row: grid index and size, the varied inputs, every summary field, and an error if the
/// scene at that point cannot be solved.
fn row(grid: &Grid, index: usize) -> Map<String, Value> {
    let mut row = Map::new();
    row.insert("grid_index".into(), Value::from(index));
    row.insert("grid_size".into(), Value::from(grid.len()));
    for (variation, value) in grid.variations().iter().zip(grid.point(index)) {
        row.insert(variation.field.clone(), Value::from(value));
    }
    match grid.run(index) {
        Ok(summary) => {
            if let Ok(Value::Object(fields)) = serde_json::to_value(summary) {
                row.extend(fields);
            }
            row.insert("error".into(), Value::from(""));
        }
        Err(message) => {
            row.insert("error".into(), Value::from(message));
        }
    }
    row
}

/// The CSV columns of a sweep.
fn columns(grid: &Grid) -> Vec<String> {
    let mut columns = vec!["grid_index".to_owned(), "grid_size".to_owned()];
    columns.extend(grid.variations().iter().map(|v| v.field.clone()));
    columns.extend(Summary::FIELDS.iter().map(|f| (*f).to_owned()));
    columns.push("error".to_owned());
    columns
}

fn cell(value: Option<&Value>) -> String {
    match value {
        None | Some(Value::Null) => String::new(),
        Some(Value::String(s)) => s.clone(),
        Some(other) => other.to_string(),
    }
}

fn csv_bytes(columns: &[String], rows: &[Map<String, Value>]) -> Result<Vec<u8>, Failure> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let fail = |e: csv::Error| Failure::Internal(format!("cannot write CSV: {e}"));
    writer.write_record(columns).map_err(fail)?;
    for row in rows {
        writer
            .write_record(columns.iter().map(|c| cell(row.get(c))))
            .map_err(fail)?;
    }
    writer
        .into_inner()
        .map_err(|e| Failure::Internal(format!("cannot write CSV: {e}")))
}

/// Run a sweep and write its rows to `options.out` atomically.
pub fn run(options: &Options) -> Result<(), Failure> {
    let (scene, _) = input::load_scene(options.scene.as_deref())?;
    let variations = options
        .vary
        .iter()
        .map(|v| v.parse::<Variation>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(bad)?;
    if variations.is_empty() {
        return Err(Failure::BadInput(
            "--vary: give at least one FIELD=SPEC".into(),
        ));
    }
    let grid = Grid::new(&scene, variations).map_err(bad)?;
    let range = match &options.shard {
        Some(spec) => shard(grid.len(), spec).map_err(bad)?,
        None => 0..grid.len(),
    };
    let progress = ProgressBar::new(range.len() as u64);
    if std::io::stderr().is_terminal() {
        progress.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} scenes, {eta} left")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
    } else {
        progress.set_draw_target(ProgressDrawTarget::hidden());
    }
    let rows: Vec<Map<String, Value>> = range
        .into_par_iter()
        .progress_with(progress)
        .map(|i| row(&grid, i))
        .collect();
    let bytes = match options.format {
        TableFormat::Csv => csv_bytes(&columns(&grid), &rows)?,
        TableFormat::Json => {
            serde_json::to_vec_pretty(&rows).map_err(|e| Failure::Internal(e.to_string()))?
        }
    };
    files::write_atomically(&options.out, &bytes)
}

/// Join shard outputs (CSV) back in grid order into `out`, refusing overlaps, gaps and
/// mismatched columns.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let mut header: Option<csv::StringRecord> = None;
    let mut rows: BTreeMap<usize, csv::StringRecord> = BTreeMap::new();
    let mut size: Option<usize> = None;
    for path in inputs {
        let mut reader =
            csv::Reader::from_path(path).map_err(|e| bad(format!("{}: {e}", path.display())))?;
        let this = reader
            .headers()
            .map_err(|e| bad(format!("{}: {e}", path.display())))?
            .clone();
        if this.get(0) != Some("grid_index") || this.get(1) != Some("grid_size") {
            return Err(bad(format!(
                "{}: not a sweep output (its first columns are not grid_index,grid_size)",
                path.display()
            )));
        }
        match &header {
            None => header = Some(this),
            Some(h) if *h != this => {
                return Err(bad(format!(
                    "{}: its columns differ from those of {}",
                    path.display(),
                    inputs[0].display()
                )));
            }
            Some(_) => {}
        }
        for (line, record) in reader.records().enumerate() {
            let record = record.map_err(|e| bad(format!("{}: {e}", path.display())))?;
            let number = |i: usize| -> Result<usize, Failure> {
                record.get(i).and_then(|v| v.parse().ok()).ok_or_else(|| {
                    bad(format!(
                        "{}: row {}: bad grid_index or grid_size",
                        path.display(),
                        line + 2
                    ))
                })
            };
            let (index, this_size) = (number(0)?, number(1)?);
            if *size.get_or_insert(this_size) != this_size {
                return Err(bad(format!(
                    "{}: row {}: grid_size {this_size} differs from {}",
                    path.display(),
                    line + 2,
                    size.unwrap_or(0)
                )));
            }
            if rows.insert(index, record).is_some() {
                return Err(bad(format!(
                    "{}: grid_index {index} appears twice: the inputs overlap",
                    path.display()
                )));
            }
        }
    }
    let (Some(header), Some(size)) = (header, size) else {
        return Err(bad("no rows to merge"));
    };
    if let Some(missing) = (0..size).find(|i| !rows.contains_key(i)) {
        return Err(bad(format!(
            "grid_index {missing} of 0..{size} is missing: a shard is absent (gap)"
        )));
    }
    if rows.len() != size {
        return Err(bad(format!("{} rows for a grid of {size}", rows.len())));
    }
    let mut writer = csv::Writer::from_writer(Vec::new());
    let fail = |e: csv::Error| Failure::Internal(format!("cannot write CSV: {e}"));
    writer.write_record(&header).map_err(fail)?;
    for record in rows.values() {
        writer.write_record(record).map_err(fail)?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| Failure::Internal(format!("cannot write CSV: {e}")))?;
    files::write_atomically(out, &bytes)
}
