//! Robot poses from `fk --frames all`: per leg the chain of DH frame origins to the wheel
//! contact, the trunk rectangle through the legs' frame-0 origins; several configurations
//! (rows, files: the U-side and V-side reconfigurations of Fig. 3) overlaid.

use super::data::{self, Loaded};
use super::scene::{Mark, P3, Projection, Scene};
use super::{Backend, DrawResult, Figure, Format, series_color};
use crate::error::{Error, Location, Result};
use crate::io::TableReader;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One configuration of the robot: per leg the frame origins f0..fn, then the wheel contact.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// Legend label.
    pub label: String,
    /// Leg names.
    pub names: Vec<String>,
    /// Per leg, the chain of points (m, trunk frame).
    pub legs: Vec<Vec<P3>>,
}

/// A picture of one or more robot configurations.
#[derive(Debug, Clone)]
pub struct Pose {
    /// Title.
    pub title: String,
    /// The configurations, each in its own colour.
    pub configurations: Vec<Configuration>,
    /// View.
    pub projection: Projection,
}

/// Most rows drawn from one file when no rows are chosen: more are sampled evenly.
pub const DEFAULT_ROWS: usize = 5;

/// Reads the configurations of an `fk --frames all` table: the rows `rows` (0-based data
/// rows), or up to [`DEFAULT_ROWS`] evenly spaced rows. Each is labelled `label`, followed by
/// its `t_s`/`frame` value when several rows are drawn.
pub fn read_configurations(
    path: &str,
    label: &str,
    rows: Option<&[usize]>,
) -> Result<Vec<Configuration>> {
    let mut table = TableReader::open(Some(path))?;
    let legs = data::pose_prefixes(&table, false);
    if legs.is_empty() {
        return Err(Error::input(
            Location::file(path).at_line(1),
            "no wheel-contact columns '<leg>.x_m' (expected the output of 'fk --frames all')",
        ));
    }
    let mut columns = Vec::new();
    let mut chain_len = Vec::new();
    for leg in &legs {
        let mut f = 0;
        while table
            .quantity(&format!("{leg}f{f}.x"), crate::units::Quantity::Length)?
            .is_some()
        {
            columns.extend(data::xyz(&table, &format!("{leg}f{f}."))?);
            f += 1;
        }
        if f == 0 {
            return Err(Error::input(
                Location::file(path)
                    .at_line(1)
                    .at_field(format!("{leg}f0.x_m")),
                "missing frame columns: write the table with 'fk --frames all'",
            ));
        }
        columns.extend(data::xyz(&table, leg)?);
        chain_len.push(f + 1);
    }
    let key = ["t_s", "frame"]
        .into_iter()
        .find_map(|k| table.find(k).map(|i| (i, k)));
    if let Some((i, k)) = key {
        columns.push(crate::io::Column {
            index: i,
            header: k.to_string(),
            unit: None,
        });
    }
    let loaded = data::load(&mut table, &columns, None)?;
    let chosen: Vec<usize> = match rows {
        Some(r) => {
            if let Some(&bad) = r.iter().find(|&&i| i >= loaded.rows) {
                return Err(Error::input(
                    Location::file(path),
                    format!(
                        "row {} asked for, the table has {} data rows (1..{})",
                        bad + 1,
                        loaded.rows,
                        loaded.rows
                    ),
                ));
            }
            r.to_vec()
        }
        None => sample_rows(loaded.rows, DEFAULT_ROWS),
    };
    Ok(chosen
        .iter()
        .map(|&r| {
            let mut c = configuration(
                &loaded,
                r,
                &chain_len,
                label,
                key.map(|k| k.1),
                chosen.len() > 1,
            );
            c.names = legs
                .iter()
                .map(|l| l.trim_end_matches('.').to_string())
                .collect();
            c
        })
        .collect())
}

fn configuration(
    t: &Loaded,
    row: usize,
    chain_len: &[usize],
    label: &str,
    key: Option<&str>,
    numbered: bool,
) -> Configuration {
    let mut col = 0;
    let legs = chain_len
        .iter()
        .map(|&n| {
            (0..n)
                .map(|_| {
                    let p = [0, 1, 2].map(|k| t.values[col + k][row]);
                    col += 3;
                    p
                })
                .collect()
        })
        .collect();
    let label = match (numbered, key) {
        (false, _) => label.to_string(),
        (true, Some(k)) => format!("{label} {k} {}", t.values[col][row]),
        (true, None) => format!("{label} row {}", row + 1),
    };
    Configuration {
        label,
        names: Vec::new(),
        legs,
    }
}

/// Up to `most` evenly spaced row indices out of `n` (all when `n <= most`), first and last
/// included.
pub fn sample_rows(n: usize, most: usize) -> Vec<usize> {
    if n <= most {
        return (0..n).collect();
    }
    (0..most).map(|k| k * (n - 1) / (most - 1)).collect()
}

impl Figure for Pose {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult {
        let mut marks = Vec::new();
        for (k, c) in self.configurations.iter().enumerate() {
            let color = series_color(k);
            let mut trunk: Vec<P3> = c.legs.iter().filter_map(|l| l.first().copied()).collect();
            if let Some(&first) = trunk.first() {
                trunk.push(first);
            }
            marks.push(Mark::Line {
                points: trunk,
                color,
                width: 3,
                dashed: false,
                label: Some(c.label.clone()),
            });
            for leg in &c.legs {
                marks.push(Mark::Line {
                    points: leg.clone(),
                    color,
                    width: 2,
                    dashed: false,
                    label: None,
                });
                let joints = leg.len().saturating_sub(1);
                marks.push(Mark::Dots {
                    points: leg[..joints].to_vec(),
                    color,
                    radius: 3,
                    label: None,
                });
                marks.push(Mark::Dots {
                    points: leg[joints..].to_vec(),
                    color: BLACK,
                    radius: 5,
                    label: None,
                });
            }
        }
        if let Some(c) = self.configurations.first() {
            for (name, leg) in c.names.iter().zip(&c.legs) {
                if let Some(&p) = leg.first() {
                    marks.push(Mark::Text {
                        at: p,
                        text: name.clone(),
                        color: RGBColor(60, 60, 60),
                    });
                }
            }
        }
        Scene {
            title: self.title.clone(),
            marks,
        }
        .draw(root, self.projection, format)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_rows_evenly() {
        assert_eq!(sample_rows(3, 5), vec![0, 1, 2]);
        assert_eq!(sample_rows(101, 5), vec![0, 25, 50, 75, 100]);
    }
}
