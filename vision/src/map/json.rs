//! The marker map's JSON form, `tarantula-marker-map/1` (see [`super::marker_map`]).

use super::marker_map::MarkerMap;
use tarantula::error::Result;

/// Reads and checks a JSON map file.
pub fn read(path: &str) -> Result<MarkerMap> {
    let map: MarkerMap = tarantula::io::read_json(Some(path))?;
    map.check(path)?;
    Ok(map)
}

/// Writes the map atomically as pretty JSON.
pub fn write(map: &MarkerMap, path: &str) -> Result<()> {
    tarantula::io::write_json(Some(path), map)
}
