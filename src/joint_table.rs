//! Joint tables: the columns `<leg>.<joint>_<unit>` of a CSV bound to a model's joints.
//!
//! A table gives every joint of the selected legs, or (constrained mode) only the independent
//! joints, the model's coupling constraints filling in the rest for a pavement inclination psi.

use crate::dh::JointKind;
use crate::error::{Error, Location, Result};
use crate::io::{Column, Row, TableReader};
use crate::model::Model;
use crate::units::{self, Quantity};

pub mod home;

/// The unit quantity of a joint's variable.
pub fn joint_quantity(kind: JointKind) -> Quantity {
    match kind {
        JointKind::Revolute => Quantity::Angle,
        JointKind::Prismatic => Quantity::Length,
    }
}

/// The unit a joint's values are written in (deg or m).
pub fn joint_default_unit(model: &Model, joint: usize) -> units::Unit {
    units::default_unit(joint_quantity(model.joint(joint).kind))
}

/// The column header a joint is written under by default (`leg1.theta1_deg`, `leg1.b2_m`).
pub fn joint_header(model: &Model, joint: usize) -> String {
    format!(
        "{}_{}",
        model.joint_name(joint),
        joint_default_unit(model, joint).suffix
    )
}

/// Converts a joint value from SI to the unit [`joint_header`] names.
pub fn joint_to_default_unit(model: &Model, joint: usize, q: f64) -> f64 {
    q / joint_default_unit(model, joint).to_si
}

/// What every reader says of a joint value `q` (SI) outside the limits of joint `joint`, in
/// the joint's default unit: `400 deg is outside the joint limits -180..180 deg`.
pub fn outside_limits(model: &Model, joint: usize, q: f64) -> String {
    let j = model.joint(joint);
    let u = joint_default_unit(model, joint);
    format!(
        "{} {s} is outside the joint limits {}..{} {s}",
        q / u.to_si,
        j.min / u.to_si,
        j.max / u.to_si,
        s = u.suffix
    )
}

/// Parses a joint assignment `leg.joint_unit=value` given to the flag `flag` into the joint's
/// global index and its value in SI.
pub fn assignment(model: &Model, flag: &str, text: &str) -> Result<(usize, f64)> {
    let here = || Location::default().at_field(format!("{flag} {text}"));
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| Error::input(here(), "expected leg.joint_unit=value"))?;
    let (base, unit) = units::split(name.trim()).ok_or_else(|| {
        Error::input(
            here(),
            format!("'{name}' carries no unit: write e.g. leg1.theta1_deg or leg1.b2_m"),
        )
    })?;
    let j = model.joint_index(base).ok_or_else(|| {
        Error::input(
            here(),
            format!(
                "unknown joint '{base}' (joints are: {})",
                model.joint_names().join(", ")
            ),
        )
    })?;
    let quantity = joint_quantity(model.joint(j).kind);
    if unit.quantity != quantity {
        return Err(Error::input(
            here(),
            format!(
                "unit '{}' measures {}, '{base}' needs a {} unit",
                unit.suffix,
                unit.quantity.name(),
                quantity.name()
            ),
        ));
    }
    let v = crate::io::parse_number(value.trim()).ok_or_else(|| {
        Error::input(
            here(),
            format!(
                "expected a finite number, found '{}'",
                crate::error::clip(value.trim())
            ),
        )
    })?;
    Ok((j, v * unit.to_si))
}

/// How a table's columns map to the model's joints.
#[derive(Debug, Clone)]
pub struct JointColumns {
    columns: Vec<(usize, Column)>,
    constrained: bool,
    checked: Vec<usize>,
}

