//! Streaming a table block by block through a computation, the rows of a block in parallel.

use super::*;
use crate::error::{Error, Result};

/// Rows the streaming commands (`fk`, `ik`) read and compute at once: a block.
pub const ROWS_PER_BLOCK: usize = 1 << 15;
/// Rows of a block per parallel task.
pub const ROWS_PER_TASK: usize = 1 << 11;

/// Streams the rows of `table` through `compute` block by block (`rows_per_block` rows at a
/// time) into `out`, in order: while `compute` works on one block (in parallel, if it likes),
/// the previous block's output is written and the next block read. `compute` returns the
/// formatted rows of its block; its first error stops the stream, with nothing more written.
pub fn stream_blocks<E: From<Error> + Send>(
    table: &mut TableReader,
    out: &mut TableWriter,
    rows_per_block: usize,
    mut compute: impl FnMut(&[Row<'_>]) -> std::result::Result<Vec<RowBuffer>, E> + Send,
) -> std::result::Result<(), E> {
    let meta = table.meta();
    let (mut current, mut next) = (Chunk::new(), Chunk::new());
    let mut pending: Vec<RowBuffer> = Vec::new();
    table.read_chunk(&mut current, rows_per_block)?;
    while !current.is_empty() {
        let (io, computed) = rayon::join(
            || -> Result<usize> {
                for b in pending.drain(..) {
                    out.rows(&b)?;
                }
                table.read_chunk(&mut next, rows_per_block)
            },
            || compute(&current.rows(&meta)),
        );
        io?;
        pending = computed?;
        std::mem::swap(&mut current, &mut next);
    }
    for b in &pending {
        out.rows(b)?;
    }
    Ok(())
}

/// Runs `task` over the rows of a block in parallel, [`ROWS_PER_TASK`] rows per task, each
/// told the index of its first row in the block: the results in row order, or the error of
/// the first task in row order that failed (rayon's own collection into a `Result` returns
/// whichever error a thread met first, which need not be the earliest row's).
pub fn par_tasks<T: Send, E: Send>(
    rows: &[Row<'_>],
    task: impl Fn(usize, &[Row<'_>]) -> std::result::Result<T, E> + Sync,
) -> std::result::Result<Vec<T>, E> {
    use rayon::prelude::*;
    let results: Vec<std::result::Result<T, E>> = rows
        .par_chunks(ROWS_PER_TASK)
        .enumerate()
        .map(|(c, rows)| task(c * ROWS_PER_TASK, rows))
        .collect();
    results.into_iter().collect()
}
