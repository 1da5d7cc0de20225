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

use crate::error::{Error, Location, Result};
use crate::io::{Column, TableReader};
use crate::units::{Quantity, to_deg};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::Serialize;

/// The report's `format` field.
pub const FORMAT: &str = "tarantula-path-report/1";

/// Below this turn (and above 180 deg minus it) two lines are too parallel to intersect well.
const MIN_CORNER_ANGLE: f64 = 10.0 * std::f64::consts::PI / 180.0;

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

/// Reads a pose table (`frame` or `t_s`, `x_m`, `y_m`, optional `z_m`, optional
/// `qw,qx,qy,qz`, optional `status`). Rows whose status is not `ok` are skipped and counted.
pub fn read_table(mut table: TableReader) -> Result<Path> {
    let loc = || Location::file(table.name()).at_line(1);
    let (key, key_col) = match table.quantity("t", Quantity::Time)? {
        Some(c) => (Key::Time, c),
        None => match table.find("frame") {
            Some(_) => (Key::Frame, table.require("frame")?),
            None => {
                return Err(Error::input(
                    loc(),
                    format!(
                        "needs a 't_s' or 'frame' column (columns are: {})",
                        crate::error::clip_list(table.headers())
                    ),
                ));
            }
        },
    };
    let x = table.require_quantity("x", Quantity::Length)?;
    let y = table.require_quantity("y", Quantity::Length)?;
    let z = table.quantity("z", Quantity::Length)?;
    let quat: Vec<Option<usize>> = ["qw", "qx", "qy", "qz"]
        .iter()
        .map(|c| table.find(c))
        .collect();
    let quat: Option<Vec<Column>> = match quat.iter().filter(|c| c.is_some()).count() {
        0 => None,
        4 => Some(
            ["qw", "qx", "qy", "qz"]
                .iter()
                .map(|c| table.require(c))
                .collect::<Result<_>>()?,
        ),
        _ => {
            return Err(Error::input(
                loc(),
                "an orientation needs all four columns qw,qx,qy,qz",
            ));
        }
    };
    let status = table.find("status");
    let mut samples = Vec::new();
    let mut skipped = 0;
    let mut last_key = f64::NEG_INFINITY;
    while table.next_record()? {
        if let Some(s) = status {
            if table.text(s)? != "ok" {
                skipped += 1;
                continue;
            }
        }
        let k = table.value(&key_col)?;
        if k <= last_key {
            return Err(Error::input(
                table.location().at_field(key_col.header.clone()),
                format!("'{}' must increase: {k} after {last_key}", key_col.header),
            ));
        }
        last_key = k;
        let position = Vector3::new(
            table.value(&x)?,
            table.value(&y)?,
            match &z {
                Some(c) => table.value(c)?,
                None => 0.0,
            },
        );
        let orientation = match &quat {
            None => None,
            Some(c) => {
                let q = nalgebra::Quaternion::new(
                    table.value(&c[0])?,
                    table.value(&c[1])?,
                    table.value(&c[2])?,
                    table.value(&c[3])?,
                );
                if (q.norm() - 1.0).abs() > 1e-3 {
                    return Err(Error::input(
                        table.location().at_field("qw"),
                        format!("quaternion norm is {}, expected 1", q.norm()),
                    ));
                }
                Some(UnitQuaternion::from_quaternion(q))
            }
        };
        samples.push(Sample {
            key: k,
            position,
            orientation,
        });
    }
    Ok(Path {
        key,
        samples,
        skipped,
    })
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

/// Reference values to compare with (the paper's Table 3 "Ideal" row).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Reference {
    /// One length (m) per segment.
    pub lengths: Vec<f64>,
    /// One angle (rad) between each pair of successive segments; one more (last to first)
    /// makes the comparison cyclic, as in Table 3's angle(EF, AB).
    pub angles: Vec<f64>,
}

/// The `format` of a reference document.
pub const REFERENCE_FORMAT: &str = "tarantula-path-reference/1";

