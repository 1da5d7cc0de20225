//! Dead reckoning: a planar pose integrated from body twists, exactly along the arc that a
//! constant twist follows over each step.

use super::swerve::Twist;
use crate::units::wrap_pi;

/// A planar pose of the base frame in the inertial frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// Position x (m).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Orientation of the base x axis, counter-clockwise from the inertial x axis (rad).
    pub heading: f64,
}

impl Pose {
    /// The pose after holding the body twist `twist` for `dt` seconds (the SE(2) exponential):
    /// a constant twist moves the base along an exact circular arc (a line when omega = 0).
    #[inline]
    pub fn step(self, twist: Twist, dt: f64) -> Pose {
        let phi = twist.omega * dt;
        // sin(phi)/phi and (1 - cos(phi))/phi, by series near 0 where the quotients cancel
        let (s, c) = if phi.abs() < 1e-4 {
            let p2 = phi * phi;
            (1.0 - p2 / 6.0 + p2 * p2 / 120.0, phi * (0.5 - p2 / 24.0))
        } else {
            let (sp, cp) = phi.sin_cos();
            (sp / phi, (1.0 - cp) / phi)
        };
        let bx = (s * twist.vx - c * twist.vy) * dt;
        let by = (c * twist.vx + s * twist.vy) * dt;
        let (sh, ch) = crate::units::sin_cos_exact(self.heading);
        Pose {
            x: self.x + ch * bx - sh * by,
            y: self.y + sh * bx + ch * by,
            heading: wrap_pi(self.heading + phi),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn constant_twist_runs_on_a_circle() {
        // forward 1 m/s while turning 0.5 rad/s: radius 2 m about (-2, 0)
        let t = Twist {
            vx: 0.0,
            vy: 1.0,
            omega: 0.5,
        };
        let start = Pose {
            heading: 0.0,
            ..Default::default()
        };
        let mut p = start;
        for _ in 0..100 {
            p = p.step(t, 0.1);
            assert!(((p.x + 2.0).hypot(p.y) - 2.0).abs() < 1e-12);
        }
        let one = start.step(t, 10.0);
        assert!((one.x - p.x).abs() < 1e-12 && (one.y - p.y).abs() < 1e-12);
        assert!((one.heading - wrap_pi(5.0)).abs() < 1e-12);
        // a full turn comes back
        let back = start.step(t, 4.0 * PI);
        assert!(back.x.abs() < 1e-12 && back.y.abs() < 1e-12);
    }

    #[test]
    fn small_rotation_matches_the_closed_form() {
        let t = Twist {
            vx: 0.3,
            vy: -0.2,
            omega: 1e-5,
        };
        let a = Pose::default().step(t, 1.0);
        let phi: f64 = 1e-5;
        let (s, c) = (phi.sin() / phi, (1.0 - phi.cos()) / phi);
        assert!((a.x - (s * 0.3 + c * 0.2)).abs() < 1e-12);
        assert!((a.y - (c * 0.3 - s * 0.2)).abs() < 1e-12);
    }
}
