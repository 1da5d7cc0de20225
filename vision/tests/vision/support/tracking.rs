//! Tracking accuracy on paper-like frames from two independent image formations: the
//! library's renderer (`render.rs`, with the camera's distortion) and the homography-warp
//! renderer of [`super::warp`] (pinhole). A wall of 3 x 2 ARUCO_MIP_36H12 markers of 99.2 mm,
//! 0.5 m apart, seen from 4 to 5 m, up to ~20 deg off its normal; all six in view.
#![allow(dead_code)]

use super::warp;
use nalgebra::{Isometry3, Point3, Vector2, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use tarantula_vision::camera::Camera;
use tarantula_vision::camera::pnp::Pinhole;
use tarantula_vision::image::Gray;
use tarantula_vision::map::marker_map::{self, MarkerMap};
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::render::{self, RayGrid, RenderOptions, Scene};
use tarantula_vision::track::{Candidate, TrackOptions, Tracker};

/// Which image formation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Renderer {
    /// The library's renderer (distortion, 8 x 8 sheared samples in edge pixels).
    Library,
    /// The homography warp of the tests (pinhole, 8 x 8 samples in every card pixel).
    Warp,
}

/// The wall map.
pub fn wall() -> MarkerMap {
    let wall = Isometry3::from_parts(
        nalgebra::Translation3::new(0.0, 0.0, 1.0),
        marker_map::facing(-Vector3::y()),
    );
    let mut map = MarkerMap::new("ARUCO_MIP_36H12", 0.0992);
    map.markers = marker_map::grid(0, 3, 2, 0.0992, 0.5, &wall);
    map
}

/// `n` camera poses (camera -> world) at 4-5 m from the wall.
/// The map's markers as the warp draws them.
pub fn warp_markers(map: &MarkerMap) -> Vec<warp::Marker> {
    map.markers
        .iter()
        .map(|m| warp::Marker {
            id: m.id,
            size: map.marker_size_m,
            pose: m.pose(),
        })
        .collect()
}

pub fn views(n: usize, seed: u64) -> Vec<Isometry3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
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
            render::look_at(eye, target, up).unwrap()
        })
        .collect()
}

/// The camera a renderer images with.
pub fn camera(r: Renderer) -> Camera {
    match r {
        Renderer::Library => render::paper_camera(),
        Renderer::Warp => {
            let c = warp::PAPER;
            Camera::pinhole(c.width as u32, c.height as u32, c.f, c.f, c.cx, c.cy)
        }
    }
}

/// What the frames show besides the markers, and how they are blurred.
#[derive(Debug, Clone, Copy, Default)]
pub struct Scenery {
    pub blur_px: f64,
    pub noise: f64,
    /// Texture behind the cards, grey levels (the library's renderer: a distant backdrop
    /// over the world's directions, grain 3 px; the warp: on the wall itself, grain 4 mm).
    pub texture: f64,
    /// Straight motion blur, px, and its direction, deg.
    pub motion_px: f64,
    pub motion_deg: f64,
}

/// Frames of the wall from `poses`, blur and noise as given, on a uniform background.
pub fn frames(
    r: Renderer,
    poses: &[Isometry3<f64>],
    blur_px: f64,
    noise: f64,
    seed: u64,
) -> Vec<Gray> {
    let scenery = Scenery {
        blur_px,
        noise,
        ..Default::default()
    };
    frames_in(r, poses, &scenery, seed)
}

