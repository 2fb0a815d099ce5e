//! `siloflow merge`: shard outputs joined back in grid order, streamed, refusing overlaps, gaps
//! and mismatched columns. Each shard is a contiguous block of the grid, so the inputs are
//! ordered by their first grid index and copied row by row: the merged file is byte for byte
//! the output of the whole sweep.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use super::RowFormat;
use super::grid_order::{GridOrder, Position};
use crate::failure::Failure;
use crate::files;
use crate::input::{LineLimited, MAX_LINE_BYTES};

fn bad(error: impl std::fmt::Display) -> Failure {
    Failure::BadInput(error.to_string())
}

/// One shard: its rows in order, as position and the row's bytes to copy.
trait Shard {
    /// The CSV header, if the format has one.
    fn header(&self) -> Option<&csv::ByteRecord>;
    /// The next row, or `None` at the end.
    fn next_row(&mut self) -> Result<Option<Position>, Failure>;
    /// Copy the row just read to `out`.
    fn copy_row(&mut self, out: &mut dyn Write) -> Result<(), Failure>;
}

fn open(path: &Path) -> Result<LineLimited<File>, Failure> {
    let file =
        File::open(path).map_err(|e| bad(format!("{}: cannot read it: {e}", path.display())))?;
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        return Err(bad(format!(
            "{}: cannot read it: it is a folder",
            path.display()
        )));
    }
    Ok(LineLimited::new(file, MAX_LINE_BYTES))
}

/// A CSV shard: a header starting `grid_index,grid_size` and ending `sweep_id`, then rows.
struct CsvShard {
    path: PathBuf,
    reader: csv::Reader<LineLimited<File>>,
    header: csv::ByteRecord,
    record: csv::ByteRecord,
}

/// The refusal of a shard without a `sweep_id`.
fn no_sweep_id(path: &Path) -> Failure {
    bad(format!(
        "{}: no sweep_id column: not a sweep output of this siloflow (sweep again to merge)",
        path.display()
    ))
}

impl CsvShard {
    fn open(path: &Path) -> Result<Self, Failure> {
        let mut reader = csv::ReaderBuilder::new().from_reader(open(path)?);
        let header = reader
            .byte_headers()
            .map_err(|e| bad(format!("{}: {e}", path.display())))?
            .clone();
        if header.get(0) != Some(b"grid_index") || header.get(1) != Some(b"grid_size") {
            return Err(bad(format!(
                "{}: not a sweep output (its first columns are not grid_index,grid_size)",
                path.display()
            )));
        }
        if header.iter().next_back() != Some(b"sweep_id") {
            return Err(no_sweep_id(path));
        }
        Ok(Self {
            path: path.to_owned(),
            reader,
            header,
            record: csv::ByteRecord::new(),
        })
    }
}

impl Shard for CsvShard {
    fn header(&self) -> Option<&csv::ByteRecord> {
        Some(&self.header)
    }
    fn next_row(&mut self) -> Result<Option<Position>, Failure> {
        let path = self.path.display();
        if !self
            .reader
            .read_byte_record(&mut self.record)
            .map_err(|e| bad(format!("{path}: {e}")))?
        {
            return Ok(None);
        }
        let line = self.record.position().map_or(0, csv::Position::line);
        let number = |i: usize| -> Result<u64, Failure> {
            std::str::from_utf8(self.record.get(i).unwrap_or_default())
                .ok()
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad(format!("{path}: line {line}: bad grid_index or grid_size")))
        };
        let sweep_id = self
            .record
            .get(self.header.len() - 1)
            .and_then(|v| std::str::from_utf8(v).ok())
            .ok_or_else(|| bad(format!("{path}: line {line}: no sweep_id")))?
            .to_owned();
        Ok(Some(Position {
            grid_index: number(0)?,
            grid_size: number(1)?,
            sweep_id,
        }))
    }

    fn copy_row(&mut self, out: &mut dyn Write) -> Result<(), Failure> {
        let mut writer = csv::Writer::from_writer(out);
        writer
            .write_byte_record(&self.record)
            .and_then(|()| writer.flush().map_err(csv::Error::from))
            .map_err(|e| Failure::Internal(format!("cannot write a CSV row: {e}")))
    }
}

