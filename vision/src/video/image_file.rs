//! Image files: any PNG, JPEG, BMP, TIFF or PNM file read as grey (colour with OpenCV's
//! weights, so that the grey is the one `cv::imread(..., IMREAD_GRAYSCALE)` gives, to a
//! level), and grey or colour images written by their file extension, atomically.

use crate::image::{Gray, bgr_to_grey, check_pixels_at};
use image::{DynamicImage, ExtendedColorType, ImageFormat};
use tarantula::error::{Error, Location, Result};

/// JPEG quality of written files (OpenCV's default).
const JPEG_QUALITY: u8 = 95;

impl Gray {
    /// Reads an image file as grey; unreadable or missing files are input errors. A PNG is
    /// decoded by the `png` crate straight into the grey image (for a grey PNG, what
    /// `track render` writes and mono cameras give, with no copy), a JPEG's luminance alone
    /// by `zune-jpeg` (as OpenCV's grey reading decodes it), any other format by the `image`
    /// crate; the format is told by the file's contents, not its name. An image over
    /// [`crate::image::MAX_PIXELS`] is refused from its header.
    pub fn read(path: &str) -> Result<Gray> {
        let p = std::path::Path::new(path);
        if !p.is_file() {
            let what = if p.is_dir() {
                "is a folder, expected an image file"
            } else {
                "no such image file"
            };
            return Err(Error::input(Location::file(path), what));
        }
        let mut bytes = Vec::new();
        // through the toolkit's input: a gzip-compressed file is named as such
        std::io::Read::read_to_end(&mut tarantula::io::open_input(Some(path))?, &mut bytes)
            .map_err(|e| Error::io(path, e))?;
        Gray::decode(&bytes, Location::file(path))
    }

    /// Decodes an image file's bytes (as [`Gray::read`] does) as grey; `at` names them in
    /// messages.
    pub fn decode(bytes: &[u8], at: Location) -> Result<Gray> {
        let unreadable = |e: &dyn std::fmt::Display| {
            Error::input(at.clone(), format!("cannot read the image: {e}"))
        };
        let (width, height) = image::ImageReader::new(std::io::Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| unreadable(&e))?
            .into_dimensions()
            .map_err(|e| unreadable(&e))?;
        check_pixels_at(at.clone(), width.into(), height.into())?;
        if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
            return read_png(bytes).map_err(|e| unreadable(&e));
        }
        if bytes.starts_with(&[0xff, 0xd8, 0xff]) {
            return read_jpeg(bytes).map_err(|e| unreadable(&e));
        }
        let image = image::load_from_memory(bytes).map_err(|e| unreadable(&e))?;
        Ok(grey_of(image))
    }

    /// Encodes the image in the format `ext` names (`.png`, `png`, `.jpg`, ...).
    pub fn encode(&self, ext: &str) -> Result<Vec<u8>> {
        encode(
            ext,
            &self.data,
            self.width,
            self.height,
            ExtendedColorType::L8,
        )
        .map_err(|e| Error::input(Location::default(), e))
    }

    /// Writes the image atomically; the format follows the extension (`.png`, `.jpg`, ...).
    pub fn write(&self, path: &str) -> Result<()> {
        write_pixels(
            path,
            &self.data,
            self.width,
            self.height,
            ExtendedColorType::L8,
        )
    }
}

/// Writes 8-bit RGB pixels (row-major, `width * height * 3`) atomically as the image format
/// `path`'s extension names.
pub fn write_rgb(path: &str, rgb: &[u8], width: usize, height: usize) -> Result<()> {
    write_pixels(path, rgb, width, height, ExtendedColorType::Rgb8)
}

/// Writes an 8-bit OpenCV image (grey, BGR or BGRA, as OpenCV's drawing makes them)
/// atomically as the image format `path`'s extension names.
pub fn write_mat(path: &str, m: &opencv::core::Mat) -> Result<()> {
    use opencv::prelude::*;
    let bad = || Error::input(Location::file(path), "cannot write this image (not 8-bit)");
    let (w, h) = (m.cols().max(0) as usize, m.rows().max(0) as usize);
    if m.depth() != opencv::core::CV_8U || !m.is_continuous() {
        return Err(bad());
    }
    let bytes = m.data_bytes().map_err(|_| bad())?;
    match m.channels() {
        1 => write_pixels(path, bytes, w, h, ExtendedColorType::L8),
        c @ (3 | 4) => {
            let rgb: Vec<u8> = bytes
                .chunks_exact(c as usize)
                .flat_map(|p| [p[2], p[1], p[0]])
                .collect();
            write_rgb(path, &rgb, w, h)
        }
        _ => Err(bad()),
    }
}

