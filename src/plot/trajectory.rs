//! Quantities against time in a grid of panels: joint position, velocity and acceleration
//! from `quintic`, wheel positions from `fk`, and any other time table.

use super::axes::{self, Axis, Bounds, column_label, unit_text};
use super::data;
use super::legend::{self, Drawn, Key};
use super::{Backend, DrawResult, Figure, Format, series_color};
use crate::error::{Error, Location, Result};
use crate::io::{Column, TableReader};
use crate::units::{self, Quantity};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One curve: label and values in the panel's unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Values, one per time sample.
    pub values: Vec<f64>,
}

/// One panel: a title, the y label with its unit, the curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// Y axis label, e.g. `velocity (deg/s)`.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

/// Panels sharing one time axis, laid out in `columns` columns.
#[derive(Debug, Clone, PartialEq)]
pub struct TimePanels {
    /// Title of the whole figure.
    pub title: String,
    /// X label (e.g. `t (s)`).
    pub x_label: String,
    /// Time samples (in the x label's unit).
    pub t: Vec<f64>,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
}

/// Derivative order of a quantity: 0 position, 1 velocity, 2 acceleration; and whether angular.
fn order(q: Quantity) -> Option<(bool, usize)> {
    match q {
        Quantity::Length => Some((false, 0)),
        Quantity::LinearVelocity => Some((false, 1)),
        Quantity::LinearAcceleration => Some((false, 2)),
        Quantity::Angle => Some((true, 0)),
        Quantity::AngularVelocity => Some((true, 1)),
        Quantity::AngularAcceleration => Some((true, 2)),
        _ => None,
    }
}

const ORDER_NAMES: [&str; 3] = ["position", "velocity", "acceleration"];

/// The time column of a table (any time unit) or, without one, a `frame` column.
fn time_column(table: &TableReader) -> Result<(Column, String)> {
    if let Some(c) = data::time(table)? {
        let label = format!("t ({})", c.unit.map_or("s", |u| u.suffix));
        return Ok((c, label));
    }
    if let Some(i) = table.find("frame") {
        return Ok((
            Column {
                index: i,
                header: "frame".into(),
                unit: None,
            },
            "frame".into(),
        ));
    }
    Err(Error::input(
        Location::file(table.name()).at_line(1).at_field("t_s"),
        format!(
            "missing time column 't_<unit>' or 'frame'; columns are: {}",
            crate::error::clip_list(table.headers())
        ),
    ))
}

