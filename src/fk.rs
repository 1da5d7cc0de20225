//! Forward kinematics of a leg: trunk -> base -> DH chain -> tool (the paper's Eq. 1-3).

pub mod table;

use crate::dh::Affine;
use crate::model::Leg;
use nalgebra::{Isometry3, Vector3};

/// The frame poses are expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// The trunk frame (the model's common frame).
    Trunk,
    /// The leg's own DH frame 0.
    Leg,
}

/// Pose of the leg's tool point (wheel contact) for the leg's joint values `q`.
#[inline]
pub fn tool_pose(leg: &Leg, q: &[f64], frame: Frame) -> Isometry3<f64> {
    let mut t = start(leg, frame);
    for (j, &qi) in leg.joints.iter().zip(q) {
        t.then_link(j, qi);
    }
    t.then(leg.tool_affine());
    t.to_isometry()
}

/// Every frame of the leg: DH frame 0, frames 1..n, then the tool point, into `out`
/// (cleared first; reuse it across calls to avoid allocating).
pub fn frames(leg: &Leg, q: &[f64], frame: Frame, out: &mut Vec<Isometry3<f64>>) {
    out.clear();
    let mut t = start(leg, frame);
    out.push(t.to_isometry());
    for (j, &qi) in leg.joints.iter().zip(q) {
        t.then_link(j, qi);
        out.push(t.to_isometry());
    }
    t.then(leg.tool_affine());
    out.push(t.to_isometry());
}

/// The axis of joint `index` of the leg for joint values `q` (those of the joints before it
/// are used): a point on it and its unit direction, in whatever form the link is written.
pub fn joint_axis(
    leg: &Leg,
    q: &[f64],
    index: usize,
    frame: Frame,
) -> (Vector3<f64>, Vector3<f64>) {
    let mut t = start(leg, frame);
    for (j, &qi) in leg.joints[..index].iter().zip(q) {
        t.then_link(j, qi);
    }
    leg.joints[index].axis_from(&t)
}

fn start(leg: &Leg, frame: Frame) -> Affine {
    match frame {
        Frame::Trunk => *leg.base_affine(),
        Frame::Leg => Affine::identity(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dh::Joint;
    use approx::assert_relative_eq;

    /// Erratum 1 of the paper notes: the RPRR leg in its DH base frame.
    #[test]
    fn rprr_leg_matches_closed_form() {
        use std::f64::consts::FRAC_PI_2 as H;
        let (a1, b4) = (0.03, 0.11);
        let leg = Leg::new(
            "l",
            Isometry3::identity(),
            Isometry3::identity(),
            vec![
                Joint::revolute("theta1", a1, H, 0.0, 0.0),
                Joint::prismatic("b2", 0.0, -H, 0.0, 0.0),
                Joint::revolute("theta3", 0.0, H, 0.0, 0.0),
                Joint::revolute("theta4", 0.0, 0.0, b4, 0.0),
            ],
        );
        for &(t1, b2, t3, t4) in &[
            (0.3, 0.5, -0.2, 1.0),
            (1.2, 0.9, 0.7, -2.0),
            (0.0, 0.47, 0.0, 0.0),
        ] {
            let p = tool_pose(&leg, &[t1, b2, t3, t4], Frame::Leg)
                .translation
                .vector;
            let (s1, c1) = f64::sin_cos(t1);
            let (s13, c13) = f64::sin_cos(t1 + t3);
            let expected = Vector3::new(
                a1 * c1 + b2 * s1 + b4 * s13,
                a1 * s1 - b2 * c1 - b4 * c13,
                0.0,
            );
            assert_relative_eq!(p, expected, epsilon = 1e-15);
        }
    }
}
