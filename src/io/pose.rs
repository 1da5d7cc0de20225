//! Poses in tables and documents: the seven pose columns and the canonical quaternion.

use serde::Serialize;

/// The 7 column names of a pose written by [`TableWriter::pose`], each after `prefix`
/// (e.g. `leg1.` gives `leg1.x_m, ..., leg1.qz`).
pub fn pose_headers(prefix: &str) -> [String; 7] {
    ["x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"].map(|c| format!("{prefix}{c}"))
}

/// The quaternion of a rotation as `[w, x, y, z]` with the sign that makes `w` positive; for a
/// half turn, where `w` is zero up to rounding (1e-12), the first of `x, y, z` that is not, so
/// that the same rotation is always written the same way.
pub fn canonical_quaternion(r: &nalgebra::UnitQuaternion<f64>) -> [f64; 4] {
    const ROUNDING: f64 = 1e-12;
    let q = r.quaternion();
    let c = [q.w, q.i, q.j, q.k];
    let lead = c
        .iter()
        .find(|v| v.abs() > ROUNDING)
        .copied()
        .unwrap_or(1.0);
    let s = if lead < 0.0 { -1.0 } else { 1.0 };
    // at a half turn, w is zero: what is left of it is rounding, written as 0 whatever its sign
    let w = if c[0].abs() > ROUNDING { s * c[0] } else { 0.0 };
    [w, s * c[1], s * c[2], s * c[3]]
}

/// A pose as JSON keys: position (m) and unit quaternion (see [`canonical_quaternion`]), the
/// same names as the columns of a pose table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct PoseDoc {
    /// Position x.
    pub x_m: f64,
    /// Position y.
    pub y_m: f64,
    /// Position z.
    pub z_m: f64,
    /// Quaternion w.
    pub qw: f64,
    /// Quaternion x.
    pub qx: f64,
    /// Quaternion y.
    pub qy: f64,
    /// Quaternion z.
    pub qz: f64,
}

impl PoseDoc {
    /// The keys of a pose.
    pub fn new(p: &nalgebra::Isometry3<f64>) -> PoseDoc {
        let t = p.translation.vector;
        let [qw, qx, qy, qz] = canonical_quaternion(&p.rotation);
        PoseDoc {
            x_m: t.x,
            y_m: t.y,
            z_m: t.z,
            qw,
            qx,
            qy,
            qz,
        }
    }

    /// The pose, its quaternion normalised (`None` for a zero quaternion).
    pub fn isometry(&self) -> Option<nalgebra::Isometry3<f64>> {
        let q = nalgebra::Quaternion::new(self.qw, self.qx, self.qy, self.qz);
        let r = nalgebra::UnitQuaternion::try_new(q, 1e-9)?;
        Some(nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(self.x_m, self.y_m, self.z_m),
            r,
        ))
    }
}
