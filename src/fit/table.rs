//! Sweep tables: the points of a one-joint sweep, their joint values (or times) and, for pose
//! tables such as `track poses` writes, the orientation of every sample.

use crate::error::{Error, Location, Result};
use crate::io::{Column, TableReader, display_name, open_input};
use crate::units::{self, Quantity};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rayon::prelude::*;

/// The default base name of the joint value column.
pub const DEFAULT_JOINT_COLUMN: &str = "q";
/// How far from 1 the norm of a quaternion in a pose table may be.
const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// The points of a sweep table with their joint values (or times) and input lines.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepTable {
    /// Points (m).
    pub points: Vec<Vector3<f64>>,
    /// Joint values (SI) or times (s) ordering the points, when the table has them.
    pub values: Option<Vec<f64>>,
    /// The header of the column the values came from.
    pub values_header: Option<String>,
    /// What the values measure: an angle or a length (a joint column), or time (`t_s`).
    pub values_quantity: Option<Quantity>,
    /// Orientation of every sample (`qw,qx,qy,qz` columns), when the table has them.
    pub rotations: Option<Vec<UnitQuaternion<f64>>>,
    /// Rows skipped because their `status` is `lost`.
    pub lost: usize,
    /// Input line of each point.
    pub lines: Vec<u64>,
}

/// The columns a sweep table is read from.
struct SweepColumns {
    xyz: [Column; 3],
    key: Option<Column>,
    quaternion: Option<[Column; 4]>,
    status: Option<usize>,
    fields: usize,
}

/// The joint value column `<base>_<angle or length unit>`, if the table has one; a column
/// named `base` without a unit, or with a unit of another quantity, is an error.
fn joint_column(table: &TableReader, base: &str) -> Result<Option<Column>> {
    let loc = |h: &str| Location::file(table.name()).at_line(1).at_field(h);
    let mut found: Option<Column> = None;
    for (index, h) in table.headers().iter().enumerate() {
        if h == base {
            return Err(Error::input(
                loc(h),
                format!(
                    "the joint column has no unit: name it {base}_deg or {base}_rad (revolute), {base}_m or {base}_mm (prismatic)"
                ),
            ));
        }
        let Some((b, unit)) = units::split(h) else {
            continue;
        };
        if b != base {
            continue;
        }
        if !matches!(unit.quantity, Quantity::Angle | Quantity::Length) {
            return Err(Error::input(
                loc(h),
                format!(
                    "unit '{}' measures {}: a joint column takes an angle or a length unit",
                    unit.suffix,
                    unit.quantity.name()
                ),
            ));
        }
        if let Some(f) = &found {
            return Err(Error::input(
                loc(h),
                format!("the joint value is given twice (also as '{}')", f.header),
            ));
        }
        found = Some(Column {
            index,
            header: h.clone(),
            unit: Some(unit),
        });
    }
    Ok(found)
}

impl SweepColumns {
    fn bind(table: &TableReader, joint: Option<&str>) -> Result<Self> {
        let xyz = [
            table.require_quantity("x", Quantity::Length)?,
            table.require_quantity("y", Quantity::Length)?,
            table.require_quantity("z", Quantity::Length)?,
        ];
        let base = joint.unwrap_or(DEFAULT_JOINT_COLUMN);
        let key = match joint_column(table, base)? {
            Some(c) => Some(c),
            None if joint.is_some() => {
                return Err(Error::input(
                    Location::file(table.name()).at_line(1).at_field(base),
                    format!(
                        "no joint column '{base}_<unit>' (an angle or a length unit); columns are: {}",
                        table.headers().join(",")
                    ),
                ));
            }
            None => table.quantity("t", Quantity::Time)?,
        };
        let parts = ["qw", "qx", "qy", "qz"].map(|c| table.find(c));
        let quaternion = match parts {
            [Some(w), Some(x), Some(y), Some(z)] => Some([w, x, y, z].map(|index| Column {
                index,
                header: table.headers()[index].clone(),
                unit: None,
            })),
            [None, None, None, None] => None,
            _ => {
                let missing: Vec<&str> = ["qw", "qx", "qy", "qz"]
                    .into_iter()
                    .zip(parts)
                    .filter(|(_, p)| p.is_none())
                    .map(|(c, _)| c)
                    .collect();
                return Err(Error::input(
                    Location::file(table.name()).at_line(1),
                    format!(
                        "an orientation needs all of qw, qx, qy, qz: missing {}",
                        missing.join(", ")
                    ),
                ));
            }
        };
        Ok(SweepColumns {
            xyz,
            key,
            quaternion,
            status: table.find("status"),
            fields: table.headers().len(),
        })
    }

