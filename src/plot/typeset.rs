//! Raster text set at the font's own glyph positions.
//!
//! plotters' raster text (0.3.7, `ab_glyph`) drops each glyph's left side bearing, truncates
//! the pen position to whole pixels and rounds the baseline toward zero, so a PNG reads
//! "1·502" (the point a pixel above the digits' baseline) and "0.6 0" (uneven gaps). [`Typeset`]
//! wraps a backend and draws text itself: every glyph rendered at its sub-pixel pen position
//! with its bearing and the pair kerning, on one baseline placed as an SVG viewer places it
//! for the same anchor (`dy` 0.76 em, 0.5 ex, -0.5 ex for top, centre, bottom), at the glyph
//! scale plotters uses to measure text, so layouts computed from text sizes still fit.

use ab_glyph::{Font, FontRef, Glyph, PxScaleFont, ScaleFont, point};
use plotters::prelude::DrawingBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// The embedded font, parsed once (`None` only if it did not parse: text is then drawn by
/// the wrapped backend).
fn face() -> Option<&'static FontRef<'static>> {
    static FACE: std::sync::OnceLock<Option<FontRef<'static>>> = std::sync::OnceLock::new();
    FACE.get_or_init(|| FontRef::try_from_slice(super::FONT_BYTES).ok())
        .as_ref()
}

/// The glyphs of `text` on one line from pen position 0 (baseline y = 0) with kerning, and the
/// line's advance width (px).
pub fn line(font: &PxScaleFont<&FontRef<'_>>, text: &str) -> (Vec<Glyph>, f32) {
    let mut pen = 0.0;
    let mut prev = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            pen += font.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(font.scale(), point(pen, 0.0)));
        pen += font.h_advance(id);
        prev = Some(id);
    }
    (glyphs, pen)
}

/// Where the baseline lies below the anchor point (px) for a vertical anchor, as an SVG
/// viewer places the text plotters writes (`dy` = 0.76 em, 0.5 ex, -0.5 ex).
fn baseline(font: &PxScaleFont<&FontRef<'_>>, v: VPos) -> f32 {
    let face = font.font;
    let em = font.v_scale_factor() * face.units_per_em().unwrap_or(2048.0);
    let ex = face
        .outline(face.glyph_id('x'))
        .map_or(0.5 * em, |o| font.v_scale_factor() * o.bounds.max.y.abs());
    match v {
        VPos::Top => 0.76 * em,
        VPos::Center => 0.5 * ex,
        VPos::Bottom => -0.5 * ex,
    }
}

/// A backend whose text is set by [`line`] (everything else is the wrapped backend's).
pub struct Typeset<B>(pub B);

