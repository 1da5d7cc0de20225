//! The robot model: legs as serial DH chains with base and tool transforms, the wheel radius,
//! and linear coupling constraints between joints (the paper's Eq. 4 and 5).
//!
//! A model is loaded once from JSON (`"format": "tarantula-model/1"`), validated, and then
//! only read. A leg document (`"format": "tarantula-leg/1"`, what `extract-dh` writes) loads as
//! a model of that one leg.

use crate::dh::{Affine, Dh, Joint, JointKind, Link, Mdh};
use crate::document::Fields;
use crate::error::{Error, Location, Result};
use crate::units::{self, Quantity};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use serde_json::{Value, json};

/// Format tag of a model document.
pub const MODEL_FORMAT: &str = "tarantula-model/1";
/// Format tag of a single-leg document.
pub const LEG_FORMAT: &str = "tarantula-leg/1";

/// One leg: trunk -> DH frame 0 (`base`), the DH joints, last DH frame -> tool point (`tool`).
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// Leg name, unique in the model (e.g. `leg1`).
    pub name: String,
    /// The DH chain from the trunk outward.
    pub joints: Vec<Joint>,
    base: Isometry3<f64>,
    tool: Isometry3<f64>,
    /// `base` and `tool` as matrices, the form forward kinematics composes.
    base_affine: Affine,
    tool_affine: Affine,
}

impl Leg {
    /// A leg from its name, base and tool transforms and DH chain.
    pub fn new(
        name: impl Into<String>,
        base: Isometry3<f64>,
        tool: Isometry3<f64>,
        joints: Vec<Joint>,
    ) -> Self {
        Leg {
            name: name.into(),
            joints,
            base,
            tool,
            base_affine: Affine::from_isometry(&base),
            tool_affine: Affine::from_isometry(&tool),
        }
    }

    /// Pose of the leg's DH frame 0 in the trunk frame.
    pub fn base(&self) -> &Isometry3<f64> {
        &self.base
    }

    /// Pose of the tool point (wheel contact) in the last DH frame.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }

    /// Replaces the base transform (e.g. to express the leg in another trunk frame).
    pub fn set_base(&mut self, base: Isometry3<f64>) {
        self.base = base;
        self.base_affine = Affine::from_isometry(&base);
    }

    /// [`Leg::base`] as a matrix.
    pub fn base_affine(&self) -> &Affine {
        &self.base_affine
    }

    /// [`Leg::tool`] as a matrix.
    pub fn tool_affine(&self) -> &Affine {
        &self.tool_affine
    }
}

/// Dependent joint = sum of gain x other joint + psi_gain x psi + offset (Eq. 4, Eq. 5).
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Global index of the dependent joint.
    pub joint: usize,
    /// (global joint index, gain) terms.
    pub terms: Vec<(usize, f64)>,
    /// Gain on the pavement inclination psi (revolute joints only).
    pub psi_gain: f64,
    /// Constant offset (rad or m, as the dependent joint).
    pub offset: f64,
}

/// Size of the trunk rectangle through the proximal joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trunk {
    /// Length along the direction of travel (m).
    pub length: f64,
    /// Breadth across it (m).
    pub breadth: f64,
}

/// A validated robot model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Model name.
    pub name: String,
    /// Free text: where the numbers come from.
    pub notes: String,
    /// Wheel radius (m), 0 when the tool is not a wheel.
    pub wheel_radius: f64,
    /// Trunk size, when known.
    pub trunk: Option<Trunk>,
    /// The legs.
    pub legs: Vec<Leg>,
    /// Coupling constraints, as given.
    pub constraints: Vec<Constraint>,
    coupling: Coupling,
}

/// The constraints solved for the independent joints: `q = M q_ind + psi p + c`, stored sparse.
#[derive(Debug, Clone, PartialEq, Default)]
struct Coupling {
    /// Per global joint: `None` if independent, else its expression in independent joints.
    dependent: Vec<Option<Resolved>>,
}

/// A dependent joint as a linear expression in independent joints and psi.
#[derive(Debug, Clone, PartialEq, Default)]
struct Resolved {
    terms: Vec<(usize, f64)>,
    psi: f64,
    offset: f64,
}

impl Model {
    /// Builds and validates a model from its parts.
    pub fn new(
        name: impl Into<String>,
        legs: Vec<Leg>,
        constraints: Vec<Constraint>,
        wheel_radius: f64,
        trunk: Option<Trunk>,
    ) -> Result<Self> {
        let mut model = Model {
            name: name.into(),
            notes: String::new(),
            wheel_radius,
            trunk,
            legs,
            constraints,
            coupling: Coupling::default(),
        };
        model.coupling = model.solve_constraints("<model>")?;
        Ok(model)
    }

