//! Monocular vision: the camera (model, files, calibration, PnP), ArUco markers
//! (dictionaries, detection, prediction, edge-fitted corners), marker maps (the document, its
//! forms, the builder), frames in and out (image files, videos), per-frame camera pose
//! (`track`) and synthetic scenes with known truth (`render`).
//!
//! Conventions: images are 8-bit grey ([`image::Gray`]); pixel coordinates have their origin
//! at the centre of the top-left pixel (OpenCV's); a marker's corners are in OpenCV's order
//! (top-left, top-right, bottom-right, bottom-left, seen from the front), its frame has x to
//! the right, y up and z out of the printed face; a pose `world_from_camera` maps camera
//! coordinates (x right, y down, z forward) into the map frame.

pub mod calibrate;
pub mod camera;
pub mod image;
pub mod map;
pub mod markers;
pub mod memory;
pub mod quiet;
pub mod render;
pub mod track;
pub mod video;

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
