//! The model file (`tarantula-model/1`) and the leg document (`tarantula-leg/1`): reading with
//! errors that name the key, and writing each leg back in the form it was given.

use super::{Constraint, Coupling, LEG_FORMAT, Layout, Leg, MODEL_FORMAT, Model, Trunk};
use crate::dh::{Convention, Dh, Joint, JointKind, Link, Mdh};
use crate::document::Fields;
use crate::error::{Error, Location, Result};
use crate::units::{self, Quantity};
use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use serde_json::{Value, json};

impl Model {
    /// Reads a model from a parsed JSON document; `file` names it in messages.
    pub fn from_json(file: &str, value: Value) -> Result<Self> {
        let mut f = Fields::new(file, "", value)?;
        let format = f.string("format")?;
        if format == LEG_FORMAT {
            let name = f.opt_string("name")?.unwrap_or_else(|| "leg".into());
            let wheel_radius = f
                .opt_quantity("wheel_radius", Quantity::Length)?
                .unwrap_or(0.0);
            // A leg document may carry its own diagnostics under "report"; they are not model data.
            f.take("report");
            f.take("notes");
            let leg = parse_leg_fields(&mut f, name.clone(), Convention::Standard)?;
            f.finish()?;
            let mut model = Model::new(name, vec![leg], vec![], wheel_radius, None)?;
            check_wheel_radius(file, wheel_radius)?;
            model.notes = "single leg".into();
            return Ok(model);
        }
        if format != MODEL_FORMAT {
            return Err(f.error(
                "format",
                format!("expected \"{MODEL_FORMAT}\" or \"{LEG_FORMAT}\", found \"{format}\""),
            ));
        }
        let name = f.opt_string("name")?.unwrap_or_else(|| "robot".into());
        let notes = f.opt_string("notes")?.unwrap_or_default();
        let convention = parse_convention(&mut f, Convention::Standard)?;
        let wheel_radius = f
            .opt_quantity("wheel_radius", Quantity::Length)?
            .unwrap_or(0.0);
        check_wheel_radius(file, wheel_radius)?;
        let trunk = match f.take("trunk") {
            None => None,
            Some(v) => {
                let mut t = Fields::new(file, "trunk", v)?;
                let length = t.quantity("length", Quantity::Length)?;
                let breadth = t.quantity("breadth", Quantity::Length)?;
                if length <= 0.0 || breadth <= 0.0 {
                    return Err(t.error_here("length and breadth must be positive"));
                }
                t.finish()?;
                Some(Trunk { length, breadth })
            }
        };
        let leg_values = f
            .opt_array("legs")?
            .ok_or_else(|| f.error("legs", "missing key (an array of legs)"))?;
        if leg_values.is_empty() {
            return Err(f.error("legs", "a model needs at least one leg"));
        }
        let mut legs = Vec::new();
        let mut leg_names = std::collections::HashSet::new();
        for (i, v) in leg_values.into_iter().enumerate() {
            let mut lf = Fields::new(file, format!("legs[{i}]"), v)?;
            let name = lf.string("name")?;
            if !leg_names.insert(name.clone()) {
                return Err(lf.error("name", format!("duplicate leg name '{name}'")));
            }
            let leg = parse_leg_fields(&mut lf, name, convention)?;
            lf.finish()?;
            legs.push(leg);
        }
        let raw_constraints = f.opt_array("constraints")?.unwrap_or_default();
        let layout = Layout::new(&legs);
        let mut model = Model {
            name,
            notes,
            wheel_radius,
            trunk,
            legs,
            constraints: vec![],
            coupling: Coupling::default(),
            layout,
        };
        for (i, v) in raw_constraints.into_iter().enumerate() {
            let c = model.parse_constraint(file, i, v)?;
            model.constraints.push(c);
        }
        f.finish()?;
        model.coupling = model.solve_constraints(file)?;
        Ok(model)
    }

