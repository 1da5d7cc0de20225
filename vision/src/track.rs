//! Camera pose in the map frame from one image: detect markers, take every visible mapped
//! marker's corners into one PnP (SQPnP start, or IPPE for a single marker; then
//! Levenberg–Marquardt), drop markers whose reprojection error stands out, and solve again.
//! [`track_frames`] runs it over a frame source in parallel, keeping the frame order.

use super::camera::Camera;
use super::corners::{self, EdgeOptions};
use super::detect::{Detection, Detector, Refinement};
use super::dictionary::Dictionary;
use super::image::{Frame, FrameSource, Gray};
use super::map_format::MarkerMap;
use super::{PerThread, cv};
use nalgebra::{Isometry3, Point2, Translation3, UnitQuaternion, Vector3};
use opencv::core::{Mat, Point2d, Point3d, Vector};
use opencv::prelude::*;
use rayon::prelude::*;
use tarantula::error::{Error, Result};

/// How corners are placed before the PnP.
#[derive(Debug, Clone, PartialEq)]
pub enum CornerMethod {
    /// The detector's `cornerSubPix` corners with this half-window, px (the plain loop).
    Subpix(i32),
    /// Sides fitted as sub-pixel edges, corners at their intersections ([`corners`]).
    Edges(EdgeOptions),
}

impl CornerMethod {
    /// The refinement the detector applies for this corner placement: cornerSubPix for the
    /// plain loop, none when the sides are fitted afterwards.
    pub fn refinement(&self) -> Refinement {
        match self {
            CornerMethod::Subpix(w) => Refinement::Subpix(*w),
            CornerMethod::Edges(_) => Refinement::None,
        }
    }
}

/// Tracking settings.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackOptions {
    /// Corner placement.
    pub corners: CornerMethod,
    /// A marker whose corner RMS exceeds this (px), and that does not fit the pose of the
    /// others either, is dropped.
    pub outlier_px: f64,
    /// Fewest markers for a pose (after outlier rejection).
    pub min_markers: usize,
    /// Adaptive-threshold windows of the detector (min, max, step px); see
    /// [`Detector::with_threshold_windows`].
    pub threshold_windows: (i32, i32, i32),
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            corners: CornerMethod::Edges(EdgeOptions::default()),
            outlier_px: 1.0,
            min_markers: 1,
            threshold_windows: (3, 23, 10),
        }
    }
}

/// Whether a frame has a pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Pose estimated.
    Ok,
    /// No usable mapped marker.
    Lost,
}

impl Status {
    /// The word written in pose tables.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Lost => "lost",
        }
    }
}

/// The pose of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FramePose {
    /// Camera frame -> map frame, when found.
    pub world_from_camera: Option<Isometry3<f64>>,
    /// Markers used in the final solution.
    pub markers: usize,
    /// RMS reprojection error of the used corners, px (NaN when lost).
    pub rms_px: f64,
    /// Ok or lost.
    pub status: Status,
}

impl FramePose {
    fn lost() -> FramePose {
        FramePose {
            world_from_camera: None,
            markers: 0,
            rms_px: f64::NAN,
            status: Status::Lost,
        }
    }
}

/// Camera, map and settings: everything to locate a frame.
pub struct Tracker<'a> {
    camera: &'a Camera,
    map: &'a MarkerMap,
    index: Vec<Option<usize>>,
    opts: TrackOptions,
    k: Mat,
}

