//! Edge-fitted marker corners: each side of a marker's black square is located as a
//! sub-pixel edge all along its length, the edge points are undistorted (where the side is a
//! straight line), a line is fitted to each side, and the corners are the intersections of
//! adjacent lines. Far more accurate than corner-window refinement on small markers, whose
//! corners blur and shift outward under perspective.

use super::camera::Camera;
use super::image::Gray;
use nalgebra::{Point2, Vector2};

/// Settings of the edge fit.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeOptions {
    /// Fraction of each side left out at both ends (near the corners the edge bends).
    pub end_gap: f64,
    /// Half-length of the intensity profile across the edge, px.
    pub reach_px: f64,
    /// Minimum grey-level contrast between the two sides of an edge sample.
    pub min_contrast: f64,
    /// Largest accepted corner displacement from the detector's corner, px.
    pub max_shift_px: f64,
}

impl Default for EdgeOptions {
    fn default() -> Self {
        EdgeOptions {
            end_gap: 0.12,
            reach_px: 2.5,
            min_contrast: 20.0,
            max_shift_px: 3.0,
        }
    }
}

/// Profile step along the normal, px.
const STEP: f64 = 0.25;
/// Most profile samples (reach up to 8 px).
const MAX_PROFILE: usize = 65;

/// Refines the corners of one marker (pixel corners from the detector, OpenCV order) and
/// returns them as ideal (undistorted) pixels, or `None` when the edges cannot be fitted
/// (too little contrast, too small, or a corner moved implausibly far).
pub fn refine(
    image: &Gray,
    camera: &Camera,
    corners: &[Point2<f64>; 4],
    opts: &EdgeOptions,
) -> Option<[Point2<f64>; 4]> {
    let mut current = *corners;
    let mut ideal = [Point2::origin(); 4];
    for _pass in 0..2 {
        let mut lines = [Line::default(); 4];
        for k in 0..4 {
            lines[k] = fit_side(image, camera, current[k], current[(k + 1) % 4], opts)?;
        }
        for k in 0..4 {
            // Corner k lies between side k-1 (from corner k-1 to k) and side k.
            ideal[k] = lines[(k + 3) % 4].intersect(&lines[k])?;
        }
        for k in 0..4 {
            current[k] = camera.to_pixel(Vector2::new(
                (ideal[k].x - camera.cx) / camera.fx,
                (ideal[k].y - camera.cy) / camera.fy,
            ));
            if (current[k] - corners[k]).norm() > opts.max_shift_px {
                return None;
            }
        }
    }
    Some(ideal)
}

/// A line n . p = d with unit normal n.
#[derive(Debug, Clone, Copy, Default)]
struct Line {
    n: Vector2<f64>,
    d: f64,
}

impl Line {
    fn intersect(&self, other: &Line) -> Option<Point2<f64>> {
        let det = self.n.x * other.n.y - self.n.y * other.n.x;
        if det.abs() < 1e-6 {
            return None;
        }
        Some(Point2::new(
            (self.d * other.n.y - other.d * self.n.y) / det,
            (self.n.x * other.d - other.n.x * self.d) / det,
        ))
    }
}

