//! Pose messages -> a pose table (`t_s,x_m,y_m,z_m,qw,qx,qy,qz`, what `fit-joint`,
//! `track path` and `plot` read): `geometry_msgs/msg/PoseStamped`,
//! `PoseWithCovarianceStamped`, `TransformStamped`, `nav_msgs/msg/Odometry`, and
//! `tf2_msgs/msg/TFMessage` for one parent -> child pair, either as published or chained
//! through the tree of transforms (the topic's and `/tf_static`'s, the latest of each).
//!
//! A pose with a NaN or a zero quaternion gives no row; a quaternion off unit length is
//! normalised (counted when off by more than 1e-3).

use super::{Mapper, Message, Options, Rows};
use crate::error::{Error, Location, Result};
use crate::io::pose_headers;
use crate::log::cdr::{self, Value};
use crate::log::schema::Tree;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use std::collections::HashMap;

/// The node ids of a pose's seven numbers (`x, y, z`, then `qx, qy, qz, qw`).
type PoseNodes = [u32; 7];

/// One transform of a TFMessage as read.
#[derive(Clone, Default)]
struct Tf {
    stamp: i64,
    parent: String,
    child: String,
    v: [f64; 7],
}

enum Kind {
    /// One pose per message.
    Single(PoseNodes),
    /// `TFMessage`: transforms, each with its frames and stamp.
    Tf {
        stamp: u32,
        parent: u32,
        child: u32,
        pose: PoseNodes,
    },
}

pub struct Poses {
    kind: Kind,
    parent: Option<String>,
    child: Option<String>,
    chain: bool,
    use_stamps: bool,
    /// Pairs seen when none was named (the first is taken; a second is an error).
    pair: Option<(String, String)>,
    /// The latest transform to each child frame: its parent, pose and stamp.
    edges: HashMap<String, (String, Isometry3<f64>, i64)>,
    tfs: Vec<Tf>,
    bad: u64,
    off_unit: u64,
    incomplete: u64,
}

/// A frame name as tf2 takes it (no leading `/`).
fn frame(name: &str) -> &str {
    name.trim_start_matches('/')
}

fn nodes(tree: &Tree, prefix: &str, position: &str, rotation: &str) -> Option<PoseNodes> {
    let n = |s: &str| tree.node(&format!("{prefix}{s}"));
    Some([
        n(&format!("{position}.x"))?,
        n(&format!("{position}.y"))?,
        n(&format!("{position}.z"))?,
        n(&format!("{rotation}.x"))?,
        n(&format!("{rotation}.y"))?,
        n(&format!("{rotation}.z"))?,
        n(&format!("{rotation}.w"))?,
    ])
}

/// The pose of seven numbers, `None` when it is not finite or its quaternion is zero;
/// `off` is set when the quaternion was off unit length by more than 1e-3.
fn isometry(v: &[f64; 7], off: &mut bool) -> Option<Isometry3<f64>> {
    if v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let q = Quaternion::new(v[6], v[3], v[4], v[5]);
    let norm = q.norm();
    if norm < 1e-9 {
        return None;
    }
    *off = (norm - 1.0).abs() > 1e-3;
    Some(Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::from_quaternion(q),
    ))
}

impl Poses {
    /// The pose mapper of `tree`'s type, `None` when it is not a pose type.
    pub fn new(tree: &Tree, options: &Options) -> Result<Option<Poses>> {
        let kind = match tree.name.as_str() {
            "geometry_msgs/msg/PoseStamped" => nodes(tree, "pose.", "position", "orientation"),
            "geometry_msgs/msg/PoseWithCovarianceStamped" | "nav_msgs/msg/Odometry" => {
                nodes(tree, "pose.pose.", "position", "orientation")
            }
            "geometry_msgs/msg/TransformStamped" => {
                nodes(tree, "transform.", "translation", "rotation")
            }
            "tf2_msgs/msg/TFMessage" => {
                let pose = nodes(tree, "transforms.transform.", "translation", "rotation");
                let stamp = tree.node("transforms.header.stamp");
                let parent = tree.node("transforms.header.frame_id");
                let child = tree.node("transforms.child_frame_id");
                return match (pose, stamp, parent, child) {
                    (Some(pose), Some(stamp), Some(parent), Some(child)) => Ok(Some(Poses::with(
                        Kind::Tf {
                            stamp,
                            parent,
                            child,
                            pose,
                        },
                        options,
                    )?)),
                    _ => Err(Error::input(
                        Location::default().at_field(tree.name.clone()),
                        "the definition lacks the fields of a TFMessage",
                    )),
                };
            }
            _ => return Ok(None),
        };
        let kind = kind.ok_or_else(|| {
            Error::input(
                Location::default().at_field(tree.name.clone()),
                "the definition lacks the fields of a pose",
            )
        })?;
        Ok(Some(Poses::with(Kind::Single(kind), options)?))
    }

