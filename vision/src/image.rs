//! 8-bit grey images and frame sources: an image file, a folder or list of images, or a
//! video in any container OpenCV's FFmpeg back end reads.

use super::cv;
use nalgebra::{Point2, Vector2};
use opencv::core::{Mat, Vector};
use opencv::prelude::*;
use opencv::{imgcodecs, videoio};
use tarantula::error::{Error, Location, Result};

/// An 8-bit grey image, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Gray {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` grey levels.
    pub data: Vec<u8>,
}

impl Gray {
    /// An image filled with one grey level.
    pub fn filled(width: usize, height: usize, level: u8) -> Gray {
        Gray {
            width,
            height,
            data: vec![level; width * height],
        }
    }

    /// Copies a single-channel 8-bit OpenCV matrix (other types are converted to grey), with
    /// the colour conversion writing straight into the image.
    pub fn from_mat(m: &Mat) -> Result<Gray> {
        let what = "converting an image";
        let converted;
        let m = if m.depth() == opencv::core::CV_8U {
            m
        } else {
            let mut m8 = Mat::default();
            m.convert_to(&mut m8, opencv::core::CV_8U, 1.0, 0.0)
                .map_err(cv(what))?;
            converted = m8;
            &converted
        };
        let (width, height) = (m.cols().max(0) as usize, m.rows().max(0) as usize);
        let mut data = vec![0u8; width * height];
        {
            let mut grey = Mat::new_rows_cols_with_data_mut(height as i32, width as i32, &mut data)
                .map_err(cv(what))?;
            match m.channels() {
                1 => m.copy_to(&mut grey),
                c => {
                    let code = if c == 4 {
                        opencv::imgproc::COLOR_BGRA2GRAY
                    } else {
                        opencv::imgproc::COLOR_BGR2GRAY
                    };
                    opencv::imgproc::cvt_color_def(m, &mut grey, code)
                }
            }
            .map_err(cv(what))?;
        }
        Ok(Gray {
            width,
            height,
            data,
        })
    }

