//! `tarantula track`: the monocular camera + ArUco marker map measurement system.
//!
//! A program of its own, which `tarantula track ...` runs: only it links OpenCV, so the other
//! subcommands start without loading OpenCV's few hundred shared libraries.

mod calibrate;
mod detect;
mod map;
mod markers;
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
    Path(tarantula::cli::track_path::Args),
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

/// A bag as the input or the camera (shared by `detect`, `map` and `poses`).
#[derive(clap::Args)]
struct BagArgs {
    /// A bag as the input (an MCAP or .db3 file, a rosbag2 folder): its camera topic,
    /// sensor_msgs/msg/Image (mono8, rgb8, bgr8, mono16: its high byte) or CompressedImage
    /// (JPEG, PNG) (default: the bag's only image topic).
    #[arg(long)]
    topic: Option<String>,
    /// A bag as the input: where t_s comes from, the messages' header stamps or the times
    /// the recorder logged them.
    #[arg(long, value_enum, default_value_t = FrameTime::Header)]
    time: FrameTime,
    /// A bag as the camera file: its sensor_msgs/msg/CameraInfo topic, first message (default:
    /// the bag's only CameraInfo topic).
    #[arg(long)]
    camera_topic: Option<String>,
}

/// `--time`: where a bag's frame times come from.
#[derive(Clone, Copy, ValueEnum)]
enum FrameTime {
    /// The message's header stamp.
    Header,
    /// The time the recorder logged the message.
    Log,
}

impl BagArgs {
    /// The camera topic read from a bag input.
    fn topic(&self) -> tarantula_vision::video::source::BagTopic {
        use tarantula::log::table::TimeSource;
        tarantula_vision::video::source::BagTopic {
            topic: self.topic.clone(),
            time: match self.time {
                FrameTime::Header => TimeSource::Header,
                FrameTime::Log => TimeSource::Log,
            },
        }
    }

    /// The camera file (or bag) `path`, read with `--camera-topic`.
    fn camera(&self, path: &str) -> tarantula::Result<tarantula_vision::camera::Camera> {
        tarantula_vision::camera::Camera::load_with(path, self.camera_topic.as_deref())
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
        Command::Path(a) => tarantula::cli::track_path::run(a),
        Command::Render(a) => render::run(a),
    }
}