/// A JSON Lines shard: one object per line with `grid_index` and `grid_size`.
struct JsonShard {
    path: PathBuf,
    reader: BufReader<LineLimited<File>>,
    line: Vec<u8>,
    number: u64,
}

impl JsonShard {
    fn open(path: &Path) -> Result<Self, Failure> {
        Ok(Self {
            path: path.to_owned(),
            reader: BufReader::new(open(path)?),
            line: Vec::new(),
            number: 0,
        })
    }
}

impl Shard for JsonShard {
    fn header(&self) -> Option<&csv::ByteRecord> {
        None
    }

    fn next_row(&mut self) -> Result<Option<Position>, Failure> {
        self.line.clear();
        let path = self.path.display();
        let n = self
            .reader
            .read_until(b'\n', &mut self.line)
            .map_err(|e| bad(format!("{path}: {e}")))?;
        if n == 0 {
            return Ok(None);
        }
        self.number += 1;
        if self.line.last() != Some(&b'\n') {
            self.line.push(b'\n');
        }
        serde_json::from_slice::<Position>(&self.line)
            .map(Some)
            .map_err(|e| {
                bad(format!(
                    "{path}: line {}: not a sweep row with grid_index, grid_size and sweep_id: {e}",
                    self.number
                ))
            })
    }

    fn copy_row(&mut self, out: &mut dyn Write) -> Result<(), Failure> {
        out.write_all(&self.line)
            .map_err(|e| Failure::Internal(format!("cannot write a row: {e}")))
    }
}

/// A text shard: CSV if `csv`, else JSON Lines.
fn open_shard(path: &Path, csv: bool) -> Result<Box<dyn Shard>, Failure> {
    Ok(if csv {
        Box::new(CsvShard::open(path)?)
    } else {
        Box::new(JsonShard::open(path)?)
    })
}

/// Join the shard outputs `inputs` (all `.csv`, all `.jsonl` or all `.parquet`, as `out`) in
/// grid order into `out`, refusing overlaps, gaps, mismatched columns and grid sizes.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let input_paths: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    files::refuse_input_as_output(out, &input_paths)?;
    let format = RowFormat::of(out, "--out")?;
    for input in inputs {
        if RowFormat::of(input, "merge")? != format {
            return Err(bad(format!(
                "{}: its format differs from that of the output {}",
                input.display(),
                out.display()
            )));
        }
    }
    if format == RowFormat::Parquet {
        return super::parquet_merge::merge(inputs, out, &input_paths);
    }
    // The header and first row of each shard, to order them.
    let mut header: Option<csv::ByteRecord> = None;
    let mut shards: Vec<(u64, &Path)> = Vec::new();
    for path in inputs {
        let mut shard = open_shard(path, format == RowFormat::Csv)?;
        match (&header, shard.header()) {
            (None, Some(this)) => header = Some(this.clone()),
            (Some(first), Some(this)) if first != this => {
                return Err(bad(format!(
                    "{}: its columns differ from those of {}",
                    path.display(),
                    inputs[0].display()
                )));
            }
            _ => {}
        }
        if let Some(first) = shard.next_row()? {
            shards.push((first.grid_index, path));
        }
    }
    shards.sort_by_key(|(first, _)| *first);
    files::write_output(out, &input_paths, |writer| {
        if let Some(header) = &header {
            let mut csv_writer = csv::Writer::from_writer(&mut *writer);
            csv_writer
                .write_byte_record(header)
                .and_then(|()| csv_writer.flush().map_err(csv::Error::from))
                .map_err(|e| Failure::Internal(format!("cannot write the CSV header: {e}")))?;
        }
        let mut order = GridOrder::default();
        for (_, path) in &shards {
            let mut shard = open_shard(path, format == RowFormat::Csv)?;
            while let Some(position) = shard.next_row()? {
                order.take(path, position)?;
                shard.copy_row(writer)?;
            }
        }
        order.finish()
    })
}
