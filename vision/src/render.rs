//! Synthetic camera images with known truth: planar targets (ArUco markers on white cards,
//! chessboards) seen by a [`Camera`] with distortion, area-sampled (anti-aliased), then
//! blurred, exposed, and given sensor noise.

use crate::camera::Camera;
use crate::cv;
use crate::image::Gray;
use crate::map::marker_map::MarkerMap;
use crate::markers::dictionary::Dictionary;
use nalgebra::{Isometry3, Matrix3, Point2, Point3, Vector2, Vector3};
use rand::Rng;
use rand_distr::{Distribution, Normal};
use tarantula::error::{Error, Result};

/// What is printed on a planar target, in its own frame (x right, y up, metres).
#[derive(Debug, Clone, PartialEq)]
pub enum Pattern {
    /// A marker of side `size` (the black square) centred on the origin, on a white card
    /// extending `margin` beyond it on every side.
    Marker {
        /// Marker id in the dictionary.
        id: u32,
        /// Side of the black square, m.
        size: f64,
        /// White margin around it, m.
        margin: f64,
    },
    /// A chessboard of `cols x rows` squares of side `square`, its top-left outer corner at
    /// the origin (x right, y up, so the board lies at y < 0), the top-left square black, on a
    /// white card `square` wider on every side.
    Chessboard {
        /// Squares across.
        cols: u32,
        /// Squares down.
        rows: u32,
        /// Square side, m.
        square: f64,
    },
}

/// A planar target placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Target frame -> world frame.
    pub pose: Isometry3<f64>,
    /// What it shows.
    pub pattern: Pattern,
}

/// Everything that can be seen, with the dictionary the markers come from.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The targets.
    pub targets: Vec<Target>,
    /// Dictionary of the marker targets.
    pub dictionary: Dictionary,
}

impl Scene {
    /// The markers of a map, each on a white card with a one-cell margin (`margin_cells`
    /// cells of the marker grid).
    pub fn from_map(map: &MarkerMap, dictionary: Dictionary, margin_cells: f64) -> Result<Scene> {
        map.check_ids("map", &dictionary)?;
        let cell = map.marker_size_m / (dictionary.bits() + 2) as f64;
        let targets = map
            .markers
            .iter()
            .map(|m| Target {
                pose: m.pose(),
                pattern: Pattern::Marker {
                    id: m.id,
                    size: map.marker_size_m,
                    margin: margin_cells * cell,
                },
            })
            .collect();
        Ok(Scene {
            targets,
            dictionary,
        })
    }
}

/// Image formation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Grey level of white paper at exposure 1.
    pub white: f64,
    /// Grey level of black ink at exposure 1.
    pub black: f64,
    /// Grey level of what lies behind the targets at exposure 1.
    pub background: f64,
    /// Exposure factor multiplying every level before clipping to 0..255.
    pub exposure: f64,
    /// Standard deviation of the Gaussian optical blur, px (0: none).
    pub blur_px: f64,
    /// Standard deviation of the sensor noise, grey levels (0: none).
    pub noise: f64,
    /// Samples per pixel side in pixels an edge crosses (others are uniform).
    pub supersample: usize,
    /// Standard deviation of a texture on what lies behind the targets, grey levels (0:
    /// uniform): a smooth random field over the viewing directions, as a distant wall or
    /// clutter, fixed to the world so that it turns with the camera.
    pub texture: f64,
    /// The texture's grain: the spacing of its random levels, px at the image's middle.
    pub texture_px: f64,
    /// Length of a straight motion blur (a line of uniform exposure), px (0: none).
    pub motion_px: f64,
    /// Its direction in the image, deg from the x axis towards y.
    pub motion_deg: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            white: 220.0,
            black: 25.0,
            background: 110.0,
            exposure: 1.0,
            blur_px: 0.8,
            noise: 2.0,
            supersample: 8,
            texture: 0.0,
            texture_px: 3.0,
            motion_px: 0.0,
            motion_deg: 0.0,
        }
    }
}

