//! A second, independent image formation for the tracking bounds: each marker's image is
//! built from the dictionary's bit strings (read here from the YAML, not through the
//! library), every pixel of its card is sampled S x S times through the inverse of the
//! marker plane's homography (a pinhole camera), the samples are box-filtered down, then a
//! Gaussian blur (separable, here) and Gaussian noise are applied. Shares no code with
//! `render.rs`.
#![allow(dead_code)]

use nalgebra::{Isometry3, Matrix3, Point2, Point3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use tarantula_vision::image::Gray;

/// A pinhole camera (no distortion).
#[derive(Debug, Clone, Copy)]
pub struct Pinhole {
    pub width: usize,
    pub height: usize,
    pub f: f64,
    pub cx: f64,
    pub cy: f64,
}

/// The paper-like camera without distortion: 1280 x 1024, f = 2083 px.
pub const PAPER: Pinhole = Pinhole {
    width: 1280,
    height: 1024,
    f: 2083.0,
    cx: 639.5,
    cy: 511.5,
};

/// A marker to draw: id, side (m), pose (marker frame -> world; x right, y up, z out of the
/// face).
#[derive(Debug, Clone)]
pub struct Marker {
    pub id: u32,
    pub size: f64,
    pub pose: Isometry3<f64>,
}

/// Image formation settings.
#[derive(Debug, Clone, Copy)]
pub struct Look {
    pub white: f64,
    pub black: f64,
    pub background: f64,
    /// White card around the marker, in cells.
    pub margin_cells: f64,
    /// Samples per pixel side.
    pub supersample: usize,
    pub blur_px: f64,
    pub noise: f64,
    pub seed: u64,
    /// Standard deviation of a texture on the wall the markers hang on (the plane of the
    /// first marker), grey levels about `background` (0: uniform).
    pub texture: f64,
    /// The texture's grain on the wall, m.
    pub texture_m: f64,
    /// Length of a straight motion blur, px (0: none), and its direction (deg from x to y).
    pub motion_px: f64,
    pub motion_deg: f64,
}

impl Default for Look {
    fn default() -> Self {
        Look {
            white: 220.0,
            black: 25.0,
            background: 110.0,
            margin_cells: 1.0,
            supersample: 8,
            blur_px: 0.8,
            noise: 2.0,
            seed: 1,
            texture: 0.0,
            texture_m: 0.004,
            motion_px: 0.0,
            motion_deg: 0.0,
        }
    }
}

/// The bit strings of ARUCO_MIP_36H12 (row-major, 1 = white), from the data file.
pub fn mip_36h12_bits() -> Vec<Vec<bool>> {
    let text = std::fs::read_to_string("data/aruco_mip_36h12.yml").unwrap();
    let mut codes = Vec::new();
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("marker_") {
            let (_, bits) = rest.split_once(": ").unwrap();
            codes.push(bits.trim_matches('"').chars().map(|c| c == '1').collect());
        }
    }
    codes
}