    fn parse_constraint(&self, file: &str, i: usize, v: Value) -> Result<Constraint> {
        let mut cf = Fields::new(file, format!("constraints[{i}]"), v)?;
        let joint_name = cf.string("joint")?;
        let joint = self.joint_index(&joint_name).ok_or_else(|| {
            cf.error(
                "joint",
                format!(
                    "unknown joint '{joint_name}' (joints are: {})",
                    self.joint_names().join(", ")
                ),
            )
        })?;
        let kind = self.joint(joint).kind;
        let mut terms = Vec::new();
        for (t, tv) in cf
            .opt_array("terms")?
            .unwrap_or_default()
            .into_iter()
            .enumerate()
        {
            let mut tf = Fields::new(file, format!("constraints[{i}].terms[{t}]"), tv)?;
            let name = tf.string("joint")?;
            let idx = self
                .joint_index(&name)
                .ok_or_else(|| tf.error("joint", format!("unknown joint '{name}'")))?;
            if self.joint(idx).kind != kind {
                return Err(tf.error(
                    "joint",
                    format!(
                        "'{name}' is {}, '{joint_name}' is {}: a gain cannot mix units",
                        self.joint(idx).kind.name(),
                        kind.name()
                    ),
                ));
            }
            if idx == joint {
                return Err(tf.error("joint", "a joint cannot depend on itself"));
            }
            let gain = tf.opt_number("gain")?.unwrap_or(1.0);
            tf.finish()?;
            terms.push((idx, gain));
        }
        let psi_gain = cf.opt_number("psi_gain")?.unwrap_or(0.0);
        if psi_gain != 0.0 && kind != JointKind::Revolute {
            return Err(cf.error(
                "psi_gain",
                "psi is an angle: only revolute joints can depend on it",
            ));
        }
        let q = match kind {
            JointKind::Revolute => Quantity::Angle,
            JointKind::Prismatic => Quantity::Length,
        };
        let offset = cf.opt_quantity("offset", q)?.unwrap_or(0.0);
        cf.finish()?;
        if self.constraints.iter().any(|c| c.joint == joint) {
            return Err(Error::input(
                Location::file(file).at_field(format!("constraints[{i}].joint")),
                format!("'{joint_name}' is constrained twice"),
            ));
        }
        Ok(Constraint {
            joint,
            terms,
            psi_gain,
            offset,
        })
    }

    /// The model as a JSON document (SI lengths in m, angles in deg).
    pub fn to_json(&self) -> Value {
        let names = self.joint_names();
        let constraints: Vec<Value> = self
            .constraints
            .iter()
            .map(|c| {
                let j = self.joint(c.joint);
                let mut v = json!({
                    "joint": names[c.joint],
                    "terms": c.terms.iter().map(|&(k, g)| json!({"joint": names[k], "gain": g})).collect::<Vec<_>>(),
                    "psi_gain": c.psi_gain,
                });
                match j.kind {
                    JointKind::Revolute => v["offset_deg"] = json!(units::to_deg(c.offset)),
                    JointKind::Prismatic => v["offset_m"] = json!(c.offset),
                }
                v
            })
            .collect();
        let mut doc = json!({
            "format": MODEL_FORMAT,
            "name": self.name,
            "notes": self.notes,
            "dh_convention": "standard",
            "wheel_radius_m": self.wheel_radius,
        });
        if let Some(t) = self.trunk {
            doc["trunk"] = json!({"length_m": t.length, "breadth_m": t.breadth});
        }
        doc["legs"] = Value::Array(self.legs.iter().map(leg_json).collect());
        doc["constraints"] = Value::Array(constraints);
        doc
    }
}

fn check_wheel_radius(file: &str, r: f64) -> Result<()> {
    if r < 0.0 {
        return Err(Error::input(
            Location::file(file).at_field("wheel_radius_m"),
            format!("wheel radius must not be negative, found {r} m"),
        ));
    }
    Ok(())
}

/// Reads a `dh_convention` member (`default` when absent).
fn parse_convention(f: &mut Fields<'_>, default: Convention) -> Result<Convention> {
    match f.opt_string("dh_convention")? {
        None => Ok(default),
        Some(c) => Convention::from_name(&c).ok_or_else(|| {
            f.error(
                "dh_convention",
                format!("expected \"standard\", \"modified\" or \"general\", found \"{c}\""),
            )
        }),
    }
}

