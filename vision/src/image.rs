//! 8-bit grey images: sampling, OpenCV matrices and drawn overlays (files: `video::image_file`).

use crate::cv;
use nalgebra::{Point2, Vector2};
use opencv::core::{Mat, Vector};
use opencv::prelude::*;
use tarantula::error::{Error, Location, Result};

/// The largest image or video frame read, in pixels: 2^27 (134 megapixels, 16384 x 8192,
/// 128 MiB of grey), above any camera's frame, half FFmpeg's own bound on a frame and an
/// eighth of OpenCV's (2^30). Larger sizes are refused from the file's header, before
/// anything is decoded: a small file may declare a huge image (a decompression bomb).
pub const MAX_PIXELS: u64 = 1 << 27;

/// An error naming `name` when an image of `width x height` pixels is over [`MAX_PIXELS`].
pub fn check_pixels(name: &str, width: u64, height: u64) -> Result<()> {
    check_pixels_at(Location::file(name), width, height)
}

/// An error at `at` when an image of `width x height` pixels is over [`MAX_PIXELS`].
pub fn check_pixels_at(at: Location, width: u64, height: u64) -> Result<()> {
    let pixels = width.saturating_mul(height);
    if pixels > MAX_PIXELS {
        return Err(Error::input(
            at,
            format!(
                "the image is {width} x {height} px ({pixels} pixels), over the limit of \
                 {MAX_PIXELS} (2^27)"
            ),
        ));
    }
    Ok(())
}

/// An 8-bit grey image, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Gray {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` grey levels.
    pub data: Vec<u8>,
}

impl Gray {
    /// An image filled with one grey level.
    pub fn filled(width: usize, height: usize, level: u8) -> Gray {
        Gray {
            width,
            height,
            data: vec![level; width * height],
        }
    }

    /// Copies a single-channel 8-bit OpenCV matrix (other types are converted to grey), with
    /// the colour conversion writing straight into the image.
    pub fn from_mat(m: &Mat) -> Result<Gray> {
        let what = "converting an image";
        let converted;
        let m = if m.depth() == opencv::core::CV_8U {
            m
        } else {
            let mut m8 = Mat::default();
            m.convert_to(&mut m8, opencv::core::CV_8U, 1.0, 0.0)
                .map_err(cv(what))?;
            converted = m8;
            &converted
        };
        let (width, height) = (m.cols().max(0) as usize, m.rows().max(0) as usize);
        let mut data = vec![0u8; width * height];
        {
            let mut grey = Mat::new_rows_cols_with_data_mut(height as i32, width as i32, &mut data)
                .map_err(cv(what))?;
            match m.channels() {
                1 => m.copy_to(&mut grey),
                c => {
                    let code = if c == 4 {
                        opencv::imgproc::COLOR_BGRA2GRAY
                    } else {
                        opencv::imgproc::COLOR_BGR2GRAY
                    };
                    opencv::imgproc::cvt_color_def(m, &mut grey, code)
                }
            }
            .map_err(cv(what))?;
        }
        Ok(Gray {
            width,
            height,
            data,
        })
    }

