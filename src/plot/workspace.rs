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

/// A drain cross-section in the frontal (x, z) plane, centred on x = 0, as `workspace
/// --drain-m` describes it: vertical walls `width` (W) apart, a centre channel of width
/// `channel` (w) between two pavements inclined by `psi` (rising toward the walls), and the
/// walls' top `depth` (h) above the pavements' inner edges at `floor_z`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drain {
    /// Width W between the walls (m).
    pub width: f64,
    /// Width w of the centre channel (m).
    pub channel: f64,
    /// Depth h (m).
    pub depth: f64,
    /// Pavement inclination psi (rad).
    pub psi: f64,
    /// z of the pavements' inner edges in the trunk frame (m); `None`: the cloud's lowest point.
    pub floor_z: Option<f64>,
}

impl Drain {
    /// Checks the dimensions: positive, `w < W`, |psi| < 45 deg, pavements below the top.
    pub fn validate(&self) -> Result<()> {
        let ok = self.width > 0.0
            && self.channel > 0.0
            && self.depth > 0.0
            && self.channel < self.width
            && self.psi.abs() < std::f64::consts::FRAC_PI_4
            && self.rise() < self.depth;
        if ok {
            Ok(())
        } else {
            Err(Error::geometry(format!(
                "drain cross-section W = {} m, w = {} m, h = {} m, psi = {} deg is not a drain: \
                 need 0 < w < W, h > 0, |psi| < 45 deg and the pavements below the top",
                self.width,
                self.channel,
                self.depth,
                self.psi.to_degrees()
            )))
        }
    }

    /// Height of the pavement at the walls above its inner edge (m).
    fn rise(&self) -> f64 {
        0.5 * (self.width - self.channel) * self.psi.tan()
    }

    /// The outline (x, z) from the top of the left wall to the top of the right wall, the
    /// channel drawn as a notch of depth min(w/2, h/4).
    pub fn outline(&self, floor_z: f64) -> [(f64, f64); 8] {
        let (hw, hc, top) = (0.5 * self.width, 0.5 * self.channel, floor_z + self.depth);
        let wall_foot = floor_z + self.rise();
        let notch = floor_z - hc.min(0.25 * self.depth);
        [
            (-hw, top),
            (-hw, wall_foot),
            (-hc, floor_z),
            (-hc, notch),
            (hc, notch),
            (hc, floor_z),
            (hw, wall_foot),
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
        let coloring = match coloring {
            Coloring::Value { header, .. } if crate::units::split(&header).is_none() => {
                match categories(&points.values[3], &header) {
                    Some((names, index)) => {
                        (points.categories, points.category) = (names, index);
                        Coloring::Category
                    }
                    None => Coloring::Value { header, to_si: 1.0 },
                }
            }
            other => other,
        };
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

/// A column of whole numbers without a unit (`segment`, `id`) with at most as many distinct
/// values as there are series colours, as categories: their names (`segment 3`, in
/// increasing order) and each row's index among them. `None` for any other column.
fn categories(values: &[f64], header: &str) -> Option<(Vec<String>, Vec<u32>)> {
    let whole = |v: f64| v.fract() == 0.0 && v.abs() < 1e15;
    if !values.iter().all(|&v| whole(v)) {
        return None;
    }
    let mut distinct: Vec<i64> = values.iter().map(|&v| v as i64).collect();
    distinct.sort_unstable();
    distinct.dedup();
    if distinct.len() > super::PALETTE.len() {
        return None;
    }
    let index = values
        .iter()
        .map(|&v| distinct.binary_search(&(v as i64)).unwrap_or(0) as u32)
        .collect();
    let names = distinct.iter().map(|v| format!("{header} {v}")).collect();
    Some((names, index))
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
                let whole = v[3].iter().all(|x| x.fract() == 0.0) && *to_si == 1.0;
                color_bar(&bar, &axes::column_label(header), px, shown, whole)
            }
            Coloring::Category => scene.draw(root, self.projection, format),
        }
    }
}

fn drain_label(d: &Drain) -> String {
    format!(
        "drain W {:.2} m, w {:.2} m, h {:.2} m, psi {:.1} deg",
        d.width,
        d.channel,
        d.depth,
        d.psi.to_degrees()
    )
}

/// A vertical colour bar for values in `b`: the label above it, five values beside it (whole
/// numbers only, at their places, for a column of `whole` numbers).
pub fn color_bar<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    px: f64,
    b: Bounds,
    whole: bool,
) -> DrawResult {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let b = if b.span() > 0.0 { b } else { b.padded(0.0) };
    let (w, h) = area.dim_in_pixel();
    let (top, bottom) = ((h / 6) as i32, (h * 5 / 6) as i32);
    let (x0, x1) = ((px * 0.8) as i32, (px * 2.2) as i32);
    let steps = 64;
    for k in 0..steps {
        let t0 = k as f64 / steps as f64;
        let t1 = (k + 1) as f64 / steps as f64;
        let y = |t: f64| bottom - ((bottom - top) as f64 * t).round() as i32;
        area.draw(&Rectangle::new(
            [(x0, y(t1)), (x1, y(t0))],
            ramp(0.5 * (t0 + t1)).filled(),
        ))?;
    }
    area.draw(&Rectangle::new([(x0, top), (x1, bottom)], BLACK))?;
    let style = axes::font(px * 0.85).pos(Pos::new(HPos::Left, VPos::Center));
    let mut ticks: Vec<f64> = (0..=4).map(|k| b.min + k as f64 / 4.0 * b.span()).collect();
    if whole {
        ticks.iter_mut().for_each(|v| *v = v.round() + 0.0);
        ticks.dedup();
    }
    for v in ticks {
        let t = (v - b.min) / b.span();
        let y = bottom - ((bottom - top) as f64 * t).round() as i32;
        area.draw(&PathElement::new(vec![(x1, y), (x1 + 4, y)], BLACK))?;
        let text = if whole {
            format!("{v}")
        } else {
            axes::tick_label(v, b.span())
        };
        area.draw(&Text::new(text, (x1 + 7, y), style.clone()))?;
    }
    let title = axes::font(px).pos(Pos::new(HPos::Center, VPos::Bottom));
    let centre = (w as i32 / 2).max(x1);
    area.draw(&Text::new(
        label.to_string(),
        (centre, top - (px * 0.6) as i32),
        title,
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drain_outline_has_walls_pavements_and_channel() {
        let d = Drain {
            width: 1.4,
            channel: 0.4,
            depth: 0.8,
            psi: 10f64.to_radians(),
            floor_z: None,
        };
        d.validate().unwrap();
        let o = d.outline(-1.0);
        // Vertical walls W apart, their tops h above the pavements' inner edges.
        let near =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
        assert!(near(o[0], (-0.7, -0.2)), "{:?}", o[0]);
        assert_eq!(o[0].0, o[1].0);
        assert!(near(o[7], (0.7, -0.2)), "{:?}", o[7]);
        // Pavements inclined by psi, rising toward the walls.
        let slope = (o[6].1 - o[5].1) / (o[6].0 - o[5].0);
        assert!((slope - d.psi.tan()).abs() < 1e-12);
        // The channel is w wide.
        assert!((o[4].0 - o[3].0 - 0.4).abs() < 1e-12);
        assert!(Drain { channel: 2.0, ..d }.validate().is_err());
        assert!(Drain { depth: 0.0, ..d }.validate().is_err());
    }
}
