//! URDF out: a `trunk` link (a box of the trunk size), per leg one link per joint frame, the
//! joints with origins, axes and limits, a fixed wheel link named after the leg at the tool
//! point, and the coupling constraints as `mimic` joints.

use super::rpy;
use crate::dh::{JointKind, Link};
use crate::error::{Error, Result};
use crate::model::{Model, dependence_text};
use crate::units::to_deg;
use nalgebra::Isometry3;
use std::fmt::Write;

/// Thickness of the trunk box drawn (m): the model knows only its length and breadth.
const TRUNK_THICKNESS: f64 = 0.02;

/// The model as a URDF document. A dependent joint becomes a `mimic` of the one independent
/// joint it follows, its offset evaluated at the pavement inclination `psi` (rad); a joint set
/// to a constant is written `fixed` at that value. A coupling over several joints has no
/// URDF form and is refused, as are prismatic or half-bounded joints without both limits.
pub fn write(model: &Model, psi: f64) -> Result<String> {
    let mut names: Vec<String> = vec!["trunk".into()];
    let mut out = String::new();
    let mut w = |s: String| out.push_str(&s);
    w("<?xml version=\"1.0\"?>\n".into());
    w(format!(
        "<!-- {}: written by `tarantula model urdf`. Kinematics only: effort and velocity limits \
         are unknown (0). Each leg's wheel link bears the leg's name. -->\n",
        escape(&model.name).replace("--", "- -")
    ));
    w(format!("<robot name=\"{}\">\n", escape(&model.name)));
    w("  <link name=\"trunk\">\n".into());
    if let Some(t) = model.trunk {
        w(format!(
            "    <!-- trunk {} m long (y) and {} m broad (x), drawn {TRUNK_THICKNESS} m thick -->\n",
            num(t.length),
            num(t.breadth)
        ));
        w(format!(
            "    <visual><geometry><box size=\"{} {} {TRUNK_THICKNESS}\"/></geometry></visual>\n",
            num(t.breadth),
            num(t.length)
        ));
    }
    w("  </link>\n".into());
    let global = model.joint_names();
    let urdf_name = |g: usize| global[g].replacen('.', "_", 1);
    for (l, leg) in model.legs.iter().enumerate() {
        let general = leg.to_general();
        let offset = model.leg_offset(l);
        let mut parent = "trunk".to_string();
        for (i, j) in general.joints.iter().enumerate() {
            let Link::General { origin, axis } = j.link() else {
                continue;
            };
            let g = offset + i;
            let mut origin = *origin;
            if i == 0 {
                origin = leg.base() * origin;
            }
            let name = urdf_name(g);
            let child = format!("{}_link{}", leg.name, i + 1);
            let mut kind = match (j.kind, j.min.is_finite(), j.max.is_finite()) {
                (JointKind::Revolute, false, false) => "continuous",
                (JointKind::Revolute, true, true) => "revolute",
                (JointKind::Prismatic, true, true) => "prismatic",
                _ => {
                    return Err(Error::geometry(format!(
                        "joint '{}' has no lower and upper limits: a URDF {} joint needs both",
                        global[g],
                        j.kind.name()
                    )));
                }
            };
            let mut mimic = None;
            if let Some(r) = model.dependence(g) {
                let (terms, constant) = (r.terms.as_slice(), r.offset);
                let value = constant + r.psi * psi;
                let mut note = format!(
                    "{} = {}",
                    global[g],
                    dependence_text(model, g).unwrap_or_default()
                );
                if r.psi != 0.0 {
                    note += &format!(", written for psi = {} deg", num(to_deg(psi)));
                }
                match terms {
                    [] => {
                        // A constant joint: its value folded into a fixed origin.
                        let motion = j.relinked(Link::General {
                            origin: Isometry3::identity(),
                            axis: *axis,
                        });
                        origin *= motion.transform(value);
                        kind = "fixed";
                    }
                    [(k, gain)] => mimic = Some((urdf_name(*k), *gain, value)),
                    _ => {
                        return Err(Error::geometry(format!(
                            "joint '{}' follows {} joints ({note}): URDF's mimic follows one",
                            global[g],
                            terms.len()
                        )));
                    }
                }
                w(format!("  <!-- {} -->\n", escape(&note)));
            }
            w(format!(
                "  <joint name=\"{}\" type=\"{kind}\">\n",
                escape(&name)
            ));
            w(origin_xml(&origin));
            w(format!("    <parent link=\"{}\"/>\n", escape(&parent)));
            w(format!("    <child link=\"{}\"/>\n", escape(&child)));
            if kind != "fixed" {
                w(format!(
                    "    <axis xyz=\"{} {} {}\"/>\n",
                    num(axis.x),
                    num(axis.y),
                    num(axis.z)
                ));
            }
            if kind == "revolute" || kind == "prismatic" {
                w(format!(
                    "    <limit lower=\"{}\" upper=\"{}\" effort=\"0\" velocity=\"0\"/>\n",
                    num(j.min),
                    num(j.max)
                ));
            }
            if let Some((followed, gain, value)) = &mimic {
                w(format!(
                    "    <mimic joint=\"{}\" multiplier=\"{}\" offset=\"{}\"/>\n",
                    escape(followed),
                    num(*gain),
                    num(*value)
                ));
            }
            w("  </joint>\n".into());
            w(format!("  <link name=\"{}\"/>\n", escape(&child)));
            names.extend([name, child.clone()]);
            parent = child;
        }
        let wheel = leg.name.clone();
        w(format!(
            "  <joint name=\"{}\" type=\"fixed\">\n",
            escape(&format!("{}_wheel", leg.name))
        ));
        w(origin_xml(general.tool()));
        w(format!("    <parent link=\"{}\"/>\n", escape(&parent)));
        w(format!("    <child link=\"{}\"/>\n", escape(&wheel)));
        w("  </joint>\n".into());
        if model.wheel_radius > 0.0 {
            let r = model.wheel_radius;
            w(format!(
                "  <!-- the wheel touches the ground at this link's origin; its hub is {} m back along z -->\n",
                num(r)
            ));
            w(format!(
                "  <link name=\"{}\"><visual><origin xyz=\"0 0 {}\" rpy=\"0 1.5707963267948966 0\"/><geometry><cylinder radius=\"{}\" length=\"{}\"/></geometry></visual></link>\n",
                escape(&wheel),
                num(-r),
                num(r),
                num(0.5 * r)
            ));
        } else {
            w(format!("  <link name=\"{}\"/>\n", escape(&wheel)));
        }
        names.extend([format!("{}_wheel", leg.name), wheel]);
    }
    w("</robot>\n".into());
    names.sort();
    if let Some(d) = names.windows(2).find(|p| p[0] == p[1]) {
        return Err(Error::geometry(format!(
            "two URDF elements would be named '{}': rename a leg or joint",
            d[0]
        )));
    }
    Ok(out)
}

fn origin_xml(t: &Isometry3<f64>) -> String {
    let p = t.translation.vector;
    let [r, pi, y] = rpy(t.rotation.to_rotation_matrix().matrix());
    let mut s = String::new();
    let _ = writeln!(
        s,
        "    <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>",
        num(p.x),
        num(p.y),
        num(p.z),
        num(r),
        num(pi),
        num(y)
    );
    s
}

/// A number in its shortest round-trip form; the rounding noise of exact zeros dropped.
fn num(x: f64) -> String {
    if x.abs() < 1e-15 {
        "0".into()
    } else {
        format!("{x}")
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