    /// The image as an OpenCV matrix sharing its pixels.
    pub fn as_mat(&self) -> Result<opencv::boxed_ref::BoxedRef<'_, Mat>> {
        Mat::new_rows_cols_with_data(self.height as i32, self.width as i32, &self.data)
            .map_err(cv("image"))
    }

    /// The image as an OpenCV matrix (copied).
    pub fn to_mat(&self) -> Result<Mat> {
        self.as_mat()?.try_clone().map_err(cv("image"))
    }

    /// Grey level at integer coordinates, clamped to the image.
    #[inline]
    pub fn at(&self, x: isize, y: isize) -> u8 {
        let x = x.clamp(0, self.width as isize - 1) as usize;
        let y = y.clamp(0, self.height as isize - 1) as usize;
        self.data[y * self.width + x]
    }

    /// Bilinear grey level at a sub-pixel position (pixel centres at integers); outside the
    /// image, the nearest edge pixels.
    #[inline]
    pub fn sample(&self, x: f64, y: f64) -> f64 {
        if self.within(x, y) {
            if let Some(v) = self.sample_within(x, y) {
                return v;
            }
        }
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (xi, yi) = (x0 as isize, y0 as isize);
        let level = |dx, dy| self.at(xi + dx, yi + dy);
        bilinear([level(0, 0), level(1, 0), level(0, 1), level(1, 1)], fx, fy)
    }

    /// Bilinear grey levels ([`Gray::sample`]) at `out.len()` points evenly spaced on a line:
    /// `start`, `start + step`, ... The image bounds are checked once for the whole line: the
    /// profiles of the edge fit, this toolkit's hottest loop.
    pub fn sample_line(&self, start: Point2<f64>, step: Vector2<f64>, out: &mut [f64]) {
        let Some(last) = out.len().checked_sub(1) else {
            return;
        };
        let end = start + step * last as f64;
        let inside = self.within(start.x, start.y)
            && self.within(end.x, end.y)
            && self.data.len() >= self.width * self.height;
        // j as f64, counted in floating point (exact), which is cheaper than converting
        let mut j = 0.0;
        for v in out.iter_mut() {
            let (x, y) = (start.x + step.x * j, start.y + step.y * j);
            j += 1.0;
            if !inside {
                *v = self.sample(x, y);
                continue;
            }
            // x = start.x + step.x j is monotonic in j, so every point between the two ends
            // is within the image too: 0 <= x < width - 1 < 2^31, and likewise y.
            // SAFETY: x and y are finite and within i32's range.
            let (x0, y0) = unsafe { (x.to_int_unchecked::<i32>(), y.to_int_unchecked::<i32>()) };
            let (w, i) = (self.width, y0 as usize * self.width + x0 as usize);
            // SAFETY: x0 <= width - 2 and y0 <= height - 2, so i + width + 1 < width * height,
            // which the data holds.
            let quad = unsafe {
                [
                    *self.data.get_unchecked(i),
                    *self.data.get_unchecked(i + 1),
                    *self.data.get_unchecked(i + w),
                    *self.data.get_unchecked(i + w + 1),
                ]
            };
            *v = bilinear(quad, x - f64::from(x0), y - f64::from(y0));
        }
    }

    /// Whether a position has its four neighbouring pixels in the image (false for NaN), in
    /// an image narrower and lower than 2^31 pixels.
    #[inline(always)]
    fn within(&self, x: f64, y: f64) -> bool {
        let limit = |n: usize| n.min(i32::MAX as usize) as f64 - 1.0;
        x >= 0.0 && y >= 0.0 && x < limit(self.width) && y < limit(self.height)
    }

    /// [`Gray::sample`] at a position [`Gray::within`] the image: its coordinates are
    /// positive, so truncation rounds them down. `None` if the pixels are missing (an image
    /// whose data is shorter than its size says).
    #[inline(always)]
    fn sample_within(&self, x: f64, y: f64) -> Option<f64> {
        let (x0, y0) = (x as i32, y as i32);
        let w = self.width;
        let i = y0 as usize * w + x0 as usize;
        let quad = self.data.get(i..i + w + 2)?;
        let quad = [quad[0], quad[1], quad[w], quad[w + 1]];
        Some(bilinear(quad, x - f64::from(x0), y - f64::from(y0)))
    }

    /// The image in colour with markers drawn on it: each marker's outline (green), its first
    /// corner (red circle) and its id.
    pub fn overlay(&self, markers: &[(u32, [nalgebra::Point2<f64>; 4])]) -> Result<Mat> {
        use opencv::core::{Point, Scalar};
        let what = "drawing markers";
        let mut m = Mat::default();
        opencv::imgproc::cvt_color_def(&self.as_mat()?, &mut m, opencv::imgproc::COLOR_GRAY2BGR)
            .map_err(cv(what))?;
        let px = |p: &nalgebra::Point2<f64>| Point::new(p.x.round() as i32, p.y.round() as i32);
        for (id, c) in markers {
            let pts: Vector<Point> = c.iter().map(px).collect();
            let poly = Vector::<Vector<Point>>::from_iter([pts]);
            opencv::imgproc::polylines(
                &mut m,
                &poly,
                true,
                Scalar::new(0.0, 255.0, 0.0, 0.0),
                1,
                opencv::imgproc::LINE_AA,
                0,
            )
            .map_err(cv(what))?;
            opencv::imgproc::circle(
                &mut m,
                px(&c[0]),
                3,
                Scalar::new(0.0, 0.0, 255.0, 0.0),
                1,
                opencv::imgproc::LINE_AA,
                0,
            )
            .map_err(cv(what))?;
            opencv::imgproc::put_text(
                &mut m,
                &id.to_string(),
                px(&c[0]) + Point::new(4, -4),
                opencv::imgproc::FONT_HERSHEY_SIMPLEX,
                0.5,
                Scalar::new(0.0, 255.0, 255.0, 0.0),
                1,
                opencv::imgproc::LINE_AA,
                false,
            )
            .map_err(cv(what))?;
        }
        Ok(m)
    }
}