impl JointColumns {
    /// Binds the joints of `legs` (indices) to the table's columns. With `constrained`, only
    /// the independent joints they depend on are read and a column for a dependent joint is an
    /// error; without, every joint of the legs must have a column.
    pub fn bind(
        table: &TableReader,
        model: &Model,
        legs: &[usize],
        constrained: bool,
    ) -> Result<Self> {
        let leg_joints = model.leg_joints(legs);
        let names = model.joint_names();
        let needed = if constrained {
            model.independent_inputs(leg_joints.iter().copied())
        } else {
            leg_joints.clone()
        };
        let mut columns = Vec::with_capacity(needed.len());
        for &j in &needed {
            let q = joint_quantity(model.joint(j).kind);
            let col = find(table, model, &names[j], j, q)?;
            match col {
                Some(c) => columns.push((j, c)),
                None => {
                    let hint = if !constrained && model.is_dependent(j) {
                        " (it is set by a constraint of the model: use --constrained to fill it in)"
                    } else {
                        ""
                    };
                    return Err(Error::input(
                        crate::error::Location::file(table.name())
                            .at_line(1)
                            .at_field(joint_header(model, j)),
                        format!(
                            "missing joint column{hint}; columns are: {}",
                            crate::error::clip_list(table.headers())
                        ),
                    ));
                }
            }
        }
        if constrained {
            for &j in &leg_joints {
                if model.is_dependent(j) {
                    if let Some(c) = find(
                        table,
                        model,
                        &names[j],
                        j,
                        joint_quantity(model.joint(j).kind),
                    )? {
                        return Err(Error::input(
                            crate::error::Location::file(table.name())
                                .at_line(1)
                                .at_field(c.header),
                            "this joint is set by a constraint of the model: drop the column, or run without --constrained",
                        ));
                    }
                }
            }
        }
        Ok(JointColumns {
            columns,
            constrained,
            checked: leg_joints,
        })
    }

    /// Global indices of the joints whose limits apply (every joint of the bound legs).
    pub fn joints(&self) -> &[usize] {
        &self.checked
    }

    /// The column a joint was read from, if it was read.
    pub fn column(&self, joint: usize) -> Option<&Column> {
        self.columns
            .iter()
            .find(|(j, _)| *j == joint)
            .map(|(_, c)| c)
    }

    /// Reads the current record into `q` (global order, SI) and, in constrained mode, applies
    /// the model's constraints for pavement inclination `psi` (rad).
    pub fn read(&self, table: &TableReader, model: &Model, psi: f64, q: &mut [f64]) -> Result<()> {
        self.read_row(&table.row(), model, psi, q)
    }

    /// Like [`JointColumns::read`] for any record (e.g. of a chunk read for parallel work).
    pub fn read_row(&self, row: &Row<'_>, model: &Model, psi: f64, q: &mut [f64]) -> Result<()> {
        for (j, c) in &self.columns {
            q[*j] = row.value(c)?;
        }
        if self.constrained {
            model.apply_constraints(q, psi);
        }
        Ok(())
    }

    /// Checks the joints this table gives or fills (`q`: the row's joint values) against
    /// their limits; the error names the row and the first joint outside them.
    pub fn check_limits(&self, row: &Row<'_>, model: &Model, q: &[f64]) -> Result<()> {
        match model.limit_violation(q, self.joints().iter().copied()) {
            Some(j) => Err(self.limit_error(row, model, j, q[j])),
            None => Ok(()),
        }
    }

    /// The error for joint `joint` of the current record being outside its limits.
    fn limit_error(&self, row: &Row<'_>, model: &Model, joint: usize, q: f64) -> Error {
        let field = self.column(joint).map_or_else(
            || format!("{} (from the constraints)", joint_header(model, joint)),
            |c| c.header.clone(),
        );
        Error::input(
            row.location().at_field(field),
            outside_limits(model, joint, q),
        )
    }
}

fn find(
    table: &TableReader,
    model: &Model,
    full: &str,
    joint: usize,
    q: Quantity,
) -> Result<Option<Column>> {
    if let Some(c) = table.quantity(full, q)? {
        return Ok(Some(c));
    }
    if model.legs.len() == 1 {
        return table.quantity(&model.joint(joint).name, q);
    }
    Ok(None)
}
