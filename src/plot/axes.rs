//! Chart set-up shared by every figure: title, axis labels with units, ticks, legend, equal
//! aspect for geometry, and 3D views.

use super::{Backend, DrawResult, FONT};
use plotters::coord::Shift;
use plotters::coord::ranged3d::Cartesian3d;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// A 2D chart with `f64` axes.
pub type Chart2<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A 3D chart with `f64` axes; coordinates are plotters' `(x, vertical, depth)`, see [`p3`].
pub type Chart3<'a, DB> =
    ChartContext<'a, DB, Cartesian3d<RangedCoordf64, RangedCoordf64, RangedCoordf64>>;

/// The plotters 3D coordinate of a point `(x, y, z)` with z up. plotters' depth axis comes
/// toward the eye at yaw 0 (x right, vertical up): it is -y, so that the picture shows a
/// right-handed frame, not its mirror image.
pub fn p3(x: f64, y: f64, z: f64) -> (f64, f64, f64) {
    (x, z, -y)
}

/// The running minimum and maximum of some values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest value seen.
    pub min: f64,
    /// Largest value seen.
    pub max: f64,
}

impl Default for Bounds {
    fn default() -> Self {
        Bounds {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl Bounds {
    /// Bounds of the finite values of `values`.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Bounds {
        let mut b = Bounds::default();
        for v in values {
            b.add(v);
        }
        b
    }

    /// Widens the bounds to hold `v` (non-finite values are ignored).
    pub fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.min = self.min.min(v);
            self.max = self.max.max(v);
        }
    }

    /// Widens the bounds to hold `other`.
    pub fn union(&mut self, other: Bounds) {
        self.add(other.min);
        self.add(other.max);
    }

    /// Width of the interval (0 when empty).
    pub fn span(&self) -> f64 {
        if self.max >= self.min {
            self.max - self.min
        } else {
            0.0
        }
    }

    /// Centre of the interval.
    pub fn mid(&self) -> f64 {
        0.5 * (self.min + self.max)
    }

    /// The interval widened by `fraction` of its width on each side; an empty interval, or one
    /// narrower than 1e-9 of its values (a constant up to rounding, whose ticks would all
    /// read the same), becomes one of half its magnitude on each side of its value.
    pub fn padded(&self, fraction: f64) -> Bounds {
        if self.max < self.min || self.max.is_nan() || self.min.is_nan() {
            return Bounds {
                min: -1.0,
                max: 1.0,
            };
        }
        let span = self.span();
        let magnitude = self.min.abs().max(self.max.abs());
        if span > 0.0 && span <= 1e-9 * magnitude {
            return Bounds::of([self.mid()]).padded(fraction);
        }
        let pad = if span > 0.0 {
            span * fraction
        } else {
            0.5 * self.max.abs().max(1e-3)
        };
        Bounds {
            min: self.min - pad,
            max: self.max + pad,
        }
    }

    /// An interval of width `span` with the same centre.
    pub fn with_span(&self, span: f64) -> Bounds {
        let m = self.mid();
        Bounds {
            min: m - 0.5 * span,
            max: m + 0.5 * span,
        }
    }
}

/// One axis of a chart: its label (with the unit) and data bounds.
#[derive(Debug, Clone)]
pub struct Axis {
    /// Label, e.g. `x (m)`.
    pub label: String,
    /// Data bounds (padded when the chart is built).
    pub bounds: Bounds,
}

impl Axis {
    /// An axis labelled `label` over `bounds`.
    pub fn new(label: impl Into<String>, bounds: Bounds) -> Axis {
        Axis {
            label: label.into(),
            bounds,
        }
    }
}

/// A column header as an axis label: `leg1.theta1_deg_s` -> `leg1.theta1 (deg/s)`.
pub fn column_label(header: &str) -> String {
    match crate::units::split(header) {
        Some((base, unit)) => format!("{base} ({})", unit_text(unit.suffix)),
        None => header.to_string(),
    }
}

