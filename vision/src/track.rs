//! Camera pose in the map frame from one image: detect markers, take every visible mapped
//! marker's corners into one weighted PnP (SQPnP start, or IPPE for a single marker; then
//! Levenberg–Marquardt), drop markers whose reprojection error stands out, and solve again.
//! [`track_frames`] runs it over a frame source in parallel, keeping the frame order.

use crate::Pool;
use crate::camera::Camera;
use crate::camera::pnp::{self, Pair, Pinhole};
use crate::image::Gray;
use crate::map::marker_map::MarkerMap;
use crate::markers::code;
use crate::markers::corners::{self, EdgeOptions};
use crate::markers::detect::{self, Detection, Detector, Refinement, Resolution};
use crate::markers::dictionary::Dictionary;
pub use crate::markers::placement::CornerMethod;
use crate::markers::placement::{self, Placed, Placement};
use crate::video::frames;
use crate::video::source::{Frame, FrameSource};
use nalgebra::{Isometry3, Point2, Translation3, UnitQuaternion, Vector2};
use rayon::prelude::*;
use tarantula::error::{Error, Result};

pub mod predict;
pub mod summary;

/// Tracking settings.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackOptions {
    /// Corner placement.
    pub corners: CornerMethod,
    /// Outlier threshold on a marker's corner RMS, px; `None`: relative to the frame's own
    /// noise (see [`Tracker::solve`]).
    pub outlier_px: Option<f64>,
    /// Fewest markers for a pose (after outlier rejection).
    pub min_markers: usize,
    /// Adaptive-threshold windows of the detector (min, max, step px); see
    /// [`Detector::with_threshold_windows`].
    pub threshold_windows: (i32, i32, i32),
    /// A frame whose reprojection RMS exceeds this, px, is [`Status::Rejected`].
    pub max_rms_px: f64,
    /// Search every this many frames the whole image (and the frames between only where the
    /// map's markers are predicted); 1: every frame in full.
    pub full_frame_every: usize,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            corners: CornerMethod::Edges(EdgeOptions::default()),
            outlier_px: None,
            min_markers: 1,
            threshold_windows: (3, 23, 10),
            max_rms_px: 2.0,
            full_frame_every: FULL_FRAME_EVERY,
        }
    }
}

/// Most markers tried in turn, largest first, to place a predicted frame before the others
/// (see [`Tracker::locate_predicted`]).
const ANCHORS: usize = 3;

/// The default [`TrackOptions::full_frame_every`].
pub const FULL_FRAME_EVERY: usize = 10;

/// Weight of a marker whose edges could not be fitted and whose corners come from
/// cornerSubPix instead (edge-fitted corners weigh 1): cornerSubPix corners scatter about
/// three times as much.
pub const FALLBACK_WEIGHT: f64 = 0.1;
/// The relative outlier threshold in corner standard deviations (median over the frame's
/// markers).
const OUTLIER_SIGMAS: f64 = 10.0;
/// ... and never below this, px.
const OUTLIER_FLOOR_PX: f64 = 0.15;
/// The corner standard deviation taken for cornerSubPix corners, px.
const SUBPIX_SIGMA_PX: f64 = 0.1;

/// Whether a frame has a pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Pose estimated.
    Ok,
    /// No usable mapped marker.
    Lost,
    /// A pose was solved but its reprojection RMS exceeds the limit.
    Rejected,
}

impl Status {
    /// The word written in pose tables.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Lost => "lost",
            Status::Rejected => "rejected",
        }
    }
}

/// Detected markers left out of a frame's pose, by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Rejections {
    /// Not in the map.
    pub unmapped: usize,
    /// Their id seen more than once in the frame (ambiguous).
    pub duplicate: usize,
    /// Their card (one cell around the marker) reaches the image border.
    pub border: usize,
    /// They misfit the pose of the others (outlier test).
    pub outlier: usize,
}

