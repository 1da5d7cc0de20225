//! Frame sources: an image file, a folder or list of images, or a video in any container
//! OpenCV's FFmpeg back end reads, decoded to grey frames.

use super::cv;
use super::image::Gray;
use opencv::core::Mat;
use opencv::prelude::*;
use opencv::{imgcodecs, videoio};
use tarantula::error::{Error, Location, Result};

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
        /// Whether the capture gives the container's Motion JPEG images undecoded.
        jpeg: bool,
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
    /// A Motion JPEG video's images are decoded straight to grey (the luminance alone, no
    /// colour conversion to BGR and back: a quarter of the work), other videos' frames by
    /// OpenCV and converted to grey.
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
        let capture = open_video(single, false)
            .ok_or_else(|| Error::input(Location::file(single), "cannot open the video"))?;
        let announced = capture
            .get(videoio::CAP_PROP_FRAME_COUNT)
            .unwrap_or(0.0)
            .max(0.0) as u64;
        let fps = capture.get(videoio::CAP_PROP_FPS).unwrap_or(0.0);
        let (capture, jpeg) = match jpeg_capture(single, &capture) {
            Some(raw) => (raw, true),
            None => (capture, false),
        };
        Ok(FrameSource::Video {
            name: single.clone(),
            capture,
            jpeg,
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

    /// Whether the frames are a Motion JPEG video's images decoded straight to grey (see
    /// [`FrameSource::open`]).
    pub fn decodes_jpeg_to_grey(&self) -> bool {
        matches!(self, FrameSource::Video { jpeg: true, .. })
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
            jpeg,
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
            let image = if *jpeg {
                let grey =
                    imgcodecs::imdecode(&m, imgcodecs::IMREAD_GRAYSCALE).map_err(cv(name))?;
                if grey.empty() {
                    return Err(Error::input(
                        Location::file(name.as_str()),
                        format!("frame {index} does not decode as a JPEG image"),
                    ));
                }
                Gray::from_mat(&grey)?
            } else {
                Gray::from_mat(&m)?
            };
            batch.push(Frame { index, t_s, image });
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

/// Opens a video with OpenCV, its frames decoded (or, `raw`, the container's packets as
/// they are); `None` when it does not open.
fn open_video(path: &str, raw: bool) -> Option<videoio::VideoCapture> {
    let mut capture = videoio::VideoCapture::from_file(path, videoio::CAP_ANY)
        .ok()
        .filter(|c| c.is_opened().unwrap_or(false))?;
    if raw && !capture.set(videoio::CAP_PROP_FORMAT, -1.0).unwrap_or(false) {
        return None;
    }
    Some(capture)
}

/// For a Motion JPEG video (`decoded` opened on it), a capture that gives each frame's JPEG
/// image undecoded, to be decoded straight to grey: only the luminance is decoded, with no
/// colour conversion to BGR and back, a quarter of the work. `None` for other codecs, or when
/// the first frame does not decode that way to the video's size.
fn jpeg_capture(path: &str, decoded: &videoio::VideoCapture) -> Option<videoio::VideoCapture> {
    let fourcc = decoded.get(videoio::CAP_PROP_FOURCC).ok()? as u32;
    if &fourcc.to_le_bytes() != b"MJPG" {
        return None;
    }
    let size = |c: &videoio::VideoCapture| {
        let w = c.get(videoio::CAP_PROP_FRAME_WIDTH).unwrap_or(0.0);
        let h = c.get(videoio::CAP_PROP_FRAME_HEIGHT).unwrap_or(0.0);
        (w as i32, h as i32)
    };
    let mut probe = open_video(path, true)?;
    let mut packet = Mat::default();
    if !probe.read(&mut packet).unwrap_or(false) || packet.empty() {
        return None;
    }
    let grey = imgcodecs::imdecode(&packet, imgcodecs::IMREAD_GRAYSCALE).ok()?;
    if grey.empty() || (grey.cols(), grey.rows()) != size(decoded) || grey.channels() != 1 {
        return None;
    }
    open_video(path, true)
}
