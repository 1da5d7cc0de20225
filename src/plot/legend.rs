//! Legends that cover no data. A chart is first laid out on a scratch raster of the same size
//! to find the pixels its data will ink; the legend then goes, in that order of preference, to
//! a corner of the plotting area with no ink under it, to a band kept free above the data (a
//! 2D chart's y range widened by the legend's height), or beside the plotting area.

use super::axes;
use super::{Backend, DrawResult, Format};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

/// A legend's entries: label, colour, symbol.
pub type Entries = Vec<(String, RGBColor, Key)>;

/// Where a chart put its data: the plotting area (left, top, width, height, in pixels of the
/// chart's drawing area) and the inked pixels, relative to the plotting area.
#[derive(Debug, Clone, Default)]
pub struct Drawn {
    /// Plotting area: left, top, width, height.
    pub plot: (i32, i32, i32, i32),
    /// Inked pixels, relative to the plotting area's top-left corner.
    pub ink: Vec<(i32, i32)>,
}

/// A chart that can be laid out without being painted, and drawn with a free band on top.
pub trait Chart {
    /// Lays out the chart on `area` with its top `headroom` pixels free of data (only a 2D
    /// chart honours it) and, with `paint`, draws it in that format; returns where its data
    /// lie (the ink may be left out when painting without a headroom: nothing reads it).
    fn chart<DB: Backend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        headroom: u32,
        paint: Option<Format>,
    ) -> DrawResult<Drawn>;

    /// Whether [`Chart::chart`] honours a headroom.
    fn has_headroom(&self) -> bool;
}

/// Inset of a legend from the plotting area's edges (px).
const INSET: i32 = 6;

/// The points every few pixels along a polyline, appended to `ink`.
pub fn trace(points: &[(i32, i32)], ink: &mut Vec<(i32, i32)>) {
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

/// The top-left pixel of a `size` box in a corner of a `dim` area (inset from its edges) that
/// covers the fewest `ink` points (within `pad` px), the upper right first among equals; and
/// how many it covers. With `top_only`, only the upper corners are tried.
pub fn emptiest_corner(
    dim: (i32, i32),
    size: (i32, i32),
    ink: &[(i32, i32)],
    pad: i32,
    top_only: bool,
) -> ((i32, i32), usize) {
    let (right, bottom) = (dim.0 - size.0 - INSET, dim.1 - size.1 - INSET);
    let corners = [
        (right, INSET),
        (INSET, INSET),
        (right, bottom),
        (INSET, bottom),
    ];
    let covered = |(x0, y0): (i32, i32)| {
        ink.iter()
            .filter(|&&(x, y)| {
                x >= x0 - pad && x <= x0 + size.0 + pad && y >= y0 - pad && y <= y0 + size.1 + pad
            })
            .count()
    };
    let tried = if top_only { 2 } else { 4 };
    corners[..tried]
        .iter()
        .map(|&c| (c, covered(c)))
        .fold(None, |best: Option<((i32, i32), usize)>, c| match best {
            Some(b) if b.1 <= c.1 => Some(b),
            _ => Some(c),
        })
        .unwrap_or(((INSET, INSET), 0))
}

/// Draws `chart` on `area` with a legend of `entries` (none for fewer than `least`) where it
/// covers none of the chart's data (see the module's doc).
pub fn draw_with_legend<DB: Backend, C: Chart>(
    chart: &C,
    area: &DrawingArea<DB, Shift>,
    entries: &Entries,
    least: usize,
    format: Format,
) -> DrawResult {
    if entries.len() < least.max(1) {
        chart.chart(area, 0, Some(format))?;
        return Ok(());
    }
    let px = axes::text_px(area);
    let size = size(area, entries, px)?;
    // Dots of a few pixels' radius and line widths: keep that far from the inked centres.
    let pad = 4;
    let (w, h) = area.dim_in_pixel();
    let layout = probe((w, h), |scratch| chart.chart(scratch, 0, None))?;
    let (_, _, pw, ph) = layout.plot;
    let (at, covered) = emptiest_corner((pw, ph), size, &layout.ink, pad, false);
    if covered == 0 {
        let drawn = chart.chart(area, 0, Some(format))?;
        return draw(area, entries, px, offset(&drawn, at));
    }
    let band = size.1 + 2 * INSET + pad;
    if chart.has_headroom() && f64::from(band) <= 0.45 * f64::from(ph) {
        let drawn = chart.chart(area, band as u32, Some(format))?;
        let (pw, ph) = (drawn.plot.2, drawn.plot.3);
        let (at, _) = emptiest_corner((pw, ph), size, &drawn.ink, pad, true);
        return draw(area, entries, px, offset(&drawn, at));
    }
    let side = size.0 as u32 + 2 * INSET as u32;
    if w >= side + (2 * side).max(200) {
        let (main, beside) = area.split_horizontally(w - side);
        let drawn = chart.chart(&main, 0, Some(format))?;
        return draw(&beside, entries, px, (0, drawn.plot.1 + INSET));
    }
    // Too narrow to leave room beside: the least covered corner.
    let drawn = chart.chart(area, 0, Some(format))?;
    draw(area, entries, px, offset(&drawn, at))
}

/// The plotting area of `plot` in pixels of `area`: left, top, width, height.
pub fn plot_rect<DB: Backend, CT: CoordTranslate>(
    area: &DrawingArea<DB, Shift>,
    plot: &DrawingArea<DB, CT>,
) -> (i32, i32, i32, i32) {
    let (a, p) = (area.get_base_pixel(), plot.get_base_pixel());
    let (w, h) = plot.dim_in_pixel();
    (p.0 - a.0, p.1 - a.1, w as i32, h as i32)
}

fn offset(drawn: &Drawn, at: (i32, i32)) -> (i32, i32) {
    (drawn.plot.0 + at.0, drawn.plot.1 + at.1)
}

/// Runs `f` on a white scratch raster of `dim` pixels (to lay a chart out before drawing it).
pub fn probe<R>(
    dim: (u32, u32),
    f: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> DrawResult<R>,
) -> DrawResult<R> {
    let mut rgb = vec![255u8; dim.0 as usize * dim.1 as usize * 3];
    let area = BitMapBackend::with_buffer(&mut rgb, dim).into_drawing_area();
    f(&area)
}

fn font<'a>(px: f64) -> TextStyle<'a> {
    axes::font(px * 0.85)
}

/// Width and height (px) of the legend box of `entries`.
pub fn size<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    entries: &Entries,
    px: f64,
) -> DrawResult<(i32, i32)> {
    let mut text_w = 0;
    for (label, ..) in entries {
        text_w = text_w.max(area.estimate_text_size(label, &font(px))?.0 as i32);
    }
    let row = (px * 1.4) as i32;
    Ok((
        text_w + (px * 3.5) as i32,
        row * entries.len() as i32 + row / 2,
    ))
}

