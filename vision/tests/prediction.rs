//! Tracking a sequence by searching only the predicted marker regions gives the markers and
//! poses of full-frame detection on every frame: a walk past the wall, with a wobble of the
//! view direction (not constant velocity) and a column of markers entering the view, imaged by
//! two independent image formations.

#[path = "support/tracking.rs"]
mod tracking;
#[path = "support/warp.rs"]
mod warp;

use nalgebra::{Isometry3, Point3, Vector3};
use tarantula_vision::dictionary::Dictionary;
use tarantula_vision::predict;
use tarantula_vision::render;
use tarantula_vision::track::{CornerMethod, FramePose, Motion, Status, TrackOptions, Tracker};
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

fn check(r: Renderer, corners: CornerMethod, position_m: f64, angle_rad: f64) {
    let poses = walk();
    let frames = tracking::frames(r, &poses, 0.8, 2.0, 9);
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
        assert_eq!(
            (other.status, other.markers, other.fallback, other.rejected),
            (full.status, full.markers, full.fallback, full.rejected),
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
            same(
                &full,
                &only,
                &format!("{r:?}, frame {k}: full {full:?}, regions {only:?}"),
            );
        }
        full_poses.push(full.world_from_camera.unwrap());
        counts.push(full.markers);
    }
    // the walk does bring markers into view
    assert!(
        counts[0] < 6 && counts.last() == Some(&6),
        "{r:?}: {counts:?}"
    );
}

#[test]
fn predicted_regions_find_what_full_frames_find_edges() {
    for r in [Renderer::Library, Renderer::Warp] {
        check(r, CornerMethod::Edges(Default::default()), 1e-5, 2e-6);
    }
}

#[test]
fn predicted_regions_find_what_full_frames_find_subpix() {
    for r in [Renderer::Library, Renderer::Warp] {
        check(r, CornerMethod::Subpix(5), 1e-5, 2e-6);
    }
}
