//! Running work over a frame source in parallel with the frame order kept: frames are cut
//! into chains of consecutive frames (the unit of work, so that a chain can carry state from
//! frame to frame), chains run in parallel batches, and a video is decoded by a reader thread
//! while the previous batch is processed (image files are decoded inside their chain, in
//! parallel).

use super::image::{Frame, FrameSource, Gray};
use rayon::prelude::*;
use tarantula::error::{Error, Location, Result};

/// Frames per parallel batch, at least (bounded memory: about 1.3 MB per 1280 x 1024 frame).
const BATCH_FRAMES: usize = 32;

/// Work on one chain: its frames and where each comes from -> one result per frame.
pub type ChainWork<'a, T> = dyn Fn(&[Frame], &[&str]) -> Result<Vec<T>> + Sync + 'a;

/// Runs `work` on consecutive chains of `chain` frames of `source` (the last may be
/// shorter), chains in parallel, and calls `emit` with each frame's result in frame order.
/// `work` gets a chain's frames and where each comes from (its image file, or the video) and
/// returns one result per frame. Returns the number of frames.
pub fn process_chains<T: Send>(
    source: &mut FrameSource,
    chain: usize,
    work: &ChainWork<T>,
    emit: &mut dyn FnMut(u64, Option<f64>, T) -> Result<()>,
) -> Result<u64> {
    let chain = chain.max(1);
    let per_batch = (2 * rayon::current_num_threads()).max(BATCH_FRAMES.div_ceil(chain));
    let mut count = 0u64;
    if let Some(files) = source.image_files() {
        let files = files.to_vec();
        for (b, batch) in files.chunks(per_batch * chain).enumerate() {
            let first = b * per_batch * chain;
            let results: Vec<Result<Vec<T>>> = batch
                .par_chunks(chain)
                .enumerate()
                .map(|(c, paths)| {
                    let frames = paths
                        .iter()
                        .enumerate()
                        .map(|(i, p)| {
                            Ok(Frame {
                                index: (first + c * chain + i) as u64,
                                t_s: None,
                                image: Gray::read(p)?,
                            })
                        })
                        .collect::<Result<Vec<_>>>()?;
                    let names: Vec<&str> = paths.iter().map(String::as_str).collect();
                    work(&frames, &names)
                })
                .collect();
            for (c, r) in results.into_iter().enumerate() {
                for (i, out) in r?.into_iter().enumerate() {
                    emit((first + c * chain + i) as u64, None, out)?;
                    count += 1;
                }
            }
        }
        return Ok(count);
    }
    let name = source.name();
    let read = |source: &mut FrameSource, tx: std::sync::mpsc::SyncSender<Result<Vec<Frame>>>| {
        let mut next = 0u64;
        loop {
            let mut frames = Vec::with_capacity(chain);
            match source.read_video(next, chain, &mut frames) {
                Ok(0) => break,
                Ok(n) => {
                    next += n as u64;
                    if tx.send(Ok(frames)).is_err() {
                        break; // the processing stopped
                    }
                }
                Err(e) => {
                    let _ = tx.send(Err(e));
                    break;
                }
            }
        }
    };
    std::thread::scope(|scope| {
        // one batch decoded ahead of the one being processed
        let (tx, rx) = std::sync::mpsc::sync_channel(per_batch);
        scope.spawn(move || read(source, tx));
        let mut process = || -> Result<()> {
            loop {
                let batch = rx
                    .iter()
                    .take(per_batch)
                    .collect::<Result<Vec<Vec<Frame>>>>()?;
                if batch.is_empty() {
                    return Ok(());
                }
                let names = vec![name.as_str(); chain];
                let results: Vec<Result<Vec<T>>> = batch
                    .par_iter()
                    .map(|frames| work(frames, &names[..frames.len()]))
                    .collect();
                for (frames, r) in batch.iter().zip(results) {
                    for (f, out) in frames.iter().zip(r?) {
                        emit(f.index, f.t_s, out)?;
                        count += 1;
                    }
                }
            }
        };
        let done = process();
        drop(rx); // a reader still decoding stops at its next frame
        done
    })?;
    if count == 0 {
        return Err(Error::input(
            Location::file(&name),
            "the video has no frames",
        ));
    }
    Ok(count)
}

/// Runs `work` on every frame of `source` in parallel batches (see [`process_chains`]; each
/// frame on its own) and calls `emit` with each result in frame order. `work` gets the frame
/// and where it comes from (the image file, or the video). Returns the number of frames.
pub fn process_frames<T: Send>(
    source: &mut FrameSource,
    work: &(dyn Fn(&Frame, &str) -> Result<T> + Sync),
    emit: &mut dyn FnMut(u64, Option<f64>, T) -> Result<()>,
) -> Result<u64> {
    process_chains(
        source,
        1,
        &|frames, names| frames.iter().zip(names).map(|(f, n)| work(f, n)).collect(),
        emit,
    )
}
