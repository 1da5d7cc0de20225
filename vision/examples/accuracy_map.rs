//! Marker-map accuracy: 20 markers of 99.2 mm on three boards, 60 views at 1-2.5 m, corners
//! with Gaussian pixel noise; RMS distance of every mapped corner from the truth (in the
//! origin marker's frame), over several random scenes.

#[path = "../tests/vision/support/scene.rs"]
mod scene;

use rand::SeedableRng;
use scene::*;
use tarantula_vision::camera::Camera;
use tarantula_vision::map::builder::{self, Settings};
use tarantula_vision::map::marker_map::{MapMarker, MarkerMap};
use tarantula_vision::markers::corners::EdgeOptions;
use tarantula_vision::markers::detect::{Detector, Refinement};
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::render::{self, RayGrid, RenderOptions, Scene};
use tarantula_vision::track::CornerMethod;

/// Renders the scene from every view (blur 0.8 px, noise 2 grey levels, mild distortion),
/// detects and places corners with `method`, and builds the map.
fn rendered(
    truth: &[(u32, nalgebra::Isometry3<f64>)],
    cams: &[nalgebra::Isometry3<f64>],
    method: &CornerMethod,
    settings: &Settings,
) -> (builder::MarkerMap, usize) {
    let camera = Camera::pinhole(1280, 1024, FOCAL, FOCAL, 639.5, 511.5)
        .with_distortion(&[-0.05, 0.02, 0.0, 0.0, 0.0])
        .expect("camera");
    let dict = Dictionary::load("ARUCO_MIP_36H12").expect("dictionary");
    let mut truth_map = MarkerMap::new("ARUCO_MIP_36H12", SIZE);
    truth_map.markers = truth
        .iter()
        .map(|(id, p)| MapMarker::at_pose(*id, SIZE, p))
        .collect();
    let scene = Scene::from_map(&truth_map, dict.clone(), 1.0).expect("scene");
    let rays = RayGrid::new(&camera).expect("rays");
    let refinement = match method {
        CornerMethod::Subpix(w) => Refinement::Subpix(*w),
        CornerMethod::Edges(_) => Refinement::None,
    };
    let detector = Detector::new(&dict, refinement).expect("detector");
    let mut obs = Vec::new();
    let mut fallback = 0;
    for (view, cam) in cams.iter().enumerate() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(view as u64);
        let image = render::render(
            &camera,
            &rays,
            &scene,
            cam,
            &RenderOptions::default(),
            &mut rng,
        )
        .expect("render");
        let detections = detector.detect(&image).expect("detect");
        let (o, subpix) =
            builder::observe(&image, view, &detections, &camera, method, dict.bits() + 2)
                .expect("observe");
        obs.extend(o);
        fallback += subpix;
    }
    (builder::build(&obs, settings).expect("map"), fallback)
}

fn main() {
    let settings = Settings {
        marker_size: SIZE,
        origin: None,
        focal_px: FOCAL,
        max_rms_px: 3.0,
    };
    println!("projected corners, f = {FOCAL} px, {WIDTH} x {HEIGHT} px, 60 views, 20 markers");
    println!(
        "{:>8} {:>6} {:>12} {:>14} {:>14} {:>14} {:>7}",
        "noise_px",
        "seed",
        "observations",
        "origin_rms_mm",
        "aligned_rms_mm",
        "reproj_rms_px",
        "issues"
    );
    for sigma in [0.1, 0.2, 0.3] {
        for seed in 0..5 {
            let truth = three_boards();
            let cams = views(&truth, 60, 100 + seed);
            let obs = observe(&truth, &cams, sigma, 200 + seed);
            let m = builder::build(&obs, &settings).expect("map");
            let (rms, missing) = corner_rms(&truth, &m);
            assert!(missing.is_empty());
            println!(
                "{sigma:>8} {seed:>6} {:>12} {:>14.3} {:>14.3} {:>14.3} {:>7}",
                obs.len(),
                rms * 1e3,
                aligned_rms(&truth, &m) * 1e3,
                m.rms_px,
                m.issues.len()
            );
        }
    }
    println!();
    println!(
        "rendered 1280 x 1024 images (f = {FOCAL} px, mild distortion, blur 0.8 px, noise 2 grey levels)"
    );
    println!(
        "{:>8} {:>6} {:>14} {:>14} {:>14} {:>9}",
        "corners", "seed", "origin_rms_mm", "aligned_rms_mm", "reproj_rms_px", "subpix"
    );
    for seed in 0..3 {
        let truth = three_boards();
        let cams = views(&truth, 60, 11 + seed);
        for (name, method) in [
            ("subpix", CornerMethod::Subpix(5)),
            ("edges", CornerMethod::Edges(EdgeOptions::default())),
        ] {
            let (m, fallback) = rendered(&truth, &cams, &method, &settings);
            let (rms, missing) = corner_rms(&truth, &m);
            assert!(missing.is_empty());
            println!(
                "{name:>8} {seed:>6} {:>14.3} {:>14.3} {:>14.3} {fallback:>9}",
                rms * 1e3,
                aligned_rms(&truth, &m) * 1e3,
                m.rms_px
            );
        }
    }
}
