//! Marker maps from overlapping views: every marker's pose in the frame of an origin marker.
//!
//! 1. Each observed marker's pose in its view by IPPE (both solutions of the planar two-fold
//!    ambiguity, with their reprojection errors).
//! 2. For each pair of markers seen together, the relative pose that most views agree on
//!    (over the 2 x 2 solution combinations); views that agree on none are reported.
//! 3. A maximum spanning tree over those pairs (weight: agreeing views) from the origin marker
//!    chains the relative poses into initial marker poses; markers with no path to the origin
//!    are reported as unlinked.
//! 4. Every view's pose from its mapped markers, then Levenberg–Marquardt over all marker and
//!    view poses together, minimising the reprojection error of every corner; observations
//!    whose error stays above a threshold are reported and left out, and the fit repeated.
//!
//! Observations are undistorted, normalised image coordinates (x/z, y/z); errors are reported
//! in pixels by scaling with the focal length.

use super::marker_map::local_corners;
use crate::camera::Camera;
use crate::image::Gray;
use crate::markers::detect::Detection;
use crate::markers::placement::{self, CornerMethod, Placement};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix2x3, Matrix2x6, Matrix3, Matrix6, Point2, Point3,
    Translation3, UnitQuaternion, Vector2, Vector3, Vector6,
};
use opencv::core::{Mat, Point2d, Point3d, Vector};
use opencv::prelude::*;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use tarantula::error::{Error, Location, Result};
use tarantula::io::PoseDoc;
use tarantula::io::TableWriter;

/// One marker seen in one view.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// View index (image or frame number in the input order).
    pub view: usize,
    /// Marker id.
    pub id: u32,
    /// The four corners in OpenCV order (top-left, top-right, bottom-right, bottom-left of the
    /// marker image), undistorted and normalised: (x/z, y/z).
    pub corners: [Vector2<f64>; 4],
}

/// Settings of a map build.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Side of every marker (m).
    pub marker_size: f64,
    /// Marker whose frame is the map frame; `None`: the best-observed marker, the one with
    /// the lowest corner RMS per square root of its views after refinement (the map is built
    /// from the most-seen marker, then re-expressed in that one's frame).
    pub origin: Option<u32>,
    /// Focal length (px) that turns normalised errors into pixels.
    pub focal_px: f64,
    /// An observation whose corner RMS error (px) after refinement exceeds this is rejected.
    pub max_rms_px: f64,
}

/// A marker's place in the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MappedMarker {
    /// Marker id.
    pub id: u32,
    /// Marker frame -> map frame.
    pub pose: Isometry3<f64>,
    /// The four corners in the map frame (m), OpenCV order.
    pub corners: [Point3<f64>; 4],
    /// RMS corner reprojection error over its observations (px).
    pub rms_px: f64,
    /// Views it was used in.
    pub views: usize,
}

/// A view's camera pose in the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MappedView {
    /// View index.
    pub view: usize,
    /// Camera frame -> map frame.
    pub pose: Isometry3<f64>,
    /// RMS corner reprojection error over its markers (px).
    pub rms_px: f64,
    /// Markers used.
    pub markers: usize,
}

/// Why something was left out of the map.
#[derive(Debug, Clone, PartialEq)]
pub enum Issue {
    /// A marker with no chain of shared views to the origin marker.
    Unlinked {
        /// Marker id.
        id: u32,
        /// Views it was seen in.
        views: Vec<usize>,
    },
    /// A view whose relative pose of two markers disagrees with the other views'.
    Disagrees {
        /// View index.
        view: usize,
        /// The pair of markers.
        ids: (u32, u32),
    },
    /// An observation rejected for its reprojection error after refinement.
    Rejected {
        /// View index.
        view: usize,
        /// Marker id.
        id: u32,
        /// Its corner RMS error (px) when rejected.
        rms_px: f64,
    },
    /// An observation with no pose in front of the camera (degenerate corners).
    NoPose {
        /// View index.
        view: usize,
        /// Marker id.
        id: u32,
    },
    /// A view with no mapped marker left: no pose.
    Unplaced {
        /// View index.
        view: usize,
    },
}

/// The map and what was left out.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerMap {
    /// Side of every marker (m).
    pub marker_size: f64,
    /// Id of the origin marker.
    pub origin: u32,
    /// Mapped markers by increasing id.
    pub markers: Vec<MappedMarker>,
    /// Placed views by increasing index.
    pub views: Vec<MappedView>,
    /// What was left out, and why.
    pub issues: Vec<Issue>,
    /// RMS corner reprojection error over every used observation (px).
    pub rms_px: f64,
    /// Levenberg–Marquardt iterations of the last refinement.
    pub iterations: usize,
}

