//! `--home` of `synth` and `extract-dh`: the values every joint is locked at while another one
//! is swept, either as a comma-separated list in joint order (deg for a revolute joint, m for a
//! prismatic one: the units `synth` writes its home table in) or as a one-row joint table whose
//! columns name the joints in order (`theta1_deg,b2_m,...`, any unit of the joint's quantity).

use crate::common::{number_list, usage};
use anyhow::Result;
use tarantula::dh::JointKind;
use tarantula::error::{Error, Location};
use tarantula::io::TableReader;
use tarantula::joint_table::joint_quantity;
use tarantula::units;

/// Home values (SI, joint order) and, from a table, the joint names its columns give.
pub struct Home {
    /// The joint names of a table's columns; `None` for a list.
    pub names: Option<Vec<String>>,
    /// One value per joint (rad or m).
    pub values: Vec<f64>,
}

/// The leg a home table's columns must name, in order: its name and its joints' names.
pub type Expected<'a> = (&'a str, &'a [String]);

/// Parses `--home` for joints of `kinds`: a list when every item is a number, else a table
/// file (`-` is stdin) whose columns, with `expected`, must name that leg's joints in order.
pub fn parse(text: &str, kinds: &[JointKind], expected: Option<Expected>) -> Result<Home> {
    let list = number_list(text);
    let Ok(list) = list else {
        if text != "-" && !std::path::Path::new(text).exists() {
            let bad = list.err().unwrap_or(text);
            return Err(usage(format!(
                "--home takes the home values in joint order (deg for a revolute joint, m for a prismatic one) or a one-row joint table; '{text}' is neither: '{bad}' is not a finite number and there is no such file"
            )));
        }
        return read_table(text, kinds, expected);
    };
    if list.len() != kinds.len() {
        return Err(usage(format!(
            "--home gives {} values for {} joints: one per joint, in joint order",
            list.len(),
            kinds.len()
        )));
    }
    let values = list
        .iter()
        .zip(kinds)
        .map(|(&v, k)| match k {
            JointKind::Revolute => units::deg(v),
            JointKind::Prismatic => v,
        })
        .collect();
    Ok(Home {
        names: None,
        values,
    })
}

/// Reads the one-row home table: joint names from the headers, values in SI, checked against
/// the joint kinds.
fn read_table(path: &str, kinds: &[JointKind], expected: Option<Expected>) -> Result<Home> {
    let mut t = TableReader::open(Some(path))?;
    let headers = t.headers().to_vec();
    let at = |h: &str| Location::file(t.name()).at_line(1).at_field(h.to_string());
    if headers.len() != kinds.len() {
        return Err(Error::input(
            Location::file(t.name()).at_line(1),
            format!(
                "{} columns for {} joints: give one home value per joint",
                headers.len(),
                kinds.len()
            ),
        )
        .into());
    }
    let mut cols = Vec::new();
    let mut names = Vec::new();
    for (h, &kind) in headers.iter().zip(kinds) {
        let q = joint_quantity(kind);
        let (base, unit) = units::split(h).ok_or_else(|| {
            Error::input(
                at(h),
                format!("column has no unit: expected a {} unit", q.name()),
            )
        })?;
        if unit.quantity != q {
            return Err(Error::input(
                at(h),
                format!(
                    "the joint is {}: expected a {} unit, found '{}'",
                    kind.name(),
                    q.name(),
                    unit.suffix
                ),
            )
            .into());
        }
        names.push(base.to_string());
        cols.push(t.require_quantity(base, q)?);
    }
    if let Some((leg, joints)) = expected {
        for ((name, j), i) in names.iter().zip(joints).zip(1..) {
            if name != j {
                return Err(Error::input(
                    at(&headers[i - 1]),
                    format!("column {i} names joint '{name}', joint {i} of leg '{leg}' is '{j}'"),
                )
                .into());
            }
        }
    }
    if !t.next_record()? {
        return Err(Error::input(Location::file(t.name()), "no row of home values").into());
    }
    let values = cols
        .iter()
        .map(|c| t.value(c))
        .collect::<Result<Vec<_>, _>>()?;
    if t.next_record()? {
        return Err(Error::input(
            Location::file(t.name()).at_line(t.line()),
            "a second row: the home table holds one row, the values every joint was locked at",
        )
        .into());
    }
    Ok(Home {
        names: Some(names),
        values,
    })
}
