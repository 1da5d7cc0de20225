//! Sweep tables: the points of a one-joint sweep, their joint values (or times) and, for pose
//! tables such as `track poses` writes, the orientation of every sample.

use crate::error::{Error, Location, Result};
use crate::io::{Column, TableReader, canonical_quaternion, display_name, open_input};
use crate::units::{self, Quantity};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rayon::prelude::*;

mod duplicates;
mod write;

pub use write::{SweepRows, write_sweep};

/// The default base name of the joint value column.
pub const DEFAULT_JOINT_COLUMN: &str = "q";
/// How far from 1 the norm of a quaternion in a pose table may be.
const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;
/// How far from the identity R^T R of a rotation matrix in a sweep table may be (its largest
/// entry).
const MATRIX_TOLERANCE: f64 = 1e-3;
/// The columns of an orientation as a unit quaternion.
const QUATERNION_COLUMNS: [&str; 4] = ["qw", "qx", "qy", "qz"];
/// The columns of an orientation as a rotation matrix, row by row.
const MATRIX_COLUMNS: [&str; 9] = [
    "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33",
];
/// The orientation columns a sweep table may have, as messages name them.
const ORIENTATION_COLUMNS: &str = "qw,qx,qy,qz (a unit quaternion) or r11,r12,r13,r21,r22,r23,r31,r32,r33 (a rotation matrix, row by row)";
/// Column names (lower case, without a unit) that look like an orientation given in a form the
/// reader does not take: angles, rotation vectors, quaternion or matrix parts under other names.
const ORIENTATION_LIKE: [&str; 35] = [
    "roll",
    "pitch",
    "yaw",
    "heading",
    "rx",
    "ry",
    "rz",
    "rotx",
    "roty",
    "rotz",
    "rot_x",
    "rot_y",
    "rot_z",
    "rvec_x",
    "rvec_y",
    "rvec_z",
    "rotvec_x",
    "rotvec_y",
    "rotvec_z",
    "quat_w",
    "quat_x",
    "quat_y",
    "quat_z",
    "qw",
    "qx",
    "qy",
    "qz",
    "ow",
    "ox",
    "oy",
    "oz",
    "orientation.w",
    "orientation.x",
    "orientation.y",
    "orientation.z",
];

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
    /// Orientation of every sample (`qw,qx,qy,qz` or `r11..r33` columns), when the table has
    /// them.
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
    orientation: Option<Orientation>,
    status: Option<usize>,
    fields: usize,
}

/// How a sweep table gives its orientations.
#[derive(Clone, Copy, PartialEq, Eq)]
enum OrientationForm {
    /// `qw,qx,qy,qz`.
    Quaternion,
    /// `r11..r33`, row by row.
    Matrix,
}

/// The orientation columns of a sweep table.
struct Orientation {
    form: OrientationForm,
    columns: Vec<Column>,
}

impl Orientation {
    /// The rotation of one sample from its orientation cells (in column order), or what is
    /// wrong with them.
    fn rotation(&self, v: &[f64]) -> std::result::Result<UnitQuaternion<f64>, String> {
        match self.form {
            OrientationForm::Quaternion => quaternion_rotation(v),
            OrientationForm::Matrix => matrix_rotation(v),
        }
    }

    /// [`Orientation::rotation`] as an error naming the line and the first column.
    fn rotation_at(&self, v: &[f64], name: &str, line: u64) -> Result<UnitQuaternion<f64>> {
        self.rotation(v).map_err(|m| {
            Error::input(
                Location::file(name)
                    .at_line(line)
                    .at_field(self.columns[0].header.clone()),
                m,
            )
        })
    }
}

/// The columns `names` when the table has all of them, `None` when it has none; some of them
/// is an error naming the missing ones.
fn column_group(table: &TableReader, names: &[&str], what: &str) -> Result<Option<Vec<Column>>> {
    let found: Vec<Option<usize>> = names.iter().map(|c| table.find(c)).collect();
    if found.iter().all(Option::is_none) {
        return Ok(None);
    }
    let missing: Vec<&str> = names
        .iter()
        .zip(&found)
        .filter(|(_, f)| f.is_none())
        .map(|(c, _)| *c)
        .collect();
    if !missing.is_empty() {
        let present = names.iter().zip(&found).find(|(_, f)| f.is_some());
        let mut loc = Location::file(table.name()).at_line(1);
        if let Some((c, _)) = present {
            loc = loc.at_field(*c);
        }
        return Err(Error::input(
            loc,
            format!(
                "{what} needs all of {}: missing {}; the orientation columns are {ORIENTATION_COLUMNS}",
                names.join(", "),
                missing.join(", ")
            ),
        ));
    }
    Ok(Some(
        found
            .into_iter()
            .flatten()
            .map(|index| Column {
                index,
                header: table.headers()[index].clone(),
                unit: None,
            })
            .collect(),
    ))
}