/// OpenCV's BGR to grey (`COLOR_BGR2GRAY`): 0.299 R + 0.587 G + 0.114 B in its 14-bit fixed
/// point, so that the grey of a colour frame is OpenCV's to the level.
#[inline]
pub fn bgr_to_grey(b: u8, g: u8, r: u8) -> u8 {
    ((u32::from(b) * 1868 + u32::from(g) * 9617 + u32::from(r) * 4899 + (1 << 13)) >> 14) as u8
}

/// The bilinear blend of four neighbouring pixels (top left, top right, bottom left, bottom
/// right) at fractions `fx`, `fy` from the top left one.
#[inline(always)]
fn bilinear([a, b, c, d]: [u8; 4], fx: f64, fy: f64) -> f64 {
    let (a, b, c, d) = (f64::from(a), f64::from(b), f64::from(c), f64::from(d));
    let top = a + (b - a) * fx;
    let bottom = c + (d - c) * fx;
    top + (bottom - top) * fy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_of_samples_equals_the_samples_one_by_one() {
        let (w, h) = (17, 11);
        let mut g = Gray::filled(w, h, 0);
        for (i, v) in g.data.iter_mut().enumerate() {
            *v = ((i * 37) % 251) as u8;
        }
        // inside, along the last column and row, and leaving the image on both sides
        for (start, step) in [
            (Point2::new(2.3, 1.7), Vector2::new(0.25, 0.4)),
            (Point2::new(15.2, 0.5), Vector2::new(0.1, 0.5)),
            (Point2::new(0.5, 9.9), Vector2::new(0.6, 0.001)),
            (Point2::new(-1.5, -2.25), Vector2::new(0.75, 0.5)),
            (Point2::new(16.5, 10.5), Vector2::new(-0.5, -0.3)),
        ] {
            let mut line = [0.0; 21];
            g.sample_line(start, step, &mut line);
            for (j, v) in line.iter().enumerate() {
                let p = start + step * j as f64;
                assert_eq!(*v, g.sample(p.x, p.y), "{start} + {j} x {step}");
            }
        }
        // a sample is the bilinear blend of its four pixels
        let (a, b, c, d) = (g.at(3, 4), g.at(4, 4), g.at(3, 5), g.at(4, 5));
        let want = f64::from(a) * 0.7 * 0.2
            + f64::from(b) * 0.3 * 0.2
            + f64::from(c) * 0.7 * 0.8
            + f64::from(d) * 0.3 * 0.8;
        assert!((g.sample(3.3, 4.8) - want).abs() < 1e-9);
    }
}
