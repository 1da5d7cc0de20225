//! URDF (the robot description of ROS, MoveIt, Gazebo, Pinocchio) in and out.
//!
//! In: [`read`] makes one leg per chain from the root link to each leaf (or named tool) link,
//! with general joints; `mimic` joints become constraints. Out: [`write`] writes any model,
//! every leg in its general form.

mod read;
mod write;

pub use read::{Imported, read};
pub use write::write;

use nalgebra::Matrix3;

/// `N` whitespace-separated finite numbers, or `None`.
fn number_list<const N: usize>(text: &str) -> Option<[f64; N]> {
    let mut out = [0.0; N];
    let mut items = text.split_whitespace();
    for x in out.iter_mut() {
        *x = crate::io::parse_number(items.next()?).filter(|v| v.is_finite())?;
    }
    items.next().is_none().then_some(out)
}

/// URDF's roll, pitch, yaw (fixed axes: `R = Rot_z(yaw) Rot_y(pitch) Rot_x(roll)`) of a
/// rotation matrix, pitch by atan2 so that it stays accurate near +-90 deg.
pub fn rpy(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = f64::atan2(-r[(2, 0)], r[(0, 0)].hypot(r[(1, 0)]));
    if r[(0, 0)].hypot(r[(1, 0)]) < 1e-12 {
        // Gimbal lock: only roll - yaw (or roll + yaw) is defined; put it all in yaw.
        return [0.0, pitch, f64::atan2(-r[(0, 1)], r[(1, 1)])];
    }
    [
        f64::atan2(r[(2, 1)], r[(2, 2)]),
        pitch,
        f64::atan2(r[(1, 0)], r[(0, 0)]),
    ]
}
