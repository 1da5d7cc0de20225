//! The wheeled base: contact points from the legs' forward kinematics, their polar positions
//! in the base frame (Eq. 6), and how each steering joint maps to a wheel heading.

use crate::dh::JointKind;
use crate::error::{Error, Location, Result};
use crate::fk::{self, Frame};
use crate::model::Model;
use crate::units::{to_deg, wrap_pi};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::{PI, TAU};

/// How a steering joint value maps to the wheel heading: `heading = h0 + sign * q`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steering {
    /// Heading (rad, base frame) at joint value 0.
    pub h0: f64,
    /// +1 when the steering axis points up, -1 when it points down.
    pub sign: f64,
    /// Lower joint limit (rad).
    pub min: f64,
    /// Upper joint limit (rad).
    pub max: f64,
    /// Angle (rad) between the steering axis and the trunk z axis; the planar model is exact at 0.
    pub tilt: f64,
}

impl Steering {
    /// A steering joint whose value is the heading itself, without limits.
    pub const IDENTITY: Steering = Steering {
        h0: 0.0,
        sign: 1.0,
        min: f64::NEG_INFINITY,
        max: f64::INFINITY,
        tilt: 0.0,
    };

    /// The wheel heading (rad, wrapped to (-pi, pi]) for a steering joint value.
    #[inline]
    pub fn heading(&self, q: f64) -> f64 {
        wrap_pi(self.h0 + self.sign * q)
    }

    /// The joint value within the limits that gives `heading` and is nearest to `prev`, if any.
    #[inline]
    pub fn joint(&self, heading: f64, prev: f64) -> Option<f64> {
        let t = self.sign * (heading - self.h0);
        let c = t + TAU * nearest((prev - t) / TAU);
        let tol = 1e-12 * (1.0 + c.abs());
        let ok = |v: f64| v >= self.min - tol && v <= self.max + tol;
        let mut best: Option<f64> = None;
        for v in [c, c - TAU, c + TAU] {
            if ok(v) && best.is_none_or(|b| (v - prev).abs() < (b - prev).abs()) {
                best = Some(v.clamp(self.min, self.max));
            }
        }
        best
    }
}

/// The integer nearest to `x` (ties to even) for |x| < 2^51, without a call to the C library:
/// adding and subtracting 1.5 x 2^52 leaves no fraction bits.
#[inline]
fn nearest(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    if x.abs() < 2_251_799_813_685_248.0 {
        (x + SHIFT) - SHIFT
    } else {
        x.round()
    }
}

/// One wheel of the base.
#[derive(Debug, Clone, PartialEq)]
pub struct Wheel {
    /// The leg's name.
    pub name: String,
    /// Contact point in the base frame (m).
    pub x: f64,
    /// Contact point in the base frame (m).
    pub y: f64,
    /// Height of the contact point in the trunk frame (m); 0 for a planar base.
    pub z: f64,
    /// Distance from the base centre, `hypot(x, y)` (m).
    pub l: f64,
    /// Polar angle `atan2(y, x)` (rad).
    pub gamma: f64,
    /// The steering joint.
    pub steering: Steering,
}

/// A base on steered standard wheels, immutable once built.
#[derive(Debug, Clone, PartialEq)]
pub struct Base {
    /// The wheels, in the model's leg order.
    pub wheels: Vec<Wheel>,
    /// Base centre (mean of the contact points) in the trunk frame (m).
    pub centre: [f64; 2],
    /// Wheel radius (m).
    pub radius: f64,
    /// Inverse of the normal matrix of the forward (least-squares) kinematics.
    normal_inverse: Matrix3<f64>,
    /// Largest `l` of the wheels (m).
    reach: f64,
}

