//! Geometry pictures as a list of marks in 3D (trunk frame: x right, y forward, z up), drawn
//! in a plane projection or a 3D view with one code path: marks are mapped to pixels through
//! the chart's coordinates and painted on its plotting area, with a legend of the labelled
//! marks.

use super::axes::{self, Axis, Bounds, View, p3};
use super::dense::draw_points;
use super::{Backend, DrawResult, Format};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A projection plane or a 3D view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Top view: x right, y forward.
    Xy,
    /// Frontal plane: x right, z up.
    Xz,
    /// Side view: y forward, z up.
    Yz,
    /// 3D view from the given direction.
    Iso(View),
}

impl Projection {
    /// The two coordinate indices shown by a plane projection.
    fn plane(self) -> (usize, usize) {
        match self {
            Projection::Xy => (0, 1),
            Projection::Yz => (1, 2),
            _ => (0, 2),
        }
    }
}

/// A point in the scene (m).
pub type P3 = [f64; 3];

/// One thing drawn in a scene. Marks with a label get a legend entry.
pub enum Mark<'a> {
    /// A polyline.
    Line {
        /// Vertices.
        points: Vec<P3>,
        /// Colour.
        color: RGBColor,
        /// Stroke width (px).
        width: u32,
        /// Dashed when true.
        dashed: bool,
        /// Legend label.
        label: Option<String>,
    },
    /// Round dots.
    Dots {
        /// Centres.
        points: Vec<P3>,
        /// Colour.
        color: RGBColor,
        /// Radius (px).
        radius: u32,
        /// Legend label.
        label: Option<String>,
    },
    /// A large cloud held as columns, coloured per point (binned when large, see `dense`).
    Cloud {
        /// x, y, z columns (m).
        xyz: [&'a [f64]; 3],
        /// Colour of point `i`.
        color: &'a dyn Fn(usize) -> RGBColor,
    },
    /// An arrow from `from` to `to`, its head drawn in pixels.
    Arrow {
        /// Tail.
        from: P3,
        /// Tip.
        to: P3,
        /// Colour.
        color: RGBColor,
        /// Legend label.
        label: Option<String>,
    },
    /// A text at a point.
    Text {
        /// Anchor (the text's left end, vertically centred).
        at: P3,
        /// The text.
        text: String,
        /// Colour.
        color: RGBColor,
    },
    /// A legend entry only (e.g. one per category of a cloud).
    Key {
        /// Label.
        label: String,
        /// Colour.
        color: RGBColor,
    },
}

/// A titled scene of marks.
pub struct Scene<'a> {
    /// Title.
    pub title: String,
    /// The marks, drawn in order.
    pub marks: Vec<Mark<'a>>,
}

