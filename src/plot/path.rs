//! A driven path (Fig. 16) from a pose table (`track` output: frame, t_s, x_m, y_m, z_m, ...):
//! in a plane or in 3D, with start and end marked and the travelled length, optionally
//! against reference paths (odometry, ground truth).

use super::data;
use super::scene::{Mark, Projection, Scene};
use super::{Backend, DrawResult, Figure, Format, series_color};
use crate::error::Result;
use crate::io::TableReader;
use crate::units::Quantity;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One path: label and points (m).
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Legend label.
    pub label: String,
    /// Positions in row order.
    pub points: Vec<[f64; 3]>,
}

impl Track {
    /// Reads `x,y[,z]` (any length unit; z = 0 without a z column, as in odometry tables)
    /// of every row of a pose table. Rows whose `status` column (as `track` writes it) is not
    /// `ok` are skipped.
    pub fn read(path: &str, label: &str) -> Result<Track> {
        let mut table = TableReader::open(Some(path))?;
        let mut columns = vec![
            table.require_quantity("x", Quantity::Length)?,
            table.require_quantity("y", Quantity::Length)?,
        ];
        let flat = table.quantity("z", Quantity::Length)?.is_none();
        columns.extend(table.quantity("z", Quantity::Length)?);
        let status = table.find("status");
        let t = data::load(&mut table, &columns, status)?;
        let ok = t.categories.iter().position(|c| c == "ok");
        let points = (0..t.rows)
            .filter(|&r| status.is_none() || Some(t.category[r] as usize) == ok)
            .map(|r| [0, 1, 2].map(|k| if flat && k == 2 { 0.0 } else { t.values[k][r] }))
            .collect::<Vec<_>>();
        if points.is_empty() {
            return Err(crate::error::Error::input(
                crate::error::Location::file(path).at_field("status"),
                "no rows with status 'ok'",
            ));
        }
        Ok(Track {
            label: label.to_string(),
            points,
        })
    }

    /// Length along the path (m).
    pub fn length(&self) -> f64 {
        self.points
            .windows(2)
            .map(|w| {
                (0..3)
                    .map(|k| (w[1][k] - w[0][k]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turn_angles() {
        assert!((turn_deg([0.0, 1.0, 0.0], [1.0, 0.0, 0.0]) - 90.0).abs() < 1e-12);
        assert!((turn_deg([0.0, 2.0, 0.0], [0.0, 1.0, 0.0])).abs() < 1e-6);
        let a = 87.8f64.to_radians();
        assert!((turn_deg([0.0, 1.0, 0.0], [a.sin(), a.cos(), 0.0]) - 87.8).abs() < 1e-9);
    }
}

/// A fitted straight segment (`track path --segments` row).
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Start point (m).
    pub start: [f64; 3],
    /// End point (m).
    pub end: [f64; 3],
    /// Unit direction.
    pub dir: [f64; 3],
    /// Length (m).
    pub length: f64,
}

/// Reads a segments table: `start_{x,y,z}_<len>`, `end_{x,y,z}_<len>`, `dir_{x,y,z}`,
/// `length_<len>` per row.
pub fn read_segments(path: &str) -> Result<Vec<Segment>> {
    let mut table = TableReader::open(Some(path))?;
    let mut columns = data::xyz(&table, "start_")?.to_vec();
    columns.extend(data::xyz(&table, "end_")?);
    for d in ["dir_x", "dir_y", "dir_z"] {
        columns.push(table.require(d)?);
    }
    columns.push(table.require_quantity("length", Quantity::Length)?);
    let t = data::load(&mut table, &columns, None)?;
    Ok((0..t.rows)
        .map(|r| {
            let v = |k: usize| t.values[k][r];
            Segment {
                start: [v(0), v(1), v(2)],
                end: [v(3), v(4), v(5)],
                dir: [v(6), v(7), v(8)],
                length: v(9),
            }
        })
        .collect())
}

/// The angle between two directions (deg, 0..180).
pub fn turn_deg(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot: f64 = (0..3).map(|k| a[k] * b[k]).sum();
    let na = a.iter().map(|v| v * v).sum::<f64>().sqrt();
    let nb = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

/// The path picture: the first track is the measured one, the others references.
#[derive(Debug, Clone)]
pub struct PathPlot {
    /// Title.
    pub title: String,
    /// Tracks.
    pub tracks: Vec<Track>,
    /// Fitted segments of the first track, annotated with lengths and turn angles.
    pub segments: Vec<Segment>,
    /// View.
    pub projection: Projection,
}

impl Figure for PathPlot {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult {
        let mut marks = Vec::new();
        for (k, t) in self.tracks.iter().enumerate() {
            let color = series_color(k);
            marks.push(Mark::Line {
                points: t.points.clone(),
                color,
                width: 2,
                dashed: k > 0,
                label: Some(format!("{} ({:.3} m)", t.label, t.length())),
            });
        }
        if let Some(t) = self.tracks.first() {
            let (first, last) = (t.points[0], t.points[t.points.len() - 1]);
            marks.push(Mark::Dots {
                points: vec![first],
                color: RGBColor(44, 160, 44),
                radius: 6,
                label: Some("start".into()),
            });
            marks.push(Mark::Dots {
                points: vec![last],
                color: BLACK,
                radius: 6,
                label: Some("end".into()),
            });
        }
        let ink = RGBColor(30, 30, 30);
        for (k, seg) in self.segments.iter().enumerate() {
            marks.push(Mark::Line {
                points: vec![seg.start, seg.end],
                color: ink,
                width: 1,
                dashed: false,
                label: (k == 0).then(|| "fitted segments".to_string()),
            });
            let mid = [0, 1, 2].map(|i| 0.5 * (seg.start[i] + seg.end[i]));
            marks.push(Mark::Text {
                at: mid,
                text: format!("S{} {:.3} m", k + 1, seg.length),
                color: ink,
            });
            if let Some(next) = self.segments.get(k + 1) {
                marks.push(Mark::Text {
                    at: seg.end,
                    text: format!("turn {:.1} deg", turn_deg(seg.dir, next.dir)),
                    color: ink,
                });
            }
        }
        Scene {
            title: self.title.clone(),
            marks,
        }
        .draw(root, self.projection, format)
    }
}
