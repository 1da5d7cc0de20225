//! Joint-axis fits (Fig. 13/14) from `fit-joint`: the measured points, the fitted circle
//! (revolute) or line (prismatic), the axis vector, and each point's residual; several joints
//! in one 3D view, optionally with the trunk rectangle through the proximal joint centres.

use super::axes::{self, Axis, Bounds};
use super::data;
use super::legend::{self, Drawn, Key};
use super::scene::{Mark, P3, Projection, Scene};
use super::{Backend, DrawResult, Figure, Format, series_color};
use crate::error::{Error, Location, Result};
use crate::io::TableReader;
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Deserialize;

/// The axis document's format name.
pub const FORMAT: &str = "tarantula-joint-axis/1";

/// The parts of a `tarantula-joint-axis/1` document this plot reads.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct AxisDoc {
    /// `revolute` or `prismatic`.
    pub kind: String,
    /// Unit axis direction.
    pub direction: [f64; 3],
    /// A point of the axis (the circle centre for a revolute joint), m.
    pub point_m: [f64; 3],
    /// Circle radius (revolute), m.
    pub radius_m: Option<f64>,
}

/// One fitted joint: its label, points and axis.
#[derive(Debug, Clone, PartialEq)]
pub struct JointFit {
    /// Legend label.
    pub label: String,
    /// Measured points (m).
    pub points: Vec<P3>,
    /// The fitted axis.
    pub axis: AxisDoc,
}

impl JointFit {
    /// Reads a point table (`x,y,z` in any length unit) and its axis document.
    pub fn read(points: &str, axis: &str, label: &str) -> Result<JointFit> {
        let doc: AxisDoc = data::read_document(axis, FORMAT)?;
        let at = |k: &str| Location::file(axis).at_field(k);
        let d = Vector3::from(doc.direction);
        let finite = doc
            .direction
            .iter()
            .chain(&doc.point_m)
            .all(|v| v.is_finite());
        if !finite || d.norm() <= 1e-9 {
            return Err(Error::input(
                at("direction"),
                "needs a finite, non-zero direction",
            ));
        }
        match (doc.kind.as_str(), doc.radius_m) {
            ("revolute", Some(r)) if r > 0.0 && r.is_finite() => {}
            ("revolute", _) => {
                return Err(Error::input(
                    at("radius_m"),
                    "a revolute fit needs a positive radius",
                ));
            }
            ("prismatic", _) => {}
            (other, _) => {
                return Err(Error::input(
                    at("kind"),
                    format!("expected \"revolute\" or \"prismatic\", found \"{other}\""),
                ));
            }
        }
        let mut table = TableReader::open(Some(points))?;
        let columns = data::xyz(&table, "")?;
        let t = data::load(&mut table, &columns, None)?;
        let points = (0..t.rows)
            .map(|r| [0, 1, 2].map(|k| t.values[k][r]))
            .collect();
        Ok(JointFit {
            label: label.to_string(),
            points,
            axis: doc,
        })
    }

    fn centre_and_direction(&self) -> (Vector3<f64>, Vector3<f64>) {
        (
            Vector3::from(self.axis.point_m),
            Vector3::from(self.axis.direction).normalize(),
        )
    }

    /// Distance (m) of each point from the fitted circle or line.
    pub fn residuals(&self) -> Vec<f64> {
        let (c, n) = self.centre_and_direction();
        self.points
            .iter()
            .map(|p| {
                let v = Vector3::from(*p) - c;
                let along = v.dot(&n);
                let off = (v - along * n).norm();
                match self.axis.radius_m {
                    Some(r) if self.axis.kind == "revolute" => (off - r).hypot(along),
                    _ => off,
                }
            })
            .collect()
    }

    /// The fitted shape as a polyline: the circle, or the line over the points' extent.
    pub fn shape(&self) -> Vec<P3> {
        let (c, n) = self.centre_and_direction();
        let to = |v: Vector3<f64>| [v.x, v.y, v.z];
        match self.axis.radius_m {
            Some(r) if self.axis.kind == "revolute" => {
                let e1 = n
                    .cross(&if n.x.abs() < 0.9 {
                        Vector3::x()
                    } else {
                        Vector3::y()
                    })
                    .normalize();
                let e2 = n.cross(&e1);
                (0..=96)
                    .map(|k| {
                        let t = std::f64::consts::TAU * k as f64 / 96.0;
                        to(c + r * (t.cos() * e1 + t.sin() * e2))
                    })
                    .collect()
            }
            _ => {
                let s = Bounds::of(self.points.iter().map(|p| (Vector3::from(*p) - c).dot(&n)));
                vec![to(c + s.min * n), to(c + s.max * n)]
            }
        }
    }

    /// The axis arrow: from the centre (revolute) or the first point's foot (prismatic), as
    /// long as the radius or half the stroke.
    fn arrow(&self) -> (P3, P3) {
        let (c, n) = self.centre_and_direction();
        let len = match self.axis.radius_m {
            Some(r) if self.axis.kind == "revolute" => r,
            _ => {
                let s = Bounds::of(self.points.iter().map(|p| (Vector3::from(*p) - c).dot(&n)));
                0.5 * s.span().max(1e-3)
            }
        };
        let tip = c + len * n;
        (self.axis.point_m, [tip.x, tip.y, tip.z])
    }
}

/// The joint-fit picture: the geometry and a residual panel.
#[derive(Debug, Clone)]
pub struct JointFits {
    /// Title.
    pub title: String,
    /// The fitted joints.
    pub fits: Vec<JointFit>,
    /// Trunk corners (e.g. the proximal joints' centres J1..J4), drawn as a closed polygon.
    pub trunk: Vec<P3>,
    /// View of the geometry.
    pub projection: Projection,
}