/// Reflectance of a pattern at plane coordinates (u, v): `Some(0..1)` on the card, `None` off.
fn reflectance(pattern: &Pattern, dict: &Dictionary, u: f64, v: f64) -> Option<f64> {
    match *pattern {
        Pattern::Marker { id, size, margin } => {
            let h = size / 2.0;
            if u.abs() > h + margin || v.abs() > h + margin {
                return None;
            }
            if u.abs() >= h || v.abs() >= h {
                return Some(1.0);
            }
            let n = dict.bits() + 2;
            let cell = size / n as f64;
            let col = (((u + h) / cell) as usize).min(n - 1);
            let row = (((h - v) / cell) as usize).min(n - 1);
            Some(if dict.white(id, row, col) { 1.0 } else { 0.0 })
        }
        Pattern::Chessboard { cols, rows, square } => {
            let (x, y) = (u / square, -v / square);
            let (w, h) = (f64::from(cols), f64::from(rows));
            if x < -1.0 || y < -1.0 || x > w + 1.0 || y > h + 1.0 {
                return None;
            }
            if x < 0.0 || y < 0.0 || x >= w || y >= h {
                return Some(1.0);
            }
            Some(if (x as u32 + y as u32) % 2 == 0 {
                0.0
            } else {
                1.0
            })
        }
    }
}

/// The card outline of a pattern in its plane (for culling and bounding boxes).
fn outline(pattern: &Pattern) -> [Point2<f64>; 4] {
    let (x0, y0, x1, y1) = match *pattern {
        Pattern::Marker { size, margin, .. } => {
            let h = size / 2.0 + margin;
            (-h, -h, h, h)
        }
        Pattern::Chessboard { cols, rows, square } => (
            -square,
            -(f64::from(rows) + 1.0) * square,
            (f64::from(cols) + 1.0) * square,
            square,
        ),
    };
    [
        Point2::new(x0, y0),
        Point2::new(x1, y0),
        Point2::new(x1, y1),
        Point2::new(x0, y1),
    ]
}

/// Precomputed normalised rays of a camera at the pixel grid corners, so that rendering
/// undistorts each pixel once.
pub struct RayGrid {
    width: usize,
    height: usize,
    /// (width + 1) x (height + 1) normalised points at pixel corners (x - 0.5, y - 0.5).
    rays: Vec<Vector2<f64>>,
}

impl RayGrid {
    /// The ray grid of a camera of known size.
    pub fn new(camera: &Camera) -> Result<RayGrid> {
        let (w, h) = camera.require_size()?;
        let (w, h) = (w as usize, h as usize);
        let mut rays = Vec::with_capacity((w + 1) * (h + 1));
        for y in 0..=h {
            for x in 0..=w {
                rays.push(camera.normalise(Point2::new(x as f64 - 0.5, y as f64 - 0.5)));
            }
        }
        Ok(RayGrid {
            width: w,
            height: h,
            rays,
        })
    }

    #[inline]
    fn at(&self, x: usize, y: usize) -> Vector2<f64> {
        self.rays[y * (self.width + 1) + x]
    }
}

