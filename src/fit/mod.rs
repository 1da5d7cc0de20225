//! Joint axes from measured points (the paper's Eq. 13-16): plane and line from the SVD of the
//! centred points, an unbiased 3D circle fit (Taubin start, then Levenberg–Marquardt on the
//! orthogonal distances), the axis sign by the right-hand rule, and the 1-sigma uncertainty of
//! the axis propagated from the residuals.

use crate::dh::JointKind;
use crate::error::{Error, Result};
use crate::units::to_deg;
use compressed::{Compressed, NormalEquations, accumulate, unpack};
use levenberg_marquardt::LevenbergMarquardt;
use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};
use rayon::prelude::*;

mod axis;
mod circle;
mod compressed;
mod document;
mod kind;
mod line;
mod points;
mod pose;
mod robust;
mod stats;
mod table;
pub mod verdict;

pub use crate::model::axes::any_perpendicular;
use axis::*;
use circle::*;
pub use circle::{Algebraic, Circle, CircleFit, algebraic_circle, geometric_circle};
pub use document::{AXIS_FORMAT, sweep_document};
use kind::*;
pub use kind::{KIND_TEST_LEVEL, kind_from_table};
use line::line_distance;
pub use line::{Line, fit_line};
use points::*;
pub use pose::nearest_rotation;
pub use robust::REJECT_LEVEL;
pub use stats::{chi2_lower, chi2_quantile_upper, chi2_upper};
pub use table::{SweepRows, SweepTable, read_sweep, write_sweep};

/// Above this direction uncertainty the axis is reported unidentifiable.
pub const MAX_DIRECTION_SIGMA_DEG: f64 = 10.0;

/// The principal axes of a point set: centroid, unit axes by decreasing spread, singular values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// Mean of the points.
    pub centroid: Vector3<f64>,
    /// Columns: principal directions, largest singular value first (u1, u2, u3 of Eq. 14).
    pub axes: Matrix3<f64>,
    /// Singular values of the centred N x 3 point matrix (m), decreasing.
    pub singular_values: [f64; 3],
}

impl Spread {
    /// Principal direction `i` (0 = largest spread).
    pub fn axis(&self, i: usize) -> Vector3<f64> {
        self.axes.column(i).into_owned()
    }
}

/// Centroid and SVD of the centred points (two passes, parallel).
pub fn spread(points: &[Vector3<f64>]) -> Spread {
    let n = points.len().max(1) as f64;
    let sum = points
        .par_iter()
        .fold(Vector3::zeros, |s, p| s + p)
        .reduce(Vector3::zeros, |a, b| a + b);
    let centroid = sum / n;
    let scatter = points
        .par_iter()
        .fold(Matrix3::zeros, |s, p| {
            let d = p - centroid;
            s + d * d.transpose()
        })
        .reduce(Matrix3::zeros, |a, b| a + b);
    let eig = scatter.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let mut axes = Matrix3::zeros();
    let mut singular_values = [0.0; 3];
    for (k, &i) in order.iter().enumerate() {
        axes.set_column(k, &eig.eigenvectors.column(i));
        singular_values[k] = eig.eigenvalues[i].max(0.0).sqrt();
    }
    Spread {
        centroid,
        axes,
        singular_values,
    }
}

/// The least-squares plane of a point set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal (the least singular direction).
    pub normal: Vector3<f64>,
    /// A point of the plane (the centroid).
    pub point: Vector3<f64>,
    /// RMS distance of the points from the plane (m).
    pub rms: f64,
}

/// Formats numbers for messages.
pub fn fmt_values(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.6}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Which joint kind to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KindChoice {
    /// Fit a circle.
    Revolute,
    /// Fit a line.
    Prismatic,
    /// Decide from the singular values.
    Auto,
}

/// Options of [`fit_axis`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Circle, line or decide.
    pub kind: KindChoice,
    /// Reject outliers (least median of squares on minimal samples, then a 3.5-sigma cut).
    pub robust: bool,
}