    fn quantity(&self) -> Option<Quantity> {
        self.key.as_ref().and_then(|c| c.unit).map(|u| u.quantity)
    }
}

/// A unit quaternion from a table's `qw,qx,qy,qz`, or an error naming the line.
fn rotation(q: [f64; 4], name: &str, line: u64) -> Result<UnitQuaternion<f64>> {
    let quat = Quaternion::new(q[0], q[1], q[2], q[3]);
    let norm = quat.norm();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE || !norm.is_finite() {
        return Err(Error::input(
            Location::file(name).at_line(line).at_field("qw"),
            format!(
                "qw,qx,qy,qz has norm {norm:.6}, expected a unit quaternion (within {QUATERNION_NORM_TOLERANCE})"
            ),
        ));
    }
    Ok(UnitQuaternion::from_quaternion(quat))
}

/// Reads a sweep table (`-` or `None` = stdin): `x_<unit>,y_<unit>,z_<unit>`; the joint value
/// column `<joint>_<angle or length unit>` (`joint` given: it must exist; `None`: `q_<unit>`
/// if present, else `t_<time unit>` if present); and, when present, the orientation
/// `qw,qx,qy,qz` and a `status` column whose `lost` rows are skipped and counted.
/// Plain numeric files are parsed in parallel; anything else (quotes, comments, CR line ends,
/// a bad cell, a status word) goes through the streaming reader, whose errors name the line
/// and column.
pub fn read_sweep(
    path: Option<&str>,
    joint: Option<&str>,
    bar: &indicatif::ProgressBar,
) -> Result<SweepTable> {
    use std::io::Read;
    let name = display_name(path, "<stdin>");
    let mut bytes = Vec::new();
    open_input(path)?
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(name.clone(), e))?;
    let header_end = bytes
        .iter()
        .position(|&b| b == b'\n')
        .unwrap_or(bytes.len());
    let header = TableReader::from_reader(
        name.clone(),
        Box::new(std::io::Cursor::new(bytes[..header_end].to_vec())),
    )?;
    let cols = SweepColumns::bind(&header, joint)?;
    let plain = !bytes[..header_end].contains(&b'"');
    if plain {
        if let Some(t) = parse_plain(&bytes[(header_end + 1).min(bytes.len())..], &cols) {
            bar.set_position(t.points.len() as u64);
            return finish(t, &name);
        }
    }
    let mut table = TableReader::from_reader(name.clone(), Box::new(std::io::Cursor::new(bytes)))?;
    let cols = SweepColumns::bind(&table, joint)?;
    let mut out = SweepTable {
        values_header: cols.key.as_ref().map(|c| c.header.clone()),
        values_quantity: cols.quantity(),
        ..Default::default()
    };
    let mut values = Vec::new();
    let mut rotations = Vec::new();
    while table.next_record()? {
        if let Some(s) = cols.status {
            if table.text(s)?.trim() == "lost" {
                out.lost += 1;
                continue;
            }
        }
        let [x, y, z] = &cols.xyz;
        out.points.push(Vector3::new(
            table.value(x)?,
            table.value(y)?,
            table.value(z)?,
        ));
        if let Some(k) = &cols.key {
            values.push(table.value(k)?);
        }
        if let Some(q) = &cols.quaternion {
            let mut v = [0.0; 4];
            for (v, c) in v.iter_mut().zip(q) {
                *v = table.value(c)?;
            }
            rotations.push(rotation(v, &name, table.line())?);
        }
        out.lines.push(table.line());
        if out.points.len() % 65536 == 0 {
            bar.set_position(out.points.len() as u64);
        }
    }
    out.values = cols.key.map(|_| values);
    out.rotations = cols.quaternion.map(|_| rotations);
    finish(out, &name)
}

/// Checks what every sweep table needs: at least one measured row.
fn finish(t: SweepTable, name: &str) -> Result<SweepTable> {
    if t.points.is_empty() {
        let lost = if t.lost > 0 {
            format!(" ({} rows lost)", t.lost)
        } else {
            String::new()
        };
        return Err(Error::input(
            Location::file(name),
            format!("no measured rows{lost}"),
        ));
    }
    Ok(t)
}