fn write_pixels(
    path: &str,
    pixels: &[u8],
    width: usize,
    height: usize,
    colour: ExtendedColorType,
) -> Result<()> {
    use std::io::Write;
    let ext = std::path::Path::new(path)
        .extension()
        .map(|e| e.to_string_lossy().to_string())
        .ok_or_else(|| {
            Error::input(
                Location::file(path),
                "no file extension to pick the image format",
            )
        })?;
    let bytes = encode(&ext, pixels, width, height, colour)
        .map_err(|e| Error::input(Location::file(path), e))?;
    let mut out = tarantula::io::Output::create(Some(path))?;
    out.write_all(&bytes).map_err(|e| Error::io(path, e))?;
    out.commit()
}

/// The pixels encoded as the format `ext` names; the message says why not.
fn encode(
    ext: &str,
    pixels: &[u8],
    width: usize,
    height: usize,
    colour: ExtendedColorType,
) -> std::result::Result<Vec<u8>, String> {
    let ext = ext.trim_start_matches('.');
    let format = ImageFormat::from_extension(ext)
        .filter(|f| f.writing_enabled())
        .ok_or_else(|| format!("cannot encode an image as '.{ext}'"))?;
    let (w, h) = (
        u32::try_from(width).map_err(|_| "image too wide".to_string())?,
        u32::try_from(height).map_err(|_| "image too tall".to_string())?,
    );
    let mut out = std::io::Cursor::new(Vec::new());
    let done = if format == ImageFormat::Jpeg {
        let encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, JPEG_QUALITY);
        image::ImageEncoder::write_image(encoder, pixels, w, h, colour)
    } else {
        image::write_buffer_with_format(&mut out, pixels, w, h, colour, format)
    };
    done.map_err(|e| format!("cannot encode an image as '.{ext}': {e}"))?;
    Ok(out.into_inner())
}

/// A PNG of any colour type and depth as grey: palettes expanded, 16 bits cut to 8 (as
/// OpenCV's PNG reading does), alpha ignored, colour weighted as OpenCV weighs it.
fn read_png(bytes: &[u8]) -> std::result::Result<Gray, png::DecodingError> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info()?;
    let size = reader
        .output_buffer_size()
        .ok_or(png::DecodingError::LimitsExceeded)?;
    let mut data = vec![0u8; size];
    let frame = reader.next_frame(&mut data)?;
    let (width, height) = (frame.width as usize, frame.height as usize);
    let channels = frame.color_type.samples();
    if frame.line_size != width * channels || data.len() < width * height * channels {
        return Err(png::DecodingError::LimitsExceeded);
    }
    data.truncate(width * height * channels);
    let data = match frame.color_type {
        png::ColorType::Grayscale => data,
        _ => interleaved_to_grey(&data, channels),
    };
    Ok(Gray {
        width,
        height,
        data,
    })
}

/// A JPEG's luminance (its Y channel: no chroma upsampling, no colour conversion).
pub(crate) fn read_jpeg(
    bytes: &[u8],
) -> std::result::Result<Gray, zune_jpeg::errors::DecodeErrors> {
    use zune_core::{bytestream::ZCursor, colorspace::ColorSpace, options::DecoderOptions};
    let options = DecoderOptions::default().jpeg_set_out_colorspace(ColorSpace::Luma);
    let mut decoder = zune_jpeg::JpegDecoder::new_with_options(ZCursor::new(bytes), options);
    let data = decoder.decode()?;
    let (width, height) =
        decoder
            .dimensions()
            .ok_or(zune_jpeg::errors::DecodeErrors::FormatStatic(
                "no image size",
            ))?;
    if data.len() != width * height {
        return Err(zune_jpeg::errors::DecodeErrors::FormatStatic(
            "the luminance is not the image's size",
        ));
    }
    Ok(Gray {
        width,
        height,
        data,
    })
}

