//! Home tables: the one-row joint table of the values every joint of a leg is locked at while
//! another one is swept (`theta1_deg,b2_m,theta3_deg,theta4_deg`, any unit of each joint's
//! quantity), as `synth` writes it and `synth --home` and `extract-dh --home` read it.
//!
//! When the joints' names are known, the columns are matched to them by name, in any order
//! (a `<leg>.` prefix naming the leg allowed); otherwise the columns are the joints in order
//! and their names name the joints.

use super::joint_quantity;
use crate::dh::JointKind;
use crate::error::{Error, Location, Result};
use crate::io::{Column, TableReader};
use crate::units;

/// The joints a home table gives values for.
#[derive(Debug, Clone, Copy)]
pub struct HomeJoints<'a> {
    /// The leg's name, as messages give it and as a column's `<leg>.` prefix may name it.
    pub leg: &'a str,
    /// Each joint's kind, in joint order.
    pub kinds: &'a [JointKind],
    /// Each joint's name, in joint order, when known: the columns are matched to them by
    /// name. `None`: the columns are the joints in order, and name them.
    pub names: Option<&'a [String]>,
}

/// The home values of a leg's joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Home {
    /// The joints' names: the ones given, or the table's columns in order.
    pub names: Vec<String>,
    /// One value per joint, in joint order (rad or m).
    pub values: Vec<f64>,
}

/// Home values given as a list in joint order, deg for a revolute joint and m for a prismatic
/// one (the units `synth` writes its home table in), in SI; `None` unless there is one value
/// per joint.
pub fn home_from_list(list: &[f64], kinds: &[JointKind]) -> Option<Vec<f64>> {
    (list.len() == kinds.len()).then(|| {
        list.iter()
            .zip(kinds)
            .map(|(&v, k)| match k {
                JointKind::Revolute => units::deg(v),
                JointKind::Prismatic => v,
            })
            .collect()
    })
}

/// Reads the one-row home table `path` (`-` is stdin) for `joints`. Every column must carry a
/// unit of its joint's quantity (an angle for a revolute joint, a length for a prismatic one);
/// with known names, a column that names no joint, a joint named twice and a joint no column
/// names are errors naming the column or the joint.
pub fn read_home(path: &str, joints: HomeJoints) -> Result<Home> {
    let mut t = TableReader::open(Some(path))?;
    let headers = t.headers().to_vec();
    let name = t.name().to_string();
    let at = |h: &str| Location::file(&name).at_line(1).at_field(h.to_string());
    let kinds = joints.kinds;
    if let Some(n) = joints.names.filter(|n| n.len() != kinds.len()) {
        return Err(Error::input(
            Location::file(&name),
            format!("{} joint names for {} joints", n.len(), kinds.len()),
        ));
    }
    // For every joint, its column's index in `headers`.
    let order: Vec<usize> = match joints.names {
        None => {
            if headers.len() != kinds.len() {
                return Err(Error::input(
                    Location::file(&name).at_line(1),
                    format!(
                        "{} columns for {} joints: give one home value per joint",
                        headers.len(),
                        kinds.len()
                    ),
                ));
            }
            (0..kinds.len()).collect()
        }
        Some(names) => match_columns(&headers, joints.leg, names, &at, &name)?,
    };
    let mut cols: Vec<Column> = Vec::new();
    let mut names = Vec::new();
    for (j, (&index, &kind)) in order.iter().zip(kinds).enumerate() {
        let h = &headers[index];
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
                    "joint {} is {}: expected a {} unit, found '{}'",
                    j + 1,
                    kind.name(),
                    q.name(),
                    unit.suffix
                ),
            ));
        }
        names.push(match joints.names {
            Some(n) => n[j].clone(),
            None => base.to_string(),
        });
        cols.push(Column {
            index,
            header: h.clone(),
            unit: Some(unit),
        });
    }
    if !t.next_record()? {
        return Err(Error::input(Location::file(&name), "no row of home values"));
    }
    let values = cols
        .iter()
        .map(|c| t.value(c))
        .collect::<Result<Vec<_>>>()?;
    if t.next_record()? {
        return Err(Error::input(
            Location::file(&name).at_line(t.line()),
            "a second row: the home table holds one row, the values every joint was locked at",
        ));
    }
    Ok(Home { names, values })
}

