//! Recall: on sharp frames from two independent image formations every marker whose card is
//! in the frame is detected and used, and every detected marker that is not used is left out
//! for a stated reason (its card reaches the image border). The truth is the projection of
//! each card's corners through the true camera pose.

use crate::support::tracking;

use nalgebra::{Isometry3, Point3, Vector3};
use tarantula_vision::map::marker_map::local_corners;
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::render;
use tarantula_vision::track::{Rejections, Tracker};
use tracking::Renderer;

/// A marker's card (one cell of white around it) against the frame, from its true projection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Card {
    /// All four card corners at least `MARGIN_PX` inside the frame.
    Inside,
    /// A card corner at least `MARGIN_PX` outside, or behind the camera.
    Cut,
    /// Within `MARGIN_PX` of the border: may go either way.
    Close,
}

/// How far from the border (px) a card corner must be to count as inside or cut.
const MARGIN_PX: f64 = 3.0;

/// Every wall marker's card against the frame seen from `world_from_camera`.
fn cards(r: Renderer, world_from_camera: &Isometry3<f64>) -> Vec<Card> {
    let map = tracking::wall();
    let cam = tracking::camera(r);
    let (w, h) = cam.size.map(|(w, h)| (f64::from(w), f64::from(h))).unwrap();
    let cells = 8.0; // 6 x 6 bits and the black border
    let card = local_corners(map.marker_size_m * (cells + 2.0) / cells);
    map.markers
        .iter()
        .map(|m| {
            let mut close = false;
            for c in &card {
                let p = world_from_camera.inverse_transform_point(&(m.pose() * c));
                let Some(px) = cam.project(&p) else {
                    return Card::Cut;
                };
                let inside = |v: f64, n: f64| v >= MARGIN_PX && v <= n - 1.0 - MARGIN_PX;
                let outside = |v: f64, n: f64| v < -MARGIN_PX || v > n - 1.0 + MARGIN_PX;
                if outside(px.x, w) || outside(px.y, h) {
                    return Card::Cut;
                }
                close |= !inside(px.x, w) || !inside(px.y, h);
            }
            if close { Card::Close } else { Card::Inside }
        })
        .collect()
}

/// Views at 4-5 m as the accuracy tests use, and views looking past the wall's side so that a
/// column of markers is cut by the frame's edge.
fn views() -> Vec<Isometry3<f64>> {
    let mut v = tracking::views(10, 21);
    for k in 0..8 {
        let x = 0.7 + 0.08 * f64::from(k);
        let side = if k % 2 == 0 { 1.0 } else { -1.0 };
        let eye = Point3::new(side * x, -4.5, 1.0);
        let target = Point3::new(side * (x + 0.05), 0.0, 1.0);
        v.push(render::look_at(eye, target, Vector3::z()).unwrap());
    }
    v
}

#[test]
fn every_marker_whose_card_is_in_a_sharp_frame_is_used() {
    let poses = views();
    let map = tracking::wall();
    let dict = Dictionary::load(&map.dictionary).unwrap();
    for r in [Renderer::Library, Renderer::Warp] {
        let cam = tracking::camera(r);
        let tracker = Tracker::new(&cam, &map, Default::default()).unwrap();
        let detector = tracker.detector(&dict).unwrap();
        for noise in [0.0, 2.0] {
            let frames = tracking::frames(r, &poses, 0.0, noise, 3);
            let (mut used, mut inside, mut cut_frames) = (0, 0, 0);
            for (k, (pose, image)) in poses.iter().zip(&frames).enumerate() {
                let truth = cards(r, pose);
                let count = |c: Card| truth.iter().filter(|&&t| t == c).count();
                let (n_inside, n_close) = (count(Card::Inside), count(Card::Close));
                let fp = tracker.locate(&detector, image).unwrap();
                let at = format!("{r:?}, noise {noise}, view {k}: cards {truth:?}, {fp:?}");
                assert!(
                    fp.markers >= n_inside && fp.markers <= n_inside + n_close,
                    "{at}"
                );
                // what was detected and not used was left out for its card at the border
                let border_only = Rejections {
                    border: fp.rejected.border,
                    ..Default::default()
                };
                assert_eq!(fp.rejected, border_only, "{at}");
                assert_eq!(fp.detected, fp.markers + fp.rejected.border, "{at}");
                used += fp.markers;
                inside += n_inside;
                cut_frames += usize::from(count(Card::Cut) > 0);
            }
            assert!(cut_frames >= 6, "{r:?}: the edge views cut a column");
            assert!(used >= inside && inside >= 5 * poses.len() / 2, "{r:?}");
        }
    }
}
