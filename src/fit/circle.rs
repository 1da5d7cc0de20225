//! Circles in 3D: the algebraic fits (Kasa, Taubin) in the points' plane and the geometric
//! fit, Levenberg–Marquardt on the orthogonal distances (Eq. 15, 16), with its covariance.

use super::*;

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

pub(super) fn algebraic_in_plane(
    points: &[Vector3<f64>],
    s: &Spread,
    method: Algebraic,
) -> Result<Circle> {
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
pub(super) struct Moments {
    xx: f64,
    yy: f64,
    xy: f64,
    xz: f64,
    yz: f64,
    zz: f64,
}

impl Moments {
    pub(super) fn of(
        points: &[Vector3<f64>],
        c: &Vector3<f64>,
        e1: &Vector3<f64>,
        e2: &Vector3<f64>,
    ) -> Self {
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
    pub(super) fn kasa(&self) -> (f64, f64, f64) {
        let det = self.xx * self.yy - self.xy * self.xy;
        let u = (self.xz * self.yy - self.yz * self.xy) / (2.0 * det);
        let v = (self.yz * self.xx - self.xz * self.xy) / (2.0 * det);
        (u, v, (u * u + v * v + self.xx + self.yy).sqrt())
    }

    /// Taubin's fit by Newton's method on its characteristic polynomial (Chernov).
    pub(super) fn taubin(&self) -> (f64, f64, f64) {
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
pub(super) struct CircleProblem<'a> {
    points: &'a [Vector3<f64>],
    n0: Vector3<f64>,
    t1: Vector3<f64>,
    t2: Vector3<f64>,
    x: Vector6<f64>,
}

impl<'a> CircleProblem<'a> {
    pub(super) fn new(points: &'a [Vector3<f64>], c: &Circle) -> Self {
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

    pub(super) fn circle(&self) -> Circle {
        let m = self.n0 + self.x[3] * self.t1 + self.x[4] * self.t2;
        Circle {
            centre: Vector3::new(self.x[0], self.x[1], self.x[2]),
            normal: m.normalize(),
            radius: self.x[5],
        }
    }

    /// The two residuals of a point and their gradients.
    #[inline]
    pub(super) fn rows(
        &self,
        c: &Circle,
        dn: &[Vector3<f64>; 2],
        p: &Vector3<f64>,
    ) -> [(f64, [f64; 6]); 2] {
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
    pub(super) fn normal_derivatives(&self, c: &Circle) -> [Vector3<f64>; 2] {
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
pub(super) fn circle_in(points: &[Vector3<f64>], s: &Spread) -> Result<CircleFit> {
    check_circle_points(points.len(), s)?;
    let start = algebraic_in_plane(points, s, Algebraic::Taubin)?;
    refine_circle(points, &start)
}

pub(super) fn refine_circle(points: &[Vector3<f64>], start: &Circle) -> Result<CircleFit> {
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

pub(super) fn check_circle_points(n: usize, s: &Spread) -> Result<()> {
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

pub(super) fn check_not_coincident(n: usize, s: &Spread) -> Result<()> {
    let rms = s.singular_values[0] / (n as f64).sqrt();
    if rms <= 1e-12 * (1.0 + s.centroid.norm()) {
        return Err(Error::geometry(format!(
            "all {n} points coincide (spread {rms:.3e} m around [{}] m): the joint did not move the point",
            fmt_values(s.centroid.as_slice())
        )));
    }
    Ok(())
}