/// Frames of the wall from `poses` in `scenery`.
pub fn frames_in(r: Renderer, poses: &[Isometry3<f64>], scenery: &Scenery, seed: u64) -> Vec<Gray> {
    let Scenery {
        blur_px,
        noise,
        texture,
        motion_px,
        motion_deg,
    } = *scenery;
    let map = wall();
    match r {
        Renderer::Library => {
            let cam = camera(r);
            let dict = Dictionary::load("ARUCO_MIP_36H12").unwrap();
            let scene = Scene::from_map(&map, dict, 1.0).unwrap();
            let rays = RayGrid::new(&cam).unwrap();
            let opts = RenderOptions {
                blur_px,
                noise,
                texture,
                motion_px,
                motion_deg,
                ..Default::default()
            };
            poses
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    let mut rng = ChaCha8Rng::seed_from_u64(seed + i as u64);
                    render::render(&cam, &rays, &scene, p, &opts, &mut rng).unwrap()
                })
                .collect()
        }
        Renderer::Warp => {
            let codes = warp::mip_36h12_bits();
            let markers = warp_markers(&map);
            poses
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    let look = warp::Look {
                        blur_px,
                        noise,
                        seed: seed + i as u64,
                        texture,
                        motion_px,
                        motion_deg,
                        ..Default::default()
                    };
                    warp::render(&warp::PAPER, &codes, &markers, p, &look)
                })
                .collect()
        }
    }
}

/// Tracking errors over a set of frames.
#[derive(Debug, Clone, Copy)]
pub struct Score {
    pub frames: usize,
    pub lost: usize,
    pub markers: f64,
    pub position_mm: f64,
    pub orientation_deg: f64,
    pub reprojection_px: f64,
    /// RMS distance of the used markers' corners (ideal px) from their true projections.
    pub corner_rms_px: f64,
    /// Their mean offset from the true corners along the marker's diagonal, outward
    /// positive, px.
    pub corner_bias_px: f64,
    /// Markers used over all frames, and of them those whose corners are cornerSubPix's
    /// (the edges could not be fitted).
    pub used: usize,
    pub fallbacks: usize,
}

/// Tracks `frames` (seen from `truth`) with `opts` and scores them against the truth.
pub fn score(r: Renderer, truth: &[Isometry3<f64>], frames: &[Gray], opts: TrackOptions) -> Score {
    let map = wall();
    let cam = camera(r);
    let dict = Dictionary::load(&map.dictionary).unwrap();
    let tracker = Tracker::new(&cam, &map, opts).unwrap();
    let detector = tracker.detector(&dict).unwrap();
    let pinhole = Pinhole::of(&cam);
    let (mut sp, mut so, mut sr, mut n, mut lost, mut markers) = (0.0, 0.0, 0.0, 0, 0, 0);
    let (mut corner_sq, mut bias, mut corners) = (0.0, 0.0, 0usize);
    let (mut used, mut fallbacks) = (0, 0);
    for (t, img) in truth.iter().zip(frames) {
        let candidates: Vec<Candidate> = detector
            .detect(img)
            .unwrap()
            .into_iter()
            .map(Candidate::Detected)
            .collect();
        let (obs, rejected) = tracker.observations(img, &candidates).unwrap();
        let fp = tracker
            .solve_observations(obs.clone(), rejected, candidates.len())
            .unwrap();
        let Some(est) = fp.world_from_camera else {
            lost += 1;
            continue;
        };
        sp += (est.translation.vector - t.translation.vector).norm_squared();
        so += est.rotation.angle_to(&t.rotation).powi(2);
        sr += fp.rms_px * fp.rms_px;
        markers += fp.markers;
        n += 1;
        for o in &obs {
            used += 1;
            fallbacks += usize::from(o.sigma_px.is_none());
            let ideal = map.markers[o.marker]
                .corners()
                .map(|w| pinhole.project(&t.inverse_transform_point(&w)));
            let centre = ideal.iter().fold(Vector2::zeros(), |s, p| s + p.coords) / 4.0;
            for (got, want) in o.corners.iter().zip(&ideal) {
                let d = got - want;
                corner_sq += d.norm_squared();
                bias += d.dot(&(want.coords - centre).normalize());
                corners += 1;
            }
        }
    }
    let k = n.max(1) as f64;
    let c = corners.max(1) as f64;
    Score {
        frames: frames.len(),
        lost,
        markers: markers as f64 / k,
        position_mm: (sp / k).sqrt() * 1000.0,
        orientation_deg: (so / k).sqrt().to_degrees(),
        reprojection_px: (sr / k).sqrt(),
        corner_rms_px: (corner_sq / c).sqrt(),
        corner_bias_px: bias / c,
        used,
        fallbacks,
    }
}