fn parse_leg_fields(f: &mut Fields<'_>, name: String, convention: Convention) -> Result<Leg> {
    let file = f.file();
    let convention = parse_convention(f, convention)?;
    let base = match f.take("base") {
        None => Isometry3::identity(),
        Some(v) => parse_transform(file, &f.child("base"), v)?,
    };
    let mut tool = match f.take("tool") {
        None => Isometry3::identity(),
        Some(v) => parse_transform(file, &f.child("tool"), v)?,
    };
    let jv = f
        .opt_array("joints")?
        .ok_or_else(|| f.error("joints", "missing key (an array of joints)"))?;
    let mut joints: Vec<Joint> = Vec::new();
    let mut names: Vec<String> = Vec::new();
    // Fixed joints of a general chain, folded into the next joint's origin (or the tool).
    let mut fixed = Isometry3::identity();
    for (i, v) in jv.into_iter().enumerate() {
        let mut jf = Fields::new(file, f.child(&format!("joints[{i}]")), v)?;
        let jname = jf.string("name")?;
        if jname.contains('.') || jname.is_empty() {
            return Err(jf.error(
                "name",
                format!("joint name '{jname}' must be non-empty and contain no '.'"),
            ));
        }
        if names.contains(&jname) {
            return Err(jf.error("name", format!("duplicate joint name '{jname}'")));
        }
        names.push(jname.clone());
        let kind = match (jf.string("kind")?.as_str(), convention) {
            ("revolute", _) => JointKind::Revolute,
            ("prismatic", _) => JointKind::Prismatic,
            ("fixed", Convention::General) => {
                let origin = parse_origin(&mut jf)?;
                jf.finish()?;
                fixed *= origin;
                continue;
            }
            (other, Convention::General) => {
                return Err(jf.error(
                    "kind",
                    format!("expected \"revolute\", \"prismatic\" or \"fixed\", found \"{other}\""),
                ));
            }
            (other, _) => {
                return Err(jf.error(
                    "kind",
                    format!(
                        "expected \"revolute\" or \"prismatic\" (\"fixed\" only in a general chain), found \"{other}\""
                    ),
                ));
            }
        };
        let link = match convention {
            Convention::Standard => Link::Standard(Dh {
                a: jf.quantity("a", Quantity::Length)?,
                alpha: jf.quantity("alpha", Quantity::Angle)?,
                b: jf.quantity("b", Quantity::Length)?,
                theta: jf.quantity("theta", Quantity::Angle)?,
                beta: jf.opt_quantity("beta", Quantity::Angle)?.unwrap_or(0.0),
            }),
            Convention::Modified => Link::Modified(Mdh {
                a: jf.quantity("a", Quantity::Length)?,
                alpha: jf.quantity("alpha", Quantity::Angle)?,
                theta: jf.quantity("theta", Quantity::Angle)?,
                d: jf.quantity("d", Quantity::Length)?,
            }),
            Convention::General => {
                let origin = fixed * parse_origin(&mut jf)?;
                fixed = Isometry3::identity();
                let axis = match jf.take("axis") {
                    None => Vector3::z_axis(),
                    Some(v) => parse_axis(&jf, v)?,
                };
                Link::General { origin, axis }
            }
        };
        let q = match kind {
            JointKind::Revolute => Quantity::Angle,
            JointKind::Prismatic => Quantity::Length,
        };
        let min = jf.opt_quantity("min", q)?.unwrap_or(f64::NEG_INFINITY);
        let max = jf.opt_quantity("max", q)?.unwrap_or(f64::INFINITY);
        if min > max {
            return Err(jf.error(
                "min",
                format!("limits are reversed: min {min} > max {max} (SI units)"),
            ));
        }
        jf.finish()?;
        joints.push(Joint::with_link(jname, kind, link, min, max));
    }
    if joints.is_empty() {
        return Err(f.error("joints", "a leg needs at least one moving joint"));
    }
    tool = fixed * tool;
    Ok(Leg::new(name, base, tool, joints))
}

/// A general joint's `origin` (identity when absent).
fn parse_origin(jf: &mut Fields<'_>) -> Result<Isometry3<f64>> {
    match jf.take("origin") {
        None => Ok(Isometry3::identity()),
        Some(v) => parse_transform(jf.file(), &jf.child("origin"), v),
    }
}

