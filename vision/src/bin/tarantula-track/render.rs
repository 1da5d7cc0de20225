//! `tarantula track render`: synthetic camera frames of a marker map or a chessboard.

use anyhow::Result;
use clap::Parser;
use rand::SeedableRng;
use rayon::prelude::*;
use tarantula::cli::usage;
use tarantula::cli::{is_non_negative, is_positive};
use tarantula::io::{TableWriter, pose_headers, progress};
use tarantula_vision::camera::Camera;
use tarantula_vision::map::marker_map::MarkerMap;
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::render::{self, Pattern, RayGrid, RenderOptions, Scene, Target};
use tarantula_vision::track::read_poses;
use tarantula_vision::video::sink::FrameSink;

/// Render what a camera sees of a marker map (or a chessboard) from every pose of a table.
///
/// Poses: a table with x_m, y_m, z_m, qw, qx, qy, qz (camera frame -> map frame; camera x
/// right, y down, z forward), optional frame and t_s. Output: a folder of PNG frames
/// (frame_000000.png, ...) with truth.csv inside, or a video (by extension: .avi, .mkv, .mp4,
/// ...) with <name>.truth.csv beside it. truth.csv columns: frame, t_s, x_m, y_m, z_m, qw,
/// qx, qy, qz.
#[derive(Parser)]
pub struct Args {
    /// Camera file (OpenCV FileStorage YAML with image_width and image_height).
    #[arg(long, short)]
    camera: String,
    /// Marker map to render (tarantula-marker-map/1 JSON; no default: this or --chessboard).
    #[arg(
        long,
        short_alias = 'm',
        required_unless_present = "chessboard",
        conflicts_with = "chessboard"
    )]
    map: Option<String>,
    /// A chessboard instead of a map (no default: this or --map): inner corners across x down
    /// (e.g. 9x6: 10x7 squares),
    /// its top-left outer corner at the origin, x right, y up (poses in that frame).
    #[arg(long)]
    chessboard: Option<String>,
    /// Chessboard square side, mm.
    #[arg(long, default_value_t = 7.8)]
    square_mm: f64,
    /// Camera poses (CSV).
    #[arg(long, short)]
    poses: String,
    /// Output folder or video file.
    #[arg(long, short)]
    output: String,
    /// Frame rate of a video, and of t_s when the pose table has none.
    #[arg(long, default_value_t = 40.0)]
    fps: f64,
    /// Video codec (four characters): FFV1 is lossless.
    #[arg(long, default_value = "FFV1")]
    fourcc: String,
    /// Gaussian blur sigma, px.
    #[arg(long, default_value_t = 0.8)]
    blur_px: f64,
    /// Sensor noise sigma, grey levels.
    #[arg(long, default_value_t = 2.0)]
    noise: f64,
    /// Exposure factor (1: white paper at grey level 220).
    #[arg(long, default_value_t = 1.0)]
    exposure: f64,
    /// Grey level behind the markers (at exposure 1).
    #[arg(long, default_value_t = 110.0)]
    background: f64,
    /// Texture on what lies behind the markers: its standard deviation, grey levels (0:
    /// uniform). A random field over the world's directions, as a distant wall or clutter.
    #[arg(long, default_value_t = 0.0)]
    texture: f64,
    /// The texture's grain: the spacing of its random levels, px.
    #[arg(long, default_value_t = 3.0)]
    texture_px: f64,
    /// Length of a straight motion blur, px (0: none).
    #[arg(long, default_value_t = 0.0)]
    motion_px: f64,
    /// Direction of the motion blur in the image, deg from the x axis towards y.
    #[arg(long, default_value_t = 0.0)]
    motion_deg: f64,
    /// White card margin around each marker, in marker cells.
    #[arg(long, default_value_t = 1.0)]
    margin_cells: f64,
    /// Refuse pose tables of more rows than this (each row is a frame: some 1.3 MB of
    /// pixels at 1280 x 1024).
    #[arg(long, default_value_t = 100_000)]
    max_rows: u64,
    /// Seed of the noise (frames are reproducible).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: Args) -> Result<()> {
    if !is_positive(args.fps)
        || !is_non_negative(args.blur_px)
        || !is_non_negative(args.noise)
        || !is_positive(args.exposure)
        || !is_non_negative(args.texture)
        || !is_non_negative(args.motion_px)
        || !args.motion_deg.is_finite()
        || !(args.texture_px >= 0.5 && args.texture_px.is_finite())
    {
        return Err(usage(
            "--fps and --exposure must be positive, --blur-px, --noise, --texture and \
             --motion-px not negative, --texture-px at least 0.5, --motion-deg finite",
        ));
    }
    let camera = Camera::load(&args.camera)?;
    let size = camera
        .require_size()
        .map_err(|e| anyhow::anyhow!("{}: {}", args.camera, e))?;
    let scene = match (&args.map, &args.chessboard) {
        (Some(m), _) => {
            let map = MarkerMap::load(m)?;
            let dict = Dictionary::load(&map.dictionary)?;
            map.check_ids(m, &dict)?;
            Scene::from_map(&map, dict, args.margin_cells)?
        }
        (None, Some(spec)) => {
            let (cols, rows) = tarantula::cli::grid(spec, "--chessboard")?;
            if !is_positive(args.square_mm) {
                return Err(usage("--square-mm must be positive"));
            }
            Scene {
                targets: vec![Target {
                    pose: nalgebra::Isometry3::identity(),
                    pattern: Pattern::Chessboard {
                        cols: cols + 1,
                        rows: rows + 1,
                        square: args.square_mm / 1000.0,
                    },
                }],
                dictionary: Dictionary::load(tarantula_vision::markers::dictionary::DEFAULT)?,
            }
        }
        (None, None) => return Err(usage("give --map or --chessboard")),
    };
    tarantula_vision::image::check_pixels(&args.camera, size.0.into(), size.1.into())?;
    let poses = read_poses(Some(&args.poses))?;
    if poses.is_empty() {
        anyhow::bail!("{}: the pose table has no poses", args.poses);
    }
    if poses.len() as u64 > args.max_rows {
        anyhow::bail!(
            "{}: {} poses, more frames than --max-rows ({}): raise --max-rows to render them all",
            args.poses,
            poses.len(),
            args.max_rows
        );
    }
    let opts = RenderOptions {
        exposure: args.exposure,
        blur_px: args.blur_px,
        noise: args.noise,
        background: args.background,
        texture: args.texture,
        texture_px: args.texture_px,
        motion_px: args.motion_px,
        motion_deg: args.motion_deg,
        ..Default::default()
    };
    let rays = RayGrid::new(&camera)?;
    let mut sink = FrameSink::create(&args.output, size, args.fps, &args.fourcc)?;
    let truth_path = match sink.folder_path("truth.csv") {
        Some(p) => p.to_string_lossy().to_string(),
        None => {
            let p = std::path::Path::new(&args.output);
            p.with_extension("truth.csv").to_string_lossy().to_string()
        }
    };
    let mut truth = TableWriter::create(Some(&truth_path))?;
    let mut header = vec!["frame".to_string(), "t_s".to_string()];
    header.extend(pose_headers(""));
    truth.header(&header)?;

    let bar = progress(poses.len() as u64, args.quiet, "rendering");
    for (b, chunk) in poses.chunks(16).enumerate() {
        let frames: Vec<_> = chunk
            .par_iter()
            .enumerate()
            .map(|(i, row)| {
                let index = (b * 16 + i) as u64;
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
                    args.seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15),
                );
                let img = render::render(&camera, &rays, &scene, &row.pose, &opts, &mut rng);
                bar.inc(1);
                img
            })
            .collect();
        for (i, (row, img)) in chunk.iter().zip(frames).enumerate() {
            let index = (b * 16 + i) as u64;
            sink.write(index, &img?)?;
            truth.integer(index as i64)?;
            truth.number(row.t_s.unwrap_or(index as f64 / args.fps))?;
            truth.pose(&row.pose)?;
            truth.end_row()?;
        }
    }
    bar.finish_and_clear();
    truth.finish()?;
    sink.commit()?;
    Ok(())
}
