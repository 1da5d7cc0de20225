//! Geometry pictures as a list of marks in 3D (trunk frame: x right, y forward, z up), drawn
//! in a plane projection or a 3D view with one code path: marks are mapped to pixels through
//! the chart's coordinates and painted on its plotting area, with a legend of the labelled
//! marks.

use super::axes::{self, Axis, Bounds, View, p3};
use super::dense::draw_points;
use super::legend::{self, Drawn, Entries, Key, trace};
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

    /// The legend entries of the labelled marks, in order.
    pub fn entries(&self) -> Entries {
        self.marks
            .iter()
            .filter_map(|m| match m {
                Mark::Line {
                    label: Some(l),
                    color,
                    dashed,
                    ..
                } => Some((
                    l.clone(),
                    *color,
                    if *dashed { Key::Dashed } else { Key::Line },
                )),
                Mark::Dots {
                    label: Some(l),
                    color,
                    ..
                } => Some((l.clone(), *color, Key::Dot)),
                Mark::Arrow {
                    label: Some(l),
                    color,
                    ..
                } => Some((l.clone(), *color, Key::Line)),
                Mark::Key { label, color } => Some((label.clone(), *color, Key::Dot)),
                _ => None,
            })
            .collect()
    }

    /// Draws the scene on `area` in `projection`, with equal scale on every axis and, for two
    /// or more labelled marks, a legend that covers none of them.
    pub fn draw<DB: Backend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        projection: Projection,
        format: Format,
    ) -> DrawResult {
        let view = InView {
            scene: self,
            projection,
        };
        legend::draw_with_legend(&view, area, &self.entries(), 2, format)
    }

    /// Maps every mark to pixels of the plotting `area` (the ink, returned; a cloud's only
    /// with `cloud_ink`, as mapping a large one costs as much as drawing it) and, with
    /// `paint`, draws them.
    fn paint<DB: Backend, CT: CoordTranslate>(
        &self,
        area: &DrawingArea<DB, CT>,
        to: &dyn Fn(P3) -> CT::From,
        px: f64,
        paint: Option<Format>,
        cloud_ink: bool,
    ) -> DrawResult<Vec<(i32, i32)>> {
        let base = area.get_base_pixel();
        let pixel = |p: P3| {
            let (x, y) = area.map_coordinate(&to(p));
            (x - base.0, y - base.1)
        };
        let plain = area.strip_coord_spec();
        let mut ink: Vec<(i32, i32)> = Vec::new();
        // Boxes of the texts placed so far, which later texts keep clear of.
        let mut labels: Vec<[i32; 4]> = Vec::new();
        for m in &self.marks {
            match m {
                Mark::Line {
                    points,
                    color,
                    width,
                    dashed,
                    ..
                } => {
                    let style = color.stroke_width(*width);
                    let pts: Vec<(i32, i32)> = points.iter().map(|&p| pixel(p)).collect();
                    trace(&pts, &mut ink);
                    if paint.is_none() {
                        continue;
                    }
                    if *dashed {
                        plain.draw(&plotters::element::DashedPathElement::new(pts, 8, 5, style))?;
                    } else {
                        plain.draw(&PathElement::new(pts, style))?;
                    }
                }
                Mark::Dots {
                    points,
                    color,
                    radius,
                    ..
                } => {
                    for &p in points {
                        ink.push(pixel(p));
                        if paint.is_some() {
                            plain.draw(&Circle::new(pixel(p), *radius, color.filled()))?;
                        }
                    }
                }
                Mark::Cloud { xyz, color } => {
                    // Every point, one ink pixel per occupied 3 px cell (a sample of the rows
                    // can miss whole legs: rows often cycle through them).
                    let n = xyz[0].len();
                    let (w, h) = area.dim_in_pixel();
                    let cols = w as usize / 3 + 1;
                    let mut seen = vec![false; cols * (h as usize / 3 + 1)];
                    let every = if cloud_ink { 1 } else { n.max(1) };
                    for ((&u, &v), &w3) in xyz[0].iter().zip(xyz[1]).zip(xyz[2]).step_by(every) {
                        let (x, y) = pixel([u, v, w3]);
                        if x < 0 || y < 0 || x as u32 >= w || y as u32 >= h {
                            continue;
                        }
                        let cell = y as usize / 3 * cols + x as usize / 3;
                        if !seen[cell] {
                            seen[cell] = true;
                            ink.push((x, y));
                        }
                    }
                    if let Some(format) = paint {
                        let pts = (0..n).map(|r| (to([xyz[0][r], xyz[1][r], xyz[2][r]]), color(r)));
                        draw_points(area, pts, n, 2, format)?;
                    }
                }
                Mark::Arrow {
                    from,
                    to: tip,
                    color,
                    ..
                } => {
                    let (a, b) = (pixel(*from), pixel(*tip));
                    trace(&[a, b], &mut ink);
                    if paint.is_none() {
                        continue;
                    }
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
                }
                Mark::Text { at, text, color } => {
                    let font = axes::font(px * 0.8);
                    let (w, h) = plain.estimate_text_size(text, &font)?;
                    let [x0, y0, x1, y1] = label_box(pixel(*at), (w, h), &labels, &ink);
                    labels.push([x0, y0, x1, y1]);
                    trace(
                        &[(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
                        &mut ink,
                    );
                    if paint.is_none() {
                        continue;
                    }
                    let style = font
                        .color(color)
                        .pos(plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Left,
                            plotters::style::text_anchor::VPos::Center,
                        ));
                    plain.draw(&plotters::element::Text::new(
                        text.clone(),
                        (x0 + LABEL_GAP, (y0 + y1) / 2),
                        style,
                    ))?;
                }
                Mark::Key { .. } => {}
            }
        }
        Ok(ink)
    }
}

