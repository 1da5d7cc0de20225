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
    let mut img = vec![look.background; w * h];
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
                            None => sum += look.background,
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
