//! Joint axes from poses: positions and orientations fitted together, rotations first.
//!
//! A marker on a revolute joint's link turns about the joint axis u: sample k has the
//! orientation R_k = Rot(u, theta_k) R_ref and the position p_k = c + Rot(u, theta_k) b, one
//! angle theta_k shared by both. The relative rotations fix u, its sense and every angle far
//! better than the positions do when the marker is near the axis or the sweep is short, so:
//! 1. u and the angles from the rotations alone, in closed form: u^T (sum R_k) v is largest
//!    for the singular vectors of the largest singular value, which minimise
//!    sum |R_k v - u|^2 (v = R_k^T u, the axis seen from the marker);
//! 2. the point on the axis and the marker's offset from the positions given those angles,
//!    by linear least squares;
//! 3. the maximum-likelihood fit of everything at once (axis, point, offset, R_ref and every
//!    angle) under isotropic Gaussian noise on positions (sigma_p per coordinate) and
//!    orientations (sigma_r per axis), by Levenberg–Marquardt with the angles eliminated by
//!    their Schur complement, both sigmas re-estimated from their residuals until they settle.

use super::{Circle, CircleFit, any_perpendicular};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Matrix6, Rotation3, SMatrix, SVector, Unit, UnitQuaternion, Vector3};
use rayon::prelude::*;

type Vector9 = SVector<f64, 9>;
type Matrix9 = SMatrix<f64, 9, 9>;

/// Rounds of re-estimating the two noise levels.
const ROUNDS: usize = 8;
/// Levenberg–Marquardt iterations at most per round.
const ITERATIONS: usize = 200;

/// A revolute axis fitted to poses.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseAxisFit {
    /// The circle the marker's position describes, its position noise and the covariance of
    /// (centre, normal tilt, radius) as [`CircleFit`] gives it.
    pub circle: CircleFit,
    /// Orientation noise per axis estimated from the residuals (rad).
    pub rotation_noise: f64,
    /// Each sample's angle about the circle's normal (rad), from the joint fit.
    pub angles: Vec<f64>,
    /// Each sample's position residual (measured minus fitted, m).
    pub position_residuals: Vec<Vector3<f64>>,
    /// Each sample's orientation residual (rotation vector of fitted^-1 measured, rad).
    pub rotation_residuals: Vec<Vector3<f64>>,
    /// Degrees of freedom of the position and of the orientation noise estimates.
    pub dof: [f64; 2],
    /// The fitted model, for samples outside the fit.
    pub(super) state: State,
}

/// The state of the joint fit: the axis frame (z = u), a point of the axis, the marker's
/// offset at angle 0, the orientation at angle 0 and every sample's angle.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct State {
    axis: Rotation3<f64>,
    pub(super) point: Vector3<f64>,
    pub(super) offset: Vector3<f64>,
    reference: UnitQuaternion<f64>,
    pub(super) angles: Vec<f64>,
}

impl State {
    fn u(&self) -> Vector3<f64> {
        self.axis * Vector3::z()
    }

    fn tangents(&self) -> [Vector3<f64>; 2] {
        [self.axis * Vector3::x(), self.axis * Vector3::y()]
    }