/// A unit suffix written for people: `m_s2` -> `m/s²`.
pub fn unit_text(suffix: &str) -> String {
    let mut parts = suffix.split('_');
    let head = parts.next().unwrap_or_default().to_string();
    parts.fold(head, |acc, p| match p {
        "s2" => format!("{acc}/s²"),
        p => format!("{acc}/{p}"),
    })
}

/// The base text size (px) for a drawing area: readable at any image size.
pub fn text_px(area: &DrawingArea<impl DrawingBackend, Shift>) -> f64 {
    let (w, h) = area.dim_in_pixel();
    (w.min(h) as f64 / 45.0).clamp(11.0, 26.0)
}

/// The embedded font at `px` pixels.
pub fn font<'a>(px: f64) -> TextStyle<'a> {
    (FONT, px).into_font().into()
}

/// Draws `title` at the top of `area` and returns the area below it.
pub fn titled<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> DrawResult<DrawingArea<DB, Shift>> {
    let px = text_px(area) * 1.35;
    Ok(area.titled(title, font(px))?)
}

/// A 2D chart on `area` with a title, labelled axes, ticks and a light grid. With `equal`, the
/// ranges are widened so that one unit has the same length in x and y (for geometry). The top
/// `headroom` pixels of the plot (at most 45 % of it) are left above the data, e.g. for a
/// legend.
pub fn chart2<'a, DB: Backend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    x: &Axis,
    y: &Axis,
    equal: bool,
    headroom: u32,
) -> DrawResult<Chart2<'a, DB>> {
    let px = text_px(area);
    let margin = (px * 0.8) as u32;
    let x_area = (px * 3.2) as u32;
    let y_area = (px * 5.5) as u32;
    let (w, h) = area.dim_in_pixel();
    let title_px = px * 1.25;
    let title_h = if title.is_empty() {
        0
    } else {
        // As plotters' caption (`DrawingArea::titled`) takes it: the text's height and half
        // of it, at most 5 px, above and below.
        let (_, text_h) = area.estimate_text_size(title, &font(title_px))?;
        text_h + 2 * (text_h / 2).min(5)
    };
    let plot_w = w.saturating_sub(2 * margin + y_area).max(1) as f64;
    let plot_h = h.saturating_sub(2 * margin + x_area + title_h).max(1) as f64;
    let mut xb = x.bounds.padded(0.05);
    let mut yb = y.bounds.padded(0.05);
    // The data below the top fraction r of the height: max' - max = r (max' - min). Widening
    // for equal scale afterwards keeps at least that band free (r < 1/2).
    let r = (f64::from(headroom) / plot_h).min(0.45);
    if r > 0.0 {
        yb.max = (yb.max - r * yb.min) / (1.0 - r);
    }
    if equal {
        let scale = (xb.span() / plot_w).max(yb.span() / plot_h);
        xb = xb.with_span(scale * plot_w);
        yb = yb.with_span(scale * plot_h);
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area);
    if !title.is_empty() {
        builder.caption(title, font(title_px));
    }
    let mut chart = builder.build_cartesian_2d(xb.min..xb.max, yb.min..yb.max)?;
    chart
        .configure_mesh()
        .x_desc(x.label.as_str())
        .y_desc(y.label.as_str())
        .label_style(font(px * 0.85))
        .axis_desc_style(font(px))
        .x_labels(ticks(plot_w, px))
        .y_labels(ticks(plot_h * 2.0, px).max(6))
        .x_label_formatter(&|v| tick_label(*v, xb.span()))
        .y_label_formatter(&|v| tick_label(*v, yb.span()))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    Ok(chart)
}

/// How many ticks fit along `pixels` with text of `px`.
fn ticks(pixels: f64, px: f64) -> usize {
    ((pixels / (px * 6.0)) as usize).clamp(3, 12)
}