impl Rejections {
    /// All of them.
    pub fn total(&self) -> usize {
        self.unmapped + self.duplicate + self.border + self.outlier
    }

    /// Adds another frame's counts.
    pub fn add(&mut self, o: &Rejections) {
        self.unmapped += o.unmapped;
        self.duplicate += o.duplicate;
        self.border += o.border;
        self.outlier += o.outlier;
    }
}

/// The pose of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FramePose {
    /// Camera frame -> map frame, when found (status ok).
    pub world_from_camera: Option<Isometry3<f64>>,
    /// Markers used in the final solution.
    pub markers: usize,
    /// Of them, markers whose corners are cornerSubPix's (edges not fitted).
    pub fallback: usize,
    /// Markers found: by the detector, or followed where the prediction put them.
    pub detected: usize,
    /// Detected markers left out, by reason (`detected = markers + rejected.total()`).
    pub rejected: Rejections,
    /// Quadrilaterals that look like markers but show none of the map's dictionary (or
    /// several): a marker of another dictionary, or one whose code is misread
    /// ([`detect::Found::undecoded`]). Counted on frames searched in full.
    pub undecoded: usize,
    /// Weighted RMS reprojection error of the used corners, px (NaN when lost).
    pub rms_px: f64,
    /// Ok, lost or rejected.
    pub status: Status,
}

impl FramePose {
    fn lost(detected: usize, rejected: Rejections) -> FramePose {
        FramePose {
            world_from_camera: None,
            markers: 0,
            fallback: 0,
            detected,
            rejected,
            undecoded: 0,
            rms_px: f64::NAN,
            status: Status::Lost,
        }
    }
}

/// One mapped marker's corners in a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Index of the marker in the map.
    pub marker: usize,
    /// Its corners in ideal (undistorted) pixels, OpenCV order.
    pub corners: [Point2<f64>; 4],
    /// Weight in the pose (1, or [`FALLBACK_WEIGHT`]).
    pub weight: f64,
    /// Corner standard deviation from the edge noise, px, when the edges were fitted.
    pub sigma_px: Option<f64>,
}

/// A marker found in a frame, before its corners join the pose.
#[derive(Debug, Clone, PartialEq)]
pub enum Candidate {
    /// Found by the detector; its corners are placed next.
    Detected(Detection),
    /// Followed where the map and the predicted pose put it: its edges fitted from the
    /// predicted corners and its code read back there ([`Tracker::follow`]).
    Followed {
        /// The marker's id.
        id: u32,
        /// Its corners.
        placed: Placed,
    },
}

impl Candidate {
    /// The marker's id.
    pub fn id(&self) -> u32 {
        match self {
            Candidate::Detected(d) => d.id,
            Candidate::Followed { id, .. } => *id,
        }
    }
}

/// The last located frames of a sequence (camera -> world), for predicting the next one.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Motion {
    /// The previous frame's pose, when it has one.
    pub last: Option<Isometry3<f64>>,
    /// The one before it, when it has one.
    pub before: Option<Isometry3<f64>>,
    /// Whether the last frame was searched in full and lay outside the regions its
    /// prediction would have searched: the next frame is searched in full without predicting
    /// it (see [`Tracker::locate_next`]).
    pub unpredictable: bool,
}

/// Camera, map and settings: everything to locate a frame.
pub struct Tracker<'a> {
    camera: &'a Camera,
    map: &'a MarkerMap,
    index: Vec<Option<usize>>,
    opts: TrackOptions,
    pinhole: Pinhole,
    dictionary: Dictionary,
    cells: usize,
}

