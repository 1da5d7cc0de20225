//! Quadrilaterals that look like markers but show none of the dictionary's: a marker of a
//! code outside the map's dictionary, drawn beside the map's markers by both image
//! formations, is counted undecoded once, by the detector at either resolution, by
//! `locate`, and in `track poses`' and `track detect`'s tables and closing lines; the
//! chessboard squares and card outlines of the real photographs are not.

use crate::support::{data, rows, run, s, track, tracking, warp};
use nalgebra::{Isometry3, Point2, Translation3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use tarantula_vision::image::Gray;
use tarantula_vision::map::marker_map::MapMarker;
use tarantula_vision::markers::detect::{Detector, Refinement, Resolution};
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::render::{self, RayGrid, RenderOptions, Scene};
use tarantula_vision::track::{Status, TrackOptions, Tracker};
use tracking::Renderer;

/// The id the foreign code is drawn under (one past ARUCO_MIP_36H12's 250).
const FOREIGN: u32 = 250;

/// A 6 x 6 code (row-major, 1 = white) at least 10 bits from every ARUCO_MIP_36H12 code in
/// each of its four rotations, so that no error correction reads it as one of them; drawn
/// from a seeded generator.
fn foreign_code(mip: &[Vec<bool>]) -> Vec<bool> {
    let turn = |c: &[bool]| -> Vec<bool> { (0..36).map(|k| c[(5 - k % 6) * 6 + k / 6]).collect() };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    loop {
        let code: Vec<bool> = (0..36).map(|_| rng.random_bool(0.5)).collect();
        let mut r = code.clone();
        let mut far = true;
        for _ in 0..4 {
            far &= mip
                .iter()
                .all(|m| m.iter().zip(&r).filter(|(a, b)| a != b).count() >= 10);
            r = turn(&r);
        }
        if far {
            return code;
        }
    }
}

/// The wall's six markers and, halfway between its rows, the foreign code (same size, same
/// plane); `with_foreign: false` leaves it out. Frames from `poses`, blur 0.8 px, noise 2,
/// textured surroundings; and the foreign marker's centre in each frame, px.
fn frames(r: Renderer, poses: &[Isometry3<f64>], with_foreign: bool) -> Vec<(Gray, Point2<f64>)> {
    let mut map = tracking::wall();
    let mip = warp::mip_36h12_bits();
    let code = foreign_code(&mip);
    let centre = map
        .markers
        .iter()
        .map(|m| m.pose().translation.vector)
        .sum::<nalgebra::Vector3<f64>>()
        / map.markers.len() as f64;
    let pose = Isometry3::from_parts(Translation3::from(centre), map.markers[0].pose().rotation);
    if with_foreign {
        map.markers
            .push(MapMarker::at_pose(FOREIGN, map.marker_size_m, &pose));
    }
    let cam = tracking::camera(r);
    let seen = |p: &Isometry3<f64>| {
        cam.project(&p.inverse_transform_point(&nalgebra::Point3::from(centre)))
            .unwrap()
    };
    match r {
        Renderer::Library => {
            // the MIP codes and the foreign one, as a dictionary file of 251 codes
            let mut text = String::from("nmarkers: 251\nmarkersize: 6\nmaxCorrectionBits: 0\n");
            for (k, c) in mip.iter().chain([&code]).enumerate() {
                let bits: String = c.iter().map(|&b| if b { '1' } else { '0' }).collect();
                text.push_str(&format!("marker_{k}: \"{bits}\"\n"));
            }
            let dict = Dictionary::parse("MIP_AND_ONE", "test", &text).unwrap();
            let scene = Scene::from_map(&map, dict, 1.0).unwrap();
            let rays = RayGrid::new(&cam).unwrap();
            let opts = RenderOptions {
                texture: 30.0,
                ..Default::default()
            };
            poses
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    let mut rng = ChaCha8Rng::seed_from_u64(40 + i as u64);
                    let img = render::render(&cam, &rays, &scene, p, &opts, &mut rng).unwrap();
                    (img, seen(p))
                })
                .collect()
        }
        Renderer::Warp => {
            let mut codes = mip.clone();
            codes.push(code);
            let markers = tracking::warp_markers(&map);
            poses
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    let look = warp::Look {
                        seed: 40 + i as u64,
                        texture: 30.0,
                        ..Default::default()
                    };
                    (
                        warp::render(&warp::PAPER, &codes, &markers, p, &look),
                        seen(p),
                    )
                })
                .collect()
        }
    }
}

