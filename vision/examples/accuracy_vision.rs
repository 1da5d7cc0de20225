//! Tracking accuracy on synthetic frames of a paper-like camera (1280 x 1024 px,
//! f = 2083 px) looking at six 99.2 mm ARUCO_MIP_36H12 markers from 4 to 5 m, against the
//! true poses, under blur and noise, on frames from two independent image formations: the
//! library's renderer (with mild distortion) and the tests' homography warp (pinhole). The
//! plain OpenCV loop (cornerSubPix corners with the marker-scaled window, weighted PnP)
//! beside edge-fitted corners, and the corners themselves against their true projections.
//! `-- FRAMES` sets the frames per condition (30).

#[path = "../tests/vision/support/tracking.rs"]
mod tracking;
#[path = "../tests/vision/support/warp.rs"]
mod warp;

use tarantula_vision::track::{CornerMethod, TrackOptions};
use tracking::Renderer;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(30);
    let poses = tracking::views(n, 5);
    println!(
        "renderer  blur_px  noise  method  frames  lost  markers  position_rms_mm  orientation_rms_deg  reprojection_rms_px  corner_rms_px  corner_bias_px"
    );
    for renderer in [Renderer::Library, Renderer::Warp] {
        for (blur, noise) in [
            (0.0, 0.0),
            (0.8, 2.0),
            (1.2, 2.0),
            (1.2, 4.0),
            (1.6, 2.0),
            (2.0, 2.0),
        ] {
            let frames = tracking::frames(renderer, &poses, blur, noise, 11);
            for (name, corners) in [
                ("subpix", CornerMethod::Subpix(5)),
                ("edges", CornerMethod::Edges(Default::default())),
            ] {
                let s = tracking::score(
                    renderer,
                    &poses,
                    &frames,
                    TrackOptions {
                        corners,
                        ..Default::default()
                    },
                );
                println!(
                    "{:<9} {blur:>7.1} {noise:>6.1}  {name:<6} {:>7} {:>5} {:>8.1} {:>16.2} {:>20.4} {:>20.3} {:>14.3} {:>15.4}",
                    format!("{renderer:?}").to_lowercase(),
                    s.frames,
                    s.lost,
                    s.markers,
                    s.position_mm,
                    s.orientation_deg,
                    s.reprojection_px,
                    s.corner_rms_px,
                    s.corner_bias_px
                );
            }
        }
    }
}
