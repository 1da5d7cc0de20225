//! The robot model: legs as serial chains of joints (standard DH, modified DH or general
//! origins and axes) with base and tool transforms, the wheel radius, and linear coupling
//! constraints between joints (the paper's Eq. 4 and 5).
//!
//! A model is loaded once from JSON (`"format": "tarantula-model/1"`), validated, and then
//! only read. A leg document (`"format": "tarantula-leg/1"`, what `extract-dh` writes) loads as
//! a model of that one leg.

pub mod axes;
mod forms;
mod json;
mod leg;
mod tables;
pub mod urdf;

pub use forms::EXACT;
pub use json::{leg_json, parse_pose, parse_transform, transform_json};
pub use leg::Leg;
pub use tables::{check_table, dependence_text, write_dh_table};

use crate::dh::Joint;
use crate::error::{Error, Location, Result};
use std::collections::HashMap;

/// Format tag of a model document.
pub const MODEL_FORMAT: &str = "tarantula-model/1";
/// Format tag of a single-leg document.
pub const LEG_FORMAT: &str = "tarantula-leg/1";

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
    layout: Layout,
}

/// Where each leg's joints sit in the global joint order, and the names looked up, so that
/// finding a joint or a leg costs the same for a model of four legs as for one of a million.
#[derive(Debug, Clone, PartialEq, Default)]
struct Layout {
    /// Global index of each leg's first joint, and the joint count at the end.
    offsets: Vec<usize>,
    /// Global index by full joint name `leg.joint`.
    joints: HashMap<String, usize>,
    /// Leg index by name.
    legs: HashMap<String, usize>,
}

impl Layout {
    fn new(legs: &[Leg]) -> Self {
        let mut offsets = Vec::with_capacity(legs.len() + 1);
        let mut joints = HashMap::new();
        let mut names = HashMap::with_capacity(legs.len());
        let mut next = 0;
        for (i, l) in legs.iter().enumerate() {
            offsets.push(next);
            names.entry(l.name.clone()).or_insert(i);
            for j in &l.joints {
                joints
                    .entry(format!("{}.{}", l.name, j.name))
                    .or_insert(next);
                next += 1;
            }
        }
        offsets.push(next);
        Layout {
            offsets,
            joints,
            legs: names,
        }
    }
}

/// The constraints solved for the independent joints: `q = M q_ind + psi p + c`, stored sparse.
#[derive(Debug, Clone, PartialEq, Default)]
struct Coupling {
    /// Per global joint: `None` if independent, else its expression in independent joints.
    dependent: Vec<Option<Resolved>>,
}

/// A dependent joint as a linear expression in independent joints and psi.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Resolved {
    /// (independent joint's global index, gain) terms.
    pub terms: Vec<(usize, f64)>,
    /// Gain on the pavement inclination psi.
    pub psi: f64,
    /// Constant offset (rad or m, as the joint).
    pub offset: f64,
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
            layout: Layout::default(),
        };
        model.layout = Layout::new(&model.legs);
        model.coupling = model.solve_constraints("<model>")?;
        Ok(model)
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
        self.layout.offsets.last().copied().unwrap_or(0)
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
        self.layout.offsets[leg]
    }

    /// The joint at a global index.
    pub fn joint(&self, index: usize) -> &Joint {
        let (leg, i) = self.locate(index);
        &self.legs[leg].joints[i]
    }

    /// The full name `leg.joint` of the joint at a global index.
    pub fn joint_name(&self, index: usize) -> String {
        let (leg, i) = self.locate(index);
        format!("{}.{}", self.legs[leg].name, self.legs[leg].joints[i].name)
    }

    /// The leg of the joint at a global index and its index in that leg.
    fn locate(&self, index: usize) -> (usize, usize) {
        assert!(
            index < self.joint_count(),
            "joint index {index} out of range"
        );
        // the last leg whose first joint is at or before `index` (legs without joints are
        // skipped: their offset equals the next leg's)
        let leg = self.layout.offsets.partition_point(|&o| o <= index) - 1;
        (leg, index - self.layout.offsets[leg])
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
        match leg {
            Some(_) => self.layout.joints.get(name).copied(),
            None => self.legs[0].joints.iter().position(|j| j.name == joint),
        }
    }

    /// Index of a leg by name.
    pub fn leg_index(&self, name: &str) -> Option<usize> {
        self.layout.legs.get(name).copied()
    }

    /// Whether a joint is set by a constraint rather than given.
    pub fn is_dependent(&self, joint: usize) -> bool {
        self.coupling.dependent[joint].is_some()
    }

    /// A dependent joint as solved from the constraints, `None` for an independent joint.
    pub fn dependence(&self, joint: usize) -> Option<&Resolved> {
        self.coupling.dependent[joint].as_ref()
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
}

fn add_term(terms: &mut Vec<(usize, f64)>, k: usize, g: f64) {
    match terms.iter_mut().find(|(j, _)| *j == k) {
        Some(t) => t.1 += g,
        None => terms.push((k, g)),
    }
}

// The forms a model is read from: a JSON document (the model or one leg) or a URDF robot
// (`urdf`), told apart here.
impl Model {
    /// Loads and validates a model (or leg) document, or a URDF robot, from a file (`-` =
    /// stdin).
    pub fn load(path: &str) -> Result<Self> {
        Ok(Self::load_with_notes(path, &[])?.0)
    }

    /// [`Model::load`], the legs of a URDF robot ending at `tool_links` (every leaf link when
    /// empty; a JSON model takes none), with what the URDF reader left out (nothing for JSON).
    /// A file is URDF when its name ends in `.urdf` or its text starts with `<`.
    pub fn load_with_notes(path: &str, tool_links: &[String]) -> Result<(Self, Vec<String>)> {
        let name = crate::io::display_name(Some(path), "<stdin>");
        let mut text = String::new();
        std::io::Read::read_to_string(&mut crate::io::open_input(Some(path))?, &mut text)
            .map_err(|e| Error::io(name.clone(), e))?;
        if path.to_ascii_lowercase().ends_with(".urdf") || text.trim_start().starts_with('<') {
            let urdf = urdf::read(&name, &text, tool_links)?;
            return Ok((urdf.model, urdf.notes));
        }
        if !tool_links.is_empty() {
            return Err(Error::input(
                Location::file(name),
                "tool links end the legs of a URDF robot: this model is JSON",
            ));
        }
        let value: serde_json::Value = crate::io::parse_json(&name, &text)?;
        Ok((Self::from_json(&name, value)?, vec![]))
    }
}
