//! Outlier rejection for the axis fits: least median of squares over minimal samples for a
//! start, then the inliers of the fitted model by a cut at a fixed number of noise sigmas.
//!
//! Both the search and the cut measure a point by its orthogonal distance to the model, whose
//! two components (radial and out-of-plane for a circle, the two across a line) make it a
//! Rayleigh variable under isotropic Gaussian noise: the median distance is 1.1774 sigma and a
//! distance beyond `c` sigma has probability exp(-c^2 / 2).

use super::pose::{self, PoseAxisFit};
use super::{Circle, circle_in, fit_line_axis, line_distance, spread};
use crate::dh::JointKind;
use crate::error::{Error, Result};
use nalgebra::{UnitQuaternion, Vector3};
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

/// Median of a 3-component distance (a Maxwell variable) in units of the per-component sigma.
const MAXWELL_MEDIAN: f64 = 1.538_172_254_955_37;

/// The cut in sigmas of a 3-component residual that rejects a good one with probability
/// [`REJECT_LEVEL`] (the square root of the chi-square(3) quantile).
fn cut3() -> f64 {
    super::stats::chi2_quantile_upper(REJECT_LEVEL, 3.0).sqrt()
}

/// The samples of a revolute sweep whose position and orientation both agree with the pose
/// fit, and that fit.
///
/// 1. Orientations: least median of squares over pairs of samples, each pair's relative
///    rotation giving an axis; a sample's distance is the rotation left after its best turn
///    about that axis (two components: median 1.1774 sigma). Samples within the cut.
/// 2. Positions: from those samples' axis and angles, least median of squares over pairs of
///    samples (each pair places the axis and the marker's offset); three-component distances
///    (Maxwell median 1.5382 sigma). Samples within the cut.
/// 3. The pose fit of the samples that pass both, then every sample's position and orientation
///    residual at its best angle against the fit's two sigmas, cut at the chi-square(3)
///    quantile of [`REJECT_LEVEL`], refitted until the set no longer changes.
pub fn pose_inliers(
    points: &[Vector3<f64>],
    rotations: &[UnitQuaternion<f64>],
) -> Result<(PoseAxisFit, Vec<usize>)> {
    let n = points.len();
    if n < 4 {
        return Err(Error::geometry(format!(
            "a robust revolute fit of poses needs at least 4 samples, found {n}"
        )));
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x7a7a_2023);
    let small_sample = 1.0 + 5.0 / (n - 2) as f64;
    // 1. Orientations.
    let mut best: Option<(f64, Vector3<f64>, UnitQuaternion<f64>)> = None;
    let mut dist = vec![0.0; n];
    for _ in 0..SAMPLES {
        let (i, j) = (rng.random_range(0..n), rng.random_range(0..n));
        let rel = rotations[j] * rotations[i].inverse();
        let Some((axis, angle)) = rel.axis_angle() else {
            continue;
        };
        if angle < 1e-9 {
            continue;
        }
        let u = axis.into_inner();
        for (d, r) in dist.iter_mut().zip(rotations) {
            *d = turn_residual(&u, &rotations[i], r);
        }
        let med = order_statistic(&mut dist, n / 2);
        if best.as_ref().is_none_or(|(b, _, _)| med < *b) {
            best = Some((med, u, rotations[i]));
        }
    }
    let Some((med, u, reference)) = best else {
        return Err(Error::geometry(format!(
            "the {n} orientations do not turn: no two of them differ"
        )));
    };
    let sigma_r = (small_sample * med / RAYLEIGH_MEDIAN).max(1e-15);
    let cut_r = cut(f64::INFINITY) * sigma_r;
    let by_rotation: Vec<usize> = (0..n)
        .filter(|&k| turn_residual(&u, &reference, &rotations[k]) <= cut_r)
        .collect();
    let sub_r: Vec<UnitQuaternion<f64>> = by_rotation.iter().map(|&k| rotations[k]).collect();
    let mut state = pose::rotation_start(&sub_r)?;
    // Every sample's angle about that axis, from its orientation.
    let all = pose::rotation_start_angles(&state, rotations);
    // 2. Positions, among the samples whose orientations agree.
    let m = by_rotation.len();
    let mut best_place: Option<(f64, pose::State)> = None;
    let mut pd = vec![0.0; m];
    for _ in 0..SAMPLES {
        let (i, j) = (
            by_rotation[rng.random_range(0..m)],
            by_rotation[rng.random_range(0..m)],
        );
        if i == j {
            continue;
        }
        let mut s = state.clone();
        s.angles = vec![all[i], all[j]];
        if pose::place(&mut s, &[points[i], points[j]]).is_none() {
            continue;
        }
        for (d, &k) in pd.iter_mut().zip(&by_rotation) {
            *d = pose::position_residual(&s, &points[k], all[k]).norm();
        }
        let med = order_statistic(&mut pd, m / 2);
        if best_place.as_ref().is_none_or(|(b, _)| med < *b) {
            best_place = Some((med, s));
        }
    }
    let Some((med_p, placed)) = best_place else {
        return Err(Error::geometry(format!(
            "no pair of the {m} samples whose orientations agree places the axis"
        )));
    };
    state.point = placed.point;
    state.offset = placed.offset;
    let sigma_p = (small_sample * med_p / MAXWELL_MEDIAN).max(1e-15);
    let cut_p = cut3() * sigma_p;
    let mut inliers: Vec<usize> = by_rotation
        .iter()
        .copied()
        .filter(|&k| pose::position_residual(&state, &points[k], all[k]).norm() <= cut_p)
        .collect();
    // 3. Fit, test every sample, refit.
    let mut fit = None;
    for _ in 0..ROUNDS {
        if inliers.len() < 4 {
            return Err(Error::geometry(format!(
                "only {} of the {n} samples agree in position and orientation with the best axis (at least 4 needed): the samples do not turn about one axis",
                inliers.len()
            )));
        }
        let pts: Vec<Vector3<f64>> = inliers.iter().map(|&k| points[k]).collect();
        let rts: Vec<UnitQuaternion<f64>> = inliers.iter().map(|&k| rotations[k]).collect();
        let f = pose::fit(&pts, &rts)?;
        let (sp, sr) = (f.circle.noise, f.rotation_noise);
        let w = [1.0 / sp, 1.0 / sr];
        let c = cut3();
        let next: Vec<usize> = (0..n)
            .filter(|&k| {
                let (ep, er) = f.state.residual_of(&points[k], &rotations[k], w);
                ep.norm() <= c * sp && er.norm() <= c * sr
            })
            .collect();
        let done = next == inliers;
        fit = Some(f);
        if done {
            break;
        }
        inliers = next;
    }
    let fit = fit.ok_or_else(|| Error::geometry("no pose fit"))?;
    Ok((fit, inliers))
}

