//! MCAP out, to look at beside the original log (Foxglove, PlotJuggler): the robot's URDF on
//! `/robot_description` (`std_msgs/msg/String`) and its frames on `/tf`
//! (`tf2_msgs/msg/TFMessage`), or a tracked pose on a topic of its own
//! (`geometry_msgs/msg/PoseStamped`) and on `/tf`, written with the `mcap` crate, zstd-compressed chunks, the
//! ROS 2 profile, `ros2msg` schemas and CDR messages, as rosbag2 writes them.
//!
//! The frames are the links of the URDF that `model urdf` writes: per leg `<leg>_link<i>`
//! after joint i (the first one's parent the `trunk`), then the wheel link named after the
//! leg at the tool point, each transform from the link before.

use super::schema::definition_text;
use crate::error::{Error, Location, Result};
use crate::fk::{self, Frame};
use crate::io::Output;
use crate::model::{Leg, Model};
use ::mcap::write::NoSeek;
use nalgebra::Isometry3;
use std::collections::BTreeMap;

/// A little-endian CDR message being written (XCDR1, as [`super::cdr`] reads it).
pub struct CdrWriter {
    pub data: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl CdrWriter {
    /// A message with its encapsulation header (little-endian CDR).
    pub fn new() -> Self {
        CdrWriter {
            data: vec![0, 1, 0, 0],
        }
    }

    /// Empties the message, keeping its header and memory.
    pub fn clear(&mut self) {
        self.data.truncate(4);
    }

    fn align(&mut self, n: usize) {
        while (self.data.len() - 4) % n != 0 {
            self.data.push(0);
        }
    }

    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.data.extend(v.to_le_bytes());
    }

    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.data.extend(v.to_le_bytes());
    }

    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.data.extend(v.to_le_bytes());
    }

    pub fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.data.extend(s.as_bytes());
        self.data.push(0);
    }

    /// A `builtin_interfaces/Time` of `ns` nanoseconds since the epoch.
    pub fn time(&mut self, ns: i64) {
        self.i32(ns.div_euclid(1_000_000_000) as i32);
        self.u32(ns.rem_euclid(1_000_000_000) as u32);
    }
}

/// The transforms of a model's frames on `/tf`, per row of joint values.
pub struct TfFrames {
    /// Per selected leg: its general form and its link names (`<leg>_link<i>`, then `<leg>`).
    legs: Vec<(usize, Leg, Vec<String>)>,
}

impl TfFrames {
    /// The frames of the legs `legs` of `model`.
    pub fn new(model: &Model, legs: &[usize]) -> TfFrames {
        let legs = legs
            .iter()
            .map(|&l| {
                let leg = &model.legs[l];
                // the link names of `urdf::write`: frame i after joint i, the wheel link last
                let mut names: Vec<String> = (1..=leg.joints.len())
                    .map(|i| format!("{}_link{i}", leg.name))
                    .collect();
                names.push(leg.name.clone());
                (l, leg.to_general(), names)
            })
            .collect();
        TfFrames { legs }
    }

    /// The `TFMessage` of the joint values `q` (all the model's, SI) at `t_ns`, into `out`
    /// (`poses` is room for the frames, reused across calls).
    pub fn encode(
        &self,
        model: &Model,
        q: &[f64],
        t_ns: i64,
        poses: &mut Vec<Isometry3<f64>>,
        out: &mut CdrWriter,
    ) {
        out.clear();
        let count: usize = self.legs.iter().map(|(_, _, n)| n.len()).sum();
        out.u32(count as u32);
        for (l, leg, names) in &self.legs {
            fk::frames(leg, &q[model.leg_offset(*l)..], Frame::Trunk, poses);
            // poses: frame 0 (the leg's base), frames 1..n, the tool
            for (i, name) in names.iter().enumerate() {
                let (parent, relative) = if i == 0 {
                    ("trunk", poses[1])
                } else {
                    (names[i - 1].as_str(), poses[i].inverse() * poses[i + 1])
                };
                transform(out, t_ns, parent, name, &relative);
            }
        }
    }
}

/// Writes one transform of a `TFMessage` (or a `TransformStamped`): the frame `child` in
/// `parent` at `t_ns`.
fn transform(out: &mut CdrWriter, t_ns: i64, parent: &str, child: &str, pose: &Isometry3<f64>) {
    out.time(t_ns);
    out.string(parent);
    out.string(child);
    let p = pose.translation.vector;
    let r = pose.rotation;
    for v in [p.x, p.y, p.z, r.i, r.j, r.k, r.w] {
        out.f64(v);
    }
}

