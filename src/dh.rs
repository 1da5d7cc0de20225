//! One joint of a leg: a fixed link transform and a motion about or along the joint axis.
//!
//! Three ways to write the link, named per leg in the model file:
//!
//! - standard DH (the paper's Eq. A1) with Hayati's beta for nearly parallel axes:
//!   `T = Trans_z(b) Rot_z(theta) Trans_x(a) Rot_x(alpha) Rot_y(beta)`, beta 0 by default;
//! - modified DH (Craig): `T = Rot_x(alpha_{i-1}) Trans_x(a_{i-1}) Rot_z(theta) Trans_z(d)`;
//! - general (as in URDF): a fixed `origin` isometry, then the motion about / along a unit
//!   `axis` of the frame it leads to.
//!
//! The joint variable `q` adds to `theta` (revolute) or to `b` / `d` (prismatic); in the general
//! form it is the angle about / distance along `axis`.

use crate::units::sin_cos_exact;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

/// Revolute or prismatic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotates about its axis: the variable is an angle (rad).
    Revolute,
    /// Slides along its axis: the variable is a length (m).
    Prismatic,
}

impl JointKind {
    /// `"revolute"` or `"prismatic"`.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// Standard DH parameters of one link (SI), with Hayati's beta about the new y axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dh {
    /// Link length along x (m).
    pub a: f64,
    /// Link twist about x (rad).
    pub alpha: f64,
    /// Offset along z (m); for a prismatic joint the variable adds to it.
    pub b: f64,
    /// Angle about z (rad); for a revolute joint the variable adds to it.
    pub theta: f64,
    /// Hayati's angle about the new y axis (rad), 0 for plain DH.
    pub beta: f64,
}

/// Modified (Craig's) DH parameters of one joint (SI): the row of joint i holds
/// `a_{i-1}`, `alpha_{i-1}`, `theta_i`, `d_i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mdh {
    /// Link length `a_{i-1}` along the previous x axis (m).
    pub a: f64,
    /// Link twist `alpha_{i-1}` about the previous x axis (rad).
    pub alpha: f64,
    /// Angle about z (rad); for a revolute joint the variable adds to it.
    pub theta: f64,
    /// Offset along z (m); for a prismatic joint the variable adds to it.
    pub d: f64,
}

impl Dh {
    /// The part of the link before the motion: `Trans_z(b) Rot_z(theta)` (which commutes with it).
    pub fn head(&self) -> Affine {
        Affine::translation(Vector3::new(0.0, 0.0, self.b)).compose(&Affine::rot_z(self.theta))
    }

    /// The part of the link after the motion: `Trans_x(a) Rot_x(alpha) Rot_y(beta)`.
    pub fn tail(&self) -> Affine {
        Affine::translation(Vector3::new(self.a, 0.0, 0.0))
            .compose(&Affine::rot_x(self.alpha))
            .compose(&Affine::rot_y(self.beta))
    }
}

impl Mdh {
    /// The fixed transform before the motion: `Rot_x(alpha) Trans_x(a) Rot_z(theta) Trans_z(d)`.
    pub fn origin(&self) -> Affine {
        Affine::rot_x(self.alpha)
            .compose(&Affine::translation(Vector3::new(self.a, 0.0, 0.0)))
            .compose(&Affine::rot_z(self.theta))
            .compose(&Affine::translation(Vector3::new(0.0, 0.0, self.d)))
    }
}

/// How a joint's link is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Link {
    /// Standard DH with beta.
    Standard(Dh),
    /// Modified DH.
    Modified(Mdh),
    /// A fixed origin, then the motion about / along `axis` (a unit vector of the frame the
    /// origin leads to).
    General {
        /// Previous frame -> joint frame at zero joint value.
        origin: Isometry3<f64>,
        /// The joint axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
}

impl Link {
    /// The form the link is written in.
    pub fn convention(&self) -> Convention {
        match self {
            Link::Standard(_) => Convention::Standard,
            Link::Modified(_) => Convention::Modified,
            Link::General { .. } => Convention::General,
        }
    }
}

/// A link form, as the model file's `dh_convention` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// Standard DH (with Hayati's beta).
    Standard,
    /// Modified (Craig's) DH.
    Modified,
    /// Origin and axis per joint.
    General,
}