/// The rotation left of `r` after the best turn of `reference` about `u` (rad).
fn turn_residual(
    u: &Vector3<f64>,
    reference: &UnitQuaternion<f64>,
    r: &UnitQuaternion<f64>,
) -> f64 {
    let t1 = super::any_perpendicular(u);
    let t2 = u.cross(&t1);
    let w = (r * reference.inverse()) * t1;
    let angle = w.dot(&t2).atan2(w.dot(&t1));
    let turn = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(*u), angle);
    (turn * reference).angle_to(r)
}

/// The samples of a sweep whose orientations should not change (a prismatic joint's) that lie
/// within the cut of their medoid: the sample with the least median angle to the others (over
/// at most 200 candidates), the noise from that median (Maxwell median 1.5382 sigma).
pub fn still_inliers(rotations: &[UnitQuaternion<f64>]) -> Vec<usize> {
    let n = rotations.len();
    if n < 3 {
        return (0..n).collect();
    }
    let step = (n / 200).max(1);
    let mut dist = vec![0.0; n];
    let mut best: Option<(f64, usize)> = None;
    for c in (0..n).step_by(step) {
        for (d, r) in dist.iter_mut().zip(rotations) {
            *d = rotations[c].angle_to(r);
        }
        let med = order_statistic(&mut dist, n / 2);
        if best.is_none_or(|(b, _)| med < b) {
            best = Some((med, c));
        }
    }
    let Some((med, c)) = best else {
        return (0..n).collect();
    };
    let sigma = (1.0 + 5.0 / (n - 1) as f64) * med / MAXWELL_MEDIAN;
    let limit = cut3() * sigma.max(1e-15);
    (0..n)
        .filter(|&k| rotations[c].angle_to(&rotations[k]) <= limit)
        .collect()
}