/// The orientation columns of a sweep table, if any: a quaternion or a rotation matrix, not
/// both; any other column that looks like an orientation is refused rather than ignored.
fn orientation_columns(table: &TableReader) -> Result<Option<Orientation>> {
    let quaternion = column_group(table, &QUATERNION_COLUMNS, "an orientation quaternion")?;
    let matrix = column_group(table, &MATRIX_COLUMNS, "an orientation matrix")?;
    let orientation = match (quaternion, matrix) {
        (Some(_), Some(_)) => {
            return Err(Error::input(
                Location::file(table.name()).at_line(1),
                "the orientation is given both as qw,qx,qy,qz and as r11..r33: keep one",
            ));
        }
        (Some(columns), None) => Some(Orientation {
            form: OrientationForm::Quaternion,
            columns,
        }),
        (None, Some(columns)) => Some(Orientation {
            form: OrientationForm::Matrix,
            columns,
        }),
        (None, None) => None,
    };
    let taken = |h: &str| {
        orientation
            .as_ref()
            .is_some_and(|o| o.columns.iter().any(|c| c.header == h))
    };
    for h in table.headers() {
        let base = units::split(h).map_or(h.as_str(), |(b, _)| b);
        let base = base.to_ascii_lowercase();
        let looks =
            ORIENTATION_LIKE.contains(&base.as_str()) || MATRIX_COLUMNS.contains(&base.as_str());
        if looks && !taken(h) {
            return Err(Error::input(
                Location::file(table.name()).at_line(1).at_field(h.clone()),
                format!(
                    "looks like an orientation column, which a sweep table gives as {ORIENTATION_COLUMNS}: convert it, or drop the column"
                ),
            ));
        }
    }
    Ok(orientation)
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
        Ok(SweepColumns {
            xyz,
            key,
            orientation: orientation_columns(table)?,
            status: table.find("status"),
            fields: table.headers().len(),
        })
    }

    fn quantity(&self) -> Option<Quantity> {
        self.key.as_ref().and_then(|c| c.unit).map(|u| u.quantity)
    }
}

/// A unit quaternion from a table's `qw,qx,qy,qz` (normalised), or what is wrong with it.
fn quaternion_rotation(q: &[f64]) -> std::result::Result<UnitQuaternion<f64>, String> {
    let quat = Quaternion::new(q[0], q[1], q[2], q[3]);
    let norm = quat.norm();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE || !norm.is_finite() {
        return Err(format!(
            "qw,qx,qy,qz has norm {norm:.6}, expected a unit quaternion (within {QUATERNION_NORM_TOLERANCE})"
        ));
    }
    Ok(UnitQuaternion::from_quaternion(quat))
}

/// The rotation of a table's `r11..r33` (row by row), or what is wrong with them: R^T R must be
/// the identity within [`MATRIX_TOLERANCE`] and the determinant +1. The rotation taken is the
/// nearest one to the matrix (Frobenius norm), as a quaternion with w >= 0.
fn matrix_rotation(m: &[f64]) -> std::result::Result<UnitQuaternion<f64>, String> {
    let r = Matrix3::from_row_slice(m);
    if !r.iter().all(|v| v.is_finite()) {
        return Err("r11..r33 has a cell that is not a finite number".into());
    }
    let off = (r.transpose() * r - Matrix3::identity()).amax();
    if off > MATRIX_TOLERANCE {
        return Err(format!(
            "r11..r33 is not a rotation: R^T R differs from the identity by {off:.2e} (at most {MATRIX_TOLERANCE})"
        ));
    }
    let det = r.determinant();
    if det < 0.0 {
        return Err(format!(
            "r11..r33 has determinant {det:.6}: a reflection, not a rotation"
        ));
    }
    let nearest = crate::rotation::nearest(&r);
    let [w, x, y, z] = canonical_quaternion(&UnitQuaternion::from_rotation_matrix(&nearest));
    Ok(UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z)))
}

