//! Map building on projected corners with noise: accuracy, ambiguity, unlinked markers and
//! disagreeing views.
#![cfg(feature = "vision")]

#[path = "map_support/scene.rs"]
mod scene;
use scene::*;
use tarantula::vision::map::{self, Settings};

fn settings() -> Settings {
    Settings {
        marker_size: SIZE,
        origin: None,
        focal_px: FOCAL,
        max_rms_px: 3.0,
    }
}

#[test]
fn twenty_markers_sixty_views_within_a_millimetre() {
    let truth = three_boards();
    assert_eq!(truth.len(), 20);
    let cams = views(&truth, 60, 1);
    let obs = observe(&truth, &cams, 0.3, 2);
    let m = map::build(&obs, &settings()).unwrap();
    let (rms, missing) = corner_rms(&truth, &m);
    assert!(
        missing.is_empty(),
        "missing {missing:?}, issues {:?}",
        m.issues
    );
    assert!(rms < 1e-3, "corner RMS {rms} m");
    assert!(m.rms_px < 0.5, "{}", m.rms_px);
    assert_eq!(m.views.len(), 60);
    println!(
        "corner RMS {:.3} mm, reprojection {:.3} px, {} iterations",
        rms * 1e3,
        m.rms_px,
        m.iterations
    );
}
