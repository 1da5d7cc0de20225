//! rosbag2's SQLite storage (`.db3`, the default up to ROS 2 Humble) read with `rusqlite`:
//! the `topics` table, the `message_definitions` table when the bag has one (rosbag2 from
//! Iron on; Humble's bags carry none, and their types are taken from the standard
//! definitions), and the `messages` table in time order.

use super::{Channel, Channels, Visit};
use crate::error::{Error, Location, Result};
use rusqlite::{Connection, OpenFlags};
use std::collections::HashMap;
use std::path::Path;

/// Messages between two progress reports.
const PROGRESS_EVERY: u64 = 4096;

/// The `.db3` file `path`, opened read-only.
fn open(path: &Path) -> rusqlite::Result<Connection> {
    Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
}

/// Reads the `.db3` file `path` (`name` in messages) into `visit`.
pub fn read(path: &Path, name: &str, channels: &mut Channels, visit: &mut dyn Visit) -> Result<()> {
    let bad = |e: rusqlite::Error| Error::input(Location::file(name), format!("SQLite: {e}"));
    let db = open(path).map_err(bad)?;
    let has_table = |table: &str| -> Result<bool> {
        db.query_row(
            "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?1",
            [table],
            |r| r.get::<_, i64>(0),
        )
        .map(|n| n > 0)
        .map_err(bad)
    };
    for table in ["topics", "messages"] {
        if !has_table(table)? {
            return Err(Error::input(
                Location::file(name),
                format!("an SQLite database without a '{table}' table: not a rosbag2 bag"),
            ));
        }
    }
    let mut definitions: HashMap<String, (String, String)> = HashMap::new();
    if has_table("message_definitions")? {
        let mut q = db
            .prepare(
                "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions",
            )
            .map_err(bad)?;
        let rows = q
            .query_map([], |r| {
                Ok((
                    r.get::<_, String>(0)?,
                    r.get::<_, String>(1)?,
                    r.get::<_, String>(2)?,
                ))
            })
            .map_err(bad)?;
        for row in rows {
            let (ty, encoding, text) = row.map_err(bad)?;
            if !text.trim().is_empty() {
                definitions.insert(ty, (encoding, text));
            }
        }
    }
    let mut ids: HashMap<i64, usize> = HashMap::new();
    {
        let mut q = db
            .prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id")
            .map_err(bad)?;
        let rows = q
            .query_map([], |r| {
                Ok((
                    r.get::<_, i64>(0)?,
                    r.get::<_, String>(1)?,
                    r.get::<_, String>(2)?,
                    r.get::<_, String>(3)?,
                ))
            })
            .map_err(bad)?;
        for row in rows {
            let (id, topic, type_name, message_encoding) = row.map_err(bad)?;
            let (schema_encoding, schema) =
                definitions.get(&type_name).cloned().unwrap_or_default();
            let index = channels.add(
                Channel {
                    id: 0,
                    topic,
                    type_name,
                    message_encoding,
                    schema_encoding,
                    schema,
                },
                visit,
            )?;
            ids.insert(id, index);
        }
    }
    let wanted: Vec<String> = ids
        .iter()
        .filter(|&(_, &c)| visit.wants(channels.get(c)))
        .map(|(id, _)| id.to_string())
        .collect();
    if wanted.is_empty() {
        return Ok(());
    }
    let total: i64 = db
        .query_row("SELECT count(*) FROM messages", [], |r| r.get(0))
        .map_err(bad)?;
    let size = path.metadata().map(|m| m.len()).unwrap_or(0);
    let sql = format!(
        "SELECT topic_id, timestamp, data FROM messages WHERE topic_id IN ({}) ORDER BY timestamp, id",
        wanted.join(",")
    );
    let mut q = db.prepare(&sql).map_err(bad)?;
    let mut rows = q.query([]).map_err(bad)?;
    let mut n = 0u64;
    while let Some(row) = rows.next().map_err(bad)? {
        let topic: i64 = row.get(0).map_err(bad)?;
        let time: i64 = row.get(1).map_err(bad)?;
        let data = row.get_ref(2).map_err(bad)?;
        let data = data.as_blob().map_err(|e| bad(e.into()))?;
        let Some(&c) = ids.get(&topic) else {
            continue;
        };
        visit.message(c, time.max(0) as u64, data)?;
        n += 1;
        if n % PROGRESS_EVERY == 0 && total > 0 {
            visit.progress(size * n / total as u64);
        }
    }
    visit.progress(size);
    Ok(())
}

/// The messages per topic (with its type) of the `.db3` file `path`, counted by SQLite without
/// decoding them; `None` for a file that cannot be read as a rosbag2 database.
pub fn counts(path: &Path) -> Option<Vec<(String, String, u64)>> {
    let db = open(path).ok()?;
    let mut q = db
        .prepare(
            "SELECT t.name, t.type, (SELECT count(*) FROM messages m WHERE m.topic_id = t.id) \
             FROM topics t ORDER BY t.id",
        )
        .ok()?;
    let rows = q
        .query_map([], |r| {
            Ok((
                r.get::<_, String>(0)?,
                r.get::<_, String>(1)?,
                r.get::<_, i64>(2)?,
            ))
        })
        .ok()?;
    rows.map(|r| r.ok().map(|(t, ty, n)| (t, ty, n.max(0) as u64)))
        .collect()
}