/// Reads a sweep table (`-` or `None` = stdin): `x_<unit>,y_<unit>,z_<unit>`; the joint value
/// column `<joint>_<angle or length unit>` (`joint` given: it must exist; `None`: `q_<unit>`
/// if present, else `t_<time unit>` if present); and, when present, the orientation
/// (`qw,qx,qy,qz` or `r11..r33`) and a `status` column whose `lost` rows are skipped and
/// counted. Other columns that look like an orientation are refused. Rows that repeat
/// another are read as they are (see [`SweepTable::read`]).
/// Plain numeric files are parsed in parallel; anything else (quotes, comments, CR line ends,
/// a bad cell, a status word) goes through the streaming reader, whose errors name the line
/// and column.
pub fn read_sweep(
    path: Option<&str>,
    joint: Option<&str>,
    bar: &indicatif::ProgressBar,
) -> Result<SweepTable> {
    SweepTable::read(path, joint, bar, true)
}

impl SweepTable {
    /// [`read_sweep`], refusing (unless `allow_duplicates`) a table in which a measured row
    /// repeats an earlier one in every cell, as a log appended to itself does: the error names
    /// the first such row, the row it repeats and how many rows repeat an earlier one.
    pub fn read(
        path: Option<&str>,
        joint: Option<&str>,
        bar: &indicatif::ProgressBar,
        allow_duplicates: bool,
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
            let body = &bytes[(header_end + 1).min(bytes.len())..];
            if let Some((t, rows)) = parse_plain(body, &cols, !allow_duplicates) {
                bar.set_position(t.points.len() as u64);
                if let Some((starts, hashes)) = rows {
                    let same = |i: usize, j: usize| {
                        duplicates::plain_cells(body, starts[i])
                            .eq(duplicates::plain_cells(body, starts[j]))
                    };
                    refuse_repeats(duplicates::find(&hashes, same), &t, &name)?;
                }
                return finish(t, &name);
            }
        }
        let mut table =
            TableReader::from_reader(name.clone(), Box::new(std::io::Cursor::new(bytes)))?;
        let cols = SweepColumns::bind(&table, joint)?;
        let mut out = SweepTable {
            values_header: cols.key.as_ref().map(|c| c.header.clone()),
            values_quantity: cols.quantity(),
            ..Default::default()
        };
        let mut values = Vec::new();
        let mut rotations = Vec::new();
        let mut cells = [0.0; 9];
        // With the duplicate check: each measured row's cells one after the other (each after
        // its length) from `starts[k]` in `arena`, and their hash.
        let (mut hashes, mut starts, mut arena) = (Vec::new(), Vec::new(), Vec::new());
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
            if let Some(o) = &cols.orientation {
                let v = &mut cells[..o.columns.len()];
                for (v, c) in v.iter_mut().zip(&o.columns) {
                    *v = table.value(c)?;
                }
                rotations.push(o.rotation_at(v, &name, table.line())?);
            }
            out.lines.push(table.line());
            if !allow_duplicates {
                let start = arena.len();
                duplicates::push_cells(&mut arena, table.cells());
                hashes.push(duplicates::hash_bytes(&arena[start..]));
                starts.push(start);
            }
            if out.points.len() % 65536 == 0 {
                bar.set_position(out.points.len() as u64);
            }
        }
        out.values = cols.key.map(|_| values);
        out.rotations = cols.orientation.map(|_| rotations);
        if !allow_duplicates {
            starts.push(arena.len());
            let row = |k: usize| &arena[starts[k]..starts[k + 1]];
            let repeats = duplicates::find(&hashes, |i, j| row(i) == row(j));
            refuse_repeats(repeats, &out, &name)?;
        }
        finish(out, &name)
    }
}