    /// The image as an OpenCV matrix sharing its pixels.
    pub fn as_mat(&self) -> Result<opencv::boxed_ref::BoxedRef<'_, Mat>> {
        Mat::new_rows_cols_with_data(self.height as i32, self.width as i32, &self.data)
            .map_err(cv("image"))
    }

    /// The image as an OpenCV matrix (copied).
    pub fn to_mat(&self) -> Result<Mat> {
        self.as_mat()?.try_clone().map_err(cv("image"))
    }

    /// Grey level at integer coordinates, clamped to the image.
    #[inline]
    pub fn at(&self, x: isize, y: isize) -> u8 {
        let x = x.clamp(0, self.width as isize - 1) as usize;
        let y = y.clamp(0, self.height as isize - 1) as usize;
        self.data[y * self.width + x]
    }

    /// Bilinear grey level at a sub-pixel position (pixel centres at integers); outside the
    /// image, the nearest edge pixels.
    #[inline]
    pub fn sample(&self, x: f64, y: f64) -> f64 {
        let (x0, fx) = floor_split(x);
        let (y0, fy) = floor_split(y);
        let w = self.width as isize;
        if x0 >= 0 && y0 >= 0 && x0 + 1 < w && y0 + 1 < self.height as isize {
            let i = (y0 * w + x0) as usize;
            return lerp2(&self.data[i..i + self.width + 2], self.width, fx, fy);
        }
        let level = |dx, dy| f64::from(self.at(x0 + dx, y0 + dy));
        let top = level(0, 0) + (level(1, 0) - level(0, 0)) * fx;
        let bottom = level(0, 1) + (level(1, 1) - level(0, 1)) * fx;
        top + (bottom - top) * fy
    }

    /// Bilinear grey levels ([`Gray::sample`]) at `out.len()` points evenly spaced on a line:
    /// `start`, `start + step`, ... The image bounds are checked once for the whole line.
    pub fn sample_line(&self, start: Point2<f64>, step: Vector2<f64>, out: &mut [f64]) {
        let Some(last) = out.len().checked_sub(1) else {
            return;
        };
        let end = start + step * last as f64;
        let (xmax, ymax) = (self.width as f64 - 1.0, self.height as f64 - 1.0);
        let inside = |p: Point2<f64>| p.x >= 0.0 && p.y >= 0.0 && p.x < xmax && p.y < ymax;
        if inside(start) && inside(end) {
            // every point lies between the two, inside too: the coordinates are positive, so
            // truncation rounds them down
            let w = self.width;
            for (j, v) in out.iter_mut().enumerate() {
                let (x, y) = (start.x + step.x * j as f64, start.y + step.y * j as f64);
                let (x0, y0) = (x as usize, y as usize);
                let i = y0 * w + x0;
                *v = match self.data.get(i..i + w + 2) {
                    Some(quad) => lerp2(quad, w, x - x0 as f64, y - y0 as f64),
                    None => self.sample(x, y),
                };
            }
        } else {
            for (j, v) in out.iter_mut().enumerate() {
                let p = start + step * j as f64;
                *v = self.sample(p.x, p.y);
            }
        }
    }

    /// Reads an image file as grey; unreadable or missing files are input errors.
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
        let m = imgcodecs::imread(path, imgcodecs::IMREAD_GRAYSCALE).map_err(cv(path))?;
        if m.empty() {
            return Err(Error::input(
                Location::file(path),
                "cannot read the image (not an image format OpenCV decodes)",
            ));
        }
        Gray::from_mat(&m)
    }

    /// The image in colour with markers drawn on it: each marker's outline (green), its first
    /// corner (red circle) and its id.
    pub fn overlay(&self, markers: &[(u32, [nalgebra::Point2<f64>; 4])]) -> Result<Mat> {
        use opencv::core::{Point, Scalar};
        let what = "drawing markers";
        let mut m = Mat::default();
        opencv::imgproc::cvt_color_def(&self.as_mat()?, &mut m, opencv::imgproc::COLOR_GRAY2BGR)
            .map_err(cv(what))?;
        let px = |p: &nalgebra::Point2<f64>| Point::new(p.x.round() as i32, p.y.round() as i32);
        for (id, c) in markers {
            let pts: Vector<Point> = c.iter().map(px).collect();
            let poly = Vector::<Vector<Point>>::from_iter([pts]);
            opencv::imgproc::polylines(
                &mut m,
                &poly,
                true,
                Scalar::new(0.0, 255.0, 0.0, 0.0),
                1,
                opencv::imgproc::LINE_AA,
                0,
            )
            .map_err(cv(what))?;
            opencv::imgproc::circle(
                &mut m,
                px(&c[0]),
                3,
                Scalar::new(0.0, 0.0, 255.0, 0.0),
                1,
                opencv::imgproc::LINE_AA,
                0,
            )
            .map_err(cv(what))?;
            opencv::imgproc::put_text(
                &mut m,
                &id.to_string(),
                px(&c[0]) + Point::new(4, -4),
                opencv::imgproc::FONT_HERSHEY_SIMPLEX,
                0.5,
                Scalar::new(0.0, 255.0, 255.0, 0.0),
                1,
                opencv::imgproc::LINE_AA,
                false,
            )
            .map_err(cv(what))?;
        }
        Ok(m)
    }

    /// Encodes the image as PNG (or whatever `ext`, e.g. `.png`, names).
    pub fn encode(&self, ext: &str) -> Result<Vec<u8>> {
        let mut buf = Vector::<u8>::new();
        imgcodecs::imencode(ext, &self.to_mat()?, &mut buf, &Vector::new())
            .map_err(cv("encoding an image"))?;
        Ok(buf.to_vec())
    }

    /// Writes the image atomically; the format follows the extension (`.png`, `.jpg`, ...).
    pub fn write(&self, path: &str) -> Result<()> {
        write_encoded(path, &self.to_mat()?)
    }
}

