//! The full-image search at half resolution: on independent views (a photo set, nothing to
//! predict), textured surroundings, imaged by two independent image formations, it finds the
//! markers the whole image at full resolution gives, with their poses, also where the markers
//! are small (30 px: cells of under 2 px at half resolution); and a sequence of unrelated
//! frames is searched in full without predicting each from the last.

use crate::support::tracking;

use nalgebra::{Isometry3, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tarantula_vision::markers::detect::{Detector, Found, Refinement, Resolution};
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::markers::placement::{self, Placement};
use tarantula_vision::render;
use tarantula_vision::track::{FramePose, Motion, Status, TrackOptions, Tracker};
use tracking::{Renderer, Scenery};

/// `n` views of the wall from `near`..`far` m, each turned about the view direction at random
/// (any roll), the wall's six markers in view.
fn random_views(n: usize, near: f64, far: f64, seed: u64) -> Vec<Isometry3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let d = rng.random_range(near..far);
            let eye = Point3::new(rng.random_range(-1.2..1.2), -d, 1.0);
            let target = Point3::new(rng.random_range(-0.1..0.1), 0.0, 1.0);
            let roll = rng.random_range(-0.6..0.6f64);
            let up = Vector3::new(roll.sin(), 0.0, roll.cos());
            render::look_at(eye, target, up).unwrap()
        })
        .collect()
}

/// Position error of a frame's pose against the truth, m.
fn error_m(fp: &FramePose, truth: &Isometry3<f64>) -> f64 {
    (fp.world_from_camera.unwrap().translation.vector - truth.translation.vector).norm()
}

/// `locate` (half resolution first) against the full-resolution detector's markers, on views
/// from `near`..`far` m: the same markers used, none with cornerSubPix corners, the poses as
/// close to the truth (within `same_m` of each other); with `all_at_half`, the
/// half-resolution detector alone finds the full one's markers, corners within 2.5 px of its
/// contour corners (a pixel or two off either way; the edge fit starts from either).
fn check(near: f64, far: f64, same_m: f64, all_at_half: bool) {
    let map = tracking::wall();
    let dict = Dictionary::load(&map.dictionary).unwrap();
    let poses = random_views(6, near, far, 31);
    let scenery = Scenery {
        blur_px: 0.8,
        noise: 2.0,
        texture: 30.0,
        ..Default::default()
    };
    for r in [Renderer::Library, Renderer::Warp] {
        let cam = tracking::camera(r);
        let tracker = Tracker::new(&cam, &map, TrackOptions::default()).unwrap();
        let detector = tracker.detector(&dict).unwrap();
        let frames = tracking::frames_in(r, &poses, &scenery, 5);
        for (k, (image, truth)) in frames.iter().zip(&poses).enumerate() {
            let detections = detector.detect(image).unwrap();
            if all_at_half {
                let half = detector.detect_decimated(image).unwrap();
                let ids = |d: &[tarantula_vision::markers::detect::Detection]| {
                    d.iter().map(|d| d.id).collect::<Vec<u32>>()
                };
                assert_eq!(ids(&half), ids(&detections), "{r:?}, view {k}");
                for (a, b) in half.iter().zip(&detections) {
                    for (p, q) in a.corners.iter().zip(&b.corners) {
                        assert!((p - q).norm() < 2.5, "{r:?}, view {k}: {a:?} {b:?}");
                    }
                }
            }
            let full = tracker.solve(image, &detections).unwrap();
            let half = tracker.locate(&detector, image).unwrap();
            let at = format!("{r:?}, {near}-{far} m, view {k}: full {full:?}, half {half:?}");
            assert_eq!((full.status, full.markers), (Status::Ok, 6), "{at}");
            assert_eq!(
                (half.status, half.markers, half.fallback, half.rejected),
                (full.status, full.markers, full.fallback, full.rejected),
                "{at}"
            );
            let (a, b) = (error_m(&full, truth), error_m(&half, truth));
            assert!((a - b).abs() < same_m, "{at}: {a} {b}");
            let moved = (full.world_from_camera.unwrap().translation.vector
                - half.world_from_camera.unwrap().translation.vector)
                .norm();
            assert!(moved < same_m, "{at}: {moved}");
        }
    }
}