impl Convention {
    /// Every form, in the order the model file names them.
    pub const ALL: [Convention; 3] = [
        Convention::Standard,
        Convention::Modified,
        Convention::General,
    ];

    /// `"standard"`, `"modified"` or `"general"`.
    pub fn name(self) -> &'static str {
        match self {
            Convention::Standard => "standard",
            Convention::Modified => "modified",
            Convention::General => "general",
        }
    }

    /// The form named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }
}

impl std::fmt::Display for Convention {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The link twist alpha in the form [`Affine::then_link`] applies it: the axis-aligned twists
/// (0, +-90, 180 deg) are exact column swaps, with no multiplication.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LinkTwist {
    Zero,
    Quarter,
    MinusQuarter,
    Half,
    General { sa: f64, ca: f64 },
}

impl LinkTwist {
    fn new(alpha: f64) -> Self {
        match sin_cos_exact(alpha) {
            (0.0, c) if c > 0.0 => LinkTwist::Zero,
            (0.0, _) => LinkTwist::Half,
            (s, 0.0) if s > 0.0 => LinkTwist::Quarter,
            (_, 0.0) => LinkTwist::MinusQuarter,
            (sa, ca) => LinkTwist::General { sa, ca },
        }
    }
}

/// What the link transform is computed from, prepared once when the joint is built.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Prepared {
    /// Standard DH: the twist, (sin, cos) of theta, and (sin, cos) of beta unless it is 0.
    Standard {
        twist: LinkTwist,
        a: f64,
        b: f64,
        theta: f64,
        st: f64,
        ct: f64,
        beta: Option<(f64, f64)>,
    },
    /// Origin then motion: the origin as a matrix (and whether it rotates), and the axis.
    Origin {
        origin: Affine,
        rotates: bool,
        axis: Axis,
    },
}

/// A joint axis in its joint frame: a coordinate axis (either sign), whose motion turns two
/// columns (or moves along one) with no matrix product, or any other unit vector.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Axis {
    /// `sign` times the x (0), y (1) or z (2) axis.
    Coordinate { index: usize, sign: f64 },
    /// Any other unit vector.
    General(Vector3<f64>),
}

impl Axis {
    fn new(u: Vector3<f64>) -> Self {
        let index = (0..3).find(|&i| u[i].abs() == 1.0);
        match index {
            Some(index) if (0..3).all(|k| k == index || u[k] == 0.0) => Axis::Coordinate {
                index,
                sign: u[index],
            },
            _ => Axis::General(u),
        }
    }

    /// The axis in the frame whose rotation is `r`.
    fn in_frame(&self, r: &Matrix3<f64>) -> Vector3<f64> {
        match *self {
            Axis::Coordinate { index, sign } => r.column(index) * sign,
            Axis::General(u) => r * u,
        }
    }
}

impl Prepared {
    fn origin(origin: Affine, axis: Vector3<f64>) -> Self {
        Prepared::Origin {
            origin,
            rotates: origin.r != Matrix3::identity(),
            axis: Axis::new(axis),
        }
    }

    fn new(link: &Link) -> Self {
        match *link {
            Link::Standard(d) => {
                let (st, ct) = sin_cos_exact(d.theta);
                let beta = (d.beta != 0.0).then(|| sin_cos_exact(d.beta));
                Prepared::Standard {
                    twist: LinkTwist::new(d.alpha),
                    a: d.a,
                    b: d.b,
                    theta: d.theta,
                    st,
                    ct,
                    beta,
                }
            }
            Link::Modified(m) => Prepared::origin(m.origin(), Vector3::z()),
            Link::General { origin, axis } => {
                Prepared::origin(Affine::from_isometry(&origin), axis.into_inner())
            }
        }
    }
}

/// One joint of a leg: its link, kind and the limits of its variable (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name, unique within its leg (e.g. `theta1`, `b2`).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Lower limit of the joint variable (rad or m).
    pub min: f64,
    /// Upper limit of the joint variable (rad or m).
    pub max: f64,
    link: Link,
    prepared: Prepared,
}