/// A tick value with as many decimals as the axis span needs.
pub fn tick_label(v: f64, span: f64) -> String {
    let decimals = if span > 0.0 {
        (2.0 - span.log10().floor()).clamp(0.0, 8.0) as usize
    } else {
        3
    };
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_string()
    } else {
        s
    }
}

/// The colour of a 3D chart's back panels (plotters' 10 % black on white, opaque).
const PANEL: RGBColor = RGBColor(230, 230, 230);

/// The convex hull of `points`, counter-clockwise on screen (monotone chain).
pub fn hull(mut points: Vec<(i32, i32)>) -> Vec<(i32, i32)> {
    points.sort_unstable();
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: (i32, i32), a: (i32, i32), b: (i32, i32)| {
        i64::from(a.0 - o.0) * i64::from(b.1 - o.1) - i64::from(a.1 - o.1) * i64::from(b.0 - o.0)
    };
    let mut out: Vec<(i32, i32)> = Vec::with_capacity(2 * points.len());
    for pass in [points.clone(), points.into_iter().rev().collect()] {
        let floor = out.len();
        for p in pass {
            while out.len() >= floor + 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0 {
                out.pop();
            }
            out.push(p);
        }
        out.pop();
    }
    out
}

/// A view direction for 3D charts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Rotation about the vertical axis (deg).
    pub yaw_deg: f64,
    /// Elevation of the eye above the horizontal plane (deg).
    pub pitch_deg: f64,
}

impl Default for View {
    fn default() -> Self {
        View {
            yaw_deg: 35.0,
            pitch_deg: 20.0,
        }
    }
}