/// The bilinear interpolation in `quad`, the pixels from one to the one below its right
/// neighbour (`quad[0]`, `quad[1]`, `quad[width]`, `quad[width + 1]`), at fractions `fx`
/// right and `fy` down.
#[inline(always)]
fn lerp2(quad: &[u8], width: usize, fx: f64, fy: f64) -> f64 {
    let (a, b) = (f64::from(quad[0]), f64::from(quad[1]));
    let (c, d) = (f64::from(quad[width]), f64::from(quad[width + 1]));
    let top = a + (b - a) * fx;
    let bottom = c + (d - c) * fx;
    top + (bottom - top) * fy
}

/// The integer part (rounded down) and the fraction of a coordinate, without a call to the
/// library's `floor` (the baseline x86-64 instruction set has no rounding instruction): the
/// truncation of the value shifted positive. Exact for |v| < 2^20 (images are far smaller);
/// beyond, and for NaN, some far-away pixel whose index the caller clamps.
#[inline]
fn floor_split(v: f64) -> (isize, f64) {
    const SHIFT: f64 = (1u64 << 20) as f64;
    let shifted = v + SHIFT;
    let whole = shifted as i64;
    (whole as isize - (1isize << 20), shifted - whole as f64)
}

/// Encodes an OpenCV image by `path`'s extension and writes it atomically.
pub fn write_encoded(path: &str, m: &Mat) -> Result<()> {
    use std::io::Write;
    let ext = std::path::Path::new(path)
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .ok_or_else(|| {
            Error::input(
                Location::file(path),
                "no file extension to pick the image format",
            )
        })?;
    let mut buf = Vector::<u8>::new();
    let ok = imgcodecs::imencode(&ext, m, &mut buf, &Vector::new()).unwrap_or(false);
    if !ok {
        return Err(Error::input(
            Location::file(path),
            format!("cannot encode an image as '{ext}'"),
        ));
    }
    let mut out = tarantula::io::Output::create(Some(path))?;
    out.write_all(buf.as_slice())
        .map_err(|e| Error::io(path, e))?;
    out.commit()
}

/// Image file extensions taken from a folder.
const IMAGE_EXTENSIONS: [&str; 8] = ["png", "jpg", "jpeg", "bmp", "tif", "tiff", "pgm", "ppm"];

/// Where frames come from.
pub enum FrameSource {
    /// Image files, in order.
    Images(Vec<String>),
    /// A video being decoded; `name` is its path.
    Video {
        /// The path, for messages.
        name: String,
        /// The open capture.
        capture: videoio::VideoCapture,
        /// Frame count the container announces (may be 0 or wrong).
        announced: u64,
        /// Frames per second the container announces (0 if unknown).
        fps: f64,
        /// Last time stamp read, ms.
        last_ms: f64,
    },
}

/// One decoded frame.
pub struct Frame {
    /// 0-based frame index.
    pub index: u64,
    /// Time stamp from the video, in seconds, when it has one.
    pub t_s: Option<f64>,
    /// The image.
    pub image: Gray,
}

impl FrameSource {
    /// Opens a folder of images (sorted by name), a list of image files, or one video file.
    pub fn open(inputs: &[String]) -> Result<FrameSource> {
        let [single] = inputs else {
            if inputs.is_empty() {
                return Err(Error::input(
                    Location::default(),
                    "no input images or video",
                ));
            }
            if let Some(folder) = inputs.iter().find(|p| std::path::Path::new(p).is_dir()) {
                return Err(Error::input(
                    Location::file(folder),
                    "is a folder among several inputs: give the folder alone, or image files",
                ));
            }
            return Ok(FrameSource::Images(inputs.to_vec()));
        };
        let path = std::path::Path::new(single);
        if path.is_dir() {
            let mut files: Vec<String> = std::fs::read_dir(path)
                .map_err(|e| Error::io(single, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension().is_some_and(|e| {
                        IMAGE_EXTENSIONS
                            .contains(&e.to_string_lossy().to_ascii_lowercase().as_str())
                    })
                })
                .map(|p| p.to_string_lossy().to_string())
                .collect();
            files.sort();
            if files.is_empty() {
                return Err(Error::input(
                    Location::file(single),
                    "folder holds no images",
                ));
            }
            return Ok(FrameSource::Images(files));
        }
        if !path.is_file() {
            return Err(Error::input(
                Location::file(single),
                "no such file or folder",
            ));
        }
        let is_image = path.extension().is_some_and(|e| {
            IMAGE_EXTENSIONS.contains(&e.to_string_lossy().to_ascii_lowercase().as_str())
        });
        if is_image {
            return Ok(FrameSource::Images(vec![single.clone()]));
        }
        let capture = videoio::VideoCapture::from_file(single, videoio::CAP_ANY)
            .ok()
            .filter(|c| c.is_opened().unwrap_or(false))
            .ok_or_else(|| Error::input(Location::file(single), "cannot open the video"))?;
        let announced = capture
            .get(videoio::CAP_PROP_FRAME_COUNT)
            .unwrap_or(0.0)
            .max(0.0) as u64;
        let fps = capture.get(videoio::CAP_PROP_FPS).unwrap_or(0.0);
        Ok(FrameSource::Video {
            name: single.clone(),
            capture,
            announced,
            last_ms: f64::NEG_INFINITY,
            fps: if fps.is_finite() && fps > 0.0 {
                fps
            } else {
                0.0
            },
        })
    }