impl TimePanels {
    /// Reads a time table. A pose table (`<leg>.x_m, ...` as `fk` writes) gives three panels
    /// x, y, z with one curve per leg; any other gives one panel per kind of quantity
    /// (position, velocity, acceleration; angular and linear apart) with one curve per column,
    /// shown in the unit of the first such column. `only` keeps the columns whose name starts
    /// with one of its prefixes (e.g. `leg1.`).
    pub fn read(path: &str, only: Option<&[String]>) -> Result<TimePanels> {
        let mut table = TableReader::open(Some(path))?;
        let (time, x_label) = time_column(&table)?;
        let keep = |h: &str| only.is_none_or(|o| o.iter().any(|p| h.starts_with(p.as_str())));
        let legs: Vec<String> = data::pose_prefixes(&table, false)
            .into_iter()
            .filter(|p| keep(p))
            .collect();
        let time_to_unit = time.unit.map_or(1.0, |u| u.to_si);
        if !legs.is_empty() {
            let mut columns = vec![time];
            for leg in &legs {
                columns.extend(data::xyz(&table, leg)?);
            }
            let t = data::load(&mut table, &columns, None)?;
            let panels = ["x", "y", "z"]
                .iter()
                .enumerate()
                .map(|(k, axis)| Panel {
                    title: format!("wheel {axis}"),
                    y_label: format!("{axis} (m)"),
                    series: legs
                        .iter()
                        .enumerate()
                        .map(|(l, leg)| Series {
                            label: leg.trim_end_matches('.').to_string(),
                            values: t.values[1 + 3 * l + k].clone(),
                        })
                        .collect(),
                })
                .collect();
            return Ok(TimePanels {
                title: String::new(),
                x_label,
                t: t.values[0].iter().map(|v| v / time_to_unit).collect(),
                panels,
                columns: 3,
            });
        }
        // Joint tables: group columns by (angular, order).
        let mut groups: Vec<((bool, usize), Vec<Column>)> = Vec::new();
        for (index, h) in table.headers().iter().enumerate() {
            if index == time.index || !keep(h) {
                continue;
            }
            let Some((_, unit)) = units::split(h) else {
                continue;
            };
            let Some(key) = order(unit.quantity) else {
                continue;
            };
            let column = Column {
                index,
                header: h.clone(),
                unit: Some(unit),
            };
            match groups.iter_mut().find(|g| g.0 == key) {
                Some(g) => g.1.push(column),
                None => groups.push((key, vec![column])),
            }
        }
        if groups.is_empty() {
            return Err(Error::input(
                Location::file(path).at_line(1),
                "no columns to plot: expected joint columns '<joint>_<unit>' (and their \
                 '_s', '_s2' rates) or wheel positions '<leg>.x_m'",
            ));
        }
        groups.sort_by_key(|g| (!g.0.0, g.0.1));
        let columns = groups.len().min(3);
        let mut all = vec![time];
        all.extend(groups.iter().flat_map(|g| g.1.iter().cloned()));
        let t = data::load(&mut table, &all, None)?;
        let mut next = 1;
        let panels = groups
            .iter()
            .map(|((angular, ord), cols)| {
                let unit = cols[0].unit.map_or(1.0, |u| u.to_si);
                let suffix = cols[0].unit.map_or("", |u| u.suffix);
                let series = cols
                    .iter()
                    .map(|c| {
                        let s = Series {
                            label: column_label(&c.header),
                            values: t.values[next].iter().map(|v| v / unit).collect(),
                        };
                        next += 1;
                        s
                    })
                    .collect();
                Panel {
                    title: format!(
                        "{} {}",
                        if *angular { "angular" } else { "linear" },
                        ORDER_NAMES[*ord]
                    ),
                    y_label: format!("{} ({})", ORDER_NAMES[*ord], unit_text(suffix)),
                    series,
                }
            })
            .collect();
        Ok(TimePanels {
            title: String::new(),
            x_label,
            t: t.values[0].iter().map(|v| v / time_to_unit).collect(),
            panels,
            columns,
        })
    }
}

impl Figure for TimePanels {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult {
        let area = axes::titled(root, &self.title)?;
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns);
        let cells = area.split_evenly((rows, columns));
        for (panel, cell) in self.panels.iter().zip(&cells) {
            let entries = panel
                .series
                .iter()
                .enumerate()
                .map(|(k, s)| (s.label.clone(), series_color(k), Key::Line))
                .collect();
            let chart = PanelChart {
                figure: self,
                panel,
            };
            legend::draw_with_legend(&chart, cell, &entries, 2, format)?;
        }
        Ok(())
    }
}

/// One panel of a [`TimePanels`] as a chart.
struct PanelChart<'a> {
    figure: &'a TimePanels,
    panel: &'a Panel,
}

impl legend::Chart for PanelChart<'_> {
    fn chart<DB: Backend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        headroom: u32,
        paint: Option<Format>,
    ) -> DrawResult<Drawn> {
        let t = &self.figure.t;
        let mut yb = Bounds::default();
        for s in &self.panel.series {
            yb.union(Bounds::of(s.values.iter().copied()));
        }
        let mut chart = axes::chart2(
            area,
            &self.panel.title,
            &Axis::new(self.figure.x_label.clone(), Bounds::of(t.iter().copied())),
            &Axis::new(self.panel.y_label.clone(), yb),
            false,
            headroom,
        )?;
        let pa = chart.plotting_area();
        let base = pa.get_base_pixel();
        let mut ink = Vec::new();
        let mut pixels = Vec::with_capacity(t.len());
        for s in &self.panel.series {
            pixels.clear();
            pixels.extend(t.iter().zip(&s.values).map(|(&x, &y)| {
                let (u, v) = pa.map_coordinate(&(x, y));
                (u - base.0, v - base.1)
            }));
            legend::trace(&pixels, &mut ink);
        }
        let plot = legend::plot_rect(area, pa);
        if paint.is_some() {
            for (k, s) in self.panel.series.iter().enumerate() {
                chart.draw_series(LineSeries::new(
                    t.iter().copied().zip(s.values.iter().copied()),
                    series_color(k).stroke_width(2),
                ))?;
            }
        }
        Ok(Drawn { plot, ink })
    }

    fn has_headroom(&self) -> bool {
        true
    }
}
