//! `tarantula track poses`: camera (or robot) pose in the map frame for every frame.

use crate::Corners;
use anyhow::Result;
use clap::Parser;
use tarantula::cli::{is_positive, usage};
use tarantula::io::{TableWriter, pose_headers, progress, read_json};
use tarantula::log::{nanoseconds, write::McapOut};
use tarantula_vision::map::marker_map::MarkerMap;
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::track::{self, TrackOptions, Tracker, summary};
use tarantula_vision::video::source::FrameSource;

/// Camera pose in the map frame for every frame of a video or image sequence.
///
/// Every visible mapped marker's corners go into one weighted PnP (SQPnP, IPPE for one
/// marker, then Levenberg-Marquardt); a marker whose card reaches the image border is left
/// out, one whose reprojection error stands out and that does not fit the other markers'
/// pose is dropped. Output columns: frame, t_s, x_m, y_m, z_m, qw, qx, qy, qz (camera, or
/// robot with --extrinsic, in the map frame), markers (used), detected, rejected,
/// undecoded (quadrilaterals that look like markers but show none of the map's dictionary,
/// counted on the frames searched in full), rms_px, status (`ok`; `lost`: no usable marker, empty pose and rms cells; `rejected`: RMS over
/// --max-rms-px, empty pose cells).
#[derive(Parser)]
pub struct Args {
    /// A video file, a folder of images (sorted by name), image files, or a bag (--topic).
    #[arg(required = true)]
    input: Vec<String>,
    /// Camera file (OpenCV FileStorage YAML from `track calibrate`, ROS camera_info YAML), or
    /// a bag with a CameraInfo topic.
    #[arg(long, short)]
    camera: String,
    #[command(flatten)]
    bag: crate::BagArgs,
    /// Marker map (tarantula-marker-map/1 JSON); its dictionary is used.
    #[arg(long, short_alias = 'm')]
    map: String,
    /// Output pose table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Also write the poses to this MCAP file, to look at in Foxglove: PoseStamped on
    /// /track/pose and /tf (map -> camera, or base_link with --extrinsic), stamped t_s.
    #[arg(long, value_name = "PATH")]
    mcap: Option<String>,
    /// Frame rate (Hz) for the t_s column (default: the video's time stamps; images need it).
    #[arg(long)]
    fps: Option<f64>,
    /// Camera pose in the robot frame (JSON: translation_m, and rotation | rpy_deg |
    /// quaternion): the table then gives the robot's pose (default: the camera's).
    #[arg(long)]
    extrinsic: Option<String>,
    /// Corner placement: edge-fitted lines, or OpenCV's cornerSubPix (the plain loop).
    #[arg(long, value_enum, default_value_t = Corners::Edges)]
    corners: Corners,
    /// Drop a marker whose corner RMS exceeds this (px) and that misfits the pose of the
    /// other markers by more than this and 3x their RMS. Default: relative to the frame's
    /// noise (10 corner sigmas, median over its markers: from the edge-fit residuals, 0.1 px
    /// for cornerSubPix corners; at least 0.15 px).
    #[arg(long)]
    outlier_px: Option<f64>,
    /// A frame whose reprojection RMS exceeds this (px) gets status `rejected`.
    #[arg(long, default_value_t = 2.0)]
    max_rms_px: f64,
    /// Fewest markers for a pose; frames with fewer are `lost`.
    #[arg(long, default_value_t = 1)]
    min_markers: usize,
    /// Adaptive-threshold window sizes the detector tries, px: `MIN,MAX,STEP` (OpenCV's
    /// default 3,23,10 finds markers of any size; one window near the markers' cell size,
    /// e.g. 15,15,10 for 40-60 px markers, is about three times faster).
    #[arg(long, default_value = "3,23,10")]
    threshold_px: String,
    /// Search the whole image every N frames, and on the first frame and after a frame without
    /// pose; on the frames between, each mapped marker is followed where the poses before
    /// predict it (constant velocity): its edges fitted there and its code read back, else
    /// searched for in a region around it. 1: every frame in full.
    #[arg(long, default_value_t = track::FULL_FRAME_EVERY, value_name = "N")]
    full_frame_every: usize,
    /// True camera poses to compare with (frame, x_m..qz: camera -> map, as `track render`
    /// writes them); a second closing line then gives the position and orientation RMS errors
    /// (default: none).
    #[arg(long)]
    truth: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: Args) -> Result<()> {
    if args.full_frame_every == 0 {
        return Err(usage("--full-frame-every must be at least 1"));
    }
    if args.fps.is_some_and(|f| !is_positive(f)) {
        return Err(usage("--fps must be a positive number"));
    }
    if args.outlier_px.is_some_and(|v| !is_positive(v)) || !is_positive(args.max_rms_px) {
        return Err(usage("--outlier-px and --max-rms-px must be positive"));
    }
    let windows = summary::threshold_windows(&args.threshold_px).ok_or_else(|| {
        usage("--threshold-px: expected MIN,MAX,STEP with 3 <= MIN <= MAX, STEP >= 1")
    })?;
    let camera = args.bag.camera(&args.camera)?;
    let map = MarkerMap::load(&args.map)?;
    let dictionary = Dictionary::load(&map.dictionary)?;
    map.check_ids(&args.map, &dictionary)?;
    // the camera's pose on the robot, inverted once: world <- robot = world <- camera * camera <- robot
    let camera_from_robot = match &args.extrinsic {
        Some(p) => Some(tarantula::model::parse_pose(p, "", read_json(Some(p))?)?.inverse()),
        None => None,
    };
    // frame -> true camera pose (row order where the table has no frame column)
    let truth: Option<std::collections::HashMap<u64, nalgebra::Isometry3<f64>>> = match &args.truth
    {
        Some(p) => Some(
            track::read_poses(Some(p))?
                .into_iter()
                .enumerate()
                .map(|(i, r)| (r.frame.unwrap_or(i as u64), r.pose))
                .collect(),
        ),
        None => None,
    };
    let mut errors = summary::TruthErrors::default();
    let mut source = FrameSource::open_with(&args.input, &args.bag.topic())?;
    if source.image_files().is_some() && args.fps.is_none() {
        return Err(usage("images carry no time stamps: give --fps"));
    }
    let opts = TrackOptions {
        corners: args.corners.method(),
        outlier_px: args.outlier_px,
        min_markers: args.min_markers,
        threshold_windows: windows,
        max_rms_px: args.max_rms_px,
        full_frame_every: args.full_frame_every,
    };
    let tracker = Tracker::new(&camera, &map, opts)?;

    let child = if camera_from_robot.is_some() {
        "base_link"
    } else {
        "camera"
    };
    let mut mcap = match &args.mcap {
        Some(path) => Some(McapOut::for_poses(path, "/track/pose")?),
        None => None,
    };
    let mut out = TableWriter::create(args.output.as_deref())?;
    let mut header = vec!["frame".to_string(), "t_s".to_string()];
    header.extend(pose_headers(""));
    header.extend(
        [
            "markers",
            "detected",
            "rejected",
            "undecoded",
            "rms_px",
            "status",
        ]
        .map(String::from),
    );
    out.header(&header)?;
    let bar = progress(source.len_hint(), args.quiet, "tracking");
    let tick = || bar.inc(1);
    let mut tally = summary::Tally::default();
    track::track_frames(
        &mut source,
        &dictionary,
        &tracker,
        args.fps,
        &tick,
        &mut |f| {
            out.integer(f.frame as i64)?;
            out.number(f.t_s)?;
            let fp = &f.pose;
            match fp.world_from_camera {
                Some(p) => {
                    if let Some(t) = truth.as_ref().and_then(|t| t.get(&f.frame)) {
                        errors.add(&p, t);
                    }
                    let pose = match &camera_from_robot {
                        Some(cr) => p * cr,
                        None => p,
                    };
                    out.pose(&pose)?;
                    if let (Some(m), Some(t)) = (mcap.as_mut(), nanoseconds(f.t_s)) {
                        m.pose(t, "map", child, &pose)?;
                    }
                }
                None => {
                    for _ in 0..7 {
                        out.text("")?;
                    }
                }
            }
            tally.add(fp);
            out.integer(fp.markers as i64)?;
            out.integer(fp.detected as i64)?;
            out.integer(fp.rejected.total() as i64)?;
            out.integer(fp.undecoded as i64)?;
            if fp.rms_px.is_finite() {
                out.number(fp.rms_px)?;
            } else {
                out.text("")?;
            }
            out.text(fp.status.name())?;
            out.end_row()
        },
    )?;
    bar.finish_and_clear();
    out.finish()?;
    if let Some(m) = mcap {
        m.finish()?;
    }
    crate::warn_shortfall(&source);
    if !args.quiet {
        eprintln!("tarantula: {}", tally.summary(args.max_rms_px));
    }
    if let (Some(name), false) = (&args.truth, args.quiet) {
        eprintln!("tarantula: {}", errors.summary(name));
    }
    Ok(())
}
