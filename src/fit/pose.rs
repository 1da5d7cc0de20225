//! Joint axes from poses: positions and orientations fitted together.
//!
//! A marker on a revolute joint's link turns about the joint axis u: its orientations are
//! R_k = Rot(u, q_k) R_0, so the axis seen from the marker, v = R_k^T u, is the same in every
//! sample. The fit minimises, with one weight per kind of measurement,
//! sum |circle residual of p_k|^2 / sigma_p^2 + sum |R_k v - u|^2 / sigma_r^2
//! over the circle (centre, normal u, radius) and v, where a rotation error delta of R_k
//! moves R_k v by delta x u (two components of variance sigma_r^2 each). Both sigmas are
//! estimated from their own residuals and the weighted fit repeated until they settle: the
//! maximum-likelihood fit under isotropic Gaussian noise on positions and on orientations.

use super::compressed::{Compressed, NormalEquations, accumulate, unpack};
use super::{Circle, CircleFit, CircleProblem, any_perpendicular};
use crate::error::{Error, Result};
use levenberg_marquardt::LevenbergMarquardt;
use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};
use rayon::prelude::*;

type Vector8 = SVector<f64, 8>;
type Matrix8 = SMatrix<f64, 8, 8>;

/// Rounds of re-estimating the two noise levels.
const ROUNDS: usize = 8;

/// A circle fitted to positions and orientations, with the orientation noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseCircleFit {
    /// The circle, its position noise and the covariance of (centre, normal tilt, radius).
    pub circle: CircleFit,
    /// Orientation noise per axis estimated from the residuals (rad).
    pub rotation_noise: f64,
}

/// The joint problem: the circle's six parameters, then the tilt (2) of v about a reference.
struct PoseProblem<'a> {
    circle: CircleProblem<'a>,
    rotations: &'a [Matrix3<f64>],
    v0: Vector3<f64>,
    s1: Vector3<f64>,
    s2: Vector3<f64>,
    b: [f64; 2],
    /// 1 / sigma of the positions and of the orientations.
    weights: [f64; 2],
}

impl<'a> PoseProblem<'a> {
    fn new(
        points: &'a [Vector3<f64>],
        rotations: &'a [Matrix3<f64>],
        c: &Circle,
        v: &Vector3<f64>,
        weights: [f64; 2],
    ) -> Self {
        let s1 = any_perpendicular(v);
        PoseProblem {
            circle: CircleProblem::new(points, c),
            rotations,
            v0: *v,
            s1,
            s2: v.cross(&s1),
            b: [0.0; 2],
            weights,
        }
    }

    fn v(&self) -> Vector3<f64> {
        (self.v0 + self.b[0] * self.s1 + self.b[1] * self.s2).normalize()
    }

    fn v_derivatives(&self, v: &Vector3<f64>) -> [Vector3<f64>; 2] {
        let m = self.v0 + self.b[0] * self.s1 + self.b[1] * self.s2;
        let p = Matrix3::identity() - v * v.transpose();
        [p * self.s1 / m.norm(), p * self.s2 / m.norm()]
    }

    /// Unweighted residual sums of squares of the positions and of the orientations.
    fn sums(&self) -> [f64; 2] {
        let c = self.circle.circle();
        let v = self.v();
        let pos: f64 = self
            .circle
            .points
            .par_iter()
            .map(|p| {
                let (r, h) = c.residuals(p);
                r * r + h * h
            })
            .sum();
        let rot: f64 = self
            .rotations
            .par_iter()
            .map(|r| (r * v - c.normal).norm_squared())
            .sum();
        [pos, rot]
    }
}

impl NormalEquations<8> for PoseProblem<'_> {
    fn params(&self) -> Vector8 {
        let x = self.circle.params();
        Vector8::from_fn(|i, _| match i {
            0..6 => x[i],
            _ => self.b[i - 6],
        })
    }

    fn set_params(&mut self, x: &Vector8) {
        self.circle.set_params(&x.fixed_rows::<6>(0).into_owned());
        self.b = [x[6], x[7]];
    }

    fn normal_equations(&self) -> (Matrix8, Vector8, f64) {
        let c = self.circle.circle();
        let dn = self.circle.normal_derivatives(&c);
        let v = self.v();
        let dv = self.v_derivatives(&v);
        let [wp, wr] = self.weights;
        let chunk = 4096;
        let m = self
            .circle
            .points
            .par_chunks(chunk)
            .zip(self.rotations.par_chunks(chunk))
            .map(|(points, rotations)| {
                let mut m = [0.0; 45];
                for p in points {
                    for (r, g) in self.circle.rows(&c, &dn, p) {
                        let mut w = [0.0; 9];
                        for k in 0..6 {
                            w[k] = wp * g[k];
                        }
                        w[8] = wp * r;
                        accumulate(&mut m, &w);
                    }
                }
                for rk in rotations {
                    let e = rk * v - c.normal;
                    let (g1, g2) = (rk * dv[0], rk * dv[1]);
                    for i in 0..3 {
                        let w = [
                            0.0,
                            0.0,
                            0.0,
                            -wr * dn[0][i],
                            -wr * dn[1][i],
                            0.0,
                            wr * g1[i],
                            wr * g2[i],
                            wr * e[i],
                        ];
                        accumulate(&mut m, &w);
                    }
                }
                m
            })
            .reduce(|| [0.0; 45], |a, b| std::array::from_fn(|i| a[i] + b[i]));
        unpack(&m)
    }
}

