//! Workspace clouds (Fig. 9): reachable wheel-contact points as a 2D projection or a 3D view,
//! coloured by leg or by a column's value, with the drain cross-section drawn over them.

use super::axes::{self, Bounds};
use super::data::{self, Loaded};
use super::scene::{Mark, Projection, Scene};
use super::{Backend, DrawResult, Figure, Format, ramp, series_color};
use crate::error::{Error, Location, Result};
use crate::io::TableReader;
use plotters::coord::Shift;
use plotters::prelude::*;

/// How points are coloured.
#[derive(Debug, Clone, PartialEq)]
pub enum Coloring {
    /// By the category column (leg), one legend entry each.
    Category,
    /// By the value of a numeric column: its header and its unit's factor to SI.
    Value {
        /// Column header, shown on the colour bar.
        header: String,
        /// Factor from the column's unit to SI (values are shown in the column's unit).
        to_si: f64,
    },
}

/// A drain cross-section in the frontal (x, z) plane, centred on x = 0: a V-shaped floor of
/// width `bottom` inclined by `psi` on either side of the centre, and straight walls up to
/// the top width `top` at height `height` above the lowest floor point `floor_z`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drain {
    /// Top width W (m).
    pub top: f64,
    /// Bottom width w (m).
    pub bottom: f64,
    /// Height h (m).
    pub height: f64,
    /// Floor inclination psi (rad).
    pub psi: f64,
    /// z of the floor's centre line in the trunk frame (m); `None`: the cloud's lowest point.
    pub floor_z: Option<f64>,
}

impl Drain {
    /// Checks the dimensions: positive widths and height, `w < W`, |psi| < 45 deg.
    pub fn validate(&self) -> Result<()> {
        let ok = self.top > 0.0
            && self.bottom > 0.0
            && self.height > 0.0
            && self.bottom < self.top
            && self.psi.abs() < std::f64::consts::FRAC_PI_4
            && (0.5 * self.bottom * self.psi.tan()).abs() < self.height;
        if ok {
            Ok(())
        } else {
            Err(Error::geometry(format!(
                "drain cross-section W = {} m, w = {} m, h = {} m, psi = {} deg is not a drain: \
                 need 0 < w < W, h > 0, |psi| < 45 deg and the floor below the top",
                self.top,
                self.bottom,
                self.height,
                self.psi.to_degrees()
            )))
        }
    }

    /// The outline (x, z), from the top of the left wall to the top of the right wall.
    pub fn outline(&self, floor_z: f64) -> [(f64, f64); 5] {
        let rise = 0.5 * self.bottom * self.psi.tan();
        let (hw, hb, top) = (0.5 * self.top, 0.5 * self.bottom, floor_z + self.height);
        [
            (-hw, top),
            (-hb, floor_z + rise),
            (0.0, floor_z),
            (hb, floor_z + rise),
            (hw, top),
        ]
    }
}

/// A workspace picture.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Title.
    pub title: String,
    /// Columns x, y, z (m), then the colour column when colouring by value.
    pub points: Loaded,
    /// The colouring.
    pub coloring: Coloring,
    /// The projection.
    pub projection: Projection,
    /// Drain cross-section to draw, if any.
    pub drain: Option<Drain>,
}

impl Workspace {
    /// Reads a point table with `x_<unit>,y_<unit>,z_<unit>` and optionally `leg`; colours by
    /// `color` (a numeric column, or `leg`; default `leg` when present); keeps only the
    /// categories in `legs` when given (an unknown one is an error).
    pub fn read(
        path: &str,
        color: Option<&str>,
        legs: Option<&[String]>,
        projection: Projection,
        drain: Option<Drain>,
    ) -> Result<Workspace> {
        let mut table = TableReader::open(Some(path))?;
        let mut columns = data::xyz(&table, "")?.to_vec();
        let leg = table.find("leg");
        let at = |f: &str| Location::file(path).at_line(1).at_field(f);
        let coloring = match color {
            None | Some("leg") => {
                if color.is_some() && leg.is_none() {
                    return Err(Error::input(at("leg"), "missing column to colour by"));
                }
                Coloring::Category
            }
            Some(name) => {
                let column = table.require(name)?;
                let to_si = crate::units::split(name).map_or(1.0, |(_, u)| u.to_si);
                let column = crate::io::Column {
                    unit: crate::units::split(name).map(|(_, u)| u),
                    ..column
                };
                columns.push(column);
                Coloring::Value {
                    header: name.to_string(),
                    to_si,
                }
            }
        };
        if legs.is_some() && leg.is_none() {
            return Err(Error::input(at("leg"), "--legs needs a 'leg' column"));
        }
        if let Some(d) = &drain {
            d.validate()?;
        }
        let mut points = data::load(&mut table, &columns, leg)?;
        if let Some(keep) = legs {
            select(&mut points, keep)?;
        }
        Ok(Workspace {
            title: String::new(),
            points,
            coloring,
            projection,
            drain,
        })
    }

    fn color_of(&self, i: usize, value: Bounds) -> RGBColor {
        match self.coloring {
            Coloring::Category => {
                series_color(self.points.category.get(i).map_or(0, |&c| c as usize))
            }
            Coloring::Value { .. } => {
                let v = self.points.values[3][i];
                ramp(if value.span() > 0.0 {
                    (v - value.min) / value.span()
                } else {
                    0.5
                })
            }
        }
    }