/// Both IPPE poses (marker -> camera) of one observation, best first, with their RMS
/// reprojection errors in normalised units.
pub fn ippe(corners: &[Vector2<f64>; 4], marker_size: f64) -> Result<Vec<(Isometry3<f64>, f64)>> {
    let cv = |e: opencv::Error| Error::geometry(format!("IPPE pose of a marker failed: {e}"));
    let object: Vector<Point3d> = local_corners(marker_size)
        .iter()
        .map(|p| Point3d::new(p.x, p.y, p.z))
        .collect();
    let image: Vector<Point2d> = corners.iter().map(|c| Point2d::new(c.x, c.y)).collect();
    let k = Mat::eye(3, 3, opencv::core::CV_64F)
        .and_then(|m| m.to_mat())
        .map_err(cv)?;
    let mut rvecs: Vector<Mat> = Vector::new();
    let mut tvecs: Vector<Mat> = Vector::new();
    let mut errors = Mat::default();
    opencv::calib3d::solve_pnp_generic(
        &object,
        &image,
        &k,
        &Mat::default(),
        &mut rvecs,
        &mut tvecs,
        false,
        opencv::calib3d::SolvePnPMethod::SOLVEPNP_IPPE_SQUARE,
        &Mat::default(),
        &Mat::default(),
        &mut errors,
    )
    .map_err(cv)?;
    let mut out = Vec::new();
    for i in 0..rvecs.len() {
        let r = mat3(&rvecs.get(i).map_err(cv)?).map_err(cv)?;
        let t = mat3(&tvecs.get(i).map_err(cv)?).map_err(cv)?;
        let e = *errors.at::<f64>(i as i32).map_err(cv)?;
        out.push((
            Isometry3::from_parts(Translation3::from(t), UnitQuaternion::from_scaled_axis(r)),
            e,
        ));
    }
    out.retain(|(p, e)| p.translation.vector.z > 0.0 && e.is_finite());
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    if out.is_empty() {
        return Err(Error::geometry(
            "IPPE found no marker pose in front of the camera",
        ));
    }
    Ok(out)
}

fn mat3(m: &Mat) -> opencv::Result<Vector3<f64>> {
    Ok(Vector3::new(
        *m.at::<f64>(0)?,
        *m.at::<f64>(1)?,
        *m.at::<f64>(2)?,
    ))
}

/// The relative pose two markers' candidates agree on, for one pair of markers.
struct Edge {
    a: u32,
    b: u32,
    /// Pose of b in a's frame.
    relative: Isometry3<f64>,
    /// Views that agree on it.
    support: usize,
    /// Mean IPPE error (normalised) of the agreeing combinations.
    cost: f64,
}

/// Views of a marker pair whose candidate relative poses are tried for the consensus.
const CONSENSUS_VIEWS: usize = 8;

/// Poses within these of each other are the same relative pose: rotations closer than
/// 25 deg (|q . q'| > cos 12.5 deg), translations closer than half a marker plus 10 % of
/// the distance. Loose enough for single-marker poses of far markers, tight enough to tell
/// the two IPPE branches of an oblique view apart. Plain arithmetic: this runs for every
/// pair of candidates.
fn agree(a: &Isometry3<f64>, b: &Isometry3<f64>, marker_size: f64) -> bool {
    let (qa, qb) = (a.rotation.coords, b.rotation.coords);
    let dot = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3];
    if dot.abs() < COS_HALF_AGREEMENT {
        return false;
    }
    let (ta, tb) = (&a.translation.vector, &b.translation.vector);
    let d2 = (ta[0] - tb[0]).powi(2) + (ta[1] - tb[1]).powi(2) + (ta[2] - tb[2]).powi(2);
    let scale = (ta[0] * ta[0] + ta[1] * ta[1] + ta[2] * ta[2]).sqrt();
    d2 < (0.5 * marker_size + 0.1 * scale).powi(2)
}

/// cos(12.5 deg): half the 25 deg rotation agreement, as quaternions measure it.
const COS_HALF_AGREEMENT: f64 = 0.976_296_007_119_933_4;

/// Mean of poses (translations averaged, quaternions averaged on one hemisphere).
fn mean_pose(poses: &[Isometry3<f64>]) -> Isometry3<f64> {
    let n = poses.len() as f64;
    let t = poses
        .iter()
        .map(|p| p.translation.vector)
        .sum::<Vector3<f64>>()
        / n;
    let q0 = poses[0].rotation.into_inner();
    let q = poses
        .iter()
        .map(|p| {
            let q = p.rotation.into_inner();
            if q.dot(&q0) < 0.0 { -q } else { q }
        })
        .fold(nalgebra::Quaternion::new(0.0, 0.0, 0.0, 0.0), |s, q| s + q);
    Isometry3::from_parts(Translation3::from(t), UnitQuaternion::from_quaternion(q))
}

/// Per view of a marker pair: the view and its 2 x 2 candidate relative poses with costs.
type Candidates = Vec<(usize, Vec<(Isometry3<f64>, f64)>)>;

