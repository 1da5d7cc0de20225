//! The camera: its model (pinhole with OpenCV's distortion), its files (OpenCV FileStorage,
//! ROS camera_info), calibration from board views, and pose from points (PnP).

pub mod calibrate;
pub mod camera_info;
pub mod file_storage;
mod model;
pub mod pnp;

pub use file_storage::num;
pub use model::Camera;
use tarantula::error::{Error, Location, Result};

impl Camera {
    /// Reads a camera file: OpenCV FileStorage (YAML, XML or JSON, [`file_storage`]) or ROS
    /// camera_info YAML ([`camera_info`]), told by its contents.
    pub fn load(path: &str) -> Result<Camera> {
        let loc = || Location::file(path);
        if std::path::Path::new(path).is_dir() {
            return Err(Error::input(loc(), "is a folder, expected a camera file"));
        }
        if !std::path::Path::new(path).is_file() {
            return Err(Error::input(loc(), "no such camera file"));
        }
        if let Ok(text) = std::fs::read_to_string(path) {
            if camera_info::is_camera_info(&text) {
                return camera_info::parse(path, &text);
            }
        }
        file_storage::read(path)
    }
}
