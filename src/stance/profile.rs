//! A terrain cross-section in the trunk's frontal plane: a polyline `(lateral, z)` from left to
//! right (m), vertical steps allowed, each segment a pavement a wheel may stand on or not.

use crate::error::{Error, Location, Result};
use crate::io::TableReader;
use crate::units::Quantity;
use crate::workspace::Drain;
use nalgebra::Vector2;

/// A cross-section.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The vertices, lateral coordinate non-decreasing (m).
    pub points: Vec<Vector2<f64>>,
    /// Per segment: whether a wheel may stand on it.
    pub pavement: Vec<bool>,
    /// Height the trunk must stay below, if any (m).
    pub ceiling: Option<f64>,
}

/// Depth of the parametric drain's centre channel, as a fraction of the drain's depth (the
/// paper gives none; the wheels never stand in the channel, so it only shapes the drawing).
pub const CHANNEL_DEPTH: f64 = 0.5;

impl Profile {
    /// A polyline profile; segments steeper than `max_slope` (rad) are walls, not pavements.
    /// Consecutive collinear segments are merged. `source` names the data in messages.
    pub fn from_points(
        source: &Location,
        points: &[Vector2<f64>],
        max_slope: f64,
        ceiling: Option<f64>,
    ) -> Result<Self> {
        if points.len() < 2 {
            return Err(Error::input(
                source.clone(),
                format!("a profile needs at least 2 points, found {}", points.len()),
            ));
        }
        let mut kept: Vec<Vector2<f64>> = vec![points[0]];
        for (i, p) in points.iter().enumerate().skip(1) {
            let last = kept[kept.len() - 1];
            if p.x < last.x {
                return Err(Error::input(
                    source.clone(),
                    format!(
                        "point {} ({:.6}, {:.6}) m goes back left of the one before ({:.6}, {:.6}) m: the profile must run from left to right (vertical steps are fine)",
                        i + 1,
                        p.x,
                        p.y,
                        last.x,
                        last.y
                    ),
                ));
            }
            if (p - last).norm() == 0.0 {
                continue;
            }
            if kept.len() >= 2 {
                let before = kept[kept.len() - 2];
                let (d1, d2) = ((last - before).normalize(), (p - last).normalize());
                if (d1.x * d2.y - d1.y * d2.x).abs() < 1e-12 && d1.dot(&d2) > 0.0 {
                    let n = kept.len();
                    kept[n - 1] = *p;
                    continue;
                }
            }
            kept.push(*p);
        }
        if kept.len() < 2 {
            return Err(Error::input(
                source.clone(),
                "the profile's points all coincide",
            ));
        }
        let pavement = kept
            .windows(2)
            .map(|w| {
                let d = w[1] - w[0];
                d.x > 0.0 && d.y.abs().atan2(d.x) <= max_slope + 1e-12
            })
            .collect();
        Ok(Profile {
            points: kept,
            pavement,
            ceiling,
        })
    }

    /// The paper's drain (Fig. 1b/2): walls `width` apart and `depth` high, pavements sloping
    /// down by `psi` (rad) toward a centre channel `channel` wide. The channel's lips are at
    /// z = 0; the trunk must stay below the walls' top.
    pub fn drain(d: &Drain, psi: f64) -> Result<Self> {
        let (hw, hc) = (0.5 * d.width, 0.5 * d.channel);
        let rise = (hw - hc) * psi.tan();
        let bottom = -CHANNEL_DEPTH * d.depth;
        let points = [
            (-hw, d.depth),
            (-hw, rise),
            (-hc, 0.0),
            (-hc, bottom),
            (hc, bottom),
            (hc, 0.0),
            (hw, rise),
            (hw, d.depth),
        ]
        .map(|(x, z)| Vector2::new(x, z));
        let mut p = Profile::from_points(
            &Location::default().at_field("--drain-m"),
            &points,
            std::f64::consts::FRAC_PI_2 - 1e-6,
            Some(d.depth),
        )?;
        // the channel floor carries water, not wheels
        let floor = p.points.iter().position(|q| q.y == bottom).unwrap_or(0);
        if let Some(s) = p.pavement.get_mut(floor) {
            *s = false;
        }
        Ok(p)
    }

