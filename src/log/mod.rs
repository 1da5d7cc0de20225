//! ROS 2 bags in, the toolkit's tables out, and the toolkit's poses back to MCAP.
//!
//! A bag is an MCAP file, a rosbag2 SQLite `.db3` file, or a rosbag2 folder holding either
//! (its files read in the order of their split number). Reading streams: a [`Visit`] is told
//! each channel as it appears and each message in turn, so memory stays bounded by a chunk,
//! whatever the size of the bag.
//!
//! - [`mcap`] and [`sqlite`]: the two storage formats.
//! - [`schema`] and [`cdr`]: the messages, decoded from the definitions the bag carries.
//! - [`table`]: messages -> joint, pose and flattened tables; [`info`]: what a bag holds.
//! - [`camera`]: the camera topics (images, camera info), one message after another.
//! - [`write`]: MCAP out (the robot's description and its frames on `/tf`, tracked poses).

pub mod camera;
pub mod cdr;
pub mod info;
pub mod mcap;
pub mod schema;
pub mod sqlite;
pub mod table;
pub mod write;

use crate::error::{Error, Location, Result};
use std::path::{Path, PathBuf};

/// A topic with its message type, as a bag declares it (one per MCAP channel, per `.db3`
/// topic row).
#[derive(Debug, Clone)]
pub struct Channel {
    /// Index among the channels of the bag, in the order they appear.
    pub id: usize,
    pub topic: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    /// How the messages are serialised (`cdr` for ROS 2).
    pub message_encoding: String,
    /// How the definition is written (`ros2msg`), empty when the bag carries none.
    pub schema_encoding: String,
    /// The message definition the bag carries (empty when none).
    pub schema: String,
}

/// What a bag reader tells as it goes.
pub trait Visit {
    /// A channel, before its first message.
    fn channel(&mut self, channel: &Channel) -> Result<()>;
    /// Whether the messages of `channel` are wanted (the others are skipped undecoded).
    fn wants(&self, _channel: &Channel) -> bool {
        true
    }
    /// A message of the channel `channel`, logged at `log_time` (ns since the epoch).
    fn message(&mut self, channel: usize, log_time: u64, data: &[u8]) -> Result<()>;
    /// An MCAP chunk and its compression (`""` for none); only when chunks are asked for.
    fn chunk(&mut self, _compression: &str) {}
    /// How far reading has come, in bytes of the bag's files.
    fn progress(&mut self, _bytes: u64) {}
}

/// The storage format of a bag file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    Mcap,
    Sqlite,
}

impl Storage {
    /// rosbag2's name of the storage (`mcap`, `sqlite3`).
    pub fn name(self) -> &'static str {
        match self {
            Storage::Mcap => "mcap",
            Storage::Sqlite => "sqlite3",
        }
    }
}

/// An opened bag: its files and their format.
#[derive(Debug, Clone)]
pub struct Bag {
    /// The name the user gave, for messages.
    pub name: String,
    pub files: Vec<PathBuf>,
    pub storage: Storage,
}

/// The first bytes of an MCAP file and of an SQLite database.
const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";
const SQLITE_MAGIC: &[u8] = b"SQLite format 3\0";

fn storage_of(path: &Path, name: &str) -> Result<Option<Storage>> {
    use std::io::Read;
    let mut head = [0u8; 16];
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(name, e))?;
    let mut n = 0;
    while n < head.len() {
        match file.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(Error::io(name, e)),
        }
    }
    Ok(if head[..n].starts_with(MCAP_MAGIC) {
        Some(Storage::Mcap)
    } else if head[..n].starts_with(SQLITE_MAGIC) {
        Some(Storage::Sqlite)
    } else {
        None
    })
}

/// The split number of a rosbag2 file name (`run_12.db3` -> 12), for ordering a folder's files.
fn split_number(path: &Path) -> u64 {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let digits: String = stem
        .chars()
        .rev()
        .take_while(char::is_ascii_digit)
        .collect();
    digits
        .chars()
        .rev()
        .collect::<String>()
        .parse()
        .unwrap_or(0)
}

impl Bag {
    /// Whether `path` is a bag: an MCAP or SQLite file by its first bytes, or a rosbag2 folder
    /// (its `metadata.yaml` beside the bag files), so that a folder of images is not one.
    pub fn is_bag(path: &str) -> bool {
        let p = Path::new(path);
        if p.is_dir() {
            return p.join("metadata.yaml").is_file();
        }
        p.is_file() && matches!(storage_of(p, path), Ok(Some(_)))
    }