/// The relative pose of marker b in a's frame that most views agree with (then the lowest
/// cost), tried among every combination of the most confident views (lowest IPPE error);
/// the views agreeing with none of it are returned as issues.
fn consensus(a: u32, b: u32, views: &Candidates, size: f64) -> (Option<Edge>, Vec<Issue>) {
    let mut order: Vec<(f64, usize)> = views
        .iter()
        .enumerate()
        .map(|(k, (_, c))| (c.iter().map(|x| x.1).fold(f64::INFINITY, f64::min), k))
        .collect();
    order.sort_by(|x, y| x.0.total_cmp(&y.0));
    let closest = |cand: &Isometry3<f64>, other: &[(Isometry3<f64>, f64)]| {
        other
            .iter()
            .filter(|(p, _)| agree(cand, p, size))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .copied()
    };
    let mut best: Option<(usize, f64, Isometry3<f64>)> = None;
    for &(_, k) in order.iter().take(CONSENSUS_VIEWS) {
        for (cand, _) in &views[k].1 {
            let (support, cost) =
                views
                    .iter()
                    .fold((0, 0.0), |(n, c), (_, other)| match closest(cand, other) {
                        Some((_, e)) => (n + 1, c + e),
                        None => (n, c),
                    });
            if best
                .as_ref()
                .is_none_or(|(n, c, _)| support > *n || (support == *n && cost < *c))
            {
                best = Some((support, cost, *cand));
            }
        }
    }
    let Some((support, cost, cand)) = best else {
        return (None, Vec::new());
    };
    let mut members = Vec::new();
    let mut issues = Vec::new();
    for (view, other) in views {
        match closest(&cand, other) {
            Some((p, _)) => members.push(p),
            None => issues.push(Issue::Disagrees {
                view: *view,
                ids: (a, b),
            }),
        }
    }
    let edge = Edge {
        a,
        b,
        relative: mean_pose(&members),
        support,
        cost: cost / support as f64,
    };
    (Some(edge), issues)
}

/// Builds the map from observations.
pub fn build(observations: &[Observation], settings: &Settings) -> Result<MarkerMap> {
    if !(settings.marker_size > 0.0 && settings.focal_px > 0.0 && settings.max_rms_px > 0.0) {
        return Err(Error::geometry(format!(
            "marker size, focal length and rejection threshold must be positive: {} m, {} px, {} px",
            settings.marker_size, settings.focal_px, settings.max_rms_px
        )));
    }
    if let Some((view, id)) = repeated_id(observations) {
        return Err(Error::input(
            Location::default().at_field(format!("view {view}")),
            format!("marker id {id} is seen twice: every marker of a map needs its own id"),
        ));
    }
    let mut issues = Vec::new();
    // Observations without a pose in front of the camera (degenerate corners) are left out.
    let mut used = Vec::with_capacity(observations.len());
    for o in observations {
        match ippe(&o.corners, settings.marker_size) {
            Ok(_) => used.push(o.clone()),
            Err(_) => issues.push(Issue::NoPose {
                view: o.view,
                id: o.id,
            }),
        }
    }
    if used.is_empty() {
        return Err(Error::geometry(
            "no marker observations to build a map from",
        ));
    }
    let origin = match settings.origin {
        Some(id) => {
            if !used.iter().any(|o| o.id == id) {
                return Err(Error::geometry(format!(
                    "the origin marker {id} is not seen in any view"
                )));
            }
            id
        }
        None => {
            let mut seen: BTreeMap<u32, usize> = BTreeMap::new();
            for o in &used {
                *seen.entry(o.id).or_default() += 1;
            }
            let best = seen.values().copied().max().unwrap_or(0);
            seen.iter()
                .find(|(_, n)| **n == best)
                .map(|(id, _)| *id)
                .unwrap_or(0)
        }
    };
    let mut rejected: BTreeSet<(usize, u32)> = BTreeSet::new();
    let mut iterations;
    loop {
        let (mut map, disagree) = build_once(&used, settings, origin)?;
        iterations = map.iterations;
        // Reject the observations that the refinement cannot fit.
        let worst: Vec<(usize, u32, f64)> = residuals_of(&map, &used, settings)
            .into_iter()
            .filter(|r| r.2 > settings.max_rms_px)
            .collect();
        if worst.is_empty() {
            issues.extend(disagree);
            issues.append(&mut map.issues);
            issues.sort_by_key(issue_order);
            map.issues = issues;
            map.iterations = iterations;
            if settings.origin.is_none() {
                let best = map
                    .markers
                    .iter()
                    .filter(|m| m.views > 0)
                    .min_by(|a, b| {
                        let q = |m: &MappedMarker| m.rms_px / (m.views as f64).sqrt();
                        q(a).total_cmp(&q(b))
                    })
                    .map(|m| m.id);
                if let Some(id) = best {
                    reframe(&mut map, id);
                }
            }
            return Ok(map);
        }
        // Remove the worst observation of each offending view, then refine again.
        let mut per_view: BTreeMap<usize, (u32, f64)> = BTreeMap::new();
        for (view, id, rms) in worst {
            let e = per_view.entry(view).or_insert((id, rms));
            if rms > e.1 {
                *e = (id, rms);
            }
        }
        for (view, (id, rms_px)) in per_view {
            rejected.insert((view, id));
            issues.push(Issue::Rejected { view, id, rms_px });
        }
        used.retain(|o| !rejected.contains(&(o.view, o.id)));
        if used.is_empty() {
            return Err(Error::geometry(
                "every observation was rejected for its reprojection error",
            ));
        }
    }
}

/// The first (view, id) seen more than once in one view: two markers share an id.
pub fn repeated_id(observations: &[Observation]) -> Option<(usize, u32)> {
    let mut seen = BTreeSet::new();
    observations
        .iter()
        .find(|o| !seen.insert((o.view, o.id)))
        .map(|o| (o.view, o.id))
}

