//! The sweep tables of a whole-leg refinement: the rows `fit-joint` rejected left out, each
//! table checked against the axis given at its position (does its moving joint turn about
//! that axis, by as much as its joint column says?) before [`super::refine`] runs on them.

use super::{Axis, RefineOptions, Refinement, SweepSamples, SweepSource, refine_with};
use crate::dh::JointKind;
use crate::error::{Error, Location, Result};
use crate::fit::{self, FitOptions, KindChoice, SweepTable, any_perpendicular};
use crate::model::Leg;
use crate::units::{Quantity, to_deg};
use nalgebra::Vector3;

/// One `--refine` sweep table with what the refinement needs to know about it.
#[derive(Debug, Clone)]
pub struct SweepInput {
    /// The table's name (its file).
    pub name: String,
    /// The name of the axis document given at the same position.
    pub axis_name: String,
    /// The table as [`crate::fit::read_sweep`] read it.
    pub table: SweepTable,
    /// The input lines `fit-joint` rejected as outliers (the axis document's
    /// `rejected_lines`).
    pub rejected_lines: Vec<u64>,
}

/// The ratio of the motion the points show to the joint column's outside which the column is
/// taken for one in another unit than its header says.
pub const SPAN_RATIO: f64 = 2.0;
/// The fewest samples a sweep may have.
pub const MIN_SAMPLES: usize = 4;
/// Smallest angle (rad) by which a sweep's own axis fit may differ from the given axis before
/// the sweep is taken for another joint's.
const AXIS_ANGLE_FLOOR: f64 = 0.035;
/// Smallest distance (m) likewise.
const AXIS_DISTANCE_FLOOR: f64 = 0.01;
/// Sigmas of the two fits together likewise.
const AXIS_SIGMAS: f64 = 6.0;

/// The rows `fit-joint` rejected left out of a table: the samples with their lines.
fn kept(t: &SweepTable, rejected: &[u64]) -> (SweepSamples, Vec<u64>, usize) {
    let keep: Vec<bool> = t.lines.iter().map(|l| !rejected.contains(l)).collect();
    let values = t
        .values
        .as_deref()
        .map(|v| pick(v, &keep))
        .unwrap_or_default();
    let samples = SweepSamples {
        joint: 0,
        values,
        points: pick(&t.points, &keep),
        rotations: t.rotations.as_deref().map(|r| pick(r, &keep)),
    };
    let dropped = keep.iter().filter(|k| !**k).count();
    (samples, pick(&t.lines, &keep), dropped)
}

fn pick<T: Copy>(v: &[T], keep: &[bool]) -> Vec<T> {
    v.iter()
        .zip(keep)
        .filter(|(_, k)| **k)
        .map(|(x, _)| *x)
        .collect()
}

/// How far (angle rad, distance m) the sweep's own axis fit lies from `axis`, and the
/// tolerances of each.
fn axis_gap(s: &SweepSamples, axis: &Axis) -> Option<([f64; 2], [f64; 2])> {
    let kind = match axis.kind {
        JointKind::Revolute => KindChoice::Revolute,
        JointKind::Prismatic => KindChoice::Prismatic,
    };
    let options = FitOptions { kind, robust: true };
    let own = fit::fit_poses(&s.points, s.rotations.as_deref(), Some(&s.values), options).ok()?;
    let angle = own
        .direction
        .cross(&axis.direction)
        .norm()
        .atan2(own.direction.dot(&axis.direction).abs());
    let w = own.point - axis.point;
    let distance = match axis.kind {
        JointKind::Revolute => (w - w.dot(&axis.direction) * axis.direction).norm(),
        JointKind::Prismatic => 0.0,
    };
    let tol = [
        (AXIS_SIGMAS * own.direction_sigma.hypot(axis.direction_sigma)).max(AXIS_ANGLE_FLOOR),
        (AXIS_SIGMAS * own.position_sigma.hypot(axis.position_sigma)).max(AXIS_DISTANCE_FLOOR),
    ];
    Some(([angle, distance], tol))
}

fn matches(gap: Option<([f64; 2], [f64; 2])>) -> bool {
    gap.is_none_or(|(g, t)| g[0] <= t[0] && g[1] <= t[1])
}

