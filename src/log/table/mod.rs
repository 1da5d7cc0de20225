//! Messages of one topic -> one of the toolkit's tables, `t_s` first (the header stamp, or
//! the log time), streamed: each message decoded, mapped to a row, and the row written.
//!
//! - `sensor_msgs/msg/JointState` -> a joint table ([`joints`]).
//! - `geometry_msgs/msg/PoseStamped`, `PoseWithCovarianceStamped`, `TransformStamped`,
//!   `tf2_msgs/msg/TFMessage`, `nav_msgs/msg/Odometry` -> a pose table ([`poses`]).
//! - any other type (or any type, asked for) -> its numeric fields as columns ([`flat`]).
//!
//! Rows are checked as they go: a row older than the one before, a stamp repeated, a row
//! that repeats the one before in every field (dropped) are counted and told as warnings.

pub mod flat;
pub mod joints;
pub mod poses;

use super::cdr::{self, Item, Value};
use super::schema::{self, Tree};
use super::{Bag, Channel, Visit, seconds_text};
use crate::error::{Error, Location, Result};
use crate::io::{Output, RowBuffer, TableWriter};
use std::io::Write;

pub use joints::JointNames;

/// Where `t_s` comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeSource {
    /// The message's `header.stamp` (a transform's own, for `/tf`).
    Header,
    /// The time the recorder logged the message.
    Log,
}

/// What to export and how.
#[derive(Default)]
pub struct Options {
    pub topic: String,
    /// The message type to take when the topic carries several.
    pub type_name: Option<String>,
    /// `None`: the header stamp when the type has one, else the log time.
    pub time: Option<TimeSource>,
    /// Flatten whatever the type (no joint or pose table).
    pub flat: bool,
    /// Joint names for a JointState topic.
    pub joints: Option<JointNames>,
    /// Leave out the joints the model lacks instead of stopping.
    pub ignore_unknown: bool,
    /// The frame pair of a `/tf` topic.
    pub parent: Option<String>,
    pub child: Option<String>,
    /// Chain the transforms of the tree (with `/tf_static`) from `parent` to `child`.
    pub chain: bool,
}

/// One decoded message, as the mappers see it.
pub struct Message<'a> {
    pub items: &'a [Item],
    pub data: &'a [u8],
    /// `t_s` of its row (ns), from the chosen source.
    pub time: i64,
    pub log_time: i64,
    /// 1-based index among the topic's messages, for messages.
    pub index: u64,
    pub channel: &'a Channel,
}

