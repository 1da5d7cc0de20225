//! Outlier rejection for the axis fits: least median of squares over minimal samples for a
//! start, then the inliers of the fitted model by a cut at a fixed number of noise sigmas.
//!
//! Both the search and the cut measure a point by its orthogonal distance to the model, whose
//! two components (radial and out-of-plane for a circle, the two across a line) make it a
//! Rayleigh variable under isotropic Gaussian noise: the median distance is 1.1774 sigma and a
//! distance beyond `c` sigma has probability exp(-c^2 / 2).

use super::{Circle, circle_in, fit_line_axis, line_distance, spread};
use crate::dh::JointKind;
use crate::error::{Error, Result};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};

/// The probability that the cut rejects a good point (nominal, Gaussian noise).
pub const REJECT_LEVEL: f64 = 0.002;
/// Median of a 2-dof Rayleigh distance in units of the per-coordinate sigma.
const RAYLEIGH_MEDIAN: f64 = 1.177_410_022_515_474_7;
/// Minimal samples tried by the search.
const SAMPLES: usize = 500;
/// Refits at most.
const ROUNDS: usize = 20;

/// The indices of the points that agree with the best model of `kind`.
///
/// 1. Least median of squares over random minimal samples (3 points for a circle, 2 for a
///    line): the model whose median distance over the other points is least, and from it the
///    noise scale median / 1.1774, times Rousseeuw's small-sample factor 1 + 5 / (n - sample
///    size).
/// 2. Inliers within the cut; the model refitted to them with the noise sigma of its own
///    residuals (sum of squares over 2 m - parameters), the cut (the F(2, dof) quantile that
///    rejects a good point with probability [`REJECT_LEVEL`], 3.53 sigma for large m) repeated
///    with it over all points, until the inliers no longer change.
pub fn inliers(points: &[Vector3<f64>], kind: JointKind) -> Result<Vec<usize>> {
    let n = points.len();
    let (sample, minimal) = match kind {
        JointKind::Revolute => (3, 4),
        JointKind::Prismatic => (2, 3),
    };
    if n < minimal {
        return Err(Error::geometry(format!(
            "a {} fit needs at least {minimal} points, found {n}",
            kind.name()
        )));
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x7a7a_2019);
    // Rank candidates on at most 2000 evenly spread points.
    let step = (n / 2000).max(1);
    let probe: Vec<Vector3<f64>> = points.iter().step_by(step).copied().collect();
    let scale = spread(points).singular_values[0] / (n as f64).sqrt();
    let mut best: Option<(f64, Model)> = None;
    let mut dist = vec![0.0; probe.len()];
    for _ in 0..SAMPLES {
        let i = rng.random_range(0..n);
        let j = rng.random_range(0..n);
        let k = rng.random_range(0..n);
        let Some(m) = Model::through(kind, &points[i], &points[j], &points[k], scale) else {
            continue;
        };
        for (d, p) in dist.iter_mut().zip(&probe) {
            *d = m.distance(p);
        }
        // The sample's own points lie on the model: the median of the others.
        let own = if step == 1 { sample } else { 0 };
        let med = order_statistic(&mut dist, (probe.len() + own) / 2);
        if best.as_ref().is_none_or(|(b, _)| med < *b) {
            best = Some((med, m));
        }
    }
    let Some((med, mut model)) = best else {
        return Err(Error::geometry(format!(
            "no {} could be formed from samples of the {n} points",
            word(kind)
        )));
    };
    let floor = 1e-12 * (1.0 + scale);
    let small_sample = 1.0 + 5.0 / (n - sample) as f64;
    let mut threshold = (cut(f64::INFINITY) * small_sample * med / RAYLEIGH_MEDIAN).max(floor);
    let mut inliers: Vec<usize> = Vec::new();
    for _ in 0..ROUNDS {
        let next: Vec<usize> = (0..n)
            .filter(|&i| model.distance(&points[i]) <= threshold)
            .collect();
        if next.len() < minimal {
            return Err(Error::geometry(format!(
                "only {} of the {n} points lie within {threshold:.3e} m of the best {} (at least {minimal} needed): the points do not follow one {}",
                next.len(),
                word(kind),
                word(kind)
            )));
        }
        if next == inliers {
            break;
        }
        inliers = next;
        let sub: Vec<Vector3<f64>> = inliers.iter().map(|&i| points[i]).collect();
        let s = spread(&sub);
        let noise;
        (model, noise) = match kind {
            JointKind::Revolute => {
                let f = circle_in(&sub, &s)?;
                (Model::Circle(f.circle), f.noise)
            }
            JointKind::Prismatic => {
                let f = fit_line_axis(&sub, &s)?;
                (Model::Line(f.point, f.direction), f.noise)
            }
        };
        let dof = (2 * sub.len()).saturating_sub(2 * minimal - 2).max(1) as f64;
        threshold = (cut(dof) * noise).max(floor);
    }
    Ok(inliers)
}

/// The cut in units of the estimated noise sigma when that estimate has `dof` degrees of
/// freedom: a good point's squared distance over 2 sigma^2 follows F(2, dof), whose upper
/// [`REJECT_LEVEL`] quantile has a closed form; sqrt(-2 ln level) = 3.53 for an exact sigma.
fn cut(dof: f64) -> f64 {
    if dof.is_finite() {
        (dof * (REJECT_LEVEL.powf(-2.0 / dof) - 1.0)).sqrt()
    } else {
        (-2.0 * REJECT_LEVEL.ln()).sqrt()
    }
}

/// The model's name for messages.
fn word(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Revolute => "circle",
        JointKind::Prismatic => "line",
    }
}

/// A candidate model of the search.
enum Model {
    Circle(Circle),
    Line(Vector3<f64>, Vector3<f64>),
}

impl Model {
    /// The circle through three points or the line through the first two; `None` when they
    /// are degenerate at `scale`.
    fn through(
        kind: JointKind,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        c: &Vector3<f64>,
        scale: f64,
    ) -> Option<Model> {
        match kind {
            JointKind::Prismatic => {
                let d = b - a;
                (d.norm() > 1e-9 * scale).then(|| Model::Line(*a, d.normalize()))
            }
            JointKind::Revolute => {
                let (u, v) = (a - c, b - c);
                let w = u.cross(&v);
                let w2 = w.norm_squared();
                if w2 <= 1e-18 * scale.powi(4) {
                    return None;
                }
                let centre =
                    c + (u.norm_squared() * v - v.norm_squared() * u).cross(&w) / (2.0 * w2);
                Some(Model::Circle(Circle {
                    centre,
                    normal: w / w2.sqrt(),
                    radius: (a - centre).norm(),
                }))
            }
        }
    }

    fn distance(&self, p: &Vector3<f64>) -> f64 {
        match self {
            Model::Circle(c) => c.distance(p),
            Model::Line(c, d) => line_distance(c, d, p),
        }
    }
}

/// The `k`-th smallest value (0-based, clamped to the last).
fn order_statistic(v: &mut [f64], k: usize) -> f64 {
    let k = k.min(v.len() - 1);
    let (_, m, _) = v.select_nth_unstable_by(k, f64::total_cmp);
    *m
}
