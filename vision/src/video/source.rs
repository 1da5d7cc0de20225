//! Frame sources: an image file, a folder or list of images, a video in any container
//! and codec FFmpeg reads, or a camera topic of a ROS 2 bag, decoded to grey frames.

use crate::image::Gray;
use crate::video::bag::{BagFrames, Delivery};
use crate::video::decode::VideoReader;
use tarantula::error::{Error, Location, Result};
use tarantula::log::Bag;
use tarantula::log::camera::image_count;
use tarantula::log::table::TimeSource;

/// Which camera topic of a bag is read, and where its frames' times come from.
#[derive(Debug, Clone)]
pub struct BagTopic {
    /// The topic; `None`: the bag's only image topic.
    pub topic: Option<String>,
    pub time: TimeSource,
}

impl Default for BagTopic {
    fn default() -> Self {
        BagTopic {
            topic: None,
            time: TimeSource::Header,
        }
    }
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
        /// The open video.
        reader: Box<VideoReader>,
        /// Last time stamp read, ms.
        last_ms: f64,
        /// Frames decoded so far.
        decoded: u64,
    },
    /// A camera topic of a bag being read; `name` is the bag's path.
    Bag {
        name: String,
        frames: BagFrames,
        /// The frames the bag's indexes count on the topic (0: not counted).
        announced: u64,
        /// The warnings of a bag cut off, once read to its end.
        warnings: Vec<String>,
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
    /// Opens a folder of images (sorted by name), a list of image files, or one video file
    /// (decoded to grey by [`VideoReader`]); a bag's only image topic.
    pub fn open(inputs: &[String]) -> Result<FrameSource> {
        FrameSource::open_with(inputs, &BagTopic::default())
    }

    /// [`FrameSource::open`], with a bag's camera topic read as `bag` says (a bag: an MCAP
    /// or SQLite file, or a rosbag2 folder).
    pub fn open_with(inputs: &[String], bag: &BagTopic) -> Result<FrameSource> {
        if let [single] = inputs {
            if Bag::is_bag(single) {
                let opened = Bag::open(single)?;
                let announced = image_count(&opened, bag.topic.as_deref()).unwrap_or(0);
                return Ok(FrameSource::Bag {
                    name: single.clone(),
                    announced,
                    frames: BagFrames::open(opened, bag.topic.clone(), bag.time),
                    warnings: Vec::new(),
                });
            }
        }
        if bag.topic.is_some() {
            return Err(Error::usage(
                Location::default().at_field("--topic"),
                "is for a bag (an MCAP or .db3 file, or a rosbag2 folder) as the input",
            ));
        }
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
        // a compressed file is named as such (FFmpeg would only say it cannot open it)
        drop(tarantula::io::open_input(Some(single))?);
        let reader = VideoReader::open(single)?
            .ok_or_else(|| Error::input(Location::file(single), "cannot open the video"))?;
        Ok(FrameSource::Video {
            name: single.clone(),
            reader: Box::new(reader),
            last_ms: f64::NEG_INFINITY,
            decoded: 0,
        })
    }

    /// Number of frames, exact for images, as announced for a video, as counted by a bag's
    /// indexes (0 when it has none).
    pub fn len_hint(&self) -> u64 {
        match self {
            FrameSource::Images(f) => f.len() as u64,
            FrameSource::Video { reader, .. } => reader.announced(),
            FrameSource::Bag { announced, .. } => *announced,
        }
    }

    /// Whether frames are image files (which can be decoded in parallel).
    pub fn image_files(&self) -> Option<&[String]> {
        match self {
            FrameSource::Images(f) => Some(f),
            FrameSource::Video { .. } | FrameSource::Bag { .. } => None,
        }
    }

    /// Decodes the next video (or bag) frame into `batch` (up to `max` frames); the first
    /// index is `next`. Returns how many were read. Not for image files.
    pub fn read_video(&mut self, next: u64, max: usize, batch: &mut Vec<Frame>) -> Result<usize> {
        if let FrameSource::Bag {
            frames, warnings, ..
        } = self
        {
            let mut n = 0;
            while n < max {
                match frames.frames.recv() {
                    Ok(Delivery::Frame(mut f)) => {
                        f.index = next + n as u64;
                        batch.push(f);
                        n += 1;
                    }
                    Ok(Delivery::Failed(e)) => return Err(e),
                    Ok(Delivery::End(w)) => {
                        *warnings = w;
                        break;
                    }
                    Err(_) => break, // read to its end before
                }
            }
            return Ok(n);
        }
        let FrameSource::Video {
            reader,
            last_ms,
            decoded,
            ..
        } = self
        else {
            return Ok(0);
        };
        let fps = reader.fps();
        let mut n = 0;
        while n < max {
            let Some((image, ms)) = reader.next_frame()? else {
                break;
            };
            let index = next + n as u64;
            // Some videos have no or non-increasing stamps (B-frames): use the rate then.
            let stamp =
                ms.filter(|&ms| ms.is_finite() && (ms > *last_ms || index == 0) && ms >= 0.0);
            let t_s = match stamp {
                Some(ms) => {
                    *last_ms = ms;
                    Some(ms / 1000.0)
                }
                None if fps > 0.0 => Some(index as f64 / fps),
                None => None,
            };
            batch.push(Frame { index, t_s, image });
            n += 1;
        }
        *decoded += n as u64;
        Ok(n)
    }

    /// For a video read to its end whose container announced more frames than decoded, the
    /// warning every command that reads videos gives (both counts, and the likely cause).
    pub fn shortfall(&self) -> Option<String> {
        match self {
            FrameSource::Video {
                name,
                reader,
                decoded,
                ..
            } if reader.announced() > *decoded => Some(format!(
                "{name}: the container announces {} frames but {decoded} decode (cut or damaged file?)",
                reader.announced()
            )),
            FrameSource::Bag { warnings, .. } if !warnings.is_empty() => Some(warnings.join("; ")),
            _ => None,
        }
    }

    /// The name of the source, for messages.
    pub fn name(&self) -> String {
        match self {
            FrameSource::Images(f) if f.len() == 1 => f[0].clone(),
            FrameSource::Images(f) => format!("{} images", f.len()),
            FrameSource::Video { name, .. } | FrameSource::Bag { name, .. } => name.clone(),
        }
    }
}
