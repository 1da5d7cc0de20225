//! Input and output shared by every subcommand: CSV tables whose column names carry units,
//! JSON documents, atomic output files, and progress bars.
//!
//! `-` (or no path) means standard input or output. Every error names the file, the line and
//! the column or key.

use crate::error::{Error, Location, Result, clip, clip_list};
use crate::units::{self, Quantity, Unit};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::HashMap;
use std::io::{BufWriter, Read, Write};
use std::path::Path;

/// The name used in messages for a path (`<stdin>`/`<stdout>` for `-`).
pub fn display_name(path: Option<&str>, stdio: &str) -> String {
    match path {
        None | Some("-") => stdio.to_string(),
        Some(p) => p.to_string(),
    }
}

/// Opens `path` for reading, `-` or `None` being standard input.
pub fn open_input(path: Option<&str>) -> Result<Box<dyn Read + Send>> {
    match path {
        None | Some("-") => {
            #[cfg(unix)]
            {
                // stdin redirected from a file (`< o.csv -o o.csv`) is that file as an input
                use std::os::fd::AsFd;
                let file = std::io::stdin()
                    .as_fd()
                    .try_clone_to_owned()
                    .map(std::fs::File::from);
                if let Ok(m) = file.and_then(|f| f.metadata()) {
                    if m.is_file() {
                        identity::opened_input("<stdin>", &m)?;
                    }
                }
            }
            refuse_gzip(
                "<stdin>",
                std::io::BufReader::with_capacity(1 << 16, std::io::stdin()),
            )
        }
        Some(p) => {
            if std::fs::metadata(p).is_ok_and(|m| m.is_dir()) {
                return Err(Error::input(
                    Location::file(p),
                    "is a folder, expected a file",
                ));
            }
            let f = std::fs::File::open(p).map_err(|e| Error::io(p, e))?;
            #[cfg(unix)]
            if let Ok(m) = f.metadata() {
                identity::opened_input(p, &m)?;
            }
            refuse_gzip(p, std::io::BufReader::with_capacity(1 << 16, f))
        }
    }
}

/// The first two bytes of a gzip stream (RFC 1952).
const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// `input` as it was, unless it starts as a gzip stream: then an error naming `name` that says
/// to decompress it first (reading it would take a decompressor the toolkit does not carry).
fn refuse_gzip(name: &str, mut input: impl Read + Send + 'static) -> Result<Box<dyn Read + Send>> {
    let mut head = [0u8; 2];
    let mut n = 0;
    while n < head.len() {
        match input.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(Error::io(name, e)),
        }
    }
    if n == head.len() && head == GZIP_MAGIC {
        let file = if name == "<stdin>" { "FILE" } else { name };
        return Err(Error::input(
            Location::file(name),
            format!("gzip-compressed: decompress it first (e.g. zcat {file} | tarantula ...)"),
        ));
    }
    Ok(Box::new(
        std::io::Cursor::new(head[..n].to_vec()).chain(input),
    ))
}

/// The size from which a table that [`TableReader::open`] opens shows a progress bar, once a
/// command asked with [`progress_on_tables`] (16 MiB: some 150,000 rows of `workspace` points).
pub const TABLE_PROGRESS_BYTES: u64 = 1 << 24;

static TABLE_PROGRESS: std::sync::OnceLock<String> = std::sync::OnceLock::new();

/// Makes every large table that [`TableReader::open`] opens show a byte progress bar labelled
/// `label` (on a terminal; nothing when `quiet`), for a command whose tables are read deep
/// inside the library (`plot`).
pub fn progress_on_tables(label: &str, quiet: bool) {
    if !quiet {
        let _ = TABLE_PROGRESS.set(label.to_string());
    }
}

/// A column of a table located by name, with the unit its header declares.
#[derive(Debug, Clone)]
pub struct Column {
    /// 0-based index in the record.
    pub index: usize,
    /// The full header, e.g. `leg1.theta1_deg`.
    pub header: String,
    /// Unit of the values; `None` for unitless columns such as quaternion parts or ids.
    pub unit: Option<Unit>,
}

/// A streaming CSV reader with a header row: one record in memory at a time.
pub struct TableReader {
    name: String,
    reader: csv::Reader<Recent<Box<dyn Read + Send>>>,
    headers: Vec<String>,
    /// Column index by header, so that finding a column does not scan the header row.
    index: HashMap<String, usize>,
    /// Column indices in the order of their headers, for the columns `base_<unit>` of a base.
    sorted: Vec<usize>,
    /// Line of the header row (after any comment or blank lines).
    header_line: u64,
    record: csv::ByteRecord,
    line: u64,
    /// Size of the file, when it is one (for a progress bar's total).
    size: Option<u64>,
    bar: Option<indicatif::ProgressBar>,
}

