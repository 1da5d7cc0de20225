//! Identified vs nominal wheel positions along one trajectory (Fig. 15): the two `fk` tables'
//! paths side by side, and the x, y, z differences (identified - nominal) against time.

use super::axes;
use super::data;
use super::scene::{Mark, Projection, Scene};
use super::trajectory::{Panel, Series, TimePanels};
use super::{Backend, DrawResult, Figure, Format, series_color};
use crate::error::{Error, Location, Result};
use crate::io::TableReader;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The comparison picture.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Title.
    pub title: String,
    /// Leg names.
    pub legs: Vec<String>,
    /// Per leg, the nominal and identified paths (m).
    pub paths: Vec<[Vec<[f64; 3]>; 2]>,
    /// The differences (mm) against time.
    pub differences: TimePanels,
    /// View of the paths.
    pub projection: Projection,
}

/// Leg names, times, and per leg the wheel positions of an `fk` table.
type Paths = (Vec<String>, Vec<f64>, Vec<Vec<[f64; 3]>>);

fn read_paths(path: &str) -> Result<Paths> {
    let mut table = TableReader::open(Some(path))?;
    let legs = data::pose_prefixes(&table, false);
    if legs.is_empty() {
        return Err(Error::input(
            Location::file(path).at_line(1),
            "no wheel positions '<leg>.x_m' (expected an 'fk' pose table)",
        ));
    }
    let time = data::time(&table)?.ok_or_else(|| {
        Error::input(
            Location::file(path).at_line(1).at_field("t_s"),
            "missing time column 't_<unit>'",
        )
    })?;
    let mut columns = vec![time];
    for leg in &legs {
        columns.extend(data::xyz(&table, leg)?);
    }
    let t = data::load(&mut table, &columns, None)?;
    let paths = (0..legs.len())
        .map(|l| {
            (0..t.rows)
                .map(|r| [0, 1, 2].map(|k| t.values[1 + 3 * l + k][r]))
                .collect()
        })
        .collect();
    let names = legs
        .iter()
        .map(|l| l.trim_end_matches('.').to_string())
        .collect();
    Ok((names, t.values[0].clone(), paths))
}

impl Comparison {
    /// Reads two `fk` pose tables of the same joint trajectory (nominal and identified
    /// model): same legs, same times.
    pub fn read(nominal: &str, identified: &str, projection: Projection) -> Result<Comparison> {
        let (legs, t, nom) = read_paths(nominal)?;
        let (legs_i, t_i, ide) = read_paths(identified)?;
        if legs != legs_i {
            return Err(Error::input(
                Location::file(identified).at_line(1),
                format!(
                    "legs {} differ from {nominal}'s {}",
                    legs_i.join(","),
                    legs.join(",")
                ),
            ));
        }
        if let Some(r) = (0..t.len().max(t_i.len())).find(|&r| {
            t.get(r)
                .zip(t_i.get(r))
                .is_none_or(|(a, b)| (a - b).abs() > 1e-9)
        }) {
            return Err(Error::input(
                Location::file(identified)
                    .at_line(r as u64 + 2)
                    .at_field("t_s"),
                format!(
                    "times differ from {nominal}'s (both tables must sample the same trajectory)"
                ),
            ));
        }
        Ok(Self::new(legs, t, nom, ide, projection))
    }

    /// Reads one wheel-difference table (`extract-dh --wheel-diff`): `t_s`, per leg
    /// `<leg>.nominal.{x,y,z}_m` and `<leg>.identified.{x,y,z}_m` (other columns ignored).
    pub fn read_difference(path: &str, projection: Projection) -> Result<Comparison> {
        let (prefixes, t, paths) = read_paths(path)?;
        let mut legs = Vec::new();
        let (mut nom, mut ide) = (Vec::new(), Vec::new());
        for (p, points) in prefixes.iter().zip(paths) {
            if let Some(leg) = p.strip_suffix(".nominal") {
                legs.push(leg.to_string());
                nom.push(points);
            } else if p.ends_with(".identified") {
                ide.push(points);
            }
        }
        if legs.is_empty() || nom.len() != ide.len() {
            return Err(Error::input(
                Location::file(path)
                    .at_line(1)
                    .at_field("<leg>.nominal.x_m"),
                "expected '<leg>.nominal.x_m' and '<leg>.identified.x_m' columns for every leg",
            ));
        }
        Ok(Self::new(legs, t, nom, ide, projection))
    }

    fn new(
        legs: Vec<String>,
        t: Vec<f64>,
        nom: Vec<Vec<[f64; 3]>>,
        ide: Vec<Vec<[f64; 3]>>,
        projection: Projection,
    ) -> Comparison {
        let panels = ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(k, a)| Panel {
                title: format!("{a} difference"),
                y_label: format!("d{a} (mm)"),
                series: legs
                    .iter()
                    .enumerate()
                    .map(|(l, name)| Series {
                        label: name.clone(),
                        values: nom[l]
                            .iter()
                            .zip(&ide[l])
                            .map(|(n, i)| 1e3 * (i[k] - n[k]))
                            .collect(),
                    })
                    .collect(),
            })
            .collect();
        Comparison {
            title: String::new(),
            paths: nom.into_iter().zip(ide).map(|(n, i)| [n, i]).collect(),
            legs,
            differences: TimePanels {
                title: String::new(),
                x_label: "t (s)".into(),
                t,
                panels,
                columns: 1,
            },
            projection,
        }
    }
}

impl Figure for Comparison {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, format: Format) -> DrawResult {
        let area = axes::titled(root, &self.title)?;
        let (w, _) = area.dim_in_pixel();
        let (left, right) = area.split_horizontally(w * 11 / 20);
        let mut marks = Vec::new();
        for (l, (name, [nom, ide])) in self.legs.iter().zip(&self.paths).enumerate() {
            let color = series_color(l);
            marks.push(Mark::Line {
                points: nom.clone(),
                color,
                width: 2,
                dashed: true,
                label: Some(format!("{name} nominal")),
            });
            marks.push(Mark::Line {
                points: ide.clone(),
                color,
                width: 2,
                dashed: false,
                label: Some(format!("{name} identified")),
            });
        }
        Scene {
            title: "wheel positions".into(),
            marks,
        }
        .draw(&left, self.projection, format)?;
        self.differences.draw(&right, format)
    }
}