impl Base {
    /// A base from wheel contact points already in the base frame and their steering joints.
    /// Needs at least two distinct contact points and a positive wheel radius.
    pub fn new(points: &[(String, f64, f64, Steering)], radius: f64) -> Result<Base> {
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(Error::input(
                Location::default().at_field("wheel_radius_m"),
                format!("wheel radius must be positive, found {radius} m"),
            ));
        }
        if points.len() < 2 {
            return Err(Error::geometry(format!(
                "a wheeled base needs at least 2 wheels, found {}",
                points.len()
            )));
        }
        let wheels: Vec<Wheel> = points
            .iter()
            .map(|(name, x, y, steering)| Wheel {
                name: name.clone(),
                x: *x,
                y: *y,
                z: 0.0,
                l: x.hypot(*y),
                gamma: y.atan2(*x),
                steering: *steering,
            })
            .collect();
        let n = wheels.len() as f64;
        let (sx, sy, sr) = wheels.iter().fold((0.0, 0.0, 0.0), |(a, b, c), w| {
            (a + w.x, b + w.y, c + w.x * w.x + w.y * w.y)
        });
        let normal = Matrix3::new(n, 0.0, -sy, 0.0, n, sx, -sy, sx, sr);
        let scale = wheels.iter().map(|w| w.l).fold(0.0, f64::max);
        let spread = sr - (sx * sx + sy * sy) / n;
        let normal_inverse = normal
            .try_inverse()
            .filter(|_| spread > 1e-18 * (1.0 + scale * scale) * n)
            .ok_or_else(|| {
                Error::geometry(format!(
                    "the {} wheel contact points coincide (spread {spread:.3e} m^2): rotation is not observable",
                    wheels.len()
                ))
            })?;
        Ok(Base {
            wheels,
            centre: [0.0, 0.0],
            radius,
            normal_inverse,
            reach: scale,
        })
    }

    /// A base with wheels at planar points (base frame), steering joint = heading, no limits.
    pub fn planar(points: &[(f64, f64)], radius: f64) -> Result<Base> {
        let named: Vec<_> = points
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| (format!("w{}", i + 1), x, y, Steering::IDENTITY))
            .collect();
        Base::new(&named, radius)
    }

    /// The base of a model in joint configuration `q` (global joint order, constraints already
    /// applied): one wheel per leg at its tool point, the last joint of each leg its steering
    /// joint, the wheel rolling along the tool frame's x axis.
    pub fn from_model(model: &Model, q: &[f64]) -> Result<Base> {
        if q.len() != model.joint_count() {
            return Err(Error::geometry(format!(
                "configuration has {} joint values, the model has {} joints",
                q.len(),
                model.joint_count()
            )));
        }
        let mut points = Vec::with_capacity(model.legs.len());
        let mut heights = Vec::with_capacity(model.legs.len());
        for (l, leg) in model.legs.iter().enumerate() {
            let n = leg.joints.len();
            let ql = &q[model.leg_offset(l)..model.leg_offset(l) + n];
            let steer = &leg.joints[n - 1];
            if steer.kind != JointKind::Revolute {
                return Err(Error::input(
                    Location::default().at_field(format!("{}.{}", leg.name, steer.name)),
                    "the last joint of a wheeled leg must be its revolute steering joint",
                ));
            }
            let (_, axis) = fk::joint_axis(leg, ql, n - 1, Frame::Trunk);
            if axis.z.abs() < 1e-6 {
                return Err(Error::geometry(format!(
                    "{}: the steering axis is horizontal (direction {:.4}, {:.4}, {:.4}): the wheel cannot steer on the ground",
                    leg.name, axis.x, axis.y, axis.z
                )));
            }
            let mut q0 = ql.to_vec();
            q0[n - 1] = 0.0;
            let roll = fk::tool_pose(leg, &q0, Frame::Trunk).rotation * Vector3::x();
            if roll.xy().norm() < 1e-6 {
                return Err(Error::geometry(format!(
                    "{}: the wheel's rolling direction (tool x axis) is vertical",
                    leg.name
                )));
            }
            let steering = Steering {
                h0: roll.y.atan2(roll.x),
                sign: axis.z.signum(),
                min: steer.min,
                max: steer.max,
                tilt: axis.xy().norm().atan2(axis.z.abs()),
            };
            let p = fk::tool_pose(leg, ql, Frame::Trunk).translation.vector;
            points.push((leg.name.clone(), p.x, p.y, steering));
            heights.push(p.z);
        }
        let n = points.len() as f64;
        let cx = points.iter().map(|p| p.1).sum::<f64>() / n;
        let cy = points.iter().map(|p| p.2).sum::<f64>() / n;
        for p in &mut points {
            p.1 -= cx;
            p.2 -= cy;
        }
        let mut base = Base::new(&points, model.wheel_radius)?;
        base.centre = [cx, cy];
        for (w, z) in base.wheels.iter_mut().zip(heights) {
            w.z = z;
        }
        Ok(base)
    }

    /// Number of wheels.
    pub fn len(&self) -> usize {
        self.wheels.len()
    }

    /// Always false: a base has at least two wheels.
    pub fn is_empty(&self) -> bool {
        self.wheels.is_empty()
    }

    /// Largest steering-axis tilt from vertical (deg): the planar model is exact at 0.
    pub fn max_tilt_deg(&self) -> f64 {
        to_deg(
            self.wheels
                .iter()
                .map(|w| w.steering.tilt)
                .fold(0.0, f64::max),
        )
    }

    /// Largest distance of a wheel from the base centre (m).
    pub fn reach(&self) -> f64 {
        self.reach
    }

    pub(crate) fn normal_inverse(&self) -> &Matrix3<f64> {
        &self.normal_inverse
    }
}

