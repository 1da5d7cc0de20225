//! `tarantula track map`: overlapping images or a video of markers -> marker map.

use crate::Corners;
use anyhow::Result;
use clap::Parser;
use rayon::prelude::*;
use std::io::Write;
use tarantula::cli::usage;
use tarantula::error::{Error, Location};
use tarantula::io::{self, Output, TableWriter};
use tarantula_vision::Pool;
use tarantula_vision::camera::Camera;
use tarantula_vision::image::Gray;
use tarantula_vision::map::builder::{self, Issue, Observation, Settings};
use tarantula_vision::markers::detect::Detector;
use tarantula_vision::markers::dictionary::{self, Dictionary};
use tarantula_vision::markers::placement::{self, CornerMethod};
use tarantula_vision::video::source::FrameSource;

/// Build a map of markers (all of one size) from overlapping views.
///
/// Every image (or every `--step`-th video frame) is searched for markers; their poses are
/// chained through the markers seen together and refined together by minimising the
/// reprojection error of every corner. The map frame is the origin marker's. Output: the
/// JSON map (`tarantula-marker-map/1` with poses, residuals, views and issues), optionally
/// the aruco/marker_mapper YAML map and a CSV point cloud of the corners
/// (`id,corner,x_m,y_m,z_m`). Markers and views left out are listed on stderr and in the map.
#[derive(Parser)]
pub struct Args {
    /// A folder of images, image files, one video, or a bag (--topic).
    #[arg(required = true)]
    inputs: Vec<String>,
    /// Camera intrinsics and distortion (OpenCV FileStorage YAML, as `track calibrate` writes;
    /// ROS camera_info YAML; a bag with a CameraInfo topic).
    #[arg(long, short)]
    camera: String,
    #[command(flatten)]
    bag: crate::BagArgs,
    /// Marker dictionary: a predefined name or a dictionary file.
    #[arg(long, short, default_value = dictionary::DEFAULT)]
    dictionary: String,
    /// Side of the markers' black square, mm (the paper's: 99.2).
    #[arg(long, default_value_t = 99.2)]
    marker_mm: f64,
    /// The side in m: the former spelling of --marker-mm.
    #[arg(long, hide = true, conflicts_with = "marker_mm")]
    marker_size_m: Option<f64>,
    /// Marker whose frame is the map frame (default: the best-measured marker, the one with
    /// the least corner RMS over the square root of its view count).
    #[arg(long)]
    origin: Option<u32>,
    /// JSON map; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Also write the map as aruco/marker_mapper YAML.
    #[arg(long)]
    yaml: Option<String>,
    /// Also write the corners as a point cloud (CSV: id, corner, x_m, y_m, z_m).
    #[arg(long)]
    points: Option<String>,
    /// Corner placement: edge-fitted sides (accurate) or OpenCV's cornerSubPix.
    #[arg(long, value_enum, default_value_t = Corners::Edges)]
    corners: Corners,
    /// An observation whose corners reproject worse than this (px) after refinement is
    /// left out (and reported).
    #[arg(long, default_value_t = 3.0)]
    max_rms_px: f64,
    /// Use every n-th frame of a video (or image).
    #[arg(long, default_value_t = 1)]
    step: u64,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Frames decoded and searched per parallel batch (bounded memory).
const BATCH: usize = 32;

pub fn run(args: Args) -> Result<()> {
    let marker_size = args.marker_size_m.unwrap_or(args.marker_mm / 1000.0);
    if !(marker_size > 0.0 && marker_size.is_finite()) {
        return Err(usage("--marker-mm must be a positive length"));
    }
    if !(args.max_rms_px > 0.0 && args.step > 0) {
        return Err(usage("--max-rms-px and --step must be positive"));
    }
    let dict = Dictionary::load(&args.dictionary)?;
    if let Some(id) = args.origin {
        dict.check_id(id)?;
    }
    let camera = args.bag.camera(&args.camera)?;
    let method = args.corners.method();
    let refinement = method.refinement();
    let mut source = FrameSource::open_with(&args.inputs, &args.bag.topic())?;
    // the views searched: every step-th frame or image
    let views = source.len_hint().div_ceil(args.step);
    let bar = io::progress(views, args.quiet, "detecting markers");
    let cells = dict.bits() + 2;
    let see = |detector: &Detector, view: usize, image: &Gray, name: &str| {
        check_size(&camera, image, name)?;
        let edges = match &method {
            CornerMethod::Edges(e) => Some(e),
            CornerMethod::Subpix(_) => None,
        };
        let (found, _) = placement::search_and_place(image, &camera, detector, cells, edges)?;
        let detections = found.markers;
        bar.inc(1);
        builder::observe(image, view, &detections, &camera, &method, cells)
    };
    let mut sources = Vec::new();
    let mut seen: Vec<(Vec<Observation>, usize)> = Vec::new();
    // One detector per worker thread, built once (OpenCV objects are not shared).
    let detectors = Pool::new(|| Detector::new(&dict, refinement))?;
    let detect_all = |items: Vec<(usize, Gray, String)>| -> tarantula::Result<Vec<_>> {
        items
            .into_par_iter()
            .map(|(view, image, name)| detectors.with(|d| see(d, view, &image, &name)))
            .collect()
    };
    if let Some(files) = source.image_files() {
        let files: Vec<String> = files.iter().step_by(args.step as usize).cloned().collect();
        for (b, chunk) in files.chunks(BATCH).enumerate() {
            let images = chunk
                .par_iter()
                .enumerate()
                .map(|(i, f)| Ok((b * BATCH + i, Gray::read(f)?, f.clone())))
                .collect::<tarantula::Result<Vec<_>>>()?;
            seen.extend(detect_all(images)?);
        }
        sources = files;
    } else {
        let name = source.name();
        let mut next = 0;
        loop {
            let mut batch = Vec::new();
            let n = source.read_video(next, BATCH, &mut batch)?;
            if n == 0 {
                break;
            }
            next += n as u64;
            let mut items = Vec::new();
            for frame in batch.into_iter().filter(|f| f.index % args.step == 0) {
                let label = format!("{name} frame {}", frame.index);
                items.push((sources.len(), frame.image, label.clone()));
                sources.push(label);
            }
            seen.extend(detect_all(items)?);
        }
        if next == 0 {
            return Err(Error::input(Location::file(name), "the video has no frames").into());
        }
        crate::warn_shortfall(&source);
    }
    bar.finish_and_clear();
    let mut observations = Vec::new();
    let mut unplaced = Vec::new();
    let mut fallback = 0;
    for (view, (obs, subpix)) in seen.into_iter().enumerate() {
        if obs.is_empty() {
            unplaced.push(Issue::Unplaced { view });
        }
        observations.extend(obs);
        fallback += subpix;
    }
    if observations.is_empty() {
        return Err(Error::input(
            Location::file(source.name()),
            format!(
                "no {} markers found in {} views",
                dict.name(),
                sources.len()
            ),
        )
        .into());
    }
    if let Some((view, id)) = builder::repeated_id(&observations) {
        return Err(Error::input(
            Location::file(sources[view].clone()),
            format!("marker id {id} is seen twice: every marker of a map needs its own id"),
        )
        .into());
    }
    let settings = Settings {
        marker_size,
        origin: args.origin,
        focal_px: 0.5 * (camera.fx + camera.fy),
        max_rms_px: args.max_rms_px,
    };
    let mut built = builder::build(&observations, &settings)?;
    built.add_issues(unplaced);
    let doc = built.doc(&args.dictionary, &sources);
    for issue in &doc.issues {
        eprintln!("tarantula: warning: {}", issue.message);
    }
    // Every output is written to a temporary file first and moved into place at the end.
    let mut pending = Vec::new();
    if let Some(path) = &args.yaml {
        let mut out = Output::create(Some(path))?;
        out.write_all(built.aruco_yaml(&args.dictionary).as_bytes())
            .map_err(|e| Error::io(path.clone(), e))?;
        pending.push(out);
    }
    let mut points = match &args.points {
        Some(path) => {
            let mut out = TableWriter::create(Some(path))?;
            builder::write_points(&mut out, &built)?;
            Some(out)
        }
        None => None,
    };
    // keys sorted (through a JSON value) and numbers as every document writes them
    let out = io::json_output(args.output.as_deref(), &serde_json::to_value(&doc)?)?;
    for p in pending {
        p.commit()?;
    }
    if let Some(p) = points.take() {
        p.finish()?;
    }
    out.commit()?;
    if !args.quiet {
        eprintln!(
            "tarantula: {} markers from {} of {} views, {:.3} px RMS{}",
            built.markers.len(),
            built.views.len(),
            sources.len(),
            built.rms_px,
            if fallback > 0 {
                format!(" ({fallback} observations with cornerSubPix corners: edges not fitted)")
            } else {
                String::new()
            }
        );
    }
    Ok(())
}

/// The image must have the size the camera was calibrated for.
fn check_size(camera: &Camera, image: &Gray, name: &str) -> tarantula::Result<()> {
    match camera.size {
        Some((w, h)) if (w as usize, h as usize) != (image.width, image.height) => {
            Err(Error::input(
                Location::file(name),
                format!(
                    "image is {} x {} px, the camera file is for {w} x {h}",
                    image.width, image.height
                ),
            ))
        }
        _ => Ok(()),
    }
}
