//! The order of merged rows: every grid index of one sweep once, in order (`siloflow merge`,
//! for the text shards of `merge.rs` and the Parquet shards of `parquet_merge.rs` alike).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::failure::Failure;

fn bad(error: impl std::fmt::Display) -> Failure {
    Failure::BadInput(error.to_string())
}

/// The position of a row in its grid, and the sweep it belongs to.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub(super) struct Position {
    pub(super) grid_index: u64,
    pub(super) grid_size: u64,
    pub(super) sweep_id: String,
}

/// The grid positions merged so far: every index of one grid once, in order, all of one sweep.
#[derive(Debug, Default)]
pub(super) struct GridOrder {
    next: u64,
    size: Option<u64>,
    sweep: Option<(String, PathBuf)>,
}

impl GridOrder {
    /// Take the row at `position` from the shard at `path`, or say how the shards fail to tile
    /// the grid.
    pub(super) fn take(&mut self, path: &Path, position: Position) -> Result<(), Failure> {
        let Position {
            grid_index: index,
            grid_size,
            sweep_id,
        } = position;
        let (sweep, first) = self
            .sweep
            .get_or_insert_with(|| (sweep_id.clone(), path.to_owned()));
        if *sweep != sweep_id {
            return Err(bad(format!(
                "{}: grid_index {index} belongs to another sweep than {} (sweep_id {sweep_id}, not \
                 {sweep}): shards merge only with shards of the same scene and grid",
                path.display(),
                first.display()
            )));
        }
        let path = path.display();
        let size = *self.size.get_or_insert(grid_size);
        let next = self.next;
        if grid_size != size {
            return Err(bad(format!(
                "{path}: grid_index {index}: grid_size {grid_size} differs from {size}"
            )));
        }
        if index >= size {
            return Err(bad(format!(
                "{path}: grid_index {index} is outside the grid 0..{size}"
            )));
        }
        if index < next {
            return Err(bad(format!(
                "{path}: grid_index {index} appears twice: the inputs overlap"
            )));
        }
        if index > next {
            return Err(Self::gap(next, size));
        }
        self.next += 1;
        Ok(())
    }

    /// After the last row: the grid complete, or what is missing.
    pub(super) fn finish(&self) -> Result<(), Failure> {
        match self.size {
            None => Err(bad("no rows to merge")),
            Some(size) if self.next < size => Err(Self::gap(self.next, size)),
            Some(_) => Ok(()),
        }
    }

    fn gap(next: u64, size: u64) -> Failure {
        bad(format!(
            "grid_index {next} of 0..{size} is missing: a shard is absent (gap)"
        ))
    }
}
