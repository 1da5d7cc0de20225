//! Point clouds of any size: small clouds as dots, large ones binned into a grid of small
//! cells (one filled square per occupied cell), so a million points draw in milliseconds and
//! an SVG holds at most one element per cell.

use super::{Backend, DrawResult, Format};
use plotters::prelude::*;

/// Clouds up to this many points are drawn point by point.
pub const DOT_LIMIT: usize = 20_000;

/// Cell side (px) of the binned drawing: fine for raster, coarser for vector output.
pub fn cell_px(format: Format) -> u32 {
    match format {
        Format::Png => 2,
        Format::Svg => 4,
    }
}

/// Draws `points` (data coordinates with colours, `count` of them) on a chart's plotting
/// area: as dots of `radius` px when few, else binned into cells of `cell_px(format)`; the
/// last point falling into a cell gives its colour.
pub fn draw_points<DB, CT, I>(
    area: &DrawingArea<DB, CT>,
    points: I,
    count: usize,
    radius: u32,
    format: Format,
) -> DrawResult
where
    DB: Backend,
    CT: CoordTranslate,
    I: Iterator<Item = (CT::From, RGBColor)>,
{
    if count <= DOT_LIMIT {
        for (at, color) in points {
            area.draw(&Circle::new(at, radius, color.filled()))?;
        }
        return Ok(());
    }
    let cell = cell_px(format) as i32;
    let (base_x, base_y) = area.get_base_pixel();
    let (w, h) = area.dim_in_pixel();
    let (cols, rows) = ((w as i32 + cell - 1) / cell, (h as i32 + cell - 1) / cell);
    // 0 = empty, else 0xRRGGBB | 1 << 24.
    let mut grid = vec![0u32; (cols * rows) as usize];
    for (at, color) in points {
        let (px, py) = area.map_coordinate(&at);
        let (cx, cy) = ((px - base_x) / cell, (py - base_y) / cell);
        if px < base_x || py < base_y || cx >= cols || cy >= rows {
            continue;
        }
        let RGBColor(r, g, b) = color;
        grid[(cy * cols + cx) as usize] = 1 << 24 | (r as u32) << 16 | (g as u32) << 8 | b as u32;
    }
    let plain = area.strip_coord_spec();
    // Cells overlap their neighbours by a pixel so that a filled region reads as solid (in a
    // vector picture, edges that only touch show the background through their antialiasing).
    // (A raster rectangle includes its far corner's pixel, a vector one does not.)
    let side = cell + i32::from(format == Format::Svg);
    for (i, &v) in grid.iter().enumerate() {
        if v == 0 {
            continue;
        }
        let (cx, cy) = (i as i32 % cols * cell, i as i32 / cols * cell);
        let color = RGBColor((v >> 16) as u8, (v >> 8) as u8, v as u8);
        plain.draw(&Rectangle::new(
            [(cx, cy), (cx + side, cy + side)],
            color.filled(),
        ))?;
    }
    Ok(())
}