    /// Number of frames, exact for images, as announced for a video.
    pub fn len_hint(&self) -> u64 {
        match self {
            FrameSource::Images(f) => f.len() as u64,
            FrameSource::Video { announced, .. } => *announced,
        }
    }

    /// Whether frames are image files (which can be decoded in parallel).
    pub fn image_files(&self) -> Option<&[String]> {
        match self {
            FrameSource::Images(f) => Some(f),
            FrameSource::Video { .. } => None,
        }
    }

    /// Decodes the next video frame into `batch` (up to `max` frames); the first index is
    /// `next`. Returns how many were read. Only for videos.
    pub fn read_video(&mut self, next: u64, max: usize, batch: &mut Vec<Frame>) -> Result<usize> {
        let FrameSource::Video {
            name,
            capture,
            fps,
            last_ms,
            ..
        } = self
        else {
            return Ok(0);
        };
        let mut m = Mat::default();
        let mut n = 0;
        while n < max {
            let ok = capture.read(&mut m).map_err(cv(name))?;
            if !ok || m.empty() {
                break;
            }
            let index = next + n as u64;
            let ms = capture.get(videoio::CAP_PROP_POS_MSEC).unwrap_or(f64::NAN);
            // Some decoders report no or non-increasing stamps (B-frames): use the rate then.
            let stamp =
                (ms.is_finite() && (ms > *last_ms || index == 0) && ms >= 0.0).then_some(ms);
            let t_s = match stamp {
                Some(ms) => {
                    *last_ms = ms;
                    Some(ms / 1000.0)
                }
                None if *fps > 0.0 => Some(index as f64 / *fps),
                None => None,
            };
            batch.push(Frame {
                index,
                t_s,
                image: Gray::from_mat(&m)?,
            });
            n += 1;
        }
        Ok(n)
    }

    /// The name of the source, for messages.
    pub fn name(&self) -> String {
        match self {
            FrameSource::Images(f) if f.len() == 1 => f[0].clone(),
            FrameSource::Images(f) => format!("{} images", f.len()),
            FrameSource::Video { name, .. } => name.clone(),
        }
    }
}

/// Video file extensions recognised as video outputs.
const VIDEO_EXTENSIONS: [&str; 6] = ["avi", "mkv", "mp4", "mov", "webm", "m4v"];

/// Whether a path names a video (by its extension).
pub fn is_video_path(path: &str) -> bool {
    std::path::Path::new(path).extension().is_some_and(|e| {
        VIDEO_EXTENSIONS.contains(&e.to_string_lossy().to_ascii_lowercase().as_str())
    })
}

/// Where rendered frames go: a folder of PNG files or a video, both built under a temporary
/// name and moved into place by [`FrameSink::commit`] (nothing is left on failure).
pub enum FrameSink {
    /// PNG files `frame_000000.png`, ... in a folder.
    Folder {
        /// The folder being filled.
        tmp: tempfile::TempDir,
        /// The final folder.
        target: std::path::PathBuf,
    },
    /// A grey video.
    Video {
        /// The open writer.
        writer: videoio::VideoWriter,
        /// The file being written.
        tmp: tempfile::TempPath,
        /// The final file.
        target: std::path::PathBuf,
    },
}

