//! A model as tables: the check listing (legs, joints, limits, what sets each joint) and the DH
//! table (CSV) of a model in standard or modified DH.

use super::Model;
use crate::dh::{Convention, JointKind, Link};
use crate::error::{Error, Result};
use crate::io::TableWriter;
use crate::units::to_deg;

/// One line of summary, then one aligned row per joint: leg, joint, kind, form, limits (deg
/// or m) and what sets it (`input`, or its constraint solved in independent joints and psi).
pub fn check_table(model: &Model) -> String {
    let n = model.joint_count();
    let independent = (0..n).filter(|&j| !model.is_dependent(j)).count();
    let mut out = format!(
        "model '{}': {} leg{}, {n} joint{}, {independent} independent",
        model.name,
        model.legs.len(),
        plural(model.legs.len()),
        plural(n)
    );
    if model.wheel_radius > 0.0 {
        out += &format!("; wheel radius {} m", model.wheel_radius);
    }
    if let Some(t) = model.trunk {
        out += &format!("; trunk {} m x {} m", t.length, t.breadth);
    }
    out.push('\n');
    let mut rows = vec![["leg", "joint", "kind", "form", "min", "max", "set by"].map(String::from)];
    let mut g = 0;
    for leg in &model.legs {
        for j in &leg.joints {
            let (min, max) = match j.kind {
                JointKind::Revolute => (limit(to_deg(j.min), "deg"), limit(to_deg(j.max), "deg")),
                JointKind::Prismatic => (limit(j.min, "m"), limit(j.max, "m")),
            };
            let set_by = dependence_text(model, g).map_or("input".into(), |e| format!("= {e}"));
            rows.push([
                leg.name.clone(),
                j.name.clone(),
                j.kind.name().to_string(),
                j.link().convention().name().to_string(),
                min,
                max,
                set_by,
            ]);
            g += 1;
        }
    }
    let widths: Vec<usize> = (0..7)
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    for r in &rows {
        let cells: Vec<String> = r
            .iter()
            .zip(&widths)
            .map(|(cell, &w)| format!("{cell:<w$}"))
            .collect();
        out += cells.join("  ").trim_end();
        out.push('\n');
    }
    out
}

/// A dependent joint's value in independent joints and psi (`-1 x leg1.theta1 + psi`),
/// `None` for an independent joint.
pub fn dependence_text(model: &Model, joint: usize) -> Option<String> {
    let r = model.dependence(joint)?;
    let mut terms: Vec<(f64, String)> = r
        .terms
        .iter()
        .map(|&(k, g)| (g, model.joint_name(k)))
        .collect();
    if r.psi != 0.0 {
        terms.push((r.psi, "psi".into()));
    }
    let mut text = String::new();
    for (i, (g, name)) in terms.iter().enumerate() {
        let sign = match (i, *g < 0.0) {
            (0, true) => "-",
            (0, false) => "",
            (_, true) => " - ",
            (_, false) => " + ",
        };
        text += sign;
        if g.abs() != 1.0 {
            text += &format!("{} x ", g.abs());
        }
        text += name;
    }
    let offset = match model.joint(joint).kind {
        JointKind::Revolute => format!("{} deg", to_deg(r.offset.abs())),
        JointKind::Prismatic => format!("{} m", r.offset.abs()),
    };
    if terms.is_empty() {
        text = if r.offset < 0.0 {
            format!("-{offset}")
        } else {
            offset
        };
    } else if r.offset != 0.0 {
        text += if r.offset < 0.0 { " - " } else { " + " };
        text += &offset;
    }
    Some(text)
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

fn limit(v: f64, unit: &str) -> String {
    if v.is_finite() {
        format!("{} {unit}", (v * 1e9).round() / 1e9)
    } else {
        "none".into()
    }
}

/// Writes the DH table of a model whose legs are all in standard or all in modified DH:
/// `leg,joint,kind`, then `a_m,alpha_deg,b_m,theta_deg` (and `beta_deg` when a beta is not 0)
/// for standard DH, `alpha_deg,a_m,theta_deg,d_m` (Craig's column order; a and alpha are
/// `a_{i-1}`, `alpha_{i-1}`) for modified DH. Base and tool transforms are not in the table.
pub fn write_dh_table(model: &Model, convention: Convention, out: &mut TableWriter) -> Result<()> {
    let with_beta = model
        .legs
        .iter()
        .flat_map(|l| &l.joints)
        .any(|j| j.dh().is_some_and(|d| d.beta != 0.0));
    let mut header = vec!["leg", "joint", "kind"];
    header.extend(match convention {
        Convention::Standard => vec!["a_m", "alpha_deg", "b_m", "theta_deg"],
        Convention::Modified => vec!["alpha_deg", "a_m", "theta_deg", "d_m"],
        Convention::General => {
            return Err(Error::geometry(
                "a DH table is standard or modified DH, not general",
            ));
        }
    });
    if with_beta {
        header.push("beta_deg");
    }
    out.header(&header)?;
    for leg in &model.legs {
        for j in &leg.joints {
            out.text(&leg.name)?;
            out.text(&j.name)?;
            out.text(j.kind.name())?;
            let values = match (j.link(), convention) {
                (Link::Standard(d), Convention::Standard) => {
                    let mut v = vec![d.a, to_deg(d.alpha), d.b, to_deg(d.theta)];
                    if with_beta {
                        v.push(to_deg(d.beta));
                    }
                    v
                }
                (Link::Modified(m), Convention::Modified) => {
                    vec![to_deg(m.alpha), m.a, to_deg(m.theta), m.d]
                }
                (link, _) => {
                    return Err(Error::geometry(format!(
                        "leg '{}', joint '{}' is in {} form, not {convention} DH",
                        leg.name,
                        j.name,
                        link.convention()
                    )));
                }
            };
            for v in values {
                out.number(v)?;
            }
            out.end_row()?;
        }
    }
    Ok(())
}