impl Scene<'_> {
    /// Bounds of every mark's points on each axis.
    pub fn bounds(&self) -> [Bounds; 3] {
        let mut b = [Bounds::default(); 3];
        let mut add = |p: &P3| b.iter_mut().zip(p).for_each(|(b, &v)| b.add(v));
        let mut clouds = Vec::new();
        for m in &self.marks {
            match m {
                Mark::Line { points, .. } | Mark::Dots { points, .. } => {
                    points.iter().for_each(&mut add)
                }
                Mark::Arrow { from, to, .. } => {
                    add(from);
                    add(to);
                }
                Mark::Text { at, .. } => add(at),
                Mark::Cloud { xyz, .. } => clouds.push(xyz),
                Mark::Key { .. } => {}
            }
        }
        for xyz in clouds {
            for (b, c) in b.iter_mut().zip(xyz) {
                b.union(Bounds::of(c.iter().copied()));
            }
        }
        b
    }

    /// Draws the scene on `area` in `projection`, with equal scale on every axis.
    pub fn draw<DB: Backend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        projection: Projection,
        format: Format,
    ) -> DrawResult {
        let b = self.bounds();
        let names = ["x (m)", "y (m)", "z (m)"];
        let px = axes::text_px(area);
        match projection {
            Projection::Iso(view) => {
                let [ax, ay, az] = [0, 1, 2].map(|k| Axis::new(names[k], b[k]));
                let chart = axes::chart3(area, &self.title, [&ax, &ay, &az], view)?;
                let pa = chart.plotting_area();
                self.paint(pa, &|p: P3| p3(p[0], p[1], p[2]), px, format)
            }
            plane => {
                let (i, j) = plane.plane();
                let chart = axes::chart2(
                    area,
                    &self.title,
                    &Axis::new(names[i], b[i]),
                    &Axis::new(names[j], b[j]),
                    true,
                )?;
                let pa = chart.plotting_area();
                self.paint(pa, &|p: P3| (p[i], p[j]), px, format)
            }
        }
    }

    fn paint<DB: Backend, CT: CoordTranslate>(
        &self,
        area: &DrawingArea<DB, CT>,
        to: &dyn Fn(P3) -> CT::From,
        px: f64,
        format: Format,
    ) -> DrawResult {
        let base = area.get_base_pixel();
        let pixel = |p: P3| {
            let (x, y) = area.map_coordinate(&to(p));
            (x - base.0, y - base.1)
        };
        let plain = area.strip_coord_spec();
        let mut keys: Vec<(String, RGBColor, Key)> = Vec::new();
        // the pixels drawn on, for the legend to avoid
        let mut ink: Vec<(i32, i32)> = Vec::new();
        for m in &self.marks {
            match m {
                Mark::Line {
                    points,
                    color,
                    width,
                    dashed,
                    label,
                } => {
                    let style = color.stroke_width(*width);
                    let pts: Vec<(i32, i32)> = points.iter().map(|&p| pixel(p)).collect();
                    trace(&pts, &mut ink);
                    if *dashed {
                        plain.draw(&plotters::element::DashedPathElement::new(pts, 8, 5, style))?;
                    } else {
                        plain.draw(&PathElement::new(pts, style))?;
                    }
                    if let Some(l) = label {
                        let key = if *dashed { Key::Dashed } else { Key::Line };
                        keys.push((l.clone(), *color, key));
                    }
                }
                Mark::Dots {
                    points,
                    color,
                    radius,
                    label,
                } => {
                    for &p in points {
                        plain.draw(&Circle::new(pixel(p), *radius, color.filled()))?;
                        ink.push(pixel(p));
                    }
                    if let Some(l) = label {
                        keys.push((l.clone(), *color, Key::Dot));
                    }
                }
                Mark::Cloud { xyz, color } => {
                    let n = xyz[0].len();
                    let every = n.div_ceil(50_000).max(1);
                    ink.extend(
                        (0..n)
                            .step_by(every)
                            .map(|r| pixel([xyz[0][r], xyz[1][r], xyz[2][r]])),
                    );
                    let pts = (0..n).map(|r| (to([xyz[0][r], xyz[1][r], xyz[2][r]]), color(r)));
                    draw_points(area, pts, n, 2, format)?;
                }
                Mark::Arrow {
                    from,
                    to: tip,
                    color,
                    label,
                } => {
                    let (a, b) = (pixel(*from), pixel(*tip));
                    trace(&[a, b], &mut ink);
                    let style = color.stroke_width(2);
                    plain.draw(&PathElement::new(vec![a, b], style))?;
                    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
                    let len = dx.hypot(dy);
                    if len > 1.0 {
                        let head = (px * 0.8).min(len * 0.5);
                        let (ux, uy) = (dx / len, dy / len);
                        let wing = |s: f64| {
                            (
                                b.0 - (head * (ux - s * 0.5 * uy)).round() as i32,
                                b.1 - (head * (uy + s * 0.5 * ux)).round() as i32,
                            )
                        };
                        plain.draw(&Polygon::new(
                            vec![b, wing(1.0), wing(-1.0)],
                            color.filled(),
                        ))?;
                    }
                    if let Some(l) = label {
                        keys.push((l.clone(), *color, Key::Line));
                    }
                }
                Mark::Text { at, text, color } => {
                    let (x, y) = pixel(*at);
                    ink.push((x, y));
                    let style = axes::font(px * 0.8).color(color).pos(
                        plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Left,
                            plotters::style::text_anchor::VPos::Center,
                        ),
                    );
                    plain.draw(&plotters::element::Text::new(
                        text.clone(),
                        (x + 4, y),
                        style,
                    ))?;
                }
                Mark::Key { label, color } => keys.push((label.clone(), *color, Key::Dot)),
            }
        }
        if keys.len() > 1 {
            legend_box(&plain, &keys, px, &ink)?;
        }
        Ok(())
    }
}

