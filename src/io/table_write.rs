//! Writing CSV tables: numbers formatted shortest round-trip, rows buffered in blocks.

use super::*;
use crate::error::{Error, Result};

use std::io::Write;

/// The longest shortest-round-trip form of an `f64` (`-2.2250738585072014e-308`).
pub(super) const NUMBER_BYTES: usize = 24;

/// The shortest text that reads back to the finite `v`: `0` for both zeros, an integral
/// value without a trailing `.0` (`1`, `-3`, `1e+16`).
pub(super) fn shortest(buffer: &mut zmij::Buffer, v: f64) -> &str {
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
    pub(super) bytes: Vec<u8>,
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