impl Reference {
    /// Parses a reference document: `{"format": "tarantula-path-reference/1",
    /// "lengths_m": [..], "angles_deg": [..]}` (any length and angle unit; either array may
    /// be left out).
    pub fn parse(name: &str, text: &str) -> Result<Reference> {
        let value: serde_json::Value = crate::io::parse_json(name, text)?;
        let mut f = crate::document::Fields::new(name, "", value)?;
        let format = f.string("format")?;
        if format != REFERENCE_FORMAT {
            return Err(f.error(
                "format",
                format!("expected '{REFERENCE_FORMAT}', found '{format}'"),
            ));
        }
        let lengths = f
            .opt_quantity_array("lengths", Quantity::Length)?
            .unwrap_or_default();
        let angles = f
            .opt_quantity_array("angles", Quantity::Angle)?
            .unwrap_or_default();
        f.finish()?;
        Ok(Reference { lengths, angles })
    }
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

/// A measured value beside its reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compared {
    /// Reference (SI).
    pub reference: f64,
    /// Measured (SI).
    pub measured: f64,
}

impl Compared {
    /// Measured minus reference.
    pub fn error(&self) -> f64 {
        self.measured - self.reference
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

/// Analyses the path: split, fit, measure.
pub fn analyse(path: &Path, split: &Split) -> Result<Analysis> {
    let s = &path.samples;
    if s.len() < 2 {
        return Err(Error::geometry(format!(
            "the path has {} usable samples; at least 2 are needed",
            s.len()
        )));
    }
    let points: Vec<Vector3<f64>> = s.iter().map(|x| x.position).collect();
    let reach = points
        .iter()
        .map(|p| (p - points[0]).norm())
        .fold(0.0, f64::max);
    if reach <= 1e-12 * points[0].norm().max(1.0) {
        return Err(Error::geometry(format!(
            "all {} samples are at the same place ({:?} m): there is no path",
            points.len(),
            arr(&points[0])
        )));
    }
    let (ranges, excluded) = match split {
        Split::At(times) => {
            if path.key != Key::Time {
                return Err(Error::input(
                    Location::default().at_field("--split-at-s"),
                    "splitting at times needs a time column (t_s), the table has only 'frame'",
                ));
            }
            (time_ranges(s, times)?, vec![false; s.len()])
        }
        Split::Auto {
            tolerance,
            min_length,
        } => auto_ranges(&points, *tolerance, *min_length)?,
    };
    let tolerance = match split {
        Split::Auto { tolerance, .. } => *tolerance,
        Split::At(_) => f64::INFINITY,
    };
    let mut segments = ranges
        .iter()
        .map(|&(a, b)| segment(s, &excluded, a, b))
        .collect::<Result<Vec<_>>>()?;
    for k in 1..segments.len() {
        place_corner(&mut segments, k, tolerance);
    }
    let turns = (1..segments.len())
        .map(|k| turn(&segments, k - 1, k))
        .collect();
    let closing = (segments.len() >= 3).then(|| turn(&segments, segments.len() - 1, 0));
    let assigned: usize = segments.iter().map(|g| g.points).sum();
    let polyline_length = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    Ok(Analysis {
        unassigned: s.len() - assigned,
        excluded,
        segments,
        turns,
        closing,
        polyline_length,
    })
}

/// Compares an analysis with reference lengths and angles.
pub fn evaluate(analysis: &Analysis, reference: &Reference) -> Result<Evaluation> {
    let n = analysis.segments.len();
    let field = || Location::default().at_field("reference");
    if !reference.lengths.is_empty() && reference.lengths.len() != n {
        return Err(Error::input(
            field(),
            format!(
                "{} reference lengths for {n} segments",
                reference.lengths.len()
            ),
        ));
    }
    if let Some(l) = reference
        .lengths
        .iter()
        .find(|l| !(**l > 0.0 && l.is_finite()))
    {
        return Err(Error::input(
            field(),
            format!("reference lengths must be positive, found {l} m"),
        ));
    }
    if let Some(a) = reference.angles.iter().find(|a| !a.is_finite()) {
        return Err(Error::input(
            field(),
            format!("reference angle {a} is not finite"),
        ));
    }
    let cyclic = n >= 3 && reference.angles.len() == n;
    if !reference.angles.is_empty() && reference.angles.len() != n.saturating_sub(1) && !cyclic {
        return Err(Error::input(
            field(),
            format!(
                "{} reference angles for {n} segments: give {} (successive) or {} (also last to first)",
                reference.angles.len(),
                n.saturating_sub(1),
                if n >= 3 { n } else { n.saturating_sub(1) }
            ),
        ));
    }
    let lengths = reference
        .lengths
        .iter()
        .zip(&analysis.segments)
        .map(|(&r, g)| Compared {
            reference: r,
            measured: g.length(),
        })
        .collect();
    let turns = analysis.turns.iter().chain(analysis.closing.iter());
    let angles = reference
        .angles
        .iter()
        .zip(turns)
        .map(|(&r, t)| {
            (
                *t,
                Compared {
                    reference: r,
                    measured: t.angle,
                },
            )
        })
        .collect();
    Ok(Evaluation { lengths, angles })
}

/// Measured vs reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Segment lengths (m), in segment order.
    pub lengths: Vec<Compared>,
    /// Turn angles (rad) with the segments they join.
    pub angles: Vec<(Turn, Compared)>,
}

fn rms(errors: impl Iterator<Item = f64>) -> Option<f64> {
    let (n, s) = errors.fold((0usize, 0.0), |(n, s), e| (n + 1, s + e * e));
    (n > 0).then(|| (s / n as f64).sqrt())
}

/// A fitted 3D line: a point and a unit direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Centroid of the fitted points.
    pub point: Vector3<f64>,
    /// Unit direction (sign arbitrary).
    pub direction: Vector3<f64>,
}