/// The symbol of a legend entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// A dot.
    Dot,
}

/// The points every few pixels along a polyline, appended to `ink`.
fn trace(points: &[(i32, i32)], ink: &mut Vec<(i32, i32)>) {
    ink.extend(points.first());
    for w in points.windows(2) {
        let (dx, dy) = ((w[1].0 - w[0].0) as f64, (w[1].1 - w[0].1) as f64);
        let steps = (dx.hypot(dy) / 3.0).ceil().clamp(1.0, 10_000.0) as i32;
        ink.extend((1..=steps).map(|k| {
            let t = f64::from(k) / f64::from(steps);
            (
                w[0].0 + (t * dx).round() as i32,
                w[0].1 + (t * dy).round() as i32,
            )
        }));
    }
}

/// The top-left pixel of a `size` box in the corner of a `dim` area (6 px in from its edges)
/// that covers the fewest `ink` points: the upper right unless another corner holds fewer.
pub fn emptiest_corner(dim: (i32, i32), size: (i32, i32), ink: &[(i32, i32)]) -> (i32, i32) {
    let (right, bottom) = (dim.0 - size.0 - 6, dim.1 - size.1 - 6);
    let corners = [(right, 6), (6, 6), (right, bottom), (6, bottom)];
    let covered = |(x0, y0): (i32, i32)| {
        ink.iter()
            .filter(|&&(x, y)| x >= x0 && x <= x0 + size.0 && y >= y0 && y <= y0 + size.1)
            .count()
    };
    let mut best = corners[0];
    let mut least = covered(best);
    for &c in &corners[1..] {
        let n = covered(c);
        if n < least {
            (best, least) = (c, n);
        }
    }
    best
}

/// A legend in the corner of `area` with the least of `ink` under it (see
/// [`emptiest_corner`]): each entry's symbol, then its label.
pub fn legend_box<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    keys: &[(String, RGBColor, Key)],
    px: f64,
    ink: &[(i32, i32)],
) -> DrawResult {
    let font = axes::font(px * 0.85);
    let mut text_w = 0;
    for (label, ..) in keys {
        text_w = text_w.max(area.estimate_text_size(label, &font)?.0 as i32);
    }
    let row = (px * 1.4) as i32;
    let (w, h) = area.dim_in_pixel();
    let box_w = text_w + (px * 3.5) as i32;
    let box_h = row * keys.len() as i32 + row / 2;
    let (x0, y0) = emptiest_corner((w as i32, h as i32), (box_w, box_h), ink);
    area.draw(&Rectangle::new(
        [
            (x0, y0),
            (x0 + box_w, y0 + row * keys.len() as i32 + row / 2),
        ],
        WHITE.mix(0.85).filled(),
    ))?;
    area.draw(&Rectangle::new(
        [
            (x0, y0),
            (x0 + box_w, y0 + row * keys.len() as i32 + row / 2),
        ],
        RGBColor(120, 120, 120),
    ))?;
    for (k, (label, color, key)) in keys.iter().enumerate() {
        let y = y0 + row * k as i32 + row * 3 / 4;
        let x = x0 + (px * 0.6) as i32;
        let stroke = vec![(x, y), (x + (px * 1.8) as i32, y)];
        match key {
            Key::Line => area.draw(&PathElement::new(stroke, color.stroke_width(2)))?,
            Key::Dashed => area.draw(&plotters::element::DashedPathElement::new(
                stroke,
                (px * 0.4) as u32 + 1,
                (px * 0.3) as u32 + 1,
                color.stroke_width(2),
            ))?,
            Key::Dot => area.draw(&Circle::new(
                (x + (px * 0.9) as i32, y),
                (px * 0.3) as u32 + 1,
                color.filled(),
            ))?,
        }
        let style = font.clone().pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Center,
        ));
        area.draw(&plotters::element::Text::new(
            label.clone(),
            (x + (px * 2.4) as i32, y),
            style,
        ))?;
    }
    Ok(())
}
