//! A synthetic marker-map scene: 20 markers of 99.2 mm on three boards, and camera views at
//! 1-2.5 m that each see several markers. Shared by the map tests and the accuracy report.
#![allow(dead_code)]

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector2, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use tarantula_vision::map::builder::Observation;
use tarantula_vision::map::marker_map::local_corners as marker_corners;

/// Marker side (m), the paper's.
pub const SIZE: f64 = 0.0992;
/// Image size (px) and focal length (px) of the simulated camera.
pub const WIDTH: f64 = 1280.0;
pub const HEIGHT: f64 = 1024.0;
pub const FOCAL: f64 = 1000.0;

/// Marker frame -> world for the 20 markers: a 4 x 2 board on the wall (z = 0), a 3 x 2
/// board turned 50 deg about the vertical on its right, and a 3 x 2 board tilted 60 deg
/// toward the camera below it. Marker z axes point out of the boards, toward the cameras.
pub fn three_boards() -> Vec<(u32, Isometry3<f64>)> {
    let grid = |cols: usize, rows: usize, board: Isometry3<f64>, first: u32| {
        let mut out = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                let x = (c as f64 - (cols - 1) as f64 / 2.0) * 0.2;
                let y = (r as f64 - (rows - 1) as f64 / 2.0) * 0.2;
                let id = first + (r * cols + c) as u32;
                out.push((id, board * Isometry3::translation(x, y, 0.0)));
            }
        }
        out
    };
    let wall = Isometry3::identity();
    let right = Isometry3::from_parts(
        Translation3::new(0.75, 0.0, 0.25),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -50f64.to_radians()),
    );
    let low = Isometry3::from_parts(
        Translation3::new(0.0, 0.45, 0.2),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 60f64.to_radians()),
    );
    let mut m = grid(4, 2, wall, 3);
    m.extend(grid(3, 2, right, 17));
    m.extend(grid(3, 2, low, 40));
    m
}

/// Camera -> world for `n` views: positions 1-2.5 m in front of a point of the scene, looking
/// at it, rolled at random; only views that see at least 4 markers are kept.
pub fn views(markers: &[(u32, Isometry3<f64>)], n: usize, seed: u64) -> Vec<Isometry3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let target = Point3::new(
            rng.random_range(-0.3..0.9),
            rng.random_range(-0.2..0.5),
            rng.random_range(0.0..0.2),
        );
        let dist = rng.random_range(1.0..2.5);
        let az = rng.random_range(-0.6..0.4f64);
        let el = rng.random_range(-0.5..0.3f64);
        let eye = target + Vector3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos()) * dist;
        // Camera z toward the target, image y roughly along world +y (down in the image).
        let z = (target - eye).normalize();
        let roll = rng.random_range(-0.5..0.5f64);
        let up =
            UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(z), roll) * Vector3::y();
        let x = up.cross(&z).normalize();
        let y = z.cross(&x);
        let r =
            nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, z]));
        let cam = Isometry3::from_parts(
            Translation3::from(eye.coords),
            UnitQuaternion::from_rotation_matrix(&r),
        );
        if project(markers, &cam).len() >= 4 {
            out.push(cam);
        }
    }
    out
}

/// Pixel corners of the markers a camera (camera -> world) sees fully, facing it.
pub fn project(
    markers: &[(u32, Isometry3<f64>)],
    cam: &Isometry3<f64>,
) -> Vec<(u32, [Vector2<f64>; 4])> {
    let world_to_cam = cam.inverse();
    markers
        .iter()
        .filter_map(|(id, m)| {
            let to_cam = world_to_cam * m;
            // Facing the camera by less than 75 deg.
            let normal = to_cam.rotation * Vector3::z();
            let centre = to_cam.translation.vector;
            if normal.dot(&-centre.normalize()) < 15f64.to_radians().sin() {
                return None;
            }
            let mut px = [Vector2::zeros(); 4];
            for (k, c) in marker_corners(SIZE).iter().enumerate() {
                let x = to_cam * c;
                if x.z <= 0.1 {
                    return None;
                }
                let p = Vector2::new(
                    FOCAL * x.x / x.z + WIDTH / 2.0,
                    FOCAL * x.y / x.z + HEIGHT / 2.0,
                );
                if p.x < 10.0 || p.y < 10.0 || p.x > WIDTH - 10.0 || p.y > HEIGHT - 10.0 {
                    return None;
                }
                px[k] = p;
            }
            Some((*id, px))
        })
        .collect()
}