/// Renders the scene seen from `world_from_camera` (camera x right, y down, z forward).
pub fn render(
    camera: &Camera,
    rays: &RayGrid,
    scene: &Scene,
    world_from_camera: &Isometry3<f64>,
    opts: &RenderOptions,
    rng: &mut impl Rng,
) -> Result<Gray> {
    let (w, h) = (rays.width, rays.height);
    let mut acc = vec![opts.background as f32; w * h];
    if opts.texture > 0.0 {
        backdrop_texture(camera, rays, world_from_camera, opts, &mut acc)?;
    }
    let camera_from_world = world_from_camera.inverse();
    // Far targets first so that nearer ones cover them.
    let mut order: Vec<(f64, &Target)> = scene
        .targets
        .iter()
        .map(|t| ((camera_from_world * t.pose).translation.vector.norm(), t))
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    let s = opts.supersample.max(1);
    for (_, target) in order {
        let cam_from_target = camera_from_world * target.pose;
        let origin = Point3::from(cam_from_target.translation.vector);
        let ex = cam_from_target.rotation * Vector3::x();
        let ey = cam_from_target.rotation * Vector3::y();
        let normal = ex.cross(&ey);
        if normal.dot(&origin.coords) >= 0.0 {
            continue; // seen from behind or edge-on
        }
        // Bounding box: project the card outline (densely along its edges, for distortion).
        let corners = outline(&target.pattern);
        let mut bbox = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        let mut visible = true;
        for k in 0..4 {
            let (a, b) = (corners[k], corners[(k + 1) % 4]);
            for i in 0..16 {
                let q = a + (b - a) * (i as f64 / 16.0);
                let p = origin + ex * q.x + ey * q.y;
                match camera.project(&p) {
                    Some(px) if p.z > 0.01 => {
                        bbox = (
                            bbox.0.min(px.x),
                            bbox.1.min(px.y),
                            bbox.2.max(px.x),
                            bbox.3.max(px.y),
                        );
                    }
                    _ => visible = false,
                }
            }
        }
        if !visible {
            continue;
        }
        let x0 = (bbox.0 - 2.0).floor().max(0.0) as usize;
        let y0 = (bbox.1 - 2.0).floor().max(0.0) as usize;
        let x1 = ((bbox.2 + 2.0).ceil().max(0.0) as usize).min(w);
        let y1 = ((bbox.3 + 2.0).ceil().max(0.0) as usize).min(h);
        if x0 >= x1 || y0 >= y1 {
            // The card lies wholly outside the image.
            continue;
        }
        // Plane coordinates of a ray (x, y, 1): M^-1 (x, y, 1) with M = [ex ey origin].
        let m = Matrix3::from_columns(&[ex, ey, origin.coords]);
        let Some(minv) = m.try_inverse() else {
            continue;
        };
        let value = |r: Vector2<f64>| -> f64 {
            let q = minv * Vector3::new(r.x, r.y, 1.0);
            if q.z <= 0.0 {
                return -1.0;
            }
            match reflectance(&target.pattern, &scene.dictionary, q.x / q.z, q.y / q.z) {
                Some(refl) => opts.black + (opts.white - opts.black) * refl,
                None => -1.0,
            }
        };
        // Values at the pixel corners: a pixel whose four corners agree is uniform (the
        // patterns' features are larger than a pixel); the others are area-sampled.
        let cw = x1.saturating_sub(x0) + 1;
        let corner: Vec<f64> = (y0..=y1.max(y0))
            .flat_map(|y| (x0..=x1.max(x0)).map(move |x| (x, y)))
            .map(|(x, y)| value(rays.at(x, y)))
            .collect();
        for y in y0..y1 {
            for x in x0..x1 {
                let k = (y - y0) * cw + (x - x0);
                let c = [corner[k], corner[k + 1], corner[k + cw], corner[k + cw + 1]];
                let (coverage, mean) = if c.iter().all(|&v| v == c[0]) {
                    if c[0] < 0.0 {
                        continue;
                    }
                    (1.0, c[0])
                } else {
                    let (r00, r10, r01, r11) = (
                        rays.at(x, y),
                        rays.at(x + 1, y),
                        rays.at(x, y + 1),
                        rays.at(x + 1, y + 1),
                    );
                    // n x n samples on a sheared grid: n^2 distinct positions along both
                    // axes, so edges along the pixel grid are resolved to 1/n^2 px.
                    let n = s;
                    let nn = (n * n) as f64;
                    let (mut covered, mut sum) = (0usize, 0.0);
                    for j in 0..n {
                        for i in 0..n {
                            let fx = ((i * n + j) as f64 + 0.5) / nn;
                            let fy = ((j * n + i) as f64 + 0.5) / nn;
                            let r = (r00 * (1.0 - fx) + r10 * fx) * (1.0 - fy)
                                + (r01 * (1.0 - fx) + r11 * fx) * fy;
                            let v = value(r);
                            if v >= 0.0 {
                                covered += 1;
                                sum += v;
                            }
                        }
                    }
                    if covered == 0 {
                        continue;
                    }
                    (covered as f64 / nn, sum / covered as f64)
                };
                let a = &mut acc[y * w + x];
                *a = (f64::from(*a) * (1.0 - coverage) + mean * coverage) as f32;
            }
        }
    }
    finish(acc, w, h, opts, rng)
}