impl<B: DrawingBackend> DrawingBackend for Typeset<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let color = style.color();
        let Some(face) = face() else {
            return self.0.draw_text(text, style, pos);
        };
        if color.alpha == 0.0 {
            return Ok(());
        }
        let font = face.as_scaled(style.size() as f32);
        let (glyphs, width) = line(&font, text);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -0.5 * width,
            HPos::Right => -width,
        };
        // A baseline on a pixel row keeps the bottoms of the glyphs crisp and level.
        let dy = baseline(&font, anchor.v_pos).round();
        let turn = style.transform();
        let (w, h) = self.0.get_size();
        for mut g in glyphs {
            g.position = point(g.position.x + dx, dy);
            let Some(outline) = font.outline_glyph(g) else {
                continue;
            };
            let b = outline.px_bounds();
            let mut failed = None;
            outline.draw(|x, y, c| {
                if failed.is_some() || c <= 0.0 {
                    return;
                }
                let (x, y) = turn.transform(b.min.x as i32 + x as i32, b.min.y as i32 + y as i32);
                let (x, y) = (pos.0 + x, pos.1 + y);
                if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                    if let Err(e) = self.0.draw_pixel((x, y), color.mix(f64::from(c.min(1.0)))) {
                        failed = Some(e);
                    }
                }
            });
            if let Some(e) = failed {
                return Err(e);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// Draws `text` at `size` px left-anchored at (10, 30) on a white 200x60 raster, plainly or
    /// typeset,
    /// and returns the ink (darkness 0..255) per pixel.
    fn ink(text: &str, size: f64, typeset: bool) -> Vec<Vec<u32>> {
        super::super::register_font();
        let (w, h) = (200u32, 60u32);
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        {
            let style = TextStyle::from((super::super::FONT, size).into_font()).pos(
                plotters::style::text_anchor::Pos::new(HPos::Left, VPos::Center),
            );
            let bitmap = BitMapBackend::with_buffer(&mut rgb, (w, h));
            if typeset {
                let area = Typeset(bitmap).into_drawing_area();
                area.draw(&Text::new(text, (10, 30), style)).unwrap();
            } else {
                let area = bitmap.into_drawing_area();
                area.draw(&Text::new(text, (10, 30), style)).unwrap();
            }
        }
        (0..h as usize)
            .map(|y| {
                (0..w as usize)
                    .map(|x| 255 - u32::from(rgb[(y * w as usize + x) * 3]))
                    .collect()
            })
            .collect()
    }

    /// The glyphs' ink blobs left to right (columns separated by blank columns): per blob its
    /// ink-weighted centre column and its lowest row at least half inked.
    fn blobs(ink: &[Vec<u32>]) -> Vec<(f64, usize)> {
        let w = ink[0].len();
        let column = |x: usize| ink.iter().map(|r| r[x]).sum::<u32>();
        let mut out = Vec::new();
        let mut x = 0;
        while x < w {
            if column(x) == 0 {
                x += 1;
                continue;
            }
            let (mut mass, mut moment, mut low) = (0.0, 0.0, 0);
            while x < w && column(x) > 0 {
                let c = f64::from(column(x));
                mass += c;
                moment += c * x as f64;
                low = low.max(
                    (0..ink.len())
                        .filter(|&y| ink[y][x] >= 128)
                        .max()
                        .unwrap_or(0),
                );
                x += 1;
            }
            out.push((moment / mass, low));
        }
        out
    }

    /// Whether "0 . 0 0 0 0" (spaced so that every glyph's ink stands apart) at `size` has the point on the digits' baseline, the zeros one
    /// advance apart (their ink centres, which sub-pixel placement keeps to a fifth of a pixel)
    /// and the point centred between its neighbours as the font spaces it; else what is off.
    fn set_right(size: f64, typeset: bool) -> Result<(), String> {
        let face = face().unwrap();
        let font = face.as_scaled(size as f32);
        let advance = |c: char| f64::from(font.h_advance(font.glyph_id(c)));
        let b = blobs(&ink("0 . 0 0 0 0", size, typeset));
        if b.len() != 6 {
            return Err(format!("{} blobs: {b:?}", b.len()));
        }
        if b.iter().any(|blob| blob.1 != b[0].1) {
            return Err(format!("baselines differ: {b:?}"));
        }
        for pair in b[2..].windows(2) {
            let gap = pair[1].0 - pair[0].0;
            let step = advance('0') + advance(' ');
            if (gap - step).abs() > 0.2 {
                return Err(format!("digits {gap} px apart, not {step}: {b:?}"));
            }
        }
        let off = (b[1].0 - b[0].0) - 0.5 * (advance('0') + advance('.')) - advance(' ');
        if off.abs() > 0.5 {
            return Err(format!("point {off} px off its place: {b:?}"));
        }
        Ok(())
    }

    #[test]
    fn a_decimal_point_sits_on_the_baseline_and_digits_are_evenly_spaced() {
        for size in [10.2, 11.33, 12.0, 15.5, 20.0, 26.0] {
            set_right(size, true).unwrap_or_else(|e| panic!("{size} px: {e}"));
        }
    }
}