/// Normalised observations of every view with Gaussian pixel noise `sigma_px`.
pub fn observe(
    markers: &[(u32, Isometry3<f64>)],
    cams: &[Isometry3<f64>],
    sigma_px: f64,
    seed: u64,
) -> Vec<Observation> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma_px.max(1e-300)).unwrap();
    let mut out = Vec::new();
    for (view, cam) in cams.iter().enumerate() {
        for (id, px) in project(markers, cam) {
            let corners = px.map(|p| {
                let n = if sigma_px > 0.0 {
                    Vector2::new(noise.sample(&mut rng), noise.sample(&mut rng))
                } else {
                    Vector2::zeros()
                };
                Vector2::new(
                    (p.x + n.x - WIDTH / 2.0) / FOCAL,
                    (p.y + n.y - HEIGHT / 2.0) / FOCAL,
                )
            });
            out.push(Observation { view, id, corners });
        }
    }
    out
}

/// RMS distance (m) of every mapped corner from the truth, with the truth expressed in the
/// origin marker's frame; and the ids missing from the map.
pub fn corner_rms(
    truth: &[(u32, Isometry3<f64>)],
    map: &tarantula_vision::map::builder::MarkerMap,
) -> (f64, Vec<u32>) {
    let origin = truth.iter().find(|(id, _)| *id == map.origin).unwrap().1;
    let to_origin = origin.inverse();
    let mut sum = 0.0;
    let mut n = 0;
    let mut missing = Vec::new();
    for (id, pose) in truth {
        let Some(m) = map.markers.iter().find(|m| m.id == *id) else {
            missing.push(*id);
            continue;
        };
        for (c, got) in marker_corners(SIZE).iter().zip(&m.corners) {
            let want = to_origin * (pose * c);
            sum += (want - got).norm_squared();
            n += 1;
        }
    }
    ((sum / n.max(1) as f64).sqrt(), missing)
}

/// RMS distance (m) of the mapped corners from the truth after the best rigid alignment of
/// the whole map onto it (Kabsch): the map's shape error, free of the origin's own error.
pub fn aligned_rms(
    truth: &[(u32, Isometry3<f64>)],
    map: &tarantula_vision::map::builder::MarkerMap,
) -> f64 {
    let mut pairs = Vec::new();
    for (id, pose) in truth {
        if let Some(m) = map.markers.iter().find(|m| m.id == *id) {
            for (c, got) in marker_corners(SIZE).iter().zip(&m.corners) {
                pairs.push(((pose * c).coords, got.coords));
            }
        }
    }
    let n = pairs.len() as f64;
    let ct = pairs.iter().map(|p| p.0).sum::<Vector3<f64>>() / n;
    let cm = pairs.iter().map(|p| p.1).sum::<Vector3<f64>>() / n;
    let h = pairs
        .iter()
        .map(|(t, m)| (m - cm) * (t - ct).transpose())
        .sum::<nalgebra::Matrix3<f64>>();
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let mut d = nalgebra::Matrix3::identity();
    d[(2, 2)] = (vt.transpose() * u.transpose()).determinant().signum();
    let r = vt.transpose() * d * u.transpose();
    let sum: f64 = pairs
        .iter()
        .map(|(t, m)| (r * (m - cm) + ct - t).norm_squared())
        .sum();
    (sum / n).sqrt()
}
