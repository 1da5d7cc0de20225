//! Tracking accuracy on synthetic frames of a paper-like camera (1280 x 1024 px,
//! f = 2083 px, mild distortion, blur 0.8 px, noise 2 grey levels) looking at 99.2 mm
//! ARUCO_MIP_36H12 markers from 4 to 5 m, against the true poses: the plain OpenCV loop
//! (cornerSubPix corners, SQPnP + LM) beside edge-fitted corners.

use nalgebra::{Isometry3, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tarantula_vision::dictionary::Dictionary;
use tarantula_vision::map_format::{self, MarkerMap};
use tarantula_vision::render::{self, RayGrid, RenderOptions, Scene};
use tarantula_vision::track::{CornerMethod, TrackOptions, Tracker};

fn main() -> tarantula::Result<()> {
    let camera = render::paper_camera();
    let dict = Dictionary::load("ARUCO_MIP_36H12")?;
    // A wall (the map's x-z plane, facing -y) with 3 x 2 markers 0.5 m apart: all six in
    // view from 4-5 m, up to ~20 deg off the wall's normal.
    let wall = Isometry3::from_parts(
        nalgebra::Translation3::new(0.0, 0.0, 1.0),
        map_format::facing(-Vector3::y()),
    );
    let mut map = MarkerMap::new("ARUCO_MIP_36H12", 0.0992);
    map.markers = map_format::grid(0, 3, 2, 0.0992, 0.5, &wall);
    let scene = Scene::from_map(&map, dict.clone(), 1.0)?;
    let rays = RayGrid::new(&camera)?;
    let opts = RenderOptions::default();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let frames = 30;
    let mut views = Vec::new();
    for _ in 0..frames {
        let d = rng.random_range(4.0..5.0);
        let eye = Point3::new(
            rng.random_range(-1.6..1.6),
            -d,
            1.0 + rng.random_range(-0.3..0.3),
        );
        let target = Point3::new(
            rng.random_range(-0.15..0.15),
            0.0,
            1.0 + rng.random_range(-0.1..0.1),
        );
        let up = Vector3::new(rng.random_range(-0.1..0.1), 0.0, 1.0);
        let pose = render::look_at(eye, target, up)?;
        let img = render::render(&camera, &rays, &scene, &pose, &opts, &mut rng)?;
        views.push((pose, img));
    }
    println!(
        "method               frames  lost  markers  position_rms_mm  orientation_rms_deg  reprojection_rms_px"
    );
    for (name, corners) in [
        ("plain, subpix win 5", CornerMethod::Subpix(5)),
        ("plain, subpix win 3", CornerMethod::Subpix(3)),
        (
            "edge-fitted corners",
            CornerMethod::Edges(Default::default()),
        ),
    ] {
        let tracker = Tracker::new(
            &camera,
            &map,
            TrackOptions {
                corners,
                ..Default::default()
            },
        )?;
        let detector = tracker.detector(&dict)?;
        let (mut sp, mut so, mut sr, mut n, mut lost, mut markers) = (0.0, 0.0, 0.0, 0, 0, 0);
        for (truth, img) in &views {
            let fp = tracker.locate(&detector, img)?;
            let Some(est) = fp.world_from_camera else {
                lost += 1;
                continue;
            };
            sp += (est.translation.vector - truth.translation.vector).norm_squared();
            so += est.rotation.angle_to(&truth.rotation).powi(2);
            sr += fp.rms_px * fp.rms_px;
            markers += fp.markers;
            n += 1;
        }
        let n = n.max(1) as f64;
        println!(
            "{name:<20} {frames:>7} {lost:>5} {:>8.1} {:>16.2} {:>20.4} {:>20.3}",
            markers as f64 / n,
            (sp / n).sqrt() * 1000.0,
            (so / n).sqrt().to_degrees(),
            (sr / n).sqrt()
        );
    }
    Ok(())
}
