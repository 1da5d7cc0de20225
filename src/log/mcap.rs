//! MCAP files read with the `mcap` crate's streaming (sans-io) reader: records come out as
//! the file is read, chunks decompressed (zstd, lz4) and their CRCs checked on the way. A file
//! cut off before its end (a recorder that crashed: no footer, no summary) gives every
//! message before the cut and a warning, as `mcap recover` does.

use super::{Channel, Channels, Visit};
use crate::error::{Error, Location, Result};
use ::mcap::records::Record;
use ::mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

/// Bytes read from the file at a time.
const READ_BYTES: usize = 1 << 20;

/// The longest record (or chunk) read, 4 GiB: a longer length is damage, not a record.
const RECORD_LIMIT: usize = 1 << 32;

/// The schemas and channels of one file, by their ids in it.
#[derive(Default)]
struct Ids {
    schemas: HashMap<u16, (String, String, String)>,
    channels: HashMap<u16, usize>,
}

/// Reads the MCAP file `path` (`name` in messages) into `visit`; with `chunks`, each chunk
/// is reported before its records. Returns the warning of a file cut off before its end.
pub fn read(
    path: &Path,
    name: &str,
    chunks: bool,
    channels: &mut Channels,
    visit: &mut dyn Visit,
) -> Result<Option<String>> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(name, e))?;
    let options = LinearReaderOptions::default()
        .with_emit_chunks(chunks)
        .with_validate_chunk_crcs(true)
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = LinearReader::new_with_options(options);
    let mut ids = Ids::default();
    let mut read = 0u64;
    let mut messages = 0u64;
    let damaged = |read: u64, e: &dyn std::fmt::Display| {
        Error::input(
            Location::file(name),
            format!("damaged MCAP data before byte {read}: {e}"),
        )
    };
    while let Some(event) = reader.next_event() {
        let event = match event {
            Ok(e) => e,
            Err(::mcap::McapError::UnexpectedEof) => {
                return Ok(Some(format!(
                    "{name}: the file ends at byte {read} before its end record (cut off?): \
                     read the {messages} messages before the cut"
                )));
            }
            Err(e) => return Err(damaged(read, &e)),
        };
        match event {
            LinearReadEvent::ReadRequest(need) => {
                let buf = reader.insert(need.max(READ_BYTES));
                let n = loop {
                    match file.read(buf) {
                        Ok(n) => break n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                        Err(e) => return Err(Error::io(name, e)),
                    }
                };
                reader.notify_read(n);
                read += n as u64;
                visit.progress(read);
            }
            LinearReadEvent::Record { data, opcode } => {
                let record = ::mcap::parse_record(opcode, data).map_err(|e| damaged(read, &e))?;
                if let Record::Chunk { header, data } = record {
                    visit.chunk(&header.compression);
                    let records = ::mcap::read::ChunkReader::new(header, &data)
                        .map_err(|e| damaged(read, &e))?;
                    for r in records {
                        let r = r.map_err(|e| damaged(read, &e))?;
                        on_record(r, &mut ids, channels, visit, &mut messages, name)?;
                    }
                } else {
                    on_record(record, &mut ids, channels, visit, &mut messages, name)?;
                }
            }
        }
    }
    Ok(None)
}

fn on_record(
    record: Record<'_>,
    ids: &mut Ids,
    channels: &mut Channels,
    visit: &mut dyn Visit,
    messages: &mut u64,
    name: &str,
) -> Result<()> {
    match record {
        Record::Schema { header, data } => {
            let text = String::from_utf8_lossy(&data).into_owned();
            ids.schemas
                .entry(header.id)
                .or_insert((header.name, header.encoding, text));
        }
        Record::Channel(c) => {
            if ids.channels.contains_key(&c.id) {
                return Ok(());
            }
            let (type_name, schema_encoding, schema) = match ids.schemas.get(&c.schema_id) {
                Some((n, e, t)) => (n.clone(), e.clone(), t.clone()),
                None if c.schema_id == 0 => Default::default(),
                None => {
                    return Err(Error::input(
                        Location::file(name).at_field(&c.topic),
                        format!("the channel's schema {} is not in the file", c.schema_id),
                    ));
                }
            };
            let id = channels.add(
                Channel {
                    id: 0,
                    topic: c.topic,
                    type_name,
                    message_encoding: c.message_encoding,
                    schema_encoding,
                    schema,
                },
                visit,
            )?;
            ids.channels.insert(c.id, id);
        }
        Record::Message { header, data } => {
            let Some(&id) = ids.channels.get(&header.channel_id) else {
                return Err(Error::input(
                    Location::file(name),
                    format!(
                        "a message of channel {} comes before the channel's record",
                        header.channel_id
                    ),
                ));
            };
            *messages += 1;
            if visit.wants(channels.get(id)) {
                visit.message(id, header.log_time, &data)?;
            }
        }
        _ => {}
    }
    Ok(())
}

/// The messages per topic (with its type) that the summary section of the MCAP file `path`
/// counts, without reading the messages: `None` for a file without a summary or its
/// statistics (a file cut off, or a writer that wrote none), or one that cannot be read.
pub fn counts(path: &Path) -> Option<Vec<(String, String, u64)>> {
    use ::mcap::sans_io::summary_reader::{SummaryReadEvent, SummaryReader, SummaryReaderOptions};
    use std::io::Seek;
    let mut file = std::fs::File::open(path).ok()?;
    let size = file.metadata().ok()?.len();
    let options = SummaryReaderOptions::default()
        .with_file_size(size)
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = SummaryReader::new_with_options(options);
    while let Some(event) = reader.next_event() {
        match event.ok()? {
            SummaryReadEvent::ReadRequest(need) => {
                let n = file.read(reader.insert(need)).ok()?;
                reader.notify_read(n);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let at = file.seek(to).ok()?;
                reader.notify_seeked(at);
            }
        }
    }
    let summary = reader.finish()?;
    let stats = summary.stats?;
    Some(
        summary
            .channels
            .values()
            .map(|c| {
                let ty = c
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default();
                let n = stats
                    .channel_message_counts
                    .get(&c.id)
                    .copied()
                    .unwrap_or(0);
                (c.topic.clone(), ty, n)
            })
            .collect(),
    )
}
