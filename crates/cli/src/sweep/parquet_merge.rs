//! `siloflow merge` for `.parquet` shards: the row groups of each shard copied, still encoded,
//! in grid order, after their `grid_index` and `grid_size` columns were checked as the text
//! merge checks its rows (no overlap, no gap, one grid size). The schema and metadata are the
//! first shard's; a shard whose schema differs is refused.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::column::reader::ColumnReader;
use parquet::column::writer::ColumnCloseResult;
use parquet::file::metadata::ParquetMetaData;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;

use super::grid_order::{GridOrder, Position};
use super::parquet_rows::{ROW_GROUP, SWEEP_KEY, write_failure};
use crate::failure::Failure;
use crate::files;

/// The most rows a shard's row group may hold: a crafted file could otherwise declare billions
/// of run-length-encoded indices in a few bytes.
const MAX_ROW_GROUP: usize = 32 * ROW_GROUP;

fn bad(error: impl std::fmt::Display) -> Failure {
    Failure::BadInput(error.to_string())
}

/// One shard, opened.
struct Shard {
    path: PathBuf,
    file: File,
    reader: SerializedFileReader<File>,
}

impl Shard {
    fn open(path: &Path) -> Result<Self, Failure> {
        let shown = path.display();
        let file = File::open(path).map_err(|e| bad(format!("{shown}: cannot read it: {e}")))?;
        if file.metadata().is_ok_and(|m| !m.is_file()) {
            return Err(bad(format!("{shown}: cannot read it: not a regular file")));
        }
        let copy = file
            .try_clone()
            .map_err(|e| bad(format!("{shown}: cannot read it: {e}")))?;
        let reader = SerializedFileReader::new(copy)
            .map_err(|e| bad(format!("{shown}: not a Parquet file: {e}")))?;
        let shard = Self {
            path: path.to_owned(),
            file,
            reader,
        };
        let fields = shard.metadata().file_metadata().schema_descr();
        let named =
            |i: usize, name: &str| i < fields.num_columns() && fields.column(i).name() == name;
        if !named(0, "grid_index") || !named(1, "grid_size") {
            return Err(bad(format!(
                "{shown}: not a sweep output (its first columns are not grid_index, grid_size)"
            )));
        }
        Ok(shard)
    }

    fn metadata(&self) -> &ParquetMetaData {
        self.reader.metadata()
    }

    /// The sweep the shard belongs to (its `siloflow.sweep_id` metadata).
    fn sweep_id(&self) -> Result<String, Failure> {
        self.metadata()
            .file_metadata()
            .key_value_metadata()
            .and_then(|pairs| pairs.iter().find(|kv| kv.key == SWEEP_KEY))
            .and_then(|kv| kv.value.clone())
            .ok_or_else(|| {
                bad(format!(
                    "{}: no {SWEEP_KEY} in its metadata: not a sweep output of this siloflow \
                     (sweep again to merge)",
                    self.path.display()
                ))
            })
    }

    /// Decode every column of row group `group`, so that a shard whose column data are corrupt
    /// is refused before its still-encoded chunks are copied.
    fn check_row_group(&self, group: usize) -> Result<(), Failure> {
        let shown = self.path.display();
        let fail = |e: parquet::errors::ParquetError| {
            bad(format!(
                "{shown}: row group {group}: its column data do not decode: {e}"
            ))
        };
        let reader = self.reader.get_row_group(group).map_err(fail)?;
        let rows = reader.get_row_iter(None).map_err(fail)?;
        let mut count = 0i64;
        for row in rows {
            row.map_err(fail)?;
            count += 1;
        }
        let declared = self.metadata().row_group(group).num_rows();
        if count != declared {
            return Err(bad(format!(
                "{shown}: row group {group} decodes to {count} rows, not the {declared} it declares"
            )));
        }
        Ok(())
    }

    /// The grid_index and grid_size of row group `group`.
    fn positions(&self, group: usize) -> Result<(Vec<i64>, Vec<i64>), Failure> {
        let shown = self.path.display();
        let rows = usize::try_from(self.metadata().row_group(group).num_rows()).unwrap_or(0);
        if rows > MAX_ROW_GROUP {
            return Err(bad(format!(
                "{shown}: row group {group} holds {rows} rows, more than the {MAX_ROW_GROUP} a sweep writes"
            )));
        }
        let reader = self
            .reader
            .get_row_group(group)
            .map_err(|e| bad(format!("{shown}: row group {group}: {e}")))?;
        let column = |i: usize| -> Result<Vec<i64>, Failure> {
            let fail =
                |e: parquet::errors::ParquetError| bad(format!("{shown}: row group {group}: {e}"));
            let ColumnReader::Int64ColumnReader(mut column) =
                reader.get_column_reader(i).map_err(fail)?
            else {
                return Err(bad(format!(
                    "{shown}: grid_index and grid_size must be 64-bit integers"
                )));
            };
            let mut values = Vec::with_capacity(rows);
            while values.len() < rows {
                let (records, _, _) = column
                    .read_records(rows - values.len(), None, None, &mut values)
                    .map_err(fail)?;
                if records == 0 {
                    return Err(bad(format!(
                        "{shown}: row group {group} ends after {} of its {rows} rows",
                        values.len()
                    )));
                }
            }
            Ok(values)
        };
        Ok((column(0)?, column(1)?))
    }

