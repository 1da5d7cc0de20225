//! `tarantula plot`: every kind in PNG and SVG, its geometry read back from its own axes, and
//! its legibility.

#[path = "../support/mod.rs"]
mod support;

mod common;
mod geometry;
mod kinds_geometry;
mod legibility;