    fn turn(&self, angle: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Unit::new_unchecked(self.u()), angle)
    }

    /// The unweighted residuals of sample k: position (fitted - measured), orientation.
    fn residual(
        &self,
        p: &Vector3<f64>,
        r: &UnitQuaternion<f64>,
        angle: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let t = self.turn(angle);
        let ep = self.point + t * self.offset - p;
        let er = ((t * self.reference).inverse() * r).scaled_axis();
        (ep, er)
    }

    /// The angle about u that takes the reference orientation nearest to `r` (its action on
    /// the first tangent).
    fn angle_of(&self, r: &UnitQuaternion<f64>) -> f64 {
        let [t1, t2] = self.tangents();
        let w = (r * self.reference.inverse()) * t1;
        w.dot(&t2).atan2(w.dot(&t1))
    }

    /// The residuals of a sample not in the fit at its best angle: the angle from its
    /// orientation, then Gauss–Newton steps on both residuals weighted by `w`.
    pub(super) fn residual_of(
        &self,
        p: &Vector3<f64>,
        r: &UnitQuaternion<f64>,
        w: [f64; 2],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let mut angle = self.angle_of(r);
        for _ in 0..4 {
            let x = rows(self, p, r, angle, w);
            let d = x.a.norm_squared();
            if d <= 0.0 {
                break;
            }
            angle -= x.a.dot(&x.r) / d;
        }
        self.residual(p, r, angle)
    }

    fn circle(&self) -> Circle {
        let u = self.u();
        let along = self.offset.dot(&u);
        Circle {
            centre: self.point + along * u,
            normal: u,
            radius: (self.offset - along * u).norm(),
        }
    }

    /// The state moved by the global step `d` (axis tilt 2, point 2, offset 3, reference 2)
    /// and the angle steps.
    fn moved(&self, d: &Vector9, angle_steps: &[f64]) -> State {
        let [t1, t2] = self.tangents();
        let tilt = Rotation3::from_scaled_axis(d[0] * t1 + d[1] * t2);
        let reference = UnitQuaternion::from_scaled_axis(d[7] * t1 + d[8] * t2) * self.reference;
        State {
            axis: tilt * self.axis,
            point: self.point + d[2] * t1 + d[3] * t2,
            offset: self.offset + Vector3::new(d[4], d[5], d[6]),
            reference,
            angles: self
                .angles
                .iter()
                .zip(angle_steps)
                .map(|(a, s)| a + s)
                .collect(),
        }
    }
}

/// The inverse of SO(3)'s right Jacobian at rotation vector `e`: d log(E Exp(x)) / dx.
fn right_jacobian_inverse(e: &Vector3<f64>) -> Matrix3<f64> {
    let t = e.norm();
    let k = e.cross_matrix();
    if t < 1e-8 {
        return Matrix3::identity() + 0.5 * k;
    }
    let c = 1.0 / (t * t) - (1.0 + t.cos()) / (2.0 * t * t.sin());
    Matrix3::identity() + 0.5 * k + c * k * k
}

/// Per sample: the weighted residual (6) and its derivatives with respect to the global step
/// (6 x 9) and to the sample's own angle (6).
struct Rows {
    r: SVector<f64, 6>,
    g: SMatrix<f64, 6, 9>,
    a: SVector<f64, 6>,
}

fn rows(s: &State, p: &Vector3<f64>, r: &UnitQuaternion<f64>, angle: f64, w: [f64; 2]) -> Rows {
    let u = s.u();
    let [t1, t2] = s.tangents();
    let turn = s.turn(angle);
    let rot = turn.to_rotation_matrix().into_inner();
    let rb = rot * s.offset;
    let (ep, er) = s.residual(p, r, angle);
    let jr = right_jacobian_inverse(&er);
    let rk_t = r.to_rotation_matrix().into_inner().transpose();
    // A left turn eta of the fitted orientation changes er by -Jr^-1 R_k^T eta.
    let d_er = -jr * rk_t;
    let mut g = SMatrix::<f64, 6, 9>::zeros();
    // Axis tilt omega (about t1, t2): Rot -> Exp(omega) Rot Exp(-omega).
    let d_tilt = -rb.cross_matrix() + rot * s.offset.cross_matrix();
    let eta_tilt = Matrix3::identity() - rot;
    for (k, t) in [t1, t2].iter().enumerate() {
        g.fixed_view_mut::<3, 1>(0, k)
            .copy_from(&(w[0] * d_tilt * t));
        g.fixed_view_mut::<3, 1>(3, k)
            .copy_from(&(w[1] * d_er * (eta_tilt * t)));
        g.fixed_view_mut::<3, 1>(0, 2 + k).copy_from(&(w[0] * t));
        g.fixed_view_mut::<3, 1>(3, 7 + k)
            .copy_from(&(w[1] * d_er * (rot * t)));
    }
    g.fixed_view_mut::<3, 3>(0, 4).copy_from(&(w[0] * rot));
    let mut a = SVector::<f64, 6>::zeros();
    a.fixed_rows_mut::<3>(0).copy_from(&(w[0] * u.cross(&rb)));
    a.fixed_rows_mut::<3>(3).copy_from(&(w[1] * d_er * u));
    let mut rr = SVector::<f64, 6>::zeros();
    rr.fixed_rows_mut::<3>(0).copy_from(&(w[0] * ep));
    rr.fixed_rows_mut::<3>(3).copy_from(&(w[1] * er));
    Rows { r: rr, g, a }
}