/// A decoded image as grey, colour weighted as OpenCV weighs it.
fn grey_of(image: DynamicImage) -> Gray {
    let (width, height) = (image.width() as usize, image.height() as usize);
    let data = match image {
        DynamicImage::ImageLuma8(g) => g.into_raw(),
        DynamicImage::ImageLumaA8(g) => interleaved_to_grey(g.as_raw(), 2),
        DynamicImage::ImageLuma16(g) => g.into_raw().iter().map(|&v| (v >> 8) as u8).collect(),
        DynamicImage::ImageRgb8(c) => interleaved_to_grey(c.as_raw(), 3),
        DynamicImage::ImageRgba8(c) => interleaved_to_grey(c.as_raw(), 4),
        other => interleaved_to_grey(other.to_rgb8().as_raw(), 3),
    };
    Gray {
        width,
        height,
        data,
    }
}

/// Interleaved 8-bit pixels with `channels` samples each (grey, grey + alpha, RGB, RGBA) as
/// grey: alpha ignored, colour weighted as OpenCV weighs it.
pub(crate) fn interleaved_to_grey(pixels: &[u8], channels: usize) -> Vec<u8> {
    match channels {
        1 | 2 => pixels.iter().step_by(channels).copied().collect(),
        _ => pixels
            .chunks_exact(channels)
            .map(|p| bgr_to_grey(p[2], p[1], p[0]))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grey ramp with every level and a sharp dark square.
    fn ramp() -> Gray {
        let (w, h) = (64, 48);
        let mut g = Gray::filled(w, h, 0);
        for (i, v) in g.data.iter_mut().enumerate() {
            let (x, y) = (i % w, i / w);
            *v = if (20..40).contains(&x) && (10..30).contains(&y) {
                15
            } else {
                ((x * 4 + y) % 256) as u8
            };
        }
        g
    }

    #[test]
    fn lossless_formats_read_back_what_was_written() {
        let dir = tempfile::tempdir().unwrap();
        let g = ramp();
        for ext in ["png", "bmp", "tif", "pgm"] {
            let path = dir.path().join(format!("g.{ext}"));
            g.write(path.to_str().unwrap()).unwrap();
            assert_eq!(Gray::read(path.to_str().unwrap()).unwrap(), g, "{ext}");
        }
        // colour files of a grey image read as that grey
        let rgb: Vec<u8> = g.data.iter().flat_map(|&v| [v, v, v]).collect();
        for ext in ["png", "bmp", "tif", "ppm"] {
            let path = dir.path().join(format!("c.{ext}"));
            write_rgb(path.to_str().unwrap(), &rgb, g.width, g.height).unwrap();
            assert_eq!(
                Gray::read(path.to_str().unwrap()).unwrap(),
                g,
                "colour {ext}"
            );
        }
    }

    #[test]
    fn colour_is_weighted_as_opencv_weighs_it() {
        // OpenCV's BGR2GRAY of pure red, green and blue (0.299, 0.587, 0.114 of 255)
        assert_eq!(bgr_to_grey(0, 0, 255), 76);
        assert_eq!(bgr_to_grey(0, 255, 0), 150);
        assert_eq!(bgr_to_grey(255, 0, 0), 29);
        assert_eq!(bgr_to_grey(255, 255, 255), 255);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rgb.png");
        write_rgb(
            path.to_str().unwrap(),
            &[255, 0, 0, 0, 255, 0, 0, 0, 255],
            3,
            1,
        )
        .unwrap();
        assert_eq!(
            Gray::read(path.to_str().unwrap()).unwrap().data,
            [76, 150, 29]
        );
    }

    #[test]
    fn files_that_are_no_image_are_one_error_naming_them() {
        let dir = tempfile::tempdir().unwrap();
        for (name, bytes) in [
            ("fake.png", &b"\x89PNG\r\n\x1a\nnot really"[..]),
            ("fake.jpg", b"not an image"),
        ] {
            let path = dir.path().join(name);
            std::fs::write(&path, bytes).unwrap();
            let err = Gray::read(path.to_str().unwrap()).unwrap_err().to_string();
            assert!(err.contains(name) && !err.contains('\n'), "{err}");
        }
        let err = ramp().encode(".xyz").unwrap_err().to_string();
        assert!(err.contains(".xyz"), "{err}");
    }
}