/// Adds the backdrop's texture to `acc`: standard normal levels at the nodes of a grid over
/// the world's directions (azimuth and elevation, spaced `texture_px` at the image's middle),
/// each a hash of its node so that the texture stays fixed to the world from frame to
/// frame, interpolated bilinearly at each pixel's middle ray and scaled by 1.5 `texture`
/// (bilinear interpolation leaves two thirds of the nodes' spread on average).
fn backdrop_texture(
    camera: &Camera,
    rays: &RayGrid,
    world_from_camera: &Isometry3<f64>,
    opts: &RenderOptions,
    acc: &mut [f32],
) -> Result<()> {
    if opts.texture_px.is_nan() || opts.texture_px < 0.5 {
        return Err(Error::geometry(
            "the texture's grain must be at least 0.5 px",
        ));
    }
    let step = opts.texture_px / (0.5 * (camera.fx + camera.fy));
    let scale = 1.5 * opts.texture;
    for y in 0..rays.height {
        for x in 0..rays.width {
            let r = (rays.at(x, y) + rays.at(x + 1, y + 1)) * 0.5;
            let d = world_from_camera.rotation * Vector3::new(r.x, r.y, 1.0);
            let (u, v) = (d.x.atan2(d.y) / step, d.z.atan2(d.x.hypot(d.y)) / step);
            let (i, j) = (u.floor(), v.floor());
            let (fu, fv) = (u - i, v - j);
            let (i, j) = (i as i64, j as i64);
            let level = (node_level(i, j) * (1.0 - fu) + node_level(i + 1, j) * fu) * (1.0 - fv)
                + (node_level(i, j + 1) * (1.0 - fu) + node_level(i + 1, j + 1) * fu) * fv;
            acc[y * rays.width + x] += (scale * level) as f32;
        }
    }
    Ok(())
}