/// Locates the edge of the side from `a` to `b` (pixels; the marker's inside to the right of
/// a->b in image coordinates, i.e. OpenCV's clockwise order) and fits a line to it in ideal
/// pixels.
fn fit_side(
    image: &Gray,
    camera: &Camera,
    a: Point2<f64>,
    b: Point2<f64>,
    opts: &EdgeOptions,
) -> Option<Line> {
    let len = (b - a).norm();
    if len < 8.0 {
        return None;
    }
    let dir = (b - a) / len;
    let outward = Vector2::new(dir.y, -dir.x);
    let samples = ((len * (1.0 - 2.0 * opts.end_gap)) as usize).max(4);
    // Stay within the marker's black border on the inside.
    let reach = opts.reach_px.min(len / 12.0).max(1.0);
    let n_profile = ((2.0 * reach / STEP) as usize + 1).min(MAX_PROFILE);
    let half = (n_profile / 2) as f64 * STEP;
    let mut profile = [0.0f64; MAX_PROFILE];
    let mut points: Vec<(Point2<f64>, f64)> = Vec::with_capacity(samples);
    for i in 0..samples {
        let t = opts.end_gap + (1.0 - 2.0 * opts.end_gap) * (i as f64 + 0.5) / samples as f64;
        let c = a + (b - a) * t;
        for (j, v) in profile[..n_profile].iter_mut().enumerate() {
            let s = j as f64 * STEP - half;
            let p = c + outward * s;
            *v = image.sample(p.x, p.y);
        }
        if let Some((s, contrast)) = edge_in_profile(&profile[..n_profile], opts.min_contrast) {
            let p = c + outward * (s * STEP - half);
            points.push((camera.ideal(p), contrast));
        }
    }
    if points.len() < samples / 2 || points.len() < 4 {
        return None;
    }
    let mut line = fit_line(&points)?;
    // One pass of outlier rejection: drop points beyond 3 robust sigmas (at least 0.1 px).
    let res: Vec<f64> = points
        .iter()
        .map(|(p, _)| (line.n.dot(&p.coords) - line.d).abs())
        .collect();
    let mut sorted = res.clone();
    sorted.sort_by(f64::total_cmp);
    let limit = (3.0 * 1.4826 * sorted[sorted.len() / 2]).max(0.1);
    if sorted[sorted.len() - 1] > limit {
        let mut k = 0;
        points.retain(|_| {
            let keep = res[k] <= limit;
            k += 1;
            keep
        });
        if points.len() < 4 {
            return None;
        }
        line = fit_line(&points)?;
    }
    Some(line)
}

/// The edge position in the profile (dark inside first, bright outside last), in samples
/// from its start, and the contrast; `None` when the contrast is too low. The position is
/// the profile's end minus the area above the dark level in units of the contrast: exact
/// for a step under any symmetric blur and any sub-pixel phase of area-sampled pixels.
fn edge_in_profile(profile: &[f64], min_contrast: f64) -> Option<(f64, f64)> {
    let n = profile.len();
    let q = (n / 6).max(1);
    let dark = profile[..q].iter().sum::<f64>() / q as f64;
    let bright = profile[n - q..].iter().sum::<f64>() / q as f64;
    let contrast = bright - dark;
    if contrast < min_contrast {
        return None;
    }
    let f = |v: f64| (v - dark) / contrast;
    let area: f64 = profile.windows(2).map(|w| 0.5 * (f(w[0]) + f(w[1]))).sum();
    let s = (n - 1) as f64 - area;
    (s > 0.0 && s < (n - 1) as f64).then_some((s, contrast))
}

/// Weighted total-least-squares line through points.
fn fit_line(points: &[(Point2<f64>, f64)]) -> Option<Line> {
    let wsum: f64 = points.iter().map(|(_, w)| w).sum();
    if wsum <= 0.0 {
        return None;
    }
    let c = points
        .iter()
        .fold(Vector2::zeros(), |s, (p, w)| s + p.coords * *w)
        / wsum;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (p, w) in points {
        let d = p.coords - c;
        sxx += w * d.x * d.x;
        sxy += w * d.x * d.y;
        syy += w * d.y * d.y;
    }
    // Normal = eigenvector of the smallest eigenvalue of [[sxx sxy][sxy syy]].
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let n = Vector2::new(-theta.sin(), theta.cos());
    Some(Line { n, d: n.dot(&c) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_blurred_step_to_a_fraction_of_a_pixel() {
        // A vertical edge at x = 10.3: dark on the left, bright on the right, area-sampled.
        let (w, h) = (24, 24);
        let edge = 10.3;
        let mut img = Gray::filled(w, h, 0);
        for y in 0..h {
            for x in 0..w {
                let cover = (x as f64 + 0.5 - edge).clamp(0.0, 1.0);
                img.data[y * w + x] = (20.0 + 200.0 * cover).round() as u8;
            }
        }
        let cam = Camera::pinhole(w as u32, h as u32, 100.0, 100.0, 12.0, 12.0);
        // Side from bottom to top (inside = right of a->b in image coordinates is -x here,
        // so walk top to bottom for dark-left: outward = (dir.y, -dir.x) = (+1, 0)).
        let line = fit_side(
            &img,
            &cam,
            Point2::new(edge, 2.0),
            Point2::new(edge, 22.0),
            &EdgeOptions::default(),
        )
        .unwrap();
        let x_at = line.d / line.n.x;
        assert!((x_at - edge).abs() < 0.02, "edge at {x_at}");
    }
}
