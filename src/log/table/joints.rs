//! `sensor_msgs/msg/JointState` -> a joint table of the model (`t_s`, then every joint as
//! `<leg>.<joint>_<unit>` in deg or m, the columns `fk`, `ik` and `plot` read).
//!
//! A message may name any subset of the joints, in any order: each row is the state after
//! its message, the joints it does not name keeping their last value. Rows start once every
//! independent joint has a value; a dependent joint the topic never names follows the model's
//! constraints (pavement inclination 0). A NaN position is no value (the joint keeps its
//! last one); a message without positions gives no row.

use super::{Mapper, Message, Rows};
use crate::error::{Error, Location, Result};
use crate::joint_table::{joint_header, joint_to_default_unit};
use crate::log::cdr::{self, Value};
use crate::log::schema::Tree;
use crate::model::Model;
use std::collections::HashMap;
use std::sync::Arc;

/// How the names of a JointState map to the model's joints: `leg.joint`, `leg_joint` (the
/// names `model urdf` writes), a URDF's own joint names, and the names of a stated map.
#[derive(Clone)]
pub struct JointNames {
    model: Arc<Model>,
    names: HashMap<String, Vec<usize>>,
}

/// The format of a joint map document.
pub const MAP_FORMAT: &str = "tarantula-joint-map/1";

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct MapDoc {
    format: String,
    joints: std::collections::BTreeMap<String, String>,
}

impl JointNames {
    /// The names of `model`'s joints; `urdf`: the model was read from a URDF, whose joint
    /// names are unique in it, so a bare joint name is the joint (of every leg that shares
    /// it). `map` is a joint map document (`{"format": "tarantula-joint-map/1", "joints":
    /// {"<name in the bag>": "<leg>.<joint>"}}`), its names added to the model's.
    pub fn new(model: Model, urdf: bool, map: Option<&str>) -> Result<JointNames> {
        let mut names: HashMap<String, Vec<usize>> = HashMap::new();
        let full = model.joint_names();
        for (g, name) in full.iter().enumerate() {
            let (leg, joint) = name.split_once('.').unwrap_or(("", name));
            names.entry(name.clone()).or_default().push(g);
            names.entry(format!("{leg}_{joint}")).or_default().push(g);
            if urdf || model.legs.len() == 1 {
                names.entry(joint.to_string()).or_default().push(g);
            }
        }
        if let Some(path) = map {
            let doc: MapDoc = crate::io::read_json(Some(path))?;
            if doc.format != MAP_FORMAT {
                return Err(Error::input(
                    Location::file(path).at_field("format"),
                    format!("'{}', expected '{MAP_FORMAT}'", doc.format),
                ));
            }
            for (bag_name, joint) in doc.joints {
                let g = model.joint_index(&joint).ok_or_else(|| {
                    Error::input(
                        Location::file(path).at_field(format!("joints.{bag_name}")),
                        format!(
                            "unknown joint '{joint}' (the model's joints are: {})",
                            full.join(", ")
                        ),
                    )
                })?;
                names.insert(bag_name, vec![g]);
            }
        }
        for v in names.values_mut() {
            v.sort_unstable();
            v.dedup();
        }
        Ok(JointNames {
            model: Arc::new(model),
            names,
        })
    }

    /// The model's joints a name stands for.
    pub fn lookup(&self, name: &str) -> Option<&[usize]> {
        self.names.get(name).map(Vec::as_slice)
    }
}

/// The JointState mapper.
pub struct Joints {
    names: JointNames,
    name_node: u32,
    position_node: u32,
    ignore_unknown: bool,
    /// The names of the message before, and the joints each stands for.
    last_names: Vec<Vec<u8>>,
    last_joints: Vec<Option<Vec<usize>>>,
    /// Per joint: the value held (SI) and whether the topic gave one.
    q: Vec<f64>,
    given: Vec<bool>,
    /// The joints that must be given before rows start (the independent ones).
    needed: Vec<usize>,
    scratch: Vec<f64>,
    unknown: Vec<String>,
    nan: u64,
    empty: u64,
    before_all: u64,
}

impl Joints {
    pub fn new(tree: &Tree, names: JointNames, ignore_unknown: bool) -> Result<Joints> {
        let node = |p: &str| {
            tree.node(p).ok_or_else(|| {
                Error::input(
                    Location::default().at_field(tree.name.clone()),
                    format!("the definition has no field '{p}'"),
                )
            })
        };
        let model = &names.model;
        let n = model.joint_count();
        let needed = (0..n).filter(|&j| !model.is_dependent(j)).collect();
        Ok(Joints {
            name_node: node("name")?,
            position_node: node("position")?,
            ignore_unknown,
            last_names: Vec::new(),
            last_joints: Vec::new(),
            q: vec![0.0; n],
            given: vec![false; n],
            needed,
            scratch: vec![0.0; n],
            unknown: Vec::new(),
            nan: 0,
            empty: 0,
            before_all: 0,
            names,
        })
    }

