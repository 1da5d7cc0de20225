//! The identification report on one page: every sweep fitted as `fit-joint` fits it, each
//! row's position and orientation residual in units of the fit's noise against the cut that
//! rejects outliers, the rejected rows marked, and each sweep's verdict in its title, so that a
//! bad sweep is seen before its axis is used.

use super::axes::{self, Axis, Bounds};
use super::{Backend, DrawResult, Figure, Format, series_color};
use crate::error::{Error, Location, Result};
use crate::fit::verdict::{self, StatedNoise};
use crate::fit::{self, FitOptions, KindChoice};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Longest verdict text in a panel title (characters).
const VERDICT_CHARS: usize = 110;

/// One sweep's residuals and verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPanel {
    /// The sweep's file name.
    pub label: String,
    /// Each row's input line.
    pub lines: Vec<f64>,
    /// Each row's position residual over the position noise.
    pub position: Vec<f64>,
    /// Each row's orientation residual over the orientation noise, with orientations.
    pub orientation: Option<Vec<f64>>,
    /// Whether each row was rejected.
    pub rejected: Vec<bool>,
    /// The cut in noise sigmas for one residual (the rejection level's quantile).
    pub cut: f64,
    /// `ok`, or the first warning (and how many more).
    pub verdict: String,
}

/// The report: one panel per sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// Title.
    pub title: String,
    /// The sweeps.
    pub sweeps: Vec<SweepPanel>,
}

impl FitReport {
    /// Fits every sweep table in `paths` (with `robust` outlier rejection) and checks it
    /// against `stated` noise.
    pub fn read(paths: &[String], stated: StatedNoise, robust: bool) -> Result<FitReport> {
        let sweeps = paths
            .iter()
            .map(|path| {
                let bar = indicatif::ProgressBar::hidden();
                let table = fit::read_sweep(Some(path), None, &bar)?;
                let options = FitOptions {
                    kind: KindChoice::Auto,
                    robust,
                };
                let f = fit::fit_sweep(&table, options)
                    .map_err(|e| Error::input(Location::file(path), e.to_string()))?;
                let checks = verdict::check(&f, stated, &table.lines);
                let mut rejected = vec![false; f.n_points];
                for &i in &f.rejected {
                    rejected[i] = true;
                }
                let dof = if table.rotations.is_some() { 3.0 } else { 2.0 };
                Ok(SweepPanel {
                    label: std::path::Path::new(path)
                        .file_name()
                        .map_or(path.clone(), |n| n.to_string_lossy().into_owned()),
                    lines: table.lines.iter().map(|&l| l as f64).collect(),
                    position: f.residuals.iter().map(|r| r[0]).collect(),
                    orientation: table
                        .rotations
                        .as_ref()
                        .map(|_| f.residuals.iter().map(|r| r[1]).collect()),
                    rejected,
                    cut: fit::chi2_quantile_upper(fit::REJECT_LEVEL, dof).sqrt(),
                    verdict: verdict_text(&checks.warnings),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(FitReport {
            title: String::new(),
            sweeps,
        })
    }
}

/// `ok`, or the first warning cut to [`VERDICT_CHARS`] with the count of the others.
fn verdict_text(warnings: &[String]) -> String {
    let Some(first) = warnings.first() else {
        return "ok".to_string();
    };
    let mut text: String = first.chars().take(VERDICT_CHARS).collect();
    if text.len() < first.len() {
        text.push_str("...");
    }
    match warnings.len() {
        1 => format!("WARN {text}"),
        n => format!("WARN {text} (+{} more)", n - 1),
    }
}

impl Figure for FitReport {
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>, _: Format) -> DrawResult {
        let area = axes::titled(root, &self.title)?;
        let n = self.sweeps.len().max(1);
        let columns = if n <= 2 { 1 } else { 2 };
        let cells = area.split_evenly((n.div_ceil(columns), columns));
        for (s, cell) in self.sweeps.iter().zip(&cells) {
            draw_sweep(s, cell)?;
        }
        Ok(())
    }
}

fn draw_sweep<DB: Backend>(s: &SweepPanel, area: &DrawingArea<DB, Shift>) -> DrawResult {
    let mut yb = Bounds::of(s.position.iter().copied());
    if let Some(o) = &s.orientation {
        yb.union(Bounds::of(o.iter().copied()));
    }
    // Gross outliers are drawn at the top edge rather than squeezing the rest to the floor.
    let top = yb.max.clamp(1.25 * s.cut, 4.0 * s.cut);
    let yb = Bounds { min: 0.0, max: top };
    let xb = Bounds::of(s.lines.iter().copied());
    let label = match s.orientation {
        Some(_) => "residual / noise sigma (dots: position, triangles: orientation)",
        None => "residual / noise sigma",
    };
    let mut chart = axes::chart2(
        area,
        &format!("{}: {}", s.label, s.verdict),
        &Axis::new("input line (x: rejected)", xb),
        &Axis::new(label, yb),
        false,
        0,
    )?;
    let grey = RGBColor(150, 150, 150);
    let (x0, x1) = (xb.min, xb.max);
    chart.draw_series(LineSeries::new(
        [(x0, s.cut), (x1, s.cut)],
        grey.stroke_width(1),
    ))?;
    let kept = |i: &usize| !s.rejected[*i];
    let at = |v: &[f64], i: usize| (s.lines[i], v[i].min(top));
    let idx = 0..s.lines.len();
    chart.draw_series(
        idx.clone()
            .filter(kept)
            .map(|i| Circle::new(at(&s.position, i), 3, series_color(0).filled())),
    )?;
    if let Some(o) = &s.orientation {
        chart.draw_series(
            idx.clone()
                .filter(kept)
                .map(|i| TriangleMarker::new(at(o, i), 4, series_color(3).filled())),
        )?;
    }
    let red = RGBColor(214, 39, 40).stroke_width(2);
    chart.draw_series(idx.clone().filter(|i| s.rejected[*i]).flat_map(|i| {
        let mut v = vec![Cross::new(at(&s.position, i), 5, red)];
        if let Some(o) = &s.orientation {
            v.push(Cross::new(at(o, i), 5, red));
        }
        v
    }))?;
    Ok(())
}
