//! Target tables: per leg the contact position `<leg>.x_m,<leg>.y_m,<leg>.z_m` (any length
//! unit), and optionally a heading `<leg>.heading_deg` or an orientation
//! `<leg>.qw,<leg>.qx,<leg>.qy,<leg>.qz` (what `fk` writes), bound to a model's legs.

use super::{Goal, Target};
use crate::error::{Error, Location, Result};
use crate::fk::Frame;
use crate::io::{Column, Row, TableReader};
use crate::model::Model;
use crate::units::Quantity;
use nalgebra::{Isometry3, Quaternion, UnitQuaternion, Vector3};

/// The columns of one leg.
#[derive(Debug, Clone)]
struct LegColumns {
    position: [Column; 3],
    aim: Aim,
    /// The leg's base, for targets given in its own frame.
    base: Option<Isometry3<f64>>,
}

#[derive(Debug, Clone)]
enum Aim {
    Position,
    Heading(Column),
    Rotation([Column; 4]),
}

/// How a table's columns map to the targets of the selected legs.
#[derive(Debug, Clone)]
pub struct TargetColumns {
    legs: Vec<LegColumns>,
}

impl TargetColumns {
    /// Binds the target columns of `legs` (indices). Positions (and orientations) are in
    /// `frame`; a heading is always in the trunk's x-y plane. With `position_only`, heading
    /// and orientation columns are ignored.
    pub fn bind(
        table: &TableReader,
        model: &Model,
        legs: &[usize],
        frame: Frame,
        position_only: bool,
    ) -> Result<Self> {
        let header = || Location::file(table.name()).at_line(1);
        let mut out = Vec::with_capacity(legs.len());
        for &l in legs {
            let leg = &model.legs[l];
            let name = &leg.name;
            let position = [
                table.require_quantity(&format!("{name}.x"), Quantity::Length)?,
                table.require_quantity(&format!("{name}.y"), Quantity::Length)?,
                table.require_quantity(&format!("{name}.z"), Quantity::Length)?,
            ];
            let heading = table.quantity(&format!("{name}.heading"), Quantity::Angle)?;
            let quat: Vec<String> = ["qw", "qx", "qy", "qz"]
                .iter()
                .map(|c| format!("{name}.{c}"))
                .collect();
            let found = quat.iter().filter(|c| table.find(c).is_some()).count();
            let aim = match (position_only, found, heading) {
                (true, _, _) | (false, 0, None) => Aim::Position,
                (false, 0, Some(h)) => Aim::Heading(h),
                (false, 4, None) => Aim::Rotation([
                    table.require(&quat[0])?,
                    table.require(&quat[1])?,
                    table.require(&quat[2])?,
                    table.require(&quat[3])?,
                ]),
                (false, 4, Some(h)) => {
                    return Err(Error::input(
                        header().at_field(h.header),
                        format!(
                            "give a heading or an orientation ({name}.qw..qz) for {name}, not both (or --position-only)"
                        ),
                    ));
                }
                _ => {
                    return Err(Error::input(
                        header().at_field(quat.join(",")),
                        "an orientation needs all four columns",
                    ));
                }
            };
            out.push(LegColumns {
                position,
                aim,
                base: (frame == Frame::Leg).then(|| *leg.base()),
            });
        }
        Ok(TargetColumns { legs: out })
    }

    /// Whether the `k`-th bound leg has a heading or orientation column.
    pub fn has_orientation(&self, k: usize) -> bool {
        !matches!(self.legs[k].aim, Aim::Position)
    }

    /// Reads a record's targets (one per bound leg, in the trunk frame) into `out`.
    pub fn read_row(&self, row: &Row<'_>, out: &mut [Target]) -> Result<()> {
        for (c, t) in self.legs.iter().zip(out) {
            let p = Vector3::new(
                row.value(&c.position[0])?,
                row.value(&c.position[1])?,
                row.value(&c.position[2])?,
            );
            let goal = match &c.aim {
                Aim::Position => Goal::Position,
                Aim::Heading(h) => Goal::Heading(row.value(h)?),
                Aim::Rotation(q) => {
                    let raw = Quaternion::new(
                        row.value(&q[0])?,
                        row.value(&q[1])?,
                        row.value(&q[2])?,
                        row.value(&q[3])?,
                    );
                    if (raw.norm() - 1.0).abs() > 1e-6 {
                        return Err(Error::input(
                            row.location().at_field(q[0].header.clone()),
                            format!("quaternion norm is {}, expected 1", raw.norm()),
                        ));
                    }
                    Goal::Rotation(UnitQuaternion::from_quaternion(raw))
                }
            };
            *t = match &c.base {
                None => Target { position: p, goal },
                Some(b) => Target {
                    position: (b * nalgebra::Point3::from(p)).coords,
                    goal: match goal {
                        Goal::Rotation(r) => Goal::Rotation(b.rotation * r),
                        g => g,
                    },
                },
            };
        }
        Ok(())
    }
}
