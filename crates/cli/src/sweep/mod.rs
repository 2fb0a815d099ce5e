//! `siloflow sweep` and `siloflow merge`: parameter grids solved in parallel and streamed to a
//! file in grid order, split across machines by shards.
//!
//! A sweep solves its points block by block: each block is solved and formatted in parallel
//! (rayon), then written in order, so memory holds one block of rows whatever the grid's size,
//! and a shard computes only its own points.

mod format;
mod merge;

use std::io::{IsTerminal, Write};
use std::ops::Range;
use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use siloflow::core::sweep::{Grid, Variation, shard};

use crate::failure::Failure;
use crate::{files, input};
use format::Row;
pub use format::RowFormat;
pub use merge::merge;

/// Rows solved and formatted by one task.
const CHUNK: u64 = 64;

/// Chunks per thread in one block.
const CHUNKS_PER_THREAD: u64 = 8;

/// Options of a sweep.
pub struct Options {
    /// The base scene (the default scene if `None`).
    pub scene: Option<PathBuf>,
    /// `FIELD=SPEC` variations.
    pub vary: Vec<String>,
    /// The output; its extension chooses the format.
    pub out: PathBuf,
    /// `K/N`: only the K-th of N blocks of the grid.
    pub shard: Option<String>,
}

fn bad(error: impl std::fmt::Display) -> Failure {
    Failure::BadInput(error.to_string())
}

/// Solve and format the grid points `indices` as `format` rows.
fn chunk_bytes(
    grid: &Grid,
    names: &[String],
    indices: Range<u64>,
    format: RowFormat,
) -> Result<Vec<u8>, Failure> {
    let points: Vec<(u64, Vec<f64>)> = indices.map(|i| (i, grid.point(i))).collect();
    let results: Vec<_> = points
        .iter()
        .map(|(_, values)| grid.run_at(values))
        .collect();
    let rows: Vec<Row<'_>> = points
        .iter()
        .zip(&results)
        .map(|((index, values), result)| Row {
            index: *index,
            size: grid.len(),
            varied: values,
            result,
        })
        .collect();
    let mut bytes = Vec::with_capacity(rows.len() * 512);
    match format {
        RowFormat::Csv => format::csv_rows(&rows, &mut bytes)?,
        RowFormat::JsonLines => format::json_rows(names, &rows, &mut bytes)?,
    }
    Ok(bytes)
}

/// A progress bar on a terminal, nothing elsewhere.
fn progress_bar(len: u64) -> ProgressBar {
    let progress = ProgressBar::new(len);
    if std::io::stderr().is_terminal() {
        progress.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} scenes, {eta} left")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
    } else {
        progress.set_draw_target(ProgressDrawTarget::hidden());
    }
    progress
}

/// Run a sweep, streaming its rows to `options.out` (written whole or not at all).
pub fn run(options: &Options) -> Result<(), Failure> {
    let inputs: Vec<&std::path::Path> = options.scene.iter().map(PathBuf::as_path).collect();
    files::refuse_input_as_output(&options.out, &inputs)?;
    let format = RowFormat::of(&options.out, "--out")?;
    let (scene, _) = input::load_scene(options.scene.as_deref())?;
    let variations = options
        .vary
        .iter()
        .map(|v| v.parse::<Variation>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| bad(format!("--vary {e}")))?;
    if variations.is_empty() {
        return Err(bad("--vary: give at least one FIELD=SPEC"));
    }
    let grid = Grid::new(&scene, variations).map_err(|e| bad(format!("--vary {e}")))?;
    let range = match &options.shard {
        Some(spec) => shard(grid.len(), spec).map_err(|e| bad(format!("--shard {e}")))?,
        None => 0..grid.len(),
    };
    let names: Vec<String> = grid.variations().iter().map(|v| v.field.clone()).collect();
    let progress = progress_bar(range.end - range.start);
    let block = CHUNK * CHUNKS_PER_THREAD * rayon::current_num_threads() as u64;
    let started = Instant::now();
    let out_path = &options.out;
    files::write_output(out_path, &inputs, |out| {
        let write = |out: &mut dyn Write, bytes: &[u8]| {
            out.write_all(bytes)
                .map_err(|e| files::output_failure(out_path, e))
        };
        if format == RowFormat::Csv {
            let mut header = Vec::new();
            let mut writer = csv::Writer::from_writer(&mut header);
            writer
                .write_record(format::csv_header(&names))
                .and_then(|()| writer.flush().map_err(csv::Error::from))
                .map_err(|e| Failure::Internal(format!("cannot format the CSV header: {e}")))?;
            drop(writer);
            write(out, &header)?;
        }
        let mut start = range.start;
        while start < range.end {
            let end = range.end.min(start.saturating_add(block));
            let chunks: Vec<Result<Vec<u8>, Failure>> = (start..end)
                .step_by(CHUNK as usize)
                .collect::<Vec<u64>>()
                .into_par_iter()
                .map(|from| chunk_bytes(&grid, &names, from..end.min(from + CHUNK), format))
                .collect();
            for chunk in chunks {
                write(out, &chunk?)?;
            }
            progress.inc(end - start);
            start = end;
        }
        Ok(())
    })?;
    progress.finish_and_clear();
    let points = range.end - range.start;
    let seconds = started.elapsed().as_secs_f64();
    // A report on a closed or full standard error is not worth failing the sweep for.
    let _ = writeln!(
        std::io::stderr(),
        "{}: {points} points in {seconds:.3} s ({:.0} points/s)",
        options.out.display(),
        points as f64 / seconds.max(1e-9)
    );
    Ok(())
}
