//! The marker map of the aruco library and its marker_mapper tool (what `track map --yaml`
//! writes): OpenCV FileStorage YAML with `aruco_bc_dict`, `aruco_bc_nmarkers`,
//! `aruco_bc_mInfoType` (1: corners in metres) and `aruco_bc_markers`, a list of
//! `{ id, corners: [[x, y, z] x 4] }`.

use super::marker_map::{FORMAT, MapMarker, MarkerMap};
use opencv::core::{FileNode, FileStorage};
use opencv::prelude::*;
use tarantula::error::{Error, Location, Result};

/// Whether a file's text is FileStorage YAML (its first line is the `%YAML` directive).
pub fn is_yaml(path: &str) -> bool {
    use std::io::Read;
    let mut head = [0u8; 5];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut head))
        .is_ok()
        && &head == b"%YAML"
}

/// Reads a marker_mapper map: the dictionary by its aruco name (`ARUCO_MIP_36h12` is this
/// toolkit's `ARUCO_MIP_36H12`; OpenCV names as they are), the marker size from the corners.
pub fn read(path: &str) -> Result<MarkerMap> {
    let at = |key: &str| Location::file(path).at_field(key);
    let fs = FileStorage::new(path, opencv::core::FileStorage_READ, "")
        .ok()
        .filter(|f| f.is_opened().unwrap_or(false))
        .ok_or_else(|| Error::input(Location::file(path), "not an OpenCV FileStorage YAML file"))?;
    let node = |key: &str| -> Result<FileNode> {
        fs.get(key)
            .ok()
            .filter(|n| !n.is_none().unwrap_or(true))
            .ok_or_else(|| Error::input(at(key), "missing"))
    };
    let info = node("aruco_bc_mInfoType")?.to_i32().unwrap_or(-1);
    if info != 1 {
        return Err(Error::input(
            at("aruco_bc_mInfoType"),
            format!("{info}: expected 1 (corners in metres; 0 means pixels, with no marker size)"),
        ));
    }
    let dict = node("aruco_bc_dict")?.string().unwrap_or_default();
    let dictionary = if dict.eq_ignore_ascii_case("ARUCO_MIP_36h12") {
        "ARUCO_MIP_36H12".to_string()
    } else {
        dict
    };
    let list = node("aruco_bc_markers")?;
    if !list.is_seq().unwrap_or(false) {
        return Err(Error::input(
            at("aruco_bc_markers"),
            "expected a list of markers",
        ));
    }
    let n = list.size().unwrap_or(0);
    let mut markers = Vec::with_capacity(n);
    for i in 0..n {
        let key = format!("aruco_bc_markers[{i}]");
        let bad = |what: &str| Error::input(at(&key), what.to_string());
        let m = list.at(i as i32).map_err(|_| bad("unreadable marker"))?;
        let id_node = m.get("id").map_err(|_| bad("missing id"))?;
        if !id_node.is_int().unwrap_or(false) {
            return Err(bad("expected an integer 'id'"));
        }
        let id = id_node.to_i32().unwrap_or(-1);
        if id < 0 {
            return Err(bad("expected a non-negative 'id'"));
        }
        let corners = m.get("corners").map_err(|_| bad("missing corners"))?;
        if corners.size().unwrap_or(0) != 4 {
            return Err(bad("expected 4 corners"));
        }
        let mut corners_m = [[0.0; 3]; 4];
        for (k, c) in corners_m.iter_mut().enumerate() {
            let p = corners.at(k as i32).map_err(|_| bad("unreadable corner"))?;
            if p.size().unwrap_or(0) != 3 {
                return Err(bad("expected corners of 3 coordinates"));
            }
            for (j, v) in c.iter_mut().enumerate() {
                *v = p
                    .at(j as i32)
                    .and_then(|x| x.real())
                    .map_err(|_| bad("expected numeric corners"))?;
            }
        }
        markers.push(MapMarker {
            id: id as u32,
            corners_m,
        });
    }
    let marker_size_m = markers
        .first()
        .map(|m| (m.corners()[1] - m.corners()[0]).norm())
        .unwrap_or(0.0);
    let map = MarkerMap {
        format: FORMAT.to_string(),
        dictionary,
        marker_size_m,
        markers,
    };
    map.check(path)?;
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_aruco_layout_and_refuses_pixel_maps() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("map.yml");
        let p = p.to_str().unwrap();
        // As the aruco library (and `track map --yaml`) write it: two 0.1 m markers.
        let text = "%YAML:1.0\n---\naruco_bc_dict: \"ARUCO_MIP_36h12\"\naruco_bc_nmarkers: 2\n\
            aruco_bc_mInfoType: 1\naruco_bc_markers:\n\
            \x20  - { id:3, corners:[ [ -0.05, 0.05, 0. ], [ 0.05, 0.05, 0. ], [ 0.05, -0.05, 0. ], [ -0.05, -0.05, 0. ] ] }\n\
            \x20  - { id:7, corners:[ [ 0.45, 0.05, 0.2 ], [ 0.55, 0.05, 0.2 ], [ 0.55, -0.05, 0.2 ], [ 0.45, -0.05, 0.2 ] ] }\n";
        std::fs::write(p, text).unwrap();
        assert!(is_yaml(p));
        let map = MarkerMap::load(p).unwrap();
        assert_eq!(map.dictionary, "ARUCO_MIP_36H12");
        assert!((map.marker_size_m - 0.1).abs() < 1e-12);
        assert_eq!(map.markers.iter().map(|m| m.id).collect::<Vec<_>>(), [3, 7]);
        assert_eq!(map.markers[1].corners_m[2], [0.55, -0.05, 0.2]);
        std::fs::write(p, text.replace("mInfoType: 1", "mInfoType: 0")).unwrap();
        let e = MarkerMap::load(p).unwrap_err().to_string();
        assert!(e.contains("'aruco_bc_mInfoType': 0: expected 1"), "{e}");
        std::fs::write(p, text.replace("id:7", "id:3")).unwrap();
        let e = MarkerMap::load(p).unwrap_err().to_string();
        assert!(e.contains("duplicate marker id 3"), "{e}");
    }
}
