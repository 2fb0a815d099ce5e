//! The row formats of a sweep, chosen by the output's extension: `.csv` (a header of field names,
//! then one line per point) and `.jsonl` (one JSON object per line). Both carry `grid_index`,
//! `grid_size`, the varied fields, every summary field ([`Summary::FIELDS`], SI units as in
//! [`Summary::UNITS`]) and `error` (empty when the point solved).

use std::path::Path;

use serde::ser::{SerializeMap, Serializer};
use siloflow::check::number;
use siloflow::core::sweep::PointError;
use siloflow::core::{Cell, Summary};

use crate::failure::Failure;

/// A sweep's row format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowFormat {
    /// Comma-separated values with a header line.
    Csv,
    /// JSON Lines: one object per row.
    JsonLines,
}

impl RowFormat {
    /// The format named by the extension of `path` (`.csv` or `.jsonl`; CSV for a device or a
    /// FIFO without one, such as `/dev/null`), or why there is none.
    pub fn of(path: &Path, flag: &str) -> Result<Self, Failure> {
        let meta = std::fs::metadata(path).ok();
        if meta.as_ref().is_some_and(std::fs::Metadata::is_dir) {
            return Err(Failure::BadInput(format!(
                "{}: cannot write the output: it is a folder",
                path.display()
            )));
        }
        let special = meta.is_some_and(|m| !m.is_file());
        match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => Ok(Self::Csv),
            Some("jsonl") => Ok(Self::JsonLines),
            None if special => Ok(Self::Csv),
            other => Err(Failure::BadInput(format!(
                "{flag} {}: the extension {} names no sweep format: use .csv or .jsonl",
                path.display(),
                other.map_or_else(|| "(none)".to_owned(), |e| format!("`.{e}`"))
            ))),
        }
    }
}

/// One computed grid point.
pub struct Row<'a> {
    /// Its index in the grid.
    pub index: u64,
    /// The number of grid points.
    pub size: u64,
    /// The values of the varied fields here, in the order of the grid's variations.
    pub varied: &'a [f64],
    /// The summary, or why there is none.
    pub result: &'a Result<Summary, PointError>,
}

/// The CSV header: `grid_index,grid_size`, the varied fields, the summary fields, `error`.
pub fn csv_header(varied: &[String]) -> Vec<String> {
    let mut columns = vec!["grid_index".to_owned(), "grid_size".to_owned()];
    columns.extend(varied.iter().cloned());
    columns.extend(Summary::FIELDS.iter().map(|f| (*f).to_owned()));
    columns.push("error".to_owned());
    columns
}

/// A cell as CSV text: numbers in their shortest exact form, an absent value empty.
fn cell_text(cell: Cell) -> String {
    match cell {
        Cell::Number(v) => number(v),
        Cell::Flag(b) => b.to_string(),
        Cell::Name(n) => n.to_owned(),
        Cell::Count(c) => c.to_string(),
        Cell::Absent => String::new(),
    }
}

/// Append `rows` as CSV lines (no header) to `out`.
pub fn csv_rows(rows: &[Row<'_>], out: &mut Vec<u8>) -> Result<(), Failure> {
    let fail = |e: csv::Error| Failure::Internal(format!("cannot format a CSV row: {e}"));
    let mut writer = csv::WriterBuilder::new()
        .buffer_capacity(1024)
        .from_writer(out);
    let mut record: Vec<String> = Vec::new();
    for row in rows {
        record.clear();
        record.push(row.index.to_string());
        record.push(row.size.to_string());
        record.extend(row.varied.iter().map(|v| number(*v)));
        match row.result {
            Ok(summary) => {
                record.extend(summary.cells().into_iter().map(cell_text));
                record.push(String::new());
            }
            Err(error) => {
                record.extend(Summary::FIELDS.iter().map(|_| String::new()));
                record.push(error.to_string());
            }
        }
        writer.write_record(&record).map_err(fail)?;
    }
    writer
        .flush()
        .map_err(|e| Failure::Internal(format!("cannot format a CSV row: {e}")))
}

/// Append `rows` as JSON lines to `out`, the varied fields named by `varied`: absent values are
/// left out, numbers are JSON numbers.
pub fn json_rows(varied: &[String], rows: &[Row<'_>], out: &mut Vec<u8>) -> Result<(), Failure> {
    let fail = |e: serde_json::Error| Failure::Internal(format!("cannot format a JSON row: {e}"));
    for row in rows {
        let mut serializer = serde_json::Serializer::new(&mut *out);
        let mut map = serializer.serialize_map(None).map_err(fail)?;
        map.serialize_entry("grid_index", &row.index)
            .map_err(fail)?;
        map.serialize_entry("grid_size", &row.size).map_err(fail)?;
        for (field, value) in varied.iter().zip(row.varied) {
            map.serialize_entry(field, &(value + 0.0)).map_err(fail)?;
        }
        match row.result {
            Ok(summary) => {
                for (field, cell) in Summary::FIELDS.iter().zip(summary.cells()) {
                    match cell {
                        Cell::Number(v) => map.serialize_entry(field, &v),
                        Cell::Flag(b) => map.serialize_entry(field, &b),
                        Cell::Name(n) => map.serialize_entry(field, n),
                        Cell::Count(c) => map.serialize_entry(field, &c),
                        Cell::Absent => Ok(()),
                    }
                    .map_err(fail)?;
                }
                map.serialize_entry("error", "").map_err(fail)?;
            }
            Err(error) => map
                .serialize_entry("error", &error.to_string())
                .map_err(fail)?,
        }
        map.end().map_err(fail)?;
        out.push(b'\n');
    }
    Ok(())
}
