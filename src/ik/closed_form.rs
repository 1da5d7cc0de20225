//! The closed form of the Tarantula leg (RPRR in its frontal plane), found by probing the
//! leg's forward kinematics, so that it holds whatever convention describes the joints.
//!
//! A leg has this form when, in the trunk frame, its contact point and orientation are
//! `p(q) = o + R_A(q1) (u + q2 v) + R_A(q1 + q3) w` and `R(q) = R_A(q1 + q3) R0 Rot_k(q4)`:
//! joints 1 and 3 turn about parallel axes (direction `A`), joint 2 slides along `v`
//! perpendicular to them, and the contact point lies on the steering axis `k` of joint 4.
//! [`Rprr::detect`] measures `o, A, u, v, w, R0, k` with a few poses and accepts the form only
//! if it then reproduces the forward kinematics at many other joint values.

use crate::dh::JointKind;
use crate::fk::{self, Frame};
use crate::model::Leg;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector2, Vector3};
use std::f64::consts::FRAC_PI_2;

/// Geometry of an RPRR leg in the trunk frame (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Rprr {
    /// A point on the joint-1 axis (m).
    o: Vector3<f64>,
    /// Direction of the joint-1 and joint-3 axes.
    a: Vector3<f64>,
    /// In-plane basis: `e1`, `e2 = a x e1`.
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    /// `u`, `v`, `w` in the plane (m; `v` unit).
    u: Vector2<f64>,
    v: Vector2<f64>,
    w: Vector2<f64>,
    /// The component of `u + w` along `a`: the height of the leg's plane on the axis (m).
    along: f64,
    /// Tool orientation at q = 0.
    r0: Matrix3<f64>,
    /// Steering axis in the tool frame, and a unit vector normal to it.
    k: Vector3<f64>,
    m: Vector3<f64>,
    /// Steering axis in the trunk frame at q1 + q3 = 0, in the plane and along `a`.
    s0: Vector2<f64>,
    s0_along: f64,
}

/// The leg's joint values that put its contact at a point, before joint limits: up to two
/// branches of the prismatic joint, `q4` not included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Branches {
    /// `[q1, q2, q3]` per branch.
    pub q: [[f64; 3]; 2],
    /// Number of branches (0 when the point is out of reach).
    pub count: usize,
}

