//! The least-squares 3D line through points: the principal axis of their scatter (the u1 of
//! Eq. 14), which both a prismatic joint's axis and a path's straight segments are.

use super::{Spread, spread};
use crate::error::{Error, Result};
use nalgebra::Vector3;

/// A fitted 3D line: a point and a unit direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Centroid of the fitted points.
    pub point: Vector3<f64>,
    /// Unit direction (sign arbitrary).
    pub direction: Vector3<f64>,
}

impl Line {
    /// The principal axis of a spread: through the centroid along the largest spread.
    pub fn principal(s: &Spread) -> Line {
        Line {
            point: s.centroid,
            direction: s.axis(0),
        }
    }

    /// Distance of `p` from the line.
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        line_distance(&self.point, &self.direction, p)
    }

    /// Orthogonal projection of `p` on the line.
    pub fn project(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.point + self.direction * (p - self.point).dot(&self.direction)
    }
}

/// Least-squares 3D line through points. Fails when the points have no spread.
pub fn fit_line(points: &[Vector3<f64>]) -> Result<Line> {
    let s = spread(points);
    let rms_spread = s.singular_values[0] / (points.len().max(1) as f64).sqrt();
    let scale = s.centroid.norm().max(1.0);
    if points.len() < 2 || rms_spread <= 1e-9 * scale {
        return Err(Error::geometry(format!(
            "cannot fit a line to {} points spread over {rms_spread:e} m (all at the same place)",
            points.len()
        )));
    }
    Ok(Line::principal(&s))
}

/// Distance of `p` from the line through `c` along the unit `dir`.
#[inline]
pub(super) fn line_distance(c: &Vector3<f64>, dir: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
    let d = p - c;
    (d - d.dot(dir) * dir).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn points_at_one_place_have_no_line() {
        let pts = vec![Vector3::new(2.0, -1.0, 0.5); 5];
        assert!(fit_line(&pts).is_err());
        assert!(fit_line(&pts[..1]).is_err());
    }
}