impl<'a> Tracker<'a> {
    /// A tracker for a camera and a map.
    pub fn new(camera: &'a Camera, map: &'a MarkerMap, opts: TrackOptions) -> Result<Tracker<'a>> {
        Ok(Tracker {
            camera,
            map,
            index: map.index(),
            opts,
            k: camera.matrix_mat()?,
        })
    }

    /// The refinement the detector should apply for these settings.
    pub fn refinement(&self) -> Refinement {
        self.opts.corners.refinement()
    }

    /// A detector for these settings.
    pub fn detector(&self, dictionary: &Dictionary) -> Result<Detector> {
        let (min, max, step) = self.opts.threshold_windows;
        Ok(Detector::new(dictionary, self.refinement())?.with_threshold_windows(min, max, step))
    }

    /// Detects and locates one image.
    pub fn locate(&self, detector: &Detector, image: &Gray) -> Result<FramePose> {
        let detections = detector.detect(image)?;
        self.solve(image, &detections)
    }

    /// Ideal (undistorted) corner pixels of the mapped detections, with their map index.
    pub fn observations(
        &self,
        image: &Gray,
        detections: &[Detection],
    ) -> Vec<(usize, [Point2<f64>; 4])> {
        let mut obs = Vec::with_capacity(detections.len());
        for d in detections {
            let Some(&Some(m)) = self.index.get(d.id as usize) else {
                continue;
            };
            if detections.iter().filter(|o| o.id == d.id).count() > 1 {
                continue; // an id seen twice: ambiguous
            }
            let ideal = match &self.opts.corners {
                CornerMethod::Subpix(_) => Some(d.corners.map(|c| self.camera.ideal(c))),
                CornerMethod::Edges(e) => corners::refine(image, self.camera, &d.corners, e),
            };
            if let Some(c) = ideal {
                obs.push((m, c));
            }
        }
        obs
    }

    /// The pose from detections in `image`. When a marker's corner RMS exceeds the outlier
    /// threshold, the pose is solved without the worst marker; if that marker misfits the
    /// others' pose by more than the threshold and 3x their RMS, it is dropped, and so on.
    pub fn solve(&self, image: &Gray, detections: &[Detection]) -> Result<FramePose> {
        let mut obs = self.observations(image, detections);
        if obs.len() < self.opts.min_markers.max(1) {
            return Ok(FramePose::lost());
        }
        let mut pose = self.pnp(&obs)?;
        let mut per_marker = self.residuals(&pose, &obs);
        while obs.len() > self.opts.min_markers.max(1) {
            let (worst, &worst_rms) = per_marker
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .unwrap_or((0, &0.0));
            if worst_rms <= self.opts.outlier_px {
                break;
            }
            let mut rest = obs.clone();
            let removed = rest.remove(worst);
            let rest_pose = self.pnp(&rest)?;
            let rest_res = self.residuals(&rest_pose, &rest);
            let rest_rms =
                (rest_res.iter().map(|r| r * r).sum::<f64>() / rest_res.len() as f64).sqrt();
            let misfit = self.residuals(&rest_pose, std::slice::from_ref(&removed))[0];
            if misfit <= self.opts.outlier_px || misfit <= 3.0 * rest_rms {
                break; // the error is shared, not one marker's
            }
            obs = rest;
            pose = rest_pose;
            per_marker = self.residuals(&pose, &obs);
        }
        let rms = (per_marker.iter().map(|r| r * r).sum::<f64>() / per_marker.len() as f64).sqrt();
        Ok(FramePose {
            world_from_camera: Some(pose.inverse()),
            markers: obs.len(),
            rms_px: rms,
            status: Status::Ok,
        })
    }

    /// camera_from_world from the observations.
    fn pnp(&self, obs: &[(usize, [Point2<f64>; 4])]) -> Result<Isometry3<f64>> {
        let what = "solving the camera pose";
        let mut object = Vector::<Point3d>::with_capacity(obs.len() * 4);
        let mut image = Vector::<Point2d>::with_capacity(obs.len() * 4);
        for (m, c) in obs {
            for (p, q) in self.map.markers[*m].corners().iter().zip(c) {
                object.push(Point3d::new(p.x, p.y, p.z));
                image.push(Point2d::new(q.x, q.y));
            }
        }
        let no_dist = Mat::default();
        let mut rvec = Mat::default();
        let mut tvec = Mat::default();
        let method = if obs.len() == 1 {
            opencv::calib3d::SOLVEPNP_IPPE
        } else {
            opencv::calib3d::SOLVEPNP_SQPNP
        };
        let ok = opencv::calib3d::solve_pnp(
            &object, &image, &self.k, &no_dist, &mut rvec, &mut tvec, false, method,
        )
        .map_err(cv(what))?;
        if !ok {
            return Err(Error::geometry("PnP found no solution"));
        }
        let criteria = opencv::core::TermCriteria::new(
            opencv::core::TermCriteria_COUNT + opencv::core::TermCriteria_EPS,
            30,
            1e-12,
        )
        .map_err(cv(what))?;
        opencv::calib3d::solve_pnp_refine_lm(
            &object, &image, &self.k, &no_dist, &mut rvec, &mut tvec, criteria,
        )
        .map_err(cv(what))?;
        let r = vec3(&rvec)?;
        let t = vec3(&tvec)?;
        Ok(Isometry3::from_parts(
            Translation3::from(t),
            UnitQuaternion::from_scaled_axis(r),
        ))
    }

    /// RMS reprojection error (ideal px) of each observed marker's corners at a pose.
    fn residuals(
        &self,
        camera_from_world: &Isometry3<f64>,
        obs: &[(usize, [Point2<f64>; 4])],
    ) -> Vec<f64> {
        obs.iter()
            .map(|(m, c)| {
                let sq: f64 = self.map.markers[*m]
                    .corners()
                    .iter()
                    .zip(c)
                    .map(|(p, q)| {
                        let pc = camera_from_world * p;
                        let u = Point2::new(
                            self.camera.fx * pc.x / pc.z + self.camera.cx,
                            self.camera.fy * pc.y / pc.z + self.camera.cy,
                        );
                        (u - q).norm_squared()
                    })
                    .sum();
                (sq / 4.0).sqrt()
            })
            .collect()
    }
}

