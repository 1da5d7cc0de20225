//! Tracking a sequence by following the predicted markers and searching only their regions
//! gives the markers and poses of full-frame detection on every frame: a walk past the wall,
//! with a wobble of the view direction (not constant velocity) and a column of markers
//! entering the view, smooth and with the camera shaken every frame, imaged by two
//! independent image formations.

use crate::support::tracking;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use tarantula_vision::camera::pnp::Pinhole;
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::markers::placement::{self, Placed, Placement};
use tarantula_vision::render;
use tarantula_vision::track::predict;
use tarantula_vision::track::{
    CornerMethod, FramePose, Motion, Rejections, Status, TrackOptions, Tracker, clear_of_border,
};
use tracking::Renderer;

/// 24 views 4.5 m from the wall, sliding 3.5 cm a frame to the right (about 16 px) while the
/// view direction wobbles; the wall's right column comes into view on the way.
fn walk() -> Vec<Isometry3<f64>> {
    (0..24)
        .map(|k| {
            let k = f64::from(k);
            let x = -1.3 + 0.035 * k;
            let eye = Point3::new(x, -4.5, 1.0 + 0.01 * k);
            let target = Point3::new(x + 0.15 * (k / 3.0).sin(), 0.0, 1.0);
            render::look_at(eye, target, Vector3::z()).unwrap()
        })
        .collect()
}

/// The walk with the camera shaken every frame: a random turn of 0.15 deg RMS about each
/// axis (about 5 px in the image, some 13 px off the constant-velocity prediction).
fn shaken_walk() -> Vec<Isometry3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let turn = Normal::new(0.0, 0.15f64.to_radians()).unwrap();
    walk()
        .into_iter()
        .map(|p| {
            let shake = Vector3::new(
                turn.sample(&mut rng),
                turn.sample(&mut rng),
                turn.sample(&mut rng),
            );
            p * UnitQuaternion::from_scaled_axis(shake)
        })
        .collect()
}

fn check(
    r: Renderer,
    corners: CornerMethod,
    poses: &[Isometry3<f64>],
    position_m: f64,
    angle_rad: f64,
    most_deferred: usize,
) {
    let frames = tracking::frames(r, poses, 0.8, 2.0, 9);
    let map = tracking::wall();
    let cam = tracking::camera(r);
    let dict = Dictionary::load(&map.dictionary).unwrap();
    let opts = TrackOptions {
        corners,
        ..Default::default()
    };
    let tracker = Tracker::new(&cam, &map, opts).unwrap();
    let detector = tracker.detector(&dict).unwrap();
    let detectors = tracker.detectors(&dict).unwrap();
    let same = |full: &FramePose, other: &FramePose, at: &str| {
        assert_eq!(full.status, Status::Ok, "{at}");
        // (the regions may find a marker whose card the image border cuts, and the full
        // search not: both leave it out)
        let border = Rejections {
            border: full.rejected.border.max(other.rejected.border),
            ..full.rejected
        };
        assert_eq!(
            (other.status, other.markers, other.fallback, other.rejected),
            (full.status, full.markers, full.fallback, border),
            "{at}"
        );
        let (a, b) = (
            full.world_from_camera.unwrap(),
            other.world_from_camera.unwrap(),
        );
        assert!(
            (a.translation.vector - b.translation.vector).norm() < position_m,
            "{at}"
        );
        assert!(a.rotation.angle_to(&b.rotation) < angle_rad, "{at}");
    };
    let mut motion = Motion::default();
    let mut full_poses = Vec::new();
    let mut counts = Vec::new();
    let mut deferred = 0;
    for (k, image) in frames.iter().enumerate() {
        let full = tracker.locate(&detector, image).unwrap();
        // the sequence as `track poses` runs it (a frame the prediction misses is searched in
        // full again) ...
        let next = tracker.locate_next(&detectors, image, &mut motion).unwrap();
        same(
            &full,
            &next,
            &format!("{r:?}, frame {k}: full {full:?}, sequence {next:?}"),
        );
        // ... and the predicted regions alone, from the two frames before
        if k >= 2 {
            let predicted = predict::extrapolate(&full_poses[k - 1], Some(&full_poses[k - 2]));
            let only = tracker
                .locate_predicted(&detectors, image, &predicted)
                .unwrap();
            // a prediction too far off to place any marker, or regions that leave a marker
            // out as an outlier, leave the frame to the full search (as the sequence above
            // does)
            if (only.status == Status::Lost && only.detected == 0) || only.rejected.outlier > 0 {
                deferred += 1;
            } else {
                same(
                    &full,
                    &only,
                    &format!("{r:?}, frame {k}: full {full:?}, regions {only:?}"),
                );
            }
        }
        full_poses.push(full.world_from_camera.unwrap());
        counts.push(full.markers);
    }
    // the walk does bring markers into view
    assert!(
        counts[0] < 6 && counts.last() == Some(&6),
        "{r:?}: {counts:?}"
    );
    assert!(
        deferred <= most_deferred,
        "{r:?}: {deferred} frames left to the full search"
    );
}