/// Refines `start`, a circle fitted to `points`, with the orientations of the same samples.
pub fn fit(
    points: &[Vector3<f64>],
    rotations: &[UnitQuaternion<f64>],
    start: &Circle,
) -> Result<PoseCircleFit> {
    let n = points.len();
    if rotations.len() != n {
        return Err(Error::geometry(format!(
            "{} orientations for {n} points",
            rotations.len()
        )));
    }
    let mats: Vec<Matrix3<f64>> = rotations
        .iter()
        .map(|q| *q.to_rotation_matrix().matrix())
        .collect();
    let u = start.normal;
    let v = mats
        .iter()
        .map(|r| r.transpose() * u)
        .sum::<Vector3<f64>>()
        .normalize();
    let scale = start.radius.max(1e-12);
    let dof = [
        (2 * n).saturating_sub(6).max(1) as f64,
        (2 * n).saturating_sub(2).max(1) as f64,
    ];
    let floors = |s: [f64; 2]| {
        let sp = s[0].max(1e-12 * scale);
        [sp, s[1].max(1e-6 * sp / scale).max(1e-15)]
    };
    let mut circle = *start;
    let mut v = v;
    let first = PoseProblem::new(points, &mats, &circle, &v, [1.0, 1.0]).sums();
    let mut sigma = floors([(first[0] / dof[0]).sqrt(), (first[1] / dof[1]).sqrt()]);
    for _ in 0..ROUNDS {
        let problem =
            PoseProblem::new(points, &mats, &circle, &v, [1.0 / sigma[0], 1.0 / sigma[1]]);
        let solver = LevenbergMarquardt::new().with_ftol(1e-12).with_xtol(1e-12);
        let (solved, _) = solver.minimize(Compressed::new(problem));
        let p = solved.problem;
        let (c, vv) = (p.circle.circle(), p.v());
        if !(c.centre.iter().all(|x| x.is_finite())
            && c.radius.is_finite()
            && vv.iter().all(|x| x.is_finite()))
        {
            return Err(Error::geometry(format!(
                "the fit of {n} positions and orientations did not converge: the samples do not turn about one axis"
            )));
        }
        (circle, v) = (c, vv);
        let sums = p.sums();
        let next = floors([(sums[0] / dof[0]).sqrt(), (sums[1] / dof[1]).sqrt()]);
        let settled = (0..2).all(|k| (next[k] - sigma[k]).abs() <= 1e-3 * sigma[k]);
        sigma = next;
        if settled {
            break;
        }
    }
    // Covariance about the solution, the tilts being angles about the fitted u and v.
    let at = PoseProblem::new(points, &mats, &circle, &v, [1.0 / sigma[0], 1.0 / sigma[1]]);
    let (jtj, _, _) = at.normal_equations();
    let cov = jtj
        .try_inverse()
        .unwrap_or_else(|| Matrix8::from_element(f64::INFINITY));
    Ok(PoseCircleFit {
        circle: CircleFit {
            circle: Circle {
                radius: circle.radius.abs(),
                ..circle
            },
            noise: sigma[0],
            covariance: cov.fixed_view::<6, 6>(0, 0).into_owned(),
        },
        rotation_noise: sigma[1],
    })
}

/// The orientation noise per axis of samples that should all have one orientation (a
/// prismatic joint's): the RMS rotation from their mean over 3 (n - 1) degrees of freedom.
pub fn constant_rotation_noise(rotations: &[UnitQuaternion<f64>]) -> f64 {
    let n = rotations.len();
    if n < 2 {
        return 0.0;
    }
    let r0 = rotations[0];
    let mean_vec = rotations
        .iter()
        .map(|r| (r * r0.inverse()).scaled_axis())
        .sum::<Vector3<f64>>()
        / n as f64;
    let mean = UnitQuaternion::from_scaled_axis(mean_vec) * r0;
    let ss: f64 = rotations
        .iter()
        .map(|r| (r * mean.inverse()).scaled_axis().norm_squared())
        .sum();
    (ss / (3 * (n - 1)) as f64).sqrt()
}