impl Drop for TableReader {
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl TableReader {
    /// Opens a table file (`-` or `None` = stdin) and reads its header row. A file of at
    /// least [`TABLE_PROGRESS_BYTES`] shows a progress bar when [`progress_on_tables`] asked.
    pub fn open(path: Option<&str>) -> Result<Self> {
        let name = display_name(path, "<stdin>");
        let mut table = Self::from_reader(name, open_input(path)?)?;
        table.size = path
            .filter(|p| *p != "-")
            .and_then(|p| std::fs::metadata(p).ok())
            .filter(|m| m.is_file())
            .map(|m| m.len());
        if let Some(label) = TABLE_PROGRESS.get() {
            if table.size.is_some_and(|n| n >= TABLE_PROGRESS_BYTES) {
                table.show_progress(false, label);
            }
        }
        Ok(table)
    }

    /// Shows a progress bar of the bytes read (see [`byte_progress`]) until the end of the
    /// table or the reader is dropped.
    pub fn show_progress(&mut self, quiet: bool, message: &str) {
        self.bar = Some(byte_progress(self.size.unwrap_or(0), quiet, message));
    }

    /// Reads a table from any reader; `name` is used in messages.
    pub fn from_reader(name: String, input: Box<dyn Read + Send>) -> Result<Self> {
        // The header row is read as the first record: csv's own header handling would keep
        // two more copies of it, a megabyte header line three times its size. Headers set
        // up front (empty) turn that off; the first record read is then the header row.
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .comment(Some(b'#'))
            .flexible(true)
            .buffer_capacity(1 << 16)
            .from_reader(Recent::new(input));
        reader.set_headers(csv::StringRecord::new());
        let mut first = csv::ByteRecord::new();
        reader
            .read_byte_record(&mut first)
            .map_err(|e| csv_error(&name, e))?;
        let header_line = record_line(&reader, &first);
        let loc = Location::file(&name).at_line(header_line);
        let headers = first
            .iter()
            .map(|h| std::str::from_utf8(h).map(|h| h.trim().to_string()))
            .collect::<std::result::Result<Vec<String>, _>>()
            .map_err(|_| Error::input(loc.clone(), "not valid UTF-8"))?;
        drop(first);
        if headers.is_empty() || headers.iter().all(|h| h.is_empty()) {
            return Err(Error::input(loc, "empty input: expected a CSV header row"));
        }
        let mut index = HashMap::with_capacity(headers.len());
        for (i, h) in headers.iter().enumerate() {
            if h.is_empty() {
                return Err(Error::input(
                    loc.clone(),
                    format!("column {} has an empty name", i + 1),
                ));
            }
            if index.insert(h.clone(), i).is_some() {
                return Err(Error::input(
                    loc.clone().at_field(h.clone()),
                    "duplicate column",
                ));
            }
        }
        let mut sorted: Vec<usize> = (0..headers.len()).collect();
        sorted.sort_unstable_by(|&a, &b| headers[a].cmp(&headers[b]));
        Ok(TableReader {
            name,
            reader,
            headers,
            index,
            sorted,
            record: csv::ByteRecord::new(),
            line: header_line,
            header_line,
            size: None,
            bar: None,
        })
    }

    /// The file name used in messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The header row.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// Index of the column with exactly this header.
    pub fn find(&self, header: &str) -> Option<usize> {
        self.index.get(header).copied()
    }

    /// A unitless column with exactly this header, if the table has one.
    pub fn column(&self, header: &str) -> Option<Column> {
        self.find(header).map(|index| Column {
            index,
            header: header.to_string(),
            unit: None,
        })
    }

    /// A unitless column with exactly this header, or an error naming it.
    pub fn require(&self, header: &str) -> Result<Column> {
        self.column(header).ok_or_else(|| {
            Error::input(
                Location::file(&self.name)
                    .at_line(self.header_line)
                    .at_field(header),
                format!("missing column (columns are: {})", clip_list(&self.headers)),
            )
        })
    }

    /// The column `base_<unit>` whose unit measures `quantity`, if the table has one.
    /// A column `base_<unit>` of another quantity or of an unknown unit is an error.
    pub fn quantity(&self, base: &str, quantity: Quantity) -> Result<Option<Column>> {
        let mut found = None;
        // the headers `base_...` are a run of the sorted headers; taken in column order
        let prefix = format!("{base}_");
        let start = self
            .sorted
            .partition_point(|&i| self.headers[i].as_str() < prefix.as_str());
        let mut candidates: Vec<usize> = self.sorted[start..]
            .iter()
            .copied()
            .take_while(|&i| self.headers[i].starts_with(&prefix))
            .collect();
        candidates.sort_unstable();
        for index in candidates {
            let h = &self.headers[index];
            let rest = &h[prefix.len()..];
            let loc = || {
                Location::file(&self.name)
                    .at_line(self.header_line)
                    .at_field(h.clone())
            };
            match units::unit(rest) {
                Some(u) if u.quantity == quantity => {
                    if found.is_some() {
                        return Err(Error::input(
                            loc(),
                            format!("'{base}' is given twice, in different units"),
                        ));
                    }
                    found = Some(Column {
                        index,
                        header: h.clone(),
                        unit: Some(u),
                    });
                }
                Some(u) if Some(u.quantity) == quantity.rate() => {}
                Some(u) if quantity.rate().and_then(Quantity::rate) == Some(u.quantity) => {}
                Some(u) => {
                    return Err(Error::input(
                        loc(),
                        format!(
                            "unit '{}' measures {}, expected a {} unit ({})",
                            u.suffix,
                            u.quantity.name(),
                            quantity.name(),
                            unit_list(quantity)
                        ),
                    ));
                }
                None if units::split(h).is_none() => {
                    return Err(Error::input(
                        loc(),
                        format!(
                            "unknown unit '{}', expected a {} unit ({})",
                            clip(rest),
                            quantity.name(),
                            unit_list(quantity)
                        ),
                    ));
                }
                None => {}
            }
        }
        if found.is_none() && self.find(base).is_some() {
            return Err(Error::input(
                Location::file(&self.name)
                    .at_line(self.header_line)
                    .at_field(base),
                format!(
                    "column has no unit: name it {base}_<unit> with a {} unit ({})",
                    quantity.name(),
                    unit_list(quantity)
                ),
            ));
        }
        Ok(found)
    }

    /// Like [`TableReader::quantity`] but the column must exist.
    pub fn require_quantity(&self, base: &str, quantity: Quantity) -> Result<Column> {
        self.quantity(base, quantity)?.ok_or_else(|| {
            Error::input(
                Location::file(&self.name)
                    .at_line(self.header_line)
                    .at_field(format!("{base}_{}", units::default_unit(quantity).suffix)),
                format!(
                    "missing column '{base}' with a {} unit ({}); columns are: {}",
                    quantity.name(),
                    unit_list(quantity),
                    clip_list(&self.headers)
                ),
            )
        })
    }

    /// Reads the next record; `false` at the end of the table.
    pub fn next_record(&mut self) -> Result<bool> {
        match self.reader.read_byte_record(&mut self.record) {
            Ok(more) => {
                if let Some(bar) = self.bar.as_ref().filter(|_| !more || self.line % 4096 == 0) {
                    bar.set_position(self.reader.position().byte());
                    if !more {
                        bar.finish_and_clear();
                    }
                }
                if more {
                    self.line = record_line(&self.reader, &self.record);
                    if self.record.len() != self.headers.len() {
                        return Err(Error::input(
                            self.location(),
                            format!(
                                "row has {} fields, the header has {}",
                                self.record.len(),
                                self.headers.len()
                            ),
                        ));
                    }
                }
                Ok(more)
            }
            Err(e) => Err(csv_error(&self.name, e)),
        }
    }

    /// Line of the current record (the header's before the first record).
    pub fn line(&self) -> u64 {
        self.line
    }

    /// Line of the header row: 1, unless comment or blank lines come before it.
    pub fn header_line(&self) -> u64 {
        self.header_line
    }

    /// Location of the current record, for messages.
    pub fn location(&self) -> Location {
        self.row().location()
    }

    /// The current record.
    pub fn row(&self) -> Row<'_> {
        Row {
            name: &self.name,
            headers: &self.headers,
            record: &self.record,
            line: self.line,
        }
    }

    /// The fields of the current record as bytes, blanks around them trimmed (no UTF-8 check).
    pub fn cells(&self) -> impl Iterator<Item = &[u8]> {
        self.record.iter().map(<[u8]>::trim_ascii)
    }

    /// The raw text of a field of the current record.
    pub fn text(&self, index: usize) -> Result<&str> {
        field_text(&self.name, &self.headers, &self.record, self.line, index)
    }

    /// The value of a numeric column of the current record, converted to SI. Rejects empty
    /// cells, text, NaN and infinities.
    pub fn value(&self, column: &Column) -> Result<f64> {
        self.row().value(column)
    }

    /// Reads up to `max` records into `chunk` (reusing its memory), for parallel processing;
    /// returns how many were read (0 at the end of the table).
    pub fn read_chunk(&mut self, chunk: &mut Chunk, max: usize) -> Result<usize> {
        chunk.len = 0;
        while chunk.len < max && self.next_record()? {
            if chunk.records.len() == chunk.len {
                chunk.records.push((csv::ByteRecord::new(), 0));
            }
            let slot = &mut chunk.records[chunk.len];
            std::mem::swap(&mut slot.0, &mut self.record);
            slot.1 = self.line;
            chunk.len += 1;
        }
        Ok(chunk.len)
    }

    /// The table's name and header, to read the rows of chunks while the reader goes on.
    pub fn meta(&self) -> TableMeta {
        TableMeta {
            name: self.name.clone(),
            headers: self.headers.clone(),
        }
    }
}