/// A 3D chart on `area` with a title, equal scale on the three axes (x right, y forward, z
/// up), ticks, and the axis labels written at the axis ends.
pub fn chart3<'a, DB: Backend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    axes: [&Axis; 3],
    view: View,
) -> DrawResult<Chart3<'a, DB>> {
    let px = text_px(area);
    let span = axes
        .iter()
        .map(|a| a.bounds.padded(0.05).span())
        .fold(0.0, f64::max);
    let [x, y, z] = axes.map(|a| a.bounds.padded(0.05).with_span(span));
    // plotters' depth axis: -y (see `p3`).
    let d = Bounds {
        min: -y.max,
        max: -y.min,
    };
    let mut chart = ChartBuilder::on(area)
        .margin((px * 1.5) as u32)
        .caption(title, font(px * 1.25))
        .build_cartesian_3d(x.min..x.max, z.min..z.max, d.min..d.max)?;
    chart.with_projection(|mut p| {
        p.yaw = view.yaw_deg.to_radians();
        p.pitch = view.pitch_deg.to_radians();
        p.scale = 0.75;
        p.into_matrix()
    });
    // The three back panels as one polygon, the outline of the box (the hull of its corners'
    // images): drawn as three, their shared edges showed as light seams in a vector picture.
    let coord = chart.as_coord_spec();
    let base = area.get_base_pixel();
    let corners: Vec<(i32, i32)> = (0..8)
        .map(|k| {
            let pick = |bit: usize, b: Bounds| if k >> bit & 1 == 0 { b.min } else { b.max };
            let (u, v) = coord.translate(&(pick(0, x), pick(1, z), pick(2, d)));
            (u - base.0, v - base.1)
        })
        .collect();
    area.draw(&Polygon::new(hull(corners), PANEL.filled()))?;
    chart
        .configure_axes()
        .axis_panel_style(TRANSPARENT)
        .label_style(font(px * 0.8))
        .light_grid_style(RGBColor(235, 235, 235))
        .bold_grid_style(RGBColor(215, 215, 215))
        .max_light_lines(2)
        .x_formatter(&|v| tick_label(*v, span))
        .y_formatter(&|v| tick_label(*v, span))
        .z_formatter(&|v| tick_label(-*v, span))
        .draw()?;
    // Axis labels beside the cube edge plotters puts each axis's ticks on (the same choice
    // as its axis drawing: the nearest edge lying on the two back panels), pushed outward
    // from the cube's centre. Indices here are plotters' axes: x, vertical (z), depth (y).
    let coord = chart.as_coord_spec();
    let depth = |p: [f64; 3]| i64::from(coord.projected_depth(&p[0], &p[1], &p[2]));
    let pixel = |p: [f64; 3]| {
        let (u, v) = coord.translate(&(p[0], p[1], p[2]));
        (f64::from(u), f64::from(v))
    };
    let (lo, hi) = ([x.min, z.min, d.min], [x.max, z.max, d.max]);
    let back: [f64; 3] = std::array::from_fn(|i| {
        let mut c = lo;
        c[i] = hi[i];
        if depth(lo) >= depth(c) { lo[i] } else { hi[i] }
    });
    let centre = pixel(std::array::from_fn(|i| 0.5 * (lo[i] + hi[i])));
    let labels = [&axes[0].label, &axes[2].label, &axes[1].label];
    for (idx, label) in labels.into_iter().enumerate() {
        let mut best: Option<((i64, f64), [f64; 3])> = None;
        for i in (0..3).filter(|&i| i != idx) {
            let j = 3 - i - idx;
            for v in [lo[j], hi[j]] {
                let mut start = lo;
                start[i] = back[i];
                start[j] = v;
                let mut end = start;
                end[idx] = hi[idx];
                let key = (depth(start) + depth(end), pixel(start).1 + pixel(end).1);
                if best.is_none_or(|(k, _)| key < k) {
                    let mut mid = start;
                    mid[idx] = 0.5 * (lo[idx] + hi[idx]);
                    best = Some((key, mid));
                }
            }
        }
        let Some((_, mid)) = best else { continue };
        let (u, v) = pixel(mid);
        let (du, dv) = (u - centre.0, v - centre.1);
        let len = du.hypot(dv).max(1.0);
        let push = px * 3.5;
        let at = (
            (u + push * du / len) as i32 - base.0,
            (v + push * dv / len) as i32 - base.1,
        );
        let style = font(px).pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ));
        area.draw(&Text::new(label.clone(), at, style))?;
    }
    Ok(chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padded_handles_degenerate() {
        let b = Bounds::of([2.0, 2.0]).padded(0.1);
        assert!(b.min < 2.0 && b.max > 2.0);
        let e = Bounds::default().padded(0.1);
        assert!(e.min < e.max);
        let b = Bounds::of([0.0, 10.0]).padded(0.1);
        assert_eq!((b.min, b.max), (-1.0, 11.0));
        // A constant up to rounding: as wide as an exact constant.
        let b = Bounds::of([1.0, 1.0 + 4e-16 * 3.0]).padded(0.05);
        assert!(
            (b.min - 0.5).abs() < 1e-9 && (b.max - 1.5).abs() < 1e-9,
            "{b:?}"
        );
    }

    #[test]
    fn labels_from_headers() {
        assert_eq!(column_label("leg1.theta1_deg_s"), "leg1.theta1 (deg/s)");
        assert_eq!(column_label("b2_m_s2"), "b2 (m/s²)");
        assert_eq!(column_label("qw"), "qw");
    }

    #[test]
    fn hull_of_a_box_image_is_its_outline() {
        // A square with a point inside and a duplicate corner.
        let h = hull(vec![(0, 0), (4, 0), (4, 4), (0, 4), (2, 1), (4, 4)]);
        assert_eq!(h.len(), 4, "{h:?}");
        for c in [(0, 0), (4, 0), (4, 4), (0, 4)] {
            assert!(h.contains(&c), "{h:?}");
        }
    }

    #[test]
    fn tick_labels_follow_span() {
        assert_eq!(tick_label(0.12345, 1.0), "0.12");
        assert_eq!(tick_label(0.12345, 0.01), "0.1235");
        assert_eq!(tick_label(-0.0001, 1.0), "0.00");
        assert_eq!(tick_label(1500.0, 2000.0), "1500");
    }
}
