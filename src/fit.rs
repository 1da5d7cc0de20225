//! Joint axes from measured points (the paper's Eq. 13-16): plane and line from the SVD of the
//! centred points, an unbiased 3D circle fit (Taubin start, then Levenberg–Marquardt on the
//! orthogonal distances), the axis sign by the right-hand rule, and the 1-sigma uncertainty of
//! the axis propagated from the residuals.

use crate::dh::JointKind;
use crate::error::{Error, Result};
use crate::units::to_deg;
use compressed::{Compressed, NormalEquations, accumulate, unpack};
use levenberg_marquardt::LevenbergMarquardt;
use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};
use rayon::prelude::*;

mod compressed;
mod pose;
mod robust;
mod stats;
mod table;
pub mod verdict;
pub use crate::model::axes::any_perpendicular;
pub use pose::nearest_rotation;
pub use robust::REJECT_LEVEL;
pub use stats::{chi2_lower, chi2_quantile_upper, chi2_upper};
pub use table::{SweepRows, SweepTable, read_sweep, write_sweep};

/// Above this direction uncertainty the axis is reported unidentifiable.
pub const MAX_DIRECTION_SIGMA_DEG: f64 = 10.0;
/// Level of the circle-against-line F-test of the automatic kind decision: the probability
/// that points on a line (with Gaussian noise) are taken for an arc.
pub const KIND_TEST_LEVEL: f64 = 1e-3;
/// An automatically chosen circle whose radius exceeds this many times the extent of the
/// points is too flat to tell from a line: refused.
const MAX_RADIUS_PER_EXTENT: f64 = 20.0;

/// The principal axes of a point set: centroid, unit axes by decreasing spread, singular values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// Mean of the points.
    pub centroid: Vector3<f64>,
    /// Columns: principal directions, largest singular value first (u1, u2, u3 of Eq. 14).
    pub axes: Matrix3<f64>,
    /// Singular values of the centred N x 3 point matrix (m), decreasing.
    pub singular_values: [f64; 3],
}

impl Spread {
    /// Principal direction `i` (0 = largest spread).
    pub fn axis(&self, i: usize) -> Vector3<f64> {
        self.axes.column(i).into_owned()
    }
}

/// Centroid and SVD of the centred points (two passes, parallel).
pub fn spread(points: &[Vector3<f64>]) -> Spread {
    let n = points.len().max(1) as f64;
    let sum = points
        .par_iter()
        .fold(Vector3::zeros, |s, p| s + p)
        .reduce(Vector3::zeros, |a, b| a + b);
    let centroid = sum / n;
    let scatter = points
        .par_iter()
        .fold(Matrix3::zeros, |s, p| {
            let d = p - centroid;
            s + d * d.transpose()
        })
        .reduce(Matrix3::zeros, |a, b| a + b);
    let eig = scatter.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let mut axes = Matrix3::zeros();
    let mut singular_values = [0.0; 3];
    for (k, &i) in order.iter().enumerate() {
        axes.set_column(k, &eig.eigenvectors.column(i));
        singular_values[k] = eig.eigenvalues[i].max(0.0).sqrt();
    }
    Spread {
        centroid,
        axes,
        singular_values,
    }
}

/// The least-squares plane of a point set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal (the least singular direction).
    pub normal: Vector3<f64>,
    /// A point of the plane (the centroid).
    pub point: Vector3<f64>,
    /// RMS distance of the points from the plane (m).
    pub rms: f64,
}

/// A circle in space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre (m).
    pub centre: Vector3<f64>,
    /// Unit normal of its plane (sign arbitrary).
    pub normal: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
}

impl Circle {
    /// The in-plane (radial) and out-of-plane residuals of a point; their hypotenuse is its
    /// orthogonal distance to the circle.
    #[inline]
    pub fn residuals(&self, p: &Vector3<f64>) -> (f64, f64) {
        let d = p - self.centre;
        let h = d.dot(&self.normal);
        let rho = (d - h * self.normal).norm();
        (rho - self.radius, h)
    }

    /// Orthogonal distance of a point to the circle.
    #[inline]
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        let (r, h) = self.residuals(p);
        r.hypot(h)
    }
}

/// Algebraic circle fits in the SVD plane of the points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algebraic {
    /// Kasa: linear least squares on `x^2 + y^2 + Dx + Ey + F`; biased toward small circles
    /// on partial arcs (for comparison only).
    Kasa,
    /// Taubin: gradient-weighted algebraic fit, nearly unbiased (the start of the geometric fit).
    Taubin,
}

/// An algebraic circle fit in the plane of the points (needs 3 points off a line).
pub fn algebraic_circle(points: &[Vector3<f64>], method: Algebraic) -> Result<Circle> {
    let s = spread(points);
    check_circle_points(points.len(), &s)?;
    algebraic_in_plane(points, &s, method)
}

fn algebraic_in_plane(points: &[Vector3<f64>], s: &Spread, method: Algebraic) -> Result<Circle> {
    let (e1, e2) = (s.axis(0), s.axis(1));
    let m = Moments::of(points, &s.centroid, &e1, &e2);
    let (u, v, r) = match method {
        Algebraic::Kasa => m.kasa(),
        Algebraic::Taubin => m.taubin(),
    };
    if !(u.is_finite() && v.is_finite() && r.is_finite()) {
        return Err(Error::geometry(format!(
            "the circle fit failed on {} points (singular values {})",
            points.len(),
            fmt_values(&s.singular_values)
        )));
    }
    Ok(Circle {
        centre: s.centroid + u * e1 + v * e2,
        normal: s.axis(2),
        radius: r,
    })
}

/// Second and third moments of the points' in-plane coordinates about their mean.
struct Moments {
    xx: f64,
    yy: f64,
    xy: f64,
    xz: f64,
    yz: f64,
    zz: f64,
}

impl Moments {
    fn of(points: &[Vector3<f64>], c: &Vector3<f64>, e1: &Vector3<f64>, e2: &Vector3<f64>) -> Self {
        let n = points.len() as f64;
        let m = points
            .par_iter()
            .fold(
                || [0.0; 6],
                |mut m, p| {
                    let d = p - c;
                    let (x, y) = (d.dot(e1), d.dot(e2));
                    let z = x * x + y * y;
                    m[0] += x * x;
                    m[1] += y * y;
                    m[2] += x * y;
                    m[3] += x * z;
                    m[4] += y * z;
                    m[5] += z * z;
                    m
                },
            )
            .reduce(|| [0.0; 6], |a, b| std::array::from_fn(|i| a[i] + b[i]));
        Moments {
            xx: m[0] / n,
            yy: m[1] / n,
            xy: m[2] / n,
            xz: m[3] / n,
            yz: m[4] / n,
            zz: m[5] / n,
        }
    }