/// Re-expresses the map in the frame of marker `origin` (a change of gauge: the refined
/// solution is the same).
fn reframe(map: &mut MarkerMap, origin: u32) {
    let Some(o) = map.markers.iter().find(|m| m.id == origin) else {
        return;
    };
    let to_new = o.pose.inverse();
    for m in &mut map.markers {
        m.pose = to_new * m.pose;
        m.corners = m.corners.map(|c| to_new * c);
    }
    for v in &mut map.views {
        v.pose = to_new * v.pose;
    }
    map.origin = origin;
}

fn issue_order(i: &Issue) -> (u8, usize, u32) {
    match i {
        Issue::Unlinked { id, .. } => (0, 0, *id),
        Issue::Disagrees { view, ids } => (2, *view, ids.0),
        Issue::Rejected { view, id, .. } => (3, *view, *id),
        Issue::NoPose { view, id } => (1, *view, *id),
        Issue::Unplaced { view } => (4, *view, 0),
    }
}

/// Per used observation: (view, id, corner RMS px) in the map.
fn residuals_of(map: &MarkerMap, used: &[Observation], s: &Settings) -> Vec<(usize, u32, f64)> {
    let markers: BTreeMap<u32, &MappedMarker> = map.markers.iter().map(|m| (m.id, m)).collect();
    let views: BTreeMap<usize, &MappedView> = map.views.iter().map(|v| (v.view, v)).collect();
    used.iter()
        .filter_map(|o| {
            let m = markers.get(&o.id)?;
            let v = views.get(&o.view)?;
            let cam = v.pose.inverse() * m.pose;
            Some((
                o.view,
                o.id,
                corner_rms(&cam, o, s.marker_size) * s.focal_px,
            ))
        })
        .collect()
}

/// RMS distance (normalised units) between the observed and projected corners.
fn corner_rms(marker_to_camera: &Isometry3<f64>, o: &Observation, size: f64) -> f64 {
    let sum: f64 = local_corners(size)
        .iter()
        .zip(&o.corners)
        .map(|(p, c)| {
            let x = marker_to_camera * p;
            (Vector2::new(x.x / x.z, x.y / x.z) - c).norm_squared()
        })
        .sum();
    (sum / 4.0).sqrt()
}

/// One pass: poses per observation, pair graph, tree, view poses, refinement.
fn build_once(used: &[Observation], s: &Settings, origin: u32) -> Result<(MarkerMap, Vec<Issue>)> {
    let single: Vec<Vec<(Isometry3<f64>, f64)>> = used
        .iter()
        .map(|o| ippe(&o.corners, s.marker_size))
        .collect::<Result<_>>()?;
    let mut by_view: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, o) in used.iter().enumerate() {
        by_view.entry(o.view).or_default().push(i);
    }
    // Candidates per marker pair: per view, the 2 x 2 relative poses with their costs.
    let mut pairs: BTreeMap<(u32, u32), Candidates> = BTreeMap::new();
    for (&view, obs) in &by_view {
        for (x, &i) in obs.iter().enumerate() {
            for &j in &obs[x + 1..] {
                let (i, j) = if used[i].id < used[j].id {
                    (i, j)
                } else {
                    (j, i)
                };
                let mut c = Vec::new();
                for (pa, ea) in &single[i] {
                    for (pb, eb) in &single[j] {
                        c.push((pa.inverse() * pb, ea + eb));
                    }
                }
                pairs
                    .entry((used[i].id, used[j].id))
                    .or_default()
                    .push((view, c));
            }
        }
    }
    let pairs: Vec<((u32, u32), Candidates)> = pairs.into_iter().collect();
    let found: Vec<(Option<Edge>, Vec<Issue>)> = pairs
        .par_iter()
        .map(|((a, b), views)| consensus(*a, *b, views, s.marker_size))
        .collect();
    let mut disagree = Vec::new();
    let mut edges = Vec::new();
    for (edge, mut issues) in found {
        edges.extend(edge);
        disagree.append(&mut issues);
    }
    // Maximum spanning tree from the origin (Prim), chaining the relative poses.
    let ids: BTreeSet<u32> = used.iter().map(|o| o.id).collect();
    let mut poses: BTreeMap<u32, Isometry3<f64>> = BTreeMap::new();
    poses.insert(origin, Isometry3::identity());
    loop {
        let next = edges
            .iter()
            .filter(|e| poses.contains_key(&e.a) != poses.contains_key(&e.b))
            .max_by(|x, y| x.support.cmp(&y.support).then(y.cost.total_cmp(&x.cost)));
        let Some(e) = next else { break };
        if let Some(pa) = poses.get(&e.a).copied() {
            poses.insert(e.b, pa * e.relative);
        } else if let Some(pb) = poses.get(&e.b).copied() {
            poses.insert(e.a, pb * e.relative.inverse());
        }
    }
    let mut issues = Vec::new();
    for id in ids.iter().filter(|id| !poses.contains_key(id)) {
        let views: BTreeSet<usize> = used
            .iter()
            .filter(|o| o.id == *id)
            .map(|o| o.view)
            .collect();
        issues.push(Issue::Unlinked {
            id: *id,
            views: views.into_iter().collect(),
        });
    }
    // View poses: the best single-marker solution for the view's mapped markers.
    let mut views: BTreeMap<usize, Isometry3<f64>> = BTreeMap::new();
    for (&view, obs) in &by_view {
        let mapped: Vec<usize> = obs
            .iter()
            .copied()
            .filter(|&i| poses.contains_key(&used[i].id))
            .collect();
        if mapped.is_empty() {
            issues.push(Issue::Unplaced { view });
            continue;
        }
        let mut best: Option<(f64, Isometry3<f64>)> = None;
        for &i in &mapped {
            for (cam_marker, _) in &single[i] {
                // camera -> map = (marker -> map) * (camera -> marker)
                let cam = poses[&used[i].id] * cam_marker.inverse();
                let cost: f64 = mapped
                    .iter()
                    .map(|&j| {
                        let mc = cam.inverse() * poses[&used[j].id];
                        corner_rms(&mc, &used[j], s.marker_size).powi(2)
                    })
                    .sum();
                if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                    best = Some((cost, cam));
                }
            }
        }
        if let Some((_, cam)) = best {
            views.insert(view, cam);
        }
    }
    let obs: Vec<&Observation> = used
        .iter()
        .filter(|o| poses.contains_key(&o.id) && views.contains_key(&o.view))
        .collect();
    let iterations = refine(&obs, &mut poses, &mut views, origin, s)?;
    let map = assemble(&obs, &poses, &views, origin, s, iterations, issues);
    Ok((map, disagree))
}

