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
    /// Fraction of each side left out at both ends (near the corners the edge bends); at
    /// least three edge widths are always left out.
    pub end_gap: f64,
    /// Half-length of the intensity profile across the edge on the first pass, px.
    pub reach_px: f64,
    /// Half-length of the profile on later passes, in measured edge widths (the sigma of a
    /// Gaussian blur that gives the edges' spread), plus one pixel.
    pub reach_widths: f64,
    /// Longest profile half-length as a fraction of the marker's side (it must stay within
    /// the black border inside and the white margin outside).
    pub max_reach_side: f64,
    /// Minimum grey-level contrast between the two sides of an edge sample.
    pub min_contrast: f64,
    /// Largest accepted corner displacement from the detector's corner, px.
    pub max_shift_px: f64,
    /// Most passes of edge fitting before giving up on convergence.
    pub max_passes: usize,
    /// The corners have converged when none moves more than this between passes, px.
    pub tolerance_px: f64,
}

impl Default for EdgeOptions {
    fn default() -> Self {
        EdgeOptions {
            end_gap: 0.12,
            reach_px: 2.5,
            reach_widths: 3.0,
            max_reach_side: 0.1,
            min_contrast: 20.0,
            max_shift_px: 3.0,
            max_passes: 12,
            tolerance_px: 1e-3,
        }
    }
}

/// Edge-fitted corners of one marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refined {
    /// The corners in ideal (undistorted) pixels, OpenCV order.
    pub ideal: [Point2<f64>; 4],
    /// RMS distance of the edge points from their fitted lines (ideal px): the frame's noise
    /// seen by this marker.
    pub residual_px: f64,
    /// Edge points used, over the four sides.
    pub points: usize,
    /// Measured edge width (Gaussian sigma equivalent of the blur and pixel area), px.
    pub edge_width_px: f64,
    /// Passes made.
    pub passes: usize,
    /// Whether the corners stopped moving within the pass limit.
    pub converged: bool,
}

impl Refined {
    /// Standard deviation of a corner from the edge noise alone, px: two lines each fitted
    /// to a quarter of the points meet at it.
    pub fn corner_sigma_px(&self) -> f64 {
        self.residual_px * (8.0 / self.points.max(1) as f64).sqrt()
    }
}

/// Half-width of the blurred-step fit, in edge widths.
const FIT_WINDOW: f64 = 2.5;
/// Narrowest edge (px) fitted as a blurred step; sharper edges are located by their area
/// alone (the pixels' box and the interpolation shape them, not a Gaussian).
const FIT_MIN_WIDTH_PX: f64 = 0.7;
/// Profile step along the normal, px.
const STEP: f64 = 0.25;
/// Most profile samples (reach up to 8 px).
const MAX_PROFILE: usize = 65;

/// Refines the corners of one marker (pixel corners from the detector, OpenCV order): the
/// sides are fitted again around the current corners, with profiles as long as the measured
/// edge width asks, until the corners stop moving. `None` when the edges cannot be fitted
/// (too little contrast, too small, or a corner moved implausibly far).
pub fn refine(
    image: &Gray,
    camera: &Camera,
    corners: &[Point2<f64>; 4],
    opts: &EdgeOptions,
) -> Option<Refined> {
    let mut current = *corners;
    let shortest = (0..4)
        .map(|k| (corners[(k + 1) % 4] - corners[k]).norm())
        .fold(f64::INFINITY, f64::min);
    let mut reach = opts.reach_px.min(opts.max_reach_side * shortest).max(1.0);
    let mut width = f64::NAN;
    let mut out = Refined {
        ideal: [Point2::origin(); 4],
        residual_px: 0.0,
        points: 0,
        edge_width_px: f64::NAN,
        passes: 0,
        converged: false,
    };
    for pass in 1..=opts.max_passes.max(1) {
        let mut lines = [Side::default(); 4];
        for k in 0..4 {
            lines[k] = fit_side(
                image,
                camera,
                current[k],
                current[(k + 1) % 4],
                reach,
                width,
                opts,
            )?;
        }
        let mut moved = 0.0f64;
        for k in 0..4 {
            // Corner k lies between side k-1 (from corner k-1 to k) and side k.
            out.ideal[k] = lines[(k + 3) % 4].line.intersect(&lines[k].line)?;
            let next = camera.to_pixel(Vector2::new(
                (out.ideal[k].x - camera.cx) / camera.fx,
                (out.ideal[k].y - camera.cy) / camera.fy,
            ));
            if !(next - corners[k]).norm().is_finite()
                || (next - corners[k]).norm() > opts.max_shift_px
            {
                return None;
            }
            moved = moved.max((next - current[k]).norm());
            current[k] = next;
        }
        let points: usize = lines.iter().map(|l| l.points).sum();
        let sq: f64 = lines.iter().map(|l| l.sum_sq).sum();
        let mut widths: Vec<f64> = lines.iter().map(|l| l.width_px).collect();
        widths.sort_by(f64::total_cmp);
        width = 0.5 * (widths[1] + widths[2]);
        let next_reach = (opts.reach_widths * width + 1.0)
            .min(opts.max_reach_side * shortest)
            .max(1.0);
        out.residual_px = (sq / points.max(1) as f64).sqrt();
        out.points = points;
        out.edge_width_px = width;
        out.passes = pass;
        let reach_settled = (next_reach - reach).abs() < 0.25;
        reach = next_reach;
        // The first pass only measures the width; converged when the corners stand still
        // with the profile length they ask for.
        if pass > 1 && moved < opts.tolerance_px && reach_settled {
            out.converged = true;
            break;
        }
    }
    Some(out)
}

