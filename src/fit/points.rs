//! The axis of points alone: a circle's (revolute) or a line's (prismatic), its residuals,
//! uncertainties and sign (the right-hand rule for increasing joint values), and the points'
//! order and angles about it.

use super::*;

impl AxisFit {
    /// A point's orthogonal distance from the fitted circle or line in units of the noise.
    pub(super) fn distance(&self, p: &Vector3<f64>) -> f64 {
        let d = match self.radius {
            Some(r) => Circle {
                centre: self.point,
                normal: self.direction,
                radius: r,
            }
            .distance(p),
            None => line_distance(&self.point, &self.direction, p),
        };
        d / self.noise.max(1e-300)
    }
}

pub(super) fn plane_of(points: &[Vector3<f64>], s: &Spread) -> Plane {
    Plane {
        normal: s.axis(2),
        point: s.centroid,
        rms: s.singular_values[2] / (points.len() as f64).sqrt(),
    }
}

pub(super) fn fit_circle_axis(points: &[Vector3<f64>], s: &Spread) -> Result<AxisFit> {
    Ok(axis_of_circle(points, s, &circle_in(points, s)?))
}

/// The axis of a fitted circle with its uncertainties.
pub(super) fn axis_of_circle(points: &[Vector3<f64>], s: &Spread, f: &CircleFit) -> AxisFit {
    let c = f.circle;
    let (rms, max) = residual_stats(points.iter().map(|p| c.distance(p)));
    let cov = &f.covariance;
    let t1 = any_perpendicular(&c.normal);
    let t2 = c.normal.cross(&t1);
    let cc = cov.fixed_view::<3, 3>(0, 0);
    let perp = (t1.dot(&(cc * t1)) + t2.dot(&(cc * t2))).max(0.0).sqrt();
    let along = c.normal.dot(&(cc * c.normal)).max(0.0).sqrt();
    AxisFit {
        kind: JointKind::Revolute,
        kind_reason: String::new(),
        direction: c.normal,
        point: c.centre,
        radius: Some(c.radius),
        radius_sigma: Some(cov[(5, 5)].max(0.0).sqrt()),
        span: 0.0,
        n_points: points.len(),
        n_used: points.len(),
        rms,
        max,
        singular_values: s.singular_values,
        plane: plane_of(points, s),
        noise: f.noise,
        direction_sigma: (cov[(3, 3)] + cov[(4, 4)]).max(0.0).sqrt(),
        position_sigma: perp,
        along_sigma: along,
        orientation_noise: None,
        rejected: Vec::new(),
        sign_from: "point order",
        motion: None,
        noise_dof: (2 * points.len()).saturating_sub(6).max(1) as f64,
        orientation_noise_dof: 0.0,
        residuals: Vec::new(),
        sample_dof: 2.0,
    }
}

pub(super) fn fit_line_axis(points: &[Vector3<f64>], s: &Spread) -> Result<AxisFit> {
    let n = points.len();
    let line = Line::principal(s);
    let (c, dir) = (line.point, line.direction);
    let (ss, rss) = points
        .par_iter()
        .fold(
            || (0.0, 0.0),
            |(ss, rss), p| {
                let d = p - c;
                let t = d.dot(&dir);
                (ss + t * t, rss + (d - t * dir).norm_squared())
            },
        )
        .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    let (rms, max) = residual_stats(points.iter().map(|p| line.distance(p)));
    let noise_dof = (2 * n).saturating_sub(4).max(1) as f64;
    let noise2 = rss / noise_dof;
    Ok(AxisFit {
        kind: JointKind::Prismatic,
        kind_reason: String::new(),
        direction: dir,
        point: c,
        radius: None,
        radius_sigma: None,
        span: 0.0,
        n_points: n,
        n_used: n,
        rms,
        max,
        singular_values: s.singular_values,
        plane: plane_of(points, s),
        noise: noise2.sqrt(),
        direction_sigma: (2.0 * noise2 / ss).sqrt(),
        position_sigma: (2.0 * noise2 / n as f64).sqrt(),
        along_sigma: 0.0,
        orientation_noise: None,
        rejected: Vec::new(),
        sign_from: "point order",
        motion: None,
        noise_dof,
        orientation_noise_dof: 0.0,
        residuals: Vec::new(),
        sample_dof: 2.0,
    })
}

pub(super) fn residual_stats(d: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut n, mut s, mut m) = (0usize, 0.0, 0.0f64);
    for x in d {
        n += 1;
        s += x * x;
        m = m.max(x);
    }
    ((s / n.max(1) as f64).sqrt(), m)
}

/// Signs the direction so that the joint value increases with the motion (right-hand rule for
/// a revolute joint), from the least-squares slope over all points; sets the span.
pub(super) fn orient(fit: &mut AxisFit, points: &[Vector3<f64>], values: Option<&[f64]>) {
    let order = order_of(points.len(), values);
    let key = |k: usize, i: usize| values.map_or(k as f64, |v| v[i]);
    // Position of each point along the motion: unwrapped angle or distance along the line.
    let mut pos = Vec::with_capacity(points.len());
    match fit.kind {
        JointKind::Revolute => {
            let angles = match &fit.motion {
                Some(m) => m.clone(),
                None => position_angles(fit, points),
            };
            let unwrapped = unwrap_in_order(&angles, &order);
            pos.extend(order.iter().map(|&i| unwrapped[i]));
        }
        JointKind::Prismatic => {
            for &i in &order {
                pos.push((points[i] - fit.point).dot(&fit.direction));
            }
        }
    }
    let n = pos.len() as f64;
    let (mk, mp) = order
        .iter()
        .enumerate()
        .fold((0.0, 0.0), |(a, b), (k, &i)| (a + key(k, i), b + pos[k]));
    let (mk, mp) = (mk / n, mp / n);
    let slope: f64 = order
        .iter()
        .enumerate()
        .map(|(k, &i)| (key(k, i) - mk) * (pos[k] - mp))
        .sum();
    if slope < 0.0 {
        fit.direction = -fit.direction;
        if let Some(m) = &mut fit.motion {
            m.iter_mut().for_each(|a| *a = -*a);
        }
    }
    let (lo, hi) = pos
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    fit.span = match fit.kind {
        JointKind::Revolute => (hi - lo).min(std::f64::consts::TAU),
        JointKind::Prismatic => hi - lo,
    };
}

/// The sample indices in the order of `values` (input order without them).
pub(super) fn order_of(n: usize, values: Option<&[f64]>) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    if let Some(v) = values {
        order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    }
    order
}

/// Angles unwrapped along `order` (each within half a turn of the one before), in sample order.
pub(crate) fn unwrap_in_order(angles: &[f64], order: &[usize]) -> Vec<f64> {
    let mut out = angles.to_vec();
    let mut prev: Option<f64> = None;
    for &i in order {
        let a = match prev {
            None => angles[i],
            Some(p) => p + crate::units::wrap_pi(angles[i] - p),
        };
        out[i] = a;
        prev = Some(a);
    }
    out
}

/// Each point's angle about the fitted axis (right-handed about its direction), not unwrapped.
pub(super) fn position_angles(fit: &AxisFit, points: &[Vector3<f64>]) -> Vec<f64> {
    let u = any_perpendicular(&fit.direction);
    let w = fit.direction.cross(&u);
    points
        .iter()
        .map(|p| {
            let d = p - fit.point;
            d.dot(&w).atan2(d.dot(&u))
        })
        .collect()
}