    /// Opens `path`: an MCAP file, a `.db3` file, or a rosbag2 folder of either.
    pub fn open(path: &str) -> Result<Bag> {
        let p = Path::new(path);
        let meta = std::fs::metadata(p).map_err(|e| Error::io(path, e))?;
        let neither = || {
            Error::input(
                Location::file(path),
                "is neither an MCAP file nor a rosbag2 SQLite (.db3) file nor a rosbag2 folder",
            )
        };
        if !meta.is_dir() {
            let storage = storage_of(p, path)?.ok_or_else(neither)?;
            return Ok(Bag {
                name: path.to_string(),
                files: vec![p.to_path_buf()],
                storage,
            });
        }
        let mut files = Vec::new();
        let mut storage = None;
        let entries = std::fs::read_dir(p).map_err(|e| Error::io(path, e))?;
        for entry in entries {
            let f = entry.map_err(|e| Error::io(path, e))?.path();
            let ext = f.extension().and_then(|e| e.to_str()).unwrap_or("");
            if !f.is_file() || !matches!(ext, "mcap" | "db3") {
                continue;
            }
            let name = f.display().to_string();
            let Some(s) = storage_of(&f, &name)? else {
                continue;
            };
            if storage.is_some_and(|t| t != s) {
                return Err(Error::input(
                    Location::file(path),
                    "holds both MCAP and SQLite files: give one of them",
                ));
            }
            storage = Some(s);
            files.push(f);
        }
        files.sort_by_key(|f| (split_number(f), f.clone()));
        let storage = storage.ok_or_else(|| {
            Error::input(
                Location::file(path),
                "is a folder without a .mcap or .db3 bag file",
            )
        })?;
        Ok(Bag {
            name: path.to_string(),
            files,
            storage,
        })
    }

    /// `err` with the bag named in it, when it names no file (the messages of the decoders
    /// and mappers name the topic only).
    pub fn named(&self, err: Error) -> Error {
        match err {
            Error::Input { location, message } if location.file.is_none() => Error::Input {
                location: Location {
                    file: Some(self.name.clone()),
                    ..location
                },
                message,
            },
            Error::Usage { location, message } if location.file.is_none() => Error::Usage {
                location: Location {
                    file: Some(self.name.clone()),
                    ..location
                },
                message,
            },
            other => other,
        }
    }

    /// The total size of the bag's files in bytes.
    pub fn size(&self) -> u64 {
        self.files
            .iter()
            .filter_map(|f| f.metadata().ok())
            .map(|m| m.len())
            .sum()
    }

    /// The messages per topic as the bag's own indexes count them (an MCAP file's summary,
    /// SQLite's count), summed over its files, without reading the messages: topic, type
    /// (`pkg/msg/Type`) and count. `None` when a file has no such count (an MCAP file cut off
    /// or written without statistics): for progress bars, never for results.
    pub fn counts(&self) -> Option<Vec<(String, String, u64)>> {
        let mut all: Vec<(String, String, u64)> = Vec::new();
        for f in &self.files {
            let counts = match self.storage {
                Storage::Mcap => mcap::counts(f)?,
                Storage::Sqlite => sqlite::counts(f)?,
            };
            for (topic, ty, n) in counts {
                let ty = schema::full_name(&ty).unwrap_or(ty);
                match all.iter_mut().find(|(t, y, _)| *t == topic && *y == ty) {
                    Some(e) => e.2 += n,
                    None => all.push((topic, ty, n)),
                }
            }
        }
        Some(all)
    }

    /// Reads every file of the bag into `visit`, chunks reported when `chunks`. Returns the
    /// warnings of a file cut off before its end (the messages before the cut were read).
    pub fn read(&self, visit: &mut dyn Visit, chunks: bool) -> Result<Vec<String>> {
        let mut warnings = Vec::new();
        let mut channels = Channels::default();
        let mut done = 0;
        for f in &self.files {
            let name = f.display().to_string();
            let mut offset = Offset {
                visit: &mut *visit,
                base: done,
            };
            match self.storage {
                Storage::Mcap => {
                    if let Some(w) = mcap::read(f, &name, chunks, &mut channels, &mut offset)? {
                        warnings.push(w);
                    }
                }
                Storage::Sqlite => sqlite::read(f, &name, &mut channels, &mut offset)?,
            }
            done += f.metadata().map(|m| m.len()).unwrap_or(0);
        }
        Ok(warnings)
    }
}

/// The channels seen so far across the files of a bag: a channel declared again (in a
/// summary, in the next file of a split bag) keeps its first index.
#[derive(Default)]
pub struct Channels {
    list: Vec<Channel>,
}

impl Channels {
    /// The index of `c` (its `id` ignored), telling `visit` when it is new.
    pub fn add(&mut self, mut c: Channel, visit: &mut dyn Visit) -> Result<usize> {
        let same = |o: &Channel| {
            o.topic == c.topic
                && o.type_name == c.type_name
                && o.schema == c.schema
                && o.message_encoding == c.message_encoding
        };
        if let Some(o) = self.list.iter().find(|o| same(o)) {
            return Ok(o.id);
        }
        c.id = self.list.len();
        visit.channel(&c)?;
        self.list.push(c);
        Ok(self.list.len() - 1)
    }

