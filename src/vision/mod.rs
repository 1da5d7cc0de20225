//! Monocular vision: ArUco marker maps.

pub mod map;
