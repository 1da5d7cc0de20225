//! Reading CSV tables whose column names carry units: columns by quantity, records, rows
//! and blocks of rows, every error naming the file, line and column.

use super::*;
use crate::error::{Error, Location, Result, clip, clip_list};
use crate::units::{self, Quantity, Unit};

use std::collections::HashMap;
use std::io::Read;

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
pub(super) fn record_line(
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
pub(super) struct Recent<R> {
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

pub(super) fn field_text<'a>(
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

/// Parses a finite decimal number.
pub fn parse_number(text: &str) -> Option<f64> {
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}

pub(super) fn unit_list(quantity: Quantity) -> String {
    units::UNITS
        .iter()
        .filter(|u| u.quantity == quantity)
        .map(|u| u.suffix)
        .collect::<Vec<_>>()
        .join(", ")
}

pub(super) fn csv_error(name: &str, e: csv::Error) -> Error {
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
