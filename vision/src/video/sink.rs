//! Where rendered frames go: a folder of PNG files or a video, written atomically.

use crate::image::Gray;
use crate::video::encode::VideoEncoder;
use tarantula::error::{Error, Location, Result};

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
        writer: VideoEncoder,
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
            let writer = VideoEncoder::create(&tmp, path, size, fps, fourcc)?;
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
            FrameSink::Video { writer, .. } => writer.write(image),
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
                writer,
                tmp,
                target,
            } => {
                writer.finish()?;
                tmp.persist(&target)
                    .map_err(|e| Error::io(target.to_string_lossy(), e.error))
            }
        }
    }
}