#[test]
fn a_marker_of_another_code_is_counted_undecoded_once() {
    let map = tracking::wall();
    let dict = Dictionary::load(&map.dictionary).unwrap();
    let poses = tracking::views(4, 13);
    for r in [Renderer::Library, Renderer::Warp] {
        let cam = tracking::camera(r);
        let tracker = Tracker::new(&cam, &map, TrackOptions::default()).unwrap();
        let detector = tracker.detector(&dict).unwrap();
        for with_foreign in [true, false] {
            for (k, (img, at)) in frames(r, &poses, with_foreign).iter().enumerate() {
                let what = format!("{r:?}, view {k}, foreign marker drawn: {with_foreign}");
                for res in [Resolution::Full, Resolution::Half] {
                    let found = detector.search(img, res).unwrap();
                    let ids: Vec<u32> = found.markers.iter().map(|d| d.id).collect();
                    assert_eq!(ids, [0, 1, 2, 3, 4, 5], "{what}, {res:?}");
                    assert_eq!(
                        found.undecoded.len(),
                        usize::from(with_foreign),
                        "{what}, {res:?}: {:?}",
                        found.undecoded
                    );
                    for q in &found.undecoded {
                        let c = q.iter().fold(Point2::origin(), |s, p| s + p.coords / 4.0);
                        assert!((c - at).norm() < 2.0, "{what}: {c} vs {at}");
                    }
                }
                let fp = tracker.locate(&detector, img).unwrap();
                assert_eq!(
                    (fp.status, fp.markers, fp.rejected.total(), fp.undecoded),
                    (Status::Ok, 6, 0, usize::from(with_foreign)),
                    "{what}"
                );
            }
        }
    }
}

/// On the real photographs OpenCV 5.1 rejects 20-26 quadrilaterals of each ChArUco photo
/// (`scripts/vision_opencv_rejected.py`): the board's black squares and slivers of the
/// paper's edge; none is a marker, and every marker is decoded. None is counted undecoded.
#[test]
fn the_real_photos_have_nothing_undecoded() {
    for (file, dict) in [
        ("choriginal.jpg", "DICT_6X6_250"),
        ("chocclusion_original.jpg", "DICT_6X6_250"),
        ("gboriginal.png", "tutorial_dict.yml"),
        ("singlemarkersoriginal.jpg", "DICT_6X6_250"),
        ("img_00.jpg", "DICT_6X6_250"),
        ("img_01.jpg", "DICT_6X6_250"),
        ("img_02.jpg", "DICT_6X6_250"),
        ("img_03.jpg", "DICT_6X6_250"),
    ] {
        let path = format!("{}/../data/real/", env!("CARGO_MANIFEST_DIR"));
        let dict = match dict.ends_with(".yml") {
            true => Dictionary::load(&(path.clone() + dict)),
            false => Dictionary::load(dict),
        }
        .unwrap();
        let img = Gray::read(&(path + file)).unwrap();
        let detector = Detector::new(&dict, Refinement::None).unwrap();
        for res in [Resolution::Full, Resolution::Half] {
            let found = detector.search(&img, res).unwrap();
            assert!(
                found.undecoded.is_empty(),
                "{file}, {res:?}: {:?}",
                found.undecoded
            );
        }
    }
}

#[test]
fn track_poses_and_detect_count_the_undecoded() {
    let dir = tempfile::tempdir().unwrap();
    let poses = tracking::views(3, 17);
    let folder = dir.path().join("frames");
    std::fs::create_dir(&folder).unwrap();
    for (k, (img, _)) in frames(Renderer::Library, &poses, true).iter().enumerate() {
        let file = folder.join(format!("frame_{k:02}.png"));
        tarantula_vision::video::image_file::write_mat(s(&file), &img.to_mat().unwrap()).unwrap();
    }
    let map = dir.path().join("wall.json");
    std::fs::write(&map, serde_json::to_string(&tracking::wall()).unwrap()).unwrap();
    let out = dir.path().join("poses.csv");
    let err = run(track(&[
        "poses",
        s(&folder),
        "-c",
        data!("paper_camera.yml"),
        "-m",
        s(&map),
        "--fps",
        "10",
        "-o",
        s(&out),
    ])
    .arg("--full-frame-every")
    .arg("1"));
    for row in rows(&out) {
        assert_eq!(
            (
                &row["markers"][..],
                &row["rejected"][..],
                &row["undecoded"][..]
            ),
            ("6", "0", "1"),
            "{row:?}"
        );
    }
    assert!(err.contains("0 outliers; 3 undecoded"), "{err}");
    let err = run(&mut track(&[
        "detect",
        s(&folder),
        "-o",
        s(&dir.path().join("d.csv")),
    ]));
    assert!(
        err.contains("3 frames, 18 markers (0 with cornerSubPix corners), 3 undecoded"),
        "{err}"
    );
}