impl Joint {
    /// A standard-DH joint (beta 0) from its DH parameters (SI) and variable limits.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        kind: JointKind,
        a: f64,
        alpha: f64,
        b: f64,
        theta: f64,
        min: f64,
        max: f64,
    ) -> Self {
        let dh = Dh {
            a,
            alpha,
            b,
            theta,
            beta: 0.0,
        };
        Self::with_link(name, kind, Link::Standard(dh), min, max)
    }

    /// A joint from any form of link and its variable limits.
    pub fn with_link(
        name: impl Into<String>,
        kind: JointKind,
        link: Link,
        min: f64,
        max: f64,
    ) -> Self {
        Joint {
            name: name.into(),
            kind,
            min,
            max,
            prepared: Prepared::new(&link),
            link,
        }
    }

    /// A revolute standard-DH joint with unbounded variable.
    pub fn revolute(name: impl Into<String>, a: f64, alpha: f64, b: f64, theta: f64) -> Self {
        Self::new(
            name,
            JointKind::Revolute,
            a,
            alpha,
            b,
            theta,
            f64::NEG_INFINITY,
            f64::INFINITY,
        )
    }

    /// A prismatic standard-DH joint with unbounded variable.
    pub fn prismatic(name: impl Into<String>, a: f64, alpha: f64, b: f64, theta: f64) -> Self {
        Self::new(
            name,
            JointKind::Prismatic,
            a,
            alpha,
            b,
            theta,
            f64::NEG_INFINITY,
            f64::INFINITY,
        )
    }

    /// The link, in the form it was given.
    pub fn link(&self) -> &Link {
        &self.link
    }

    /// The standard-DH parameters, when the link is written in standard DH.
    pub fn dh(&self) -> Option<&Dh> {
        match &self.link {
            Link::Standard(d) => Some(d),
            _ => None,
        }
    }

    /// The same joint with another link (name, kind and limits kept).
    pub fn relinked(&self, link: Link) -> Self {
        Self::with_link(self.name.clone(), self.kind, link, self.min, self.max)
    }

    /// The joint's axis when its link starts from frame `start`: a point on it and its unit
    /// direction (the z axis of `start` in standard DH; the axis after the origin otherwise).
    pub fn axis_from(&self, start: &Affine) -> (Vector3<f64>, Vector3<f64>) {
        match &self.prepared {
            Prepared::Standard { .. } => (start.p, start.r.column(2).into_owned()),
            Prepared::Origin {
                origin,
                rotates,
                axis,
            } => {
                let mut t = *start;
                t.then_origin(origin, *rotates);
                (t.p, axis.in_frame(&t.r))
            }
        }
    }

    /// The link transform from frame i-1 to frame i for joint variable `q`.
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        let mut f = Affine::identity();
        f.then_link(self, q);
        f.to_isometry()
    }

    /// Whether `q` is within the limits, with a tolerance relative to the range.
    pub fn within_limits(&self, q: f64) -> bool {
        let tol = 1e-9 * (1.0 + (self.max - self.min).abs().min(1e6));
        q >= self.min - tol && q <= self.max + tol
    }
}

/// A rigid transform as rotation matrix and translation: what chains of links are composed
/// in (exact for axis-aligned frames, cheap to compose), turned into an [`Isometry3`] at the end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation.
    pub p: Vector3<f64>,
}

impl Affine {
    /// The identity.
    pub fn identity() -> Self {
        Affine {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        }
    }

    /// From an isometry.
    pub fn from_isometry(t: &Isometry3<f64>) -> Self {
        Affine {
            r: *t.rotation.to_rotation_matrix().matrix(),
            p: t.translation.vector,
        }
    }