/// The data of the fit.
struct Samples<'a> {
    points: &'a [Vector3<f64>],
    rotations: &'a [UnitQuaternion<f64>],
}

impl Samples<'_> {
    /// Unweighted residual sums of squares of positions and orientations.
    fn sums(&self, s: &State) -> [f64; 2] {
        (0..self.points.len())
            .into_par_iter()
            .map(|k| {
                let (ep, er) = s.residual(&self.points[k], &self.rotations[k], s.angles[k]);
                [ep.norm_squared(), er.norm_squared()]
            })
            .reduce(|| [0.0; 2], |a, b| [a[0] + b[0], a[1] + b[1]])
    }

    fn cost(&self, s: &State, w: [f64; 2]) -> f64 {
        let [p, r] = self.sums(s);
        p * w[0] * w[0] + r * w[1] * w[1]
    }

    /// The Gauss–Newton blocks: A = sum G^T G, g = sum G^T r and per sample (G^T a, a^T a,
    /// a^T r), in one pass over the samples.
    fn blocks(&self, s: &State, w: [f64; 2]) -> (Matrix9, Vector9, Vec<(Vector9, f64, f64)>) {
        (0..self.points.len())
            .into_par_iter()
            .fold(
                || (Matrix9::zeros(), Vector9::zeros(), Vec::new()),
                |(mut a, mut g, mut per), k| {
                    let x = rows(s, &self.points[k], &self.rotations[k], s.angles[k], w);
                    a += x.g.transpose() * x.g;
                    g += x.g.transpose() * x.r;
                    per.push((x.g.transpose() * x.a, x.a.norm_squared(), x.a.dot(&x.r)));
                    (a, g, per)
                },
            )
            .reduce(
                || (Matrix9::zeros(), Vector9::zeros(), Vec::new()),
                |mut x, y| {
                    x.2.extend(y.2);
                    (x.0 + y.0, x.1 + y.1, x.2)
                },
            )
    }

    /// The reduced (Schur) matrix of the global parameters with damping `lambda`, and its
    /// right-hand side.
    fn reduced(
        a: &Matrix9,
        g: &Vector9,
        per: &[(Vector9, f64, f64)],
        lambda: f64,
    ) -> (Matrix9, Vector9) {
        let mut m = *a;
        for i in 0..9 {
            m[(i, i)] += lambda * (a[(i, i)] + 1e-12);
        }
        let mut rhs = -g;
        for (b, d, gk) in per {
            let dl = d * (1.0 + lambda) + 1e-300;
            m -= b * b.transpose() / dl;
            rhs += b * (gk / dl);
        }
        (m, rhs)
    }

    /// Levenberg–Marquardt from `s` with weights `w`.
    fn solve(&self, mut s: State, w: [f64; 2]) -> State {
        let mut lambda = 1e-3;
        let mut cost = self.cost(&s, w);
        for _ in 0..ITERATIONS {
            let (a, g, per) = self.blocks(&s, w);
            let mut improved = false;
            for _ in 0..30 {
                let (m, rhs) = Self::reduced(&a, &g, &per, lambda);
                let Some(d) = m.cholesky().map(|c| c.solve(&rhs)) else {
                    lambda *= 10.0;
                    continue;
                };
                let steps: Vec<f64> = per
                    .iter()
                    .map(|(b, dk, gk)| -(gk + b.dot(&d)) / (dk * (1.0 + lambda) + 1e-300))
                    .collect();
                let next = s.moved(&d, &steps);
                let c = self.cost(&next, w);
                if c.is_finite() && c <= cost {
                    let small = cost - c <= 1e-14 * cost;
                    (s, cost) = (next, c);
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = !small;
                    break;
                }
                lambda *= 4.0;
            }
            if !improved {
                break;
            }
        }
        s
    }
}