/// The motion the points show (rad about a revolute axis, m along a prismatic one) per unit
/// of the joint column: the least-squares slope of the points' unwrapped angle (or position
/// along the axis) on the joint values; `None` when the points are too close to the axis to
/// tell.
fn motion_per_value(s: &SweepSamples, axis: &Axis) -> Option<f64> {
    let z = axis.direction;
    let mut order: Vec<usize> = (0..s.values.len()).collect();
    order.sort_by(|&a, &b| s.values[a].total_cmp(&s.values[b]));
    let motion: Vec<f64> = match axis.kind {
        JointKind::Revolute => {
            let u = any_perpendicular(&z);
            let w = z.cross(&u);
            let radial: Vec<Vector3<f64>> = order
                .iter()
                .map(|&k| {
                    let d = s.points[k] - axis.point;
                    d - d.dot(&z) * z
                })
                .collect();
            let mut r: Vec<f64> = radial.iter().map(|d| d.norm()).collect();
            r.sort_by(f64::total_cmp);
            if r.get(r.len() / 2).is_none_or(|&m| m < AXIS_DISTANCE_FLOOR) {
                return None;
            }
            let mut out = Vec::with_capacity(radial.len());
            let mut last: Option<f64> = None;
            for d in &radial {
                let mut a = d.dot(&w).atan2(d.dot(&u));
                if let Some(l) = last {
                    a = l + crate::units::wrap_pi(a - l);
                }
                out.push(a);
                last = Some(a);
            }
            out
        }
        JointKind::Prismatic => order
            .iter()
            .map(|&k| (s.points[k] - axis.point).dot(&z))
            .collect(),
    };
    let v: Vec<f64> = order.iter().map(|&k| s.values[k]).collect();
    let n = v.len() as f64;
    let (mv, mm) = (v.iter().sum::<f64>() / n, motion.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (x, y) in v.iter().zip(&motion) {
        sxy += (x - mv) * (y - mm);
        sxx += (x - mv) * (x - mv);
    }
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Refines `leg` (the geometric extraction from `axes`, with the home values `home`) on the
/// sweep tables given at the axes' positions and the tool table, after leaving out the rows
/// `fit-joint` rejected and checking every table against its axis: a table without the joint
/// values, a table whose moving joint does not turn about (or slide along) the axis at its
/// position (sweeps given to the wrong joints), or a table whose joint column spans another
/// motion than its points show (a column in another unit than its header says) is refused,
/// naming it.
pub fn refine_sweeps(
    leg: &Leg,
    axes: &[Axis],
    home: &[f64],
    inputs: &[SweepInput],
    tool: &SweepTable,
    options: &RefineOptions,
) -> Result<Refinement> {
    if inputs.len() != axes.len() {
        return Err(Error::geometry(format!(
            "one sweep table per axis: {} for {} axes",
            inputs.len(),
            axes.len()
        )));
    }
    let mut sweeps = Vec::with_capacity(inputs.len());
    let mut lines = Vec::with_capacity(inputs.len() + 1);
    for (i, (input, axis)) in inputs.iter().zip(axes).enumerate() {
        let want = match axis.kind {
            JointKind::Revolute => Quantity::Angle,
            JointKind::Prismatic => Quantity::Length,
        };
        if input.table.values.is_none() || input.table.values_quantity != Some(want) {
            return Err(Error::input(
                Location::file(&input.name),
                format!(
                    "the refinement needs the joint values: a column q_<{} unit> (axis {} is {})",
                    want.name(),
                    i + 1,
                    axis.kind.name()
                ),
            ));
        }
        let (mut s, l, dropped) = kept(&input.table, &input.rejected_lines);
        if s.values.len() < MIN_SAMPLES {
            return Err(Error::input(
                Location::file(&input.name),
                format!(
                    "sweep {}: {} samples{}, the refinement needs at least {MIN_SAMPLES} per sweep",
                    i + 1,
                    s.values.len(),
                    if dropped > 0 {
                        format!(
                            " left after the {dropped} rows fit-joint rejected ({})",
                            input.axis_name
                        )
                    } else {
                        String::new()
                    }
                ),
            ));
        }
        s.joint = i;
        sweeps.push(s);
        lines.push(l);
    }
    // Each sweep against the axis at its position; a mismatch named with the axis it fits.
    let mut wrong = Vec::new();
    for (i, s) in sweeps.iter().enumerate() {
        let gap = axis_gap(s, &axes[i]);
        if matches(gap) {
            continue;
        }
        let [angle, distance] = gap.map(|g| g.0).unwrap_or_default();
        let other = (0..axes.len())
            .find(|&j| j != i && axes[j].kind == axes[i].kind && matches(axis_gap(s, &axes[j])));
        let fits = match other {
            Some(j) => format!(", it fits axis {} ({})", j + 1, inputs[j].axis_name),
            None => String::new(),
        };
        wrong.push(format!(
            "sweep {} ({}) does not move axis {} ({}): its own axis fit is {:.2} deg and {:.4} m from it{fits}",
            i + 1,
            inputs[i].name,
            i + 1,
            inputs[i].axis_name,
            to_deg(angle),
            distance
        ));
    }
    if !wrong.is_empty() {
        return Err(Error::geometry(format!(
            "the --refine sweeps are not those of the axes at their positions: {}; give one sweep per axis file, in the same order",
            wrong.join("; ")
        )));
    }
    // The joint column's span against the motion the points show.
    for (i, s) in sweeps.iter().enumerate() {
        let Some(slope) = motion_per_value(s, &axes[i]) else {
            continue;
        };
        if (1.0 / SPAN_RATIO..=SPAN_RATIO).contains(&slope.abs()) {
            continue;
        }
        let header = inputs[i].table.values_header.clone().unwrap_or_default();
        let (lo, hi) = s
            .values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let span = hi - lo;
        let (unit, shown) = match axes[i].kind {
            JointKind::Revolute => (
                "rad",
                format!(
                    "{:.4} rad ({:.2} deg)",
                    slope.abs() * span,
                    to_deg(slope.abs() * span)
                ),
            ),
            JointKind::Prismatic => ("m", format!("{:.4} m", slope.abs() * span)),
        };
        return Err(Error::input(
            Location::file(&inputs[i].name).at_field(&header),
            format!(
                "sweep {} ({}): its joint column {header} spans {span:.4} {unit} but its points move {shown} about axis {}: {:.4} per unit of the column, expected 1; a column in another unit than its header says?",
                i + 1,
                inputs[i].name,
                i + 1,
                slope.abs()
            ),
        ));
    }
    let (tool_samples, tool_lines, _) = kept(tool, &[]);
    lines.push(tool_lines);
    let mut r = refine_with(leg, home, &sweeps, &tool_samples.points, options)?;
    r.set_lines(lines);
    r.set_sources(
        inputs
            .iter()
            .map(|i| SweepSource {
                file: i.name.clone(),
                axis_file: i.axis_name.clone(),
                fit_joint_rejected_lines: i
                    .rejected_lines
                    .iter()
                    .copied()
                    .filter(|l| i.table.lines.contains(l))
                    .collect(),
            })
            .collect(),
    );
    Ok(r)
}