/// Renders the markers seen from `world_from_camera` (camera x right, y down, z forward).
pub fn render(
    cam: &Pinhole,
    codes: &[Vec<bool>],
    markers: &[Marker],
    world_from_camera: &Isometry3<f64>,
    look: &Look,
) -> Gray {
    let (w, h) = (cam.width, cam.height);
    let k = Matrix3::new(cam.f, 0.0, cam.cx, 0.0, cam.f, cam.cy, 0.0, 0.0, 1.0);
    let camera_from_world = world_from_camera.inverse();
    // Each card: its pixel -> plane map (inverse homography), half-extent, depth, bbox.
    struct Card<'a> {
        inv: Matrix3<f64>,
        half_marker: f64,
        half_card: f64,
        bits: &'a [bool],
        n: usize,
        depth: f64,
        bbox: (usize, usize, usize, usize),
    }
    let mut cards: Vec<Card> = Vec::new();
    for m in markers {
        let cm = camera_from_world * m.pose;
        let r = cm.rotation.to_rotation_matrix();
        let t = cm.translation.vector;
        let normal = r * Vector3::z();
        if normal.dot(&t) >= 0.0 {
            continue; // seen from behind
        }
        let hom = k * Matrix3::from_columns(&[r * Vector3::x(), r * Vector3::y(), t]);
        let Some(inv) = hom.try_inverse() else {
            continue;
        };
        let bits = &codes[m.id as usize];
        let n = (bits.len() as f64).sqrt().round() as usize;
        let cell = m.size / (n + 2) as f64;
        let half_card = m.size / 2.0 + look.margin_cells * cell;
        let mut bb = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        let mut visible = true;
        for (u, v) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = hom * Vector3::new(u * half_card, v * half_card, 1.0);
            if p.z <= 0.0 {
                visible = false;
                break;
            }
            let q = Point2::new(p.x / p.z, p.y / p.z);
            bb = (bb.0.min(q.x), bb.1.min(q.y), bb.2.max(q.x), bb.3.max(q.y));
        }
        if !visible || bb.2 < -1.0 || bb.3 < -1.0 || bb.0 > w as f64 || bb.1 > h as f64 {
            continue;
        }
        let clampx = |v: f64| (v.max(0.0) as usize).min(w);
        let clampy = |v: f64| (v.max(0.0) as usize).min(h);
        cards.push(Card {
            inv,
            half_marker: m.size / 2.0,
            half_card,
            bits,
            n,
            depth: t.norm(),
            bbox: (
                clampx(bb.0 - 1.0),
                clampy(bb.1 - 1.0),
                clampx(bb.2 + 2.0),
                clampy(bb.3 + 2.0),
            ),
        });
    }
    cards.sort_by(|a, b| a.depth.total_cmp(&b.depth)); // nearest first
    // Grey level of a card at a pixel position, None off the card.
    let level = |c: &Card, x: f64, y: f64| -> Option<f64> {
        let p = c.inv * Vector3::new(x, y, 1.0);
        if p.z <= 0.0 {
            return None;
        }
        let (u, v) = (p.x / p.z, p.y / p.z);
        if u.abs() > c.half_card || v.abs() > c.half_card {
            return None;
        }
        if u.abs() >= c.half_marker || v.abs() >= c.half_marker {
            return Some(look.white);
        }
        let cells = c.n + 2;
        let cell = 2.0 * c.half_marker / cells as f64;
        let col = (((u + c.half_marker) / cell) as usize).min(cells - 1);
        let row = (((c.half_marker - v) / cell) as usize).min(cells - 1);
        let white =
            row >= 1 && col >= 1 && row <= c.n && col <= c.n && c.bits[(row - 1) * c.n + (col - 1)];
        Some(if white { look.white } else { look.black })
    };
    let wall = Wall::new(
        look,
        markers.first().map(|m| {
            let cm = camera_from_world * m.pose;
            let r = cm.rotation.to_rotation_matrix();
            k * Matrix3::from_columns(&[r * Vector3::x(), r * Vector3::y(), cm.translation.vector])
        }),
    );
    let background = |x: f64, y: f64| wall.level(x, y);
    // What lies behind the cards: the wall, 3 x 3 samples per pixel.
    let mut img: Vec<f64> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f64, (i / w) as f64);
            let mut sum = 0.0;
            for j in 0..3 {
                for i in 0..3 {
                    sum += background(x + (i as f64 - 1.0) / 3.0, y + (j as f64 - 1.0) / 3.0);
                }
            }
            sum / 9.0
        })
        .collect();
    let s = look.supersample.max(1);
    for (ci, c) in cards.iter().enumerate() {
        let (x0, y0, x1, y1) = c.bbox;
        for y in y0..y1 {
            for x in x0..x1 {
                // Already drawn by a nearer card's pass? Each pass redraws its bbox fully,
                // nearer cards taking precedence sample by sample.
                let mut sum = 0.0;
                let mut hit = false;
                for j in 0..s {
                    for i in 0..s {
                        let px = x as f64 - 0.5 + (i as f64 + 0.5) / s as f64;
                        let py = y as f64 - 0.5 + (j as f64 + 0.5) / s as f64;
                        let v = cards[..=ci]
                            .iter()
                            .filter(|o| {
                                let (a, b, c2, d) = o.bbox;
                                x >= a && x < c2 && y >= b && y < d
                            })
                            .find_map(|o| level(o, px, py));
                        match v {
                            Some(v) => {
                                hit = true;
                                sum += v;
                            }
                            None => sum += background(px, py),
                        }
                    }
                }
                if hit {
                    img[y * w + x] = sum / (s * s) as f64;
                }
            }
        }
    }
    if look.blur_px > 0.0 {
        img = gaussian_blur(&img, w, h, look.blur_px);
    }
    if look.motion_px > 0.0 {
        img = motion_blur(&img, w, h, look.motion_px, look.motion_deg);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(look.seed);
    let noise = Normal::new(0.0, look.noise.max(1e-12)).unwrap();
    let data = img
        .iter()
        .map(|&v| {
            let g = if look.noise > 0.0 {
                v + noise.sample(&mut rng)
            } else {
                v
            };
            g.round().clamp(0.0, 255.0) as u8
        })
        .collect();
    Gray {
        width: w,
        height: h,
        data,
    }
}

/// The wall behind the cards: a grey level about `background` with a texture of standard
/// normal levels on a square grid of `texture_m` on the wall's plane (a table of 1024 x 1024
/// drawn from the seed, repeating), interpolated with smoothstep weights and scaled to a
/// standard deviation of `texture`.
struct Wall {
    background: f64,
    /// Pixel -> wall plane (inverse homography), none without a texture.
    inv: Option<Matrix3<f64>>,
    grain: f64,
    scale: f64,
    table: Vec<f64>,
}

const WALL_TABLE: usize = 1024;