/// A general joint's `axis`: three numbers, not all zero, normalised.
fn parse_axis(jf: &Fields<'_>, v: Value) -> Result<Unit<Vector3<f64>>> {
    let xyz = v
        .as_array()
        .filter(|a| a.len() == 3)
        .and_then(|a| a.iter().map(|x| x.as_f64()).collect::<Option<Vec<_>>>())
        .ok_or_else(|| jf.error("axis", "expected [x, y, z]"))?;
    let axis = Vector3::new(xyz[0], xyz[1], xyz[2]);
    let n = axis.norm();
    if !(n.is_finite() && n > 1e-9) {
        return Err(jf.error("axis", format!("not a direction: norm {n}")));
    }
    Ok(Unit::new_normalize(axis))
}

/// Reads `{"translation_m": [x,y,z], "rotation": [[3x3]] | "rpy_deg": [r,p,y] | "quaternion": [w,x,y,z]}`.
pub fn parse_transform(file: &str, path: &str, v: Value) -> Result<Isometry3<f64>> {
    let mut f = Fields::new(file, path, v)?;
    let t = f
        .opt_quantity_array("translation", Quantity::Length)?
        .unwrap_or(vec![0.0; 3]);
    if t.len() != 3 {
        return Err(f.error(
            "translation_m",
            format!("expected 3 numbers, found {}", t.len()),
        ));
    }
    let matrix = f.take("rotation");
    let rpy = f.opt_quantity_array("rpy", Quantity::Angle)?;
    let quat = f.take("quaternion");
    let given = [matrix.is_some(), rpy.is_some(), quat.is_some()]
        .iter()
        .filter(|&&g| g)
        .count();
    if given > 1 {
        return Err(f.error_here("give one of 'rotation', 'rpy_deg', 'quaternion'"));
    }
    let rotation = if let Some(m) = matrix {
        let rows = m
            .as_array()
            .filter(|r| r.len() == 3)
            .ok_or_else(|| f.error("rotation", "expected a 3x3 array of numbers"))?;
        let mut r = Matrix3::zeros();
        for (i, row) in rows.iter().enumerate() {
            let row = row
                .as_array()
                .filter(|r| r.len() == 3)
                .ok_or_else(|| f.error("rotation", "expected a 3x3 array of numbers"))?;
            for (j, x) in row.iter().enumerate() {
                r[(i, j)] = x
                    .as_f64()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| f.error("rotation", "expected a 3x3 array of finite numbers"))?;
            }
        }
        let err = (r.transpose() * r - Matrix3::identity()).abs().max();
        if err > 1e-6 || r.determinant() < 0.0 {
            return Err(f.error(
                "rotation",
                format!(
                    "not a rotation: |R^T R - I| = {err:.3e}, det = {:.6}",
                    r.determinant()
                ),
            ));
        }
        // Re-orthonormalise the few ulps a printed matrix loses.
        UnitQuaternion::from_rotation_matrix(&crate::rotation::nearest(&r))
    } else if let Some(a) = rpy {
        if a.len() != 3 {
            return Err(f.error("rpy_deg", format!("expected 3 angles, found {}", a.len())));
        }
        UnitQuaternion::from_euler_angles(a[0], a[1], a[2])
    } else if let Some(q) = quat {
        let q = q
            .as_array()
            .filter(|q| q.len() == 4)
            .and_then(|q| q.iter().map(|x| x.as_f64()).collect::<Option<Vec<_>>>())
            .ok_or_else(|| f.error("quaternion", "expected [w, x, y, z]"))?;
        let quat = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
        let n = quat.norm();
        if (n - 1.0).abs() > 1e-6 {
            return Err(f.error("quaternion", format!("not a unit quaternion: norm {n}")));
        }
        UnitQuaternion::from_quaternion(quat)
    } else {
        UnitQuaternion::identity()
    };
    f.finish()?;
    Ok(Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        rotation,
    ))
}

/// Like [`parse_transform`], but nothing may be left out: a pose the user measured (a camera's
/// mounting, a reference frame) states its translation and one rotation form, so that `{}`
/// is an error naming the missing keys rather than the identity.
pub fn parse_pose(file: &str, path: &str, v: Value) -> Result<Isometry3<f64>> {
    if let Value::Object(map) = &v {
        let has = |base: &str| {
            map.keys()
                .any(|k| k == base || k.starts_with(&format!("{base}_")))
        };
        let mut missing = Vec::new();
        if !has("translation") {
            missing.push("'translation_m'");
        }
        if !(has("rotation") || has("rpy") || has("quaternion")) {
            missing.push("one of 'rotation', 'rpy_deg', 'quaternion'");
        }
        if !missing.is_empty() {
            let at = if path.is_empty() { "." } else { path };
            return Err(Error::input(
                Location::file(file).at_field(at),
                format!(
                    "missing {}: a pose states both its translation and its rotation",
                    missing.join(" and ")
                ),
            ));
        }
    }
    parse_transform(file, path, v)
}