/// Siegwart's steering angle beta (rad) of a wheel at polar angle `gamma` rolling along
/// `heading`: the rolling direction is `(sin(gamma + beta), -cos(gamma + beta))`.
#[inline]
pub fn beta(gamma: f64, heading: f64) -> f64 {
    wrap_pi(heading - gamma + PI / 2.0)
}

/// The heading (rad) of a wheel at polar angle `gamma` with steering angle `beta`.
#[inline]
pub fn heading(gamma: f64, beta: f64) -> f64 {
    wrap_pi(gamma + beta - PI / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steering_joint_stays_in_limits_and_near_previous() {
        let s = Steering {
            h0: 0.3,
            sign: -1.0,
            min: 0.0,
            max: TAU,
            tilt: 0.0,
        };
        for &(h, prev) in &[(0.0, 0.0), (1.0, 6.0), (-2.0, 0.1), (3.1, 3.0)] {
            let q = s.joint(h, prev).unwrap();
            assert!((0.0..=TAU).contains(&q), "{q}");
            assert!(wrap_pi(s.heading(q) - h).abs() < 1e-12);
            // no other in-limit representation is nearer to prev
            for k in [-1.0, 1.0] {
                let other = q + k * TAU;
                assert!(!(0.0..=TAU).contains(&other) || (other - prev).abs() >= (q - prev).abs());
            }
        }
        let narrow = Steering {
            min: 0.0,
            max: 1.0,
            ..Steering::IDENTITY
        };
        assert!(narrow.joint(2.0, 0.5).is_none());
    }

    #[test]
    fn nearest_rounds_to_the_closest_integer() {
        for &(x, r) in &[
            (0.4, 0.0),
            (0.6, 1.0),
            (-0.6, -1.0),
            (-2.4, -2.0),
            (1e20, 1e20),
            (7.0, 7.0),
        ] {
            assert_eq!(nearest(x), r);
        }
    }

    #[test]
    fn beta_and_heading_are_inverse() {
        for &(g, h) in &[(0.7, -2.0), (-3.0, 3.0), (0.0, 0.0)] {
            assert!(wrap_pi(heading(g, beta(g, h)) - h).abs() < 1e-12);
        }
    }
}

#[cfg(test)]
mod model_tests {
    use super::*;
    use crate::units::deg;

    fn nominal() -> Model {
        Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap()
    }

    #[test]
    fn contact_points_follow_the_closed_form_of_the_legs() {
        let m = nominal();
        let (t1, stroke) = (deg(30.0), 0.2);
        let mut q = vec![0.0; m.joint_count()];
        q[m.joint_index("leg1.theta1").unwrap()] = t1;
        for l in ["leg1", "leg2", "leg3", "leg4"] {
            q[m.joint_index(&format!("{l}.b2")).unwrap()] = stroke;
        }
        m.apply_constraints(&mut q, 0.0);
        let b = Base::from_model(&m, &q).unwrap();
        // theta3 = -theta1 keeps the distal link and wheel vertical: only b2 swings out
        let reach = 0.47 + stroke;
        let half_x = 0.0848 + reach * t1.sin();
        let drop = reach * t1.cos() + 0.1 + 0.035;
        let expect = [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)];
        for (w, (sx, sy)) in b.wheels.iter().zip(expect) {
            assert!((w.x - sx * half_x).abs() < 1e-12, "{w:?}");
            assert!((w.y - sy * 0.14275).abs() < 1e-12, "{w:?}");
            assert!((w.z + drop).abs() < 1e-12, "{w:?}");
            assert!((w.l - half_x.hypot(0.14275)).abs() < 1e-12);
            assert!(w.steering.tilt < 1e-9);
        }
        // the nominal model's steering: theta4 = 90 deg rolls every wheel forward (+y)
        for w in &b.wheels {
            assert!((w.steering.heading(deg(90.0)) - deg(90.0)).abs() < 1e-12);
            assert!((w.steering.heading(deg(180.0))).abs() < 1e-12);
        }
    }
}