    /// Kasa's fit: (u, v, r) in plane coordinates about the centroid.
    fn kasa(&self) -> (f64, f64, f64) {
        let det = self.xx * self.yy - self.xy * self.xy;
        let u = (self.xz * self.yy - self.yz * self.xy) / (2.0 * det);
        let v = (self.yz * self.xx - self.xz * self.xy) / (2.0 * det);
        (u, v, (u * u + v * v + self.xx + self.yy).sqrt())
    }

    /// Taubin's fit by Newton's method on its characteristic polynomial (Chernov).
    fn taubin(&self) -> (f64, f64, f64) {
        let mz = self.xx + self.yy;
        let cov_xy = self.xx * self.yy - self.xy * self.xy;
        let var_z = self.zz - mz * mz;
        let a3 = 4.0 * mz;
        let a2 = -3.0 * mz * mz - self.zz;
        let a1 = var_z * mz + 4.0 * cov_xy * mz - self.xz * self.xz - self.yz * self.yz;
        let a0 = self.xz * (self.xz * self.yy - self.yz * self.xy)
            + self.yz * (self.yz * self.xx - self.xz * self.xy)
            - var_z * cov_xy;
        let (mut x, mut y) = (0.0, a0);
        for _ in 0..100 {
            let dy = a1 + x * (2.0 * a2 + 3.0 * a3 * x);
            let xn = x - y / dy;
            if xn == x || !xn.is_finite() {
                break;
            }
            let yn = a0 + xn * (a1 + xn * (a2 + xn * a3));
            if yn.abs() >= y.abs() {
                break;
            }
            (x, y) = (xn, yn);
        }
        let det = x * x - x * mz + cov_xy;
        let u = (self.xz * (self.yy - x) - self.yz * self.xy) / (2.0 * det);
        let v = (self.yz * (self.xx - x) - self.xz * self.xy) / (2.0 * det);
        (u, v, (u * u + v * v + mz).sqrt())
    }
}

/// The geometric circle fit: Levenberg–Marquardt on the radial and out-of-plane residuals of
/// every point, parameters centre (3), normal tilt (2, about a reference normal) and radius.
struct CircleProblem<'a> {
    points: &'a [Vector3<f64>],
    n0: Vector3<f64>,
    t1: Vector3<f64>,
    t2: Vector3<f64>,
    x: Vector6<f64>,
}

impl<'a> CircleProblem<'a> {
    fn new(points: &'a [Vector3<f64>], c: &Circle) -> Self {
        let n0 = c.normal;
        let t1 = any_perpendicular(&n0);
        let t2 = n0.cross(&t1);
        let x = Vector6::new(c.centre.x, c.centre.y, c.centre.z, 0.0, 0.0, c.radius);
        CircleProblem {
            points,
            n0,
            t1,
            t2,
            x,
        }
    }

    fn circle(&self) -> Circle {
        let m = self.n0 + self.x[3] * self.t1 + self.x[4] * self.t2;
        Circle {
            centre: Vector3::new(self.x[0], self.x[1], self.x[2]),
            normal: m.normalize(),
            radius: self.x[5],
        }
    }

    /// The two residuals of a point and their gradients.
    #[inline]
    fn rows(&self, c: &Circle, dn: &[Vector3<f64>; 2], p: &Vector3<f64>) -> [(f64, [f64; 6]); 2] {
        let d = p - c.centre;
        let h = d.dot(&c.normal);
        let w = d - h * c.normal;
        let rho = w.norm();
        let (ha, hb) = (d.dot(&dn[0]), d.dot(&dn[1]));
        let u = if rho > 0.0 { w / rho } else { Vector3::zeros() };
        let k = if rho > 0.0 { h / rho } else { 0.0 };
        [
            (rho - c.radius, [-u.x, -u.y, -u.z, -k * ha, -k * hb, -1.0]),
            (h, [-c.normal.x, -c.normal.y, -c.normal.z, ha, hb, 0.0]),
        ]
    }

    /// Derivatives of the unit normal with respect to the two tilt parameters.
    fn normal_derivatives(&self, c: &Circle) -> [Vector3<f64>; 2] {
        let m = self.n0 + self.x[3] * self.t1 + self.x[4] * self.t2;
        let inv = 1.0 / m.norm();
        let p = Matrix3::identity() - c.normal * c.normal.transpose();
        [p * self.t1 * inv, p * self.t2 * inv]
    }
}

impl NormalEquations<6> for CircleProblem<'_> {
    fn params(&self) -> Vector6<f64> {
        self.x
    }

    fn set_params(&mut self, x: &Vector6<f64>) {
        self.x = *x;
    }

    /// The upper triangle of [J r]^T [J r], accumulated per point without allocating.
    fn normal_equations(&self) -> (Matrix6<f64>, Vector6<f64>, f64) {
        let c = self.circle();
        let dn = self.normal_derivatives(&c);
        let m = self
            .points
            .par_chunks(4096)
            .map(|chunk| {
                let mut m = [0.0; 28];
                for p in chunk {
                    for (r, g) in self.rows(&c, &dn, p) {
                        accumulate(&mut m, &[g[0], g[1], g[2], g[3], g[4], g[5], r]);
                    }
                }
                m
            })
            .reduce(|| [0.0; 28], |a, b| std::array::from_fn(|i| a[i] + b[i]));
        unpack(&m)
    }
}

/// A geometric (orthogonal-distance) circle fit with its covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleFit {
    /// The fitted circle.
    pub circle: Circle,
    /// Per-coordinate noise sigma estimated from the residuals (m).
    pub noise: f64,
    /// Covariance of centre (3), normal tilt (2, rad, about the fitted normal) and radius.
    pub covariance: Matrix6<f64>,
}

/// The geometric circle fit of at least 4 points, started from Taubin's fit.
pub fn geometric_circle(points: &[Vector3<f64>]) -> Result<CircleFit> {
    circle_in(points, &spread(points))
}

/// [`geometric_circle`] of points whose spread `s` is known.
fn circle_in(points: &[Vector3<f64>], s: &Spread) -> Result<CircleFit> {
    check_circle_points(points.len(), s)?;
    let start = algebraic_in_plane(points, s, Algebraic::Taubin)?;
    refine_circle(points, &start)
}

fn refine_circle(points: &[Vector3<f64>], start: &Circle) -> Result<CircleFit> {
    let problem = CircleProblem::new(points, start);
    // Relative tolerances of 1e-10 on the objective and the parameters: far below any noise.
    let solver = LevenbergMarquardt::new().with_ftol(1e-10).with_xtol(1e-10);
    let (problem, report) = solver.minimize(Compressed::new(problem));
    let problem = problem.problem;
    let circle = problem.circle();
    let finite = circle.centre.iter().all(|x| x.is_finite()) && circle.radius.is_finite();
    if !finite || !(report.termination.was_successful() || report.objective_function.is_finite()) {
        return Err(Error::geometry(format!(
            "the geometric circle fit of {} points did not converge from the algebraic circle (radius {:.4e} m): the points do not lie near one circle",
            points.len(),
            start.radius
        )));
    }
    // Covariance about the fitted normal, so the tilt parameters are angles about it.
    let at = CircleProblem::new(points, &circle);
    let (jtj, _, rss) = at.normal_equations();
    let dof = (2 * points.len()).saturating_sub(6).max(1) as f64;
    let noise2 = rss / dof;
    let covariance = jtj
        .try_inverse()
        .map(|inv| inv * noise2)
        .unwrap_or_else(|| Matrix6::from_element(f64::INFINITY));
    Ok(CircleFit {
        circle: Circle {
            radius: circle.radius.abs(),
            ..circle
        },
        noise: noise2.sqrt(),
        covariance,
    })
}