/// The line on which `record`, just read by `reader`, starts. The csv reader's own record
/// position counts the comment and blank lines skipped before a record as its own, so the line
/// is taken from where the record ends instead: the reader's line count there, less the line
/// end that closed the record (a `\r\n` leaves its `\n` for the next read) and the line ends
/// inside quoted fields.
fn record_line(
    reader: &csv::Reader<Recent<Box<dyn Read + Send>>>,
    record: &csv::ByteRecord,
) -> u64 {
    let end = reader.position();
    let closed_by_newline = end
        .byte()
        .checked_sub(1)
        .and_then(|b| reader.get_ref().byte(b))
        == Some(b'\n');
    let inside = record.as_slice().iter().filter(|&&b| b == b'\n').count() as u64;
    end.line()
        .saturating_sub(u64::from(closed_by_newline))
        .saturating_sub(inside)
        .max(1)
}

/// A reader that keeps a copy of the last block it passed on, so that the byte that ended a
/// record can be looked at once the csv reader has parsed it (see [`record_line`]).
struct Recent<R> {
    inner: R,
    /// Stream offset of `block[0]`.
    start: u64,
    block: Vec<u8>,
}

impl<R> Recent<R> {
    fn new(inner: R) -> Self {
        Recent {
            inner,
            start: 0,
            block: Vec::new(),
        }
    }

    /// The byte at stream offset `offset`, if it is in the last block.
    fn byte(&self, offset: u64) -> Option<u8> {
        let i = usize::try_from(offset.checked_sub(self.start)?).ok()?;
        self.block.get(i).copied()
    }
}

impl<R: Read> Read for Recent<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(out)?;
        if n > 0 {
            self.start += self.block.len() as u64;
            self.block.clear();
            self.block.extend_from_slice(&out[..n]);
        }
        Ok(n)
    }
}

/// The key column of a row-wise table, copied to each output row: a time column in any time
/// unit (`t_s`, `t_ms`, `t_us`, `t_ns`, `t_min`), read as a finite number and written as
/// `t_s`, or else a `frame` column, copied as written.
#[derive(Debug, Clone)]
pub enum RowKey {
    /// The time column.
    Time(Column),
    /// The index of the `frame` column.
    Frame(usize),
}

impl RowKey {
    /// The key of `table`, if it has one (an unknown time unit is an error).
    pub fn find(table: &TableReader) -> Result<Option<RowKey>> {
        if let Some(c) = table.quantity("t", Quantity::Time)? {
            return Ok(Some(RowKey::Time(c)));
        }
        Ok(table.find("frame").map(RowKey::Frame))
    }

    /// The output column name: `t_s` or `frame`.
    pub fn header(&self) -> &'static str {
        match self {
            RowKey::Time(_) => "t_s",
            RowKey::Frame(_) => "frame",
        }
    }

    /// Appends the key of `row` to `out` (the time in s).
    pub fn write(&self, row: &Row<'_>, out: &mut RowBuffer) -> Result<()> {
        match self {
            RowKey::Time(c) => out.number(row.value(c)?),
            RowKey::Frame(i) => out.text(row.text(*i)?),
        }
        Ok(())
    }
}

/// A table's name and header row (see [`TableReader::meta`]).
#[derive(Debug, Clone)]
pub struct TableMeta {
    name: String,
    headers: Vec<String>,
}

/// A block of records read at once (see [`TableReader::read_chunk`]).
#[derive(Default)]
pub struct Chunk {
    records: Vec<(csv::ByteRecord, u64)>,
    len: usize,
}

impl Chunk {
    /// An empty chunk.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of records read into it.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether it holds no record.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The records of the chunk, as rows of the table `meta` describes.
    pub fn rows<'a>(&'a self, meta: &'a TableMeta) -> Vec<Row<'a>> {
        self.records[..self.len]
            .iter()
            .map(|(record, line)| Row {
                name: &meta.name,
                headers: &meta.headers,
                record,
                line: *line,
            })
            .collect()
    }
}

/// Rows the streaming commands (`fk`, `ik`) read and compute at once: a block.
pub const ROWS_PER_BLOCK: usize = 1 << 15;
/// Rows of a block per parallel task.
pub const ROWS_PER_TASK: usize = 1 << 11;

/// Streams the rows of `table` through `compute` block by block (`rows_per_block` rows at a
/// time) into `out`, in order: while `compute` works on one block (in parallel, if it likes),
/// the previous block's output is written and the next block read. `compute` returns the
/// formatted rows of its block; its first error stops the stream, with nothing more written.
pub fn stream_blocks<E: From<Error> + Send>(
    table: &mut TableReader,
    out: &mut TableWriter,
    rows_per_block: usize,
    mut compute: impl FnMut(&[Row<'_>]) -> std::result::Result<Vec<RowBuffer>, E> + Send,
) -> std::result::Result<(), E> {
    let meta = table.meta();
    let (mut current, mut next) = (Chunk::new(), Chunk::new());
    let mut pending: Vec<RowBuffer> = Vec::new();
    table.read_chunk(&mut current, rows_per_block)?;
    while !current.is_empty() {
        let (io, computed) = rayon::join(
            || -> Result<usize> {
                for b in pending.drain(..) {
                    out.rows(&b)?;
                }
                table.read_chunk(&mut next, rows_per_block)
            },
            || compute(&current.rows(&meta)),
        );
        io?;
        pending = computed?;
        std::mem::swap(&mut current, &mut next);
    }
    for b in &pending {
        out.rows(b)?;
    }
    Ok(())
}

/// Runs `task` over the rows of a block in parallel, [`ROWS_PER_TASK`] rows per task, each
/// told the index of its first row in the block: the results in row order, or the first error.
pub fn par_tasks<T: Send, E: Send>(
    rows: &[Row<'_>],
    task: impl Fn(usize, &[Row<'_>]) -> std::result::Result<T, E> + Sync,
) -> std::result::Result<Vec<T>, E> {
    use rayon::prelude::*;
    rows.par_chunks(ROWS_PER_TASK)
        .enumerate()
        .map(|(c, rows)| task(c * ROWS_PER_TASK, rows))
        .collect()
}

/// One record of a table, with what is needed to name it in messages.
#[derive(Clone, Copy)]
pub struct Row<'a> {
    name: &'a str,
    headers: &'a [String],
    record: &'a csv::ByteRecord,
    line: u64,
}

impl<'a> Row<'a> {
    /// Line of the record (1 = header).
    pub fn line(&self) -> u64 {
        self.line
    }

    /// Location of the record, for messages.
    pub fn location(&self) -> Location {
        Location::file(self.name).at_line(self.line)
    }

    /// The raw text of a field.
    pub fn text(&self, index: usize) -> Result<&'a str> {
        field_text(self.name, self.headers, self.record, self.line, index)
    }

    /// The value of a numeric column converted to SI; rejects empty cells, text, NaN and inf.
    pub fn value(&self, column: &Column) -> Result<f64> {
        let text = self.text(column.index)?;
        let v = parse_number(text).ok_or_else(|| {
            Error::input(
                self.location().at_field(column.header.clone()),
                format!("expected a finite number, found '{}'", clip(text)),
            )
        })?;
        Ok(column.unit.map_or(v, |u| v * u.to_si))
    }
}

fn field_text<'a>(
    name: &str,
    headers: &[String],
    record: &'a csv::ByteRecord,
    line: u64,
    index: usize,
) -> Result<&'a str> {
    // Fields are trimmed here, not by the csv reader (whose trimming copies every record).
    std::str::from_utf8(record.get(index).unwrap_or_default().trim_ascii()).map_err(|_| {
        Error::input(
            Location::file(name)
                .at_line(line)
                .at_field(headers[index].clone()),
            "not valid UTF-8",
        )
    })
}

/// The 7 column names of a pose written by [`TableWriter::pose`], each after `prefix`
/// (e.g. `leg1.` gives `leg1.x_m, ..., leg1.qz`).
pub fn pose_headers(prefix: &str) -> [String; 7] {
    ["x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"].map(|c| format!("{prefix}{c}"))
}

/// The quaternion of a rotation as `[w, x, y, z]` with the sign that makes `w` positive; for a
/// half turn, where `w` is zero up to rounding (1e-12), the first of `x, y, z` that is not, so
/// that the same rotation is always written the same way.
pub fn canonical_quaternion(r: &nalgebra::UnitQuaternion<f64>) -> [f64; 4] {
    const ROUNDING: f64 = 1e-12;
    let q = r.quaternion();
    let c = [q.w, q.i, q.j, q.k];
    let lead = c
        .iter()
        .find(|v| v.abs() > ROUNDING)
        .copied()
        .unwrap_or(1.0);
    let s = if lead < 0.0 { -1.0 } else { 1.0 };
    // at a half turn, w is zero: what is left of it is rounding, written as 0 whatever its sign
    let w = if c[0].abs() > ROUNDING { s * c[0] } else { 0.0 };
    [w, s * c[1], s * c[2], s * c[3]]
}

/// A pose as JSON keys: position (m) and unit quaternion (see [`canonical_quaternion`]), the
/// same names as the columns of a pose table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct PoseDoc {
    /// Position x.
    pub x_m: f64,
    /// Position y.
    pub y_m: f64,
    /// Position z.
    pub z_m: f64,
    /// Quaternion w.
    pub qw: f64,
    /// Quaternion x.
    pub qx: f64,
    /// Quaternion y.
    pub qy: f64,
    /// Quaternion z.
    pub qz: f64,
}

