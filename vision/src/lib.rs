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
pub mod map;
pub mod map_format;
pub mod marker_corners;
pub mod marker_mapper;
pub mod markers;
pub mod pnp;
pub mod predict;
pub mod quiet;
pub mod render;
pub mod track;

use tarantula::error::Error;

/// Turns an OpenCV error into the library's error, saying what was being done.
pub(crate) fn cv(what: &str) -> impl FnOnce(opencv::Error) -> Error + '_ {
    move |e| Error::geometry(format!("{what}: OpenCV: {}", e.message))
}

/// One value per rayon worker thread (plus one for other threads), for OpenCV objects that
/// may move between threads but not be shared.
pub struct PerThread<T>(Vec<std::sync::Mutex<T>>);

impl<T: Send> PerThread<T> {
    /// Builds one value per thread with `make`.
    pub fn new(mut make: impl FnMut() -> tarantula::Result<T>) -> tarantula::Result<PerThread<T>> {
        (0..rayon::current_num_threads() + 1)
            .map(|_| make().map(std::sync::Mutex::new))
            .collect::<tarantula::Result<Vec<_>>>()
            .map(PerThread)
    }

    /// Runs `f` with this thread's value.
    pub fn with<R>(&self, f: impl FnOnce(&mut T) -> R) -> R {
        let last = self.0.len() - 1;
        let slot = rayon::current_thread_index().map_or(last, |i| i.min(last));
        let mut guard = match self.0[slot].lock() {
            Ok(g) => g,
            Err(poisoned) => poisoned.into_inner(),
        };
        f(&mut guard)
    }
}
