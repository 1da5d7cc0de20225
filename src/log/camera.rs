//! The camera topics of a bag: images (`sensor_msgs/msg/Image`, `CompressedImage`) one
//! message after another, streamed, with their times (the header stamp, or the log time),
//! and the camera's calibration (`sensor_msgs/msg/CameraInfo`, its first message).
//!
//! A topic is named, or else taken as the bag's only topic of the types asked for. A topic
//! the bag lacks is an error listing the topics it has; one of another type is an error
//! naming its type; an error in a message names the topic and the message's 1-based index.

use super::cdr::{self, Item, Value};
use super::schema::Tree;
use super::table::{TimeSource, check_encoding, no_such_topic, tree_of};
use super::{Bag, Channel, Visit};
use crate::error::{Error, Location, Result};

pub const IMAGE: &str = "sensor_msgs/msg/Image";
pub const COMPRESSED_IMAGE: &str = "sensor_msgs/msg/CompressedImage";
pub const CAMERA_INFO: &str = "sensor_msgs/msg/CameraInfo";

/// The pixels of an image message, as the message holds them.
#[derive(Debug, Clone, Copy)]
pub enum Pixels<'a> {
    /// A `sensor_msgs/msg/Image`: `height` rows of `step` bytes, pixels as `encoding`
    /// (`mono8`, `rgb8`, ...) names them.
    Raw {
        width: u32,
        height: u32,
        encoding: &'a str,
        big_endian: bool,
        step: u32,
        data: &'a [u8],
    },
    /// A `sensor_msgs/msg/CompressedImage`: its `format` (`jpeg`, `png`, `rgb8; jpeg
    /// compressed bgr8`, ...) and the file's bytes.
    Compressed { format: &'a str, data: &'a [u8] },
}

/// One image message of the topic.
pub struct ImageMessage<'a> {
    pub topic: &'a str,
    /// 1-based index among the topic's messages.
    pub index: u64,
    /// Its time, ns since the epoch: the header stamp, or the log time.
    pub time_ns: i64,
    pub pixels: Pixels<'a>,
}

impl ImageMessage<'_> {
    /// An input error about this message (the bag is named by [`read_images`]).
    pub fn error(&self, what: impl std::fmt::Display) -> Error {
        message_error(self.topic, self.index, what)
    }

    /// Where the message is, for an error that is then told [`ImageMessage::within`] it.
    pub fn at(&self) -> Location {
        Location::default().at_field(self.topic.to_string())
    }

    /// An input error at [`ImageMessage::at`], its text told to be about this message.
    pub fn within(&self, e: Error) -> Error {
        match e {
            Error::Input { location, message } => Error::Input {
                location,
                message: format!("message {}: {message}", self.index),
            },
            other => other,
        }
    }
}

fn message_error(topic: &str, index: u64, what: impl std::fmt::Display) -> Error {
    Error::input(
        Location::default().at_field(topic.to_string()),
        format!("message {index}: {what}"),
    )
}

/// A camera's calibration as a `CameraInfo` message gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraInfo {
    /// Where it comes from (`BAG`, topic), for messages.
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub distortion_model: String,
    pub d: Vec<f64>,
    /// The camera matrix, row-major.
    pub k: Vec<f64>,
}

/// The node ids of the fields read from a type.
struct Nodes(Vec<u32>);

impl Nodes {
    fn of(tree: &Tree, paths: &[&str], topic: &str) -> Result<Nodes> {
        paths
            .iter()
            .map(|p| {
                tree.node(p).ok_or_else(|| {
                    Error::input(
                        Location::default().at_field(topic.to_string()),
                        format!("the definition of {} lacks the field '{p}'", tree.name),
                    )
                })
            })
            .collect::<Result<Vec<u32>>>()
            .map(Nodes)
    }
}

/// The decoded value of the node `node`, the first when it repeats.
fn value(items: &[Item], node: u32) -> Option<Value> {
    items.iter().find(|i| i.node == node).map(|i| i.value)
}

/// A message of the topic read, decoded.
struct Decoded<'a> {
    topic: &'a str,
    index: u64,
    time_ns: i64,
    tree: &'a Tree,
    items: &'a [Item],
    data: &'a [u8],
}