impl PoseDoc {
    /// The keys of a pose.
    pub fn new(p: &nalgebra::Isometry3<f64>) -> PoseDoc {
        let t = p.translation.vector;
        let [qw, qx, qy, qz] = canonical_quaternion(&p.rotation);
        PoseDoc {
            x_m: t.x,
            y_m: t.y,
            z_m: t.z,
            qw,
            qx,
            qy,
            qz,
        }
    }

    /// The pose, its quaternion normalised (`None` for a zero quaternion).
    pub fn isometry(&self) -> Option<nalgebra::Isometry3<f64>> {
        let q = nalgebra::Quaternion::new(self.qw, self.qx, self.qy, self.qz);
        let r = nalgebra::UnitQuaternion::try_new(q, 1e-9)?;
        Some(nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(self.x_m, self.y_m, self.z_m),
            r,
        ))
    }
}

/// Parses a finite decimal number.
pub fn parse_number(text: &str) -> Option<f64> {
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}

fn unit_list(quantity: Quantity) -> String {
    units::UNITS
        .iter()
        .filter(|u| u.quantity == quantity)
        .map(|u| u.suffix)
        .collect::<Vec<_>>()
        .join(", ")
}

fn csv_error(name: &str, e: csv::Error) -> Error {
    let line = e.position().map(|p| p.line());
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::io(name, io),
        kind => {
            let mut loc = Location::file(name);
            loc.line = line;
            let message = match kind {
                csv::ErrorKind::Utf8 { .. } => "not valid UTF-8".to_string(),
                csv::ErrorKind::UnequalLengths {
                    expected_len, len, ..
                } => format!("row has {len} fields, the header has {expected_len}"),
                other => format!("malformed CSV: {other:?}"),
            };
            Error::input(loc, message)
        }
    }
}

/// An output destination: standard output, or a file written atomically (a temporary file in
/// the same folder, renamed over the target by [`Output::commit`]; dropped without commit, it
/// leaves nothing behind).
pub struct Output {
    name: String,
    target: Target,
}

enum Target {
    Stdout(BufWriter<std::io::Stdout>),
    /// An existing path that is not a regular file (a pipe, a device): written in place.
    Special(BufWriter<std::fs::File>),
    File {
        writer: BufWriter<tempfile::NamedTempFile>,
        path: std::path::PathBuf,
        _live: Live,
        /// The file it replaces, if any, held as an output (see [`identity`]).
        #[cfg(unix)]
        _claim: Option<identity::Claim>,
    },
}

/// Temporary output files not yet moved into place: removed if the process is interrupted.
static LIVE: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<std::path::PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes the temporary output files not yet in place, unless another thread holds the
/// list (the process is ending: see [`crate::oom`]).
pub(crate) fn remove_live_files() {
    // Another thread holding the list lets it go within microseconds; this one, never: wait a
    // bounded while.
    let mut tries = 0;
    let list = loop {
        match LIVE.try_lock() {
            Ok(list) => break list,
            Err(std::sync::TryLockError::Poisoned(e)) => break e.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) if tries < 200 => {
                tries += 1;
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            Err(std::sync::TryLockError::WouldBlock) => return,
        }
    };
    for p in list.iter() {
        let _ = std::fs::remove_file(p);
    }
}

/// A temporary file's entry in [`LIVE`], for as long as the file may exist.
struct Live(std::path::PathBuf);

impl Live {
    /// Creates a temporary file with `create` and registers it in one step: the list stays
    /// locked meanwhile, so an interrupt arriving just after the file appears waits for its
    /// entry and removes it.
    fn create<E>(
        create: impl FnOnce() -> std::result::Result<tempfile::NamedTempFile, E>,
    ) -> std::result::Result<(tempfile::NamedTempFile, Live), E> {
        handle_interrupts();
        let mut list = live();
        // Room for the entry first, so that running out of memory cannot come between the
        // file's creation and its entry.
        list.reserve(1);
        let tmp = create()?;
        let entry = Live(tmp.path().to_path_buf());
        list.push(entry.0.clone());
        Ok((tmp, entry))
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        live().retain(|p| *p != self.0);
    }
}

/// Installs (once) what Ctrl-C (SIGINT), SIGTERM, a closed terminal or dropped ssh session
/// (SIGHUP) and SIGQUIT do: remove the temporary output files not yet in place, clear a
/// progress line on a terminal, and exit with 128 + the signal number (130, 143, 129, 131), as
/// a shell reports a process killed by it. A signal ignored when the program started (`nohup`,
/// a background job of a script) stays ignored. Output files and progress bars install it; a
/// program may call it at its start.
pub fn handle_interrupts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    #[cfg(unix)]
    ONCE.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
        let wanted: Vec<i32> = [SIGINT, SIGTERM, SIGHUP, SIGQUIT]
            .into_iter()
            .filter(|&s| !ignored(s))
            .collect();
        for &s in &wanted {
            // set in the signal handler itself, before the thread below wakes
            let _ = signal_hook::flag::register(s, signalled().clone());
        }
        let Ok(mut signals) = signal_hook::iterator::Signals::new(wanted) else {
            return;
        };
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                for p in live().iter() {
                    let _ = std::fs::remove_file(p);
                }
                use std::io::IsTerminal;
                if std::io::stderr().is_terminal() {
                    eprint!("\r\x1b[2K");
                }
                // at once: an exit that flushes could wait on a full pipe while the main
                // thread goes on drawing its progress bar over the cleared line
                // SAFETY: _exit ends the process without running anything more of it.
                unsafe { libc::_exit(128 + signal) }
            }
        });
    });
}

