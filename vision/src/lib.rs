//! Monocular vision: ArUco dictionaries, camera model, marker detection with edge-fitted
//! corners, marker maps, per-frame camera pose, camera calibration, printable markers and
//! synthetic scenes with known truth.
//!
//! Conventions: images are 8-bit grey ([`image::Gray`]); pixel coordinates have their origin
//! at the centre of the top-left pixel (OpenCV's); a marker's corners are in OpenCV's order
//! (top-left, top-right, bottom-right, bottom-left, seen from the front), its frame has x to
//! the right, y up and z out of the printed face; a pose `world_from_camera` maps camera
//! coordinates (x right, y down, z forward) into the map frame.

pub mod calibrate;
pub mod camera;
pub mod camera_info;
pub mod corners;
pub mod detect;
pub mod dictionary;
mod edge_profile;
pub mod frame_sink;
pub mod frame_source;
pub mod frames;
pub mod image;
pub mod image_file;
pub mod map;
pub mod map_format;
pub mod marker_code;
pub mod marker_corners;
pub mod marker_mapper;
pub mod markers;
pub mod memory;
pub mod pnp;
pub mod predict;
pub mod quiet;
pub mod render;
pub mod track;
pub mod video_decode;
pub mod video_encode;

use tarantula::error::Error;

/// Turns an OpenCV error into the library's error, saying what was being done.
pub(crate) fn cv(what: &str) -> impl FnOnce(opencv::Error) -> Error + '_ {
    move |e| Error::geometry(format!("{what}: OpenCV: {}", e.message))
}

/// Values for parallel work, for OpenCV objects that may move between threads but not be
/// shared: each task takes one and gives it back, so that there are at most as many as tasks
/// run at once, and a task may run nested parallel work (which may take values too) while it
/// holds one.
pub struct Pool<'a, T> {
    make: Box<dyn Fn() -> tarantula::Result<T> + Send + Sync + 'a>,
    idle: std::sync::Mutex<Vec<T>>,
}

impl<'a, T> Pool<'a, T> {
    /// A pool whose values `make` builds, one at once (so that a failure shows here), the
    /// others when needed.
    pub fn new(
        make: impl Fn() -> tarantula::Result<T> + Send + Sync + 'a,
    ) -> tarantula::Result<Pool<'a, T>> {
        let first = make()?;
        Ok(Pool {
            make: Box::new(make),
            idle: std::sync::Mutex::new(vec![first]),
        })
    }

    /// Runs `f` with a value of the pool.
    pub fn with<R>(&self, f: impl FnOnce(&mut T) -> tarantula::Result<R>) -> tarantula::Result<R> {
        let spare = match self.idle.lock() {
            Ok(mut v) => v.pop(),
            Err(poisoned) => poisoned.into_inner().pop(),
        };
        let mut value = match spare {
            Some(v) => v,
            None => (self.make)()?,
        };
        let out = f(&mut value);
        match self.idle.lock() {
            Ok(mut v) => v.push(value),
            Err(poisoned) => poisoned.into_inner().push(value),
        }
        out
    }
}
