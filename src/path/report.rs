//! What `track path` writes: the JSON report, the segments table and the samples table.

use super::{Analysis, Compared, EndKind, Evaluation, FORMAT, Key, Path};
use crate::error::Result;
use crate::units::to_deg;
use nalgebra::Vector3;
use serde::Serialize;

/// The JSON report (`tarantula-path-report/1`).
#[derive(Debug, Serialize)]
pub struct Report {
    /// Always [`FORMAT`].
    pub format: &'static str,
    /// Usable samples.
    pub samples: usize,
    /// Rows skipped for their status.
    pub skipped_rows: usize,
    /// Samples in no segment.
    pub unassigned_samples: usize,
    /// Sum of segment lengths.
    pub total_distance_m: f64,
    /// Length of the polyline through every sample (noise included).
    pub polyline_length_m: f64,
    /// Per segment.
    pub segments: Vec<SegmentReport>,
    /// Angles between successive segments (and last to first, `closing: true`).
    pub turns: Vec<TurnReport>,
    /// Measured vs reference, when a reference was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluation: Option<EvaluationReport>,
}

/// One segment of the report.
#[derive(Debug, Serialize)]
pub struct SegmentReport {
    /// 1-based segment number.
    pub segment: usize,
    /// Time (s) of the first sample, for a table with time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_t_s: Option<f64>,
    /// Time (s) of the last sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_t_s: Option<f64>,
    /// Frame of the first sample, for a table keyed by frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_frame: Option<f64>,
    /// Frame of the last sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_frame: Option<f64>,
    /// Samples fitted.
    pub points: usize,
    /// Start point on the line.
    pub start_m: [f64; 3],
    /// End point on the line.
    pub end_m: [f64; 3],
    /// `corner` or `sample`.
    pub start_kind: EndKind,
    /// `corner` or `sample`.
    pub end_kind: EndKind,
    /// Unit direction of travel.
    pub direction: [f64; 3],
    /// Start-to-end length.
    pub length_m: f64,
    /// RMS distance of the samples from the line.
    pub rms_m: f64,
    /// Largest distance of a sample from the line.
    pub max_m: f64,
    /// Orientation change over the segment, when the table has quaternions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotation_deg: Option<f64>,
}

/// One angle between segments.
#[derive(Debug, Serialize)]
pub struct TurnReport {
    /// 1-based number of the first segment.
    pub from: usize,
    /// 1-based number of the second segment.
    pub to: usize,
    /// True for the last-to-first angle.
    pub closing: bool,
    /// Angle between the directions of travel.
    pub angle_deg: f64,
}

/// Measured vs reference.
#[derive(Debug, Serialize)]
pub struct EvaluationReport {
    /// Per segment length.
    pub lengths: Vec<LengthReport>,
    /// Per angle.
    pub angles: Vec<AngleReport>,
    /// RMS of the length errors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length_rms_error_m: Option<f64>,
    /// RMS of the angle errors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angle_rms_error_deg: Option<f64>,
}

/// A length beside its reference.
#[derive(Debug, Serialize)]
pub struct LengthReport {
    /// 1-based segment number.
    pub segment: usize,
    /// Reference length.
    pub reference_m: f64,
    /// Measured length.
    pub measured_m: f64,
    /// Measured minus reference.
    pub error_m: f64,
    /// Error relative to the reference, percent.
    pub error_pct: f64,
}

/// An angle beside its reference.
#[derive(Debug, Serialize)]
pub struct AngleReport {
    /// 1-based number of the first segment.
    pub from: usize,
    /// 1-based number of the second segment.
    pub to: usize,
    /// Reference angle.
    pub reference_deg: f64,
    /// Measured angle.
    pub measured_deg: f64,
    /// Measured minus reference.
    pub error_deg: f64,
}