    /// Loads and validates a model (or leg) document from a file (`-` = stdin).
    pub fn load(path: &str) -> Result<Self> {
        let name = crate::io::display_name(Some(path), "<stdin>");
        let value: Value = crate::io::read_json(Some(path))?;
        Self::from_json(&name, value)
    }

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
            let leg = parse_leg_fields(&mut f, name.clone(), "standard")?;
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
        let convention = parse_convention(&mut f, "standard")?;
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
        for (i, v) in leg_values.into_iter().enumerate() {
            let mut lf = Fields::new(file, format!("legs[{i}]"), v)?;
            let name = lf.string("name")?;
            if legs.iter().any(|l: &Leg| l.name == name) {
                return Err(lf.error("name", format!("duplicate leg name '{name}'")));
            }
            let leg = parse_leg_fields(&mut lf, name, convention)?;
            lf.finish()?;
            legs.push(leg);
        }
        let raw_constraints = f.opt_array("constraints")?.unwrap_or_default();
        let mut model = Model {
            name,
            notes,
            wheel_radius,
            trunk,
            legs,
            constraints: vec![],
            coupling: Coupling::default(),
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

    /// Resolves the constraints into terms over independent joints (rejecting cycles).
    fn solve_constraints(&self, file: &str) -> Result<Coupling> {
        let n = self.joint_count();
        let mut by_joint: Vec<Option<&Constraint>> = vec![None; n];
        for c in &self.constraints {
            if c.joint >= n || c.terms.iter().any(|&(j, _)| j >= n) {
                return Err(Error::input(
                    Location::file(file).at_field("constraints"),
                    "constraint names a joint index outside the model",
                ));
            }
            by_joint[c.joint] = Some(c);
        }
        let mut dependent: Vec<Option<Resolved>> = vec![None; n];
        // state: 0 = unvisited, 1 = in progress, 2 = done
        let mut state = vec![0u8; n];
        fn resolve(
            j: usize,
            by_joint: &[Option<&Constraint>],
            state: &mut [u8],
            dependent: &mut [Option<Resolved>],
            names: &[String],
            file: &str,
        ) -> Result<()> {
            if state[j] == 2 {
                return Ok(());
            }
            if state[j] == 1 {
                return Err(Error::input(
                    Location::file(file).at_field("constraints"),
                    format!("constraints form a cycle through '{}'", names[j]),
                ));
            }
            state[j] = 1;
            if let Some(c) = by_joint[j] {
                let mut terms: Vec<(usize, f64)> = Vec::new();
                let mut psi = c.psi_gain;
                let mut offset = c.offset;
                for &(k, gain) in &c.terms {
                    resolve(k, by_joint, state, dependent, names, file)?;
                    match &dependent[k] {
                        None => add_term(&mut terms, k, gain),
                        Some(sub) => {
                            for &(m, g) in &sub.terms {
                                add_term(&mut terms, m, gain * g);
                            }
                            psi += gain * sub.psi;
                            offset += gain * sub.offset;
                        }
                    }
                }
                dependent[j] = Some(Resolved { terms, psi, offset });
            }
            state[j] = 2;
            Ok(())
        }
        let names = self.joint_names();
        for j in 0..n {
            resolve(j, &by_joint, &mut state, &mut dependent, &names, file)?;
        }
        Ok(Coupling { dependent })
    }

    /// Number of joints over all legs.
    pub fn joint_count(&self) -> usize {
        self.legs.iter().map(|l| l.joints.len()).sum()
    }

    /// Global indices of every joint of the given legs, leg by leg.
    pub fn leg_joints(&self, legs: &[usize]) -> Vec<usize> {
        legs.iter()
            .flat_map(|&l| {
                let o = self.leg_offset(l);
                o..o + self.legs[l].joints.len()
            })
            .collect()
    }

    /// Global index of a leg's first joint.
    pub fn leg_offset(&self, leg: usize) -> usize {
        self.legs[..leg].iter().map(|l| l.joints.len()).sum()
    }

    /// The joint at a global index.
    pub fn joint(&self, index: usize) -> &Joint {
        let mut i = index;
        for l in &self.legs {
            if i < l.joints.len() {
                return &l.joints[i];
            }
            i -= l.joints.len();
        }
        panic!("joint index {index} out of range")
    }

    /// Full joint names `leg.joint`, in global order. A single-leg model also answers to the
    /// bare joint name in [`Model::joint_index`].
    pub fn joint_names(&self) -> Vec<String> {
        self.legs
            .iter()
            .flat_map(|l| {
                l.joints
                    .iter()
                    .map(move |j| format!("{}.{}", l.name, j.name))
            })
            .collect()
    }

    /// Global index of a joint named `leg.joint` (or `joint` in a single-leg model).
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        let (leg, joint) = match name.split_once('.') {
            Some((l, j)) => (Some(l), j),
            None if self.legs.len() == 1 => (None, name),
            None => return None,
        };
        let mut offset = 0;
        for l in &self.legs {
            if leg.is_none_or(|n| n == l.name) {
                if let Some(i) = l.joints.iter().position(|j| j.name == joint) {
                    return Some(offset + i);
                }
            }
            offset += l.joints.len();
        }
        None
    }