/// Set the moment a terminating signal arrives: from then on no progress bar draws (the main
/// thread may go on a little while the process ends, and must not redraw the cleared line).
fn signalled() -> &'static std::sync::Arc<std::sync::atomic::AtomicBool> {
    static FLAG: std::sync::OnceLock<std::sync::Arc<std::sync::atomic::AtomicBool>> =
        std::sync::OnceLock::new();
    FLAG.get_or_init(Default::default)
}

/// The terminal a progress bar draws on, silent once a terminating signal has arrived.
#[derive(Debug)]
struct UntilSignalled(console::Term);

impl UntilSignalled {
    fn draw(&self, f: impl FnOnce(&console::Term) -> std::io::Result<()>) -> std::io::Result<()> {
        if signalled().load(std::sync::atomic::Ordering::SeqCst) {
            Ok(())
        } else {
            f(&self.0)
        }
    }
}

impl indicatif::TermLike for UntilSignalled {
    fn width(&self) -> u16 {
        self.0.size().1
    }
    fn height(&self) -> u16 {
        self.0.size().0
    }
    fn move_cursor_up(&self, n: usize) -> std::io::Result<()> {
        self.draw(|t| t.move_cursor_up(n))
    }
    fn move_cursor_down(&self, n: usize) -> std::io::Result<()> {
        self.draw(|t| t.move_cursor_down(n))
    }
    fn move_cursor_right(&self, n: usize) -> std::io::Result<()> {
        self.draw(|t| t.move_cursor_right(n))
    }
    fn move_cursor_left(&self, n: usize) -> std::io::Result<()> {
        self.draw(|t| t.move_cursor_left(n))
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.draw(|t| t.write_line(s))
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        self.draw(|t| t.write_str(s))
    }
    fn clear_line(&self) -> std::io::Result<()> {
        self.draw(|t| t.clear_line())
    }
    fn flush(&self) -> std::io::Result<()> {
        self.draw(|t| t.flush())
    }
}

/// True when `signal` is ignored (`SIG_IGN`), as `nohup` leaves SIGHUP for the program it runs.
#[cfg(unix)]
fn ignored(signal: i32) -> bool {
    // SAFETY: a null new action only reads the current one into `old`, a plain C struct.
    unsafe {
        let mut old: libc::sigaction = std::mem::zeroed();
        libc::sigaction(signal, std::ptr::null(), &mut old) == 0
            && old.sa_sigaction == libc::SIG_IGN
    }
}

/// Which files are inputs and which existing files outputs will replace, by device and inode
/// (a hard link or a symbolic link names the same file by another path): an output may not be
/// one of the inputs, whichever of the two a command opens first.
#[cfg(unix)]
mod identity {
    use crate::error::{Error, Location, Result};
    use std::os::unix::fs::MetadataExt;
    use std::sync::Mutex;

    type Files = Mutex<Vec<((u64, u64), String)>>;

    /// The files opened for reading, with the names they were given.
    static INPUTS: Files = Mutex::new(Vec::new());
    /// The existing files that outputs not yet moved into place will replace.
    static OUTPUTS: Files = Mutex::new(Vec::new());

    fn lock(files: &Files) -> std::sync::MutexGuard<'_, Vec<((u64, u64), String)>> {
        files.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn same(output: &str, input: &str) -> Error {
        Error::usage(
            Location::file(output),
            format!("the same file as the input '{input}': write the output to another file"),
        )
    }

    /// Records the input `name`, unless it is a file an output will replace.
    pub fn opened_input(name: &str, m: &std::fs::Metadata) -> Result<()> {
        let id = (m.dev(), m.ino());
        if let Some((_, output)) = lock(&OUTPUTS).iter().find(|(o, _)| *o == id) {
            return Err(same(output, name));
        }
        lock(&INPUTS).push((id, name.to_string()));
        Ok(())
    }

    /// An output `name` that replaces the existing file `m`, until dropped; an error if that
    /// file is one of the inputs.
    pub struct Claim((u64, u64));

    impl Claim {
        pub fn new(name: &str, m: &std::fs::Metadata) -> Result<Claim> {
            let id = (m.dev(), m.ino());
            if let Some((_, input)) = lock(&INPUTS).iter().find(|(i, _)| *i == id) {
                return Err(same(name, input));
            }
            lock(&OUTPUTS).push((id, name.to_string()));
            Ok(Claim(id))
        }
    }

    impl Drop for Claim {
        fn drop(&mut self) {
            let mut outputs = lock(&OUTPUTS);
            if let Some(i) = outputs.iter().position(|(o, _)| *o == self.0) {
                outputs.remove(i);
            }
        }
    }
}

/// The file a path names: the target of a symbolic link (followed through chains of links,
/// relative ones from the link's folder, even when the target does not exist yet), else the
/// path itself.
fn link_target(path: &Path) -> std::path::PathBuf {
    let mut path = path.to_path_buf();
    for _ in 0..40 {
        let Ok(next) = std::fs::read_link(&path) else {
            break;
        };
        path = match path.parent() {
            Some(dir) if next.is_relative() => dir.join(next),
            _ => next,
        };
    }
    path
}

impl Output {
    /// Creates an output for `path`, `-` or `None` being standard output.
    pub fn create(path: Option<&str>) -> Result<Self> {
        let name = display_name(path, "<stdout>");
        let target = match path {
            None | Some("-") => {
                Target::Stdout(BufWriter::with_capacity(1 << 16, std::io::stdout()))
            }
            Some(p) if std::fs::metadata(p).is_ok_and(|m| !m.is_file()) => {
                if std::fs::metadata(p).is_ok_and(|m| m.is_dir()) {
                    return Err(Error::input(
                        Location::file(p),
                        "is a folder, expected a file path",
                    ));
                }
                let f = std::fs::OpenOptions::new()
                    .write(true)
                    .open(p)
                    .map_err(|e| Error::io(p, e))?;
                Target::Special(BufWriter::with_capacity(1 << 16, f))
            }
            Some(p) => {
                // through a symbolic link to its file, not replacing the link with a file
                let path = link_target(Path::new(p));
                // the file replaced: none yet, or a loop of links refused as an input is
                let existing = match std::fs::metadata(&path) {
                    Ok(m) => Some(m),
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
                    Err(e) => return Err(Error::io(p, e)),
                };
                #[cfg(unix)]
                let claim = match &existing {
                    Some(m) => Some(identity::Claim::new(p, m)?),
                    None => None,
                };
                #[cfg(unix)]
                if let Some(m) = &existing {
                    use std::os::unix::fs::PermissionsExt;
                    if m.permissions().mode() & 0o200 == 0 {
                        return Err(Error::input(
                            Location::file(p),
                            "is read-only: remove it first to write a new one there",
                        ));
                    }
                }
                let dir = match path.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                    _ => std::path::PathBuf::from("."),
                };
                let file_name = path
                    .file_name()
                    .ok_or_else(|| Error::input(Location::file(p), "not a file path"))?
                    .to_string_lossy()
                    .to_string();
                let prefix = format!(".{file_name}.");
                let mut builder = tempfile::Builder::new();
                builder.prefix(&prefix).suffix(".tmp");
                #[cfg(unix)]
                {
                    // Results are ordinary files, not the private 0600 of a temporary file.
                    use std::os::unix::fs::PermissionsExt;
                    builder.permissions(std::fs::Permissions::from_mode(0o644));
                }
                if !dir.is_dir() {
                    return Err(Error::input(
                        Location::file(p),
                        format!("the folder '{}' does not exist", dir.display()),
                    ));
                }
                let (tmp, live) = Live::create(|| builder.tempfile_in(&dir))
                    .map_err(|e| Error::io(p, std::io::Error::from(e.kind())))?;
                #[cfg(unix)]
                if let Some(m) = &existing {
                    // a file replaced keeps its mode (set after creation: no umask applies)
                    use std::os::unix::fs::PermissionsExt;
                    let mode = std::fs::Permissions::from_mode(m.permissions().mode() & 0o777);
                    tmp.as_file()
                        .set_permissions(mode)
                        .map_err(|e| Error::io(p, e))?;
                }
                Target::File {
                    writer: BufWriter::with_capacity(1 << 16, tmp),
                    path,
                    _live: live,
                    #[cfg(unix)]
                    _claim: claim,
                }
            }
        };
        Ok(Output { name, target })
    }

    /// The name used in messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Flushes and, for a file, moves it into place.
    pub fn commit(self) -> Result<()> {
        let name = self.name;
        match self.target {
            Target::Stdout(mut w) => w.flush().map_err(|e| Error::io(name, e)),
            Target::Special(mut w) => w.flush().map_err(|e| Error::io(name, e)),
            Target::File { writer, path, .. } => {
                let tmp = writer
                    .into_inner()
                    .map_err(|e| Error::io(name.clone(), e.into_error()))?;
                tmp.as_file()
                    .sync_all()
                    .map_err(|e| Error::io(name.clone(), e))?;
                tmp.persist(&path).map_err(|e| Error::io(name, e.error))?;
                Ok(())
            }
        }
    }
}