/// Space around a text inside its box (px).
const LABEL_GAP: i32 = 3;

/// The box (left, top, right, bottom) of a text of `size` px labelling the pixel `at`: the
/// first of the places around it, ring by ring outward from its right, that overlaps none of
/// the `placed` boxes and no `ink`; else the first that overlaps no placed box; else the one
/// that overlaps them least. The box is a sixth wider than the measured text (an SVG viewer
/// sets it at the full font size) and has a margin all round.
pub fn label_box(
    at: (i32, i32),
    size: (u32, u32),
    placed: &[[i32; 4]],
    ink: &[(i32, i32)],
) -> [i32; 4] {
    let (w, h) = (
        (f64::from(size.0) * 7.0 / 6.0) as i32 + 2 * LABEL_GAP,
        size.1 as i32 + 2 * LABEL_GAP,
    );
    let overlap = |b: [i32; 4]| -> i64 {
        placed
            .iter()
            .map(|p| {
                let dx = (b[2].min(p[2]) - b[0].max(p[0])).max(0);
                let dy = (b[3].min(p[3]) - b[1].max(p[1])).max(0);
                i64::from(dx) * i64::from(dy)
            })
            .sum()
    };
    let inked = |b: [i32; 4]| {
        ink.iter()
            .any(|&(x, y)| x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3])
    };
    let mut best = ([0; 4], i64::MAX);
    let mut clear = None;
    for ring in 0..6 {
        let (rx, ry) = (ring * h, ring * h);
        let places = [
            (at.0 + 1 + rx, at.1 - h / 2),
            (at.0 + 1 + rx, at.1 - h - ry),
            (at.0 + 1 + rx, at.1 + ry),
            (at.0 - w - 1 - rx, at.1 - h / 2),
            (at.0 - w - 1 - rx, at.1 - h - ry),
            (at.0 - w - 1 - rx, at.1 + ry),
            (at.0 - w / 2, at.1 - h - 1 - ry),
            (at.0 - w / 2, at.1 + 1 + ry),
        ];
        for (x, y) in places {
            let b = [x, y, x + w, y + h];
            let o = overlap(b);
            if o == 0 && !inked(b) {
                return b;
            }
            if o == 0 && clear.is_none() {
                clear = Some(b);
            }
            if o < best.1 {
                best = (b, o);
            }
        }
    }
    clear.unwrap_or(best.0)
}

/// A scene in a projection, as a chart a legend can be placed on.
struct InView<'s, 'a> {
    scene: &'s Scene<'a>,
    projection: Projection,
}

impl legend::Chart for InView<'_, '_> {
    fn chart<DB: Backend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        headroom: u32,
        paint: Option<Format>,
    ) -> DrawResult<Drawn> {
        let scene = self.scene;
        let b = scene.bounds();
        let names = ["x (m)", "y (m)", "z (m)"];
        let px = axes::text_px(area);
        match self.projection {
            Projection::Iso(view) => {
                let [ax, ay, az] = [0, 1, 2].map(|k| Axis::new(names[k], b[k]));
                let chart = axes::chart3(area, &scene.title, [&ax, &ay, &az], view)?;
                let pa = chart.plotting_area();
                let ink = scene.paint(
                    pa,
                    &|p: P3| p3(p[0], p[1], p[2]),
                    px,
                    paint,
                    paint.is_none(),
                )?;
                Ok(Drawn {
                    plot: legend::plot_rect(area, pa),
                    ink,
                })
            }
            plane => {
                let (i, j) = plane.plane();
                let chart = axes::chart2(
                    area,
                    &scene.title,
                    &Axis::new(names[i], b[i]),
                    &Axis::new(names[j], b[j]),
                    true,
                    headroom,
                )?;
                let pa = chart.plotting_area();
                let ink = scene.paint(
                    pa,
                    &|p: P3| (p[i], p[j]),
                    px,
                    paint,
                    paint.is_none() || headroom > 0,
                )?;
                Ok(Drawn {
                    plot: legend::plot_rect(area, pa),
                    ink,
                })
            }
        }
    }

    fn has_headroom(&self) -> bool {
        !matches!(self.projection, Projection::Iso(_))
    }
}