    /// As an isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.p),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.r)),
        )
    }

    /// A translation.
    pub fn translation(p: Vector3<f64>) -> Self {
        Affine {
            r: Matrix3::identity(),
            p,
        }
    }

    /// A rotation about x (axis-aligned angles exact, see [`sin_cos_exact`](crate::units::sin_cos_exact)).
    pub fn rot_x(angle: f64) -> Self {
        let (s, c) = sin_cos_exact(angle);
        Self::rotation(Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c))
    }

    /// A rotation about y (axis-aligned angles exact).
    pub fn rot_y(angle: f64) -> Self {
        let (s, c) = sin_cos_exact(angle);
        Self::rotation(Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c))
    }

    /// A rotation about z (axis-aligned angles exact).
    pub fn rot_z(angle: f64) -> Self {
        let (s, c) = sin_cos_exact(angle);
        Self::rotation(Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0))
    }

    fn rotation(r: Matrix3<f64>) -> Self {
        Affine {
            r,
            p: Vector3::zeros(),
        }
    }

    /// `self * other`.
    pub fn compose(&self, other: &Affine) -> Affine {
        let mut t = *self;
        t.then(other);
        t
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Affine {
        let r = self.r.transpose();
        Affine {
            r,
            p: -(r * self.p),
        }
    }

    /// `self = self * other`.
    #[inline]
    pub fn then(&mut self, other: &Affine) {
        self.p += self.r * other.p;
        self.r *= other.r;
    }

    /// `self = self * T_link(q)`, with the link's structure used to save work.
    #[inline]
    pub fn then_link(&mut self, joint: &Joint, q: f64) {
        match &joint.prepared {
            Prepared::Standard {
                twist,
                a,
                b,
                theta,
                st,
                ct,
                beta,
            } => {
                let (st, ct, b) = match joint.kind {
                    JointKind::Revolute => {
                        let (st, ct) = libm::sincos(theta + q);
                        (st, ct, *b)
                    }
                    JointKind::Prismatic => (*st, *ct, b + q),
                };
                self.then_standard(*twist, st, ct, b, *a);
                if let Some((sb, cb)) = beta {
                    // Rot_y(beta): x' = cb x - sb z, z' = sb x + cb z.
                    let (x, z) = (self.r.column(0).into_owned(), self.r.column(2).into_owned());
                    self.r.set_column(0, &(x * *cb - z * *sb));
                    self.r.set_column(2, &(x * *sb + z * *cb));
                }
            }
            Prepared::Origin {
                origin,
                rotates,
                axis,
            } => {
                self.then_origin(origin, *rotates);
                self.then_motion(joint.kind, axis, q);
            }
        }
    }

    /// `self = self * T_link(q)` as [`Affine::then_link`], returning the joint's axis as
    /// [`Joint::axis_from`] gives it from the frame before (the link's origin composed once).
    #[inline]
    pub fn then_link_axis(&mut self, joint: &Joint, q: f64) -> (Vector3<f64>, Vector3<f64>) {
        match &joint.prepared {
            Prepared::Standard { .. } => {
                let axis = (self.p, self.r.column(2).into_owned());
                self.then_link(joint, q);
                axis
            }
            Prepared::Origin {
                origin,
                rotates,
                axis,
            } => {
                self.then_origin(origin, *rotates);
                let along = (self.p, axis.in_frame(&self.r));
                self.then_motion(joint.kind, axis, q);
                along
            }
        }
    }

    /// `self = self * Trans_z(b) Rot_z(theta) Trans_x(a) Rot_x(alpha)`, theta as (sin, cos).
    #[inline]
    fn then_standard(&mut self, twist: LinkTwist, st: f64, ct: f64, b: f64, a: f64) {
        let (c0, c1, c2) = (
            self.r.column(0).into_owned(),
            self.r.column(1).into_owned(),
            self.r.column(2).into_owned(),
        );
        // Rot_z(theta): x' = ct c0 + st c1, y' = -st c0 + ct c1; then Rot_x(alpha):
        // y'' = ca y' + sa c2, z'' = ca c2 - sa y'.
        let x = c0 * ct + c1 * st;
        let y = c1 * ct - c0 * st;
        self.p += c2 * b + x * a;
        let (y, z) = match twist {
            LinkTwist::Zero => (y, c2),
            LinkTwist::Quarter => (c2, -y),
            LinkTwist::MinusQuarter => (-c2, y),
            LinkTwist::Half => (-y, -c2),
            LinkTwist::General { sa, ca } => (y * ca + c2 * sa, c2 * ca - y * sa),
        };
        self.r = Matrix3::from_columns(&[x, y, z]);
    }

    /// `self = self * origin`, the rotation's product skipped when it is the identity.
    #[inline]
    fn then_origin(&mut self, origin: &Affine, rotates: bool) {
        if rotates {
            self.then(origin);
        } else {
            self.p += self.r * origin.p;
        }
    }

    /// `self = self * motion(q)`: rotation about / translation along `axis`.
    #[inline]
    fn then_motion(&mut self, kind: JointKind, axis: &Axis, q: f64) {
        match (kind, *axis) {
            (JointKind::Prismatic, Axis::Coordinate { index, sign }) => {
                self.p += self.r.column(index) * (sign * q)
            }
            (JointKind::Prismatic, Axis::General(u)) => self.p += self.r * u * q,
            (JointKind::Revolute, Axis::Coordinate { index, sign }) => {
                // about axis k the columns k+1 and k+2 (cyclically) turn as x and y about z
                let (s, c) = libm::sincos(sign * q);
                let (i, k) = ((index + 1) % 3, (index + 2) % 3);
                let (x, y) = (self.r.column(i).into_owned(), self.r.column(k).into_owned());
                self.r.set_column(i, &(x * c + y * s));
                self.r.set_column(k, &(y * c - x * s));
            }
            (JointKind::Revolute, Axis::General(u)) => {
                let rot = Rotation3::from_axis_angle(&Unit::new_unchecked(u), q);
                self.r *= rot.matrix();
            }
        }
    }
}

