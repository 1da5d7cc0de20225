//! What a bag holds, as `ros2 bag info` and `mcap info` tell it: its files, storage, chunk
//! compression, time range, and per topic the type, the message count and the encoding.

use super::{Bag, Channel, Visit, seconds_text};
use crate::error::Result;
use std::collections::BTreeMap;
use std::fmt::Write;

/// The counts gathered while reading a bag.
#[derive(Default)]
pub struct Info {
    pub channels: Vec<Channel>,
    /// Messages per channel.
    pub counts: Vec<u64>,
    /// First and last log time (ns) over all messages.
    pub range: Option<(u64, u64)>,
    /// Chunks per compression (`""` for none).
    pub chunks: BTreeMap<String, u64>,
    /// Warnings of the read (a file cut off).
    pub warnings: Vec<String>,
}

impl Visit for Info {
    fn channel(&mut self, channel: &Channel) -> Result<()> {
        self.channels.push(channel.clone());
        self.counts.push(0);
        Ok(())
    }
    fn message(&mut self, channel: usize, log_time: u64, _data: &[u8]) -> Result<()> {
        self.counts[channel] += 1;
        self.range = Some(match self.range {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
        Ok(())
    }
    fn chunk(&mut self, compression: &str) {
        *self.chunks.entry(compression.to_string()).or_default() += 1;
    }
}

/// Reads the whole of `bag` and gathers its [`Info`].
pub fn gather(bag: &Bag, visit_progress: &mut dyn FnMut(u64)) -> Result<Info> {
    struct Progress<'a> {
        info: Info,
        f: &'a mut dyn FnMut(u64),
    }
    impl Visit for Progress<'_> {
        fn channel(&mut self, c: &Channel) -> Result<()> {
            self.info.channel(c)
        }
        fn message(&mut self, c: usize, t: u64, d: &[u8]) -> Result<()> {
            self.info.message(c, t, d)
        }
        fn chunk(&mut self, c: &str) {
            self.info.chunk(c)
        }
        fn progress(&mut self, bytes: u64) {
            (self.f)(bytes)
        }
    }
    let mut p = Progress {
        info: Info::default(),
        f: visit_progress,
    };
    let warnings = bag.read(&mut p, true)?;
    p.info.warnings = warnings;
    Ok(p.info)
}

/// `info` as text, one `key: value` per line and one line per topic.
pub fn text(bag: &Bag, info: &Info) -> String {
    let mut s = String::new();
    let files: Vec<String> = bag.files.iter().map(|f| f.display().to_string()).collect();
    let _ = writeln!(s, "files: {}", files.join(", "));
    let _ = writeln!(s, "bag size: {} bytes", bag.size());
    let _ = writeln!(s, "storage: {}", bag.storage.name());
    if bag.storage == super::Storage::Mcap {
        let total: u64 = info.chunks.values().sum();
        let kinds: Vec<String> = info
            .chunks
            .iter()
            .map(|(c, n)| format!("{}: {n}", if c.is_empty() { "none" } else { c }))
            .collect();
        if total == 0 {
            let _ = writeln!(s, "chunks: 0 (messages outside chunks)");
        } else {
            let _ = writeln!(s, "chunks: {total} ({})", kinds.join(", "));
        }
    }
    let total: u64 = info.counts.iter().sum();
    let _ = writeln!(s, "messages: {total}");
    if let Some((a, b)) = info.range {
        let _ = writeln!(s, "start: {} s", seconds_text(a as i64));
        let _ = writeln!(s, "end: {} s", seconds_text(b as i64));
        let _ = writeln!(s, "duration: {} s", seconds_text((b - a) as i64));
    }
    let _ = writeln!(s, "topics: {}", info.channels.len());
    for (c, n) in info.channels.iter().zip(&info.counts) {
        let _ = writeln!(
            s,
            "  {} | type {} | count {n} | serialization {}",
            c.topic,
            if c.type_name.is_empty() {
                "(none)"
            } else {
                &c.type_name
            },
            c.message_encoding
        );
    }
    s
}