    fn with(kind: Kind, o: &Options) -> Result<Poses> {
        let is_tf = matches!(kind, Kind::Tf { .. });
        let named = o.parent.is_some() || o.child.is_some();
        if (named || o.chain) && !is_tf {
            return Err(Error::usage(
                Location::default().at_field(o.topic.clone()),
                "--parent, --child and --chain are for a tf2_msgs/msg/TFMessage topic",
            ));
        }
        if o.chain && !(o.parent.is_some() && o.child.is_some()) {
            return Err(Error::usage(
                Location::default().at_field(o.topic.clone()),
                "--chain needs --parent and --child",
            ));
        }
        if o.parent.is_some() != o.child.is_some() {
            return Err(Error::usage(
                Location::default().at_field(o.topic.clone()),
                "--parent and --child go together",
            ));
        }
        Ok(Poses {
            kind,
            parent: o.parent.as_deref().map(|f| frame(f).to_string()),
            child: o.child.as_deref().map(|f| frame(f).to_string()),
            chain: o.chain,
            use_stamps: o.time != Some(super::TimeSource::Log),
            pair: None,
            edges: HashMap::new(),
            tfs: Vec::new(),
            bad: 0,
            off_unit: 0,
            incomplete: 0,
        })
    }

    /// Reads the transforms of a TFMessage into `self.tfs`.
    fn read_tfs(&mut self, m: &Message<'_>) {
        let Kind::Tf {
            stamp,
            parent,
            child,
            pose,
        } = self.kind
        else {
            return;
        };
        self.tfs.clear();
        let text = |a, b| {
            cdr::text(m.data, a, b)
                .map(|s| frame(s).to_string())
                .unwrap_or_default()
        };
        for item in m.items {
            if item.node == stamp {
                self.tfs.push(Tf::default());
            }
            let Some(t) = self.tfs.last_mut() else {
                continue;
            };
            match item.value {
                Value::Time(s, ns) if item.node == stamp => {
                    t.stamp = cdr::time_ns(s, ns);
                }
                Value::Text(a, b) if item.node == parent => t.parent = text(a, b),
                Value::Text(a, b) if item.node == child => t.child = text(a, b),
                Value::Float(v) => {
                    if let Some(k) = pose.iter().position(|&n| n == item.node) {
                        t.v[k] = v;
                    }
                }
                _ => {}
            }
        }
    }

    /// Updates the tree with the transforms read.
    fn update_edges(&mut self) {
        for t in &self.tfs {
            let mut off = false;
            match isometry(&t.v, &mut off) {
                Some(p) => {
                    self.edges
                        .insert(t.child.clone(), (t.parent.clone(), p, t.stamp));
                }
                None => self.bad += 1,
            }
        }
    }

    /// The frames from `f` up to the root of its tree, `f` first, each with its pose in the
    /// root frame.
    fn to_root(&self, f: &str) -> Vec<(String, Isometry3<f64>)> {
        let mut out = vec![(f.to_string(), Isometry3::identity())];
        let mut here = f.to_string();
        // poses of each frame in the frames above, composed as the walk goes up
        let mut up: Vec<Isometry3<f64>> = Vec::new();
        while let Some((parent, p, _)) = self.edges.get(&here) {
            if out.len() > self.edges.len() {
                break; // a loop in the tree
            }
            up.push(*p);
            here = parent.clone();
            out.push((here.clone(), Isometry3::identity()));
        }
        // out[k] holds frame k; its pose in the root is the product of the edges above it
        let n = out.len();
        let mut acc = Isometry3::identity();
        for k in (0..n - 1).rev() {
            acc *= up[k];
            out[k].1 = acc;
        }
        out
    }