/// The pose of the last frame of a chain relative to its base frame, for joint values `q`.
pub fn chain(joints: &[Joint], q: &[f64]) -> Isometry3<f64> {
    let mut f = Affine::identity();
    for (j, &qi) in joints.iter().zip(q) {
        f.then_link(j, qi);
    }
    f.to_isometry()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Matrix4, Vector3};

    /// Eq. A1 written out as a matrix.
    fn dh_matrix(theta: f64, b: f64, a: f64, alpha: f64) -> Matrix4<f64> {
        let (st, ct) = theta.sin_cos();
        let (sa, ca) = alpha.sin_cos();
        Matrix4::new(
            ct,
            -st * ca,
            st * sa,
            a * ct, //
            st,
            ct * ca,
            -ct * sa,
            a * st, //
            0.0,
            sa,
            ca,
            b, //
            0.0,
            0.0,
            0.0,
            1.0,
        )
    }

    #[test]
    fn link_matches_the_matrix_of_eq_a1() {
        for &(theta, b, a, alpha) in &[
            (0.3, 0.1, 0.2, 1.1),
            (-2.0, -0.5, 0.0, -1.57),
            (3.1, 0.0, 1.0, 0.0),
            // the axis-aligned twists, taken as exact column swaps
            (0.7, 0.2, 0.3, std::f64::consts::FRAC_PI_2),
            (-1.2, 0.1, 0.0, -std::f64::consts::FRAC_PI_2),
            (2.2, -0.3, 0.4, std::f64::consts::PI),
            (0.4, 0.0, 0.5, 90f64.to_radians()),
        ] {
            let j = Joint::revolute("j", a, alpha, b, 0.0);
            let m = j.transform(theta).to_homogeneous();
            assert_relative_eq!(m, dh_matrix(theta, b, a, alpha), epsilon = 1e-15);
        }
    }

    /// Elementary transforms as 4x4 matrices, multiplied out: an evaluation independent of
    /// the link code's column arithmetic.
    fn rot(axis: Vector3<f64>, angle: f64) -> Matrix4<f64> {
        Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle).to_homogeneous()
    }
    fn trans(v: Vector3<f64>) -> Matrix4<f64> {
        Matrix4::new_translation(&v)
    }

    #[test]
    fn hayati_beta_is_a_rotation_about_the_new_y_axis() {
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        for &(kind, a, alpha, b, theta, beta, q) in &[
            (JointKind::Revolute, 0.3, 0.02, 0.1, 0.4, 0.015, 0.7),
            (
                JointKind::Revolute,
                0.0,
                std::f64::consts::FRAC_PI_2,
                -0.2,
                0.0,
                -0.3,
                -1.1,
            ),
            (JointKind::Prismatic, 0.2, -0.5, 0.05, 1.3, 2.0, 0.35),
            (
                JointKind::Revolute,
                1.0,
                0.0,
                0.0,
                0.0,
                std::f64::consts::FRAC_PI_2,
                0.2,
            ),
        ] {
            let link = Link::Standard(Dh {
                a,
                alpha,
                b,
                theta,
                beta,
            });
            let j = Joint::with_link("j", kind, link, f64::NEG_INFINITY, f64::INFINITY);
            let (tq, bq) = match kind {
                JointKind::Revolute => (theta + q, b),
                JointKind::Prismatic => (theta, b + q),
            };
            let expected = trans(z * bq) * rot(z, tq) * trans(x * a) * rot(x, alpha) * rot(y, beta);
            assert_relative_eq!(j.transform(q).to_homogeneous(), expected, epsilon = 1e-15);
        }
        // beta 0 is plain DH
        let plain = Joint::revolute("j", 0.3, 0.2, 0.1, 0.4);
        let zero = plain.relinked(Link::Standard(Dh {
            beta: 0.0,
            ..*plain.dh().unwrap()
        }));
        assert_eq!(plain.transform(0.9), zero.transform(0.9));
    }

    #[test]
    fn modified_and_general_links_match_their_matrix_products() {
        let (x, z) = (Vector3::x(), Vector3::z());
        for &(kind, a, alpha, theta, d, q) in &[
            (JointKind::Revolute, 0.3, 0.4, 0.1, 0.2, 0.9),
            (
                JointKind::Prismatic,
                -0.1,
                -std::f64::consts::FRAC_PI_2,
                0.7,
                0.05,
                0.3,
            ),
            (
                JointKind::Revolute,
                0.0,
                std::f64::consts::PI,
                -2.0,
                0.0,
                -0.4,
            ),
        ] {
            let j = Joint::with_link(
                "j",
                kind,
                Link::Modified(Mdh { a, alpha, theta, d }),
                f64::NEG_INFINITY,
                f64::INFINITY,
            );
            let (tq, dq) = match kind {
                JointKind::Revolute => (theta + q, d),
                JointKind::Prismatic => (theta, d + q),
            };
            let expected = rot(x, alpha) * trans(x * a) * rot(z, tq) * trans(z * dq);
            assert_relative_eq!(j.transform(q).to_homogeneous(), expected, epsilon = 1e-15);
        }
        // a rotated origin and one that only translates; a general axis and the six
        // coordinate axes (turned as two columns)
        let rotated = Isometry3::from_parts(
            Translation3::new(0.1, -0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
        );
        let shifted = Isometry3::translation(0.1, -0.2, 0.3);
        let axes = [
            Vector3::new(0.2, -0.5, 0.8),
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            -Vector3::x(),
            -Vector3::y(),
            -Vector3::z(),
        ];
        for (origin, axis) in [rotated, shifted]
            .into_iter()
            .flat_map(|o| axes.map(|a| (o, a)))
        {
            let u = Unit::new_normalize(axis);
            let link = Link::General { origin, axis: u };
            let inf = f64::INFINITY;
            let r = Joint::with_link("r", JointKind::Revolute, link, -inf, inf);
            let p = Joint::with_link("p", JointKind::Prismatic, link, -inf, inf);
            let o = origin.to_homogeneous();
            assert_relative_eq!(
                r.transform(0.6).to_homogeneous(),
                o * rot(axis, 0.6),
                epsilon = 1e-15
            );
            assert_relative_eq!(
                p.transform(0.6).to_homogeneous(),
                o * trans(u.into_inner() * 0.6),
                epsilon = 1e-15
            );
            // the axis in the frame the link starts from
            let start = Affine::from_isometry(&rotated);
            let (point, direction) = { start }.then_link_axis(&r, 0.6);
            let frame = rotated * origin;
            assert_relative_eq!(point, frame.translation.vector, epsilon = 1e-15);
            assert_relative_eq!(direction, frame.rotation * u.into_inner(), epsilon = 1e-15);
            assert_eq!(r.axis_from(&start), (point, direction));
        }
    }

    #[test]
    fn robotics_toolbox_prpr_vector() {
        // Robotics Toolbox for Python test: PrismaticDH(), RevoluteDH(), PrismaticDH(theta=2.0),
        // RevoluteDH() at q = [1, 2, 3, 4].
        let joints = [
            Joint::prismatic("q1", 0.0, 0.0, 0.0, 0.0),
            Joint::revolute("q2", 0.0, 0.0, 0.0, 0.0),
            Joint::prismatic("q3", 0.0, 0.0, 0.0, 2.0),
            Joint::revolute("q4", 0.0, 0.0, 0.0, 0.0),
        ];
        let t = chain(&joints, &[1.0, 2.0, 3.0, 4.0]);
        let r = t.rotation.to_rotation_matrix();
        let expected = nalgebra::Matrix3::new(
            -0.14550003,
            -0.98935825,
            0.0, //
            0.98935825,
            -0.14550003,
            0.0, //
            0.0,
            0.0,
            1.0,
        );
        assert_relative_eq!(*r.matrix(), expected, epsilon = 1e-8);
        assert_relative_eq!(
            t.translation.vector,
            Vector3::new(0.0, 0.0, 4.0),
            epsilon = 1e-15
        );
    }
}