impl FrameSink {
    /// A sink for `path`: a video when the extension is a video's (codec `fourcc`, e.g.
    /// `FFV1` lossless, `MJPG`, `mp4v`), else a folder, which must not exist or be empty.
    pub fn create(path: &str, size: (u32, u32), fps: f64, fourcc: &str) -> Result<FrameSink> {
        let target = std::path::PathBuf::from(path);
        let parent = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        let loc = || Location::file(path);
        if is_video_path(path) {
            let ext = target
                .extension()
                .map(|e| e.to_string_lossy().to_string())
                .unwrap_or_default();
            let tmp = tempfile::Builder::new()
                .prefix(".frames.")
                .suffix(&format!(".tmp.{ext}"))
                .tempfile_in(&parent)
                .map_err(|e| Error::io(path, e))?
                .into_temp_path();
            let code: Vec<char> = fourcc.chars().collect();
            let [a, b, c, d] = code[..] else {
                return Err(Error::input(
                    loc().at_field("fourcc"),
                    format!("'{fourcc}': expected 4 characters"),
                ));
            };
            let fcc = videoio::VideoWriter::fourcc(a, b, c, d).map_err(cv("video codec"))?;
            let writer = videoio::VideoWriter::new(
                tmp.to_string_lossy().to_string(),
                fcc,
                fps,
                opencv::core::Size::new(size.0 as i32, size.1 as i32),
                false,
            )
            .ok()
            .filter(|w| w.is_opened().unwrap_or(false))
            .ok_or_else(|| {
                Error::input(
                    loc(),
                    format!("cannot write a '{ext}' video with codec '{fourcc}'"),
                )
            })?;
            return Ok(FrameSink::Video {
                writer,
                tmp,
                target,
            });
        }
        if target.exists() {
            let empty = std::fs::read_dir(&target)
                .map(|mut d| d.next().is_none())
                .unwrap_or(false);
            if !empty {
                return Err(Error::input(loc(), "output folder exists and is not empty"));
            }
        }
        let tmp = tempfile::Builder::new()
            .prefix(".frames.")
            .tempdir_in(&parent)
            .map_err(|e| Error::io(path, e))?;
        Ok(FrameSink::Folder { tmp, target })
    }

    /// The file name of frame `index` inside a folder sink.
    pub fn frame_name(index: u64) -> String {
        format!("frame_{index:06}.png")
    }

    /// Adds a file (e.g. the true poses) inside a folder sink: its path to write to.
    pub fn folder_path(&self, name: &str) -> Option<std::path::PathBuf> {
        match self {
            FrameSink::Folder { tmp, .. } => Some(tmp.path().join(name)),
            FrameSink::Video { .. } => None,
        }
    }

    /// Appends frame `index` (frames must come in order for a video).
    pub fn write(&mut self, index: u64, image: &Gray) -> Result<()> {
        match self {
            FrameSink::Folder { tmp, .. } => {
                let p = tmp.path().join(Self::frame_name(index));
                let bytes = image.encode(".png")?;
                std::fs::write(&p, bytes).map_err(|e| Error::io(p.to_string_lossy(), e))
            }
            FrameSink::Video { writer, .. } => writer
                .write(&image.to_mat()?)
                .map_err(cv("writing a video frame")),
        }
    }

    /// Finishes and moves the output into place.
    pub fn commit(self) -> Result<()> {
        match self {
            FrameSink::Folder { tmp, target } => {
                let name = target.to_string_lossy().to_string();
                if target.exists() {
                    std::fs::remove_dir(&target).map_err(|e| Error::io(&name, e))?;
                }
                let kept = tmp.keep();
                std::fs::rename(&kept, &target).map_err(|e| Error::io(&name, e))
            }
            FrameSink::Video {
                mut writer,
                tmp,
                target,
            } => {
                writer.release().map_err(cv("closing the video"))?;
                tmp.persist(&target)
                    .map_err(|e| Error::io(target.to_string_lossy(), e.error))
            }
        }
    }
}