fn check_circle_points(n: usize, s: &Spread) -> Result<()> {
    if n < 4 {
        return Err(Error::geometry(format!(
            "a circle fit needs at least 4 points, found {n}"
        )));
    }
    check_not_coincident(n, s)?;
    let [s1, s2, _] = s.singular_values;
    if s2 <= 1e-6 * s1 {
        return Err(Error::geometry(format!(
            "the {n} points are collinear (singular values {} m): a circle needs points off a line (a prismatic joint? use --kind prismatic)",
            fmt_values(&s.singular_values)
        )));
    }
    Ok(())
}

fn check_not_coincident(n: usize, s: &Spread) -> Result<()> {
    let rms = s.singular_values[0] / (n as f64).sqrt();
    if rms <= 1e-12 * (1.0 + s.centroid.norm()) {
        return Err(Error::geometry(format!(
            "all {n} points coincide (spread {rms:.3e} m around [{}] m): the joint did not move the point",
            fmt_values(s.centroid.as_slice())
        )));
    }
    Ok(())
}

/// Formats numbers for messages.
pub fn fmt_values(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.6}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Which joint kind to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KindChoice {
    /// Fit a circle.
    Revolute,
    /// Fit a line.
    Prismatic,
    /// Decide from the singular values.
    Auto,
}

/// Options of [`fit_axis`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Circle, line or decide.
    pub kind: KindChoice,
    /// Reject outliers (least median of squares on minimal samples, then a 3.5-sigma cut).
    pub robust: bool,
}

/// A fitted joint axis with its diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisFit {
    /// Revolute (circle) or prismatic (line).
    pub kind: JointKind,
    /// Why this kind (the singular-value test when chosen automatically).
    pub kind_reason: String,
    /// Unit direction, signed by the right-hand rule (revolute) or the motion (prismatic)
    /// for increasing joint value.
    pub direction: Vector3<f64>,
    /// Circle centre (revolute) or mean point (prismatic) (m).
    pub point: Vector3<f64>,
    /// Circle radius (m), revolute only.
    pub radius: Option<f64>,
    /// 1-sigma uncertainty of the radius (m), revolute only.
    pub radius_sigma: Option<f64>,
    /// Arc swept (rad, revolute) or stroke (m, prismatic).
    pub span: f64,
    /// Points given.
    pub n_points: usize,
    /// Points used (given minus rejected).
    pub n_used: usize,
    /// RMS orthogonal residual of the used points (m).
    pub rms: f64,
    /// Largest orthogonal residual of the used points (m).
    pub max: f64,
    /// Singular values of the centred used points (m).
    pub singular_values: [f64; 3],
    /// Least-squares plane of the used points.
    pub plane: Plane,
    /// Per-coordinate noise sigma estimated from the residuals (m).
    pub noise: f64,
    /// 1-sigma angular uncertainty of the direction (rad; RMS angle, both tilt components).
    pub direction_sigma: f64,
    /// 1-sigma uncertainty of the axis position across the axis (m; both components).
    pub position_sigma: f64,
    /// 1-sigma uncertainty of the point along the axis (m; circle centre only, else 0).
    pub along_sigma: f64,
    /// Orientation noise per axis estimated from the residuals (rad), when the samples had
    /// orientations and they were used.
    pub orientation_noise: Option<f64>,
    /// Indices (0-based, input order) of the points rejected as outliers.
    pub rejected: Vec<usize>,
    /// What fixed the sign: the joint values or the order of the points.
    pub sign_from: &'static str,
    /// Each used sample's angle about the axis from the orientations (rad, signed with the
    /// direction), when a revolute axis was fitted to poses.
    pub motion: Option<Vec<f64>>,
    /// Degrees of freedom of the position noise estimate `noise`.
    pub noise_dof: f64,
    /// Degrees of freedom of `orientation_noise` (0 without orientations).
    pub orientation_noise_dof: f64,
    /// Every sample's residual (rejected ones included, input order) in units of the estimated
    /// noise: its position's distance from the fitted circle or line, and its orientation's
    /// from the fitted one (0 without orientations).
    pub residuals: Vec<[f64; 2]>,
    /// Degrees of freedom of one sample's squared residuals: 2 across a circle or a line, 3
    /// more with an orientation.
    pub sample_dof: f64,
}

/// Fits a joint axis to the points of a one-joint sweep. `values` (same length, joint values in
/// any consistent unit) order the points for the sign; without them the input order is used.
pub fn fit_axis(
    points: &[Vector3<f64>],
    values: Option<&[f64]>,
    options: FitOptions,
) -> Result<AxisFit> {
    fit_poses(points, None, values, options)
}

/// [`fit_axis`] of samples that may also carry the marker's orientation. With orientations, a
/// revolute axis is fitted rotations first (see the `pose` module): the orientations decide
/// whether the joint turns at all (`Auto`), fix the axis, its sense and every sample's angle,
/// and the positions then place the axis; a prismatic joint's orientations, which must not
/// turn, give their noise. With `robust`, a sample is an outlier when its position or its
/// orientation is. The spans of the positions' arc, of the orientations and of the joint
/// values must agree within their noise, else the fit is refused with the three spans.
pub fn fit_poses(
    points: &[Vector3<f64>],
    rotations: Option<&[UnitQuaternion<f64>]>,
    values: Option<&[f64]>,
    options: FitOptions,
) -> Result<AxisFit> {
    fit_poses_with(points, rotations, values, None, options)
}