/// The visit reading one topic of the types `types`.
struct Topic<'a> {
    /// The topic asked for; `None`: the bag's only topic of `types`.
    want: Option<&'a str>,
    types: &'a [&'a str],
    /// Every topic seen, with its type, for the message naming a missing one.
    topics: Vec<(String, String)>,
    /// The topic taken, its type and the channels carrying it.
    chosen: Option<(String, Tree)>,
    targets: Vec<usize>,
    time: TimeSource,
    stamp: Option<u32>,
    items: Vec<Item>,
    count: u64,
    /// Told each message; returns whether to read on.
    each: &'a mut dyn FnMut(&Decoded<'_>) -> Result<bool>,
    /// Set when `each` asked to stop (the error that ends the reading is then no error).
    stopped: bool,
}

impl Visit for Topic<'_> {
    fn channel(&mut self, c: &Channel) -> Result<()> {
        if !self.topics.iter().any(|(t, _)| *t == c.topic) {
            self.topics.push((c.topic.clone(), c.type_name.clone()));
        }
        let typed = self.types.contains(&c.type_name.as_str());
        let at = || Location::default().at_field(c.topic.clone());
        match self.want {
            Some(t) if t != c.topic => return Ok(()),
            Some(_) if !typed => {
                return Err(Error::input(
                    at(),
                    format!("is {}, expected {}", c.type_name, self.types.join(" or ")),
                ));
            }
            None if !typed => return Ok(()),
            _ => {}
        }
        if let Some((topic, tree)) = &self.chosen {
            if *topic != c.topic {
                return Err(Error::usage(
                    Location::default(),
                    format!(
                        "the bag has several {} topics, {topic} and {}: choose one with --topic",
                        self.types.join(" or "),
                        c.topic
                    ),
                ));
            }
            if tree.name != c.type_name {
                return Err(Error::input(
                    at(),
                    format!(
                        "the topic carries two types, {} and {}",
                        tree.name, c.type_name
                    ),
                ));
            }
            self.targets.push(c.id);
            return Ok(());
        }
        check_encoding(c)?;
        let tree = tree_of(c)?;
        self.stamp = tree.node("header.stamp");
        self.chosen = Some((c.topic.clone(), tree));
        self.targets.push(c.id);
        Ok(())
    }

    fn wants(&self, c: &Channel) -> bool {
        !self.stopped && self.targets.contains(&c.id)
    }

    fn message(&mut self, _channel: usize, log_time: u64, data: &[u8]) -> Result<()> {
        let Some((topic, tree)) = &self.chosen else {
            return Ok(());
        };
        self.count += 1;
        let index = self.count;
        cdr::decode(tree, data, &mut self.items)
            .map_err(|e| message_error(topic, index, format!("({}) {e}", tree.name)))?;
        let mut time = log_time.min(i64::MAX as u64) as i64;
        if let (TimeSource::Header, Some(node)) = (self.time, self.stamp) {
            if let Some(Value::Time(s, ns)) = value(&self.items, node) {
                time = cdr::time_ns(s, ns);
            }
        }
        let m = Decoded {
            topic,
            index,
            time_ns: time,
            tree,
            items: &self.items,
            data,
        };
        if !(self.each)(&m)? {
            self.stopped = true;
            return Err(Error::input(Location::default(), "stopped"));
        }
        Ok(())
    }
}

