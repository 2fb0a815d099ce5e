//! The row formats of a sweep, chosen by the output's extension: `.csv` (a header of field names,
//! then one line per point), `.jsonl` (one JSON object per line) and `.parquet`
//! ([`super::parquet_rows`]). All carry `grid_index`,
//! `grid_size`, the varied fields, every summary field ([`Summary::FIELDS`], SI units as in
//! [`Summary::UNITS`]), `error` (empty when the point solved) and `sweep_id`, which names the
//! scene and grid the row belongs to ([`sweep_id`]) so that `merge` refuses shards of two sweeps.

use std::path::Path;

use siloflow::check::write_number;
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
    /// Apache Parquet: typed columns, units in the metadata.
    Parquet,
}

impl RowFormat {
    /// The format named by the extension of `path` (`.csv`, `.jsonl` or `.parquet`; CSV for a device or a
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
            Some("parquet") => Ok(Self::Parquet),
            None if special => Ok(Self::Csv),
            other => Err(Failure::BadInput(format!(
                "{flag} {}: the extension {} names no sweep format: use .csv, .jsonl or .parquet",
                path.display(),
                other.map_or_else(|| "(none)".to_owned(), |e| format!("`.{e}`"))
            ))),
        }
    }
}

/// The identity of a sweep: 16 hex digits of the 64-bit FNV-1a hash of `scene_text` (the base
/// scene as TOML) and `grid` (the variations, as parsed). Shards of one sweep share it; shards of
/// two scenes or grids differ in it (to one chance in 2^64).
pub fn sweep_id(scene_text: &str, grid: &str) -> String {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let hash = scene_text
        .bytes()
        .chain(std::iter::once(0))
        .chain(grid.bytes())
        .fold(OFFSET, |h, byte| (h ^ u64::from(byte)).wrapping_mul(PRIME));
    format!("{hash:016x}")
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
    /// The sweep's identity ([`sweep_id`]).
    pub sweep: &'a str,
}

/// The CSV header: `grid_index,grid_size`, the varied fields, the summary fields, `error`,
/// `sweep_id`.
pub fn csv_header(varied: &[String]) -> Vec<String> {
    let mut columns = vec!["grid_index".to_owned(), "grid_size".to_owned()];
    columns.extend(varied.iter().cloned());
    columns.extend(Summary::FIELDS.iter().map(|f| (*f).to_owned()));
    columns.push("error".to_owned());
    columns.push("sweep_id".to_owned());
    columns
}

/// Append `cell` as CSV text: a number in its shortest exact form, an absent value empty (names
/// and flags never need quoting).
fn write_cell(out: &mut Vec<u8>, cell: Cell) {
    match cell {
        Cell::Number(v) => write_number(out, v),
        Cell::Flag(b) => out.extend_from_slice(if b { b"true" } else { b"false" }),
        Cell::Name(n) => out.extend_from_slice(n.as_bytes()),
        Cell::Count(c) => out.extend_from_slice(itoa::Buffer::new().format(c).as_bytes()),
        Cell::Absent => {}
    }
}

/// Append `text` as one CSV field, quoted (RFC 4180) where it holds a comma, a quote or a line
/// break.
fn write_text_field(out: &mut Vec<u8>, text: &str) {
    if !text.contains([',', '"', '\n', '\r']) {
        out.extend_from_slice(text.as_bytes());
        return;
    }
    out.push(b'"');
    for byte in text.bytes() {
        if byte == b'"' {
            out.push(b'"');
        }
        out.push(byte);
    }
    out.push(b'"');
}

/// Append `rows` as CSV lines (no header) to `out`, written directly (no per-cell allocation:
/// formatting was most of a row's cost).
pub fn csv_rows(rows: &[Row<'_>], out: &mut Vec<u8>) {
    let mut integer = itoa::Buffer::new();
    for row in rows {
        out.extend_from_slice(integer.format(row.index).as_bytes());
        out.push(b',');
        out.extend_from_slice(integer.format(row.size).as_bytes());
        for value in row.varied {
            out.push(b',');
            write_number(out, *value);
        }
        match row.result {
            Ok(summary) => {
                for cell in summary.cells() {
                    out.push(b',');
                    write_cell(out, cell);
                }
                out.push(b',');
            }
            Err(error) => {
                out.extend(std::iter::repeat_n(b',', Summary::FIELDS.len() + 1));
                write_text_field(out, &error.to_string());
            }
        }
        out.push(b',');
        out.extend_from_slice(row.sweep.as_bytes());
        out.push(b'\n');
    }
}

/// `"key":`, escaped as JSON.
fn json_key(key: &str) -> Result<Vec<u8>, Failure> {
    let mut text = serde_json::to_vec(key)
        .map_err(|e| Failure::Internal(format!("cannot format a JSON key: {e}")))?;
    text.push(b':');
    Ok(text)
}

/// Append `value` as serde_json writes an f64: ryu's shortest digits, `null` if not finite.
fn write_json_number(out: &mut Vec<u8>, value: f64) {
    if value.is_finite() {
        out.extend_from_slice(ryu::Buffer::new().format_finite(value + 0.0).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

/// Append `rows` as JSON lines to `out`, the varied fields named by `varied`: absent values are
/// left out, numbers are JSON numbers. Written directly, with the keys escaped once.
pub fn json_rows(varied: &[String], rows: &[Row<'_>], out: &mut Vec<u8>) -> Result<(), Failure> {
    let fail = |e: serde_json::Error| Failure::Internal(format!("cannot format a JSON row: {e}"));
    let varied_keys = varied
        .iter()
        .map(|k| json_key(k))
        .collect::<Result<Vec<_>, _>>()?;
    let summary_keys = Summary::FIELDS
        .iter()
        .map(|k| json_key(k))
        .collect::<Result<Vec<_>, _>>()?;
    let mut integer = itoa::Buffer::new();
    for row in rows {
        out.extend_from_slice(b"{\"grid_index\":");
        out.extend_from_slice(integer.format(row.index).as_bytes());
        out.extend_from_slice(b",\"grid_size\":");
        out.extend_from_slice(integer.format(row.size).as_bytes());
        for (key, value) in varied_keys.iter().zip(row.varied) {
            out.push(b',');
            out.extend_from_slice(key);
            write_json_number(out, *value);
        }
        let error = match row.result {
            Ok(summary) => {
                for (key, cell) in summary_keys.iter().zip(summary.cells()) {
                    if cell == Cell::Absent {
                        continue;
                    }
                    out.push(b',');
                    out.extend_from_slice(key);
                    match cell {
                        Cell::Number(v) => write_json_number(out, v),
                        Cell::Flag(b) => out.extend_from_slice(if b { b"true" } else { b"false" }),
                        Cell::Name(n) => serde_json::to_writer(&mut *out, n).map_err(fail)?,
                        Cell::Count(c) => out.extend_from_slice(integer.format(c).as_bytes()),
                        Cell::Absent => {}
                    }
                }
                String::new()
            }
            Err(error) => error.to_string(),
        };
        out.extend_from_slice(b",\"error\":");
        serde_json::to_writer(&mut *out, &error).map_err(fail)?;
        out.extend_from_slice(b",\"sweep_id\":\"");
        out.extend_from_slice(row.sweep.as_bytes());
        out.extend_from_slice(b"\"}\n");
    }
    Ok(())
}
