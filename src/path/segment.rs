//! Splitting a path into straight segments and fitting a 3D line to each
//! ([`crate::fit::fit_line`]), their ends placed at the corners where successive lines meet.

use super::report::arr;
use super::{Analysis, EndKind, Key, Path, Sample, Segment, Split, Turn};
use crate::error::{Error, Location, Result};
use crate::fit::{Line, fit_line};
use nalgebra::Vector3;

/// Below this turn (and above 180 deg minus it) two lines are too parallel to intersect well.
const MIN_CORNER_ANGLE: f64 = 10.0 * std::f64::consts::PI / 180.0;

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