/// Turns messages into rows.
pub trait Mapper {
    /// The column names after `t_s`; `None` until the first message for a flattened type.
    fn header(&self) -> Option<Vec<String>>;
    /// Appends the rows of `m` to `rows` (each with its `t_s`).
    fn rows(&mut self, m: &Message<'_>, rows: &mut Rows) -> Result<()>;
    /// Warnings gathered, told at the end.
    fn warnings(&self) -> Vec<String>;
    /// A message of another topic the table needs (`/tf_static` for a chain).
    fn extra(&mut self, _m: &Message<'_>) {}
}

/// Rows written by mappers, checked for order and repeats.
pub struct Rows {
    /// Whole rows not yet written out.
    out: Vec<u8>,
    row: RowBuffer,
    previous: Vec<u8>,
    last: Option<i64>,
    count: u64,
    older: u64,
    first_older: Option<u64>,
    same_stamp: u64,
    repeated: u64,
}

impl Rows {
    fn new() -> Self {
        Rows {
            out: Vec::new(),
            row: RowBuffer::new(),
            previous: Vec::new(),
            last: None,
            count: 0,
            older: 0,
            first_older: None,
            same_stamp: 0,
            repeated: 0,
        }
    }

    /// Starts a row at time `t` (ns): its fields go on the buffer returned, then [`Rows::end`].
    pub fn start(&mut self, t: i64) -> &mut RowBuffer {
        self.row.clear();
        self.row.text(&seconds_text(t));
        &mut self.row
    }

    /// Ends the row started at `t`, message `index`.
    pub fn end(&mut self, t: i64, index: u64) {
        self.row.end_row();
        if let Some(last) = self.last {
            if t == last && self.row.as_bytes() == self.previous.as_slice() {
                self.repeated += 1;
                return;
            }
            if t < last {
                self.older += 1;
                self.first_older.get_or_insert(index);
            } else if t == last {
                self.same_stamp += 1;
            }
        }
        self.last = Some(t);
        self.previous.clear();
        self.previous.extend_from_slice(self.row.as_bytes());
        self.out.extend_from_slice(self.row.as_bytes());
        self.count += 1;
    }

    fn warnings(&self, topic: &str) -> Vec<String> {
        let mut w = Vec::new();
        if self.older > 0 {
            w.push(format!(
                "'{topic}': {} rows are older than the row before them (the first at message {}): \
                 kept in the bag's order",
                self.older,
                self.first_older.unwrap_or(0)
            ));
        }
        if self.same_stamp > 0 {
            w.push(format!(
                "'{topic}': {} rows have the same t_s as the row before them",
                self.same_stamp
            ));
        }
        if self.repeated > 0 {
            w.push(format!(
                "'{topic}': {} messages repeat the one before them in every field: left out",
                self.repeated
            ));
        }
        w
    }
}

/// The kind of table a type gives.
fn mapper_for(tree: &Tree, options: &Options, topic: &str) -> Result<Box<dyn Mapper>> {
    let usage = |m: String| Error::usage(Location::default().at_field(topic.to_string()), m);
    if options.flat {
        return Ok(Box::new(flat::Flat::new(tree)));
    }
    Ok(match tree.name.as_str() {
        "sensor_msgs/msg/JointState" => {
            let names = options.joints.clone().ok_or_else(|| {
                usage(
                    "a JointState topic needs the robot model (-m) that names its joints (or --flat)"
                        .into(),
                )
            })?;
            Box::new(joints::Joints::new(tree, names, options.ignore_unknown)?)
        }
        _ => match poses::Poses::new(tree, options)? {
            Some(p) => Box::new(p),
            None => Box::new(flat::Flat::new(tree)),
        },
    })
}

/// The export as a [`Visit`] of the bag.
struct Export<'a> {
    options: &'a Options,
    /// Topics seen, with their types, for the message naming a missing topic.
    topics: Vec<(String, String)>,
    /// The chosen channels of the topic (same type), the extra channels (`/tf_static`).
    targets: Vec<usize>,
    extra: Vec<usize>,
    tree: Option<Tree>,
    extra_tree: Option<Tree>,
    mapper: Option<Box<dyn Mapper>>,
    channels: Vec<Channel>,
    items: Vec<Item>,
    rows: Rows,
    /// The table until its header is written, then its output.
    table: Option<TableWriter>,
    output: Option<Output>,
    messages: u64,
    zero_stamps: u64,
    progress: &'a mut dyn FnMut(u64),
    header_stamp: Option<u32>,
    /// Messages of `/tf_static` that came before the topic's channel.
    early: Vec<(usize, u64, Vec<u8>)>,
}

/// An error unless the channel's messages are CDR and its definition `ros2msg` (or none).
pub(crate) fn check_encoding(c: &Channel) -> Result<()> {
    let at = || Location::default().at_field(c.topic.clone());
    if c.message_encoding != "cdr" {
        return Err(Error::input(
            at(),
            format!(
                "messages encoded as '{}': only ROS 2 CDR ('cdr') is read",
                c.message_encoding
            ),
        ));
    }
    if !c.schema_encoding.is_empty() && c.schema_encoding != "ros2msg" {
        return Err(Error::input(
            at(),
            format!(
                "the type's definition is written as '{}': only 'ros2msg' definitions are read",
                c.schema_encoding
            ),
        ));
    }
    Ok(())
}

impl Export<'_> {
    fn flush(&mut self, all: bool) -> Result<()> {
        if self.rows.out.is_empty() || (!all && self.rows.out.len() < 1 << 20) {
            return Ok(());
        }
        if let Some(mut table) = self.table.take() {
            let mapper = self
                .mapper
                .as_ref()
                .expect("a mapper once rows are written");
            let mut names = vec!["t_s".to_string()];
            names.extend(mapper.header().unwrap_or_default());
            table.header(&names)?;
            self.output = Some(table.close()?);
        }
        let output = self
            .output
            .as_mut()
            .expect("the output once the header is written");
        let name = output.name().to_string();
        output
            .write_all(&self.rows.out)
            .map_err(|e| Error::io(name, e))?;
        self.rows.out.clear();
        Ok(())
    }
}

