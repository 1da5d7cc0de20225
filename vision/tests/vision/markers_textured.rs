//! Tracking on markers whose cards stand on a textured surface, as walls, floors and
//! workshops are, imaged two independent ways that differ in where the texture lies: the
//! library's renderer (a distant backdrop over the world's directions, grain 3 px, with the
//! camera's distortion) and the tests' homography warp (the wall the cards hang on, grain
//! 4 mm, pinhole); and under a straight motion blur.

use crate::support::tracking::{self, Renderer, Scenery};

/// The views of the README's accuracy table on a texture of 30 grey levels: position RMS
/// (mm) and the corners' RMS distance from their true projections (px) within the bounds
/// below, the corners unbiased, every marker used and no more than one in a hundred left
/// with cornerSubPix corners (at 2.0 px of blur, where the targets are not met, looser: a
/// few markers dropped as outliers or left with cornerSubPix corners). The survey of each side's blur and card edge took the texture
/// beyond the card for an edge: at 1.6 px half the markers fell back to cornerSubPix and
/// the poses were 30 mm off.
#[test]
fn textured_surroundings_leave_the_edge_fit_as_accurate() {
    let poses = tracking::views(12, 5);
    for r in [Renderer::Library, Renderer::Warp] {
        for (blur_px, mm, px, bias, markers, fallbacks) in [
            (0.8, 1.0, 0.04, 0.005, 6.0, 0.01),
            (1.2, 1.3, 0.05, 0.005, 6.0, 0.01),
            (1.6, 2.0, 0.07, 0.005, 6.0, 0.01),
            (2.0, 6.0, 0.25, 0.02, 5.75, 0.04),
        ] {
            let scenery = Scenery {
                blur_px,
                noise: 2.0,
                texture: 30.0,
                ..Default::default()
            };
            let frames = tracking::frames_in(r, &poses, &scenery, 11);
            let s = tracking::score(r, &poses, &frames, Default::default());
            let at = format!("{r:?}, blur {blur_px} px on texture: {s:?}");
            assert_eq!(s.lost, 0, "{at}");
            assert!(s.markers >= markers, "{at}");
            assert!(s.fallbacks as f64 <= fallbacks * s.used as f64, "{at}");
            assert!(s.position_mm <= mm, "{at}");
            assert!(s.corner_rms_px <= px, "{at}");
            assert!(s.corner_bias_px.abs() <= bias, "{at}");
        }
    }
}

/// A straight motion blur of 3 px (at 30 deg, over a blur of 0.8 px, on the texture) keeps
/// the corners within 0.04 px and the poses within 1.2 mm on both image formations.
#[test]
fn a_short_motion_blur_keeps_the_poses() {
    let poses = tracking::views(12, 5);
    for r in [Renderer::Library, Renderer::Warp] {
        let scenery = Scenery {
            blur_px: 0.8,
            noise: 2.0,
            texture: 30.0,
            motion_px: 3.0,
            motion_deg: 30.0,
        };
        let frames = tracking::frames_in(r, &poses, &scenery, 11);
        let s = tracking::score(r, &poses, &frames, Default::default());
        let at = format!("{r:?}, motion blur 3 px: {s:?}");
        assert_eq!(s.lost, 0, "{at}");
        assert_eq!(s.markers, 6.0, "{at}");
        assert_eq!(s.fallbacks, 0, "{at}");
        assert!(s.position_mm <= 1.2, "{at}");
        assert!(s.corner_rms_px <= 0.04, "{at}");
    }
}

/// A straight motion blur of 6 px (over a blur of 0.8 px, on the texture), across and along
/// the sides and between: the poses within 2 mm on both image formations. A box that long is
/// longer than a cell (5.75 px) across the sides it crosses: no plateau of black is left
/// there for their levels, which are held at the marker's sharpest side's; fitted free, they
/// traded off against the edge's position and the poses were 7-12 mm off, with markers
/// dropped as outliers. Diagonal motion, which crosses all four sides alike (4.2 px each),
/// leaves no side sharper to take the levels from: they are the marker's own, read where
/// its cells leave plateaus of black and white within the blur (with the sides' fitted
/// levels, 3.4 / 3.9 mm and corners 0.12 / 0.14 px).
#[test]
fn a_long_motion_blur_keeps_the_poses() {
    let poses = tracking::views(12, 5);
    for r in [Renderer::Library, Renderer::Warp] {
        for (motion_deg, mm, px) in [
            (0.0, 2.0, 0.08),
            (30.0, 2.0, 0.08),
            (60.0, 2.0, 0.08),
            (90.0, 2.0, 0.1),
            (135.0, 2.0, 0.08),
        ] {
            let scenery = Scenery {
                blur_px: 0.8,
                noise: 2.0,
                texture: 30.0,
                motion_px: 6.0,
                motion_deg,
            };
            let frames = tracking::frames_in(r, &poses, &scenery, 11);
            let s = tracking::score(r, &poses, &frames, Default::default());
            let at = format!("{r:?}, motion blur 6 px at {motion_deg} deg: {s:?}");
            assert_eq!(s.lost, 0, "{at}");
            assert_eq!(s.fallbacks, 0, "{at}");
            assert!(s.markers >= 5.75, "{at}");
            assert!(s.position_mm <= mm, "{at}");
            assert!(s.corner_rms_px <= px, "{at}");
        }
    }
}
