//! The four-wheel-steer base from a `maneuverability analyze` report: the base polygon through
//! the wheel contacts, each wheel's rolling direction as an arrow (scaled by its speed when a
//! wheel-command row is given), the wheel axles and the instantaneous centre of rotation.

use super::scene::{Mark, Projection, Scene};
use super::{Backend, DrawResult, Figure, Format, series_color};
use crate::error::{Error, Location, Result};
use crate::io::TableReader;
use crate::units::Quantity;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Deserialize;

/// The report's format name.
pub const FORMAT: &str = "tarantula-maneuverability/1";

/// One wheel of the report (base frame).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Wheel {
    /// Leg name.
    pub name: String,
    /// Contact x (m).
    pub x_m: f64,
    /// Contact y (m).
    pub y_m: f64,
    /// Rolling direction, deg counter-clockwise from x.
    pub heading_deg: f64,
}

/// The instantaneous centre of rotation as the report gives it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Icr {
    /// True for a translation (ICR at infinity).
    pub at_infinity: bool,
    /// Finite ICR x (m).
    pub x_m: Option<f64>,
    /// Finite ICR y (m).
    pub y_m: Option<f64>,
}

/// The parts of a maneuverability report this plot reads (other keys are ignored).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Report {
    /// Must be [`FORMAT`].
    pub format: String,
    /// The wheels.
    pub wheels: Vec<Wheel>,
    /// ICR; null when the steering admits no motion without slip.
    pub icr: Option<Icr>,
    /// Degree of mobility.
    pub mobility: Option<i64>,
    /// Degree of steerability.
    pub steerability: Option<i64>,
}

/// The wheels picture.
#[derive(Debug, Clone)]
pub struct Wheels {
    /// Title.
    pub title: String,
    /// The report.
    pub report: Report,
    /// Signed ground speed of each wheel (m/s), when a command row was given.
    pub speeds: Option<Vec<f64>>,
}

impl Wheels {
    /// Reads a report and, optionally, row `row` (0-based) of a wheel-command table
    /// (`<leg>.speed_m_s` per wheel, as `maneuverability ik` writes).
    pub fn read(path: &str, commands: Option<(&str, usize)>) -> Result<Wheels> {
        let report: Report = super::data::read_document(path, FORMAT)?;
        if report.wheels.len() < 2 {
            return Err(Error::input(
                Location::file(path).at_field("wheels"),
                "needs at least two wheels",
            ));
        }
        let speeds = match commands {
            Some((table, row)) => Some(read_speeds(table, row, &report.wheels)?),
            None => None,
        };
        Ok(Wheels {
            title: String::new(),
            report,
            speeds,
        })
    }
}

fn read_speeds(path: &str, row: usize, wheels: &[Wheel]) -> Result<Vec<f64>> {
    let mut table = TableReader::open(Some(path))?;
    let columns = wheels
        .iter()
        .map(|w| table.require_quantity(&format!("{}.speed", w.name), Quantity::LinearVelocity))
        .collect::<Result<Vec<_>>>()?;
    let mut r = 0;
    while table.next_record()? {
        if r == row {
            return columns.iter().map(|c| table.value(c)).collect();
        }
        r += 1;
    }
    Err(Error::input(
        Location::file(path),
        format!("row {} asked for, the table has {r} data rows", row + 1),
    ))
}

impl Figure for Wheels {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult {
        let w = &self.report.wheels;
        let size = w
            .iter()
            .flat_map(|a| w.iter().map(move |b| (a.x_m - b.x_m).hypot(a.y_m - b.y_m)))
            .fold(0.0, f64::max)
            .max(1e-3);
        let top = self
            .speeds
            .as_ref()
            .map_or(1.0, |s| s.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let mut marks = Vec::new();
        let mut base: Vec<[f64; 3]> = w.iter().map(|k| [k.x_m, k.y_m, 0.0]).collect();
        base.push(base[0]);
        marks.push(Mark::Line {
            points: base,
            color: RGBColor(90, 90, 90),
            width: 2,
            dashed: false,
            label: Some("base".into()),
        });
        let icr = self
            .report
            .icr
            .as_ref()
            .and_then(|i| match (i.at_infinity, i.x_m, i.y_m) {
                (false, Some(x), Some(y)) if (x.hypot(y)) < 20.0 * size => Some([x, y, 0.0]),
                _ => None,
            });
        for (k, wheel) in w.iter().enumerate() {
            let color = series_color(k);
            let at = [wheel.x_m, wheel.y_m, 0.0];
            let speed = self.speeds.as_ref().map_or(1.0, |s| s[k]);
            let len = 0.35 * size * if top > 0.0 { speed / top } else { 0.0 };
            let h = wheel.heading_deg.to_radians();
            let label = match &self.speeds {
                Some(_) => format!(
                    "{} {:.1} deg, {:.3} m/s",
                    wheel.name, wheel.heading_deg, speed
                ),
                None => format!("{} {:.1} deg", wheel.name, wheel.heading_deg),
            };
            marks.push(Mark::Arrow {
                from: at,
                to: [at[0] + len * h.cos(), at[1] + len * h.sin(), 0.0],
                color,
                label: Some(label),
            });
            if let Some(c) = icr {
                marks.push(Mark::Line {
                    points: vec![at, c],
                    color,
                    width: 1,
                    dashed: true,
                    label: None,
                });
            }
        }
        if let Some(c) = icr {
            marks.push(Mark::Dots {
                points: vec![c],
                color: BLACK,
                radius: 6,
                label: Some(format!("ICR ({:.3}, {:.3}) m", c[0], c[1])),
            });
        }
        let mut title = self.title.clone();
        if let (Some(m), Some(s)) = (self.report.mobility, self.report.steerability) {
            title.push_str(&format!(" (mobility {m}, steerability {s})"));
        }
        Scene { title, marks }.draw(root, Projection::Xy, format)
    }
}
