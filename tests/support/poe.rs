//! The product-of-exponentials model of fitted joint axes, an independent reference for the
//! DH chains extracted from them, and the extent of a point set.
#![allow(dead_code)]

use nalgebra::{Rotation3, Unit, Vector3};
use tarantula::dh::JointKind;
use tarantula::identify::Axis;

/// The diameter of a point set.
pub fn diameter(points: &[Vector3<f64>]) -> f64 {
    let mut d: f64 = 0.0;
    for (i, p) in points.iter().enumerate() {
        for q in &points[i + 1..] {
            d = d.max((p - q).norm());
        }
    }
    d
}

/// The product-of-exponentials position of the tool point for joint values `q` (home 0): the
/// screws of the fitted axes applied from the last joint to the first.
pub fn poe(axes: &[Axis], tool: &Vector3<f64>, q: &[f64]) -> Vector3<f64> {
    let mut p = *tool;
    for (a, &qi) in axes.iter().zip(q).rev() {
        p = match a.kind {
            JointKind::Revolute => {
                let r = Rotation3::from_axis_angle(&Unit::new_normalize(a.direction), qi);
                a.point + r * (p - a.point)
            }
            JointKind::Prismatic => p + a.direction * qi,
        };
    }
    p
}
