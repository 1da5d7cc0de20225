//! Denavit–Hartenberg links (standard convention, the paper's Eq. A1):
//! `T = Trans_z(b) Rot_z(theta) Trans_x(a) Rot_x(alpha)`.
//!
//! The joint variable `q` adds to `theta` for a revolute joint and to `b` for a prismatic one.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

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
    rot_x: UnitQuaternion<f64>,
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
            rot_x: rot_x(alpha),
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

    /// The same joint with limits on its variable.
    pub fn with_limits(mut self, min: f64, max: f64) -> Self {
        self.min = min;
        self.max = max;
        self
    }

    /// The link transform from frame i-1 to frame i for joint variable `q`.
    #[inline]
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        let (theta, b) = match self.kind {
            JointKind::Revolute => (self.theta + q, self.b),
            JointKind::Prismatic => (self.theta, self.b + q),
        };
        link(theta, b, self.a, &self.rot_x)
    }

    /// Whether `q` is within the limits, with a tolerance relative to the range.
    pub fn within_limits(&self, q: f64) -> bool {
        let tol = 1e-9 * (1.0 + (self.max - self.min).abs().min(1e6));
        q >= self.min - tol && q <= self.max + tol
    }
}

/// `Rot_x(alpha)` as a unit quaternion.
fn rot_x(alpha: f64) -> UnitQuaternion<f64> {
    let (s, c) = (0.5 * alpha).sin_cos();
    UnitQuaternion::new_unchecked(Quaternion::new(c, s, 0.0, 0.0))
}

/// `Trans_z(b) Rot_z(theta) Trans_x(a) Rot_x(alpha)` with `Rot_x(alpha)` given.
#[inline]
fn link(theta: f64, b: f64, a: f64, rx: &UnitQuaternion<f64>) -> Isometry3<f64> {
    let (sh, ch) = (0.5 * theta).sin_cos();
    let (s, c) = (2.0 * sh * ch, ch * ch - sh * sh);
    // Rot_z(theta) * Rot_x(alpha): (ch, 0, 0, sh) * (cx, sx, 0, 0)
    let (cx, sx) = (rx.w, rx.i);
    let q = Quaternion::new(ch * cx, ch * sx, sh * sx, sh * cx);
    Isometry3::from_parts(
        Translation3::new(a * c, a * s, b),
        UnitQuaternion::new_unchecked(q),
    )
}

/// The pose of the last frame of a chain relative to its base frame, for joint values `q`.
pub fn chain(joints: &[Joint], q: &[f64]) -> Isometry3<f64> {
    joints
        .iter()
        .zip(q)
        .fold(Isometry3::identity(), |t, (j, &qi)| t * j.transform(qi))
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
        ] {
            let j = Joint::revolute("j", a, alpha, b, 0.0);
            let m = j.transform(theta).to_homogeneous();
            assert_relative_eq!(m, dh_matrix(theta, b, a, alpha), epsilon = 1e-15);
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