#[test]
fn predicted_regions_find_what_full_frames_find_edges() {
    for r in [Renderer::Library, Renderer::Warp] {
        let edges = || CornerMethod::Edges(Default::default());
        check(r, edges(), &walk(), 1e-5, 2e-6, 0);
        check(r, edges(), &shaken_walk(), 1e-5, 2e-6, 6);
    }
}

#[test]
fn predicted_regions_find_what_full_frames_find_subpix() {
    for r in [Renderer::Library, Renderer::Warp] {
        check(r, CornerMethod::Subpix(5), &walk(), 1e-5, 2e-6, 0);
        // shaken, a marker may lie near the edge of its region, which is thresholded there
        // otherwise than the full image: cornerSubPix starts elsewhere (2.4 mm, 0.03 deg
        // apart at most when measured; the plain loop's own error is 7-15 mm RMS)
        check(r, CornerMethod::Subpix(5), &shaken_walk(), 5e-3, 1e-3, 6);
    }
}

/// Corners from two starts of the edge fit that are the same, px: under blur the fit's survey
/// of the blur is taken where the passes have got to, so its end depends on the start by a
/// few hundredths of a pixel, under the corners' own error.
const SAME_PX: f64 = 0.05;

/// A marker followed from its predicted corners has the corners the detector's corners lead
/// to (within [`SAME_PX`], and as close to the truth); followed from corners a few pixels off
/// it has them too, or is not taken (the detector then searches its region); a region
/// predicting another marker's id is never taken.
fn check_follow(r: Renderer, blur_px: f64) {
    let poses = walk();
    let frames = tracking::frames(r, &poses, blur_px, 2.0, 21);
    let map = tracking::wall();
    let cam = tracking::camera(r);
    let dict = Dictionary::load(&map.dictionary).unwrap();
    let tracker = Tracker::new(&cam, &map, TrackOptions::default()).unwrap();
    let detector = tracker.detector(&dict).unwrap();
    let edges = match TrackOptions::default().corners {
        CornerMethod::Edges(e) => e,
        CornerMethod::Subpix(_) => unreachable!(),
    };
    let cells = dict.bits() + 2;
    let (mut followed, mut declined) = (0, 0);
    // the corners' summed distances from the truth: from the detector's corners, followed
    let mut errors = (0.0, 0.0);
    for (k, (image, pose)) in frames.iter().zip(&poses).enumerate().step_by(5) {
        let detections = detector.detect(image).unwrap();
        for region in predict::regions(&cam, &map, pose, image.width, image.height) {
            let at = format!("{r:?}, blur {blur_px}, frame {k}, marker {}", region.id);
            let Some(d) = detections.iter().find(|d| d.id == region.id) else {
                continue;
            };
            if !clear_of_border(&d.corners, cells, image.width, image.height) {
                continue;
            }
            let want = placement::place(image, &cam, d, cells, Some(&edges)).unwrap();
            assert_eq!(want.placement, Placement::Edges, "{at}");
            let close = |p: &Placed| {
                p.ideal
                    .iter()
                    .zip(&want.ideal)
                    .map(|(a, b)| (a - b).norm())
                    .fold(0.0, f64::max)
            };
            let got = tracker.follow(image, &region).expect(&at);
            assert!(close(&got) < SAME_PX, "{at}: {}", close(&got));
            let truth = map
                .markers
                .iter()
                .find(|m| m.id == region.id)
                .unwrap()
                .corners()
                .map(|w| Pinhole::of(&cam).project(&pose.inverse_transform_point(&w)));
            let error = |p: &Placed| -> f64 {
                p.ideal
                    .iter()
                    .zip(&truth)
                    .map(|(a, b)| (a - b).norm())
                    .sum()
            };
            errors.0 += error(&want);
            errors.1 += error(&got);
            for shift in [0.7, 1.5, 3.0, 5.0, 8.0] {
                let mut off = region;
                for c in &mut off.corners {
                    c.x += shift;
                    c.y -= 0.5 * shift;
                }
                match tracker.follow(image, &off) {
                    Some(p) => {
                        assert!(close(&p) < SAME_PX, "{at}, shift {shift}: {}", close(&p));
                        followed += 1;
                    }
                    None => {
                        assert!(shift > 1.5, "{at}, shift {shift}: not followed");
                        declined += 1;
                    }
                }
            }
            let other = map.markers.iter().find(|m| m.id != region.id).unwrap().id;
            let wrong = predict::Region {
                id: other,
                ..region
            };
            assert!(tracker.follow(image, &wrong).is_none(), "{at}: as {other}");
        }
    }
    assert!(followed > 20 && declined > 20, "{followed} {declined}");
    assert!(
        errors.1 <= 1.05 * errors.0,
        "{r:?}, blur {blur_px}: {errors:?}"
    );
}

#[test]
fn a_followed_marker_has_the_detected_markers_corners() {
    for r in [Renderer::Library, Renderer::Warp] {
        for blur in [0.8, 1.6] {
            check_follow(r, blur);
        }
    }
}