impl Line {
    /// Distance of `p` from the line.
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        let d = p - self.point;
        (d - self.direction * d.dot(&self.direction)).norm()
    }

    /// Orthogonal projection of `p` on the line.
    pub fn project(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.point + self.direction * (p - self.point).dot(&self.direction)
    }
}

/// Least-squares 3D line through points (principal axis of their scatter). Fails when the
/// points have no spread.
pub fn fit_line(points: &[Vector3<f64>]) -> Result<Line> {
    let n = points.len() as f64;
    let point = points.iter().sum::<Vector3<f64>>() / n;
    let mut scatter = Matrix3::zeros();
    for p in points {
        let d = p - point;
        scatter += d * d.transpose();
    }
    let eig = scatter.symmetric_eigen();
    let (i, &largest) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap_or((0, &0.0));
    let spread = (largest / n).sqrt();
    let scale = point.norm().max(1.0);
    if points.len() < 2 || spread <= 1e-9 * scale {
        return Err(Error::geometry(format!(
            "cannot fit a line to {} points spread over {spread:e} m (all at the same place)",
            points.len()
        )));
    }
    Ok(Line {
        point,
        direction: eig.eigenvectors.column(i).into_owned(),
    })
}

/// Sample index ranges `[first, last]` for segments split at the given times.
fn time_ranges(s: &[Sample], times: &[f64]) -> Result<Vec<(usize, usize)>> {
    let field = || Location::default().at_field("--split-at-s");
    if let Some(w) = times.windows(2).find(|w| w[1] <= w[0]) {
        return Err(Error::input(
            field(),
            format!("times must increase: {} after {}", w[1], w[0]),
        ));
    }
    let mut bounds = vec![f64::NEG_INFINITY];
    bounds.extend_from_slice(times);
    bounds.push(f64::INFINITY);
    bounds
        .windows(2)
        .map(|w| {
            let first = s.partition_point(|x| x.key < w[0]);
            let end = s.partition_point(|x| x.key < w[1]);
            if end < first + 2 {
                return Err(Error::input(
                    field(),
                    format!(
                        "the interval from {} s to {} s holds {} samples; a segment needs at least 2",
                        w[0],
                        w[1],
                        end - first
                    ),
                ));
            }
            Ok((first, end - 1))
        })
        .collect()
}

