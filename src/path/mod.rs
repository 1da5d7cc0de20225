//! Path analysis of a pose (or odometry) table: split the path into straight segments, fit a
//! 3D line to each, and report lengths, straightness, the angles between segments and, given
//! reference values, the measured-vs-reference errors of the paper's Table 3.
//!
//! Segments are found either at given times or automatically: a recursive split at the sample
//! farthest from the chord (Douglas–Peucker, point-to-segment distance so that a reversal is
//! split too), short pieces dropped, neighbours merged while one line still fits within the
//! tolerance, then every break moved to the sample that minimises the two lines' squared
//! residuals. Where two successive lines meet (closer than the tolerance, not near-parallel)
//! the segment ends are the lines' closest points; elsewhere they are the projections of the
//! segment's first and last samples.

mod evaluate;
mod read;
mod report;
mod segment;

pub use evaluate::{Compared, Evaluation, REFERENCE_FORMAT, Reference, evaluate};
pub use read::read_table;
pub use report::{
    AngleReport, EvaluationReport, LengthReport, Report, SEGMENT_COLUMNS, SegmentReport,
    TurnReport, report, summary, write_samples, write_segments,
};
pub use segment::analyse;

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

/// The report's `format` field.
pub const FORMAT: &str = "tarantula-path-report/1";

/// One usable row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time (s) or frame number, whichever the table's key column is.
    pub key: f64,
    /// Position (m).
    pub position: Vector3<f64>,
    /// Orientation, when the table has `qw,qx,qy,qz`.
    pub orientation: Option<UnitQuaternion<f64>>,
}

/// Which column orders the samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// `t_<time unit>`, in seconds.
    Time,
    /// `frame`, an integer.
    Frame,
}

/// The usable samples of a pose table.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// Key column kind.
    pub key: Key,
    /// Samples in table order.
    pub samples: Vec<Sample>,
    /// Rows skipped because their `status` was not `ok`.
    pub skipped: usize,
}

/// How to split the path.
#[derive(Debug, Clone, PartialEq)]
pub enum Split {
    /// Automatic: the fitted lines stay within `tolerance` (m) of every sample; pieces shorter
    /// than `min_length` (m) or with fewer than 3 samples are dropped (their samples counted
    /// as unassigned).
    Auto {
        /// Largest distance (m) of a sample from its segment's line.
        tolerance: f64,
        /// Shortest segment (m) kept.
        min_length: f64,
    },
    /// At these times (s), increasing; segment k holds the samples with
    /// `at[k-1] <= t < at[k]`. Needs a time column.
    At(Vec<f64>),
}

/// How a segment end was placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndKind {
    /// Closest point of this line to the neighbouring segment's line.
    Corner,
    /// Projection of the first or last sample on the line.
    Sample,
}

/// One straight segment with its fitted line.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Index of the first sample (in [`Path::samples`]).
    pub first: usize,
    /// Index of the last sample.
    pub last: usize,
    /// Samples used in the fit.
    pub points: usize,
    /// Centroid of the samples (m), a point of the line.
    pub centroid: Vector3<f64>,
    /// Unit direction of travel.
    pub direction: Vector3<f64>,
    /// Start point on the line (m).
    pub start: Vector3<f64>,
    /// End point on the line (m).
    pub end: Vector3<f64>,
    /// How the start was placed.
    pub start_kind: EndKind,
    /// How the end was placed.
    pub end_kind: EndKind,
    /// RMS distance of the samples from the line (m).
    pub rms: f64,
    /// Largest distance of a sample from the line (m).
    pub max: f64,
    /// Rotation between the first and last sample's orientation (rad), when known.
    pub rotation: Option<f64>,
}

impl Segment {
    /// Length between the start and end points (m).
    pub fn length(&self) -> f64 {
        (self.end - self.start).norm()
    }
}

/// The angle between two segments' directions of travel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    /// Index of the first segment.
    pub from: usize,
    /// Index of the second segment.
    pub to: usize,
    /// Angle (rad) in [0, pi]: 0 straight on, pi/2 a right-angle turn.
    pub angle: f64,
}

/// The result of a path analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Segments in path order.
    pub segments: Vec<Segment>,
    /// Angles between successive segments.
    pub turns: Vec<Turn>,
    /// Angle from the last segment back to the first (3 segments or more).
    pub closing: Option<Turn>,
    /// Samples in no segment.
    pub unassigned: usize,
    /// Per sample: true when it was left out of every fit (a dropped piece).
    pub excluded: Vec<bool>,
    /// Length of the polyline through all samples (m), noise included.
    pub polyline_length: f64,
}

impl Analysis {
    /// Sum of the segment lengths (m).
    pub fn total_distance(&self) -> f64 {
        self.segments.iter().map(Segment::length).sum()
    }
}

#[cfg(test)]
mod tests;
