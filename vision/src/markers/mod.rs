//! ArUco markers: dictionaries, detection, edge-fitted corners and their edge profiles, and
//! reading a marker's code back.

pub mod code;
pub mod corners;
pub mod detect;
pub mod dictionary;
mod edge_profile;
pub mod placement;