/// The rotation nearest to `m` in the Frobenius norm (`U V^T` of its SVD, a reflection turned
/// into a rotation): the mean orientation of summed rotation matrices, in closed form.
pub fn nearest_rotation(m: &Matrix3<f64>) -> UnitQuaternion<f64> {
    let svd = m.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return UnitQuaternion::identity();
    };
    let d = (u * vt).determinant().signum();
    let r = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r))
}

/// The axis and angles the orientations alone give: u from the SVD of their summed matrices
/// (the singular vector of the largest singular value), the reference orientation at angle 0
/// as the mean of the orientations turned back by their angles, and each sample's angle about
/// u from it. Point and offset are left at zero.
pub(super) fn rotation_start(rotations: &[UnitQuaternion<f64>]) -> Result<State> {
    let n = rotations.len();
    let sum: Matrix3<f64> = rotations
        .iter()
        .map(|q| q.to_rotation_matrix().into_inner())
        .sum();
    let svd = sum.svd(true, false);
    let Some(uu) = svd.u else {
        return Err(Error::geometry(format!(
            "the {n} orientations have no principal axis"
        )));
    };
    let u = uu
        .column(svd.singular_values.imax())
        .into_owned()
        .normalize();
    let t1 = any_perpendicular(&u);
    let axis = Rotation3::from_basis_unchecked(&[t1, u.cross(&t1), u]);
    let mut s = State {
        axis,
        point: Vector3::zeros(),
        offset: Vector3::zeros(),
        reference: rotations[0],
        angles: vec![0.0; n],
    };
    s.angles = rotations.iter().map(|r| s.angle_of(r)).collect();
    let mut m = Matrix3::zeros();
    for (r, &a) in rotations.iter().zip(&s.angles) {
        m += (s.turn(-a) * r).to_rotation_matrix().into_inner();
    }
    s.reference = nearest_rotation(&m);
    s.angles = rotations.iter().map(|r| s.angle_of(r)).collect();
    Ok(s)
}

/// Places the axis point and the marker's offset of `s` by linear least squares on the
/// positions at the angles of `s`: p_k = c1 t1 + c2 t2 + Rot(u, theta_k) b. `None` when the
/// angles do not vary enough to separate them.
pub(super) fn place(s: &mut State, points: &[Vector3<f64>]) -> Option<()> {
    let [e1, e2] = s.tangents();
    let mut ata = SMatrix::<f64, 5, 5>::zeros();
    let mut atb = SVector::<f64, 5>::zeros();
    for (p, &a) in points.iter().zip(&s.angles) {
        let rot = s.turn(a).to_rotation_matrix().into_inner();
        let mut j = SMatrix::<f64, 3, 5>::zeros();
        j.set_column(0, &e1);
        j.set_column(1, &e2);
        j.fixed_view_mut::<3, 3>(0, 2).copy_from(&rot);
        ata += j.transpose() * j;
        atb += j.transpose() * p;
    }
    let x = ata
        .try_inverse()
        .map(|inv| inv * atb)
        .filter(|x| x.iter().all(|v| v.is_finite()))?;
    s.point = x[0] * e1 + x[1] * e2;
    s.offset = Vector3::new(x[2], x[3], x[4]);
    Some(())
}

/// Each orientation's angle about the axis of `s` from its reference.
pub(super) fn rotation_start_angles(s: &State, rotations: &[UnitQuaternion<f64>]) -> Vec<f64> {
    rotations.iter().map(|r| s.angle_of(r)).collect()
}

/// The position residual (fitted - measured) of a point at `angle`.
pub(super) fn position_residual(s: &State, p: &Vector3<f64>, angle: f64) -> Vector3<f64> {
    s.point + s.turn(angle) * s.offset - p
}

fn start(points: &[Vector3<f64>], rotations: &[UnitQuaternion<f64>]) -> Result<State> {
    let mut s = rotation_start(rotations)?;
    place(&mut s, points).ok_or_else(|| {
        Error::geometry(format!(
            "the {} orientations do not turn: the marker's pose did not change while the joint moved",
            points.len()
        ))
    })?;
    Ok(s)
}