fn vec3(m: &Mat) -> Result<Vector3<f64>> {
    let v = m.data_typed::<f64>().map_err(cv("pose vector"))?;
    match v {
        [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
        _ => Err(Error::geometry("PnP returned a malformed pose vector")),
    }
}

/// One row of a tracking run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedFrame {
    /// 0-based frame index.
    pub frame: u64,
    /// Time of the frame, s.
    pub t_s: f64,
    /// Its pose.
    pub pose: FramePose,
}

/// Frames decoded and located per parallel batch.
const BATCH: usize = 32;

/// Tracks every frame of `source` in parallel (frame order kept), calling `emit` for each
/// in order. `fps` gives the times (required for images; for a video it overrides the
/// container's timestamps). `tick` is called once per frame done (progress).
pub fn track_frames(
    source: &mut FrameSource,
    dictionary: &Dictionary,
    tracker: &Tracker,
    fps: Option<f64>,
    tick: &(dyn Fn() + Sync),
    emit: &mut dyn FnMut(TrackedFrame) -> Result<()>,
) -> Result<u64> {
    let detectors = PerThread::new(|| tracker.detector(dictionary))?;
    let locate = |frame: &Frame| -> Result<FramePose> {
        tick();
        detectors.with(|d| tracker.locate(d, &frame.image))
    };
    let time = |index: u64, stamp: Option<f64>| match (fps, stamp) {
        (Some(f), _) => index as f64 / f,
        (None, Some(t)) => t,
        (None, None) => f64::NAN,
    };
    let mut count = 0u64;
    if let Some(files) = source.image_files() {
        let files = files.to_vec();
        for (b, chunk) in files.chunks(BATCH).enumerate() {
            let results: Vec<Result<(u64, FramePose)>> = chunk
                .par_iter()
                .enumerate()
                .map(|(i, path)| {
                    let index = (b * BATCH + i) as u64;
                    let frame = Frame {
                        index,
                        t_s: None,
                        image: Gray::read(path)?,
                    };
                    Ok((index, locate(&frame)?))
                })
                .collect();
            for r in results {
                let (frame, pose) = r?;
                emit(TrackedFrame {
                    frame,
                    t_s: time(frame, None),
                    pose,
                })?;
                count += 1;
            }
        }
        return Ok(count);
    }
    let mut current = Vec::with_capacity(BATCH);
    source.read_video(0, BATCH, &mut current)?;
    if current.is_empty() {
        return Err(Error::input(
            tarantula::error::Location::file(source.name()),
            "the video has no frames",
        ));
    }
    while !current.is_empty() {
        let mut next = Vec::with_capacity(BATCH);
        let next_index = current.last().map_or(0, |f| f.index + 1);
        let (read, results) = rayon::join(
            || source.read_video(next_index, BATCH, &mut next),
            || {
                current
                    .par_iter()
                    .map(|f| locate(f).map(|p| (f.index, f.t_s, p)))
                    .collect::<Vec<_>>()
            },
        );
        for r in results {
            let (frame, stamp, pose) = r?;
            emit(TrackedFrame {
                frame,
                t_s: time(frame, stamp),
                pose,
            })?;
            count += 1;
        }
        read?;
        current = next;
    }
    Ok(count)
}

/// One pose of a pose table.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseRow {
    /// The `frame` column, when the table has one.
    pub frame: Option<u64>,
    /// The `t_s` column (any time unit), when the table has one.
    pub t_s: Option<f64>,
    /// The pose (x_m.., qw..qz): camera frame -> map frame.
    pub pose: Isometry3<f64>,
}