impl Visit for Export<'_> {
    fn channel(&mut self, c: &Channel) -> Result<()> {
        self.channels.push(c.clone());
        let o = self.options;
        if c.topic == "/tf_static"
            && o.chain
            && c.type_name == "tf2_msgs/msg/TFMessage"
            && o.topic != "/tf_static"
        {
            check_encoding(c)?;
            if self.extra_tree.is_none() {
                self.extra_tree = Some(tree_of(c)?);
            }
            self.extra.push(c.id);
        }
        if c.topic != o.topic {
            if !self.topics.iter().any(|(t, _)| *t == c.topic) {
                self.topics.push((c.topic.clone(), c.type_name.clone()));
            }
            return Ok(());
        }
        self.topics.push((c.topic.clone(), c.type_name.clone()));
        if o.type_name
            .as_ref()
            .is_some_and(|t| schema::full_name(t).as_deref().unwrap_or(t) != c.type_name)
        {
            return Ok(());
        }
        if let Some(tree) = &self.tree {
            if tree.name != c.type_name {
                return Err(Error::input(
                    Location::default().at_field(c.topic.clone()),
                    format!(
                        "the topic carries two types, {} and {}: choose one with --type",
                        tree.name, c.type_name
                    ),
                ));
            }
            self.targets.push(c.id);
            return Ok(());
        }
        check_encoding(c)?;
        let tree = tree_of(c)?;
        self.mapper = Some(mapper_for(&tree, o, &c.topic)?);
        self.header_stamp = tree.node("header.stamp");
        if o.time == Some(TimeSource::Header)
            && self.header_stamp.is_none()
            && tree.name != "tf2_msgs/msg/TFMessage"
        {
            return Err(Error::usage(
                Location::default().at_field(c.topic.clone()),
                format!("{} has no header stamp: use --time log", tree.name),
            ));
        }
        self.tree = Some(tree);
        self.targets.push(c.id);
        Ok(())
    }

    fn wants(&self, c: &Channel) -> bool {
        self.targets.contains(&c.id) || self.extra.contains(&c.id)
    }

    fn message(&mut self, channel: usize, log_time: u64, data: &[u8]) -> Result<()> {
        let extra = self.extra.contains(&channel);
        let tree = if extra {
            self.extra_tree.as_ref()
        } else {
            self.tree.as_ref()
        };
        let Some(tree) = tree else { return Ok(()) };
        if !extra {
            self.messages += 1;
        }
        let index = self.messages;
        let c = &self.channels[channel];
        cdr::decode(tree, data, &mut self.items).map_err(|e| {
            Error::input(
                Location::default().at_field(c.topic.clone()),
                format!("message {index} ({}): {e}", tree.name),
            )
        })?;
        let log_time = log_time.min(i64::MAX as u64) as i64;
        let mut time = log_time;
        if self.options.time != Some(TimeSource::Log) {
            if let Some(node) = self.header_stamp {
                if let Some(Item {
                    value: Value::Time(s, ns),
                    ..
                }) = self.items.iter().find(|i| i.node == node)
                {
                    time = cdr::time_ns(*s, *ns);
                    if time == 0 {
                        self.zero_stamps += 1;
                    }
                }
            }
        }
        let m = Message {
            items: &self.items,
            data,
            time,
            log_time,
            index,
            channel: c,
        };
        let Some(mapper) = self.mapper.as_mut() else {
            // `/tf_static` before the topic's channel: kept until the topic's mapper exists
            self.early.push((channel, log_time as u64, data.to_vec()));
            return Ok(());
        };
        for (c, t, d) in std::mem::take(&mut self.early) {
            let tree = self
                .extra_tree
                .as_ref()
                .expect("early messages are of /tf_static");
            let mut items = Vec::new();
            cdr::decode(tree, &d, &mut items).map_err(|e| {
                Error::input(
                    Location::default().at_field(self.channels[c].topic.clone()),
                    e,
                )
            })?;
            mapper.extra(&Message {
                items: &items,
                data: &d,
                time: t as i64,
                log_time: t as i64,
                index: 0,
                channel: &self.channels[c],
            });
        }
        if extra {
            mapper.extra(&m);
            return Ok(());
        }
        mapper.rows(&m, &mut self.rows)?;
        self.flush(false)
    }

    fn progress(&mut self, bytes: u64) {
        (self.progress)(bytes)
    }
}