/// A transform as JSON: translation in m and the rotation matrix.
pub fn transform_json(t: &Isometry3<f64>) -> Value {
    let r = t.rotation.to_rotation_matrix();
    let m = r.matrix();
    let clean = |x: f64| if x.abs() < 1e-15 { 0.0 } else { x };
    json!({
        "translation_m": [t.translation.x, t.translation.y, t.translation.z],
        "rotation": (0..3).map(|i| (0..3).map(|j| clean(m[(i, j)])).collect::<Vec<_>>()).collect::<Vec<_>>(),
    })
}

/// A leg as JSON: the element of a model's `legs` array, its joints in the form they were
/// given (`dh_convention` written when not standard; beta only when not zero).
pub fn leg_json(l: &Leg) -> Value {
    let convention = match l.convention() {
        Some(c) => c,
        // joints of mixed forms: all written as general joints
        None if !l.joints.is_empty() => return leg_json(&l.to_general()),
        None => Convention::Standard,
    };
    let joints: Vec<Value> = l.joints.iter().map(joint_json).collect();
    let mut v = json!({"name": l.name});
    if convention != Convention::Standard {
        v["dh_convention"] = json!(convention.name());
    }
    v["base"] = transform_json(l.base());
    v["tool"] = transform_json(l.tool());
    v["joints"] = Value::Array(joints);
    v
}

fn joint_json(j: &Joint) -> Value {
    let mut v = json!({"name": j.name, "kind": j.kind.name()});
    match j.link() {
        Link::Standard(d) => {
            v["a_m"] = json!(d.a);
            v["alpha_deg"] = json!(units::to_deg(d.alpha));
            v["b_m"] = json!(d.b);
            v["theta_deg"] = json!(units::to_deg(d.theta));
            if d.beta != 0.0 {
                v["beta_deg"] = json!(units::to_deg(d.beta));
            }
        }
        Link::Modified(m) => {
            v["a_m"] = json!(m.a);
            v["alpha_deg"] = json!(units::to_deg(m.alpha));
            v["theta_deg"] = json!(units::to_deg(m.theta));
            v["d_m"] = json!(m.d);
        }
        Link::General { origin, axis } => {
            v["origin"] = transform_json(origin);
            v["axis"] = json!([axis.x, axis.y, axis.z]);
        }
    }
    let (min, max, suffix) = match j.kind {
        JointKind::Revolute => (units::to_deg(j.min), units::to_deg(j.max), "deg"),
        JointKind::Prismatic => (j.min, j.max, "m"),
    };
    if min.is_finite() {
        v[format!("min_{suffix}")] = json!(min);
    }
    if max.is_finite() {
        v[format!("max_{suffix}")] = json!(max);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pose_names_what_it_leaves_out_and_reads_what_it_gives() {
        let e = parse_pose("e.json", "", json!({})).unwrap_err().to_string();
        assert!(
            e.contains("e.json, '.': missing 'translation_m' and one of 'rotation', 'rpy_deg', 'quaternion'"),
            "{e}"
        );
        let e = parse_pose("e.json", "", json!({"quaternion": [1, 0, 0, 0]}))
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing 'translation_m':"), "{e}");
        // 90 deg of yaw: x goes to y
        let p = parse_pose(
            "e.json",
            "",
            json!({"translation_mm": [100, 0, 0], "rpy_deg": [0, 0, 90]}),
        )
        .unwrap();
        let x = p * nalgebra::Point3::new(1.0, 0.0, 0.0);
        assert!(
            (x - nalgebra::Point3::new(0.1, 1.0, 0.0)).norm() < 1e-15,
            "{x}"
        );
        // the model's transforms may still leave parts out
        assert_eq!(
            parse_transform("m.json", "base", json!({})).unwrap(),
            Isometry3::identity()
        );
    }
}