/// [`fit_poses`] with the unit of the joint values known: `Some(Angle)` makes their span
/// comparable with the fitted arc (in rad).
fn fit_poses_with(
    points: &[Vector3<f64>],
    rotations: Option<&[UnitQuaternion<f64>]>,
    values: Option<&[f64]>,
    quantity: Option<crate::units::Quantity>,
    options: FitOptions,
) -> Result<AxisFit> {
    if let Some(r) = rotations {
        if r.len() != points.len() {
            return Err(Error::geometry(format!(
                "{} orientations for {} points",
                r.len(),
                points.len()
            )));
        }
    }
    if let Some(v) = values {
        if v.len() != points.len() {
            return Err(Error::geometry(format!(
                "{} joint values for {} points",
                v.len(),
                points.len()
            )));
        }
    }
    let given_values = values.is_some();
    let n = points.len();
    let all = spread(points);
    if n < 3 {
        return Err(Error::geometry(format!(
            "a joint axis needs at least 3 points for a line (4 for a circle), found {n}"
        )));
    }
    // Joint values that do not vary cannot order the points.
    let values = values.filter(|v| v.iter().any(|x| *x != v[0]));
    let angles_given = values.filter(|_| quantity == Some(crate::units::Quantity::Angle));
    let order = order_of(n, values);
    let mut inliers: Vec<usize> = (0..n).collect();
    let (mut fit, kind_reason) = match rotations {
        Some(r) => {
            // Whether the marker turns, judged without the orientations far from the rest (a
            // still marker's outliers would make it turn).
            let turning = if options.robust {
                let keep = robust::still_inliers(r);
                let kept: Vec<_> = keep.iter().map(|&i| r[i]).collect();
                let kept_values: Option<Vec<f64>> =
                    values.map(|v| keep.iter().map(|&i| v[i]).collect());
                pose::turning(&kept, &order_of(keep.len(), kept_values.as_deref()))
            } else {
                pose::turning(r, &order)
            };
            let kind = kind_from_rotations(&turning, options.kind, points, values, quantity)?;
            match kind {
                JointKind::Revolute => {
                    let (f, used) = fit_revolute_poses(points, r, options.robust)?;
                    inliers = used;
                    let reason = match options.kind {
                        KindChoice::Auto => format!(
                            "the orientations turn {:.3} deg about one axis (noise {:.3} deg, p = {:.2e} that still ones spread as far): revolute",
                            to_deg(turning.span),
                            to_deg(turning.noise),
                            turning.p_still
                        ),
                        _ => "asked for (--kind revolute)".to_string(),
                    };
                    (f, reason)
                }
                JointKind::Prismatic => {
                    check_not_coincident(n, &all)?;
                    if options.robust {
                        let by_points = robust::inliers(points, JointKind::Prismatic)?;
                        let by_rotations = robust::still_inliers(r);
                        inliers.retain(|i| {
                            by_points.binary_search(i).is_ok()
                                && by_rotations.binary_search(i).is_ok()
                        });
                    }
                    let used: Vec<Vector3<f64>> = inliers.iter().map(|&i| points[i]).collect();
                    let mut f = fit_line_axis(&used, &spread(&used))?;
                    let used_rotations: Vec<_> = inliers.iter().map(|&i| r[i]).collect();
                    let (noise, mean) = pose::constant_rotation(&used_rotations);
                    f.orientation_noise = Some(noise);
                    f.orientation_noise_dof = (3 * used_rotations.len().saturating_sub(1)) as f64;
                    f.residuals = points
                        .iter()
                        .zip(r)
                        .map(|(p, q)| {
                            [
                                line_distance(&f.point, &f.direction, p) / f.noise.max(1e-300),
                                (q * mean.inverse()).scaled_axis().norm() / noise.max(1e-300),
                            ]
                        })
                        .collect();
                    f.sample_dof = 5.0;
                    let reason = match options.kind {
                        KindChoice::Auto => format!(
                            "the orientations do not turn ({:.3} deg, noise {:.3} deg): prismatic",
                            to_deg(turning.span),
                            to_deg(turning.noise)
                        ),
                        _ => "asked for (--kind prismatic)".to_string(),
                    };
                    (f, reason)
                }
            }
        }
        None => {
            match options.kind {
                KindChoice::Revolute => check_circle_points(n, &all)?,
                _ => check_not_coincident(n, &all)?,
            }
            // Outlier rejection first (with a circle model for auto: a line is a large circle too).
            let model_kind = match options.kind {
                KindChoice::Prismatic => JointKind::Prismatic,
                _ => JointKind::Revolute,
            };
            if options.robust {
                inliers = match robust::inliers(points, model_kind) {
                    Err(_) if options.kind == KindChoice::Auto => {
                        robust::inliers(points, JointKind::Prismatic)?
                    }
                    r => r?,
                };
            }
            let used: Vec<Vector3<f64>> = inliers.iter().map(|&i| points[i]).collect();
            let s = spread(&used);
            match options.kind {
                KindChoice::Revolute => (
                    fit_circle_axis(&used, &s)?,
                    "asked for (--kind revolute)".to_string(),
                ),
                KindChoice::Prismatic => (
                    fit_line_axis(&used, &s)?,
                    "asked for (--kind prismatic)".to_string(),
                ),
                KindChoice::Auto => decide_kind(&used, &s)?,
            }
        }
    };
    if rotations.is_none() {
        fit.residuals = points.iter().map(|p| [fit.distance(p), 0.0]).collect();
    }
    let used: Vec<Vector3<f64>> = inliers.iter().map(|&i| points[i]).collect();
    let s = spread(&used);
    let used_values: Option<Vec<f64>> = values.map(|v| inliers.iter().map(|&i| v[i]).collect());
    // The orientations' angles unwrapped in joint order, so that a sweep of more than half a
    // turn keeps its span.
    if let Some(m) = fit.motion.take() {
        let order = order_of(m.len(), used_values.as_deref());
        fit.motion = Some(unwrap_in_order(&m, &order));
    }
    orient(&mut fit, &used, used_values.as_deref());
    if fit.kind == JointKind::Revolute {
        let ext = extent(&used, &s);
        let r = fit.radius.unwrap_or(0.0);
        if to_deg(fit.direction_sigma) > MAX_DIRECTION_SIGMA_DEG {
            return Err(Error::geometry(format!(
                "the {} points do not determine the axis: they extend {:.4e} m, the fitted arc spans {:.3} deg of a {:.4e} m radius, direction uncertainty {:.2} deg, position uncertainty {:.4e} m (noise {:.3e} m); sweep the joint over a larger arc",
                used.len(),
                ext,
                to_deg(fit.span),
                r,
                to_deg(fit.direction_sigma),
                fit.position_sigma,
                fit.noise
            )));
        }
        if r > MAX_RADIUS_PER_EXTENT * ext {
            return Err(Error::geometry(format!(
                "the fitted circle has radius {r:.4e} m for points extending {ext:.4e} m (more than {MAX_RADIUS_PER_EXTENT} times): too flat to place the axis; sweep the joint over a larger arc"
            )));
        }
        check_spans(&fit, &used, used_values.as_deref(), angles_given.is_some())?;
    }
    let mut in_set = vec![false; n];
    for &i in &inliers {
        in_set[i] = true;
    }
    fit.kind_reason = kind_reason;
    fit.n_points = n;
    fit.rejected = (0..n).filter(|&i| !in_set[i]).collect();
    fit.sign_from = match (values, given_values) {
        (Some(_), _) => "joint values",
        (None, true) => "point order (the joint values are all equal)",
        (None, false) => "point order",
    };
    Ok(fit)
}

/// The sample indices in the order of `values` (input order without them).
fn order_of(n: usize, values: Option<&[f64]>) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    if let Some(v) = values {
        order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    }
    order
}