impl Wall {
    fn new(look: &Look, homography: Option<Matrix3<f64>>) -> Wall {
        let inv = homography
            .filter(|_| look.texture > 0.0)
            .and_then(|h| h.try_inverse());
        let mut rng = ChaCha8Rng::seed_from_u64(0x005E_ED0F_3A11);
        let normal = Normal::new(0.0, 1.0).unwrap();
        let table = match inv {
            Some(_) => (0..WALL_TABLE * WALL_TABLE)
                .map(|_| normal.sample(&mut rng))
                .collect(),
            None => Vec::new(),
        };
        // The spread that smoothstep interpolation keeps: on each axis the mean over a cell
        // of the squared weights (the variance's factor), on both its square (the variance),
        // so the standard deviation's factor is the one-axis mean.
        let n = 4096;
        let kept = (0..n)
            .map(|i| {
                let f = (i as f64 + 0.5) / n as f64;
                let s = f * f * (3.0 - 2.0 * f);
                (1.0 - s).powi(2) + s * s
            })
            .sum::<f64>()
            / n as f64;
        Wall {
            background: look.background,
            inv,
            grain: look.texture_m,
            scale: look.texture / kept,
            table,
        }
    }

    fn level(&self, x: f64, y: f64) -> f64 {
        let Some(inv) = self.inv else {
            return self.background;
        };
        let p = inv * Vector3::new(x, y, 1.0);
        if p.z <= 0.0 {
            return self.background;
        }
        let (u, v) = (p.x / p.z / self.grain, p.y / p.z / self.grain);
        let (i, j) = (u.floor(), v.floor());
        let smooth = |f: f64| f * f * (3.0 - 2.0 * f);
        let (fu, fv) = (smooth(u - i), smooth(v - j));
        let at = |a: f64, b: f64| {
            let m = WALL_TABLE as i64;
            let (a, b) = ((a as i64).rem_euclid(m), (b as i64).rem_euclid(m));
            self.table[(b * m + a) as usize]
        };
        let t = (at(i, j) * (1.0 - fu) + at(i + 1.0, j) * fu) * (1.0 - fv)
            + (at(i, j + 1.0) * (1.0 - fu) + at(i + 1.0, j + 1.0) * fu) * fv;
        self.background + t * self.scale
    }
}

/// A straight motion blur: the mean of the image shifted to 8 points per px along a line of
/// `length` px at `deg`, each shift interpolated bilinearly (edges replicated).
fn motion_blur(img: &[f64], w: usize, h: usize, length: f64, deg: f64) -> Vec<f64> {
    let (dx, dy) = (deg.to_radians().cos(), deg.to_radians().sin());
    let n = (length * 8.0).ceil().max(1.0) as usize;
    let at = |x: isize, y: isize| {
        img[(y.clamp(0, h as isize - 1) as usize) * w + x.clamp(0, w as isize - 1) as usize]
    };
    let mut out = vec![0.0; w * h];
    for k in 0..n {
        let t = length * ((k as f64 + 0.5) / n as f64 - 0.5);
        let (sx, sy) = (t * dx, t * dy);
        let (ix, iy) = (sx.floor(), sy.floor());
        let (fx, fy) = (sx - ix, sy - iy);
        let (ix, iy) = (ix as isize, iy as isize);
        for y in 0..h as isize {
            for x in 0..w as isize {
                let v = (at(x + ix, y + iy) * (1.0 - fx) + at(x + ix + 1, y + iy) * fx)
                    * (1.0 - fy)
                    + (at(x + ix, y + iy + 1) * (1.0 - fx) + at(x + ix + 1, y + iy + 1) * fx) * fy;
                out[(y as usize) * w + x as usize] += v / n as f64;
            }
        }
    }
    out
}

/// Separable Gaussian blur (kernel to 4 sigma, edges replicated).
fn gaussian_blur(img: &[f64], w: usize, h: usize, sigma: f64) -> Vec<f64> {
    let r = (4.0 * sigma).ceil() as isize;
    let mut k: Vec<f64> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let sum: f64 = k.iter().sum();
    k.iter_mut().for_each(|v| *v /= sum);
    let pass = |src: &[f64], horizontal: bool| -> Vec<f64> {
        let mut out = vec![0.0; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut acc = 0.0;
                for (i, kv) in k.iter().enumerate() {
                    let d = i as isize - r;
                    let (xx, yy) = if horizontal {
                        ((x as isize + d).clamp(0, w as isize - 1) as usize, y)
                    } else {
                        (x, (y as isize + d).clamp(0, h as isize - 1) as usize)
                    };
                    acc += kv * src[yy * w + xx];
                }
                out[y * w + x] = acc;
            }
        }
        out
    };
    let tmp = pass(img, true);
    pass(&tmp, false)
}

/// The pose (camera -> world) at `eye` looking at `target` with image up near `up`.
pub fn look_at(eye: Point3<f64>, target: Point3<f64>, up: Vector3<f64>) -> Isometry3<f64> {
    let z = (target - eye).normalize();
    let x = z.cross(&up).normalize();
    let y = z.cross(&x);
    let r = nalgebra::Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Isometry3::from_parts(
        nalgebra::Translation3::from(eye.coords),
        nalgebra::UnitQuaternion::from_rotation_matrix(&r),
    )
}