#[test]
fn the_half_resolution_search_finds_what_the_full_image_gives() {
    // markers of 40-50 px; the corners' start differs, their end by hundredths of a pixel
    check(4.0, 5.0, 2e-4, true);
}

#[test]
fn small_markers_are_found_at_full_resolution() {
    // markers of about 30 px (cells of 1.9 px at half resolution)
    check(6.8, 7.2, 1e-3, false);
}

#[test]
fn unrelated_frames_are_not_predicted() {
    let map = tracking::wall();
    let dict = Dictionary::load(&map.dictionary).unwrap();
    let poses = random_views(5, 4.0, 5.0, 7);
    let r = Renderer::Library;
    let cam = tracking::camera(r);
    let tracker = Tracker::new(&cam, &map, TrackOptions::default()).unwrap();
    let detector = tracker.detector(&dict).unwrap();
    let detectors = tracker.detectors(&dict).unwrap();
    let frames = tracking::frames(r, &poses, 0.8, 2.0, 9);
    let mut motion = Motion::default();
    for (k, image) in frames.iter().enumerate() {
        let next = tracker.locate_next(&detectors, image, &mut motion).unwrap();
        assert_eq!(next, tracker.locate(&detector, image).unwrap(), "view {k}");
        // the first frame has nothing to predict from; every next one lies elsewhere than
        // the frames before predict it
        assert_eq!(motion.unpredictable, k > 0, "view {k}");
    }
    // a frame that the frames before do predict ends it
    let mut still = motion;
    tracker
        .locate_next(&detectors, &frames[4], &mut still)
        .unwrap();
    assert!(still.unpredictable, "the last two frames are unrelated");
    tracker
        .locate_next(&detectors, &frames[4], &mut still)
        .unwrap();
    assert!(!still.unpredictable, "the same view again, still");
}

/// `track detect` and `track map` search a photo set as [`placement::search_and_place`]
/// does: with edge-fitted corners at half resolution, where that finds the markers. On views at
/// `near`..`far` m, both image formations, textured surroundings, its markers are the full
/// search's and their edge-fitted corners within `same_px` of the full search's; with
/// `at_half`, every view's search stayed at half resolution.
fn photo_set(near: f64, far: f64, same_px: f64, at_half: bool) {
    let map = tracking::wall();
    let dict = Dictionary::load(&map.dictionary).unwrap();
    let cells = dict.bits() + 2;
    let poses = random_views(6, near, far, 43);
    let scenery = Scenery {
        blur_px: 0.8,
        noise: 2.0,
        texture: 30.0,
        ..Default::default()
    };
    let edges = tarantula_vision::markers::corners::EdgeOptions::default();
    for r in [Renderer::Library, Renderer::Warp] {
        let cam = tracking::camera(r);
        let detector = Detector::new(&dict, Refinement::None).unwrap();
        for (k, image) in tracking::frames_in(r, &poses, &scenery, 11)
            .iter()
            .enumerate()
        {
            let at = format!("{r:?}, {near}-{far} m, view {k}");
            let full = detector.search(image, Resolution::Full).unwrap();
            let (suited, placed) =
                placement::search_and_place(image, &cam, &detector, cells, Some(&edges)).unwrap();
            assert_eq!(full.markers.len(), 6, "{at}");
            assert_eq!(suited.at == Resolution::Half, at_half, "{at}");
            let ids = |f: &Found| f.markers.iter().map(|d| d.id).collect::<Vec<u32>>();
            assert_eq!(ids(&suited), ids(&full), "{at}");
            for (a, b) in placed.iter().zip(&full.markers) {
                assert_eq!(a.placement, Placement::Edges, "{at}");
                let b = placement::place(image, &cam, b, cells, Some(&edges)).unwrap();
                for (p, q) in a.pixels(&cam).iter().zip(&b.pixels(&cam)) {
                    assert!((p - q).norm() < same_px, "{at}: {p} vs {q}");
                }
            }
        }
    }
}

#[test]
fn a_photo_set_at_half_resolution_has_the_full_resolution_corners() {
    photo_set(4.0, 5.0, 0.02, true);
}

#[test]
fn a_photo_set_of_small_markers_is_searched_in_full() {
    // markers of about 30 px, cells of 3.7 px: the full search's markers and corners
    photo_set(6.8, 7.2, 1e-9, false);
}
