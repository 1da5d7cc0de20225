//! Pictures of the toolkit's files: workspace clouds, robot poses, trajectories, joint fits,
//! identified-vs-nominal comparisons, wheel commands, paths and marker maps.
//!
//! Every figure implements [`Figure`]; [`render`] draws it to PNG or SVG (picked by the output
//! file's extension) with the font shipped in `data/fonts/`, so no display and no system font
//! is needed. Output files are written atomically.

pub mod axes;
pub mod comparison;
pub mod data;
pub mod dense;
pub mod fit_report;
pub mod joint_fit;
pub mod legend;
pub mod map;
pub mod path;
pub mod pose;
pub mod scene;
pub mod stance;
pub mod trajectory;
pub mod typeset;
pub mod wheels;
pub mod workspace;

use crate::error::{Error, Location, Result};
use crate::io::Output;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::io::Write;

/// The font every figure uses, registered under the family name [`FONT`].
const FONT_BYTES: &[u8] = include_bytes!("../../data/fonts/DejaVuSans.ttf");

/// Font family name of the embedded font.
pub const FONT: &str = "sans-serif";

/// Errors while drawing (backend or layout failures, never bad user data).
pub type DrawError = Box<dyn std::error::Error + Send + Sync>;

/// Result of drawing.
pub type DrawResult<T = ()> = std::result::Result<T, DrawError>;

/// A drawing backend whose errors can be boxed.
pub trait Backend: DrawingBackend<ErrorType: 'static> {}

impl<T: DrawingBackend<ErrorType: 'static>> Backend for T {}

/// A picture that can be drawn on any backend.
pub trait Figure {
    /// Draws the whole picture on `root` (already filled white); `format` lets large point
    /// clouds pick how finely to bin (see [`dense`]).
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult;
}

/// Output file format, chosen by the extension of the output path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Raster image (PNG).
    Png,
    /// Vector image (SVG).
    Svg,
}

impl Format {
    /// The format named by `path`'s extension (`.png` or `.svg`, any case).
    pub fn from_path(path: &str) -> Result<Format> {
        let ext = std::path::Path::new(path)
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(Error::input(
                Location::file(path),
                "unknown image format: the output file must end in .png or .svg (or give --format)",
            )),
        }
    }
}

/// Image size in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Width (px).
    pub width: u32,
    /// Height (px).
    pub height: u32,
}

impl Size {
    /// Smallest and largest accepted side (px).
    pub const LIMITS: (u32, u32) = (200, 10_000);

    /// Parses `WxH` (e.g. `1200x800`), each side within [`Size::LIMITS`].
    pub fn parse(text: &str) -> std::result::Result<Size, String> {
        let (w, h) = text.split_once(['x', 'X']).ok_or_else(|| {
            format!("expected WIDTHxHEIGHT in pixels (e.g. 1200x800), found '{text}'")
        })?;
        let side = |s: &str| {
            s.trim()
                .parse::<u32>()
                .ok()
                .filter(|v| (Self::LIMITS.0..=Self::LIMITS.1).contains(v))
                .ok_or_else(|| {
                    format!(
                        "image side '{s}' must be a whole number of pixels from {} to {}",
                        Self::LIMITS.0,
                        Self::LIMITS.1
                    )
                })
        };
        Ok(Size {
            width: side(w)?,
            height: side(h)?,
        })
    }
}

impl Default for Size {
    fn default() -> Self {
        Size {
            width: 1200,
            height: 900,
        }
    }
}

/// Registers the embedded font (once per process).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in and known to parse; a failure would leave text undrawn
        // and be caught by the drawing error below.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

/// Draws `figure` to `path` (`.png` or `.svg`) at `size`, atomically: the file appears only
/// when the picture is complete.
pub fn render<F: Figure>(figure: &F, path: &str, size: Size) -> Result<()> {
    render_as(figure, path, Format::from_path(path)?, size)
}

/// Like [`render`] in a given format, whatever the path's extension (`-` is stdout).
pub fn render_as<F: Figure>(figure: &F, path: &str, format: Format, size: Size) -> Result<()> {
    register_font();
    let mut output = Output::create(Some(path))?;
    let failed = |e: DrawError| Error::io(path, std::io::Error::other(e.to_string()));
    let (w, h) = (size.width, size.height);
    match format {
        Format::Png => {
            let mut pixels = vec![0u8; w as usize * h as usize * 3];
            draw_on(
                typeset::Typeset(BitMapBackend::with_buffer(&mut pixels, (w, h))),
                figure,
                format,
            )
            .map_err(failed)?;
            write_png(&mut output, &pixels, size).map_err(|e| Error::io(path, e))?;
        }
        Format::Svg => {
            let mut text = String::new();
            draw_on(SVGBackend::with_string(&mut text, (w, h)), figure, format).map_err(failed)?;
            output
                .write_all(text.as_bytes())
                .map_err(|e| Error::io(path, e))?;
        }
    }
    output.commit()
}

fn draw_on<DB: Backend, F: Figure>(backend: DB, figure: &F, format: Format) -> DrawResult {
    let root = backend.into_drawing_area();
    root.fill(&WHITE)?;
    figure.draw(&root, format)?;
    root.present()?;
    Ok(())
}

fn write_png(out: &mut impl Write, rgb: &[u8], size: Size) -> std::io::Result<()> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    PngEncoder::new_with_quality(out, CompressionType::Best, FilterType::Adaptive)
        .write_image(rgb, size.width, size.height, image::ColorType::Rgb8)
        .map_err(std::io::Error::other)
}

/// Colours of categorical series (legs, files, joints), in order: enough that the 16 joints
/// of a four-leg robot (Fig. 14) or 20 categories each get their own; any two are at least
/// 19 apart in CIE76 Lab distance.
pub const PALETTE: [RGBColor; 20] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 128),
    RGBColor(128, 0, 0),
    RGBColor(0, 128, 128),
    RGBColor(95, 0, 160),
    RGBColor(204, 163, 0),
    RGBColor(0, 100, 0),
    RGBColor(220, 20, 140),
    RGBColor(170, 110, 40),
    RGBColor(120, 120, 255),
    RGBColor(0, 200, 120),
    RGBColor(255, 160, 122),
];

/// The colour of series `i`.
pub fn series_color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A perceptually ordered colour for `t` in [0, 1] (viridis, linearly interpolated).
pub fn ramp(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn size_parses_and_rejects() {
        assert_eq!(
            Size::parse("640x480"),
            Ok(Size {
                width: 640,
                height: 480
            })
        );
        assert!(Size::parse("640").is_err());
        assert!(Size::parse("0x480").is_err());
        assert!(Size::parse("640x99999").is_err());
        assert!(Size::parse("axb").is_err());
    }

    #[test]
    fn format_by_extension() {
        assert_eq!(Format::from_path("a/b.PNG").unwrap(), Format::Png);
        assert_eq!(Format::from_path("b.svg").unwrap(), Format::Svg);
        assert!(Format::from_path("b.jpg").is_err());
        assert!(Format::from_path("b").is_err());
    }

    #[test]
    fn ramp_ends() {
        assert_eq!(ramp(0.0), RGBColor(68, 1, 84));
        assert_eq!(ramp(1.0), RGBColor(253, 231, 37));
        assert_eq!(ramp(f64::NAN), ramp(0.0));
    }
}
