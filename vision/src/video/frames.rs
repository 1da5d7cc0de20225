//! Running work over a frame source in parallel with the frame order kept: frames are cut
//! into chains of consecutive frames (the unit of work, so that a chain can carry state from
//! frame to frame), chains run in parallel batches, and a video is decoded by a reader thread
//! while the previous batch is processed (image files are decoded inside their chain, in
//! parallel).

use crate::image::Gray;
use crate::video::source::{Frame, FrameSource};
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
    // Chains go to the thread pool as the reader delivers them (no batch waits for its
    // slowest chain); their results are emitted in order as they complete. One chain more
    // than the threads is in work or waiting to be emitted, one waits decoded and one is
    // being decoded: the fewer frames in flight, the sooner their freed buffers are reused
    // (fresh pages fault).
    let in_work = rayon::current_num_threads() + 1;
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        scope.spawn(move || read(source, tx));
        let (done_tx, done_rx) = std::sync::mpsc::channel::<(usize, Vec<Frame>, Result<Vec<T>>)>();
        let names = vec![name.as_str(); chain];
        let names = &names;
        let run = rayon::in_place_scope(|pool| -> Result<()> {
            let mut pending = std::collections::BTreeMap::new();
            let (mut sent, mut next) = (0usize, 0usize);
            let mut input = rx.iter();
            let mut reading = true;
            while reading || next < sent {
                if reading && sent - next < in_work {
                    match input.next() {
                        Some(frames) => {
                            let frames: Vec<Frame> = frames?;
                            let done = done_tx.clone();
                            let seq = sent;
                            pool.spawn(move |_| {
                                let out = work(&frames, &names[..frames.len()]);
                                let _ = done.send((seq, frames, out));
                            });
                            sent += 1;
                            continue;
                        }
                        None => reading = false,
                    }
                    continue;
                }
                let (seq, frames, out) = done_rx
                    .recv()
                    .map_err(|_| Error::input(Location::file(&name), "frame work stopped"))?;
                pending.insert(seq, (frames, out));
                while let Some((frames, out)) = pending.remove(&next) {
                    for (f, r) in frames.iter().zip(out?) {
                        emit(f.index, f.t_s, r)?;
                        count += 1;
                    }
                    next += 1;
                }
            }
            Ok(())
        });
        drop(rx); // a reader still decoding stops at its next frame
        run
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