    /// Copy row group `group` into `merged` (the output `out`) as it is stored: its compressed
    /// column chunks, not decoded.
    fn copy_row_group<W: std::io::Write + Send>(
        &self,
        merged: &mut SerializedFileWriter<W>,
        group: usize,
        out: &Path,
    ) -> Result<(), Failure> {
        let fail = |e| write_failure(out, e);
        let metadata = self.metadata().row_group(group);
        let mut copy = merged.next_row_group().map_err(fail)?;
        for column in metadata.columns() {
            let chunk = ColumnCloseResult {
                bytes_written: u64::try_from(column.compressed_size()).unwrap_or(0),
                rows_written: u64::try_from(metadata.num_rows()).unwrap_or(0),
                metadata: column.clone(),
                bloom_filter: None,
                column_index: None,
                offset_index: None,
            };
            copy.append_column(&self.file, chunk)
                .map_err(|e| bad(format!("{}: row group {group}: {e}", self.path.display())))?;
        }
        copy.close().map_err(fail)?;
        Ok(())
    }

    /// The first grid index, or `None` for a shard without rows.
    fn first_index(&self) -> Result<Option<u64>, Failure> {
        let groups = self.metadata().num_row_groups();
        for group in 0..groups {
            if let Some(first) = self.positions(group)?.0.first() {
                return Ok(Some(*first as u64));
            }
        }
        Ok(None)
    }
}

/// Join the `.parquet` shards `inputs` into `out` (none of `input_paths`), in grid order.
pub fn merge(inputs: &[PathBuf], out: &Path, input_paths: &[&Path]) -> Result<(), Failure> {
    let shards = ordered_shards(inputs)?;
    let Some((_, first)) = shards.first() else {
        return Err(bad("no rows to merge"));
    };
    let metadata = first.metadata().file_metadata();
    let schema = metadata.schema_descr().root_schema_ptr();
    let properties = WriterProperties::builder()
        .set_key_value_metadata(metadata.key_value_metadata().cloned())
        .build();
    files::write_output(out, input_paths, |writer| {
        let fail = |e| write_failure(out, e);
        let mut merged =
            SerializedFileWriter::new(writer, schema, Arc::new(properties)).map_err(fail)?;
        let mut order = GridOrder::default();
        for (_, shard) in &shards {
            let sweep_id = shard.sweep_id()?;
            for group in 0..shard.metadata().num_row_groups() {
                let (indices, sizes) = shard.positions(group)?;
                for (&index, &grid_size) in indices.iter().zip(&sizes) {
                    let position = Position {
                        grid_index: index as u64,
                        grid_size: grid_size as u64,
                        sweep_id: sweep_id.clone(),
                    };
                    order.take(&shard.path, position)?;
                }
                shard.check_row_group(group)?;
                shard.copy_row_group(&mut merged, group, out)?;
            }
        }
        order.finish()?;
        merged.close().map_err(fail)?;
        Ok(())
    })
}

/// The shards at `inputs`, all of one schema, ordered by their first grid index (a shard
/// without rows kept only when it comes first: it still fixes the schema).
fn ordered_shards(inputs: &[PathBuf]) -> Result<Vec<(u64, Shard)>, Failure> {
    let schema = |s: &Shard| {
        s.metadata()
            .file_metadata()
            .schema_descr()
            .root_schema()
            .clone()
    };
    let mut shards: Vec<(u64, Shard)> = Vec::new();
    for path in inputs {
        let shard = Shard::open(path)?;
        if let Some((_, first)) = shards.first()
            && schema(first) != schema(&shard)
        {
            return Err(bad(format!(
                "{}: its columns differ from those of {}",
                path.display(),
                inputs[0].display()
            )));
        }
        match shard.first_index()? {
            Some(first) => shards.push((first, shard)),
            None if shards.is_empty() => shards.push((u64::MAX, shard)),
            None => {}
        }
    }
    shards.sort_by_key(|(first, _)| *first);
    Ok(shards)
}
