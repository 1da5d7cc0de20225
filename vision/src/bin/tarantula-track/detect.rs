//! `tarantula track detect`: marker corners of every image or video frame, as a table.

use crate::Corners;
use anyhow::Result;
use clap::Parser;
use tarantula::io::{TableWriter, progress};
use tarantula_vision::Pool;
use tarantula_vision::camera::Camera;
use tarantula_vision::markers::detect::{Detector, mean_side};
use tarantula_vision::markers::dictionary::{self, Dictionary};
use tarantula_vision::markers::placement::{self, Placed};
use tarantula_vision::track::CornerMethod;
use tarantula_vision::video::frames::process_frames;
use tarantula_vision::video::image_file::write_mat;
use tarantula_vision::video::source::FrameSource;

/// Detect markers and place their corners in images, folders of images or a video.
///
/// Output columns: source (image file or video), frame (0-based), id, corner (0-3, OpenCV
/// order: top-left, top-right, bottom-right, bottom-left), x_px, y_px (in the image as it is,
/// distortion included), side_px (the marker's mean side), method (`edges`, or `subpix` where
/// the edges cannot be fitted or with --corners subpix), residual_px (RMS distance of the edge
/// points from the fitted sides; empty for subpix). The closing line counts the frames, the
/// markers and the quadrilaterals that look like markers but show none of the dictionary
/// (undecoded).
#[derive(Parser)]
pub struct Args {
    /// A video file, a folder of images (sorted by name), image files, or a bag (--topic).
    #[arg(required = true)]
    input: Vec<String>,
    /// Marker dictionary: a predefined name or a dictionary file.
    #[arg(long, short, default_value = dictionary::DEFAULT)]
    dictionary: String,
    /// Camera file: the edges are then straightened by its distortion (default: none, the
    /// image taken as distortion-free).
    #[arg(long, short)]
    camera: Option<String>,
    #[command(flatten)]
    bag: crate::BagArgs,
    /// Corner placement: edge-fitted lines, or OpenCV's cornerSubPix (the plain loop).
    #[arg(long, value_enum, default_value_t = Corners::Edges)]
    corners: Corners,
    /// Output table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Also draw the markers on each image: a folder of PNG files (created if needed).
    #[arg(long)]
    overlay: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// One frame's markers.
struct Found {
    source: String,
    markers: Vec<(u32, Placed, [nalgebra::Point2<f64>; 4])>,
    /// Quadrilaterals that look like markers but show none of the dictionary.
    undecoded: usize,
}

pub fn run(args: Args) -> Result<()> {
    let dict = Dictionary::load(&args.dictionary)?;
    let camera = args
        .camera
        .as_deref()
        .map(|c| args.bag.camera(c))
        .transpose()?;
    let method = args.corners.method();
    let edges = match &method {
        CornerMethod::Edges(e) => Some(e.clone()),
        CornerMethod::Subpix(_) => None,
    };
    let refinement = method.refinement();
    let detectors = Pool::new(|| Detector::new(&dict, refinement))?;
    let cells = dict.bits() + 2;
    if let Some(dir) = &args.overlay {
        std::fs::create_dir_all(dir).map_err(|e| tarantula::error::Error::io(dir.as_str(), e))?;
    }
    let mut source = FrameSource::open_with(&args.input, &args.bag.topic())?;
    let bar = progress(source.len_hint(), args.quiet, "detecting");
    let work = |frame: &tarantula_vision::video::source::Frame,
                name: &str|
     -> tarantula::Result<Found> {
        let image = &frame.image;
        let cam = match &camera {
            Some(c) => {
                c.check_image_size(image.width, image.height, name)?;
                c.clone()
            }
            None => Camera::pinhole(image.width as u32, image.height as u32, 1.0, 1.0, 0.0, 0.0),
        };
        let (found, placed) = detectors
            .with(|d| placement::search_and_place(image, &cam, d, cells, edges.as_ref()))?;
        let markers: Vec<_> = found
            .markers
            .iter()
            .zip(placed)
            .map(|(d, p)| (d.id, p, p.pixels(&cam)))
            .collect();
        if let Some(dir) = &args.overlay {
            let stem = std::path::Path::new(name)
                .file_stem()
                .map_or("frame".into(), |s| s.to_string_lossy().to_string());
            let path = std::path::Path::new(dir).join(format!("{stem}_{:06}.png", frame.index));
            let corners: Vec<_> = markers.iter().map(|(id, _, c)| (*id, *c)).collect();
            write_mat(&path.to_string_lossy(), &image.overlay(&corners)?)?;
        }
        bar.inc(1);
        Ok(Found {
            source: name.to_string(),
            markers,
            undecoded: found.undecoded.len(),
        })
    };
    let mut out = TableWriter::create(args.output.as_deref())?;
    out.header(&[
        "source",
        "frame",
        "id",
        "corner",
        "x_px",
        "y_px",
        "side_px",
        "method",
        "residual_px",
    ])?;
    let (mut n_markers, mut n_subpix, mut n_undecoded) = (0usize, 0usize, 0usize);
    let n = process_frames(&mut source, &work, &mut |frame, _, found| {
        n_undecoded += found.undecoded;
        for (id, placed, pixels) in &found.markers {
            n_markers += 1;
            n_subpix += usize::from(placed.placement == placement::Placement::Subpix);
            let side = mean_side(pixels);
            for (k, p) in pixels.iter().enumerate() {
                out.text(&found.source)?;
                out.integer(frame as i64)?;
                out.integer(i64::from(*id))?;
                out.integer(k as i64)?;
                out.number(p.x)?;
                out.number(p.y)?;
                out.number(side)?;
                out.text(placed.placement.name())?;
                match placed.residual_px {
                    Some(r) => out.number(r)?,
                    None => out.text("")?,
                }
                out.end_row()?;
            }
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    out.finish()?;
    crate::warn_shortfall(&source);
    if !args.quiet {
        eprintln!(
            "tarantula: {n} frames, {n_markers} markers ({n_subpix} with cornerSubPix corners), \
             {n_undecoded} undecoded"
        );
    }
    Ok(())
}
