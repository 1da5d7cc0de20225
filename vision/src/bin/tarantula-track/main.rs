//! `tarantula track`: the monocular camera + ArUco marker map measurement system.
//!
//! A program of its own, which `tarantula track ...` runs: only it links OpenCV, so the other
//! subcommands start without loading OpenCV's few hundred shared libraries.

mod calibrate;
mod detect;
mod map;
mod markers;
mod path;
mod poses;
mod render;

use anyhow::Result;
use clap::{Parser, Subcommand, ValueEnum};
use std::process::ExitCode;
use tarantula_vision::track::CornerMethod;

/// Out of memory ends with one line, exit 1 and no temporary file left.
#[global_allocator]
static ALLOC: tarantula::oom::ExitOnOom = tarantula::oom::ExitOnOom;

/// Camera calibration, ArUco marker maps and per-frame camera pose tracking.
#[derive(Parser)]
#[command(name = "tarantula track", bin_name = "tarantula track", version)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write printable markers and marker boards (PNG and SVG).
    Markers(markers::Args),
    /// Calibrate camera intrinsics from chessboard or ChArUco images or a video.
    Calibrate(calibrate::Args),
    /// Marker corners of every image or video frame (CSV), optionally drawn.
    Detect(detect::Args),
    /// Build a marker map from overlapping images or a video.
    Map(map::Args),
    /// Camera pose in the map frame for every frame of a video or image sequence.
    Poses(poses::Args),
    /// Split a tracked path into straight segments: lengths, turn angles, straightness.
    Path(path::Args),
    /// Render synthetic camera images of a marker map from a pose table (with the truth).
    Render(render::Args),
}

/// `--corners`: how marker corners are placed (shared by `map` and `poses`).
#[derive(Clone, Copy, ValueEnum)]
enum Corners {
    /// Sides fitted as sub-pixel edges, corners at their intersections.
    Edges,
    /// OpenCV's cornerSubPix (the plain loop).
    Subpix,
}

impl Corners {
    /// The library's corner method for this choice.
    fn method(self) -> CornerMethod {
        match self {
            Corners::Edges => CornerMethod::Edges(Default::default()),
            Corners::Subpix => CornerMethod::Subpix(5),
        }
    }
}

/// Warns of a video that decodes fewer frames than its container announces (every command
/// that reads videos, once its frames are read).
fn warn_shortfall(source: &tarantula_vision::video::source::FrameSource) {
    if let Some(warning) = source.shortfall() {
        eprintln!("tarantula: warning: {warning}");
    }
}

fn main() -> ExitCode {
    // every failure is one line of ours
    tarantula_vision::quiet::silence();
    // frames are decoded into fresh buffers: let them reuse the freed ones' pages
    tarantula_vision::memory::keep_freed_memory();
    // The frames and markers are processed in parallel on the library's threads: OpenCV's own
    // threads inside each call would only compete with them.
    let _ = opencv::core::set_num_threads(1);
    let args = match tarantula::cli::parse_command::<Args>(tarantula::cli::examples::add_track(
        tarantula::cli::command::<Args>(),
    )) {
        Ok(v) => v,
        Err(code) => return code,
    };
    tarantula::cli::exit_code(run(args))
}

fn run(args: Args) -> Result<()> {
    match args.command {
        Command::Markers(a) => markers::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Detect(a) => detect::run(a),
        Command::Map(a) => map::run(a),
        Command::Poses(a) => poses::run(a),
        Command::Path(a) => path::run(a),
        Command::Render(a) => render::run(a),
    }
}