/// Values per row of the parallel parser: x, y, z, the key, qw, qx, qy, qz.
type PlainRow = [f64; 8];

/// Parses the rows of a plain numeric CSV in parallel chunks; `None` on anything unexpected
/// (quotes, comments, CR, a short row, a bad cell, a status word: the streaming reader then
/// reads or reports it).
fn parse_plain(body: &[u8], cols: &SweepColumns) -> Option<SweepTable> {
    let chunks = (body.len() / (1 << 18) + 1).min(256);
    let mut bounds = vec![0usize];
    for k in 1..chunks {
        let mut p = (body.len() * k / chunks).max(*bounds.last().unwrap_or(&0));
        while p < body.len() && body[p] != b'\n' {
            p += 1;
        }
        bounds.push((p + 1).min(body.len()));
    }
    bounds.push(body.len());
    // (field index, slot, unit factor)
    let mut wanted: Vec<(usize, usize, f64)> = cols
        .xyz
        .iter()
        .enumerate()
        .map(|(k, c)| (c.index, k, c.unit.map_or(1.0, |u| u.to_si)))
        .collect();
    if let Some(c) = &cols.key {
        wanted.push((c.index, 3, c.unit.map_or(1.0, |u| u.to_si)));
    }
    if let Some(q) = &cols.quaternion {
        wanted.extend(q.iter().enumerate().map(|(k, c)| (c.index, 4 + k, 1.0)));
    }
    if let Some(s) = cols.status {
        // Any status word sends the table to the streaming reader.
        wanted.push((s, 8, 1.0));
    }
    let parts: Option<Vec<Vec<PlainRow>>> = bounds
        .windows(2)
        .collect::<Vec<_>>()
        .par_iter()
        .map(|w| parse_chunk(&body[w[0]..w[1]], &wanted, cols.fields))
        .collect();
    let parts = parts?;
    let rows = || parts.iter().flatten();
    let n = parts.iter().map(Vec::len).sum::<usize>() as u64;
    let rotations = match cols.quaternion {
        Some(_) => {
            let r: Option<Vec<_>> = rows()
                .map(|v| {
                    let q = Quaternion::new(v[4], v[5], v[6], v[7]);
                    ((q.norm() - 1.0).abs() <= QUATERNION_NORM_TOLERANCE)
                        .then(|| UnitQuaternion::from_quaternion(q))
                })
                .collect();
            Some(r?)
        }
        None => None,
    };
    Some(SweepTable {
        points: rows().map(|v| Vector3::new(v[0], v[1], v[2])).collect(),
        values: cols.key.as_ref().map(|_| rows().map(|v| v[3]).collect()),
        values_header: cols.key.as_ref().map(|c| c.header.clone()),
        values_quantity: cols.quantity(),
        rotations,
        lost: 0,
        lines: (0..n).map(|k| k + 2).collect(),
    })
}

/// One chunk of whole lines: the wanted fields (field index, slot, unit factor) of each row.
fn parse_chunk(
    chunk: &[u8],
    wanted: &[(usize, usize, f64)],
    fields: usize,
) -> Option<Vec<PlainRow>> {
    let mut out = Vec::with_capacity(chunk.len() / 32);
    let (mut start, mut field) = (0usize, 0usize);
    let mut row = [0.0; 8];
    // A last line without its newline ends at the end of the chunk.
    let end: &[u8] = if chunk.last().is_some_and(|&b| b != b'\n') {
        b"\n"
    } else {
        b""
    };
    for (i, &b) in chunk.iter().chain(end).enumerate() {
        match b {
            b',' | b'\n' => {
                if let Some(&(_, slot, scale)) = wanted.iter().find(|w| w.0 == field) {
                    if slot >= row.len() {
                        return None;
                    }
                    let text = std::str::from_utf8(&chunk[start..i]).ok()?;
                    row[slot] = crate::io::parse_number(text.trim())? * scale;
                }
                start = i + 1;
                field += 1;
                if b == b'\n' {
                    if field != fields {
                        return None;
                    }
                    out.push(row);
                    field = 0;
                }
            }
            b'"' | b'#' | b'\r' => return None,
            _ => {}
        }
    }
    Some(out)
}
