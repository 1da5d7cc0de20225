//! Tables read whole into memory for drawing: the requested numeric columns in SI, and an
//! optional text column (e.g. `leg`) as categories.

use crate::error::{Error, Location, Result};
use crate::io::{Column, TableReader};
use crate::units::Quantity;

/// A table's selected columns, read to the end.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// File name, for messages.
    pub name: String,
    /// Number of data rows (at least 1).
    pub rows: usize,
    /// One vector per requested column, in SI units.
    pub values: Vec<Vec<f64>>,
    /// The distinct values of the category column in order of first appearance.
    pub categories: Vec<String>,
    /// Per row, the index into `categories` (empty without a category column).
    pub category: Vec<u32>,
}

/// Reads every remaining row of `table`: the numeric `columns` (converted to SI) and, when
/// given, the text column `category`. An empty table is an error naming the file.
pub fn load(
    table: &mut TableReader,
    columns: &[Column],
    category: Option<usize>,
) -> Result<Loaded> {
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); columns.len()];
    let mut categories: Vec<String> = Vec::new();
    let mut index = Vec::new();
    while table.next_record()? {
        for (c, v) in columns.iter().zip(values.iter_mut()) {
            v.push(table.value(c)?);
        }
        if let Some(i) = category {
            let text = table.text(i)?;
            let k = match categories.iter().position(|c| c == text) {
                Some(k) => k,
                None => {
                    categories.push(text.to_string());
                    categories.len() - 1
                }
            };
            index.push(k as u32);
        }
    }
    let rows = table.line().saturating_sub(1) as usize;
    let rows = values.first().map_or(rows, Vec::len).max(index.len());
    if rows == 0 {
        return Err(empty(table.name()));
    }
    Ok(Loaded {
        name: table.name().to_string(),
        rows,
        values,
        categories,
        category: index,
    })
}

/// The error for a table without data rows.
pub fn empty(name: &str) -> Error {
    Error::input(
        Location::file(name).at_line(2),
        "the table has no data rows",
    )
}

/// The length columns `<prefix>x`, `<prefix>y`, `<prefix>z` (any length unit).
pub fn xyz(table: &TableReader, prefix: &str) -> Result<[Column; 3]> {
    Ok([
        table.require_quantity(&format!("{prefix}x"), Quantity::Length)?,
        table.require_quantity(&format!("{prefix}y"), Quantity::Length)?,
        table.require_quantity(&format!("{prefix}z"), Quantity::Length)?,
    ])
}

/// The time column `t` (any time unit), if the table has one.
pub fn time(table: &TableReader) -> Result<Option<Column>> {
    table.quantity("t", Quantity::Time)
}

/// The prefixes `P` of the pose columns `P.x_<unit>` of a table, in column order
/// (`leg1.`, `leg2.` for an `fk` table; frame columns `leg1.f0.` are skipped unless `frames`).
pub fn pose_prefixes(table: &TableReader, frames: bool) -> Vec<String> {
    table
        .headers()
        .iter()
        .filter_map(|h| {
            let (base, unit) = crate::units::split(h)?;
            let prefix = base.strip_suffix('x')?;
            let is_frame = prefix
                .trim_end_matches('.')
                .rsplit('.')
                .next()
                .is_some_and(|last| last.starts_with('f') && last[1..].parse::<u32>().is_ok());
            (unit.quantity == Quantity::Length && prefix.ends_with('.') && is_frame == frames)
                .then(|| prefix.to_string())
        })
        .collect()
}

/// Reads a JSON document whose `format` must be `format`; that is checked first, so a
/// document of another kind is named as such rather than by its first missing key.
pub fn read_document<T: serde::de::DeserializeOwned>(path: &str, format: &str) -> Result<T> {
    #[derive(serde::Deserialize)]
    struct Kind {
        format: Option<String>,
    }
    let mut text = String::new();
    std::io::Read::read_to_string(&mut crate::io::open_input(Some(path))?, &mut text)
        .map_err(|e| Error::io(path, e))?;
    let kind: Kind = crate::io::parse_json(path, &text)?;
    if kind.format.as_deref() != Some(format) {
        return Err(Error::input(
            Location::file(path).at_field("format"),
            format!(
                "expected \"{format}\", found {}",
                kind.format
                    .map_or("none".to_string(), |f| format!("\"{f}\""))
            ),
        ));
    }
    crate::io::parse_json(path, &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reader(text: &str) -> TableReader {
        TableReader::from_reader(
            "t.csv".into(),
            Box::new(std::io::Cursor::new(text.to_string())),
        )
        .unwrap()
    }

    #[test]
    fn loads_values_in_si_and_categories() {
        let mut t = reader("leg,x_mm,y_m,z_m\nleg1,1000,2,3\nleg2,0,0,0\nleg1,5,5,5\n");
        let cols = xyz(&t, "").unwrap();
        let leg = t.find("leg");
        let l = load(&mut t, &cols, leg).unwrap();
        assert_eq!(l.rows, 3);
        assert_eq!(l.values[0], vec![1.0, 0.0, 0.005]);
        assert_eq!(l.categories, vec!["leg1", "leg2"]);
        assert_eq!(l.category, vec![0, 1, 0]);
    }

    #[test]
    fn empty_table_is_an_error() {
        let mut t = reader("x_m,y_m,z_m\n");
        let cols = xyz(&t, "").unwrap();
        let e = load(&mut t, &cols, None).unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
    }

    #[test]
    fn finds_pose_prefixes() {
        let t = reader("t_s,leg1.f0.x_m,leg1.f0.y_m,leg1.x_m,leg1.y_m,leg2.x_m\n");
        assert_eq!(pose_prefixes(&t, false), vec!["leg1.", "leg2."]);
        assert_eq!(pose_prefixes(&t, true), vec!["leg1.f0."]);
    }
}