/// Fits a revolute axis to positions and orientations of the same samples (at least 3).
pub fn fit(points: &[Vector3<f64>], rotations: &[UnitQuaternion<f64>]) -> Result<PoseAxisFit> {
    let n = points.len();
    if rotations.len() != n {
        return Err(Error::geometry(format!(
            "{} orientations for {n} points",
            rotations.len()
        )));
    }
    if n < 3 {
        return Err(Error::geometry(format!(
            "a revolute fit of poses needs at least 3 samples, found {n}"
        )));
    }
    let data = Samples { points, rotations };
    let mut s = start(points, rotations)?;
    let scale = s.circle().radius.max(1e-6);
    // Degrees of freedom: 6 residuals a sample, 9 global parameters (4 of them, axis tilt and
    // reference, fixed mostly by the orientations; 5, point and offset, by the positions) and
    // one angle a sample, shared between the two kinds by their information on it
    // (1 / sigma_r^2 against radius^2 / sigma_p^2).
    let nf = n as f64;
    let dofs = |prev: Option<[f64; 2]>| {
        let f_r = match prev {
            Some([sp, sr]) => {
                let (ir, ip) = (1.0 / (sr * sr), (scale / sp).powi(2));
                ir / (ir + ip)
            }
            None => 1.0,
        };
        [
            (3.0 * nf - nf * (1.0 - f_r) - 5.0).max(1.0),
            (3.0 * nf - nf * f_r - 4.0).max(1.0),
        ]
    };
    let sigmas = |sums: [f64; 2], prev: Option<[f64; 2]>| {
        let [dof_p, dof_r] = dofs(prev);
        let sp = (sums[0] / dof_p).sqrt().max(1e-12 * scale);
        [
            sp,
            (sums[1] / dof_r).sqrt().max(1e-9 * sp / scale).max(1e-15),
        ]
    };
    let mut sigma = sigmas(data.sums(&s), None);
    for _ in 0..ROUNDS {
        let w = [1.0 / sigma[0], 1.0 / sigma[1]];
        s = data.solve(s, w);
        let next = sigmas(data.sums(&s), Some(sigma));
        let settled = (0..2).all(|k| (next[k] - sigma[k]).abs() <= 1e-3 * sigma[k]);
        sigma = next;
        if settled {
            break;
        }
    }
    let c = s.circle();
    if !(c.centre.iter().all(|x| x.is_finite()) && c.radius.is_finite()) {
        return Err(Error::geometry(format!(
            "the fit of {n} positions and orientations did not converge: the samples do not turn about one axis"
        )));
    }
    let w = [1.0 / sigma[0], 1.0 / sigma[1]];
    let covariance = circle_covariance(&data, &s, w);
    let (position_residuals, rotation_residuals) = (0..n)
        .map(|k| {
            let (ep, er) = s.residual(&points[k], &rotations[k], s.angles[k]);
            (-ep, er)
        })
        .unzip();
    Ok(PoseAxisFit {
        circle: CircleFit {
            circle: c,
            noise: sigma[0],
            covariance,
        },
        rotation_noise: sigma[1],
        angles: s.angles.clone(),
        position_residuals,
        rotation_residuals,
        dof: dofs(Some(sigma)),
        state: s,
    })
}

impl PoseAxisFit {
    /// Every sample's position and orientation residual, at its best angle under this fit,
    /// each in units of its estimated noise.
    pub fn normalised_residuals(
        &self,
        points: &[Vector3<f64>],
        rotations: &[UnitQuaternion<f64>],
    ) -> Vec<[f64; 2]> {
        let w = [1.0 / self.circle.noise, 1.0 / self.rotation_noise];
        points
            .par_iter()
            .zip(rotations)
            .map(|(p, r)| {
                let (ep, er) = self.state.residual_of(p, r, w);
                [ep.norm() * w[0], er.norm() * w[1]]
            })
            .collect()
    }
}

