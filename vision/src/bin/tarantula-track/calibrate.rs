//! `tarantula track calibrate`: camera intrinsics and distortion from board views.

use anyhow::Result;
use clap::Parser;
use rayon::prelude::*;
use tarantula::cli::{grid, is_positive, usage};
use tarantula::io::{TableWriter, progress};
use tarantula_vision::Pool;
use tarantula_vision::calibrate::{self, Board, BoardDetector, CalibrateOptions, ViewStatus};
use tarantula_vision::image::Gray;
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::video::source::FrameSource;

/// Calibrate a camera from images (a folder or files) or a video of a chessboard or a
/// ChArUco board.
///
/// Output: OpenCV FileStorage YAML with image_width, image_height, camera_matrix,
/// distortion_coefficients (k1 k2 p1 p2 k3), rms_px, views_used, per_view_errors_px. The
/// per-view report (stderr, or --report CSV: view, status, error_px, reason) names every
/// rejected view and why.
#[derive(Parser)]
pub struct Args {
    /// Image files, a folder of images, or a video.
    #[arg(required = true)]
    input: Vec<String>,
    /// Chessboard inner corners, across x down (e.g. 9x6; no default: this or --charuco).
    #[arg(long, conflicts_with = "charuco", required_unless_present = "charuco")]
    chessboard: Option<String>,
    /// ChArUco squares, across x down (e.g. 5x7; no default: this or --chessboard).
    #[arg(long)]
    charuco: Option<String>,
    /// Square side, mm (the paper's chessboard: 7.8).
    #[arg(long)]
    square_mm: f64,
    /// ChArUco marker side, mm (no default: required with --charuco).
    #[arg(long)]
    marker_mm: Option<f64>,
    /// ChArUco dictionary (name or file).
    #[arg(long, short, default_value = "DICT_6X6_250")]
    dictionary: String,
    /// Output camera file (YAML).
    #[arg(long, short)]
    output: String,
    /// Also write a per-view report CSV (view, status, error_px, reason).
    #[arg(long)]
    report: Option<String>,
    /// Also write the camera as ROS camera_info YAML (camera_name: the file's stem).
    #[arg(long)]
    camera_info: Option<String>,
    /// Use every n-th frame of a video (images: all of them).
    #[arg(long, default_value_t = 1)]
    step: u64,
    /// Reject a view whose error exceeds this (px) and 3x the median view's.
    #[arg(long, default_value_t = 1.0)]
    reject_px: f64,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: Args) -> Result<()> {
    if !is_positive(args.square_mm) || args.step == 0 || !is_positive(args.reject_px) {
        return Err(usage(
            "--square-mm, --step and --reject-px must be positive",
        ));
    }
    let square = args.square_mm / 1000.0;
    let board = match (&args.chessboard, &args.charuco) {
        (Some(c), _) => {
            let (cols, rows) = grid(c, "--chessboard")?;
            Board::Chessboard { cols, rows, square }
        }
        (None, Some(c)) => {
            let (squares_x, squares_y) = grid(c, "--charuco")?;
            let marker = args
                .marker_mm
                .filter(|&m| m > 0.0 && m < args.square_mm)
                .ok_or_else(|| {
                    usage("--charuco needs --marker-mm, positive and smaller than --square-mm")
                })?;
            Board::Charuco {
                squares_x,
                squares_y,
                square,
                marker: marker / 1000.0,
                dictionary: Dictionary::load(&args.dictionary)?,
            }
        }
        (None, None) => return Err(usage("give --chessboard or --charuco")),
    };
    let mut source = FrameSource::open(&args.input)?;
    let detectors = Pool::new(|| BoardDetector::new(&board))?;
    let total = match source.image_files() {
        Some(files) => files.len() as u64,
        None => source.len_hint().div_ceil(args.step),
    };
    let bar = progress(total, args.quiet, "finding the board");
    // (name, image size, points or reason)
    type Found = (
        String,
        (u32, u32),
        std::result::Result<calibrate::ViewPoints, String>,
    );
    let find = |name: String, img: &Gray| -> tarantula::Result<Found> {
        let size = (img.width as u32, img.height as u32);
        let r = detectors.with(|d| d.find(img))?;
        bar.inc(1);
        Ok((name, size, r))
    };
    let found: Vec<Found> = match source.image_files() {
        Some(files) => files
            .par_iter()
            .map(|f| find(f.clone(), &Gray::read(f)?))
            .collect::<tarantula::Result<_>>()?,
        None => {
            let mut all = Vec::new();
            let mut batch = Vec::new();
            let mut next = 0;
            loop {
                batch.clear();
                let n = source.read_video(next, 32, &mut batch)?;
                if n == 0 {
                    break;
                }
                next += n as u64;
                let picked: Vec<_> = batch.iter().filter(|f| f.index % args.step == 0).collect();
                let r: Vec<Found> = picked
                    .par_iter()
                    .map(|f| find(format!("frame {}", f.index), &f.image))
                    .collect::<tarantula::Result<_>>()?;
                all.extend(r);
            }
            if next == 0 {
                anyhow::bail!("{}: the video has no frames", source.name());
            }
            crate::warn_shortfall(&source);
            all
        }
    };
    bar.finish_and_clear();
    let size = found[0].1;
    let names: Vec<String> = found.iter().map(|f| f.0.clone()).collect();
    let views = found
        .into_iter()
        .map(|(_, s, r)| {
            if s == size {
                r
            } else {
                Err(format!(
                    "image size {}x{} differs from {}x{}",
                    s.0, s.1, size.0, size.1
                ))
            }
        })
        .collect();
    let opts = CalibrateOptions {
        reject_px: args.reject_px,
        ..Default::default()
    };
    let cal = calibrate::calibrate(views, size, &opts)?;
    let errors: Vec<f64> = cal
        .views
        .iter()
        .filter_map(|v| match v {
            ViewStatus::Used(e) => Some(*e),
            ViewStatus::Rejected(_) => None,
        })
        .collect();
    let extra = vec![
        format!("rms_px: {}", tarantula_vision::camera::num(cal.rms_px)),
        format!("views_used: {}", errors.len()),
        format!(
            "per_view_errors_px: !!opencv-matrix\n   rows: {}\n   cols: 1\n   dt: d\n   data: [ {} ]",
            errors.len(),
            errors
                .iter()
                .map(|&e| tarantula_vision::camera::num(e))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ];
    let mut report = match &args.report {
        Some(p) => {
            let mut t = TableWriter::create(Some(p))?;
            t.header(&["view", "status", "error_px", "reason"])?;
            Some(t)
        }
        None => None,
    };
    for (name, v) in names.iter().zip(&cal.views) {
        let (status, err, reason) = match v {
            ViewStatus::Used(e) => ("used", Some(*e), ""),
            ViewStatus::Rejected(r) => ("rejected", None, r.as_str()),
        };
        if let Some(t) = report.as_mut() {
            t.text(name)?;
            t.text(status)?;
            match err {
                Some(e) => t.number(e)?,
                None => t.text("")?,
            }
            t.text(reason)?;
            t.end_row()?;
        }
        if !args.quiet && report.is_none() {
            match err {
                Some(e) => eprintln!("{name}: used, {e:.3} px"),
                None => eprintln!("{name}: rejected: {reason}"),
            }
        }
    }
    cal.camera.save(&args.output, &extra)?;
    if let Some(path) = &args.camera_info {
        use std::io::Write;
        let name = std::path::Path::new(path)
            .file_stem()
            .map_or("camera".into(), |s| s.to_string_lossy().to_string());
        let mut out = tarantula::io::Output::create(Some(path))?;
        out.write_all(
            tarantula_vision::camera::camera_info::to_yaml(&cal.camera, &name).as_bytes(),
        )
        .map_err(|e| tarantula::error::Error::io(path.as_str(), e))?;
        out.commit()?;
    }
    if let Some(t) = report {
        t.finish()?;
    }
    if !args.quiet {
        let c = &cal.camera;
        eprintln!(
            "tarantula: {} of {} views used, RMS {:.4} px, fx {:.2} fy {:.2} cx {:.2} cy {:.2}",
            errors.len(),
            names.len(),
            cal.rms_px,
            c.fx,
            c.fy,
            c.cx,
            c.cy
        );
    }
    Ok(())
}