/// An MCAP file being written: `/tf` messages, with `/robot_description` before the first,
/// or poses (on their topic and on `/tf`).
pub struct McapOut {
    writer: ::mcap::Writer<NoSeek<Output>>,
    tf: u16,
    description: Option<(u16, String)>,
    /// The channel of [`McapOut::pose`]'s `PoseStamped` messages.
    poses: Option<u16>,
    name: String,
    sequence: u32,
    message: CdrWriter,
}

fn failed(name: &str, e: ::mcap::McapError) -> Error {
    Error::input(Location::file(name), format!("writing MCAP: {e}"))
}

impl McapOut {
    /// Creates `path` (atomically, as every output), with the URDF `urdf` to write on
    /// `/robot_description` when given.
    pub fn create(path: &str, urdf: Option<String>) -> Result<McapOut> {
        McapOut::open(path, urdf, None)
    }

    /// Creates `path` for poses: `PoseStamped` messages on `topic`, the same transforms on
    /// `/tf` ([`McapOut::pose`]).
    pub fn for_poses(path: &str, topic: &str) -> Result<McapOut> {
        McapOut::open(path, None, Some(topic))
    }

    fn open(path: &str, urdf: Option<String>, poses: Option<&str>) -> Result<McapOut> {
        let output = Output::create(Some(path))?;
        let name = output.name().to_string();
        let options = ::mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("tarantula ", env!("CARGO_PKG_VERSION")))
            .compression(Some(::mcap::Compression::Zstd))
            .disable_seeking(true);
        let mut writer = options
            .create(NoSeek::new(output))
            .map_err(|e| failed(&name, e))?;
        let mut channel = |topic: &str, type_name: &str| -> Result<u16> {
            let text = definition_text(type_name).expect("a standard type");
            let schema = writer
                .add_schema(type_name, "ros2msg", text.as_bytes())
                .map_err(|e| failed(&name, e))?;
            writer
                .add_channel(schema, topic, "cdr", &BTreeMap::new())
                .map_err(|e| failed(&name, e))
        };
        let description = match urdf {
            Some(u) => Some((channel("/robot_description", "std_msgs/msg/String")?, u)),
            None => None,
        };
        let poses = match poses {
            Some(topic) => Some(channel(topic, "geometry_msgs/msg/PoseStamped")?),
            None => None,
        };
        let tf = channel("/tf", "tf2_msgs/msg/TFMessage")?;
        Ok(McapOut {
            writer,
            tf,
            description,
            poses,
            name,
            sequence: 0,
            message: CdrWriter::new(),
        })
    }

    fn put(&mut self, channel: u16, t_ns: i64, data: &[u8]) -> Result<()> {
        let t = t_ns.max(0) as u64;
        self.sequence += 1;
        let header = ::mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: t,
            publish_time: t,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| failed(&self.name, e))
    }

    /// Writes a `/tf` message (a TFMessage's CDR) logged at `t_ns`.
    pub fn tf(&mut self, t_ns: i64, data: &[u8]) -> Result<()> {
        if let Some((channel, urdf)) = self.description.take() {
            let mut m = CdrWriter::new();
            m.string(&urdf);
            self.put(channel, t_ns, &m.data)?;
        }
        self.put(self.tf, t_ns, data)
    }

    /// Writes the pose of the frame `child` in `parent` at `t_ns`: a `PoseStamped` on the
    /// poses' topic, a one-transform `TFMessage` on `/tf`. Only for [`McapOut::for_poses`].
    pub fn pose(
        &mut self,
        t_ns: i64,
        parent: &str,
        child: &str,
        pose: &Isometry3<f64>,
    ) -> Result<()> {
        let channel = self.poses.expect("an MCAP file for poses");
        let mut m = std::mem::take(&mut self.message);
        m.clear();
        m.time(t_ns);
        m.string(parent);
        let (p, r) = (pose.translation.vector, pose.rotation);
        for v in [p.x, p.y, p.z, r.i, r.j, r.k, r.w] {
            m.f64(v);
        }
        self.put(channel, t_ns, &m.data)?;
        m.clear();
        m.u32(1);
        transform(&mut m, t_ns, parent, child, pose);
        let tf = self.tf;
        let done = self.put(tf, t_ns, &m.data);
        self.message = m;
        done
    }

    /// Ends the file (summary, footer) and moves it into place.
    pub fn finish(mut self) -> Result<()> {
        self.writer.finish().map_err(|e| failed(&self.name, e))?;
        self.writer.into_inner().into_inner().commit()
    }
}