pub(super) fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Builds the JSON report of an analysis (and its evaluation).
pub fn report(path: &Path, analysis: &Analysis, evaluation: Option<&Evaluation>) -> Report {
    let key = |i: usize| path.samples[i].key;
    let (time, frame) = match path.key {
        Key::Time => (true, false),
        Key::Frame => (false, true),
    };
    let segments = analysis
        .segments
        .iter()
        .enumerate()
        .map(|(k, g)| SegmentReport {
            segment: k + 1,
            start_t_s: time.then(|| key(g.first)),
            end_t_s: time.then(|| key(g.last)),
            start_frame: frame.then(|| key(g.first)),
            end_frame: frame.then(|| key(g.last)),
            points: g.points,
            start_m: arr(&g.start),
            end_m: arr(&g.end),
            start_kind: g.start_kind,
            end_kind: g.end_kind,
            direction: arr(&g.direction),
            length_m: g.length(),
            rms_m: g.rms,
            max_m: g.max,
            rotation_deg: g.rotation.map(to_deg),
        })
        .collect();
    let turns = analysis
        .turns
        .iter()
        .map(|t| (t, false))
        .chain(analysis.closing.iter().map(|t| (t, true)))
        .map(|(t, closing)| TurnReport {
            from: t.from + 1,
            to: t.to + 1,
            closing,
            angle_deg: to_deg(t.angle),
        })
        .collect();
    let evaluation = evaluation.map(|e| EvaluationReport {
        lengths: e
            .lengths
            .iter()
            .enumerate()
            .map(|(k, c)| LengthReport {
                segment: k + 1,
                reference_m: c.reference,
                measured_m: c.measured,
                error_m: c.error(),
                error_pct: 100.0 * c.error() / c.reference,
            })
            .collect(),
        angles: e
            .angles
            .iter()
            .map(|(t, c)| AngleReport {
                from: t.from + 1,
                to: t.to + 1,
                reference_deg: to_deg(c.reference),
                measured_deg: to_deg(c.measured),
                error_deg: to_deg(c.error()),
            })
            .collect(),
        length_rms_error_m: rms(e.lengths.iter().map(Compared::error)),
        angle_rms_error_deg: rms(e.angles.iter().map(|(_, c)| to_deg(c.error()))),
    });
    Report {
        format: FORMAT,
        samples: path.samples.len(),
        skipped_rows: path.skipped,
        unassigned_samples: analysis.unassigned,
        total_distance_m: analysis.total_distance(),
        polyline_length_m: analysis.polyline_length,
        segments,
        turns,
        evaluation,
    }
}

/// Column names of the segments CSV written by [`write_segments`].
pub const SEGMENT_COLUMNS: &[&str] = &[
    "segment",
    "start_key",
    "end_key",
    "points",
    "start_x_m",
    "start_y_m",
    "start_z_m",
    "end_x_m",
    "end_y_m",
    "end_z_m",
    "dir_x",
    "dir_y",
    "dir_z",
    "length_m",
    "cumulative_m",
    "rms_m",
    "max_m",
];

/// Writes one row per segment: the `SEGMENT_COLUMNS`, with `start_key`/`end_key` named
/// `start_t_s`/`end_t_s` or `start_frame`/`end_frame` after the table's key.
pub fn write_segments(
    out: &mut crate::io::TableWriter,
    path: &Path,
    analysis: &Analysis,
) -> Result<()> {
    let key = match path.key {
        Key::Time => "t_s",
        Key::Frame => "frame",
    };
    let header: Vec<String> = SEGMENT_COLUMNS
        .iter()
        .map(|c| match *c {
            "start_key" => format!("start_{key}"),
            "end_key" => format!("end_{key}"),
            c => c.to_string(),
        })
        .collect();
    out.header(&header)?;
    let mut cumulative = 0.0;
    for (k, g) in analysis.segments.iter().enumerate() {
        cumulative += g.length();
        out.integer(k as i64 + 1)?;
        out.number(path.samples[g.first].key)?;
        out.number(path.samples[g.last].key)?;
        out.integer(g.points as i64)?;
        for v in g.start.iter().chain(g.end.iter()).chain(g.direction.iter()) {
            out.number(*v)?;
        }
        for v in [g.length(), cumulative, g.rms, g.max] {
            out.number(v)?;
        }
        out.end_row()?;
    }
    Ok(())
}