/// A standard normal level for a grid node: Box-Muller on two uniforms from a SplitMix64
/// hash of the node.
fn node_level(i: i64, j: i64) -> f64 {
    let mix = |mut z: u64| {
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let h = mix((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ mix(j as u64));
    let unit = |z: u64| ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let (a, b) = (unit(h), unit(mix(h)));
    (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
}

/// The kernel of a straight motion blur of `length` px at `deg` from the x axis: the line
/// of uniform exposure, each of many points along it shared bilinearly among its four
/// nearest pixels.
fn motion_kernel(length: f64, deg: f64) -> (Vec<f32>, usize) {
    let r = (0.5 * length).ceil() as usize + 1;
    let side = 2 * r + 1;
    let mut k = vec![0.0f64; side * side];
    let (dx, dy) = (deg.to_radians().cos(), deg.to_radians().sin());
    let points = (length * 64.0).ceil().max(1.0) as usize;
    for i in 0..points {
        let t = length * ((i as f64 + 0.5) / points as f64 - 0.5);
        let (x, y) = (r as f64 + t * dx, r as f64 + t * dy);
        let (i0, j0) = (x.floor() as usize, y.floor() as usize);
        let (fx, fy) = (x - i0 as f64, y - j0 as f64);
        k[j0 * side + i0] += (1.0 - fx) * (1.0 - fy);
        k[j0 * side + i0 + 1] += fx * (1.0 - fy);
        k[(j0 + 1) * side + i0] += (1.0 - fx) * fy;
        k[(j0 + 1) * side + i0 + 1] += fx * fy;
    }
    let sum: f64 = k.iter().sum();
    (k.iter().map(|v| (v / sum) as f32).collect(), side)
}

/// The `w` x `h` image `acc` through an OpenCV filter (`what` names it in errors).
fn filtered(
    acc: &[f32],
    w: usize,
    h: usize,
    what: &str,
    filter: impl FnOnce(
        &opencv::boxed_ref::BoxedRef<opencv::core::Mat>,
        &mut opencv::core::Mat,
    ) -> opencv::Result<()>,
) -> Result<Vec<f32>> {
    use opencv::prelude::*;
    let src =
        opencv::core::Mat::new_rows_cols_with_data(h as i32, w as i32, acc).map_err(cv(what))?;
    let mut dst = opencv::core::Mat::default();
    filter(&src, &mut dst).map_err(cv(what))?;
    Ok(dst.data_typed::<f32>().map_err(cv(what))?.to_vec())
}

/// Blur, exposure, noise and quantisation of a rendered irradiance image.
fn finish(
    mut acc: Vec<f32>,
    w: usize,
    h: usize,
    opts: &RenderOptions,
    rng: &mut impl Rng,
) -> Result<Gray> {
    if opts.blur_px > 0.0 {
        acc = filtered(&acc, w, h, "blurring the image", |src, dst| {
            opencv::imgproc::gaussian_blur(
                src,
                dst,
                opencv::core::Size::new(0, 0),
                opts.blur_px,
                opts.blur_px,
                opencv::core::BORDER_REPLICATE,
            )
        })?;
    }
    if opts.motion_px > 0.0 {
        let what = "blurring the image by motion";
        let (kernel, side) = motion_kernel(opts.motion_px, opts.motion_deg);
        let k = opencv::core::Mat::new_rows_cols_with_data(side as i32, side as i32, &kernel)
            .map_err(cv(what))?;
        acc = filtered(&acc, w, h, what, |src, dst| {
            opencv::imgproc::filter_2d(
                src,
                dst,
                -1,
                &k,
                opencv::core::Point::new(-1, -1),
                0.0,
                opencv::core::BORDER_REPLICATE,
            )
        })?;
    }
    let noise = if opts.noise > 0.0 {
        Some(Normal::new(0.0, opts.noise).map_err(|e| Error::geometry(format!("noise: {e}")))?)
    } else {
        None
    };
    let data = acc
        .iter()
        .map(|&v| {
            let mut g = f64::from(v) * opts.exposure;
            if let Some(n) = &noise {
                g += n.sample(rng);
            }
            g.round().clamp(0.0, 255.0) as u8
        })
        .collect();
    Ok(Gray {
        width: w,
        height: h,
        data,
    })
}

/// The camera pose (camera -> world; camera x right, y down, z forward) at `eye` looking at
/// `target`, with the image's up direction as close to `up` as it can be.
pub fn look_at(eye: Point3<f64>, target: Point3<f64>, up: Vector3<f64>) -> Result<Isometry3<f64>> {
    let z = target - eye;
    let x = z.cross(&up);
    if z.norm() < 1e-12 || x.norm() < 1e-9 * z.norm() * up.norm() {
        return Err(Error::geometry(format!(
            "look-at: the viewing direction {z:?} is zero or parallel to up {up:?}"
        )));
    }
    let z = z.normalize();
    let x = x.normalize();
    let y = z.cross(&x);
    let r = nalgebra::Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Ok(Isometry3::from_parts(
        nalgebra::Translation3::from(eye.coords),
        nalgebra::UnitQuaternion::from_rotation_matrix(&r),
    ))
}

/// The paper-like camera of the accuracy figures: 1280 x 1024 px, f = 2083 px, principal
/// point at the centre, mild barrel distortion.
pub fn paper_camera() -> Camera {
    Camera {
        size: Some((1280, 1024)),
        fx: 2083.0,
        fy: 2083.0,
        cx: 639.5,
        cy: 511.5,
        dist: [-0.08, 0.12, 0.0004, -0.0003, 0.0, 0.0, 0.0, 0.0],
        n_dist: 5,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::marker_map::{MapMarker, MarkerMap};
    use rand::SeedableRng;

    #[test]
    fn marker_lands_where_the_camera_projects_it() {
        let cam = Camera::pinhole(320, 240, 300.0, 300.0, 160.0, 120.0);
        let dict = Dictionary::load("ARUCO_MIP_36H12").unwrap();
        let mut map = MarkerMap::new("ARUCO_MIP_36H12", 0.2);
        // Marker facing the camera (its z towards -z of the camera) 1 m ahead.
        let pose = Isometry3::new(
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(std::f64::consts::PI, 0.0, 0.0),
        );
        map.markers.push(MapMarker::at_pose(5, 0.2, &pose));
        let scene = Scene::from_map(&map, dict, 1.0).unwrap();
        let opts = RenderOptions {
            blur_px: 0.0,
            noise: 0.0,
            ..Default::default()
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let img = render(
            &cam,
            &RayGrid::new(&cam).unwrap(),
            &scene,
            &Isometry3::identity(),
            &opts,
            &mut rng,
        )
        .unwrap();
        // The marker spans 60 px around the centre: black border just inside its edge,
        // white card just outside, background far away.
        assert_eq!(img.at(160 - 28, 120), 25);
        assert_eq!(img.at(160 - 33, 120), 220);
        assert_eq!(img.at(10, 10), 110);
        // An edge pixel half covered is half grey.
        assert_eq!(img.at(130, 120), ((25.0 + 220.0) / 2.0_f64).round() as u8);
    }
}