/// The expanded type of a channel, from its own definition or the standard ones.
pub(crate) fn tree_of(c: &Channel) -> Result<Tree> {
    schema::expand(&c.type_name, &c.schema)
        .map_err(|e| Error::input(Location::default().at_field(c.topic.clone()), e))
}

/// The error of a topic the bag lacks at `at`, listing the `topics` (with their types) it has.
pub(crate) fn no_such_topic(at: Location, topics: &[(String, String)]) -> Error {
    let list: Vec<String> = topics.iter().map(|(t, ty)| format!("{t} ({ty})")).collect();
    Error::input(
        at,
        format!(
            "no such topic; the bag's topics are: {}",
            if list.is_empty() {
                "none".to_string()
            } else {
                list.join(", ")
            }
        ),
    )
}

/// Exports the topic `options.topic` of `bag` to `out`, telling `progress` the bytes read;
/// returns the warnings (a file cut off, the rows and messages counted as faults).
pub fn export(
    bag: &Bag,
    options: &Options,
    out: TableWriter,
    progress: &mut dyn FnMut(u64),
) -> Result<Vec<String>> {
    let mut e = Export {
        options,
        topics: Vec::new(),
        targets: Vec::new(),
        extra: Vec::new(),
        tree: None,
        extra_tree: None,
        mapper: None,
        channels: Vec::new(),
        items: Vec::new(),
        rows: Rows::new(),
        table: Some(out),
        output: None,
        messages: 0,
        zero_stamps: 0,
        progress,
        header_stamp: None,
        early: Vec::new(),
    };
    // the mappers' messages name the topic: the bag's name goes before it
    let mut warnings = bag.read(&mut e, false).map_err(|err| bag.named(err))?;
    let at = || Location::file(bag.name.clone()).at_field(options.topic.clone());
    if e.tree.is_none() {
        let on_topic: Vec<&str> = e
            .topics
            .iter()
            .filter(|(t, _)| *t == options.topic)
            .map(|(_, ty)| ty.as_str())
            .collect();
        if !on_topic.is_empty() {
            return Err(Error::input(
                at(),
                format!(
                    "no messages of type {} on the topic (its types: {})",
                    options.type_name.as_deref().unwrap_or("?"),
                    on_topic.join(", ")
                ),
            ));
        }
        return Err(no_such_topic(at(), &e.topics));
    }
    let mapper = e.mapper.as_ref().expect("a mapper with the tree");
    warnings.extend(mapper.warnings());
    warnings.extend(e.rows.warnings(&options.topic));
    if e.zero_stamps > 0 {
        warnings.push(format!(
            "'{}': {} messages have a zero header stamp (use --time log for the log time)",
            options.topic, e.zero_stamps
        ));
    }
    if e.rows.count == 0 {
        let why = if e.messages == 0 {
            "the topic has no messages".to_string()
        } else {
            format!("none of its {} messages gives a row", e.messages)
        };
        let mut message = why;
        if let Some(w) = warnings.last() {
            message.push_str(&format!(" ({w})"));
        }
        return Err(Error::input(at(), message));
    }
    e.flush(true)?;
    e.output
        .take()
        .expect("the output once rows are written")
        .commit()?;
    Ok(warnings)
}