/// Angles unwrapped along `order` (each within half a turn of the one before), in sample order.
pub(crate) fn unwrap_in_order(angles: &[f64], order: &[usize]) -> Vec<f64> {
    let mut out = angles.to_vec();
    let mut prev: Option<f64> = None;
    for &i in order {
        let a = match prev {
            None => angles[i],
            Some(p) => p + crate::units::wrap_pi(angles[i] - p),
        };
        out[i] = a;
        prev = Some(a);
    }
    out
}

/// The kind the orientations decide or must agree with: a revolute joint turns its marker, a
/// prismatic one does not.
fn kind_from_rotations(
    turning: &pose::Turning,
    choice: KindChoice,
    points: &[Vector3<f64>],
    values: Option<&[f64]>,
    quantity: Option<crate::units::Quantity>,
) -> Result<JointKind> {
    let turn = format!(
        "the orientations turn {:.3} deg about one axis (noise {:.3} deg per axis)",
        to_deg(turning.span),
        to_deg(turning.noise)
    );
    let joint = match (values, quantity) {
        (Some(v), Some(q)) => {
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                    (l.min(x), h.max(x))
                });
            match q {
                crate::units::Quantity::Angle => {
                    format!(" while the joint column spans {:.3} deg", to_deg(hi - lo))
                }
                crate::units::Quantity::Length => {
                    format!(" while the joint column spans {:.4e} m", hi - lo)
                }
                _ => String::new(),
            }
        }
        _ => String::new(),
    };
    match choice {
        KindChoice::Auto => Ok(if turning.turns() {
            JointKind::Revolute
        } else {
            JointKind::Prismatic
        }),
        KindChoice::Revolute if !turning.turns() => {
            let s = spread(points);
            Err(Error::geometry(format!(
                "{turn}{joint}, and the marker moves {:.4e} m: the joint did not turn the marker (a stuck joint, or the wrong sweep)",
                extent(points, &s)
            )))
        }
        KindChoice::Prismatic if turning.turns() => Err(Error::geometry(format!(
            "{turn}{joint}: a revolute joint's motion, not a prismatic one's (is the joint column's unit right?)"
        ))),
        KindChoice::Revolute => Ok(JointKind::Revolute),
        KindChoice::Prismatic => Ok(JointKind::Prismatic),
    }
}

/// The revolute pose fit of every sample, or with `robust` of the samples whose position and
/// orientation both agree with the fit (see [`robust::pose_inliers`]); the used indices.
fn fit_revolute_poses(
    points: &[Vector3<f64>],
    rotations: &[UnitQuaternion<f64>],
    robust: bool,
) -> Result<(AxisFit, Vec<usize>)> {
    let n = points.len();
    let (f, used) = if robust {
        robust::pose_inliers(points, rotations)?
    } else {
        ((pose::fit(points, rotations))?, (0..n).collect())
    };
    let pts: Vec<Vector3<f64>> = used.iter().map(|&i| points[i]).collect();
    let mut axis = axis_of_circle(&pts, &spread(&pts), &f.circle);
    axis.orientation_noise = Some(f.rotation_noise);
    axis.motion = Some(f.angles.clone());
    [axis.noise_dof, axis.orientation_noise_dof] = f.dof;
    axis.residuals = f.normalised_residuals(points, rotations);
    axis.sample_dof = 6.0;
    Ok((axis, used))
}

/// Refuses a revolute fit whose spans disagree: the positions' arc about the fitted axis, the
/// orientations' angles (when fitted) and the joint values (when an angle), each pair by the
/// slope of one on the other, which must be 1 within 20 % and 5 sigma of its noise.
fn check_spans(
    fit: &AxisFit,
    points: &[Vector3<f64>],
    values: Option<&[f64]>,
    values_are_angles: bool,
) -> Result<()> {
    let n = points.len();
    let order = order_of(n, values);
    let arc = unwrap_in_order(&position_angles(fit, points), &order);
    let r = fit.radius.unwrap_or(0.0).max(1e-300);
    let arc_noise = fit.noise / r;
    let spans = |name: &str, x: &[f64]| format!("{name} {:.3} deg", to_deg(span_of(x)));
    let joint = values.filter(|_| values_are_angles);
    let mut text = vec![spans("the positions' arc spans", &arc)];
    if let Some(m) = &fit.motion {
        text.push(spans("the orientations turn", m));
    }
    if let Some(v) = joint {
        text.push(spans("the joint column spans", v));
    }
    let refuse = |what: &str, slope: f64, sigma: f64| {
        Error::geometry(format!(
            "{what} disagree ({}; slope {slope:.4} where 1 +- {:.4} is expected): the joint column's unit, the sweep or the marker is not what it should be",
            text.join(", "),
            5.0 * sigma
        ))
    };
    // (a NaN slope or sigma is bad too)
    let bad = |slope: f64, sigma: f64| {
        !matches!(
            (slope - 1.0).abs().partial_cmp(&(0.2 + 5.0 * sigma)),
            Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
        )
    };
    match (&fit.motion, joint) {
        (Some(m), Some(v)) => {
            let (slope, sx) = slope_of(v, m);
            let sigma = fit.orientation_noise.unwrap_or(0.0) / sx;
            if bad(slope, sigma) {
                return Err(refuse(
                    "the orientations and the joint column",
                    slope,
                    sigma,
                ));
            }
        }
        (None, Some(v)) => {
            let (slope, sx) = slope_of(v, &arc);
            if bad(slope, arc_noise / sx) {
                return Err(refuse(
                    "the positions' arc and the joint column",
                    slope,
                    arc_noise / sx,
                ));
            }
        }
        _ => {}
    }
    if let Some(m) = &fit.motion {
        let (slope, sx) = slope_of(m, &arc);
        if bad(slope, arc_noise / sx) {
            return Err(refuse(
                "the positions' arc and the orientations",
                slope,
                arc_noise / sx,
            ));
        }
    }
    Ok(())
}

/// The least-squares slope of `y` on `x` and sqrt(sum (x - mean)^2).
fn slope_of(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    (sxy / sxx.max(1e-300), sxx.sqrt().max(1e-300))
}

fn span_of(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &a| {
            (l.min(a), h.max(a))
        });
    (hi - lo).max(0.0)
}

/// Each point's angle about the fitted axis (right-handed about its direction), not unwrapped.
fn position_angles(fit: &AxisFit, points: &[Vector3<f64>]) -> Vec<f64> {
    let u = any_perpendicular(&fit.direction);
    let w = fit.direction.cross(&u);
    points
        .iter()
        .map(|p| {
            let d = p - fit.point;
            d.dot(&w).atan2(d.dot(&u))
        })
        .collect()
}