    fn floor_z(&self) -> f64 {
        self.drain
            .and_then(|d| d.floor_z)
            .unwrap_or_else(|| Bounds::of(self.points.values[2].iter().copied()).min)
    }
}

/// Keeps the rows whose category is in `keep`.
fn select(points: &mut Loaded, keep: &[String]) -> Result<()> {
    let mut wanted = vec![false; points.categories.len()];
    for k in keep {
        match points.categories.iter().position(|c| c == k) {
            Some(i) => wanted[i] = true,
            None => {
                return Err(Error::input(
                    Location::file(&points.name).at_field("leg"),
                    format!(
                        "no rows of leg '{k}' (legs are: {})",
                        points.categories.join(", ")
                    ),
                ));
            }
        }
    }
    let rows: Vec<usize> = (0..points.rows)
        .filter(|&r| wanted[points.category[r] as usize])
        .collect();
    for v in &mut points.values {
        *v = rows.iter().map(|&r| v[r]).collect();
    }
    let mut renumber = vec![0u32; wanted.len()];
    let mut kept = Vec::new();
    for (i, name) in points.categories.iter().enumerate() {
        if wanted[i] {
            renumber[i] = kept.len() as u32;
            kept.push(name.clone());
        }
    }
    points.category = rows
        .iter()
        .map(|&r| renumber[points.category[r] as usize])
        .collect();
    points.categories = kept;
    points.rows = rows.len();
    Ok(())
}

impl Figure for Workspace {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult {
        let px = axes::text_px(root);
        let v = &self.points.values;
        let value = Bounds::of(v.get(3).into_iter().flatten().copied());
        let color = |i: usize| self.color_of(i, value);
        let mut marks = vec![Mark::Cloud {
            xyz: [&v[0], &v[1], &v[2]],
            color: &color,
        }];
        if self.coloring == Coloring::Category {
            marks.extend(
                self.points
                    .categories
                    .iter()
                    .enumerate()
                    .map(|(k, c)| Mark::Key {
                        label: c.clone(),
                        color: series_color(k),
                    }),
            );
        }
        if let Some(d) = self.drain {
            let outline = d.outline(self.floor_z());
            let ys = match self.projection {
                Projection::Iso(_) => {
                    let b = Bounds::of(v[1].iter().copied());
                    vec![b.min, b.max]
                }
                _ => vec![0.0],
            };
            for (k, y) in ys.into_iter().enumerate() {
                marks.push(Mark::Line {
                    points: outline.iter().map(|&(x, z)| [x, y, z]).collect(),
                    color: BLACK,
                    width: 2,
                    dashed: false,
                    label: (k == 0).then(|| drain_label(&d)),
                });
            }
        }
        let scene = Scene {
            title: self.title.clone(),
            marks,
        };
        match &self.coloring {
            Coloring::Value { header, to_si } => {
                let (w, _) = root.dim_in_pixel();
                let (main, bar) = root.split_horizontally(w - (px * 8.0) as u32);
                scene.draw(&main, self.projection, format)?;
                let shown = Bounds {
                    min: value.min / to_si,
                    max: value.max / to_si,
                };
                color_bar(&bar, &axes::column_label(header), px, shown)
            }
            Coloring::Category => scene.draw(root, self.projection, format),
        }
    }
}

fn drain_label(d: &Drain) -> String {
    format!(
        "drain W {:.2} m, w {:.2} m, h {:.2} m, psi {:.1} deg",
        d.top,
        d.bottom,
        d.height,
        d.psi.to_degrees()
    )
}

/// A vertical colour bar for values in `b` labelled `label`.
pub fn color_bar<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    px: f64,
    b: Bounds,
) -> DrawResult {
    let b = if b.span() > 0.0 { b } else { b.padded(0.0) };
    let (_, h) = area.dim_in_pixel();
    let area = area.margin(h / 8, h / 8, 0, (px * 1.5) as u32);
    let mut chart = ChartBuilder::on(&area)
        .margin(4)
        .y_label_area_size((px * 4.5) as u32)
        .build_cartesian_2d(0.0..1.0, b.min..b.max)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .disable_y_mesh()
        .y_desc(label)
        .label_style(axes::font(px * 0.85))
        .axis_desc_style(axes::font(px))
        .y_label_formatter(&|v| axes::tick_label(*v, b.span()))
        .draw()?;
    let steps = 64;
    chart.draw_series((0..steps).map(|k| {
        let t0 = k as f64 / steps as f64;
        let t1 = (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, b.min + t0 * b.span()), (1.0, b.min + t1 * b.span())],
            ramp(0.5 * (t0 + t1)).filled(),
        )
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drain_outline_is_symmetric_with_floor_slope() {
        let d = Drain {
            top: 1.4,
            bottom: 0.6,
            height: 0.8,
            psi: 10f64.to_radians(),
            floor_z: None,
        };
        d.validate().unwrap();
        let o = d.outline(-1.0);
        assert_eq!(o[2], (0.0, -1.0));
        assert!((o[0].1 - (-0.2)).abs() < 1e-12);
        assert!((o[1].1 - o[3].1).abs() < 1e-12);
        let slope = (o[3].1 - o[2].1) / o[3].0;
        assert!((slope - d.psi.tan()).abs() < 1e-12);
        assert!(Drain { bottom: 2.0, ..d }.validate().is_err());
        assert!(Drain { height: 0.0, ..d }.validate().is_err());
    }
}
