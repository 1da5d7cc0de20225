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
use tracking::{Renderer, Scenery};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(30);
    let poses = tracking::views(n, 5);
    println!(
        "renderer  blur_px  noise  texture  motion_px  method  frames  lost  markers  fallbacks  position_rms_mm  orientation_rms_deg  reprojection_rms_px  corner_rms_px  corner_bias_px"
    );
    let plain = |blur_px, noise| Scenery {
        blur_px,
        noise,
        ..Default::default()
    };
    let textured = |blur_px| Scenery {
        texture: 30.0,
        ..plain(blur_px, 2.0)
    };
    let moving = |motion_px| Scenery {
        motion_px,
        motion_deg: 30.0,
        ..textured(0.8)
    };
    let sceneries = [
        plain(0.0, 0.0),
        plain(0.8, 2.0),
        plain(1.2, 2.0),
        plain(1.2, 4.0),
        plain(1.6, 2.0),
        plain(2.0, 2.0),
        textured(0.8),
        textured(1.2),
        textured(1.6),
        textured(2.0),
        moving(3.0),
        moving(6.0),
        moving(9.0),
    ];
    for renderer in [Renderer::Library, Renderer::Warp] {
        for scenery in &sceneries {
            let frames = tracking::frames_in(renderer, &poses, scenery, 11);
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
                    "{:<9} {:>7.1} {:>6.1} {:>8.0} {:>10.1}  {name:<6} {:>7} {:>5} {:>8.2} {:>10} {:>16.2} {:>20.4} {:>20.3} {:>14.3} {:>15.4}",
                    format!("{renderer:?}").to_lowercase(),
                    scenery.blur_px,
                    scenery.noise,
                    scenery.texture,
                    scenery.motion_px,
                    s.frames,
                    s.lost,
                    s.markers,
                    s.fallbacks,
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