/// The kind a sweep table's joint column decides: its unit (an angle: revolute, a length:
/// prismatic) overrides `choice` when they agree or `choice` is `Auto`, and conflicts with it
/// otherwise; with no joint column (times or nothing), `choice` stands. Returns the kind to fit
/// and, when the column decided, the reason.
pub fn kind_from_table(
    table: &SweepTable,
    choice: KindChoice,
) -> Result<(KindChoice, Option<String>)> {
    let (kind, word) = match table.values_quantity {
        Some(crate::units::Quantity::Angle) => (KindChoice::Revolute, "an angle"),
        Some(crate::units::Quantity::Length) => (KindChoice::Prismatic, "a length"),
        _ => return Ok((choice, None)),
    };
    let header = table.values_header.as_deref().unwrap_or("?");
    if choice != KindChoice::Auto && choice != kind {
        return Err(Error::geometry(format!(
            "--kind {} conflicts with the joint column '{header}', whose unit is {word}",
            match choice {
                KindChoice::Revolute => "revolute",
                _ => "prismatic",
            }
        )));
    }
    let name = match kind {
        KindChoice::Revolute => "revolute",
        _ => "prismatic",
    };
    Ok((
        kind,
        Some(format!("the joint column '{header}' is {word}: {name}")),
    ))
}

/// Fits the axis of a sweep table: the kind from its joint column's unit when it has one
/// (see [`kind_from_table`]), else `options.kind`; the points ordered by its values; its
/// orientations, when it has them, fitted with the positions (see [`fit_poses`]).
pub fn fit_sweep(table: &SweepTable, options: FitOptions) -> Result<AxisFit> {
    let (kind, reason) = kind_from_table(table, options.kind)?;
    let mut fit = fit_poses_with(
        &table.points,
        table.rotations.as_deref(),
        table.values.as_deref(),
        table.values_quantity,
        FitOptions { kind, ..options },
    )?;
    if let Some(r) = reason {
        fit.kind_reason = r;
    }
    Ok(fit)
}

/// The `tarantula-joint-axis/1` document of `fit`, the axis of the sweep `table` read from
/// `source`, with its `checks`: what fixed the sign names the joint column, the span of that
/// column is given in its unit, and the rows skipped as lost are counted.
pub fn sweep_document(
    table: &SweepTable,
    fit: &AxisFit,
    source: &str,
    checks: &verdict::Verdict,
) -> serde_json::Value {
    let sign_from = match &table.values_header {
        Some(h) if fit.sign_from == "joint values" => format!("{} column '{h}'", fit.sign_from),
        Some(h) => format!("{} (column '{h}')", fit.sign_from),
        None => fit.sign_from.to_string(),
    };
    let mut doc = fit.to_json(source, &sign_from, &table.lines, checks);
    if let Some(v) = &table.values {
        match table.values_quantity {
            Some(crate::units::Quantity::Angle) => {
                doc["joint_span_deg"] = to_deg(span_of(v)).into()
            }
            Some(crate::units::Quantity::Length) => doc["joint_span_m"] = span_of(v).into(),
            _ => {}
        }
    }
    doc["lost_rows"] = table.lost.into();
    doc
}

/// Format tag of a fitted joint axis document.
pub const AXIS_FORMAT: &str = "tarantula-joint-axis/1";

impl AxisFit {
    /// The fit as a `tarantula-joint-axis/1` document; `source` names the input, `sign_from`
    /// says what fixed the sign, `lines` gives each input sample's line (the rejected rows are
    /// listed by it), `checks` is the fit's [`verdict::check`].
    pub fn to_json(
        &self,
        source: &str,
        sign_from: &str,
        lines: &[u64],
        checks: &verdict::Verdict,
    ) -> serde_json::Value {
        let rejected: Vec<u64> = self
            .rejected
            .iter()
            .map(|&i| lines.get(i).copied().unwrap_or(i as u64 + 1))
            .collect();
        let v = |x: &Vector3<f64>| vec![x.x, x.y, x.z];
        let mut doc = serde_json::json!({
            "format": AXIS_FORMAT,
            "source": source,
            "kind": self.kind.name(),
            "kind_reason": self.kind_reason,
            "direction": v(&self.direction),
            "point_m": v(&self.point),
        });
        let o = doc.as_object_mut().expect("an object");
        let mut put = |k: &str, x: serde_json::Value| {
            o.insert(k.to_string(), x);
        };
        match self.kind {
            JointKind::Revolute => {
                put("radius_m", self.radius.unwrap_or(0.0).into());
                put("radius_sigma_m", self.radius_sigma.unwrap_or(0.0).into());
                put("arc_span_deg", to_deg(self.span).into());
                if let Some(m) = &self.motion {
                    put("rotation_span_deg", to_deg(span_of(m)).into());
                }
            }
            JointKind::Prismatic => put("stroke_m", self.span.into()),
        }
        put("n_points", self.n_points.into());
        put("n_used", self.n_used.into());
        put("rms_residual_m", self.rms.into());
        put("max_residual_m", self.max.into());
        put("noise_sigma_m", self.noise.into());
        put("singular_values_m", self.singular_values.to_vec().into());
        put(
            "plane",
            serde_json::json!({
                "normal": v(&self.plane.normal),
                "point_m": v(&self.plane.point),
                "rms_m": self.plane.rms,
            }),
        );
        put("direction_sigma_deg", to_deg(self.direction_sigma).into());
        put("position_sigma_m", self.position_sigma.into());
        put("along_sigma_m", self.along_sigma.into());
        if let Some(r) = self.orientation_noise {
            put("orientation_noise_sigma_deg", to_deg(r).into());
        }
        put("sign_from", sign_from.into());
        put("rejected_lines", rejected.into());
        put("checks", checks.to_json(lines));
        doc
    }
}

impl AxisFit {
    /// A point's orthogonal distance from the fitted circle or line in units of the noise.
    fn distance(&self, p: &Vector3<f64>) -> f64 {
        let d = match self.radius {
            Some(r) => Circle {
                centre: self.point,
                normal: self.direction,
                radius: r,
            }
            .distance(p),
            None => line_distance(&self.point, &self.direction, p),
        };
        d / self.noise.max(1e-300)
    }
}

fn plane_of(points: &[Vector3<f64>], s: &Spread) -> Plane {
    Plane {
        normal: s.axis(2),
        point: s.centroid,
        rms: s.singular_values[2] / (points.len() as f64).sqrt(),
    }
}

fn fit_circle_axis(points: &[Vector3<f64>], s: &Spread) -> Result<AxisFit> {
    Ok(axis_of_circle(points, s, &circle_in(points, s)?))
}

/// The axis of a fitted circle with its uncertainties.
fn axis_of_circle(points: &[Vector3<f64>], s: &Spread, f: &CircleFit) -> AxisFit {
    let c = f.circle;
    let (rms, max) = residual_stats(points.iter().map(|p| c.distance(p)));
    let cov = &f.covariance;
    let t1 = any_perpendicular(&c.normal);
    let t2 = c.normal.cross(&t1);
    let cc = cov.fixed_view::<3, 3>(0, 0);
    let perp = (t1.dot(&(cc * t1)) + t2.dot(&(cc * t2))).max(0.0).sqrt();
    let along = c.normal.dot(&(cc * c.normal)).max(0.0).sqrt();
    AxisFit {
        kind: JointKind::Revolute,
        kind_reason: String::new(),
        direction: c.normal,
        point: c.centre,
        radius: Some(c.radius),
        radius_sigma: Some(cov[(5, 5)].max(0.0).sqrt()),
        span: 0.0,
        n_points: points.len(),
        n_used: points.len(),
        rms,
        max,
        singular_values: s.singular_values,
        plane: plane_of(points, s),
        noise: f.noise,
        direction_sigma: (cov[(3, 3)] + cov[(4, 4)]).max(0.0).sqrt(),
        position_sigma: perp,
        along_sigma: along,
        orientation_noise: None,
        rejected: Vec::new(),
        sign_from: "point order",
        motion: None,
        noise_dof: (2 * points.len()).saturating_sub(6).max(1) as f64,
        orientation_noise_dof: 0.0,
        residuals: Vec::new(),
        sample_dof: 2.0,
    }
}