/// The map from refined poses.
fn assemble(
    obs: &[&Observation],
    poses: &BTreeMap<u32, Isometry3<f64>>,
    views: &BTreeMap<usize, Isometry3<f64>>,
    origin: u32,
    s: &Settings,
    iterations: usize,
    issues: Vec<Issue>,
) -> MarkerMap {
    let mut per_marker: BTreeMap<u32, (f64, usize)> = BTreeMap::new();
    let mut per_view: BTreeMap<usize, (f64, usize)> = BTreeMap::new();
    let mut total = 0.0;
    for o in obs {
        let e2 = corner_rms(&(views[&o.view].inverse() * poses[&o.id]), o, s.marker_size).powi(2);
        let m = per_marker.entry(o.id).or_default();
        m.0 += e2;
        m.1 += 1;
        let v = per_view.entry(o.view).or_default();
        v.0 += e2;
        v.1 += 1;
        total += e2;
    }
    let rms = |(sum, n): (f64, usize)| s.focal_px * (sum / n.max(1) as f64).sqrt();
    let corners = local_corners(s.marker_size);
    MarkerMap {
        marker_size: s.marker_size,
        origin,
        markers: poses
            .iter()
            .map(|(&id, pose)| {
                let stats = per_marker.get(&id).copied().unwrap_or_default();
                MappedMarker {
                    id,
                    pose: *pose,
                    corners: corners.map(|c| pose * c),
                    rms_px: rms(stats),
                    views: stats.1,
                }
            })
            .collect(),
        views: views
            .iter()
            .map(|(&view, pose)| {
                let stats = per_view.get(&view).copied().unwrap_or_default();
                MappedView {
                    view,
                    pose: *pose,
                    rms_px: rms(stats),
                    markers: stats.1,
                }
            })
            .collect(),
        issues,
        rms_px: rms((total, obs.len())),
        iterations,
    }
}