/// Writes one row per sample: key, position, `segment` (1-based, 0 when unassigned),
/// `along_m` (distance travelled along the segments up to the sample's projection) and
/// `offset_m` (distance from its segment's line).
pub fn write_samples(
    out: &mut crate::io::TableWriter,
    path: &Path,
    analysis: &Analysis,
) -> Result<()> {
    let key = match path.key {
        Key::Time => "t_s",
        Key::Frame => "frame",
    };
    out.header(&[key, "x_m", "y_m", "z_m", "segment", "along_m", "offset_m"])?;
    let mut before = 0.0;
    let mut next = 0;
    for (i, s) in path.samples.iter().enumerate() {
        while next < analysis.segments.len() && analysis.segments[next].last < i {
            before += analysis.segments[next].length();
            next += 1;
        }
        out.number(s.key)?;
        for v in s.position.iter() {
            out.number(*v)?;
        }
        match analysis
            .segments
            .get(next)
            .filter(|g| g.first <= i && !analysis.excluded[i])
        {
            Some(g) => {
                let d = s.position - g.start;
                let along = d.dot(&g.direction);
                out.integer(next as i64 + 1)?;
                out.number(before + along)?;
                out.number((d - g.direction * along).norm())?;
            }
            None => {
                out.integer(0)?;
                out.number(before)?;
                out.number(0.0)?;
            }
        }
        out.end_row()?;
    }
    Ok(())
}

fn rms(errors: impl Iterator<Item = f64>) -> Option<f64> {
    let (n, s) = errors.fold((0usize, 0.0), |(n, s), e| (n + 1, s + e * e));
    (n > 0).then(|| (s / n as f64).sqrt())
}

/// The report's figures on one line: `2 segments, 4.0000 and 0.9996 m (errors +0.02 and
/// -0.38 mm), turn 90.014 deg (error +0.014 deg), RMS from the lines 2.6 and 2.4 mm`.
pub fn summary(analysis: &Analysis, evaluation: Option<&Evaluation>) -> String {
    let segments = &analysis.segments;
    let mut s = format!(
        "{} segment{}, {} m",
        segments.len(),
        plural(segments.len()),
        and_list(segments.iter().map(|g| format!("{:.4}", g.length())))
    );
    if let Some(e) = evaluation.filter(|e| !e.lengths.is_empty()) {
        let errors = and_list(e.lengths.iter().map(|c| signed(1e3 * c.error(), 2)));
        s += &format!(" (error{} {errors} mm)", plural(e.lengths.len()));
    }
    let turns: Vec<_> = analysis.turns.iter().chain(&analysis.closing).collect();
    if !turns.is_empty() {
        let angles = and_list(turns.iter().map(|t| format!("{:.3}", to_deg(t.angle))));
        s += &format!(", turn{} {angles} deg", plural(turns.len()));
        if let Some(e) = evaluation.filter(|e| !e.angles.is_empty()) {
            let errors = and_list(e.angles.iter().map(|(_, c)| signed(to_deg(c.error()), 3)));
            s += &format!(" (error{} {errors} deg)", plural(e.angles.len()));
        }
    }
    let rms = and_list(segments.iter().map(|g| format!("{:.1}", 1e3 * g.rms)));
    s += &format!(", RMS from the line{} {rms} mm", plural(segments.len()));
    if analysis.unassigned > 0 {
        s += &format!(", {} samples in no segment", analysis.unassigned);
    }
    s
}

/// `v` with its sign and `decimals` digits; one that rounds to zero is `+0.00`, never `-0.00`.
fn signed(v: f64, decimals: usize) -> String {
    let scale = 10f64.powi(decimals as i32);
    format!("{:+.decimals$}", (v * scale).round() / scale + 0.0)
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// `a`, `a and b`, `a, b and c`.
fn and_list(items: impl Iterator<Item = String>) -> String {
    let items: Vec<String> = items.collect();
    match items.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => items.concat(),
    }
}