/// Reads a pose table (`x_<unit>, y_<unit>, z_<unit>, qw, qx, qy, qz`, optional `frame` and
/// `t_<unit>`); rows whose `status` column is `lost` are skipped.
pub fn read_poses(path: Option<&str>) -> Result<Vec<PoseRow>> {
    use tarantula::io::TableReader;
    use tarantula::units::Quantity;
    let mut t = TableReader::open(path)?;
    let pos = ["x", "y", "z"].map(|c| t.require_quantity(c, Quantity::Length));
    let [x, y, z] = pos;
    let (x, y, z) = (x?, y?, z?);
    let q = ["qw", "qx", "qy", "qz"].map(|c| t.require(c));
    let [qw, qx, qy, qz] = q;
    let (qw, qx, qy, qz) = (qw?, qx?, qy?, qz?);
    let time = t.quantity("t", Quantity::Time)?;
    let frame = t.find("frame");
    let status = t.find("status");
    let mut rows = Vec::new();
    while t.next_record()? {
        if let Some(s) = status {
            if t.text(s)? == "lost" {
                continue;
            }
        }
        let frame = match frame {
            Some(i) => {
                let text = t.text(i)?;
                Some(text.parse::<u64>().map_err(|_| {
                    Error::input(
                        t.location().at_field("frame"),
                        format!("expected a frame number, found '{text}'"),
                    )
                })?)
            }
            None => None,
        };
        let quat =
            nalgebra::Quaternion::new(t.value(&qw)?, t.value(&qx)?, t.value(&qy)?, t.value(&qz)?);
        let norm = quat.norm();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(Error::input(
                t.location().at_field("qw"),
                format!("quaternion norm {norm}: expected a unit quaternion"),
            ));
        }
        rows.push(PoseRow {
            frame,
            t_s: time.as_ref().map(|c| t.value(c)).transpose()?,
            pose: Isometry3::from_parts(
                Translation3::new(t.value(&x)?, t.value(&y)?, t.value(&z)?),
                UnitQuaternion::from_quaternion(quat),
            ),
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map_format::{self, MarkerMap};
    use crate::render;
    use nalgebra::Point3;

    fn setup() -> (Camera, MarkerMap, Isometry3<f64>) {
        let camera = render::paper_camera();
        let wall = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 1.0),
            map_format::facing(-Vector3::y()),
        );
        let mut map = MarkerMap::new("ARUCO_MIP_36H12", 0.0992);
        map.markers = map_format::grid(0, 3, 2, 0.0992, 0.5, &wall);
        let pose = render::look_at(
            Point3::new(0.4, -4.5, 1.2),
            Point3::new(0.0, 0.0, 1.0),
            Vector3::z(),
        )
        .unwrap();
        (camera, map, pose)
    }

    /// Detections at the exact (distorted) projections of the map's corners.
    fn detections(camera: &Camera, map: &MarkerMap, pose: &Isometry3<f64>) -> Vec<Detection> {
        map.markers
            .iter()
            .map(|m| Detection {
                id: m.id,
                corners: m
                    .corners()
                    .map(|c| camera.project(&pose.inverse_transform_point(&c)).unwrap()),
            })
            .collect()
    }

    /// A tracker taking the detections' corners as they are.
    fn subpix<'a>(camera: &'a Camera, map: &'a MarkerMap) -> Tracker<'a> {
        let opts = TrackOptions {
            corners: CornerMethod::Subpix(5),
            ..Default::default()
        };
        Tracker::new(camera, map, opts).unwrap()
    }

    #[test]
    fn exact_corners_give_the_exact_pose_and_an_outlier_is_dropped() {
        let (camera, map, truth) = setup();
        let tracker = subpix(&camera, &map);
        let image = Gray::filled(1, 1, 0);
        let mut dets = detections(&camera, &map, &truth);
        let fp = tracker.solve(&image, &dets).unwrap();
        let est = fp.world_from_camera.unwrap();
        assert_eq!((fp.markers, fp.status), (6, Status::Ok));
        assert!((est.translation.vector - truth.translation.vector).norm() < 1e-6);
        assert!(est.rotation.angle_to(&truth.rotation) < 1e-8);
        // Shift one marker by 4 px: it is dropped and the pose stays exact.
        for c in &mut dets[2].corners {
            c.x += 4.0;
        }
        let fp = tracker.solve(&image, &dets).unwrap();
        assert_eq!(fp.markers, 5);
        assert!(fp.rms_px < 1e-6, "{}", fp.rms_px);
        let est = fp.world_from_camera.unwrap();
        assert!((est.translation.vector - truth.translation.vector).norm() < 1e-6);
        // An unmapped id and an id seen twice are ignored; nothing usable is `lost`.
        let mut odd = dets[..1].to_vec();
        odd.push(odd[0].clone());
        odd.push(Detection {
            id: 77,
            ..dets[1].clone()
        });
        let fp = tracker.solve(&image, &odd).unwrap();
        assert_eq!((fp.status, fp.markers), (Status::Lost, 0));
        assert!(fp.world_from_camera.is_none() && fp.rms_px.is_nan());
    }

    #[test]
    fn one_marker_is_enough() {
        let (camera, map, truth) = setup();
        let tracker = subpix(&camera, &map);
        let dets = detections(&camera, &map, &truth);
        let fp = tracker.solve(&Gray::filled(1, 1, 0), &dets[4..5]).unwrap();
        let est = fp.world_from_camera.unwrap();
        assert_eq!(fp.markers, 1);
        assert!((est.translation.vector - truth.translation.vector).norm() < 1e-5);
    }
}