/// Levenberg–Marquardt over every marker pose (but the origin's) and every view pose.
/// Parameters are left-multiplied increments (rotation vector, translation) of each pose;
/// residuals are the corners' reprojection errors in pixels. The normal equations are solved
/// by eliminating the view blocks (block-diagonal) and factorising the markers' Schur
/// complement. Returns the iterations taken.
fn refine(
    obs: &[&Observation],
    markers: &mut BTreeMap<u32, Isometry3<f64>>,
    views: &mut BTreeMap<usize, Isometry3<f64>>,
    origin: u32,
    s: &Settings,
) -> Result<usize> {
    let marker_block: BTreeMap<u32, usize> = markers
        .keys()
        .filter(|id| **id != origin)
        .enumerate()
        .map(|(i, id)| (*id, i))
        .collect();
    let view_block: BTreeMap<usize, usize> =
        views.keys().enumerate().map(|(i, v)| (*v, i)).collect();
    let (nm, nv) = (6 * marker_block.len(), view_block.len());
    let corners = local_corners(s.marker_size);
    let f = s.focal_px;
    // Views as world -> camera while refining.
    let mut cams: BTreeMap<usize, Isometry3<f64>> =
        views.iter().map(|(k, v)| (*k, v.inverse())).collect();
    let cost_of =
        |markers: &BTreeMap<u32, Isometry3<f64>>, cams: &BTreeMap<usize, Isometry3<f64>>| -> f64 {
            obs.iter()
                .map(|o| {
                    let e = corner_rms(&(cams[&o.view] * markers[&o.id]), o, s.marker_size);
                    4.0 * (f * e).powi(2)
                })
                .sum()
        };
    let mut cost = cost_of(markers, &cams);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for _ in 0..100 {
        iterations += 1;
        // Normal equations [A B; B' C] with gradients gm, gv.
        let mut a = DMatrix::<f64>::zeros(nm, nm);
        let mut b: BTreeMap<(usize, usize), Matrix6<f64>> = BTreeMap::new();
        let mut c = vec![Matrix6::<f64>::zeros(); nv];
        let mut gm = DVector::<f64>::zeros(nm);
        let mut gv = vec![Vector6::<f64>::zeros(); nv];
        for o in obs {
            let cam = &cams[&o.view];
            let m = &markers[&o.id];
            let bm = marker_block.get(&o.id).map(|b| 6 * b);
            let bv = view_block[&o.view];
            let rc = cam.rotation.to_rotation_matrix().into_inner();
            for (p, q) in corners.iter().zip(&o.corners) {
                let xw = m * p;
                let xc = cam * xw;
                let z = xc.z;
                let r = Vector2::new(xc.x / z - q.x, xc.y / z - q.y) * f;
                let dp =
                    Matrix2x3::new(1.0 / z, 0.0, -xc.x / (z * z), 0.0, 1.0 / z, -xc.y / (z * z))
                        * f;
                // View increment: x_c' = exp(w) x_c + v.
                let mut jv = Matrix2x6::zeros();
                jv.fixed_view_mut::<2, 3>(0, 0)
                    .copy_from(&(dp * -skew(&xc.coords)));
                jv.fixed_view_mut::<2, 3>(0, 3).copy_from(&dp);
                c[bv] += jv.transpose() * jv;
                gv[bv] += jv.transpose() * r;
                if let Some(bm) = bm {
                    // Marker increment: x_w' = exp(w) x_w + v, seen through the camera.
                    let d = dp * rc;
                    let mut jm = Matrix2x6::zeros();
                    jm.fixed_view_mut::<2, 3>(0, 0)
                        .copy_from(&(d * -skew(&xw.coords)));
                    jm.fixed_view_mut::<2, 3>(0, 3).copy_from(&d);
                    let mut aa = a.fixed_view_mut::<6, 6>(bm, bm);
                    aa += jm.transpose() * jm;
                    *b.entry((bv, bm / 6)).or_insert_with(Matrix6::zeros) += jm.transpose() * jv;
                    let mut g = gm.fixed_rows_mut::<6>(bm);
                    g += jm.transpose() * r;
                }
            }
        }
        // Try damped steps until one lowers the cost.
        let mut improved = false;
        while lambda < 1e12 {
            let Some((dm, dv)) = solve_schur(&a, &b, &c, &gm, &gv, lambda) else {
                lambda *= 10.0;
                continue;
            };
            let step = |d: &[f64]| {
                Isometry3::from_parts(
                    Translation3::new(d[3], d[4], d[5]),
                    UnitQuaternion::from_scaled_axis(Vector3::new(d[0], d[1], d[2])),
                )
            };
            let mut new_markers = markers.clone();
            for (id, &k) in &marker_block {
                if let Some(p) = new_markers.get_mut(id) {
                    *p = step(&dm.as_slice()[6 * k..6 * k + 6]) * *p;
                }
            }
            let mut new_cams = cams.clone();
            for (v, &k) in &view_block {
                if let Some(p) = new_cams.get_mut(v) {
                    *p = step(dv[k].as_slice()) * *p;
                }
            }
            let new_cost = cost_of(&new_markers, &new_cams);
            if new_cost < cost {
                let gain = (cost - new_cost) / cost.max(f64::MIN_POSITIVE);
                let size = dv.iter().map(|d| d.amax()).fold(dm.amax(), f64::max);
                *markers = new_markers;
                cams = new_cams;
                cost = new_cost;
                lambda = (lambda / 10.0).max(1e-12);
                improved = gain > 1e-12 && size > 1e-12;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    if !cost.is_finite() {
        return Err(Error::geometry("the map refinement diverged"));
    }
    for (k, v) in views.iter_mut() {
        *v = cams[k].inverse();
    }
    Ok(iterations)
}

/// Solves the damped normal equations `(H + lambda diag H) d = -g` with
/// `H = [A B; B' C]`, C block-diagonal (one 6 x 6 block per view) and B in 6 x 6 blocks
/// `(view, marker)`, by the Schur complement on the marker blocks. `None` when a block is
/// not positive definite.
fn solve_schur(
    a: &DMatrix<f64>,
    b: &BTreeMap<(usize, usize), Matrix6<f64>>,
    c: &[Matrix6<f64>],
    gm: &DVector<f64>,
    gv: &[Vector6<f64>],
    lambda: f64,
) -> Option<(DVector<f64>, Vec<Vector6<f64>>)> {
    let damp = |d: f64| lambda * d.max(1e-9);
    let mut s = a.clone();
    for i in 0..s.nrows() {
        s[(i, i)] += damp(a[(i, i)]);
    }
    let mut rhs = -gm;
    let mut c_inv = Vec::with_capacity(c.len());
    for (v, cv) in c.iter().enumerate() {
        let mut cd = *cv;
        for i in 0..6 {
            cd[(i, i)] += damp(cv[(i, i)]);
        }
        let inv = cd.cholesky()?.inverse();
        let blocks: Vec<(usize, &Matrix6<f64>)> = b
            .range((v, 0)..(v + 1, 0))
            .map(|((_, m), bl)| (*m, bl))
            .collect();
        for &(i, bi) in &blocks {
            let w = bi * inv;
            let mut r = rhs.fixed_rows_mut::<6>(6 * i);
            r += w * gv[v];
            for &(j, bj) in &blocks {
                let mut sij = s.fixed_view_mut::<6, 6>(6 * i, 6 * j);
                sij -= w * bj.transpose();
            }
        }
        c_inv.push(inv);
    }
    let dm = if s.nrows() > 0 {
        s.cholesky()?.solve(&rhs)
    } else {
        DVector::zeros(0)
    };
    let dv = c_inv
        .iter()
        .enumerate()
        .map(|(v, inv)| {
            let mut r = -gv[v];
            for ((_, m), bl) in b.range((v, 0)..(v + 1, 0)) {
                r -= bl.transpose() * dm.fixed_rows::<6>(6 * m);
            }
            inv * r
        })
        .collect();
    Some((dm, dv))
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The observations of one image: each detection's corners placed by `method` (edge-fitted
/// where the sides can be fitted, else cornerSubPix: see [`placement::place`]),
/// undistorted and normalised; and how many fell back to cornerSubPix. `cells`: cells across
/// a marker (bits + 2).
pub fn observe(
    image: &Gray,
    view: usize,
    detections: &[Detection],
    camera: &Camera,
    method: &CornerMethod,
    cells: usize,
) -> Result<(Vec<Observation>, usize)> {
    let edges = match method {
        CornerMethod::Edges(e) => Some(e),
        CornerMethod::Subpix(_) => None,
    };
    let normal =
        |p: Point2<f64>| Vector2::new((p.x - camera.cx) / camera.fx, (p.y - camera.cy) / camera.fy);
    let mut obs = Vec::with_capacity(detections.len());
    let mut fallback = 0;
    for d in detections {
        let placed = placement::place(image, camera, d, cells, edges)?;
        if edges.is_some() && placed.placement == Placement::Subpix {
            fallback += 1;
        }
        obs.push(Observation {
            view,
            id: d.id,
            corners: placed.ideal.map(normal),
        });
    }
    Ok((obs, fallback))
}

/// A marker of the map document: the shared keys (`id`, `corners_m`) and the builder's.
#[derive(Debug, Clone, Serialize)]
pub struct MarkerDoc {
    /// Marker id.
    pub id: u32,
    /// Corners in the map frame, OpenCV order.
    pub corners_m: [[f64; 3]; 4],
    /// Marker frame -> map frame.
    pub pose: PoseDoc,
    /// RMS corner reprojection error over its observations.
    pub rms_px: f64,
    /// Views it was used in.
    pub views: usize,
}

/// A placed view of the map document.
#[derive(Debug, Clone, Serialize)]
pub struct ViewDoc {
    /// View index (input order).
    pub view: usize,
    /// Image file, or video frame.
    pub source: String,
    /// Camera frame -> map frame.
    pub pose: PoseDoc,
    /// RMS corner reprojection error over its markers.
    pub rms_px: f64,
    /// Markers used.
    pub markers: usize,
}

/// An issue of the map document.
#[derive(Debug, Clone, Serialize)]
pub struct IssueDoc {
    /// `unlinked`, `disagrees`, `rejected`, `unrefined`, `no_pose` or `unplaced`.
    pub kind: &'static str,
    /// The marker concerned (for a disagreement, the first of the pair).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id: Option<u32>,
    /// The second marker of a disagreeing pair.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub other_id: Option<u32>,
    /// The views concerned.
    pub views: Vec<usize>,
    /// The sources of those views.
    pub sources: Vec<String>,
    /// Reprojection error of a rejected observation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_px: Option<f64>,
    /// What happened, in words.
    pub message: String,
}

/// The map document: `tarantula-marker-map/1` with the builder's extra keys.
#[derive(Debug, Clone, Serialize)]
pub struct MapDoc {
    /// [`crate::map::marker_map::FORMAT`].
    pub format: &'static str,
    /// Dictionary name or file.
    pub dictionary: String,
    /// Marker side.
    pub marker_size_m: f64,
    /// Markers by id.
    pub markers: Vec<MarkerDoc>,
    /// The marker whose frame is the map frame.
    pub origin_id: u32,
    /// RMS corner reprojection error over all used observations.
    pub rms_px: f64,
    /// Levenberg–Marquardt iterations of the final refinement.
    pub iterations: usize,
    /// Placed views.
    pub views: Vec<ViewDoc>,
    /// What was left out, and why.
    pub issues: Vec<IssueDoc>,
}

impl Issue {
    /// The issue as a document entry, naming views by `sources`.
    pub fn doc(&self, sources: &[String]) -> IssueDoc {
        let name = |v: usize| {
            sources
                .get(v)
                .cloned()
                .unwrap_or_else(|| format!("view {v}"))
        };
        let (kind, id, other_id, views, rms_px, message) = match self {
            Issue::Unlinked { id, views } => (
                "unlinked",
                Some(*id),
                None,
                views.clone(),
                None,
                format!(
                    "marker {id} is seen only in views with no link to the origin marker: left out"
                ),
            ),
            Issue::Disagrees { view, ids } => (
                "disagrees",
                Some(ids.0),
                Some(ids.1),
                vec![*view],
                None,
                format!(
                    "{}: the relative pose of markers {} and {} disagrees with the other views'",
                    name(*view),
                    ids.0,
                    ids.1
                ),
            ),
            Issue::Rejected { view, id, rms_px } => (
                "rejected",
                Some(*id),
                None,
                vec![*view],
                Some(*rms_px),
                format!(
                    "{}: marker {id} left out, its corners reproject {rms_px:.2} px off",
                    name(*view)
                ),
            ),
            Issue::NoPose { view, id } => (
                "no_pose",
                Some(*id),
                None,
                vec![*view],
                None,
                format!(
                    "{}: marker {id} left out, its corners give no pose in front of the camera",
                    name(*view)
                ),
            ),
            Issue::Unplaced { view } => (
                "unplaced",
                None,
                None,
                vec![*view],
                None,
                format!("{}: no mapped marker, the view has no pose", name(*view)),
            ),
        };
        IssueDoc {
            kind,
            id,
            other_id,
            sources: views.iter().map(|v| name(*v)).collect(),
            views,
            rms_px,
            message,
        }
    }
}

impl MarkerMap {
    /// Adds issues found outside the build (detection, corner refinement), keeping the list
    /// in order (kind, view, id).
    pub fn add_issues(&mut self, more: Vec<Issue>) {
        self.issues.extend(more);
        self.issues.sort_by_key(issue_order);
    }

    /// The map document; `sources` names the views (image files or frames).
    pub fn doc(&self, dictionary: &str, sources: &[String]) -> MapDoc {
        let arr = |p: &Point3<f64>| [p.x, p.y, p.z];
        MapDoc {
            format: crate::map::marker_map::FORMAT,
            dictionary: dictionary.to_string(),
            marker_size_m: self.marker_size,
            markers: self
                .markers
                .iter()
                .map(|m| MarkerDoc {
                    id: m.id,
                    corners_m: m.corners.each_ref().map(arr),
                    pose: PoseDoc::new(&m.pose),
                    rms_px: m.rms_px,
                    views: m.views,
                })
                .collect(),
            origin_id: self.origin,
            rms_px: self.rms_px,
            iterations: self.iterations,
            views: self
                .views
                .iter()
                .map(|v| ViewDoc {
                    view: v.view,
                    source: sources.get(v.view).cloned().unwrap_or_default(),
                    pose: PoseDoc::new(&v.pose),
                    rms_px: v.rms_px,
                    markers: v.markers,
                })
                .collect(),
            issues: self.issues.iter().map(|i| i.doc(sources)).collect(),
        }
    }

    /// The map in the marker_mapper / aruco `MarkerMap` YAML layout (OpenCV FileStorage):
    /// `aruco_bc_dict`, `aruco_bc_nmarkers`, `aruco_bc_mInfoType: 1` (corners in metres),
    /// `aruco_bc_markers` with each marker's `id` and four `corners`.
    pub fn aruco_yaml(&self, dictionary: &str) -> String {
        let mut s = String::from("%YAML:1.0\n---\n");
        s += &format!("aruco_bc_dict: \"{}\"\n", aruco_dictionary_name(dictionary));
        s += &format!("aruco_bc_nmarkers: {}\n", self.markers.len());
        s += "aruco_bc_mInfoType: 1\naruco_bc_markers:\n";
        for m in &self.markers {
            let corners: Vec<String> = m
                .corners
                .iter()
                .map(|c| {
                    format!(
                        "[ {}, {}, {} ]",
                        yaml_num(c.x),
                        yaml_num(c.y),
                        yaml_num(c.z)
                    )
                })
                .collect();
            s += &format!(
                "   - {{ id:{}, corners:[ {} ] }}\n",
                m.id,
                corners.join(", ")
            );
        }
        s
    }
}

/// aruco's spelling of the dictionaries it shares with this toolkit.
fn aruco_dictionary_name(name: &str) -> &str {
    match name {
        "ARUCO_MIP_36H12" => "ARUCO_MIP_36h12",
        other => other,
    }
}

/// A float as OpenCV's YAML reader takes it (always with a decimal point or exponent).
fn yaml_num(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.")
    }
}

/// Column names of the corner point cloud written by [`write_points`].
pub const POINT_COLUMNS: [&str; 5] = ["id", "corner", "x_m", "y_m", "z_m"];

/// Writes the marker corners as a point cloud: one row per corner (`corner` 0-3, OpenCV order).
pub fn write_points(out: &mut TableWriter, map: &MarkerMap) -> Result<()> {
    out.header(&POINT_COLUMNS)?;
    for m in &map.markers {
        for (k, c) in m.corners.iter().enumerate() {
            out.integer(i64::from(m.id))?;
            out.integer(k as i64)?;
            for v in [c.x, c.y, c.z] {
                out.number(v)?;
            }
            out.end_row()?;
        }
    }
    Ok(())
}
