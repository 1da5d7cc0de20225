//! The camera: its model (pinhole with OpenCV's distortion), its files (OpenCV FileStorage,
//! ROS camera_info) and pose from points (PnP); calibration from board views is
//! [`crate::calibrate`].

pub mod camera_info;
pub mod file_storage;
mod model;
pub mod pnp;

pub use file_storage::num;
pub use model::Camera;
use tarantula::error::{Error, Location, Result};

impl Camera {
    /// Reads a camera file: OpenCV FileStorage (YAML, XML or JSON, [`file_storage`]) or ROS
    /// camera_info YAML ([`camera_info`]), told by its contents; or a bag's only
    /// `sensor_msgs/msg/CameraInfo` topic (see [`Camera::load_with`]).
    pub fn load(path: &str) -> Result<Camera> {
        Camera::load_with(path, None)
    }

    /// [`Camera::load`], the first message of the bag's `CameraInfo` topic `topic` when
    /// `path` is a bag (an MCAP or `.db3` file, a rosbag2 folder; its only `CameraInfo` topic
    /// when `topic` is `None`), mapped as camera_info YAML is (`plumb_bob`,
    /// `rational_polynomial`); an all-zero camera matrix is refused as uncalibrated.
    pub fn load_with(path: &str, topic: Option<&str>) -> Result<Camera> {
        if tarantula::log::Bag::is_bag(path) {
            let bag = tarantula::log::Bag::open(path)?;
            let info = tarantula::log::camera::read_camera_info(&bag, topic)?;
            let size = (info.width > 0 && info.height > 0).then_some((info.width, info.height));
            return camera_info::from_parts(
                &info.name,
                &info.distortion_model,
                &info.k,
                &info.d,
                size,
            );
        }
        if topic.is_some() {
            return Err(Error::usage(
                Location::default().at_field("--camera-topic"),
                "is for a bag (an MCAP or .db3 file, or a rosbag2 folder) as the camera",
            ));
        }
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
