//! The marker map document `tarantula-marker-map/1`: markers of one dictionary and size,
//! each with its four corners in the map frame (metres, OpenCV corner order).
//!
//! ```json
//! {"format": "tarantula-marker-map/1", "dictionary": "ARUCO_MIP_36H12",
//!  "marker_size_m": 0.0992,
//!  "markers": [{"id": 3, "corners_m": [[x, y, z], [x, y, z], [x, y, z], [x, y, z]]}]}
//! ```
//! Readers ignore other keys (map builders add poses and residuals).

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use tarantula::error::{Error, Location, Result};

/// The `format` value of a marker map.
pub const FORMAT: &str = "tarantula-marker-map/1";

/// A marker of the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapMarker {
    /// Marker id in the dictionary.
    pub id: u32,
    /// Corners in the map frame, m: top-left, top-right, bottom-right, bottom-left.
    pub corners_m: [[f64; 3]; 4],
}

/// A map of markers of one dictionary and one size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarkerMap {
    /// Always [`FORMAT`].
    pub format: String,
    /// Dictionary name or file (see [`crate::markers::dictionary::Dictionary::load`]).
    pub dictionary: String,
    /// Side of the black square of every marker, m.
    pub marker_size_m: f64,
    /// The markers, ids unique.
    pub markers: Vec<MapMarker>,
}

/// The four corners of a square marker of side `size` (m) in its own frame.
pub fn local_corners(size: f64) -> [Point3<f64>; 4] {
    let h = size / 2.0;
    [
        Point3::new(-h, h, 0.0),
        Point3::new(h, h, 0.0),
        Point3::new(h, -h, 0.0),
        Point3::new(-h, -h, 0.0),
    ]
}

impl MapMarker {
    /// A marker of side `size` at `pose` (marker frame -> map frame).
    pub fn at_pose(id: u32, size: f64, pose: &Isometry3<f64>) -> MapMarker {
        MapMarker {
            id,
            corners_m: local_corners(size).map(|c| {
                let p = pose * c;
                [p.x, p.y, p.z]
            }),
        }
    }

    /// The corners as points.
    pub fn corners(&self) -> [Point3<f64>; 4] {
        self.corners_m.map(|c| Point3::new(c[0], c[1], c[2]))
    }

    /// The marker's pose (marker frame -> map frame) fitted to its corners: origin at their
    /// centre, x along the top and bottom sides, z the face normal.
    pub fn pose(&self) -> Isometry3<f64> {
        let c = self.corners();
        let centre = Point3::from((c[0].coords + c[1].coords + c[2].coords + c[3].coords) / 4.0);
        let x = (c[1] - c[0]) + (c[2] - c[3]);
        let y = (c[0] - c[3]) + (c[1] - c[2]);
        let z = x.cross(&y).normalize();
        let x = x.normalize();
        let y = z.cross(&x);
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        Isometry3::from_parts(
            Translation3::from(centre.coords),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    }
}

impl MarkerMap {
    /// An empty map.
    pub fn new(dictionary: &str, marker_size_m: f64) -> MarkerMap {
        MarkerMap {
            format: FORMAT.to_string(),
            dictionary: dictionary.to_string(),
            marker_size_m,
            markers: Vec::new(),
        }
    }

    /// Checks the map; `name` names the file in messages.
    pub fn check(&self, name: &str) -> Result<()> {
        let at = |key: String| Location::file(name).at_field(key);
        if self.format != FORMAT {
            return Err(Error::input(
                at("format".into()),
                format!("'{}': expected '{FORMAT}'", self.format),
            ));
        }
        if !(self.marker_size_m > 0.0 && self.marker_size_m.is_finite()) {
            return Err(Error::input(
                at("marker_size_m".into()),
                format!("{}: expected a positive size", self.marker_size_m),
            ));
        }
        if self.markers.is_empty() {
            return Err(Error::input(at("markers".into()), "the map has no markers"));
        }
        let mut seen = std::collections::HashMap::new();
        for (i, m) in self.markers.iter().enumerate() {
            if let Some(first) = seen.insert(m.id, i) {
                return Err(Error::input(
                    at(format!("markers[{i}].id")),
                    format!("duplicate marker id {} (also markers[{first}])", m.id),
                ));
            }
            if m.corners_m.iter().flatten().any(|v| !v.is_finite()) {
                return Err(Error::input(
                    at(format!("markers[{i}].corners_m")),
                    "corners must be finite numbers",
                ));
            }
            let side = (m.corners()[1] - m.corners()[0]).norm();
            if side < 1e-6 {
                return Err(Error::input(
                    at(format!("markers[{i}].corners_m")),
                    "degenerate marker: its corners coincide",
                ));
            }
        }
        Ok(())
    }