/// For every joint of `names`, the index of the column that names it (`<joint>_<unit>` or
/// `<leg>.<joint>_<unit>`).
fn match_columns(
    headers: &[String],
    leg: &str,
    names: &[String],
    at: &dyn Fn(&str) -> Location,
    file: &str,
) -> Result<Vec<usize>> {
    let list = names.join(", ");
    let mut order: Vec<Option<usize>> = vec![None; names.len()];
    for (index, h) in headers.iter().enumerate() {
        let base = units::split(h).map_or(h.as_str(), |(b, _)| b);
        let joint = base
            .strip_prefix(leg)
            .and_then(|b| b.strip_prefix('.'))
            .unwrap_or(base);
        let Some(j) = names.iter().position(|n| n == joint) else {
            return Err(Error::input(
                at(h),
                format!("'{joint}' is no joint of leg '{leg}' (its joints: {list})"),
            ));
        };
        if let Some(first) = order[j] {
            return Err(Error::input(
                at(h),
                format!(
                    "joint '{joint}' is given twice, also by column '{}'",
                    headers[first]
                ),
            ));
        }
        order[j] = Some(index);
    }
    order
        .into_iter()
        .zip(names)
        .map(|(o, n)| {
            o.ok_or_else(|| {
                Error::input(
                    Location::file(file).at_line(1),
                    format!(
                        "no column for joint '{n}': the home table gives every joint of leg '{leg}' ({list})"
                    ),
                )
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use JointKind::{Prismatic, Revolute};

    const KINDS: [JointKind; 4] = [Revolute, Prismatic, Revolute, Revolute];

    fn names() -> Vec<String> {
        ["theta1", "b2", "theta3", "theta4"]
            .map(String::from)
            .to_vec()
    }

    fn read(text: &str, named: bool) -> Result<Home> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("home.csv");
        std::fs::write(&p, text).unwrap();
        let n = names();
        read_home(
            p.to_str().unwrap(),
            HomeJoints {
                leg: "leg1",
                kinds: &KINDS,
                names: named.then_some(&n[..]),
            },
        )
    }

    #[test]
    fn columns_are_matched_by_name_in_any_order() {
        let want = vec![units::deg(30.0), 0.25, units::deg(-20.0), units::deg(90.0)];
        let ordered = read(
            "theta1_deg,b2_m,theta3_deg,theta4_deg\n30,0.25,-20,90\n",
            true,
        );
        assert_eq!(ordered.unwrap().values, want);
        let h = read(
            "theta4_deg,leg1.theta3_deg,b2_mm,theta1_deg\n90,-20,250,30\n",
            true,
        )
        .unwrap();
        assert_eq!(h.names, names());
        for (a, b) in h.values.iter().zip(&want) {
            assert!((a - b).abs() < 1e-15, "{a} {b}");
        }
        // Without names, the columns are the joints in order.
        let h = read("q1_deg,q2_m,q3_deg,q4_deg\n30,0.25,-20,90\n", false).unwrap();
        assert_eq!(h.names, ["q1", "q2", "q3", "q4"]);
        assert_eq!(h.values, want);
    }

    #[test]
    fn unknown_twice_and_missing_joints_are_named() {
        let err = |t: &str| read(t, true).unwrap_err().to_string();
        let e = err("theta1_deg,b2_m,theta3_deg,theta5_deg\n30,0.25,-20,90\n");
        assert!(e.contains("'theta5_deg'") && e.contains("theta4"), "{e}");
        let e = err("theta1_deg,b2_m,theta1_rad,theta4_deg\n30,0.25,-20,90\n");
        assert!(e.contains("'theta1_rad'") && e.contains("twice"), "{e}");
        let e = err("theta4_deg,theta1_deg,b2_m\n90,30,0.25\n");
        assert!(e.contains("no column for joint 'theta3'"), "{e}");
        let e = err("theta1_deg,b2_deg,theta3_deg,theta4_deg\n0,0,0,0\n");
        assert!(e.contains("'b2_deg'") && e.contains("length"), "{e}");
        let e = err("leg2.theta1_deg,b2_m,theta3_deg,theta4_deg\n0,0,0,0\n");
        assert!(e.contains("'leg2.theta1'"), "{e}");
    }
}
