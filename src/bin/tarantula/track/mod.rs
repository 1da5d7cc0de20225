//! `tarantula track`: the monocular camera + ArUco marker map measurement system.

mod calibrate;
mod map;
mod markers;
mod path;
mod poses;
mod render;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// Camera calibration, ArUco marker maps and per-frame camera pose tracking.
#[derive(Parser)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write printable markers and marker boards (PNG and SVG).
    Markers(markers::Args),
    /// Calibrate camera intrinsics from chessboard or ChArUco images or a video.
    Calibrate(calibrate::Args),
    /// Build a marker map from overlapping images or a video.
    Map(map::Args),
    /// Camera pose in the map frame for every frame of a video or image sequence.
    Poses(poses::Args),
    /// Split a tracked path into straight segments: lengths, turn angles, straightness.
    Path(path::Args),
    /// Render synthetic camera images of a marker map from a pose table (with the truth).
    Render(render::Args),
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        Command::Markers(a) => markers::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Map(a) => map::run(a),
        Command::Poses(a) => poses::run(a),
        Command::Path(a) => path::run(a),
        Command::Render(a) => render::run(a),
    }
}
