//! ArUco markers: dictionaries, detection, where mapped markers should appear next
//! (prediction), edge-fitted corners and their edge profiles, reading a marker's code back,
//! and printable sheets.

pub mod code;
pub mod corners;
pub mod detect;
pub mod dictionary;
mod edge_profile;
pub mod placement;
pub mod predict;
pub mod sheet;