/// The output files of one run, moved into place together once every one is complete: a run
/// that fails on any of them (a bad path, a write error, bad input found late) leaves none of
/// them, and files of an earlier run at those paths stay as they were.
#[derive(Default)]
pub struct Outputs(Vec<Output>);

impl Outputs {
    /// No outputs yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a complete output, to be committed with the others.
    pub fn add(&mut self, output: Output) {
        self.0.push(output);
    }

    /// Commits every output, in the order they were added.
    pub fn commit(self) -> Result<()> {
        self.0.into_iter().try_for_each(Output::commit)
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.target {
            Target::Stdout(w) => w.write(buf),
            Target::Special(w) => w.write(buf),
            Target::File { writer, .. } => writer.write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        match &mut self.target {
            Target::Stdout(w) => w.write_all(buf),
            Target::Special(w) => w.write_all(buf),
            Target::File { writer, .. } => writer.write_all(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.target {
            Target::Stdout(w) => w.flush(),
            Target::Special(w) => w.flush(),
            Target::File { writer, .. } => writer.flush(),
        }
    }
}

/// The longest shortest-round-trip form of an `f64` (`-2.2250738585072014e-308`).
const NUMBER_BYTES: usize = 24;

/// The shortest text that reads back to the finite `v`: `0` for both zeros, an integral
/// value without a trailing `.0` (`1`, `-3`, `1e+16`).
fn shortest(buffer: &mut zmij::Buffer, v: f64) -> &str {
    if v == 0.0 {
        return "0";
    }
    let s = buffer.format_finite(v);
    s.strip_suffix(".0").unwrap_or(s)
}

/// One or more CSV rows being formatted in memory: numbers with the shortest representation
/// that reads back to the same `f64`, text quoted only when it must be. Reuse it across rows
/// (and give one to each thread) so that formatting allocates nothing per row.
#[derive(Default)]
pub struct RowBuffer {
    bytes: Vec<u8>,
    number: zmij::Buffer,
    fields: usize,
}

impl RowBuffer {
    /// An empty buffer.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty buffer with room for `rows` rows of `fields` number fields, so that filling it
    /// never reallocates.
    pub fn for_numbers(rows: usize, fields: usize) -> Self {
        RowBuffer {
            bytes: Vec::with_capacity(rows * (fields * (NUMBER_BYTES + 1) + 1)),
            ..Self::default()
        }
    }

    fn separator(&mut self) {
        if self.fields > 0 {
            self.bytes.push(b',');
        }
        self.fields += 1;
    }

    /// Appends a number field.
    pub fn number(&mut self, v: f64) {
        self.separator();
        let s = if v.is_finite() {
            shortest(&mut self.number, v)
        } else if v.is_nan() {
            "NaN"
        } else if v > 0.0 {
            "inf"
        } else {
            "-inf"
        };
        self.bytes.extend_from_slice(s.as_bytes());
    }

    /// Appends an integer field.
    pub fn integer(&mut self, v: i64) {
        self.separator();
        let mut b = itoa::Buffer::new();
        self.bytes.extend_from_slice(b.format(v).as_bytes());
    }

    /// Appends a text field, quoted if it contains a comma, quote or line break.
    pub fn text(&mut self, s: &str) {
        self.separator();
        if s.bytes().any(|b| matches!(b, b',' | b'"' | b'\n' | b'\r')) || s.starts_with('#') {
            self.bytes.push(b'"');
            for b in s.bytes() {
                if b == b'"' {
                    self.bytes.push(b'"');
                }
                self.bytes.push(b);
            }
            self.bytes.push(b'"');
        } else {
            self.bytes.extend_from_slice(s.as_bytes());
        }
    }

    /// Appends a pose as 7 fields: position (m) and unit quaternion `qw,qx,qy,qz` (see
    /// [`canonical_quaternion`]).
    pub fn pose(&mut self, t: &nalgebra::Isometry3<f64>) {
        let p = &t.translation.vector;
        let [qw, qx, qy, qz] = canonical_quaternion(&t.rotation);
        for v in [p.x, p.y, p.z, qw, qx, qy, qz] {
            self.number(v);
        }
    }

    /// Ends the current row.
    pub fn end_row(&mut self) {
        self.bytes.push(b'\n');
        self.fields = 0;
    }

    /// The formatted bytes.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// Number of bytes formatted.
    pub fn len(&self) -> usize {
        self.bytes.len()
    }

    /// Whether nothing has been formatted.
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// Forgets the content, keeping the memory.
    pub fn clear(&mut self) {
        self.bytes.clear();
        self.fields = 0;
    }
}

/// A CSV table writer on an [`Output`]: write the header, then rows field by field (or whole
/// pre-formatted [`RowBuffer`]s), then [`TableWriter::finish`].
pub struct TableWriter {
    output: Output,
    row: RowBuffer,
}

impl TableWriter {
    /// A table writer on `output`.
    pub fn new(output: Output) -> Self {
        TableWriter {
            output,
            row: RowBuffer::new(),
        }
    }

    /// Creates the output for `path` (`-` or `None` = stdout) and a writer on it.
    pub fn create(path: Option<&str>) -> Result<Self> {
        Ok(Self::new(Output::create(path)?))
    }

    /// Writes the header row.
    pub fn header<S: AsRef<str>>(&mut self, names: &[S]) -> Result<()> {
        for n in names {
            self.row.text(n.as_ref());
        }
        self.end_row()
    }

    /// Writes one number field.
    pub fn number(&mut self, v: f64) -> Result<()> {
        self.row.number(v);
        Ok(())
    }

    /// Writes a pose as 7 fields (see [`RowBuffer::pose`]).
    pub fn pose(&mut self, t: &nalgebra::Isometry3<f64>) -> Result<()> {
        self.row.pose(t);
        Ok(())
    }

    /// Writes the key field of `row` (see [`RowKey`]).
    pub fn key(&mut self, key: &RowKey, row: &Row<'_>) -> Result<()> {
        key.write(row, &mut self.row)
    }

    /// Writes one integer field.
    pub fn integer(&mut self, v: i64) -> Result<()> {
        self.row.integer(v);
        Ok(())
    }

    /// Writes one text field.
    pub fn text(&mut self, s: &str) -> Result<()> {
        self.row.text(s);
        Ok(())
    }

    /// Ends the current row (written out once enough rows are buffered).
    pub fn end_row(&mut self) -> Result<()> {
        self.row.end_row();
        if self.row.len() >= 1 << 16 {
            self.flush_row()?;
        }
        Ok(())
    }

    /// Writes rows formatted elsewhere (complete rows, each ending in a newline).
    pub fn rows(&mut self, rows: &RowBuffer) -> Result<()> {
        self.flush_row()?;
        let name = self.output.name().to_string();
        self.output
            .write_all(rows.as_bytes())
            .map_err(|e| Error::io(name, e))
    }

    fn flush_row(&mut self) -> Result<()> {
        if self.row.is_empty() {
            return Ok(());
        }
        let name = self.output.name().to_string();
        self.output
            .write_all(self.row.as_bytes())
            .map_err(|e| Error::io(name, e))?;
        self.row.clear();
        Ok(())
    }

    /// Flushes and commits the output.
    pub fn finish(self) -> Result<()> {
        self.close()?.commit()
    }

    /// Flushes the rows and returns the output, not yet moved into place (see [`Outputs`]).
    pub fn close(mut self) -> Result<Output> {
        self.flush_row()?;
        Ok(self.output)
    }
}

/// Pretty JSON whose floating-point numbers are written as [`RowBuffer::number`] writes them.
struct JsonNumbers<'a>(serde_json::ser::PrettyFormatter<'a>);

/// Forwards a [`serde_json::ser::Formatter`] method to the pretty formatter.
macro_rules! pretty {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        fn $name<W: ?Sized + Write>(&mut self, w: &mut W $(, $arg: $ty)*) -> std::io::Result<()> {
            self.0.$name(w $(, $arg)*)
        }
    )*};
}