    /// Looks the message's names up, again only when they differ from the message before.
    fn bind(&mut self, m: &Message<'_>) -> Result<()> {
        let texts = m
            .items
            .iter()
            .filter(|i| i.node == self.name_node)
            .filter_map(|i| match i.value {
                Value::Text(a, b) => Some((a, b)),
                _ => None,
            });
        let mut same = true;
        let mut count = 0;
        for (k, (a, b)) in texts.clone().enumerate() {
            let bytes = &m.data[a as usize..b as usize];
            if self.last_names.get(k).is_none_or(|l| l.as_slice() != bytes) {
                same = false;
                break;
            }
            count += 1;
        }
        if same && count == self.last_names.len() {
            return Ok(());
        }
        self.last_names.clear();
        self.last_joints.clear();
        for (a, b) in texts {
            let name = cdr::text(m.data, a, b).ok_or_else(|| {
                Error::input(
                    Location::default().at_field(m.channel.topic.clone()),
                    format!("message {}: a joint name is not UTF-8", m.index),
                )
            })?;
            let joints = self.names.lookup(name).map(<[usize]>::to_vec);
            if joints.is_none() {
                if !self.ignore_unknown {
                    return Err(Error::input(
                        Location::default().at_field(m.channel.topic.clone()),
                        format!(
                            "message {}: joint '{name}' is not in the model (its joints: {}); \
                             map it with --map or leave it out with --ignore-unknown",
                            m.index,
                            self.names.model.joint_names().join(", ")
                        ),
                    ));
                }
                if !self.unknown.iter().any(|u| u == name) && self.unknown.len() < 20 {
                    self.unknown.push(name.to_string());
                }
            }
            self.last_names.push(name.as_bytes().to_vec());
            self.last_joints.push(joints);
        }
        Ok(())
    }
}

impl Mapper for Joints {
    fn header(&self) -> Option<Vec<String>> {
        let model = &self.names.model;
        Some(
            (0..model.joint_count())
                .map(|j| joint_header(model, j))
                .collect(),
        )
    }

    fn rows(&mut self, m: &Message<'_>, rows: &mut Rows) -> Result<()> {
        self.bind(m)?;
        let mut in_position = false;
        let mut k = 0;
        let mut any = false;
        for item in m.items {
            if item.node != self.position_node {
                if in_position {
                    break;
                }
                continue;
            }
            match item.value {
                Value::Len(n) => {
                    if n == 0 {
                        break;
                    }
                    if n as usize != self.last_names.len() {
                        return Err(Error::input(
                            Location::default().at_field(m.channel.topic.clone()),
                            format!(
                                "message {}: {} names but {n} positions",
                                m.index,
                                self.last_names.len()
                            ),
                        ));
                    }
                    in_position = true;
                }
                Value::Float(v) => {
                    if let Some(joints) = &self.last_joints[k] {
                        if v.is_nan() {
                            self.nan += 1;
                        } else {
                            for &j in joints {
                                self.q[j] = v;
                                self.given[j] = true;
                            }
                            any = true;
                        }
                    }
                    k += 1;
                }
                _ => {}
            }
        }
        if !in_position {
            self.empty += 1;
            return Ok(());
        }
        if !any {
            return Ok(());
        }
        if !self.needed.iter().all(|&j| self.given[j]) {
            self.before_all += 1;
            return Ok(());
        }
        let model = &self.names.model;
        self.scratch.copy_from_slice(&self.q);
        model.apply_constraints(&mut self.scratch, 0.0);
        let row = rows.start(m.time);
        for j in 0..self.q.len() {
            let v = if self.given[j] {
                self.q[j]
            } else {
                self.scratch[j]
            };
            row.number(joint_to_default_unit(model, j, v));
        }
        rows.end(m.time, m.index);
        Ok(())
    }

    fn warnings(&self) -> Vec<String> {
        let topic = "JointState";
        let mut w = Vec::new();
        if !self.unknown.is_empty() {
            w.push(format!(
                "{topic}: joints not in the model left out: {}",
                self.unknown.join(", ")
            ));
        }
        if self.nan > 0 {
            w.push(format!(
                "{topic}: {} NaN positions (no value: the joint keeps its last one)",
                self.nan
            ));
        }
        if self.empty > 0 {
            w.push(format!(
                "{topic}: {} messages without positions gave no row",
                self.empty
            ));
        }
        let model = &self.names.model;
        let missing: Vec<String> = self
            .needed
            .iter()
            .filter(|&&j| !self.given[j])
            .map(|&j| model.joint_name(j))
            .collect();
        if !missing.is_empty() {
            w.push(format!(
                "{topic}: the topic never gives the joints {} (map them with --map)",
                missing.join(", ")
            ));
        } else if self.before_all > 0 {
            w.push(format!(
                "{topic}: {} messages before every joint had a value gave no row",
                self.before_all
            ));
        }
        w
    }
}