/// The covariance of (centre 3, normal tilt 2 about the fitted normal, radius) from the
/// inverse of the reduced normal matrix of the weighted fit, through the map from the global
/// parameters (tilt, point, offset) to the circle.
fn circle_covariance(data: &Samples<'_>, s: &State, w: [f64; 2]) -> Matrix6<f64> {
    let (a, _, per) = data.blocks(s, w);
    let (m, _) = Samples::reduced(&a, &Vector9::zeros(), &per, 0.0);
    let Some(cov) = m.try_inverse() else {
        return Matrix6::from_element(f64::INFINITY);
    };
    // d(circle)/d(global step) by central differences (the map is smooth and cheap).
    let mut j = SMatrix::<f64, 6, 9>::zeros();
    let base = s.circle();
    let [t1, t2] = s.tangents();
    let scale = (base.radius + base.centre.norm()).max(1e-3);
    for k in 0..7 {
        let h = if k < 2 { 1e-6 } else { 1e-6 * scale };
        let mut d = Vector9::zeros();
        d[k] = h;
        let plus = s.moved(&d, &[]).circle();
        d[k] = -h;
        let minus = s.moved(&d, &[]).circle();
        let dc = (plus.centre - minus.centre) / (2.0 * h);
        let dn = (plus.normal - minus.normal) / (2.0 * h);
        j.fixed_view_mut::<3, 1>(0, k).copy_from(&dc);
        j[(3, k)] = dn.dot(&t1);
        j[(4, k)] = dn.dot(&t2);
        j[(5, k)] = (plus.radius - minus.radius) / (2.0 * h);
    }
    j * cov * j.transpose()
}

/// The orientation noise per axis of samples that should all have one orientation (a
/// prismatic joint's): the RMS rotation from their mean over 3 (n - 1) degrees of freedom;
/// and that mean.
pub fn constant_rotation(rotations: &[UnitQuaternion<f64>]) -> (f64, UnitQuaternion<f64>) {
    let n = rotations.len();
    let Some(&r0) = rotations.first() else {
        return (0.0, UnitQuaternion::identity());
    };
    let mean_vec = rotations
        .iter()
        .map(|r| (r * r0.inverse()).scaled_axis())
        .sum::<Vector3<f64>>()
        / n as f64;
    let mean = UnitQuaternion::from_scaled_axis(mean_vec) * r0;
    if n < 2 {
        return (0.0, mean);
    }
    let ss: f64 = rotations
        .iter()
        .map(|r| (r * mean.inverse()).scaled_axis().norm_squared())
        .sum();
    ((ss / (3 * (n - 1)) as f64).sqrt(), mean)
}

/// How the orientations of a sweep turn about their principal axis (see [`rotation_start`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turning {
    /// Span of the angles about the axis, unwrapped in sample order (rad).
    pub span: f64,
    /// Orientation noise per axis about the one-axis model (rad).
    pub noise: f64,
    /// The probability that orientations which do not turn spread as far (chi-square of the
    /// angles' spread over the noise, n - 1 degrees of freedom).
    pub p_still: f64,
}

/// The level below which [`Turning::p_still`] says the orientations turn.
pub const TURNING_LEVEL: f64 = 1e-12;

impl Turning {
    /// Whether the orientations turn significantly.
    pub fn turns(&self) -> bool {
        self.p_still < TURNING_LEVEL
    }
}

/// How the orientations turn, the samples taken in the order `order` for the unwrapping.
pub fn turning(rotations: &[UnitQuaternion<f64>], order: &[usize]) -> Turning {
    let n = rotations.len();
    let Ok(s) = rotation_start(rotations) else {
        return Turning {
            span: 0.0,
            noise: 0.0,
            p_still: 1.0,
        };
    };
    let ss: f64 = rotations
        .iter()
        .zip(&s.angles)
        .map(|(r, &a)| {
            ((s.turn(a) * s.reference).inverse() * r)
                .scaled_axis()
                .norm_squared()
        })
        .sum();
    let noise = (ss / (2 * n).saturating_sub(5).max(1) as f64).sqrt();
    let angles = super::unwrap_in_order(&s.angles, order);
    let mean = angles.iter().sum::<f64>() / n.max(1) as f64;
    let spread: f64 = angles.iter().map(|a| (a - mean).powi(2)).sum();
    let (lo, hi) = angles
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &a| {
            (l.min(a), h.max(a))
        });
    let p_still = if noise > 0.0 {
        super::stats::chi2_upper(spread / (noise * noise), n.saturating_sub(1).max(1) as f64)
    } else if spread > 0.0 {
        0.0
    } else {
        1.0
    };
    Turning {
        span: (hi - lo).max(0.0),
        noise,
        p_still,
    }
}