/// One fitted side: its line, how many edge points, their squared residual sum and the
/// median edge width.
#[derive(Debug, Clone, Copy, Default)]
struct Side {
    line: Line,
    points: usize,
    sum_sq: f64,
    width_px: f64,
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
/// a->b in image coordinates, i.e. OpenCV's clockwise order) with profiles of half-length
/// `reach` px and fits a line to it in ideal pixels; `width` is the edge width measured on
/// the previous pass (NaN at first), which sets how far from the corners to stay.
fn fit_side(
    image: &Gray,
    camera: &Camera,
    a: Point2<f64>,
    b: Point2<f64>,
    reach: f64,
    width: f64,
    opts: &EdgeOptions,
) -> Option<Side> {
    let len = (b - a).norm();
    if len.is_nan() || len < 8.0 {
        return None;
    }
    let dir = (b - a) / len;
    let outward = Vector2::new(dir.y, -dir.x);
    let gap_px = (opts.end_gap * len)
        .max(if width.is_finite() {
            3.0 * width + 0.5
        } else {
            0.0
        })
        .min(0.3 * len);
    let gap = gap_px / len;
    let samples = ((len * (1.0 - 2.0 * gap)) as usize).max(4);
    let n_profile = ((2.0 * reach / STEP) as usize + 1).min(MAX_PROFILE);
    let half = (n_profile / 2) as f64 * STEP;
    let mut profile = [0.0f64; MAX_PROFILE];
    let mut points: Vec<(Point2<f64>, f64)> = Vec::with_capacity(samples);
    let mut widths: Vec<f64> = Vec::with_capacity(samples);
    let mut tried = 0;
    for i in 0..samples {
        let t = gap + (1.0 - 2.0 * gap) * (i as f64 + 0.5) / samples as f64;
        tried += 1;
        let c = a + (b - a) * t;
        for (j, v) in profile[..n_profile].iter_mut().enumerate() {
            let s = j as f64 * STEP - half;
            let p = c + outward * s;
            *v = image.sample(p.x, p.y);
        }
        if let Some(mut e) = edge_in_profile(&profile[..n_profile], opts.min_contrast) {
            // From the second pass on, the blur is known: where it spreads the edge over
            // more than the pixels do, fit the blurred step itself.
            if width >= FIT_MIN_WIDTH_PX {
                match fit_step(&profile[..n_profile], e.position, width / STEP, FIT_WINDOW) {
                    Some(pos) => e.position = pos,
                    None => continue,
                }
            }
            let p = c + outward * (e.position * STEP - half);
            points.push((camera.ideal(p), e.contrast));
            widths.push(e.width * STEP);
        }
    }
    if points.len() < tried / 2 || points.len() < 4 {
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
    let sum_sq = points
        .iter()
        .map(|(p, _)| (line.n.dot(&p.coords) - line.d).powi(2))
        .sum();
    widths.sort_by(f64::total_cmp);
    Some(Side {
        line,
        points: points.len(),
        sum_sq,
        width_px: widths[widths.len() / 2],
    })
}

/// An edge found in a profile, in profile samples.
struct Edge {
    /// Position from the profile's start.
    position: f64,
    /// Grey-level contrast between the two sides.
    contrast: f64,
    /// Width: the sigma of the Gaussian blur that spreads a step as much.
    width: f64,
}

/// The edge in the profile (dark inside first, bright outside last); `None` when the
/// contrast is too low. The position is the profile's end minus the area above the dark level
/// in units of the contrast: exact for a step under any symmetric blur and any sub-pixel
/// phase of area-sampled pixels, once the profile is centred on the edge. The width is
/// sqrt(pi) times the area of f (1 - f), f the normalised profile: the sigma of a Gaussian
/// blur.
fn edge_in_profile(profile: &[f64], min_contrast: f64) -> Option<Edge> {
    let n = profile.len();
    let q = (n / 6).max(1);
    let dark = profile[..q].iter().sum::<f64>() / q as f64;
    let bright = profile[n - q..].iter().sum::<f64>() / q as f64;
    let contrast = bright - dark;
    if contrast < min_contrast {
        return None;
    }
    let f = |v: f64| (v - dark) / contrast;
    let (mut area, mut spread) = (0.0, 0.0);
    for w in profile.windows(2) {
        let (a, b) = (f(w[0]), f(w[1]));
        area += 0.5 * (a + b);
        spread += 0.5 * (a * (1.0 - a) + b * (1.0 - b));
    }
    let position = (n - 1) as f64 - area;
    (position > 0.0 && position < (n - 1) as f64).then_some(Edge {
        position,
        contrast,
        width: spread * std::f64::consts::PI.sqrt(),
    })
}

/// Least-squares fit of a Gaussian-blurred step, `dark + contrast * Phi((s - e) / sigma)`
/// with `sigma` fixed (samples), to the profile samples within `window` sigmas of the edge:
/// the edge position `e` in samples from the profile's start, starting from `start`. The
/// levels are solved linearly at each step, the position by Gauss-Newton. Samples near the
/// edge carry the position, so the neighbouring edges of the marker's border and of its card,
/// whose blur reaches the profile's ends, hardly move it.
fn fit_step(profile: &[f64], start: f64, sigma: f64, window: f64) -> Option<f64> {
    let mut e = start;
    let half_window = window * sigma;
    for _ in 0..8 {
        let lo = ((e - half_window).floor().max(0.0)) as usize;
        let hi = ((e + half_window).ceil() as usize).min(profile.len() - 1);
        if hi <= lo + 3 {
            return None;
        }
        // Levels for the current position: v = d + c g.
        let (mut n, mut sg, mut sgg, mut sv, mut sgv) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, &v) in profile.iter().enumerate().take(hi + 1).skip(lo) {
            let g = 0.5 * (1.0 + libm::erf((i as f64 - e) / (sigma * std::f64::consts::SQRT_2)));
            n += 1.0;
            sg += g;
            sgg += g * g;
            sv += v;
            sgv += g * v;
        }
        let det = n * sgg - sg * sg;
        if det.abs() < 1e-12 {
            return None;
        }
        let c = (n * sgv - sg * sv) / det;
        let d = (sv - c * sg) / n;
        if c <= 0.0 {
            return None;
        }
        let (mut jj, mut jr) = (0.0, 0.0);
        for (i, &v) in profile.iter().enumerate().take(hi + 1).skip(lo) {
            let z = (i as f64 - e) / sigma;
            let g = 0.5 * (1.0 + libm::erf(z / std::f64::consts::SQRT_2));
            let j = -c * (-0.5 * z * z).exp() / (sigma * (2.0 * std::f64::consts::PI).sqrt());
            jj += j * j;
            jr += j * (v - d - c * g);
        }
        if jj <= 0.0 {
            return None;
        }
        let step = jr / jj;
        e += step.clamp(-sigma, sigma);
        if step.abs() < 1e-4 {
            break;
        }
    }
    (e > 0.0 && e < (profile.len() - 1) as f64).then_some(e)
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
        let side = fit_side(
            &img,
            &cam,
            Point2::new(edge, 2.0),
            Point2::new(edge, 22.0),
            2.5,
            f64::NAN,
            &EdgeOptions::default(),
        )
        .unwrap();
        let x_at = side.line.d / side.line.n.x;
        assert!((x_at - edge).abs() < 0.02, "edge at {x_at}");
    }
}
