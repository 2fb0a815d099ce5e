//! `siloflow sweep` and `siloflow merge`: parameter grids solved in parallel and streamed to a
//! file in grid order, split across machines by shards.
//!
//! A sweep solves its points block by block: each block is solved and formatted in parallel
//! (rayon), then written in order, so memory holds one block of rows whatever the grid's size,
//! and a shard computes only its own points.

mod format;
mod grid_order;
mod merge;
mod parquet_merge;
mod parquet_rows;

use std::io::{IsTerminal, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use siloflow::core::Summary;
use siloflow::core::sweep::{Grid, PointError, Variation, shard};

use crate::args::SweepArgs;
use crate::failure::Failure;
use crate::{files, input};
use format::Row;
pub use format::RowFormat;
pub use merge::merge;
use parquet_rows::ParquetRows;

/// Rows solved and formatted by one task.
const CHUNK: u64 = 64;

/// Chunks per thread in one block.
const CHUNKS_PER_THREAD: u64 = 8;

fn bad(error: impl std::fmt::Display) -> Failure {
    Failure::BadInput(error.to_string())
}

/// One solved grid point.
struct Solved {
    index: u64,
    varied: Vec<f64>,
    result: Result<Summary, PointError>,
}

/// A block's share of work: rows already formatted as text, or solved points for a columnar
/// writer.
enum Chunk {
    Text(Vec<u8>),
    Points(Vec<Solved>),
}

/// The rows of `solved`, in a grid of `size` points of the sweep `sweep`.
fn rows<'a>(solved: &'a [Solved], size: u64, sweep: &'a str) -> Vec<Row<'a>> {
    solved
        .iter()
        .map(|point| Row {
            index: point.index,
            size,
            varied: &point.varied,
            result: &point.result,
            sweep,
        })
        .collect()
}

/// Solve the grid points `indices`, formatted as `format` text rows where the format is text.
fn solve_chunk(
    grid: &Grid,
    names: &[String],
    indices: Range<u64>,
    format: RowFormat,
    sweep: &str,
) -> Result<Chunk, Failure> {
    let solved: Vec<Solved> = indices
        .map(|index| {
            let varied = grid.point(index);
            let result = grid.run_at(&varied);
            Solved {
                index,
                varied,
                result,
            }
        })
        .collect();
    let mut bytes = Vec::with_capacity(solved.len() * 512);
    match format {
        RowFormat::Csv => format::csv_rows(&rows(&solved, grid.len(), sweep), &mut bytes),
        RowFormat::JsonLines => {
            format::json_rows(names, &rows(&solved, grid.len(), sweep), &mut bytes)?;
        }
        RowFormat::Parquet => return Ok(Chunk::Points(solved)),
    }
    Ok(Chunk::Text(bytes))
}

/// Where the rows go: text straight to the output, or a Parquet writer.
enum Sink<'a> {
    Text(&'a mut (dyn Write + Send)),
    Parquet(Box<ParquetRows<&'a mut (dyn Write + Send)>>),
}

impl Sink<'_> {
    fn write(&mut self, chunk: Chunk, size: u64, path: &Path, sweep: &str) -> Result<(), Failure> {
        match (self, chunk) {
            (Self::Text(out), Chunk::Text(bytes)) => out
                .write_all(&bytes)
                .map_err(|e| files::output_failure(path, e)),
            (Self::Parquet(writer), Chunk::Points(solved)) => {
                writer.push(&rows(&solved, size, sweep))
            }
            _ => Err(Failure::Internal(
                "a chunk of one format reached the writer of another".into(),
            )),
        }
    }

    fn finish(self) -> Result<(), Failure> {
        match self {
            Self::Text(_) => Ok(()),
            Self::Parquet(writer) => writer.finish(),
        }
    }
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
pub fn run(options: &SweepArgs) -> Result<(), Failure> {
    let inputs: Vec<&std::path::Path> = options.scene.scene.iter().map(PathBuf::as_path).collect();
    files::refuse_input_as_output(&options.out, &inputs)?;
    let format = RowFormat::of(&options.out, "--out")?;
    let (scene, _) = input::load_scene(options.scene.scene.as_deref())?;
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
    let scene_text = toml::to_string(&scene)
        .map_err(|e| Failure::Internal(format!("cannot write the scene as TOML: {e}")))?;
    let sweep = format::sweep_id(&scene_text, &format!("{:?}", grid.variations()));
    let progress = progress_bar(range.end - range.start);
    let block = CHUNK * CHUNKS_PER_THREAD * rayon::current_num_threads() as u64;
    let started = Instant::now();
    let out_path = &options.out;
    files::write_output(out_path, &inputs, |out| {
        let mut sink = match format {
            RowFormat::Parquet => {
                Sink::Parquet(Box::new(ParquetRows::new(out, out_path, &names, &sweep)?))
            }
            RowFormat::Csv => {
                let mut header = Vec::new();
                let mut writer = csv::Writer::from_writer(&mut header);
                writer
                    .write_record(format::csv_header(&names))
                    .and_then(|()| writer.flush().map_err(csv::Error::from))
                    .map_err(|e| Failure::Internal(format!("cannot format the CSV header: {e}")))?;
                drop(writer);
                out.write_all(&header)
                    .map_err(|e| files::output_failure(out_path, e))?;
                Sink::Text(out)
            }
            RowFormat::JsonLines => Sink::Text(out),
        };
        let mut start = range.start;
        while start < range.end {
            let end = range.end.min(start.saturating_add(block));
            let chunks: Vec<Result<Chunk, Failure>> = (start..end)
                .step_by(CHUNK as usize)
                .collect::<Vec<u64>>()
                .into_par_iter()
                .map(|from| solve_chunk(&grid, &names, from..end.min(from + CHUNK), format, &sweep))
                .collect();
            for chunk in chunks {
                sink.write(chunk?, grid.len(), out_path, &sweep)?;
            }
            progress.inc(end - start);
            start = end;
        }
        sink.finish()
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