/// Reads the messages of `topic` (or of the bag's only topic of `types`) into `each`, until
/// it returns `false`; returns the topic's name and the warnings of a bag cut off.
fn read_topic(
    bag: &Bag,
    topic: Option<&str>,
    types: &[&str],
    time: TimeSource,
    each: &mut dyn FnMut(&Decoded<'_>) -> Result<bool>,
) -> Result<(String, Vec<String>)> {
    let mut visit = Topic {
        want: topic,
        types,
        topics: Vec::new(),
        chosen: None,
        targets: Vec::new(),
        time,
        stamp: None,
        items: Vec::new(),
        count: 0,
        each,
        stopped: false,
    };
    let warnings = match bag.read(&mut visit, false) {
        Ok(w) => w,
        Err(_) if visit.stopped => Vec::new(),
        Err(e) => return Err(bag.named(e)),
    };
    let Some((name, _)) = visit.chosen else {
        let at = Location::file(bag.name.clone());
        return Err(match topic {
            Some(t) => no_such_topic(at.at_field(t.to_string()), &visit.topics),
            None => Error::input(
                at,
                format!(
                    "has no {} topic; its topics are: {}",
                    types.join(" or "),
                    if visit.topics.is_empty() {
                        "none".to_string()
                    } else {
                        visit
                            .topics
                            .iter()
                            .map(|(t, ty)| format!("{t} ({ty})"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    }
                ),
            ),
        });
    };
    if visit.count == 0 {
        return Err(Error::input(
            Location::file(bag.name.clone()).at_field(name),
            "the topic has no messages",
        ));
    }
    Ok((name, warnings))
}

/// The text of a [`Value::Text`] of the message.
fn text(data: &[u8], v: Option<Value>) -> &str {
    match v {
        Some(Value::Text(a, b)) => cdr::text(data, a, b).unwrap_or(""),
        _ => "",
    }
}

/// The bytes of the `uint8[]` field `node` (its item after the count).
fn bytes<'d>(data: &'d [u8], items: &[Item], node: u32) -> &'d [u8] {
    items
        .iter()
        .find_map(|i| match i.value {
            Value::Bytes(a, b) if i.node == node => Some(&data[a as usize..b as usize]),
            _ => None,
        })
        .unwrap_or(&[])
}

fn unsigned(v: Option<Value>) -> u64 {
    match v {
        Some(Value::UInt(u)) => u,
        _ => 0,
    }
}

/// Reads the image topic `topic` of `bag` (or its only `Image` or `CompressedImage` topic),
/// each message into `each` in the bag's order, times as `time` says. Returns the warnings of
/// a bag cut off (its messages before the cut were read).
pub fn read_images(
    bag: &Bag,
    topic: Option<&str>,
    time: TimeSource,
    each: &mut dyn FnMut(&ImageMessage<'_>) -> Result<bool>,
) -> Result<Vec<String>> {
    const RAW: [&str; 6] = [
        "width",
        "height",
        "encoding",
        "is_bigendian",
        "step",
        "data",
    ];
    const COMPRESSED: [&str; 2] = ["format", "data"];
    let mut nodes: Option<Nodes> = None;
    let (_, warnings) = read_topic(bag, topic, &[IMAGE, COMPRESSED_IMAGE], time, &mut |m| {
        let raw = m.tree.name == IMAGE;
        if nodes.is_none() {
            let paths: &[&str] = if raw { &RAW } else { &COMPRESSED };
            nodes = Some(Nodes::of(m.tree, paths, m.topic)?);
        }
        let n = &nodes.as_ref().expect("the nodes of the type").0;
        let (items, data) = (m.items, m.data);
        let v = |i: usize| value(items, n[i]);
        let pixels = if raw {
            Pixels::Raw {
                width: unsigned(v(0)) as u32,
                height: unsigned(v(1)) as u32,
                encoding: text(data, v(2)),
                big_endian: unsigned(v(3)) != 0,
                step: unsigned(v(4)) as u32,
                data: bytes(data, items, n[5]),
            }
        } else {
            Pixels::Compressed {
                format: text(data, v(0)),
                data: bytes(data, items, n[1]),
            }
        };
        each(&ImageMessage {
            topic: m.topic,
            index: m.index,
            time_ns: m.time_ns,
            pixels,
        })
    })?;
    Ok(warnings)
}

/// The number of image messages [`read_images`] would read from `bag` (its topic `topic`,
/// or its only image topic), as the bag's indexes count them; `None` when they do not.
pub fn image_count(bag: &Bag, topic: Option<&str>) -> Option<u64> {
    let counts = bag.counts()?;
    let images = counts.iter().filter(|(t, ty, _)| {
        [IMAGE, COMPRESSED_IMAGE].contains(&ty.as_str()) && topic.is_none_or(|n| n == t)
    });
    let mut topics = images.clone().map(|(t, _, _)| t).collect::<Vec<_>>();
    topics.dedup();
    (topics.len() == 1).then(|| images.map(|e| e.2).sum())
}

/// The first `CameraInfo` message of `topic` in `bag` (or of its only `CameraInfo` topic).
pub fn read_camera_info(bag: &Bag, topic: Option<&str>) -> Result<CameraInfo> {
    let mut info = None;
    let (name, _) = read_topic(bag, topic, &[CAMERA_INFO], TimeSource::Log, &mut |m| {
        let n = Nodes::of(
            m.tree,
            &["width", "height", "distortion_model", "d", "k"],
            m.topic,
        )?
        .0;
        let numbers = |node: u32| -> Vec<f64> {
            m.items
                .iter()
                .filter(|i| i.node == node)
                .filter_map(|i| match i.value {
                    Value::Float(f) => Some(f),
                    _ => None,
                })
                .collect()
        };
        info = Some(CameraInfo {
            name: String::new(),
            width: unsigned(value(m.items, n[0])) as u32,
            height: unsigned(value(m.items, n[1])) as u32,
            distortion_model: text(m.data, value(m.items, n[2])).to_string(),
            d: numbers(n[3]),
            k: numbers(n[4]),
        });
        Ok(false)
    })?;
    let mut info = info.expect("a message was read");
    info.name = format!("{} {name}", bag.name);
    Ok(info)
}