impl<'a> Tracker<'a> {
    /// A tracker for a camera and a map.
    pub fn new(camera: &'a Camera, map: &'a MarkerMap, opts: TrackOptions) -> Result<Tracker<'a>> {
        let dictionary = Dictionary::load(&map.dictionary)?;
        let cells = dictionary.bits() + 2;
        Ok(Tracker {
            camera,
            map,
            index: map.index(),
            opts,
            pinhole: Pinhole::of(camera),
            dictionary,
            cells,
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

    /// Detectors for these settings, for parallel work.
    pub fn detectors<'b>(&'b self, dictionary: &'b Dictionary) -> Result<Pool<'b, Detector>> {
        Pool::new(move || self.detector(dictionary))
    }

    /// Checks that an image (named `name` in the message) has the camera's size, when the
    /// camera file gives one.
    pub fn check_size(&self, image: &Gray, name: &str) -> Result<()> {
        self.camera
            .check_image_size(image.width, image.height, name)
    }

    /// Detects and locates one image. With edge-fitted corners the markers are searched for
    /// first at half resolution ([`Detector::search`] at [`Resolution::Half`], a quarter of
    /// the detector's work, which gives way to the full image's search where its markers are
    /// small) and their corners edge-fitted at full resolution; the pose they give predicts
    /// where the map's other markers lie, and each of those not found is followed from its
    /// predicted corners or searched for at full resolution in its region. When that gives no
    /// pose, or leaves a marker out as an outlier or with cornerSubPix corners, the whole
    /// image is searched at full resolution, as it is for cornerSubPix corners.
    pub fn locate(&self, detector: &Detector, image: &Gray) -> Result<FramePose> {
        let mut full = None;
        if self.refinement() == Refinement::None {
            let found = detector.search(image, Resolution::Half)?;
            if found.at == Resolution::Full {
                full = Some(found);
            } else if let Some(fp) = self.locate_decimated(image, detector, found)? {
                return Ok(fp);
            }
        }
        let found = match full {
            Some(found) => found,
            None => detector.search(image, Resolution::Full)?,
        };
        let fp = self.solve(image, &found.markers)?;
        Ok(FramePose {
            undecoded: found.undecoded.len(),
            ..fp
        })
    }

    /// [`Tracker::locate`]'s half-resolution search; `None` when the full image must be
    /// searched.
    fn locate_decimated(
        &self,
        image: &Gray,
        detector: &Detector,
        found: detect::Found,
    ) -> Result<Option<FramePose>> {
        let good = |fp: &FramePose| {
            fp.status == Status::Ok && fp.fallback == 0 && fp.rejected.outlier == 0
        };
        let mut candidates: Vec<Candidate> =
            found.markers.into_iter().map(Candidate::Detected).collect();
        let (mut obs, mut rejected) = self.observations(image, &candidates)?;
        let first = self.solve_observations(obs.clone(), rejected, candidates.len())?;
        let Some(world_from_camera) = first.world_from_camera.filter(|_| good(&first)) else {
            return Ok(None);
        };
        let missing: Vec<predict::Region> = predict::regions(
            self.camera,
            self.map,
            &world_from_camera,
            image.width,
            image.height,
        )
        .into_iter()
        .filter(|r| !candidates.iter().any(|c| c.id() == r.id))
        .collect();
        let mut more = Vec::new();
        // where the markers found at full resolution lie, as predicted
        let mut placed_at: Vec<detect::Quad> = Vec::new();
        for r in &missing {
            let n = more.len();
            match self.follow(image, r) {
                Some(placed) => more.push(Candidate::Followed { id: r.id, placed }),
                None => more.extend(detector.detect_in(image, r)?.map(Candidate::Detected)),
            }
            if more.len() > n {
                placed_at.push(r.corners);
            }
        }
        // a quadrilateral the half-resolution search could not decode may be a marker found
        // here at full resolution
        let undecoded = found
            .undecoded
            .iter()
            .filter(|u| !placed_at.iter().any(|p| detect::overlap(p, u)))
            .count();
        if more.is_empty() {
            return Ok(Some(FramePose { undecoded, ..first }));
        }
        let (obs_more, rejected_more) = self.observations(image, &more)?;
        obs.extend(obs_more);
        rejected.add(&rejected_more);
        candidates.extend(more);
        let fp = self.solve_observations(obs, rejected, candidates.len())?;
        Ok(good(&fp).then_some(FramePose { undecoded, ..fp }))
    }

    /// Locates one image searching only the regions where the map's markers appear seen from
    /// `predicted` (camera -> world; see [`predict::regions`]). A prediction's error is mostly
    /// the camera's own motion, common to every marker, so one marker is placed first: the
    /// largest predicted one whose card lies in the image, followed from its predicted
    /// corners ([`Tracker::follow`]) or else found by the detector in its region (the next
    /// largest in turn, [`ANCHORS`] at most). Its offset from its prediction moves the
    /// others' predictions, and they are followed from there; where some are followed and
    /// others not, the pose of those followed predicts the others again; a marker still not
    /// followed is searched for by the detector in its region. When no marker is placed
    /// first, or fewer than three quarters of the markers predicted with their cards in the
    /// image are found, the frame is left lost (nothing detected) for the caller to search
    /// in full.
    /// Markers outside the map are not searched for, so they are not counted as detected.
    /// The regions are searched in parallel.
    pub fn locate_predicted(
        &self,
        detectors: &Pool<Detector>,
        image: &Gray,
        predicted: &Isometry3<f64>,
    ) -> Result<FramePose> {
        let (width, height) = (image.width, image.height);
        let mut regions = predict::regions(self.camera, self.map, predicted, width, height);
        let mut found: Vec<Option<Candidate>> = vec![None; regions.len()];
        // the largest predicted markers whose cards lie in the image, a few at most
        let mut order: Vec<usize> = (0..regions.len())
            .filter(|&i| clear_of_border(&regions[i].corners, self.cells, width, height))
            .collect();
        order.sort_by(|&a, &b| regions[b].side_px.total_cmp(&regions[a].side_px));
        // (a detector's corners may be a few pixels off, their mean less: that marker is
        // then followed from its prediction moved by it, like the others)
        let mut probe = None;
        let mut anchor = None;
        for &k in order.iter().take(ANCHORS) {
            if let Some(placed) = self.follow(image, &regions[k]) {
                anchor = Some((k, placed.pixels(self.camera)));
                found[k] = Some(Candidate::Followed {
                    id: regions[k].id,
                    placed,
                });
                break;
            }
            if let Some(d) = detectors.with(|det| det.detect_in(image, &regions[k]))? {
                anchor = Some((k, d.corners));
                probe = Some(d);
                break;
            }
        }
        let Some((k, anchor)) = anchor else {
            return Ok(FramePose::lost(0, Rejections::default()));
        };
        let shift = anchor
            .iter()
            .zip(&regions[k].corners)
            .fold(Vector2::zeros(), |s, (a, b)| s + (a - b))
            / 4.0;
        for r in &mut regions {
            let moved = r.corners.map(|c| c + shift);
            *r = predict::Region::around(r.id, moved, width, height).unwrap_or(predict::Region {
                corners: moved,
                ..*r
            });
        }
        self.follow_missing(image, &regions, &mut found);
        if found[k].is_none() {
            found[k] = probe.map(Candidate::Detected);
        }
        let followed: Vec<Candidate> = found
            .iter()
            .flatten()
            .filter(|c| matches!(c, Candidate::Followed { .. }))
            .cloned()
            .collect();
        let (taken, _) = self.observations(image, &followed)?;
        // (no pose from them, e.g. too oblique a single marker: the detector searches)
        let refreshed = (found.iter().any(Option::is_none) && !taken.is_empty())
            .then(|| self.pnp(&taken).ok())
            .flatten();
        if let Some(camera_from_world) = refreshed {
            let again = predict::regions(
                self.camera,
                self.map,
                &camera_from_world.inverse(),
                width,
                height,
            );
            for r in &mut regions {
                if let Some(q) = again.iter().find(|q| q.id == r.id) {
                    *r = *q;
                }
            }
            self.follow_missing(image, &regions, &mut found);
        }
        let detected: Vec<Option<Candidate>> = regions
            .par_iter()
            .zip(found)
            .map(|(r, f)| match f {
                Some(c) => Ok(Some(c)),
                None => Ok(detectors
                    .with(|d| d.detect_in(image, r))?
                    .map(Candidate::Detected)),
            })
            .collect::<Result<_>>()?;
        let mut candidates: Vec<Candidate> = detected.into_iter().flatten().collect();
        // most of the markers predicted in the image not found: the prediction is off
        if 4 * candidates.len() < 3 * order.len() {
            return Ok(FramePose::lost(0, Rejections::default()));
        }
        candidates.sort_by_key(Candidate::id);
        self.solve_candidates(image, &candidates)
    }

    /// Follows, in parallel, the markers of `regions` not found yet.
    fn follow_missing(
        &self,
        image: &Gray,
        regions: &[predict::Region],
        found: &mut [Option<Candidate>],
    ) {
        found
            .par_iter_mut()
            .zip(regions)
            .filter(|(f, _)| f.is_none())
            .for_each(|(f, r)| {
                *f = self
                    .follow(image, r)
                    .map(|placed| Candidate::Followed { id: r.id, placed });
            });
    }

    /// A marker's corners found without the detector, where a search region predicts it:
    /// its sides are edge-fitted from the predicted corners (as from a detector's), and the
    /// marker is taken when the fit succeeds and its cells show the region's marker at the
    /// fitted corners ([`code::shows_marker`]). `None` when either fails (then the
    /// detector searches the region), and always for cornerSubPix corners.
    pub fn follow(&self, image: &Gray, region: &predict::Region) -> Option<Placed> {
        let CornerMethod::Edges(opts) = &self.opts.corners else {
            return None;
        };
        let r = corners::refine(image, self.camera, &region.corners, self.cells, opts)?;
        code::shows_marker(
            image,
            self.camera,
            &r.ideal,
            &self.dictionary,
            region.id,
            opts.min_contrast,
        )
        .then(|| Placed::edges(&r))
    }

    /// Locates the next frame of a sequence: in the regions predicted by constant velocity
    /// from the last located frames (`motion`), or in full on the first frame, after a frame
    /// without pose, and when the prediction finds no pose, or leaves a marker out as an
    /// outlier or with cornerSubPix corners; then records the frame in `motion`. A frame
    /// searched in full whose markers lie outside the regions its prediction would have
    /// searched ([`Tracker::prediction_holds`]) marks the frames as
    /// [`Motion::unpredictable`]: the next frame is searched in full without predicting it
    /// (a photo set, a camera that jumps), until a frame's prediction would have held again.
    pub fn locate_next(
        &self,
        detectors: &Pool<Detector>,
        image: &Gray,
        motion: &mut Motion,
    ) -> Result<FramePose> {
        let predicted = motion
            .last
            .map(|last| predict::extrapolate(&last, motion.before.as_ref()));
        let predicted_pose = match &predicted {
            Some(p) if !motion.unpredictable => Some(self.locate_predicted(detectors, image, p)?),
            _ => None,
        };
        let (fp, full) = match predicted_pose {
            // a marker whose edges could not be fitted where a region's detection put its
            // corners, or that misfits the others, may have been found off there (a region
            // is thresholded near its edge otherwise than the full image): the full image is
            // searched then
            Some(fp) if fp.status == Status::Ok && fp.fallback == 0 && fp.rejected.outlier == 0 => {
                (fp, false)
            }
            _ => (detectors.with(|d| self.locate(d, image))?, true),
        };
        *motion = match fp.world_from_camera {
            Some(p) => Motion {
                last: Some(p),
                before: motion.last,
                unpredictable: full
                    && predicted.is_some_and(|q| !self.prediction_holds(&q, &p, image)),
            },
            None => Motion::default(),
        };
        Ok(fp)
    }

    /// Whether the regions predicted from `predicted` (camera -> world) would have held the
    /// markers where the frame's pose `found` puts them: every mapped marker predicted in a
    /// `image`-sized frame from both lies within its region's margin ([`SEARCH_MARGIN_SIDES`]
    /// of its side and [`SEARCH_MARGIN_PX`]) of where it was predicted, and one at least does.
    ///
    /// [`SEARCH_MARGIN_SIDES`]: predict::SEARCH_MARGIN_SIDES
    /// [`SEARCH_MARGIN_PX`]: predict::SEARCH_MARGIN_PX
    pub fn prediction_holds(
        &self,
        predicted: &Isometry3<f64>,
        found: &Isometry3<f64>,
        image: &Gray,
    ) -> bool {
        let regions =
            |pose| predict::regions(self.camera, self.map, pose, image.width, image.height);
        let (before, now) = (regions(predicted), regions(found));
        let mut common = 0;
        for r in &now {
            let Some(q) = before.iter().find(|q| q.id == r.id) else {
                continue;
            };
            let margin = predict::SEARCH_MARGIN_SIDES * q.side_px + predict::SEARCH_MARGIN_PX;
            if q.corners
                .iter()
                .zip(&r.corners)
                .any(|(a, b)| (a - b).amax() > margin)
            {
                return false;
            }
            common += 1;
        }
        common > 0
    }

    /// The mapped candidates' corners (a detection's edge-fitted, or cornerSubPix where the
    /// edges cannot be fitted; a followed marker's as placed), and the candidates left out:
    /// unmapped ids, ids seen twice, and markers whose card reaches the image border.
    pub fn observations(
        &self,
        image: &Gray,
        candidates: &[Candidate],
    ) -> Result<(Vec<Observation>, Rejections)> {
        /// What becomes of one detection.
        enum Fate {
            Used(Observation),
            Unmapped,
            Duplicate,
            Border,
        }
        let edges = match &self.opts.corners {
            CornerMethod::Edges(e) => Some(e),
            CornerMethod::Subpix(_) => None,
        };
        // the markers are independent: their corners are placed in parallel
        let fates: Vec<Result<Fate>> = candidates
            .par_iter()
            .map(|c| {
                let id = c.id();
                let Some(&Some(marker)) = self.index.get(id as usize) else {
                    return Ok(Fate::Unmapped);
                };
                if candidates.iter().filter(|o| o.id() == id).count() > 1 {
                    return Ok(Fate::Duplicate);
                }
                let pixels = match c {
                    Candidate::Detected(d) => d.corners,
                    Candidate::Followed { placed, .. } => placed.pixels(self.camera),
                };
                if !clear_of_border(&pixels, self.cells, image.width, image.height) {
                    return Ok(Fate::Border);
                }
                let p = match c {
                    Candidate::Detected(d) => {
                        placement::place(image, self.camera, d, self.cells, edges)?
                    }
                    Candidate::Followed { placed, .. } => *placed,
                };
                let fallback = edges.is_some() && p.placement == Placement::Subpix;
                Ok(Fate::Used(Observation {
                    marker,
                    corners: p.ideal,
                    weight: if fallback { FALLBACK_WEIGHT } else { 1.0 },
                    sigma_px: p.sigma_px,
                }))
            })
            .collect();
        let mut obs = Vec::with_capacity(candidates.len());
        let mut rejected = Rejections::default();
        for f in fates {
            match f? {
                Fate::Used(o) => obs.push(o),
                Fate::Unmapped => rejected.unmapped += 1,
                Fate::Duplicate => rejected.duplicate += 1,
                Fate::Border => rejected.border += 1,
            }
        }
        Ok((obs, rejected))
    }

    /// The pose from detections in `image`. The outlier threshold T is `outlier_px`, or else
    /// relative to the frame: 10 corner sigmas (median over the markers; from the edge-fit
    /// residuals, 0.1 px for cornerSubPix corners), at least 0.15 px. While the worst marker's
    /// RMS (scaled by the square root of its weight) exceeds T, the pose is solved without
    /// it; if it misfits that pose by more than T and 3x the others' RMS it is dropped, and
    /// so on. A frame whose RMS exceeds `max_rms_px` is rejected.
    pub fn solve(&self, image: &Gray, detections: &[Detection]) -> Result<FramePose> {
        let candidates: Vec<Candidate> = detections
            .iter()
            .cloned()
            .map(Candidate::Detected)
            .collect();
        self.solve_candidates(image, &candidates)
    }

    /// The pose from markers found in `image` ([`Tracker::solve`] for detected and followed
    /// markers alike; both count as detected).
    pub fn solve_candidates(&self, image: &Gray, candidates: &[Candidate]) -> Result<FramePose> {
        let (obs, rejected) = self.observations(image, candidates)?;
        self.solve_observations(obs, rejected, candidates.len())
    }

    /// The pose from a frame's observations ([`Tracker::observations`] of its `detected`
    /// candidates, `rejected` those left out), as [`Tracker::solve`] finds it.
    pub fn solve_observations(
        &self,
        mut obs: Vec<Observation>,
        mut rejected: Rejections,
        detected: usize,
    ) -> Result<FramePose> {
        let min = self.opts.min_markers.max(1);
        if obs.len() < min {
            return Ok(FramePose::lost(detected, rejected));
        }
        let mut pose = self.pnp(&obs)?;
        let mut per_marker = self.residuals(&pose, &obs);
        let threshold = self.opts.outlier_px.unwrap_or_else(|| {
            let sigmas = obs
                .iter()
                .map(|o| o.sigma_px.unwrap_or(SUBPIX_SIGMA_PX))
                .collect();
            OUTLIER_FLOOR_PX.max(OUTLIER_SIGMAS * median(sigmas))
        });
        while obs.len() > min {
            let (worst, &worst_rms) = per_marker
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .unwrap_or((0, &0.0));
            if worst_rms <= threshold {
                break;
            }
            let mut rest = obs.clone();
            let removed = rest.remove(worst);
            let rest_pose = self.pnp(&rest)?;
            let rest_rms = rms(&self.residuals(&rest_pose, &rest), &rest);
            let misfit = self.residuals(&rest_pose, std::slice::from_ref(&removed))[0];
            if misfit <= threshold || misfit <= 3.0 * rest_rms {
                break; // the error is shared, not one marker's
            }
            obs = rest;
            rejected.outlier += 1;
            pose = rest_pose;
            per_marker = self.residuals(&pose, &obs);
        }
        let rms_px = rms(&per_marker, &obs);
        let ok = rms_px <= self.opts.max_rms_px;
        Ok(FramePose {
            world_from_camera: ok.then(|| pose.inverse()),
            markers: obs.len(),
            fallback: obs
                .iter()
                .filter(|o| o.sigma_px.is_none() && o.weight < 1.0)
                .count(),
            detected,
            rejected,
            undecoded: 0,
            rms_px,
            status: if ok { Status::Ok } else { Status::Rejected },
        })
    }

    /// camera_from_world from the observations.
    fn pnp(&self, obs: &[Observation]) -> Result<Isometry3<f64>> {
        let pairs: Vec<Pair> = obs
            .iter()
            .flat_map(|o| {
                self.map.markers[o.marker]
                    .corners()
                    .into_iter()
                    .zip(o.corners)
                    .map(|(world, pixel)| Pair {
                        world,
                        pixel,
                        weight: o.weight,
                    })
            })
            .collect();
        pnp::solve(&self.pinhole, &pairs)
    }

    /// RMS reprojection error (ideal px) of each observed marker's corners at a pose, times
    /// the square root of its weight.
    fn residuals(&self, camera_from_world: &Isometry3<f64>, obs: &[Observation]) -> Vec<f64> {
        obs.iter()
            .map(|o| {
                let sq: f64 = self.map.markers[o.marker]
                    .corners()
                    .iter()
                    .zip(&o.corners)
                    .map(|(p, q)| {
                        (self.pinhole.project(&(camera_from_world * p)) - q).norm_squared()
                    })
                    .sum();
                (o.weight * sq / 4.0).sqrt()
            })
            .collect()
    }
}

/// Weighted RMS of the corners from the per-marker (weight-scaled) RMS values.
fn rms(per_marker: &[f64], obs: &[Observation]) -> f64 {
    let w: f64 = obs.iter().map(|o| o.weight).sum();
    (per_marker.iter().map(|r| r * r).sum::<f64>() / w).sqrt()
}

/// Median of some values (0 when there are none).
fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Whether a marker's card, taken as one cell all around it (`cells` across the marker),
/// lies inside the image (pixel centres 0..width-1, 0..height-1): the edge fit needs the
/// white margin, and a card cut by the border gives skewed corners.
pub fn clear_of_border(
    corners: &[Point2<f64>; 4],
    cells: usize,
    width: usize,
    height: usize,
) -> bool {
    let centre = corners.iter().fold(Vector2::zeros(), |s, c| s + c.coords) / 4.0;
    let grow = (cells as f64 + 2.0) / cells as f64;
    corners.iter().all(|c| {
        let p = centre + (c.coords - centre) * grow;
        p.x >= 0.0 && p.y >= 0.0 && p.x <= width as f64 - 1.0 && p.y <= height as f64 - 1.0
    })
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

/// Tracks every frame of `source`, calling `emit` for each in order. Frames go in chains of
/// [`TrackOptions::full_frame_every`] consecutive frames, chains in parallel; in a chain the
/// first frame is searched in full and each next one in the regions its predecessors predict
/// (see [`Tracker::locate_next`]). `fps` gives the times (required for images; for a video it
/// overrides the container's timestamps). `tick` is called once per frame done (progress).
/// Every frame must have the camera's size.
pub fn track_frames(
    source: &mut FrameSource,
    dictionary: &Dictionary,
    tracker: &Tracker,
    fps: Option<f64>,
    tick: &(dyn Fn() + Sync),
    emit: &mut dyn FnMut(TrackedFrame) -> Result<()>,
) -> Result<u64> {
    let detectors = tracker.detectors(dictionary)?;
    let locate = |frames: &[Frame], names: &[&str]| -> Result<Vec<FramePose>> {
        let mut motion = Motion::default();
        frames
            .iter()
            .zip(names)
            .map(|(f, name)| {
                tracker.check_size(&f.image, name)?;
                tick();
                tracker.locate_next(&detectors, &f.image, &mut motion)
            })
            .collect()
    };
    let time = |index: u64, stamp: Option<f64>| match (fps, stamp) {
        (Some(f), _) => index as f64 / f,
        (None, Some(t)) => t,
        (None, None) => f64::NAN,
    };
    let chain = tracker.opts.full_frame_every.max(1);
    frames::process_chains(source, chain, &locate, &mut |frame, stamp, pose| {
        emit(TrackedFrame {
            frame,
            t_s: time(frame, stamp),
            pose,
        })
    })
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
            if t.text(s)? != "ok" {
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
    use crate::map::marker_map::{self, MarkerMap};
    use crate::render;
    use nalgebra::{Point3, Vector3};

    fn setup() -> (Camera, MarkerMap, Isometry3<f64>) {
        let camera = render::paper_camera();
        let wall = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 1.0),
            marker_map::facing(-Vector3::y()),
        );
        let mut map = MarkerMap::new("ARUCO_MIP_36H12", 0.0992);
        map.markers = marker_map::grid(0, 3, 2, 0.0992, 0.5, &wall);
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
        let image = Gray::filled(1280, 1024, 0);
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
        let fp = tracker
            .solve(&Gray::filled(1280, 1024, 0), &dets[4..5])
            .unwrap();
        let est = fp.world_from_camera.unwrap();
        assert_eq!(fp.markers, 1);
        assert!((est.translation.vector - truth.translation.vector).norm() < 1e-5);
    }
}
