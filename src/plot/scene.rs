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

    /// Maps every mark to pixels of the plotting `area` (the ink, returned) and, with
    /// `paint`, draws them.
    fn paint<DB: Backend, CT: CoordTranslate>(
        &self,
        area: &DrawingArea<DB, CT>,
        to: &dyn Fn(P3) -> CT::From,
        px: f64,
        paint: Option<Format>,
    ) -> DrawResult<Vec<(i32, i32)>> {
        let base = area.get_base_pixel();
        let pixel = |p: P3| {
            let (x, y) = area.map_coordinate(&to(p));
            (x - base.0, y - base.1)
        };
        let plain = area.strip_coord_spec();
        let mut ink: Vec<(i32, i32)> = Vec::new();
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
                    let n = xyz[0].len();
                    let every = n.div_ceil(50_000).max(1);
                    ink.extend(
                        (0..n)
                            .step_by(every)
                            .map(|r| pixel([xyz[0][r], xyz[1][r], xyz[2][r]])),
                    );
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
                    let (x, y) = pixel(*at);
                    ink.push((x, y));
                    if paint.is_none() {
                        continue;
                    }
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
                Mark::Key { .. } => {}
            }
        }
        Ok(ink)
    }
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
                let ink = scene.paint(pa, &|p: P3| p3(p[0], p[1], p[2]), px, paint)?;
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
                let ink = scene.paint(pa, &|p: P3| (p[i], p[j]), px, paint)?;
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
