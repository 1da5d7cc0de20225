//! Camera pose from weighted 3D-2D point pairs in ideal (undistorted) pixels: OpenCV's
//! SQPnP (IPPE for the four corners of a single marker) for the start, then
//! Levenberg–Marquardt on the weighted squared reprojection errors.

use crate::cv;
use nalgebra::{
    Isometry3, Matrix6, Point2, Point3, Translation3, UnitQuaternion, Vector3, Vector6,
};
use opencv::core::{Mat, Point2d, Point3d, Vector};
use opencv::prelude::*;
use tarantula::error::{Error, Result};

/// A pinhole camera without distortion (ideal pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pinhole {
    /// Focal lengths, px.
    pub fx: f64,
    /// Focal length along y, px.
    pub fy: f64,
    /// Principal point, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
}

impl Pinhole {
    /// A camera's matrix alone: where its ideal pixels are.
    pub fn of(camera: &super::model::Camera) -> Pinhole {
        Pinhole {
            fx: camera.fx,
            fy: camera.fy,
            cx: camera.cx,
            cy: camera.cy,
        }
    }

    /// Pixel of a point in camera coordinates (no check of its depth).
    #[inline]
    pub fn project(&self, p: &Point3<f64>) -> Point2<f64> {
        Point2::new(self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy)
    }
}

/// One point pair: a map point, where it is seen (ideal px), and its weight (1 / variance
/// relative to the others).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// The point in the map frame.
    pub world: Point3<f64>,
    /// Where it is seen, ideal px.
    pub pixel: Point2<f64>,
    /// Its weight.
    pub weight: f64,
}

/// camera_from_world minimising the weighted squared reprojection errors of `pairs` (at least
/// four; a single planar quadrilateral starts from IPPE).
pub fn solve(camera: &Pinhole, pairs: &[Pair]) -> Result<Isometry3<f64>> {
    if pairs.len() < 4 {
        return Err(Error::geometry(format!(
            "PnP: {} point pairs, at least 4 needed",
            pairs.len()
        )));
    }
    let start = start(camera, pairs)?;
    Ok(refine(camera, pairs, start))
}

/// The unweighted start from OpenCV.
fn start(camera: &Pinhole, pairs: &[Pair]) -> Result<Isometry3<f64>> {
    let what = "solving the camera pose";
    let object: Vector<Point3d> = pairs
        .iter()
        .map(|p| Point3d::new(p.world.x, p.world.y, p.world.z))
        .collect();
    let image: Vector<Point2d> = pairs
        .iter()
        .map(|p| Point2d::new(p.pixel.x, p.pixel.y))
        .collect();
    let k = Mat::from_slice_2d(&[
        [camera.fx, 0.0, camera.cx],
        [0.0, camera.fy, camera.cy],
        [0.0, 0.0, 1.0],
    ])
    .map_err(cv(what))?;
    let (mut rvec, mut tvec) = (Mat::default(), Mat::default());
    let method = if pairs.len() == 4 {
        opencv::calib3d::SOLVEPNP_IPPE
    } else {
        opencv::calib3d::SOLVEPNP_SQPNP
    };
    let ok = opencv::calib3d::solve_pnp(
        &object,
        &image,
        &k,
        &Mat::default(),
        &mut rvec,
        &mut tvec,
        false,
        method,
    )
    .map_err(cv(what))?;
    if !ok {
        return Err(Error::geometry("PnP found no solution"));
    }
    let (r, t) = (vec3(&rvec)?, vec3(&tvec)?);
    Ok(Isometry3::from_parts(
        Translation3::from(t),
        UnitQuaternion::from_scaled_axis(r),
    ))
}

