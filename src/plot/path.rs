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

/// The path picture: the first track is the measured one, the others references.
#[derive(Debug, Clone)]
pub struct PathPlot {
    /// Title.
    pub title: String,
    /// Tracks.
    pub tracks: Vec<Track>,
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
        Scene {
            title: self.title.clone(),
            marks,
        }
        .draw(root, self.projection, format)
    }
}