/// Distance of `p` from the segment `a`–`b`.
fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// First and last sample index of a segment.
type Range = (usize, usize);

/// The samples of `a..=b` not excluded.
fn kept(p: &[Vector3<f64>], excluded: &[bool], a: usize, b: usize) -> Vec<Vector3<f64>> {
    (a..=b).filter(|&i| !excluded[i]).map(|i| p[i]).collect()
}

/// Automatic split: recursive split, drop short pieces, merge, move the breaks. Returns the
/// sample ranges and which samples (of dropped pieces) are left out of every fit.
fn auto_ranges(
    p: &[Vector3<f64>],
    tolerance: f64,
    min_length: f64,
) -> Result<(Vec<Range>, Vec<bool>)> {
    if !(tolerance > 0.0 && min_length >= 0.0) {
        return Err(Error::input(
            Location::default().at_field("--tolerance-m"),
            format!(
                "the tolerance must be positive and the minimum length not negative: {tolerance}, {min_length}"
            ),
        ));
    }
    // 1. Recursive split at the farthest sample from the chord; breaks are shared samples.
    let mut breaks = vec![0, p.len() - 1];
    let mut stack = vec![(0, p.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        let far = (a + 1..b)
            .map(|i| (i, segment_distance(&p[i], &p[a], &p[b])))
            .max_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((i, d)) = far {
            if d > tolerance {
                breaks.push(i);
                stack.push((a, i));
                stack.push((i, b));
            }
        }
    }
    breaks.sort_unstable();
    // Disjoint ranges: each break sample starts the next piece.
    let mut ranges: Vec<(usize, usize)> = breaks.windows(2).map(|w| (w[0], w[1] - 1)).collect();
    if let Some(last) = ranges.last_mut() {
        last.1 = p.len() - 1;
    }
    // 2. Drop pieces too short or too sparse to be a segment; their samples are excluded.
    let mut excluded = vec![false; p.len()];
    let extent = |&(a, b): &(usize, usize)| -> f64 {
        let pts = &p[a..=b];
        fit_line(pts).map_or(0.0, |l| {
            let (lo, hi) = pts
                .iter()
                .map(|x| (x - l.point).dot(&l.direction))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
            hi - lo
        })
    };
    ranges.retain(|r| {
        let keep = r.1 >= r.0 + 2 && extent(r) >= min_length;
        if !keep {
            excluded[r.0..=r.1].iter_mut().for_each(|e| *e = true);
        }
        keep
    });
    // 3. Merge neighbours while one line fits their samples within the tolerance (samples
    //    of a dropped piece between them stay excluded).
    // A reversal along one line fits a line too: merge only pieces that travel the same way.
    let chord = |(a, b): (usize, usize)| p[b] - p[a];
    let worst = |(a, m): (usize, usize), (n, b): (usize, usize)| -> Option<f64> {
        if chord((a, m)).dot(&chord((n, b))) <= 0.0 {
            return None;
        }
        let pts = kept(p, &excluded, a, b);
        let line = fit_line(&pts).ok()?;
        let w = pts.iter().map(|x| line.distance(x)).fold(0.0, f64::max);
        (w <= tolerance).then_some(w)
    };
    while let Some((k, _)) = (1..ranges.len())
        .filter_map(|k| worst(ranges[k - 1], ranges[k]).map(|w| (k, w)))
        .min_by(|x, y| x.1.total_cmp(&y.1))
    {
        ranges[k - 1].1 = ranges[k].1;
        ranges.remove(k);
    }
    if ranges.is_empty() {
        return Err(Error::geometry(format!(
            "no straight segment of at least {min_length} m within {tolerance} m was found"
        )));
    }
    // 4. Move each break between touching segments to the least-squares best sample.
    for _ in 0..10 {
        let mut moved = false;
        for k in 1..ranges.len() {
            let ((a, m), (n, b)) = (ranges[k - 1], ranges[k]);
            if n != m + 1 {
                continue;
            }
            let lines = (
                fit_line(&kept(p, &excluded, a, m)),
                fit_line(&kept(p, &excluded, n, b)),
            );
            let (Ok(l0), Ok(l1)) = lines else { continue };
            if l0.direction.cross(&l1.direction).norm() < MIN_CORNER_ANGLE.sin() {
                // Near-parallel (a reversal): distances cannot place the break; keep it at
                // the turning sample the split found.
                continue;
            }
            let cost = |l: &Line, i: usize| {
                if excluded[i] {
                    0.0
                } else {
                    l.distance(&p[i]).powi(2)
                }
            };
            let (mut left, mut right) = (0.0, (a..=b).map(|i| cost(&l1, i)).sum::<f64>());
            let mut best = (f64::INFINITY, n);
            for s in a..=b {
                // Candidate: samples a..s-1 on line 0, s..=b on line 1, 3 or more on each.
                if s >= a + 3 && s + 2 <= b && left + right < best.0 {
                    best = (left + right, s);
                }
                left += cost(&l0, s);
                right -= cost(&l1, s);
            }
            if best.1 != n {
                ranges[k - 1].1 = best.1 - 1;
                ranges[k].0 = best.1;
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    Ok((ranges, excluded))
}

/// The segment of the kept samples of `a..=b`, fitted and oriented from first to last.
fn segment(s: &[Sample], excluded: &[bool], a: usize, b: usize) -> Result<Segment> {
    let idx: Vec<usize> = (a..=b).filter(|&i| !excluded[i]).collect();
    let pts: Vec<Vector3<f64>> = idx.iter().map(|&i| s[i].position).collect();
    let line = fit_line(&pts)?;
    let (sum2, max) = pts.iter().fold((0.0, 0.0f64), |(s2, m), p| {
        let d = line.distance(p);
        (s2 + d * d, m.max(d))
    });
    let (i0, i1) = (idx[0], idx[idx.len() - 1]);
    let start = line.project(&s[i0].position);
    let end = line.project(&s[i1].position);
    let sign = if (end - start).dot(&line.direction) < 0.0 {
        -1.0
    } else {
        1.0
    };
    let rotation = match (s[i0].orientation, s[i1].orientation) {
        (Some(q0), Some(q1)) => Some(q0.angle_to(&q1)),
        _ => None,
    };
    Ok(Segment {
        first: a,
        last: b,
        points: pts.len(),
        centroid: line.point,
        direction: line.direction * sign,
        start,
        end,
        start_kind: EndKind::Sample,
        end_kind: EndKind::Sample,
        rms: (sum2 / pts.len() as f64).sqrt(),
        max,
        rotation,
    })
}

/// Where segments k-1 and k meet (lines closer than `tolerance`, not near-parallel), moves
/// their shared end to the lines' closest points.
fn place_corner(segments: &mut [Segment], k: usize, tolerance: f64) {
    let (g0, g1) = (&segments[k - 1], &segments[k]);
    let (d0, d1) = (g0.direction, g1.direction);
    let c = d0.dot(&d1);
    let sin2 = 1.0 - c * c;
    if sin2 < MIN_CORNER_ANGLE.sin().powi(2) {
        return;
    }
    // Closest points p0 + s d0 and p1 + t d1.
    let w = g0.centroid - g1.centroid;
    let (e, f) = (d0.dot(&w), d1.dot(&w));
    let s = (c * f - e) / sin2;
    let t = (f - c * e) / sin2;
    let q0 = g0.centroid + d0 * s;
    let q1 = g1.centroid + d1 * t;
    let tolerance = if tolerance.is_finite() {
        tolerance
    } else {
        // Time splits have no tolerance: accept lines that meet within their own scatter.
        3.0 * (g0.rms.max(g1.rms)) + 1e-9
    };
    if (q0 - q1).norm() > tolerance {
        return;
    }
    segments[k - 1].end = q0;
    segments[k - 1].end_kind = EndKind::Corner;
    segments[k].start = q1;
    segments[k].start_kind = EndKind::Corner;
}

fn turn(segments: &[Segment], from: usize, to: usize) -> Turn {
    let c = segments[from]
        .direction
        .dot(&segments[to].direction)
        .clamp(-1.0, 1.0);
    Turn {
        from,
        to,
        angle: c.acos(),
    }
}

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

fn arr(v: &Vector3<f64>) -> [f64; 3] {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::deg;

    fn path(points: &[Vector3<f64>]) -> Path {
        Path {
            key: Key::Time,
            samples: points
                .iter()
                .enumerate()
                .map(|(i, p)| Sample {
                    key: i as f64 * 0.1,
                    position: *p,
                    orientation: None,
                })
                .collect(),
            skipped: 0,
        }
    }

    fn polyline(corners: &[Vector3<f64>], step: f64) -> Vec<Vector3<f64>> {
        let mut out = vec![corners[0]];
        for w in corners.windows(2) {
            let n = ((w[1] - w[0]).norm() / step).ceil() as usize;
            out.extend((1..=n).map(|i| w[0] + (w[1] - w[0]) * (i as f64 / n as f64)));
        }
        out
    }

    #[test]
    fn exact_l_path_has_exact_lengths_and_turn() {
        let pts = polyline(
            &[
                Vector3::zeros(),
                Vector3::new(0.0, 4.0, 0.0),
                Vector3::new(1.0, 4.0, 0.0),
            ],
            0.1,
        );
        let split = Split::Auto {
            tolerance: 0.01,
            min_length: 0.05,
        };
        let a = analyse(&path(&pts), &split).unwrap();
        assert_eq!(a.segments.len(), 2);
        assert!((a.segments[0].length() - 4.0).abs() < 1e-9);
        assert!((a.segments[1].length() - 1.0).abs() < 1e-9);
        assert!((a.turns[0].angle - deg(90.0)).abs() < 1e-9);
        assert_eq!(a.segments[0].end_kind, EndKind::Corner);
        assert_eq!(a.unassigned, 0);
    }

    #[test]
    fn reversal_is_split() {
        let pts = polyline(
            &[
                Vector3::zeros(),
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::new(0.2, 0.0, 0.0),
            ],
            0.05,
        );
        let split = Split::Auto {
            tolerance: 0.01,
            min_length: 0.05,
        };
        let a = analyse(&path(&pts), &split).unwrap();
        assert_eq!(a.segments.len(), 2);
        assert!((a.turns[0].angle - deg(180.0)).abs() < 1e-6, "{:?}", a);
        assert!(
            (a.total_distance() - 1.8).abs() < 0.06,
            "{}",
            a.total_distance()
        );
    }

    #[test]
    fn degenerate_inputs_are_reported() {
        let same = vec![Vector3::new(1.0, 2.0, 3.0); 5];
        let split = Split::Auto {
            tolerance: 0.01,
            min_length: 0.0,
        };
        let e = analyse(&path(&same), &split).unwrap_err().to_string();
        assert!(e.contains("same place") || e.contains("no straight"), "{e}");
        let e = analyse(&path(&same[..1]), &split).unwrap_err().to_string();
        assert!(e.contains("1 usable samples"), "{e}");
        let line = polyline(&[Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0)], 0.1);
        let e = analyse(&path(&line), &Split::At(vec![0.05]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("at least 2"), "{e}");
    }

    #[test]
    fn line_fit_recovers_direction() {
        let d = Vector3::new(1.0, 2.0, -2.0) / 3.0;
        let pts: Vec<_> = (0..10)
            .map(|i| Vector3::new(1.0, 1.0, 1.0) + d * i as f64)
            .collect();
        let l = fit_line(&pts).unwrap();
        assert!((l.direction.dot(&d).abs() - 1.0).abs() < 1e-12);
        assert!(l.distance(&pts[3]) < 1e-12);
    }
}