impl serde_json::ser::Formatter for JsonNumbers<'_> {
    pretty! {
        begin_array();
        end_array();
        begin_array_value(first: bool);
        end_array_value();
        begin_object();
        end_object();
        begin_object_key(first: bool);
        end_object_key();
        begin_object_value();
        end_object_value();
    }

    fn write_f64<W: ?Sized + Write>(&mut self, w: &mut W, v: f64) -> std::io::Result<()> {
        w.write_all(shortest(&mut zmij::Buffer::new(), v).as_bytes())
    }
}

/// Reads a JSON document into `T`; errors name the file, line and key path.
pub fn read_json<T: DeserializeOwned>(path: Option<&str>) -> Result<T> {
    let name = display_name(path, "<stdin>");
    let mut text = String::new();
    open_input(path)?
        .read_to_string(&mut text)
        .map_err(|e| Error::io(name.clone(), e))?;
    parse_json(&name, &text)
}

/// Parses a JSON text into `T`; errors name `name`, the line and the key path.
pub fn parse_json<T: DeserializeOwned>(name: &str, text: &str) -> Result<T> {
    if text.trim().is_empty() {
        return Err(Error::input(
            Location::file(name),
            "empty input: expected a JSON document",
        ));
    }
    let error = |e: serde_path_to_error::Error<serde_json::Error>| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let mut loc = Location::file(name).at_line(inner.line() as u64);
        if path != "." {
            loc = loc.at_field(path);
        }
        let message = inner.to_string();
        let message = match message.rfind(" at line ") {
            Some(i) => message[..i].to_string(),
            None => message,
        };
        Error::input(loc, message)
    };
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize::<_, NoDuplicateKeys>(de).map_err(error)?;
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(error)
}

/// Any JSON document in which no object has the same key twice (which a reader into a map
/// would otherwise take silently, the last one winning).
struct NoDuplicateKeys;

impl<'de> serde::Deserialize<'de> for NoDuplicateKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(NoDuplicateKeys)
    }
}

impl<'de> serde::de::Visitor<'de> for NoDuplicateKeys {
    type Value = NoDuplicateKeys;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, _: bool) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_i64<E>(self, _: i64) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_u64<E>(self, _: u64) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_f64<E>(self, _: f64) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_str<E>(self, _: &str) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_unit<E>(self) -> std::result::Result<Self, E> {
        Ok(self)
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(
        self,
        mut items: A,
    ) -> std::result::Result<Self, A::Error> {
        while items.next_element::<NoDuplicateKeys>()?.is_some() {}
        Ok(self)
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<Self, A::Error> {
        let mut keys = std::collections::HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if keys.contains(&key) {
                return Err(serde::de::Error::custom(format!(
                    "duplicate key '{}'",
                    clip(&key)
                )));
            }
            map.next_value::<NoDuplicateKeys>()?;
            keys.insert(key);
        }
        Ok(self)
    }
}

/// Writes `value` as pretty JSON with a final newline, atomically; numbers as in tables
/// (see [`RowBuffer::number`]: `1`, not `1.0`; `0` for `-0`).
pub fn write_json<T: Serialize>(path: Option<&str>, value: &T) -> Result<()> {
    json_output(path, value)?.commit()
}

/// Writes `value` as [`write_json`] does into an output not yet moved into place (see
/// [`Outputs`]).
pub fn json_output<T: Serialize>(path: Option<&str>, value: &T) -> Result<Output> {
    let mut out = Output::create(path)?;
    let name = out.name().to_string();
    let mut ser = serde_json::Serializer::with_formatter(
        &mut out,
        JsonNumbers(serde_json::ser::PrettyFormatter::new()),
    );
    value
        .serialize(&mut ser)
        .map_err(|e| Error::io(name.clone(), std::io::Error::other(e)))?;
    out.write_all(b"\n").map_err(|e| Error::io(name, e))?;
    Ok(out)
}

/// A progress bar on stderr over `len` items (`0`: a count without a total), shown only when
/// stderr is a terminal and `quiet` is false. It fits the terminal's width; rates have three
/// significant digits.
pub fn progress(len: u64, quiet: bool, message: &str) -> indicatif::ProgressBar {
    let template = if len == 0 {
        "{msg} {human_pos} ({rate}) {elapsed}"
    } else {
        "{msg} [{wide_bar}] {human_pos}/{human_len} ({rate}, eta {eta})"
    };
    progress_bar(len, quiet, message, template, |v| {
        format!("{}/s", three_digits(v))
    })
}

/// A progress bar over the `len` bytes of an input (see [`progress`]): sizes and the rate in
/// the same binary units (`12.34 MiB/1.16 GiB (53.66 MiB/s, ...)`).
pub fn byte_progress(len: u64, quiet: bool, message: &str) -> indicatif::ProgressBar {
    let template = if len == 0 {
        "{msg} {bytes} ({rate}) {elapsed}"
    } else {
        "{msg} [{wide_bar}] {bytes}/{total_bytes} ({rate}, eta {eta})"
    };
    progress_bar(len, quiet, message, template, |v| {
        format!("{}/s", three_digits_binary(v))
    })
}

