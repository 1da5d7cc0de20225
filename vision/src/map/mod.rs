//! Marker maps: the map document (markers of one dictionary and size, corners in the map
//! frame), its JSON and aruco / marker_mapper YAML forms, the map builder (from overlapping
//! views) and printable sheets of markers with their map.

pub mod builder;
pub mod json;
pub mod marker_map;
pub mod marker_mapper;
pub mod sheet;

pub use marker_map::{FORMAT, MapMarker, MarkerMap};
use tarantula::error::Result;

impl MarkerMap {
    /// Reads and checks a map file: format, finite corners, positive size, unique ids. The
    /// file is the JSON form ([`json`]) or the aruco / marker_mapper FileStorage YAML
    /// ([`marker_mapper`]).
    pub fn load(path: &str) -> Result<MarkerMap> {
        if marker_mapper::is_yaml(path) {
            return marker_mapper::read(path);
        }
        json::read(path)
    }

    /// Writes the map atomically in its JSON form.
    pub fn save(&self, path: &str) -> Result<()> {
        json::write(self, path)
    }
}
