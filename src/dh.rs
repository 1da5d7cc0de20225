//! Denavit–Hartenberg links (standard convention, the paper's Eq. A1):
//! `T = Trans_z(b) Rot_z(theta) Trans_x(a) Rot_x(alpha)`.
//!
//! The joint variable `q` adds to `theta` for a revolute joint and to `b` for a prismatic one.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Revolute or prismatic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotates about its z axis: the variable is an angle (rad).
    Revolute,
    /// Slides along its z axis: the variable is a length (m).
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

/// One DH link with its joint: fixed parameters, offset and limits of the variable (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name, unique within its leg (e.g. `theta1`, `b2`).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Link length along x (m).
    pub a: f64,
    /// Link twist about x (rad).
    pub alpha: f64,
    /// Offset along z (m); for a prismatic joint the variable adds to it.
    pub b: f64,
    /// Angle about z (rad); for a revolute joint the variable adds to it.
    pub theta: f64,
    /// Lower limit of the joint variable (rad or m).
    pub min: f64,
    /// Upper limit of the joint variable (rad or m).
    pub max: f64,
    trig: Trig,
}

/// The link twist alpha in the form [`Affine::then_link`] applies it: the axis-aligned twists
/// (0, +-90, 180 deg, to within 1e-15 of sine or cosine, the rounding of the angle in radians)
/// are exact column swaps, with no multiplication.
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
        const ROUNDING: f64 = 1e-15;
        let (sa, ca) = alpha.sin_cos();
        if sa.abs() < ROUNDING {
            if ca > 0.0 {
                LinkTwist::Zero
            } else {
                LinkTwist::Half
            }
        } else if ca.abs() < ROUNDING {
            if sa > 0.0 {
                LinkTwist::Quarter
            } else {
                LinkTwist::MinusQuarter
            }
        } else {
            LinkTwist::General { sa, ca }
        }
    }
}

/// The fixed angles in the form the link transform uses, with the angles they were computed
/// for (so a joint whose public fields were changed afterwards still computes right, only
/// slower).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Trig {
    alpha: f64,
    twist: LinkTwist,
    theta: f64,
    st: f64,
    ct: f64,
}

impl Trig {
    fn new(alpha: f64, theta: f64) -> Self {
        let (st, ct) = theta.sin_cos();
        Trig {
            alpha,
            twist: LinkTwist::new(alpha),
            theta,
            st,
            ct,
        }
    }
}

impl Joint {
    /// A joint from its DH parameters (SI) and variable limits.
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
        Joint {
            name: name.into(),
            kind,
            a,
            alpha,
            b,
            theta,
            min,
            max,
            trig: Trig::new(alpha, theta),
        }
    }

    /// A revolute joint with unbounded variable.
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

    /// A prismatic joint with unbounded variable.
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

    /// The link transform from frame i-1 to frame i for joint variable `q`.
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        let mut f = Affine::identity();
        f.then_link(self, q);
        f.to_isometry()
    }

    /// The link's twist, (sin, cos) of its theta and its offset b for joint variable `q`.
    #[inline]
    fn angles(&self, q: f64) -> (LinkTwist, f64, f64, f64) {
        let t = &self.trig;
        let twist = if self.alpha == t.alpha {
            t.twist
        } else {
            LinkTwist::new(self.alpha)
        };
        match self.kind {
            JointKind::Revolute => {
                let (st, ct) = libm::sincos(self.theta + q);
                (twist, st, ct, self.b)
            }
            JointKind::Prismatic => {
                let (st, ct) = if self.theta == t.theta {
                    (t.st, t.ct)
                } else {
                    self.theta.sin_cos()
                };
                (twist, st, ct, self.b + q)
            }
        }
    }

    /// Whether `q` is within the limits, with a tolerance relative to the range.
    pub fn within_limits(&self, q: f64) -> bool {
        let tol = 1e-9 * (1.0 + (self.max - self.min).abs().min(1e6));
        q >= self.min - tol && q <= self.max + tol
    }
}

/// A rigid transform as rotation matrix and translation: what chains of DH links are composed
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

    /// `self = self * other`.
    #[inline]
    pub fn then(&mut self, other: &Affine) {
        self.p += self.r * other.p;
        self.r *= other.r;
    }

    /// `self = self * T_link(q)`, with the DH link's structure used to save work.
    #[inline]
    pub fn then_link(&mut self, joint: &Joint, q: f64) {
        let (twist, st, ct, b) = joint.angles(q);
        let (c0, c1, c2) = (
            self.r.column(0).into_owned(),
            self.r.column(1).into_owned(),
            self.r.column(2).into_owned(),
        );
        // Rot_z(theta): x' = ct c0 + st c1, y' = -st c0 + ct c1; then Rot_x(alpha):
        // y'' = ca y' + sa c2, z'' = ca c2 - sa y'.
        let x = c0 * ct + c1 * st;
        let y = c1 * ct - c0 * st;
        self.p += c2 * b + x * joint.a;
        let (y, z) = match twist {
            LinkTwist::Zero => (y, c2),
            LinkTwist::Quarter => (c2, -y),
            LinkTwist::MinusQuarter => (-c2, y),
            LinkTwist::Half => (-y, -c2),
            LinkTwist::General { sa, ca } => (y * ca + c2 * sa, c2 * ca - y * sa),
        };
        self.r = Matrix3::from_columns(&[x, y, z]);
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

    #[test]
    fn a_joint_edited_after_construction_uses_its_new_angles() {
        let mut j = Joint::prismatic("b", 0.1, 0.0, 0.0, 0.0);
        j.alpha = std::f64::consts::FRAC_PI_2;
        j.theta = 0.3;
        let m = j.transform(0.25).to_homogeneous();
        assert_relative_eq!(m, dh_matrix(0.3, 0.25, 0.1, j.alpha), epsilon = 1e-15);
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