/// The error for rows that repeat earlier rows, naming their input lines.
fn refuse_repeats(repeats: Option<duplicates::Repeats>, t: &SweepTable, name: &str) -> Result<()> {
    let Some(r) = repeats else {
        return Ok(());
    };
    let rows = if r.count == 1 {
        "1 row repeats".to_string()
    } else {
        format!("{} rows repeat", r.count)
    };
    Err(Error::input(
        Location::file(name).at_line(t.lines[r.row]),
        format!(
            "the row repeats line {} in every column; {rows} an earlier row (the same log twice?), which would shrink the fit's sigmas: remove them, or give --allow-duplicates to fit them as they are",
            t.lines[r.of]
        ),
    ))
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

/// Values per row of the parallel parser: x, y, z, the key, the orientation (qw, qx, qy, qz
/// or r11..r33).
type PlainRow = [f64; 13];

/// Where the parallel parser splits a body: line starts, about 256 kB apart.
fn chunk_bounds(body: &[u8]) -> Vec<usize> {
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
    bounds
}

/// The start of every row in a plain body and the hash of its line ([`duplicates::line_hash`]).
type RowHashes = (Vec<usize>, Vec<u64>);

/// Parses the rows of a plain numeric CSV in parallel chunks, with `hash` each row's start
/// and hash too; `None` on anything unexpected (quotes, comments, CR, a short row, a bad
/// cell, a status word: the streaming reader then reads or reports it).
fn parse_plain(
    body: &[u8],
    cols: &SweepColumns,
    hash: bool,
) -> Option<(SweepTable, Option<RowHashes>)> {
    let bounds = chunk_bounds(body);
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
    if let Some(o) = &cols.orientation {
        wanted.extend(
            o.columns
                .iter()
                .enumerate()
                .map(|(k, c)| (c.index, 4 + k, 1.0)),
        );
    }
    if let Some(s) = cols.status {
        // Any status word sends the table to the streaming reader.
        wanted.push((s, PlainRow::default().len(), 1.0));
    }
    let parts: Option<Vec<ChunkRows>> = bounds
        .windows(2)
        .collect::<Vec<_>>()
        .par_iter()
        .map(|w| parse_chunk(&body[w[0]..w[1]], &wanted, cols.fields, hash))
        .collect();
    let parts = parts?;
    let rows = || parts.iter().flat_map(|p| &p.rows);
    let n = parts.iter().map(|p| p.rows.len()).sum::<usize>() as u64;
    let hashes = hash.then(|| {
        let mut starts = Vec::with_capacity(n as usize);
        let mut hashes = Vec::with_capacity(n as usize);
        for (p, w) in parts.iter().zip(bounds.windows(2)) {
            starts.extend(p.starts.iter().map(|&s| w[0] + s));
            hashes.extend_from_slice(&p.hashes);
        }
        (starts, hashes)
    });
    let rotations = match &cols.orientation {
        // a bad orientation: the streaming reader names its line
        Some(o) => Some(
            rows()
                .map(|v| o.rotation(&v[4..4 + o.columns.len()]).ok())
                .collect::<Option<Vec<_>>>()?,
        ),
        None => None,
    };
    let table = SweepTable {
        points: rows().map(|v| Vector3::new(v[0], v[1], v[2])).collect(),
        values: cols.key.as_ref().map(|_| rows().map(|v| v[3]).collect()),
        values_header: cols.key.as_ref().map(|c| c.header.clone()),
        values_quantity: cols.quantity(),
        rotations,
        lost: 0,
        lines: (0..n).map(|k| k + 2).collect(),
    };
    Some((table, hashes))
}

/// The rows of one chunk, and (when asked) where each starts in the chunk and its hash.
struct ChunkRows {
    rows: Vec<PlainRow>,
    starts: Vec<usize>,
    hashes: Vec<u64>,
}

/// One chunk of whole lines: the wanted fields (field index, slot, unit factor) of each row,
/// with `hash` each row's start and hash.
fn parse_chunk(
    chunk: &[u8],
    wanted: &[(usize, usize, f64)],
    fields: usize,
    hash: bool,
) -> Option<ChunkRows> {
    let mut out = Vec::with_capacity(chunk.len() / 32);
    let (mut starts, mut hashes) = (Vec::new(), Vec::new());
    // where the current line starts, and whether it has a blank
    let (mut line_start, mut blank) = (0usize, false);
    let (mut start, mut field) = (0usize, 0usize);
    let mut row: PlainRow = [0.0; 13];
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
                    if hash {
                        let line = &chunk[line_start..i.min(chunk.len())];
                        starts.push(line_start);
                        hashes.push(duplicates::line_hash(line, blank));
                    }
                    line_start = i + 1;
                    blank = false;
                }
            }
            b'"' | b'#' | b'\r' => return None,
            b' ' | b'\t' | b'\x0c' => blank = true,
            _ => {}
        }
    }
    Some(ChunkRows {
        rows: out,
        starts,
        hashes,
    })
}