    /// Reads a polyline from a CSV table: a lateral column `x_<unit>` or `y_<unit>` and
    /// `z_<unit>` (any length unit), one row per vertex from left to right.
    pub fn read(path: &str, max_slope: f64, ceiling: Option<f64>) -> Result<Self> {
        let mut t = TableReader::open(Some(path))?;
        let lateral = match t.quantity("x", Quantity::Length)? {
            Some(c) => c,
            None => t.require_quantity("y", Quantity::Length)?,
        };
        let z = t.require_quantity("z", Quantity::Length)?;
        let mut points = Vec::new();
        let mut last_line = 1;
        while t.next_record()? {
            let p = Vector2::new(t.value(&lateral)?, t.value(&z)?);
            if let Some(prev) = points.last() {
                let prev: &Vector2<f64> = prev;
                if p.x < prev.x {
                    return Err(Error::input(
                        t.location().at_field(lateral.header.clone()),
                        format!(
                            "{} m is left of the previous point's {} m: the profile must run from left to right (vertical steps are fine)",
                            p.x, prev.x
                        ),
                    ));
                }
            }
            points.push(p);
            last_line = t.line();
        }
        Profile::from_points(
            &Location::file(t.name()).at_line(last_line),
            &points,
            max_slope,
            ceiling,
        )
    }

    /// The segments, with their index.
    pub fn segments(&self) -> impl Iterator<Item = (usize, Vector2<f64>, Vector2<f64>)> + '_ {
        self.points
            .windows(2)
            .enumerate()
            .map(|(i, w)| (i, w[0], w[1]))
    }

    /// The smallest distance between the segment `p`-`q` and the profile (0 if they meet).
    pub fn distance_to_segment(&self, p: &Vector2<f64>, q: &Vector2<f64>) -> f64 {
        self.closest_to_segment(p, q).0
    }

    /// The smallest distance between the segment `p`-`q` and the profile, with the nearest
    /// points on the segment and on the profile.
    pub fn closest_to_segment(
        &self,
        p: &Vector2<f64>,
        q: &Vector2<f64>,
    ) -> (f64, Vector2<f64>, Vector2<f64>) {
        self.segments()
            .map(|(_, a, b)| segment_closest(p, q, &a, &b))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .unwrap_or((f64::INFINITY, *p, *p))
    }

    /// The smallest distance of a point from the profile.
    pub fn distance_to_point(&self, p: &Vector2<f64>) -> f64 {
        self.distance_to_segment(p, p)
    }

    /// Whether the segment `p`-`q` meets the profile farther than `tolerance` (m) from its end
    /// `q` (where a leg touches the ground).
    pub fn crossed_before(&self, p: &Vector2<f64>, q: &Vector2<f64>, tolerance: f64) -> bool {
        let d = q - p;
        let len = d.norm();
        if len <= tolerance {
            return false;
        }
        let cut = q - d * (tolerance / len);
        self.distance_to_segment(p, &cut) <= 0.0
    }

    /// The highest point of the profile over the lateral range `[x0, x1]` (m).
    pub fn highest_over(&self, x0: f64, x1: f64) -> f64 {
        let mut top = f64::NEG_INFINITY;
        for (_, a, b) in self.segments() {
            if b.x < x0 || a.x > x1 {
                continue;
            }
            for x in [x0.max(a.x), x1.min(b.x)] {
                let z = if b.x > a.x {
                    a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x)
                } else {
                    a.y.max(b.y)
                };
                top = top.max(z);
            }
        }
        top
    }

    /// Lateral and height extents `(xmin, xmax, zmin, zmax)`.
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        let xs = self.points.iter().map(|p| p.x);
        let zs = self.points.iter().map(|p| p.y);
        (
            xs.clone().fold(f64::INFINITY, f64::min),
            xs.fold(f64::NEG_INFINITY, f64::max),
            zs.clone().fold(f64::INFINITY, f64::min),
            zs.fold(f64::NEG_INFINITY, f64::max),
        )
    }
}

/// Distance between segments `p`-`q` and `a`-`b` (0 when they cross), with the nearest
/// points on each.
fn segment_closest(
    p: &Vector2<f64>,
    q: &Vector2<f64>,
    a: &Vector2<f64>,
    b: &Vector2<f64>,
) -> (f64, Vector2<f64>, Vector2<f64>) {
    let cross = |u: Vector2<f64>, v: Vector2<f64>| u.x * v.y - u.y * v.x;
    let (d1, d2) = (q - p, b - a);
    let denom = cross(d1, d2);
    if denom != 0.0 {
        let t = cross(a - p, d2) / denom;
        let s = cross(a - p, d1) / denom;
        if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s) {
            let x = p + d1 * t;
            return (0.0, x, x);
        }
    }
    let on = |x: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| {
        let d = b - a;
        let l2 = d.norm_squared();
        let t = if l2 > 0.0 {
            ((x - a).dot(&d) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        a + d * t
    };
    let candidates = [
        (*p, on(p, a, b)),
        (*q, on(q, a, b)),
        (on(a, p, q), *a),
        (on(b, p, q), *b),
    ];
    candidates
        .into_iter()
        .map(|(x, y)| ((x - y).norm(), x, y))
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .unwrap_or((f64::INFINITY, *p, *a))
}