impl Rprr {
    /// The leg's RPRR geometry, or `None` when its chain does not have that form.
    pub fn detect(leg: &Leg) -> Option<Rprr> {
        let kinds = [
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Revolute,
            JointKind::Revolute,
        ];
        if leg.joints.len() != 4 || leg.joints.iter().zip(kinds).any(|(j, k)| j.kind != k) {
            return None;
        }
        let pose = |q: [f64; 4]| fk::tool_pose(leg, &q, Frame::Trunk);
        let zero = pose([0.0; 4]);
        let p0 = zero.translation.vector;
        let r0 = *zero.rotation.to_rotation_matrix().matrix();
        // joint 1: a rotation about A by exactly its value
        let a = turn_axis(&(pose([1.0, 0.0, 0.0, 0.0]).rotation * zero.rotation.inverse()))?;
        let centre = |q: [f64; 4]| {
            // the point c of the axis with (I - R_A(90 deg)) c = p(q) - R_A(90 deg) p0
            let quarter = Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(a), FRAC_PI_2);
            let m = Matrix3::identity() - quarter.matrix() + a * a.transpose();
            let rhs = pose(q).translation.vector - quarter * p0 + a * a.dot(&p0);
            m.try_inverse().map(|mi| mi * rhs)
        };
        let o = centre([FRAC_PI_2, 0.0, 0.0, 0.0])?;
        let c = centre([0.0, 0.0, FRAC_PI_2, 0.0])?;
        let a3 = turn_axis(&(pose([0.0, 0.0, 1.0, 0.0]).rotation * zero.rotation.inverse()))?;
        let v3 = pose([0.0, 1.0, 0.0, 0.0]).translation.vector - p0;
        let k = turn_axis(&(zero.rotation.inverse() * pose([0.0, 0.0, 0.0, 1.0]).rotation))?;
        if (a3 - a).norm() > 1e-9 || (v3.norm() - 1.0).abs() > 1e-9 || v3.dot(&a).abs() > 1e-9 {
            return None;
        }
        let e1 = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = (e1 - a * a.dot(&e1)).normalize();
        let e2 = a.cross(&e1);
        let plane = |x: Vector3<f64>| Vector2::new(x.dot(&e1), x.dot(&e2));
        let (u, w) = (c - o, p0 - c);
        let m = if k.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let m = (m - k * k.dot(&m)).normalize();
        let s0 = r0 * k;
        let rprr = Rprr {
            o,
            a,
            e1,
            e2,
            u: plane(u),
            v: plane(v3),
            w: plane(w),
            along: a.dot(&(u + w)),
            r0,
            k,
            m,
            s0: plane(s0),
            s0_along: a.dot(&s0),
        };
        rprr.reproduces(leg).then_some(rprr)
    }

    /// Whether the form gives the leg's forward kinematics at spread joint values.
    fn reproduces(&self, leg: &Leg) -> bool {
        let scale = 1.0 + self.u.norm() + self.w.norm() + self.o.norm();
        (0..24).all(|i| {
            let f = i as f64;
            let q = [
                (f * 0.731).sin() * 3.0,
                (f * 1.37).cos() * 0.8,
                (f * 2.11).sin() * 3.0,
                (f * 0.53).cos() * 6.0,
            ];
            let t = fk::tool_pose(leg, &q, Frame::Trunk);
            let (p, r) = self.pose(&q);
            (t.translation.vector - p).norm() <= 1e-12 * scale
                && (t.rotation.to_rotation_matrix().matrix() - r).abs().max() <= 1e-12
        })
    }

    /// Direction of the joint-1 and joint-3 axes (trunk frame).
    pub fn axis(&self) -> Vector3<f64> {
        self.a
    }

    /// The steering axis in the trunk frame once `q1 + q3 = phi`.
    pub fn steering(&self, phi: f64) -> Vector3<f64> {
        self.turn(phi) * self.r0 * self.k
    }

    /// The point of the joint-3 axis in the leg's plane for `q1`, `q2` (trunk frame, m).
    pub fn knee(&self, q1: f64, q2: f64) -> Vector3<f64> {
        let k = rot(q1) * (self.u + q2 * self.v);
        self.o + self.e1 * k.x + self.e2 * k.y
    }

    /// The steering axis in the tool frame.
    pub fn steering_axis(&self) -> Vector3<f64> {
        self.k
    }

    /// Contact position and orientation for `q` from the form (trunk frame).
    pub fn pose(&self, q: &[f64; 4]) -> (Vector3<f64>, Matrix3<f64>) {
        let q13 = q[0] + q[2];
        let p2 = rot(q[0]) * (self.u + q[1] * self.v) + rot(q13) * self.w;
        let p = self.o + self.e1 * p2.x + self.e2 * p2.y + self.a * self.along;
        (p, self.turn(q13) * self.r0 * turn_about(&self.k, q[3]))
    }

    /// Rotation about `A` by `angle` (trunk frame).
    fn turn(&self, angle: f64) -> Matrix3<f64> {
        turn_about(&self.a, angle)
    }

    /// The angle `phi = q1 + q3` that points the steering axis along `s` (trunk frame,
    /// unit), with the angle (rad) by which `s` leaves the cone the axis can reach.
    pub fn phi_for_axis(&self, s: &Vector3<f64>) -> Option<(f64, f64)> {
        let sp = Vector2::new(s.dot(&self.e1), s.dot(&self.e2));
        if sp.norm() < 1e-9 || self.s0.norm() < 1e-9 {
            return None;
        }
        let phi = cross2(&self.s0, &sp).atan2(self.s0.dot(&sp));
        let miss =
            (s.dot(&self.a).clamp(-1.0, 1.0).asin() - self.s0_along.clamp(-1.0, 1.0).asin()).abs();
        Some((phi, miss))
    }

    /// An upper bound of the contact's distance from the trunk origin (m) for slide values
    /// within `[min, max]`: `|o| + |u + q2 v| + |w| + |along|`, the middle term largest at an
    /// end of the stroke (infinite for an unbounded slide).
    pub fn farthest(&self, min: f64, max: f64) -> f64 {
        let arm = |q2: f64| (self.u + q2 * self.v).norm();
        self.o.norm() + arm(min).max(arm(max)) + self.w.norm() + self.along.abs()
    }

    /// The distal vector `w` turned by `phi` (in the plane), what [`Rprr::position`] needs.
    pub fn distal(&self, phi: f64) -> Vector2<f64> {
        rot(phi) * self.w
    }

    /// The branches `[q1, q2, q3]` that put the contact at `p` (trunk frame) with
    /// `q1 + q3 = phi` (`distal` = [`Rprr::distal`] of it) and a slide value that `slide`
    /// accepts, and the distance (m) of `p` from the leg's plane.
    pub fn position(
        &self,
        p: &Vector3<f64>,
        phi: f64,
        distal: &Vector2<f64>,
        slide: impl Fn(f64) -> bool,
    ) -> (Branches, f64) {
        let d = p - self.o;
        let off_plane = (d.dot(&self.a) - self.along).abs();
        let e = Vector2::new(d.dot(&self.e1), d.dot(&self.e2)) - distal;
        // |u + q2 v| = |e|, with |v| = 1
        let uv = self.u.dot(&self.v);
        let disc = uv * uv - self.u.norm_squared() + e.norm_squared();
        let mut out = Branches {
            q: [[0.0; 3]; 2],
            count: 0,
        };
        if disc < 0.0 {
            return (out, off_plane);
        }
        let root = disc.sqrt();
        for q2 in [-uv + root, -uv - root] {
            if slide(q2) {
                let arm = self.u + q2 * self.v;
                let q1 = cross2(&arm, &e).atan2(arm.dot(&e));
                out.q[out.count] = [q1, q2, phi - q1];
                out.count += 1;
            }
            if root == 0.0 {
                break;
            }
        }
        (out, off_plane)
    }

    /// `q4` that turns the tool to `r` once `q1 + q3 = phi`, with the angle (rad) of the
    /// rotation left over (0 when `r` is reachable).
    pub fn steering_for_rotation(&self, phi: f64, r: &Matrix3<f64>) -> (f64, f64) {
        let rest = self.r0.transpose() * self.turn(-phi) * r;
        let mm = rest * self.m;
        let q4 = self.k.dot(&self.m.cross(&mm)).atan2(self.m.dot(&mm));
        let left = turn_about(&self.k, q4).transpose() * rest;
        let angle = UnitQuaternion::from_matrix(&left).angle();
        (q4, angle)
    }

    /// How the steering joint turns the wheel's rolling direction (tool x axis) once
    /// `q1 + q3 = phi`: `x(q4) = a cos q4 + b sin q4 + c`.
    pub fn roll(&self, phi: f64) -> Roll {
        let f = self.turn(phi) * self.r0;
        let ex = Vector3::x();
        let c = f * (self.k * self.k.dot(&ex));
        Roll {
            a: f * ex - c,
            b: f * self.k.cross(&ex),
            c,
        }
    }
}