    /// Index of a leg by name.
    pub fn leg_index(&self, name: &str) -> Option<usize> {
        self.legs.iter().position(|l| l.name == name)
    }

    /// Whether a joint is set by a constraint rather than given.
    pub fn is_dependent(&self, joint: usize) -> bool {
        self.coupling.dependent[joint].is_some()
    }

    /// The independent joints that the given joints depend on (themselves if independent).
    pub fn independent_inputs(&self, joints: impl IntoIterator<Item = usize>) -> Vec<usize> {
        let mut out: Vec<usize> = Vec::new();
        for j in joints {
            match &self.coupling.dependent[j] {
                None => out.push(j),
                Some(r) => out.extend(r.terms.iter().map(|&(k, _)| k)),
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Fills the dependent joints of `q` (global order, length [`Model::joint_count`]) from its
    /// independent ones and the pavement inclination `psi` (rad).
    pub fn apply_constraints(&self, q: &mut [f64], psi: f64) {
        for (j, dep) in self.coupling.dependent.iter().enumerate() {
            if let Some(r) = dep {
                q[j] = r.terms.iter().map(|&(k, g)| g * q[k]).sum::<f64>() + r.psi * psi + r.offset;
            }
        }
    }

    /// The first joint of `q` (global order) outside its limits, if any.
    pub fn limit_violation(
        &self,
        q: &[f64],
        joints: impl IntoIterator<Item = usize>,
    ) -> Option<usize> {
        joints
            .into_iter()
            .find(|&j| !self.joint(j).within_limits(q[j]))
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

fn add_term(terms: &mut Vec<(usize, f64)>, k: usize, g: f64) {
    match terms.iter_mut().find(|(j, _)| *j == k) {
        Some(t) => t.1 += g,
        None => terms.push((k, g)),
    }
}

/// The link forms of the model file's `dh_convention`.
const CONVENTIONS: [&str; 3] = ["standard", "modified", "general"];

/// Reads a `dh_convention` member (`default` when absent).
fn parse_convention(f: &mut Fields<'_>, default: &'static str) -> Result<&'static str> {
    match f.opt_string("dh_convention")? {
        None => Ok(default),
        Some(c) => CONVENTIONS.into_iter().find(|&k| k == c).ok_or_else(|| {
            f.error(
                "dh_convention",
                format!("expected \"standard\", \"modified\" or \"general\", found \"{c}\""),
            )
        }),
    }
}

fn parse_leg_fields(f: &mut Fields<'_>, name: String, convention: &'static str) -> Result<Leg> {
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
            ("fixed", "general") => {
                let origin = parse_origin(&mut jf)?;
                jf.finish()?;
                fixed *= origin;
                continue;
            }
            (other, "general") => {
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
            "standard" => Link::Standard(Dh {
                a: jf.quantity("a", Quantity::Length)?,
                alpha: jf.quantity("alpha", Quantity::Angle)?,
                b: jf.quantity("b", Quantity::Length)?,
                theta: jf.quantity("theta", Quantity::Angle)?,
                beta: jf.opt_quantity("beta", Quantity::Angle)?.unwrap_or(0.0),
            }),
            "modified" => Link::Modified(Mdh {
                a: jf.quantity("a", Quantity::Length)?,
                alpha: jf.quantity("alpha", Quantity::Angle)?,
                theta: jf.quantity("theta", Quantity::Angle)?,
                d: jf.quantity("d", Quantity::Length)?,
            }),
            _ => {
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
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&r))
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
    let convention = l.joints[0].link().convention();
    let joints: Vec<Value> = l.joints.iter().map(joint_json).collect();
    let mut v = json!({"name": l.name});
    if convention != "standard" {
        v["dh_convention"] = json!(convention);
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

/// A unit vector direction check used by the self-check: rotation of every frame orthonormal.
pub fn is_orthonormal(t: &Isometry3<f64>) -> bool {
    let r = t.rotation.to_rotation_matrix();
    let m = r.matrix();
    (m.transpose() * m - Matrix3::identity()).abs().max() < 1e-9
        && (m.determinant() - 1.0).abs() < 1e-9
}