/// Draws the legend box of `entries` with its top-left corner at `at` (pixels of `area`):
/// each entry's symbol, then its label.
pub fn draw<DB: Backend>(
    area: &DrawingArea<DB, Shift>,
    entries: &Entries,
    px: f64,
    at: (i32, i32),
) -> DrawResult {
    let (box_w, box_h) = size(area, entries, px)?;
    let (x0, y0) = at;
    let corners = [(x0, y0), (x0 + box_w, y0 + box_h)];
    area.draw(&Rectangle::new(corners, WHITE.mix(0.85).filled()))?;
    area.draw(&Rectangle::new(corners, RGBColor(120, 120, 120)))?;
    let row = (px * 1.4) as i32;
    for (k, (label, color, key)) in entries.iter().enumerate() {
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
        let style = font(px).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(label.clone(), (x + (px * 2.4) as i32, y), style))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_emptiest_corner_wins_and_ties_go_upper_right() {
        let dim = (100, 80);
        assert_eq!(emptiest_corner(dim, (20, 10), &[], 0, false), ((74, 6), 0));
        // Ink in the upper right and upper left: the lower right is empty.
        let ink = [(80, 10), (10, 10)];
        assert_eq!(
            emptiest_corner(dim, (20, 10), &ink, 0, false),
            ((74, 64), 0)
        );
        // Only the upper corners: the one with less ink.
        let ink = [(80, 10), (81, 10), (10, 10)];
        assert_eq!(emptiest_corner(dim, (20, 10), &ink, 0, true), ((6, 6), 1));
        // The pad keeps a legend off ink just outside its box.
        assert_eq!(
            emptiest_corner(dim, (20, 10), &[(72, 8)], 3, true).0,
            (6, 6)
        );
    }
}