/// The rolling direction of the wheel as a function of the steering joint (see [`Rprr::roll`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roll {
    a: Vector3<f64>,
    b: Vector3<f64>,
    c: Vector3<f64>,
}

impl Roll {
    /// `q4` that rolls the wheel along `heading` (rad, in the trunk's x-y plane); `None` when
    /// no steering angle does.
    pub fn steering(&self, heading: f64) -> Option<f64> {
        let (sh, ch) = libm::sincos(heading);
        // n . x(q4) = alpha cos q4 + beta sin q4 + gamma = 0 with n normal to the heading,
        // and the direction along it: dir . x(q4) > 0
        let (alpha, beta, gamma) = (
            ch * self.a.y - sh * self.a.x,
            ch * self.b.y - sh * self.b.x,
            ch * self.c.y - sh * self.c.x,
        );
        let rho = (alpha * alpha + beta * beta).sqrt();
        if rho < 1e-12 || gamma.abs() > rho {
            return None;
        }
        // q4 = delta +/- spread with cos delta = alpha / rho, sin delta = beta / rho,
        // cos spread = -gamma / rho
        let (cd, sd) = (alpha / rho, beta / rho);
        let cs = -gamma / rho;
        let ss = (1.0 - cs * cs).max(0.0).sqrt();
        [1.0, -1.0].into_iter().find_map(|sign| {
            let (c, s) = (cd * cs - sd * sign * ss, sd * cs + cd * sign * ss);
            let x = self.a * c + self.b * s + self.c;
            (ch * x.x + sh * x.y > 0.0).then(|| s.atan2(c))
        })
    }
}

/// The unit axis of a rotation that turns by +1 rad, or `None` if it turns by another angle.
fn turn_axis(r: &UnitQuaternion<f64>) -> Option<Vector3<f64>> {
    let (axis, angle) = r.axis_angle()?;
    ((angle - 1.0).abs() < 1e-9).then_some(axis.into_inner())
}

/// Rotation by `angle` about the unit vector `axis`.
fn turn_about(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(*axis), angle).matrix()
}

/// The in-plane rotation by `angle`.
fn rot(angle: f64) -> nalgebra::Matrix2<f64> {
    let (s, c) = angle.sin_cos();
    nalgebra::Matrix2::new(c, -s, s, c)
}

fn cross2(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}
