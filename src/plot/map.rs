//! A marker map (`tarantula-marker-map/1`, as `track map` writes it): each marker as its
//! square with its id, the camera of each mapped view as a dot with its viewing direction,
//! and optionally a camera path from a pose table.

use super::scene::{Mark, P3, Projection, Scene};
use super::{Backend, DrawResult, Figure, Format, series_color};
use crate::error::{Error, Location, Result};
use crate::io::PoseDoc;
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Deserialize;

/// The map's format name.
pub const FORMAT: &str = "tarantula-marker-map/1";

/// A marker: id and corners (m, map frame).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Marker {
    /// Id.
    pub id: u32,
    /// Corners, m.
    pub corners_m: [[f64; 3]; 4],
}

/// A mapped view: its camera pose.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct View {
    /// Camera -> map.
    pub pose: PoseDoc,
}

/// The parts of a marker map this plot reads (other keys are ignored).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct MapDoc {
    /// Must be [`FORMAT`].
    pub format: String,
    /// Marker side (m).
    pub marker_size_m: f64,
    /// Markers.
    pub markers: Vec<Marker>,
    /// Mapped views (absent in a plain map).
    #[serde(default)]
    pub views: Vec<View>,
}

/// The map picture.
#[derive(Debug, Clone)]
pub struct MapPlot {
    /// Title.
    pub title: String,
    /// The map.
    pub map: MapDoc,
    /// A camera path (m), e.g. the `track` pose table, if any.
    pub path: Option<Vec<P3>>,
    /// View.
    pub projection: Projection,
}

impl MapPlot {
    /// Reads a marker map; checks its format and that it has markers.
    pub fn read(path: &str, projection: Projection) -> Result<MapPlot> {
        let map: MapDoc = super::data::read_document(path, FORMAT)?;
        if map.markers.is_empty() {
            return Err(Error::input(
                Location::file(path).at_field("markers"),
                "the map has no markers",
            ));
        }
        Ok(MapPlot {
            title: String::new(),
            map,
            path: None,
            projection,
        })
    }
}

/// Camera position and a point `len` along its optical axis (camera z).
fn camera_axis(p: &PoseDoc, len: f64) -> Option<(P3, P3)> {
    let z = p.isometry()?.rotation * Vector3::z() * len;
    let at = [p.x_m, p.y_m, p.z_m];
    Some((at, [at[0] + z.x, at[1] + z.y, at[2] + z.z]))
}

impl Figure for MapPlot {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult {
        let mut marks = Vec::new();
        let square = series_color(0);
        for (k, m) in self.map.markers.iter().enumerate() {
            let mut pts = m.corners_m.to_vec();
            pts.push(m.corners_m[0]);
            marks.push(Mark::Line {
                points: pts,
                color: square,
                width: 2,
                dashed: false,
                label: (k == 0)
                    .then(|| format!("markers ({:.1} mm)", 1e3 * self.map.marker_size_m)),
            });
            // The first corner (top-left) marked, so the marker's orientation shows.
            marks.push(Mark::Dots {
                points: vec![m.corners_m[0]],
                color: square,
                radius: 3,
                label: None,
            });
            let c = [0, 1, 2].map(|i| m.corners_m.iter().map(|p| p[i]).sum::<f64>() / 4.0);
            marks.push(Mark::Text {
                at: c,
                text: m.id.to_string(),
                color: RGBColor(30, 30, 30),
            });
        }
        let cam = series_color(1);
        let len = 2.0 * self.map.marker_size_m;
        let axes: Vec<(P3, P3)> = self
            .map
            .views
            .iter()
            .filter_map(|v| camera_axis(&v.pose, len))
            .collect();
        if !axes.is_empty() {
            marks.push(Mark::Dots {
                points: axes.iter().map(|a| a.0).collect(),
                color: cam,
                radius: 4,
                label: Some(format!("cameras ({} views)", axes.len())),
            });
            for (from, to) in axes {
                marks.push(Mark::Arrow {
                    from,
                    to,
                    color: cam,
                    label: None,
                });
            }
        }
        if let Some(p) = &self.path {
            marks.push(Mark::Line {
                points: p.clone(),
                color: series_color(2),
                width: 2,
                dashed: false,
                label: Some("camera path".into()),
            });
        }
        Scene {
            title: self.title.clone(),
            marks,
        }
        .draw(root, self.projection, format)
    }
}
