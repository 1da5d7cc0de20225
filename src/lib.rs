//! tarantula: kinematics, calibration and vision tracking of legged-wheeled robots.
//!
//! The library holds every computation as functions over an immutable [`model::Model`];
//! the `tarantula` binary is thin glue around it. The OpenCV part (marker maps, camera
//! calibration, tracking) is the `tarantula-vision` package beside it. SI units inside (m, rad, s); files carry
//! their units in column names and keys (see [`units`]).

#[cfg(feature = "cli")]
pub mod cli;
pub mod dh;
pub mod document;
pub mod error;
pub mod fit;
pub mod fk;
pub mod identify;
pub mod ik;
pub mod io;
pub mod joint_table;
pub mod log;
pub mod model;
pub mod oom;
pub mod path;
pub mod plot;
pub mod rotation;
pub mod stance;
pub mod synth;
pub mod trajectory;
pub mod units;
pub mod wheels;
pub mod workspace;

pub use error::{Error, Result};
/// URDF in and out, a form of the model: [`model::urdf`].
pub use model::urdf;