fn vec3(m: &Mat) -> Result<Vector3<f64>> {
    match m.data_typed::<f64>().map_err(cv("pose vector"))? {
        [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
        _ => Err(Error::geometry("PnP returned a malformed pose vector")),
    }
}

/// Weighted squared reprojection error at a pose.
fn cost(camera: &Pinhole, pairs: &[Pair], camera_from_world: &Isometry3<f64>) -> f64 {
    pairs
        .iter()
        .map(|p| {
            let q = camera_from_world * p.world;
            if q.z <= 0.0 {
                return f64::INFINITY;
            }
            p.weight * (camera.project(&q) - p.pixel).norm_squared()
        })
        .sum()
}

/// Levenberg–Marquardt from `pose` (perturbations applied on the left: rotation, then
/// translation), until the step or the relative decrease is negligible.
fn refine(camera: &Pinhole, pairs: &[Pair], mut pose: Isometry3<f64>) -> Isometry3<f64> {
    let mut current = cost(camera, pairs, &pose);
    let mut lambda = 1e-3;
    for _ in 0..50 {
        let mut h = Matrix6::<f64>::zeros();
        let mut g = Vector6::<f64>::zeros();
        for p in pairs {
            let q = pose * p.world;
            let (x, y, z) = (q.x, q.y, q.z);
            let r = camera.project(&q) - p.pixel;
            // d(u, v)/d(q), then d(q)/d(omega) = -[q]x, d(q)/d(v) = I.
            let du = Vector3::new(camera.fx / z, 0.0, -camera.fx * x / (z * z));
            let dv = Vector3::new(0.0, camera.fy / z, -camera.fy * y / (z * z));
            for (d, res) in [(du, r.x), (dv, r.y)] {
                let jw = q.coords.cross(&d); // d . (omega x q) = omega . (q x d)
                let j = Vector6::new(jw.x, jw.y, jw.z, d.x, d.y, d.z);
                h += j * j.transpose() * p.weight;
                g += j * (res * p.weight);
            }
        }
        let mut improved = false;
        while lambda < 1e12 {
            let mut a = h;
            for i in 0..6 {
                a[(i, i)] += lambda * h[(i, i)].max(1e-12);
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&-g)) else {
                lambda *= 10.0;
                continue;
            };
            let rot = UnitQuaternion::from_scaled_axis(Vector3::new(step[0], step[1], step[2]));
            let next = Isometry3::from_parts(
                Translation3::from(
                    rot * pose.translation.vector + Vector3::new(step[3], step[4], step[5]),
                ),
                rot * pose.rotation,
            );
            let c = cost(camera, pairs, &next);
            if c <= current {
                let small = step.norm() < 1e-12 || current - c <= 1e-15 * current;
                pose = next;
                current = c;
                lambda = (lambda * 0.1).max(1e-9);
                improved = !small;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    pose
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_the_pose_and_weights_pull_toward_trusted_points() {
        let cam = Pinhole {
            fx: 1000.0,
            fy: 1000.0,
            cx: 640.0,
            cy: 512.0,
        };
        let truth = Isometry3::new(Vector3::new(0.1, -0.2, 3.0), Vector3::new(0.2, -0.1, 0.05));
        let world: Vec<Point3<f64>> = (0..12)
            .map(|i| {
                Point3::new(
                    (i % 4) as f64 * 0.2 - 0.3,
                    (i / 4) as f64 * 0.2,
                    (i % 3) as f64 * 0.1,
                )
            })
            .collect();
        let mut pairs: Vec<Pair> = world
            .iter()
            .map(|w| Pair {
                world: *w,
                pixel: cam.project(&(truth * w)),
                weight: 1.0,
            })
            .collect();
        let est = solve(&cam, &pairs).unwrap();
        assert!((est.translation.vector - truth.translation.vector).norm() < 1e-9);
        assert!(est.rotation.angle_to(&truth.rotation) < 1e-10);
        // One point 5 px off: with weight 1 it moves the pose; with weight 1e-6 hardly.
        pairs[3].pixel.x += 5.0;
        let heavy = solve(&cam, &pairs).unwrap();
        pairs[3].weight = 1e-6;
        let light = solve(&cam, &pairs).unwrap();
        let err = |p: &Isometry3<f64>| (p.translation.vector - truth.translation.vector).norm();
        assert!(err(&heavy) > 1e-4, "{}", err(&heavy));
        assert!(
            err(&light) < 1e-3 * err(&heavy),
            "{} vs {}",
            err(&light),
            err(&heavy)
        );
    }
}