    pub fn get(&self, id: usize) -> &Channel {
        &self.list[id]
    }
}

/// A visit whose progress is counted from `base` bytes (the files read before).
struct Offset<'a> {
    visit: &'a mut dyn Visit,
    base: u64,
}

impl Visit for Offset<'_> {
    fn channel(&mut self, channel: &Channel) -> Result<()> {
        self.visit.channel(channel)
    }
    fn wants(&self, channel: &Channel) -> bool {
        self.visit.wants(channel)
    }
    fn message(&mut self, channel: usize, log_time: u64, data: &[u8]) -> Result<()> {
        self.visit.message(channel, log_time, data)
    }
    fn chunk(&mut self, compression: &str) {
        self.visit.chunk(compression)
    }
    fn progress(&mut self, bytes: u64) {
        self.visit.progress(self.base + bytes)
    }
}

/// A time in nanoseconds since the epoch, written in seconds exactly (`1700000000.25`).
pub fn seconds_text(ns: i64) -> String {
    let sign = if ns < 0 { "-" } else { "" };
    let a = ns.unsigned_abs();
    let (s, f) = (a / 1_000_000_000, a % 1_000_000_000);
    if f == 0 {
        return format!("{sign}{s}");
    }
    let frac = format!("{f:09}");
    format!("{sign}{s}.{}", frac.trim_end_matches('0'))
}

/// The nanoseconds of a time in seconds, read from its shortest decimal form (the one the
/// tables write), so that `1700000000.633334` is `1700000000633334000` exactly, not the
/// float's nearest multiple of 1e-9 s; `None` for a time that is not finite or too far.
pub fn nanoseconds(t_s: f64) -> Option<i64> {
    if !t_s.is_finite() {
        return None;
    }
    // Display never writes an exponent
    nanoseconds_text(&format!("{t_s}"))
}

/// The nanoseconds of a decimal time in seconds as written (`1700000001.100000123`, which no
/// float holds), rounded half up past the ninth decimal; `None` for any other form (an
/// exponent, text) or a time more than about 292 years from the epoch.
pub fn nanoseconds_text(text: &str) -> Option<i64> {
    let (negative, unsigned) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text.strip_prefix('+').unwrap_or(text)),
    };
    let (whole, frac) = unsigned.split_once('.').unwrap_or((unsigned, ""));
    let decimal = |d: &str| d.bytes().all(|b| b.is_ascii_digit());
    if !(decimal(whole) && decimal(frac)) || (whole.is_empty() && frac.is_empty()) {
        return None;
    }
    let mut digits: String = frac.chars().take(9).collect();
    while digits.len() < 9 {
        digits.push('0');
    }
    let round_up = frac.as_bytes().get(9).is_some_and(|&d| d >= b'5');
    let seconds = if whole.is_empty() {
        0
    } else {
        whole.parse::<i64>().ok()?
    };
    let ns = seconds
        .checked_mul(1_000_000_000)?
        .checked_add(digits.parse::<i64>().ok()? + i64::from(round_up))?;
    Some(if negative { -ns } else { ns })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nanoseconds_are_those_of_the_decimal_written() {
        assert_eq!(
            nanoseconds(1700000000.633334),
            Some(1_700_000_000_633_334_000)
        );
        assert_eq!(nanoseconds(-1.5), Some(-1_500_000_000));
        assert_eq!(nanoseconds(1e-10), Some(0));
        assert_eq!(nanoseconds(6e-10), Some(1));
        assert_eq!(nanoseconds(f64::NAN), None);
        assert_eq!(nanoseconds(9.2e9), Some(9_200_000_000_000_000_000));
        assert_eq!(nanoseconds(9.3e9), None);
        assert_eq!(
            nanoseconds_text("1700000001.100000123"),
            Some(1_700_000_001_100_000_123)
        );
        assert_eq!(nanoseconds_text("-.5"), Some(-500_000_000));
        assert_eq!(nanoseconds_text("2.0000000005"), Some(2_000_000_001));
        for bad in ["", ".", "1e9", "1.2.3", "nan", "1 2", "--1"] {
            assert_eq!(nanoseconds_text(bad), None, "{bad}");
        }
        for ns in [0i64, 1, 999_999_999, 1_700_000_000_500_000_000] {
            let t: f64 = seconds_text(ns).parse().unwrap();
            assert_eq!(nanoseconds(t), Some(ns));
        }
    }

    #[test]
    fn seconds_are_exact() {
        assert_eq!(
            seconds_text(1_700_000_000_123_456_789),
            "1700000000.123456789"
        );
        assert_eq!(seconds_text(2_500_000_000), "2.5");
        assert_eq!(seconds_text(-1_500_000_000), "-1.5");
        assert_eq!(seconds_text(0), "0");
        assert_eq!(split_number(Path::new("b/run_12.db3")), 12);
    }
}