    /// The pose of `child` in `parent` through the tree, with the edges (children) it used.
    fn chained(&self, parent: &str, child: &str) -> Option<(Isometry3<f64>, Vec<String>)> {
        let c = self.to_root(child);
        let p = self.to_root(parent);
        let (ci, pi) = c
            .iter()
            .enumerate()
            .find_map(|(i, (f, _))| p.iter().position(|(g, _)| g == f).map(|j| (i, j)))?;
        let used = c[..ci]
            .iter()
            .chain(&p[..pi])
            .map(|(f, _)| f.clone())
            .collect();
        // poses in the root of the common ancestor: take the ancestor's out of both
        let anc = c[ci].1;
        let in_anc = |x: &Isometry3<f64>| anc.inverse() * x;
        Some((in_anc(&p[0].1).inverse() * in_anc(&c[0].1), used))
    }

    fn write(&mut self, t: i64, pose: &[f64; 7], m: &Message<'_>, rows: &mut Rows) {
        let mut off = false;
        match isometry(pose, &mut off) {
            Some(p) => {
                self.off_unit += u64::from(off);
                rows.start(t).pose(&p);
                rows.end(t, m.index);
            }
            None => self.bad += 1,
        }
    }

    fn pair_error(&self, topic: &str, seen: &[(String, String)]) -> Error {
        let list: Vec<String> = seen.iter().map(|(p, c)| format!("{p} -> {c}")).collect();
        Error::usage(
            Location::default().at_field(topic.to_string()),
            format!(
                "the topic holds several frame pairs ({}): choose one with --parent and --child",
                list.join(", ")
            ),
        )
    }
}

impl Mapper for Poses {
    fn header(&self) -> Option<Vec<String>> {
        Some(pose_headers("").to_vec())
    }

    fn rows(&mut self, m: &Message<'_>, rows: &mut Rows) -> Result<()> {
        if let Kind::Single(nodes) = self.kind {
            let mut v = [f64::NAN; 7];
            for item in m.items {
                if let (Some(k), Value::Float(x)) =
                    (nodes.iter().position(|&n| n == item.node), item.value)
                {
                    v[k] = x;
                }
            }
            self.write(m.time, &v, m, rows);
            return Ok(());
        }
        self.read_tfs(m);
        let use_stamps = self.use_stamps;
        let time = |tf_stamp: i64| if use_stamps { tf_stamp } else { m.log_time };
        if self.chain {
            self.update_edges();
            let (Some(parent), Some(child)) = (self.parent.clone(), self.child.clone()) else {
                return Ok(());
            };
            let updated: Vec<(String, i64)> = self
                .tfs
                .iter()
                .map(|t| (t.child.clone(), t.stamp))
                .collect();
            match self.chained(&parent, &child) {
                Some((pose, used)) => {
                    let stamps: Vec<i64> = updated
                        .iter()
                        .filter(|(c, _)| used.contains(c))
                        .map(|(_, s)| *s)
                        .collect();
                    if let Some(&s) = stamps.iter().max() {
                        let t = time(s);
                        let p = pose.translation.vector;
                        let q = pose.rotation;
                        let v = [p.x, p.y, p.z, q.i, q.j, q.k, q.w];
                        self.write(t, &v, m, rows);
                    }
                }
                None => self.incomplete += 1,
            }
            return Ok(());
        }
        let tfs = std::mem::take(&mut self.tfs);
        for t in &tfs {
            let wanted = match (&self.parent, &self.child, &self.pair) {
                (Some(p), Some(c), _) => *p == t.parent && *c == t.child,
                (_, _, Some((p, c))) => {
                    if *p != t.parent || *c != t.child {
                        let seen = [(p.clone(), c.clone()), (t.parent.clone(), t.child.clone())];
                        return Err(self.pair_error(&m.channel.topic, &seen));
                    }
                    true
                }
                _ => {
                    self.pair = Some((t.parent.clone(), t.child.clone()));
                    true
                }
            };
            if wanted {
                let tt = time(t.stamp);
                self.write(tt, &t.v, m, rows);
            }
        }
        self.tfs = tfs;
        Ok(())
    }

    fn extra(&mut self, m: &Message<'_>) {
        self.read_tfs(m);
        self.update_edges();
    }

    fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if self.bad > 0 {
            w.push(format!(
                "{} poses with a NaN or a zero quaternion gave no row",
                self.bad
            ));
        }
        if self.off_unit > 0 {
            w.push(format!(
                "{} quaternions off unit length by more than 1e-3 were normalised",
                self.off_unit
            ));
        }
        if self.incomplete > 0 {
            if let (Some(p), Some(c)) = (&self.parent, &self.child) {
                w.push(format!(
                    "{} messages came before the tree linked {p} to {c}: no row",
                    self.incomplete
                ));
            }
        }
        w
    }
}