fn progress_bar(
    len: u64,
    quiet: bool,
    message: &str,
    template: &str,
    rate: fn(f64) -> String,
) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    handle_interrupts();
    let bar = if len == 0 {
        indicatif::ProgressBar::no_length()
    } else {
        indicatif::ProgressBar::new(len)
    };
    bar.set_draw_target(indicatif::ProgressDrawTarget::term_like_with_hz(
        Box::new(UntilSignalled(console::Term::stderr())),
        20,
    ));
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        let style = style.progress_chars("=> ").with_key(
            "rate",
            move |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = w.write_str(&rate(s.per_sec()));
            },
        );
        bar.set_style(style);
    }
    bar.set_message(message.to_string());
    bar
}

/// A non-negative rate with three significant digits and an SI prefix (`987`, `1.23k`, `45.6M`).
pub fn three_digits(v: f64) -> String {
    scaled(v, 1000.0, &["", "k", "M", "G", "T"])
}

/// A non-negative byte count or rate with three significant digits in the binary units the
/// sizes beside it use (`987 B`, `16.2 MiB`, `0.977 GiB`).
pub fn three_digits_binary(v: f64) -> String {
    scaled(v, 1024.0, &[" B", " KiB", " MiB", " GiB", " TiB"])
}

/// `v` in the largest unit of `units` (each `base` times the one before) that keeps it
/// below 999.5, with three significant digits.
fn scaled(v: f64, base: f64, units: &[&str]) -> String {
    if !v.is_finite() || v <= 0.0 {
        return format!("0{}", units[0]);
    }
    let (mut v, mut k) = (v, 0);
    while v >= 999.5 && k + 1 < units.len() {
        v /= base;
        k += 1;
    }
    let decimals = if v >= 99.95 {
        0
    } else if v >= 9.995 {
        1
    } else if v >= 0.9995 {
        2
    } else {
        3
    };
    format!("{v:.decimals$}{}", units[k])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_have_three_significant_digits_in_their_units() {
        assert_eq!(three_digits(0.0), "0");
        assert_eq!(three_digits(0.5), "0.500");
        assert_eq!(three_digits(12_345.0), "12.3k");
        assert_eq!(three_digits(999_600.0), "1.00M");
        assert_eq!(three_digits_binary(0.0), "0 B");
        assert_eq!(three_digits_binary(987.0), "987 B");
        assert_eq!(three_digits_binary(1000.0), "0.977 KiB");
        assert_eq!(three_digits_binary(16.17 * 1048576.0), "16.2 MiB");
    }

    /// Numbers in documents are read to the last bit, as `str::parse` reads them (serde_json's
    /// default parser is one ulp off on some, e.g. the first below).
    #[test]
    fn json_numbers_read_to_the_last_bit() {
        for text in [
            "-1.1641229593076585",
            "0.1",
            "2.2250738585072014e-308",
            "1e23",
            "0.3",
        ] {
            let v: Vec<f64> = parse_json("t.json", &format!("[{text}]")).unwrap();
            assert_eq!(
                v[0].to_bits(),
                text.parse::<f64>().unwrap().to_bits(),
                "{text}"
            );
        }
    }

    fn table(text: &str) -> Result<TableReader> {
        TableReader::from_reader(
            "t.csv".into(),
            Box::new(std::io::Cursor::new(text.to_string())),
        )
    }

    #[test]
    fn reads_values_in_si() {
        let mut t = table("t_s,x_mm,a_deg\n0,1000,180\n").unwrap();
        let x = t.require_quantity("x", Quantity::Length).unwrap();
        let a = t.require_quantity("a", Quantity::Angle).unwrap();
        assert!(t.next_record().unwrap());
        assert_eq!(t.value(&x).unwrap(), 1.0);
        assert!((t.value(&a).unwrap() - std::f64::consts::PI).abs() < 1e-15);
        assert!(!t.next_record().unwrap());
    }

    #[test]
    fn trims_blanks_around_names_and_cells() {
        let mut t = table(" t_s , x_mm\n 0.5 ,\t2000 \n").unwrap();
        assert_eq!(t.headers(), ["t_s", "x_mm"]);
        let x = t.require_quantity("x", Quantity::Length).unwrap();
        assert!(t.next_record().unwrap());
        assert_eq!(t.text(0).unwrap(), "0.5");
        assert_eq!(t.value(&x).unwrap(), 2.0);
    }

    #[test]
    fn row_buffer_sized_for_numbers_never_grows() {
        let mut b = RowBuffer::for_numbers(2, 3);
        let room = b.bytes.capacity();
        for _ in 0..2 {
            for v in [-2.2250738585072014e-308, -1.2345678901234567e-100, f64::MIN] {
                b.number(v);
            }
            b.end_row();
        }
        assert_eq!(b.bytes.capacity(), room);
    }

    #[test]
    fn a_half_turn_is_written_the_same_whatever_the_rounding() {
        use nalgebra::{Quaternion, UnitQuaternion};
        let h = std::f64::consts::FRAC_1_SQRT_2;
        // leg 1's base rotation (180 deg about (0, 1, 1)/sqrt 2), as arithmetic leaves it
        let forms = [
            Quaternion::new(6.9e-17, 1e-17, h, h),
            Quaternion::new(-6.9e-17, -1e-17, -h, -h),
            Quaternion::new(0.0, 0.0, -h, -h),
        ];
        for q in forms {
            let c = canonical_quaternion(&UnitQuaternion::new_unchecked(q));
            assert!(c[2] > 0.0 && c[3] > 0.0, "{c:?}");
        }
        // away from a half turn: w >= 0
        let q = UnitQuaternion::from_euler_angles(0.1, -2.0, 0.3);
        let c = canonical_quaternion(&q);
        let minus = canonical_quaternion(&UnitQuaternion::new_unchecked(-q.into_inner()));
        assert!(c[0] > 0.0);
        assert_eq!(c, minus);
    }

    #[test]
    fn names_the_problem() {
        let e = table("").err().unwrap().to_string();
        assert!(e.contains("empty input"), "{e}");
        let e = table("x_m,x_m\n1,2\n").err().unwrap().to_string();
        assert!(e.contains("duplicate column") && e.contains("'x_m'"), "{e}");
        let t = table("x_furlong\n1\n").unwrap();
        let e = t.quantity("x", Quantity::Length).unwrap_err().to_string();
        assert!(e.contains("unknown unit 'furlong'"), "{e}");
        let t = table("x\n1\n").unwrap();
        let e = t.quantity("x", Quantity::Length).unwrap_err().to_string();
        assert!(e.contains("no unit"), "{e}");
        let mut t = table("x_m\n1\nNaN\n").unwrap();
        let x = t.require_quantity("x", Quantity::Length).unwrap();
        t.next_record().unwrap();
        t.next_record().unwrap();
        let e = t.value(&x).unwrap_err().to_string();
        assert!(e.contains("t.csv, line 3, 'x_m'"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn an_input_opened_after_the_output_that_replaces_it_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("both.csv");
        std::fs::write(&path, "x_m\n1\n").unwrap();
        let p = path.to_str().unwrap();
        let out = Output::create(Some(p)).unwrap();
        let e = open_input(Some(p)).err().unwrap();
        assert!(matches!(e, Error::Usage { .. }), "{e}");
        assert!(e.to_string().contains("the same file as the input"), "{e}");
        // once the output is gone, the file is an input like any other
        drop(out);
        assert!(open_input(Some(p)).is_ok());
        let e = Output::create(Some(p)).err().unwrap();
        assert!(matches!(e, Error::Usage { .. }), "{e}");
    }
}