/// The trunk corners of a joint-fit picture: the fitted points of the axis documents of the
/// proximal joints J1..J4.
pub fn read_trunk(files: &[String]) -> Result<Vec<P3>> {
    files
        .iter()
        .map(|f| data::read_document::<AxisDoc>(f, FORMAT).map(|d| d.point_m))
        .collect()
}

impl Figure for JointFits {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult {
        let area = axes::titled(root, &self.title)?;
        let (w, _) = area.dim_in_pixel();
        let (left, right) = area.split_horizontally(w * 3 / 5);
        let mut marks = Vec::new();
        for (k, f) in self.fits.iter().enumerate() {
            let color = series_color(k);
            marks.push(Mark::Dots {
                points: f.points.clone(),
                color,
                radius: 3,
                label: Some(format!("{} points", f.label)),
            });
            marks.push(Mark::Line {
                points: f.shape(),
                color,
                width: 2,
                dashed: false,
                label: None,
            });
            let (from, to) = f.arrow();
            marks.push(Mark::Arrow {
                from,
                to,
                color: BLACK,
                label: (k == 0).then(|| "fitted circle / line and axis".to_string()),
            });
        }
        if self.trunk.len() > 2 {
            let mut t = self.trunk.clone();
            t.push(t[0]);
            marks.push(Mark::Line {
                points: t,
                color: RGBColor(90, 90, 90),
                width: 3,
                dashed: false,
                label: Some("trunk".into()),
            });
        }
        Scene {
            title: "points and fitted axes".into(),
            marks,
        }
        .draw(&left, self.projection, format)?;
        // Residuals against point index, always with their legend: the rms is the panel's
        // main number.
        let residuals = Residuals {
            values: self
                .fits
                .iter()
                .map(|f| f.residuals().iter().map(|r| 1e3 * r).collect())
                .collect(),
        };
        let entries = self
            .fits
            .iter()
            .zip(&residuals.values)
            .enumerate()
            .map(|(k, (f, r))| {
                let rms = (r.iter().map(|v| v * v).sum::<f64>() / r.len().max(1) as f64).sqrt();
                (
                    format!("{} rms {rms:.3} mm", f.label),
                    series_color(k),
                    Key::Dot,
                )
            })
            .collect();
        legend::draw_with_legend(&residuals, &right, &entries, 1, format)
    }
}

/// The residual panel: per fit, each point's distance from the fit (mm).
struct Residuals {
    values: Vec<Vec<f64>>,
}

impl legend::Chart for Residuals {
    fn chart<DB: Backend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        headroom: u32,
        paint: Option<Format>,
    ) -> DrawResult<Drawn> {
        let n = self.values.iter().map(Vec::len).max().unwrap_or(1);
        let mut yb = Bounds::of(self.values.iter().flatten().copied());
        yb.add(0.0);
        // Exact fits (all residuals 0 to rounding) get a readable 1 um tall axis, not ticks
        // of 1e-14 mm that all read 0.00000000.
        yb.add(yb.min + 1e-3);
        let points = Bounds {
            min: 0.0,
            max: n.saturating_sub(1) as f64,
        };
        let mut chart = axes::chart2(
            area,
            "residuals",
            &Axis::new("point", points),
            &Axis::new("distance from fit (mm)", yb),
            false,
            headroom,
        )?;
        let pa = chart.plotting_area();
        let base = pa.get_base_pixel();
        let ink = self
            .values
            .iter()
            .flat_map(|r| r.iter().enumerate())
            .map(|(i, &v)| {
                let (u, w) = pa.map_coordinate(&(i as f64, v));
                (u - base.0, w - base.1)
            })
            .collect();
        let plot = legend::plot_rect(area, pa);
        if paint.is_some() {
            for (k, r) in self.values.iter().enumerate() {
                let color = series_color(k);
                chart.draw_series(
                    r.iter()
                        .enumerate()
                        .map(|(i, &v)| Circle::new((i as f64, v), 3, color.filled())),
                )?;
            }
        }
        Ok(Drawn { plot, ink })
    }

    fn has_headroom(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit(kind: &str, radius: Option<f64>, points: Vec<P3>) -> JointFit {
        JointFit {
            label: "j".into(),
            points,
            axis: AxisDoc {
                kind: kind.into(),
                direction: [0.0, 0.0, 2.0],
                point_m: [1.0, 2.0, 0.0],
                radius_m: radius,
            },
        }
    }

    #[test]
    fn circle_residuals_are_distances_to_the_circle() {
        // Radius 0.5 about (1, 2, 0), axis z: a point 0.1 outside in the plane, one 0.2 above
        // the circle, one on it.
        let f = fit(
            "revolute",
            Some(0.5),
            vec![[1.6, 2.0, 0.0], [1.0, 2.5, 0.2], [1.0, 1.5, 0.0]],
        );
        let r = f.residuals();
        assert!(
            (r[0] - 0.1).abs() < 1e-12 && (r[1] - 0.2).abs() < 1e-12 && r[2].abs() < 1e-12,
            "{r:?}"
        );
        let shape = f.shape();
        assert!(
            shape
                .iter()
                .all(|p| ((p[0] - 1.0).hypot(p[1] - 2.0) - 0.5).abs() < 1e-12 && p[2] == 0.0)
        );
    }

    #[test]
    fn line_residuals_and_extent() {
        let f = fit("prismatic", None, vec![[1.0, 2.3, -0.1], [1.0, 2.0, 0.4]]);
        let r = f.residuals();
        assert!((r[0] - 0.3).abs() < 1e-12 && r[1].abs() < 1e-12, "{r:?}");
        assert_eq!(f.shape(), vec![[1.0, 2.0, -0.1], [1.0, 2.0, 0.4]]);
    }
}