/// Length of the points along their principal direction (m).
fn extent(points: &[Vector3<f64>], s: &Spread) -> f64 {
    let e1 = s.axis(0);
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            let t = (p - s.centroid).dot(&e1);
            (l.min(t), h.max(t))
        });
    hi - lo
}

/// The probability that an F(2, m) variable exceeds `f` (closed form for 2 numerator degrees
/// of freedom).
fn f2_tail(f: f64, m: f64) -> f64 {
    (1.0 + 2.0 * f.max(0.0) / m).powf(-0.5 * m)
}

/// Circle or line, decided by an F-test of the circle's two extra parameters (curvature and
/// its direction) against the residuals of both orthogonal-distance fits, at
/// [`KIND_TEST_LEVEL`]; the fit chosen, with the evidence.
fn decide_kind(points: &[Vector3<f64>], s: &Spread) -> Result<(AxisFit, String)> {
    let n = points.len();
    let line = fit_line_axis(points, s)?;
    let [s1, s2, s3] = s.singular_values;
    let rss_line = s2 * s2 + s3 * s3;
    let scale2 = s1 * s1;
    let as_line = |why: String| {
        let reason = format!("{why}: a line, prismatic");
        Ok((line.clone(), reason))
    };
    if n < 4 || rss_line <= 1e-24 * scale2 {
        return as_line(format!(
            "the {n} points lie on a line (residual sum of squares {rss_line:.3e} m^2)"
        ));
    }
    let circle = match fit_circle_axis(points, s) {
        Ok(c) => c,
        Err(e) => return as_line(format!("no circle fits the {n} points ({e})")),
    };
    let dof = (2 * n - 6) as f64;
    let rss_circle = circle.noise * circle.noise * dof;
    let f = if rss_circle > 0.0 {
        0.5 * (rss_line - rss_circle) / (rss_circle / dof)
    } else {
        f64::INFINITY
    };
    let p = f2_tail(f, dof);
    let evidence = format!(
        "residual sums of squares: line {rss_line:.4e} m^2, circle {rss_circle:.4e} m^2; F(2, {dof}) = {f:.4e}, p = {p:.3e} against level {KIND_TEST_LEVEL}"
    );
    if p >= KIND_TEST_LEVEL {
        return as_line(format!(
            "the circle's curvature is not significant ({evidence})"
        ));
    }
    let r = circle.radius.unwrap_or(0.0);
    let ext = extent(points, s);
    if r > MAX_RADIUS_PER_EXTENT * ext {
        return Err(Error::geometry(format!(
            "the {n} points lie on a line or on an arc too flat to tell: the best circle has radius {r:.4e} m for points extending {ext:.4e} m ({evidence}); name the joint column's unit (q_deg or q_m) or give --kind"
        )));
    }
    Ok((
        circle,
        format!("the circle's curvature is significant ({evidence}): an arc, revolute"),
    ))
}

fn fit_line_axis(points: &[Vector3<f64>], s: &Spread) -> Result<AxisFit> {
    let n = points.len();
    let dir = s.axis(0);
    let c = s.centroid;
    let (ss, rss) = points
        .par_iter()
        .fold(
            || (0.0, 0.0),
            |(ss, rss), p| {
                let d = p - c;
                let t = d.dot(&dir);
                (ss + t * t, rss + (d - t * dir).norm_squared())
            },
        )
        .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    let (rms, max) = residual_stats(points.iter().map(|p| line_distance(&c, &dir, p)));
    let noise_dof = (2 * n).saturating_sub(4).max(1) as f64;
    let noise2 = rss / noise_dof;
    Ok(AxisFit {
        kind: JointKind::Prismatic,
        kind_reason: String::new(),
        direction: dir,
        point: c,
        radius: None,
        radius_sigma: None,
        span: 0.0,
        n_points: n,
        n_used: n,
        rms,
        max,
        singular_values: s.singular_values,
        plane: plane_of(points, s),
        noise: noise2.sqrt(),
        direction_sigma: (2.0 * noise2 / ss).sqrt(),
        position_sigma: (2.0 * noise2 / n as f64).sqrt(),
        along_sigma: 0.0,
        orientation_noise: None,
        rejected: Vec::new(),
        sign_from: "point order",
        motion: None,
        noise_dof,
        orientation_noise_dof: 0.0,
        residuals: Vec::new(),
        sample_dof: 2.0,
    })
}

#[inline]
fn line_distance(c: &Vector3<f64>, dir: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
    let d = p - c;
    (d - d.dot(dir) * dir).norm()
}

fn residual_stats(d: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut n, mut s, mut m) = (0usize, 0.0, 0.0f64);
    for x in d {
        n += 1;
        s += x * x;
        m = m.max(x);
    }
    ((s / n.max(1) as f64).sqrt(), m)
}