/// A fitted joint axis with its diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisFit {
    /// Revolute (circle) or prismatic (line).
    pub kind: JointKind,
    /// Why this kind (the singular-value test when chosen automatically).
    pub kind_reason: String,
    /// Unit direction, signed by the right-hand rule (revolute) or the motion (prismatic)
    /// for increasing joint value.
    pub direction: Vector3<f64>,
    /// Circle centre (revolute) or mean point (prismatic) (m).
    pub point: Vector3<f64>,
    /// Circle radius (m), revolute only.
    pub radius: Option<f64>,
    /// 1-sigma uncertainty of the radius (m), revolute only.
    pub radius_sigma: Option<f64>,
    /// Arc swept (rad, revolute) or stroke (m, prismatic).
    pub span: f64,
    /// Points given.
    pub n_points: usize,
    /// Points used (given minus rejected).
    pub n_used: usize,
    /// RMS orthogonal residual of the used points (m).
    pub rms: f64,
    /// Largest orthogonal residual of the used points (m).
    pub max: f64,
    /// Singular values of the centred used points (m).
    pub singular_values: [f64; 3],
    /// Least-squares plane of the used points.
    pub plane: Plane,
    /// Per-coordinate noise sigma estimated from the residuals (m).
    pub noise: f64,
    /// 1-sigma angular uncertainty of the direction (rad; RMS angle, both tilt components).
    pub direction_sigma: f64,
    /// 1-sigma uncertainty of the axis position across the axis (m; both components).
    pub position_sigma: f64,
    /// 1-sigma uncertainty of the point along the axis (m; circle centre only, else 0).
    pub along_sigma: f64,
    /// Orientation noise per axis estimated from the residuals (rad), when the samples had
    /// orientations and they were used.
    pub orientation_noise: Option<f64>,
    /// Indices (0-based, input order) of the points rejected as outliers.
    pub rejected: Vec<usize>,
    /// What fixed the sign: the joint values or the order of the points.
    pub sign_from: &'static str,
    /// Each used sample's angle about the axis from the orientations (rad, signed with the
    /// direction), when a revolute axis was fitted to poses.
    pub motion: Option<Vec<f64>>,
    /// Degrees of freedom of the position noise estimate `noise`.
    pub noise_dof: f64,
    /// Degrees of freedom of `orientation_noise` (0 without orientations).
    pub orientation_noise_dof: f64,
    /// Every sample's residual (rejected ones included, input order) in units of the estimated
    /// noise: its position's distance from the fitted circle or line, and its orientation's
    /// from the fitted one (0 without orientations).
    pub residuals: Vec<[f64; 2]>,
    /// Degrees of freedom of one sample's squared residuals: 2 across a circle or a line, 3
    /// more with an orientation.
    pub sample_dof: f64,
}

/// Fits a joint axis to the points of a one-joint sweep. `values` (same length, joint values in
/// any consistent unit) order the points for the sign; without them the input order is used.
pub fn fit_axis(
    points: &[Vector3<f64>],
    values: Option<&[f64]>,
    options: FitOptions,
) -> Result<AxisFit> {
    fit_poses(points, None, values, options)
}

/// [`fit_axis`] of samples that may also carry the marker's orientation. With orientations, a
/// revolute axis is fitted rotations first (see the `pose` module): the orientations decide
/// whether the joint turns at all (`Auto`), fix the axis, its sense and every sample's angle,
/// and the positions then place the axis; a prismatic joint's orientations, which must not
/// turn, give their noise. With `robust`, a sample is an outlier when its position or its
/// orientation is. The spans of the positions' arc, of the orientations and of the joint
/// values must agree within their noise, else the fit is refused with the three spans.
pub fn fit_poses(
    points: &[Vector3<f64>],
    rotations: Option<&[UnitQuaternion<f64>]>,
    values: Option<&[f64]>,
    options: FitOptions,
) -> Result<AxisFit> {
    fit_poses_with(points, rotations, values, None, options)
}

/// Fits the axis of a sweep table: the kind from its joint column's unit when it has one
/// (see [`kind_from_table`]), else `options.kind`; the points ordered by its values; its
/// orientations, when it has them, fitted with the positions (see [`fit_poses`]).
pub fn fit_sweep(table: &SweepTable, options: FitOptions) -> Result<AxisFit> {
    let (kind, reason) = kind_from_table(table, options.kind)?;
    let mut fit = fit_poses_with(
        &table.points,
        table.rotations.as_deref(),
        table.values.as_deref(),
        table.values_quantity,
        FitOptions { kind, ..options },
    )?;
    if let Some(r) = reason {
        fit.kind_reason = r;
    }
    Ok(fit)
}

#[cfg(test)]
mod tests;
