//! Reading a pose (or odometry) table into the samples of a path.

use super::{Key, Path, Sample};
use crate::error::{Error, Location, Result};
use crate::io::{Column, TableReader};
use crate::units::Quantity;
use nalgebra::{UnitQuaternion, Vector3};

/// Reads a pose table (`frame` or `t_s`, `x_m`, `y_m`, optional `z_m`, optional
/// `qw,qx,qy,qz`, optional `status`). Rows whose status is not `ok` are skipped and counted.
pub fn read_table(mut table: TableReader) -> Result<Path> {
    let loc = || Location::file(table.name()).at_line(1);
    let (key, key_col) = match table.quantity("t", Quantity::Time)? {
        Some(c) => (Key::Time, c),
        None => match table.find("frame") {
            Some(_) => (Key::Frame, table.require("frame")?),
            None => {
                return Err(Error::input(
                    loc(),
                    format!(
                        "needs a 't_s' or 'frame' column (columns are: {})",
                        crate::error::clip_list(table.headers())
                    ),
                ));
            }
        },
    };
    let x = table.require_quantity("x", Quantity::Length)?;
    let y = table.require_quantity("y", Quantity::Length)?;
    let z = table.quantity("z", Quantity::Length)?;
    let quat: Vec<Option<usize>> = ["qw", "qx", "qy", "qz"]
        .iter()
        .map(|c| table.find(c))
        .collect();
    let quat: Option<Vec<Column>> = match quat.iter().filter(|c| c.is_some()).count() {
        0 => None,
        4 => Some(
            ["qw", "qx", "qy", "qz"]
                .iter()
                .map(|c| table.require(c))
                .collect::<Result<_>>()?,
        ),
        _ => {
            return Err(Error::input(
                loc(),
                "an orientation needs all four columns qw,qx,qy,qz",
            ));
        }
    };
    let status = table.find("status");
    let mut samples = Vec::new();
    let mut skipped = 0;
    let mut last_key = f64::NEG_INFINITY;
    while table.next_record()? {
        if let Some(s) = status {
            if table.text(s)? != "ok" {
                skipped += 1;
                continue;
            }
        }
        let k = table.value(&key_col)?;
        if k <= last_key {
            return Err(Error::input(
                table.location().at_field(key_col.header.clone()),
                format!("'{}' must increase: {k} after {last_key}", key_col.header),
            ));
        }
        last_key = k;
        let position = Vector3::new(
            table.value(&x)?,
            table.value(&y)?,
            match &z {
                Some(c) => table.value(c)?,
                None => 0.0,
            },
        );
        let orientation = match &quat {
            None => None,
            Some(c) => {
                let q = nalgebra::Quaternion::new(
                    table.value(&c[0])?,
                    table.value(&c[1])?,
                    table.value(&c[2])?,
                    table.value(&c[3])?,
                );
                if (q.norm() - 1.0).abs() > 1e-3 {
                    return Err(Error::input(
                        table.location().at_field("qw"),
                        format!("quaternion norm is {}, expected 1", q.norm()),
                    ));
                }
                Some(UnitQuaternion::from_quaternion(q))
            }
        };
        samples.push(Sample {
            key: k,
            position,
            orientation,
        });
    }
    Ok(Path {
        key,
        samples,
        skipped,
    })
}