/// Signs the direction so that the joint value increases with the motion (right-hand rule for
/// a revolute joint), from the least-squares slope over all points; sets the span.
fn orient(fit: &mut AxisFit, points: &[Vector3<f64>], values: Option<&[f64]>) {
    let order = order_of(points.len(), values);
    let key = |k: usize, i: usize| values.map_or(k as f64, |v| v[i]);
    // Position of each point along the motion: unwrapped angle or distance along the line.
    let mut pos = Vec::with_capacity(points.len());
    match fit.kind {
        JointKind::Revolute => {
            let angles = match &fit.motion {
                Some(m) => m.clone(),
                None => position_angles(fit, points),
            };
            let unwrapped = unwrap_in_order(&angles, &order);
            pos.extend(order.iter().map(|&i| unwrapped[i]));
        }
        JointKind::Prismatic => {
            for &i in &order {
                pos.push((points[i] - fit.point).dot(&fit.direction));
            }
        }
    }
    let n = pos.len() as f64;
    let (mk, mp) = order
        .iter()
        .enumerate()
        .fold((0.0, 0.0), |(a, b), (k, &i)| (a + key(k, i), b + pos[k]));
    let (mk, mp) = (mk / n, mp / n);
    let slope: f64 = order
        .iter()
        .enumerate()
        .map(|(k, &i)| (key(k, i) - mk) * (pos[k] - mp))
        .sum();
    if slope < 0.0 {
        fit.direction = -fit.direction;
        if let Some(m) = &mut fit.motion {
            m.iter_mut().for_each(|a| *a = -*a);
        }
    }
    let (lo, hi) = pos
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    fit.span = match fit.kind {
        JointKind::Revolute => (hi - lo).min(std::f64::consts::TAU),
        JointKind::Prismatic => hi - lo,
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use levenberg_marquardt::LeastSquaresProblem;
    use rand::SeedableRng;

    fn arc(
        centre: Vector3<f64>,
        axis: Vector3<f64>,
        r: f64,
        span: f64,
        n: usize,
        sigma: f64,
        seed: u64,
    ) -> Vec<Vector3<f64>> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        crate::synth::arc(&centre, &axis, r, span, n, sigma, &mut rng)
    }

    const AUTO: FitOptions = FitOptions {
        kind: KindChoice::Auto,
        robust: false,
    };

    #[test]
    fn exact_arc_gives_exact_axis_with_right_hand_sign() {
        let axis = Vector3::new(0.2, -0.5, 0.8).normalize();
        let c = Vector3::new(1.0, -2.0, 0.5);
        let pts = arc(c, axis, 0.3, 1.0, 12, 0.0, 0);
        let f = fit_axis(&pts, None, AUTO).unwrap();
        assert_eq!(f.kind, JointKind::Revolute);
        assert!((f.direction - axis).norm() < 1e-12, "{}", f.direction);
        assert!((f.point - c).norm() < 1e-12);
        assert!((f.radius.unwrap() - 0.3).abs() < 1e-12);
        assert!((f.span - 1.0).abs() < 1e-9);
        // Reversed order flips the sign; joint values decreasing along the rows restore it.
        let rev: Vec<_> = pts.iter().rev().copied().collect();
        assert!((fit_axis(&rev, None, AUTO).unwrap().direction + axis).norm() < 1e-12);
        let q: Vec<f64> = (0..12).map(|i| -(i as f64)).collect();
        let f = fit_axis(&rev, Some(&q), AUTO).unwrap();
        assert!((f.direction - axis).norm() < 1e-12);
    }

    #[test]
    fn line_and_degenerate_inputs() {
        let d = Vector3::new(1.0, 2.0, -1.0).normalize();
        let pts: Vec<_> = (0..5)
            .map(|i| Vector3::new(0.1, 0.2, 0.3) + d * (i as f64 * 0.1))
            .collect();
        let f = fit_axis(&pts, None, AUTO).unwrap();
        assert_eq!(f.kind, JointKind::Prismatic, "{}", f.kind_reason);
        assert!((f.direction - d).norm() < 1e-12);
        assert!((f.span - 0.4).abs() < 1e-12);
        let revolute = FitOptions {
            kind: KindChoice::Revolute,
            robust: false,
        };
        let e = fit_axis(&pts, None, revolute).unwrap_err().to_string();
        assert!(e.contains("collinear"), "{e}");
        let e = fit_axis(&pts[..2], None, AUTO).unwrap_err().to_string();
        assert!(
            e.contains("at least 3 points") && e.contains("found 2"),
            "{e}"
        );
        let e = fit_axis(&pts[..3], None, revolute).unwrap_err().to_string();
        assert!(e.contains("at least 4 points, found 3"), "{e}");
        let same = vec![Vector3::new(1.0, 1.0, 1.0); 6];
        let e = fit_axis(&same, None, AUTO).unwrap_err().to_string();
        assert!(e.contains("coincide"), "{e}");
        // A 0.5 deg arc with 1 mm noise on a 0.1 m radius cannot give the axis.
        let pts = arc(
            Vector3::zeros(),
            Vector3::z(),
            0.1,
            0.5f64.to_radians(),
            10,
            1e-3,
            3,
        );
        let e = fit_axis(&pts, None, revolute).unwrap_err().to_string();
        assert!(
            e.contains("do not determine the axis") && e.contains("uncertainty"),
            "{e}"
        );
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let pts = arc(
            Vector3::new(0.1, 0.0, 0.2),
            Vector3::y(),
            0.2,
            2.0,
            8,
            0.01,
            5,
        );
        let start = Circle {
            centre: Vector3::new(0.12, 0.01, 0.18),
            normal: Vector3::new(0.1, 1.0, 0.05).normalize(),
            radius: 0.19,
        };
        let mut p = Compressed::new(CircleProblem::new(&pts, &start));
        p.set_params(&Vector6::new(0.12, 0.01, 0.18, 0.03, -0.02, 0.19));
        // Gradient of |r|^2 is 2 J^T r, in compressed form as in full.
        let grad = 2.0 * p.jacobian().unwrap().transpose() * p.residuals().unwrap();
        let x0 = p.params();
        let f = |p: &mut Compressed<CircleProblem, 6>, x: Vector6<f64>| {
            p.set_params(&x);
            p.residuals().unwrap().norm_squared()
        };
        for k in 0..6 {
            let h = 1e-6;
            let mut x = x0;
            x[k] += h;
            let fp = f(&mut p, x);
            x[k] -= 2.0 * h;
            let fm = f(&mut p, x);
            let fd = (fp - fm) / (2.0 * h);
            assert!(
                (fd - grad[k]).abs() < 1e-7 * (1.0 + grad[k].abs()),
                "{k}: {fd} vs {}",
                grad[k]
            );
        }
    }

    #[test]
    fn robust_fit_rejects_outliers() {
        let mut pts = arc(Vector3::zeros(), Vector3::x(), 0.1, 2.0, 60, 2e-4, 9);
        let bad = [3usize, 17, 40, 41];
        for &i in &bad {
            pts[i] += Vector3::new(0.02, -0.03, 0.01);
        }
        let plain = fit_axis(&pts, None, AUTO).unwrap();
        let robust = fit_axis(
            &pts,
            None,
            FitOptions {
                kind: KindChoice::Auto,
                robust: true,
            },
        )
        .unwrap();
        assert_eq!(robust.rejected, bad);
        let err = |f: &AxisFit| f.direction.angle(&Vector3::x());
        assert!(err(&robust) < 3.0 * robust.direction_sigma + 1e-6);
        assert!(err(&plain) > 5.0 * err(&robust));
    }

    #[test]
    fn taubin_and_geometric_beat_kasa_on_a_partial_arc() {
        let (mut kasa, mut geo) = (0.0, 0.0);
        for seed in 0..40 {
            let pts = arc(
                Vector3::zeros(),
                Vector3::z(),
                0.1,
                90f64.to_radians(),
                50,
                3e-3,
                seed,
            );
            kasa += algebraic_circle(&pts, Algebraic::Kasa).unwrap().radius - 0.1;
            geo += geometric_circle(&pts).unwrap().circle.radius - 0.1;
        }
        let (kasa, geo) = (kasa / 40.0, geo / 40.0);
        assert!(kasa < -4e-3, "Kasa bias {kasa}");
        assert!(geo.abs() < 1e-3, "geometric bias {geo}");
    }
}
