//! Writing a sweep table in the form [`super::read_sweep`] reads.

use crate::dh::JointKind;
use crate::error::Result;
use crate::io::{Output, TableWriter, canonical_quaternion};
use crate::units;
use nalgebra::{UnitQuaternion, Vector3};

/// The rows of one sweep: the joint's values (rad or m), the measured points (m), optionally
/// their orientations, and which rows are outliers.
#[derive(Debug, Clone, Copy)]
pub struct SweepRows<'a> {
    /// The moving joint's kind: its column is `q_deg` (revolute) or `q_m` (prismatic).
    pub kind: JointKind,
    /// Joint values (rad or m).
    pub values: &'a [f64],
    /// Points (m).
    pub points: &'a [Vector3<f64>],
    /// Orientations (written as `qw,qx,qy,qz`), or none.
    pub rotations: Option<&'a [UnitQuaternion<f64>]>,
    /// Outlier flags (written as 0/1).
    pub outlier: &'a [bool],
}

/// Rows between two steps of the progress bar: it advances by blocks, not by reading the clock
/// at every row.
const BAR_BLOCK: usize = 4096;

/// Writes a sweep table to `path`: `q_deg` or `q_m`, `x_m,y_m,z_m`, `qw,qx,qy,qz` when there
/// are orientations, then `outlier`. The output is returned uncommitted, for the caller to
/// move into place with the others of the same measurement.
pub fn write_sweep(path: &str, rows: SweepRows, bar: &indicatif::ProgressBar) -> Result<Output> {
    let mut w = TableWriter::create(Some(path))?;
    let (q, scale) = match rows.kind {
        JointKind::Revolute => ("q_deg", units::to_deg(1.0)),
        JointKind::Prismatic => ("q_m", 1.0),
    };
    let mut header = vec![q, "x_m", "y_m", "z_m"];
    if rows.rotations.is_some() {
        header.extend(["qw", "qx", "qy", "qz"]);
    }
    header.push("outlier");
    w.header(&header)?;
    for (k, v) in rows.values.iter().enumerate() {
        w.number(v * scale)?;
        for c in rows.points[k].iter() {
            w.number(*c)?;
        }
        if let Some(r) = rows.rotations {
            for c in canonical_quaternion(&r[k]) {
                w.number(c)?;
            }
        }
        w.integer(i64::from(rows.outlier[k]))?;
        w.end_row()?;
        if (k + 1) % BAR_BLOCK == 0 {
            bar.inc(BAR_BLOCK as u64);
        }
    }
    bar.inc((rows.values.len() % BAR_BLOCK) as u64);
    w.close()
}
