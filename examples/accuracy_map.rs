//! Marker-map accuracy: 20 markers of 99.2 mm on three boards, 60 views at 1-2.5 m, corners
//! with Gaussian pixel noise; RMS distance of every mapped corner from the truth (in the
//! origin marker's frame), over several random scenes.

#[path = "../tests/map_support/scene.rs"]
mod scene;

use scene::*;
use tarantula::vision::map::{self, Settings};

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
            let m = map::build(&obs, &settings).expect("map");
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
}