    /// Checks every id against a dictionary.
    pub fn check_ids(
        &self,
        name: &str,
        dict: &crate::markers::dictionary::Dictionary,
    ) -> Result<()> {
        for (i, m) in self.markers.iter().enumerate() {
            dict.check_id(m.id).map_err(|e| match e {
                Error::Input { message, .. } => Error::input(
                    Location::file(name).at_field(format!("markers[{i}].id")),
                    message,
                ),
                e => e,
            })?;
        }
        Ok(())
    }

    /// Marker with this id, if mapped.
    pub fn get(&self, id: u32) -> Option<&MapMarker> {
        self.markers.iter().find(|m| m.id == id)
    }

    /// A lookup table id -> index in `markers`, sized to the largest id.
    pub fn index(&self) -> Vec<Option<usize>> {
        let n = self
            .markers
            .iter()
            .map(|m| m.id as usize + 1)
            .max()
            .unwrap_or(0);
        let mut idx = vec![None; n];
        for (i, m) in self.markers.iter().enumerate() {
            idx[m.id as usize] = Some(i);
        }
        idx
    }
}

/// A grid of markers on a plane: `cols x rows` markers with ids from `first_id`, `pitch`
/// metres apart, the board at `pose` (board frame -> map frame; the board's x right, y up).
pub fn grid(
    first_id: u32,
    cols: u32,
    rows: u32,
    size: f64,
    pitch: f64,
    pose: &Isometry3<f64>,
) -> Vec<MapMarker> {
    let mut out = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            let x = (f64::from(c) - f64::from(cols - 1) / 2.0) * pitch;
            let y = (f64::from(rows - 1) / 2.0 - f64::from(r)) * pitch;
            let local = Isometry3::translation(x, y, 0.0);
            out.push(MapMarker::at_pose(
                first_id + r * cols + c,
                size,
                &(pose * local),
            ));
        }
    }
    out
}

/// The rotation taking the marker's z (face normal) to `normal`, x kept horizontal when it
/// can be (z up in the map): a wall marker facing `normal`.
pub fn facing(normal: Vector3<f64>) -> UnitQuaternion<f64> {
    let z = normal.normalize();
    let up = Vector3::z();
    let x = if z.cross(&up).norm() > 1e-6 {
        up.cross(&z).normalize()
    } else {
        Vector3::x()
    };
    let y = z.cross(&x);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Matrix3::from_columns(
        &[x, y, z],
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_recovers_the_placement() {
        let pose = Isometry3::new(Vector3::new(1.0, 2.0, 0.5), Vector3::new(0.3, -0.2, 1.1));
        let m = MapMarker::at_pose(7, 0.0992, &pose);
        let back = m.pose();
        assert!((back.translation.vector - pose.translation.vector).norm() < 1e-12);
        assert!(back.rotation.angle_to(&pose.rotation) < 1e-12);
    }

    #[test]
    fn refuses_duplicate_ids() {
        let mut map = MarkerMap::new("ARUCO_MIP_36H12", 0.1);
        map.markers = grid(0, 2, 1, 0.1, 0.2, &Isometry3::identity());
        map.markers[1].id = 0;
        let e = map.check("m.json").unwrap_err().to_string();
        assert!(
            e.contains("m.json, 'markers[1].id': duplicate marker id 0"),
            "{e}"
        );
    }
}
