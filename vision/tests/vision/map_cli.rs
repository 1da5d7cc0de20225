//! `tarantula track map` on rendered images of the three-board scene (the vision renderer:
//! blur, sensor noise, distortion), and its bad-input cases.

use crate::support::scene;
use crate::support::track;

use predicates::prelude::*;
use scene::*;
use std::path::{Path, PathBuf};
use tarantula::io::TableWriter;
use tarantula_vision::camera::Camera;
use tarantula_vision::map::marker_map::{MapMarker, MarkerMap};

/// The simulated camera: the scene's intrinsics with mild barrel distortion.
fn camera() -> Camera {
    Camera::pinhole(
        WIDTH as u32,
        HEIGHT as u32,
        FOCAL,
        FOCAL,
        WIDTH / 2.0 - 0.5,
        HEIGHT / 2.0 - 0.5,
    )
    .with_distortion(&[-0.05, 0.02, 0.0, 0.0, 0.0])
    .unwrap()
}

/// Writes the truth map, the camera and `n` views' poses into `dir`, renders the frames into
/// `dir/frames`, and returns the truth.
fn rendered_scene(dir: &Path, n: usize) -> Vec<(u32, nalgebra::Isometry3<f64>)> {
    let truth = three_boards();
    let mut map = MarkerMap::new("ARUCO_MIP_36H12", SIZE);
    map.markers = truth
        .iter()
        .map(|(id, p)| MapMarker::at_pose(*id, SIZE, p))
        .collect();
    map.save(dir.join("truth.json").to_str().unwrap()).unwrap();
    camera()
        .save(dir.join("cam.yml").to_str().unwrap(), &[])
        .unwrap();
    let mut poses = TableWriter::create(Some(dir.join("views.csv").to_str().unwrap())).unwrap();
    poses
        .header(&["frame", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"])
        .unwrap();
    for (i, cam) in views(&truth, n, 11).iter().enumerate() {
        poses.integer(i as i64).unwrap();
        poses.pose(cam).unwrap();
        poses.end_row().unwrap();
    }
    poses.finish().unwrap();
    let out = track(&[])
        .current_dir(dir)
        .args(["render", "--camera", "cam.yml", "--map", "truth.json"])
        .args(["--poses", "views.csv", "--output", "frames", "--quiet"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    truth
}

fn corners_of(doc: &serde_json::Value) -> tarantula_vision::map::builder::MarkerMap {
    // Only what corner_rms reads: origin and corners.
    let markers = doc["markers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let c = |k: usize| {
                let v = &m["corners_m"][k];
                nalgebra::Point3::new(
                    v[0].as_f64().unwrap(),
                    v[1].as_f64().unwrap(),
                    v[2].as_f64().unwrap(),
                )
            };
            tarantula_vision::map::builder::MappedMarker {
                id: m["id"].as_u64().unwrap() as u32,
                pose: nalgebra::Isometry3::identity(),
                corners: [c(0), c(1), c(2), c(3)],
                rms_px: m["rms_px"].as_f64().unwrap(),
                views: m["views"].as_u64().unwrap() as usize,
            }
        })
        .collect();
    tarantula_vision::map::builder::MarkerMap {
        marker_size: SIZE,
        origin: doc["origin_id"].as_u64().unwrap() as u32,
        markers,
        views: Vec::new(),
        issues: Vec::new(),
        rms_px: doc["rms_px"].as_f64().unwrap(),
        iterations: 0,
    }
}

#[test]
fn sixty_rendered_views_map_every_corner_within_a_millimetre() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let truth = rendered_scene(d, 60);
    let out = track(&[])
        .current_dir(d)
        .args(["map", "frames", "--camera", "cam.yml", "-o", "map.json"])
        .args(["--yaml", "map.yml", "--points", "corners.csv"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("map.json")).unwrap()).unwrap();
    assert_eq!(doc["format"], "tarantula-marker-map/1");
    assert_eq!(doc["dictionary"], "ARUCO_MIP_36H12");
    // Views where no marker could be used are listed as issues, not dropped silently.
    let placed = doc["views"].as_array().unwrap().len();
    let unplaced = doc["issues"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|i| i["kind"] == "unplaced")
        .count();
    assert_eq!(placed + unplaced, 60);
    assert!(placed >= 55, "{placed}");
    let m = corners_of(&doc);
    let (rms, missing) = corner_rms(&truth, &m);
    println!(
        "rendered map: origin {} corner RMS {:.3} mm, aligned {:.3} mm, reprojection {:.3} px",
        m.origin,
        rms * 1e3,
        aligned_rms(&truth, &m) * 1e3,
        m.rms_px
    );
    assert!(missing.is_empty(), "missing {missing:?}");
    assert_eq!(m.markers.len(), 20);
    assert!(rms < 1e-3, "corner RMS {} mm", rms * 1e3);
    assert!(m.rms_px < 0.3, "reprojection {} px", m.rms_px);
    // The shared reader takes the map (extra keys ignored) and tracking can use it.
    let shared = MarkerMap::load(d.join("map.json").to_str().unwrap()).unwrap();
    assert_eq!(shared.markers.len(), 20);
    // The YAML is what OpenCV's FileStorage (and aruco's MarkerMap) reads.
    use opencv::prelude::*;
    let fs = opencv::core::FileStorage::new(
        d.join("map.yml").to_str().unwrap(),
        opencv::core::FileStorage_READ,
        "",
    )
    .unwrap();
    assert_eq!(fs.get("aruco_bc_nmarkers").unwrap().to_i32().unwrap(), 20);
    assert_eq!(fs.get("aruco_bc_mInfoType").unwrap().to_i32().unwrap(), 1);
    assert_eq!(
        fs.get("aruco_bc_dict").unwrap().to_string().unwrap(),
        "ARUCO_MIP_36h12"
    );
    let markers = fs.get("aruco_bc_markers").unwrap();
    assert_eq!(markers.size().unwrap(), 20);
    let first = markers.at(0).unwrap();
    let corner = first.get("corners").unwrap().at(2).unwrap();
    let x = corner.at(0).unwrap().real().unwrap();
    assert!((x - m.markers[0].corners[2].x).abs() < 1e-12);
    // Point cloud: one row per corner.
    let csv = std::fs::read_to_string(d.join("corners.csv")).unwrap();
    assert!(csv.starts_with("id,corner,x_m,y_m,z_m\n"));
    assert_eq!(csv.lines().count(), 1 + 80);
}

fn fails(dir: &Path, args: &[&str], message: &str) {
    track(&[])
        .current_dir(dir)
        .args(["map"])
        .args(args)
        .args(["-o", "out.json", "--yaml", "out.yml", "--points", "out.csv"])
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains(message)
                .and(predicate::str::is_match("^tarantula: [^\n]*\n$").unwrap()),
        );
    for f in ["out.json", "out.yml", "out.csv"] {
        assert!(!dir.join(f).exists(), "{f} was written");
    }
}

fn blank_png(path: PathBuf) {
    tarantula_vision::image::Gray::filled(WIDTH as usize, HEIGHT as usize, 200)
        .write(path.to_str().unwrap())
        .unwrap();
}

#[test]
fn bad_input_is_refused_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    camera()
        .save(d.join("cam.yml").to_str().unwrap(), &[])
        .unwrap();
    std::fs::create_dir(d.join("blank")).unwrap();
    blank_png(d.join("blank/a.png"));
    blank_png(d.join("blank/b.png"));
    fails(
        d,
        &["blank", "--camera", "cam.yml"],
        "no ARUCO_MIP_36H12 markers found in 2 views",
    );
    fails(
        d,
        &["blank", "--camera", "cam.yml", "--dictionary", "DICT_9X9_1"],
        "unknown dictionary 'DICT_9X9_1'",
    );
    std::fs::write(d.join("broken.png"), "not an image").unwrap();
    fails(
        d,
        &["broken.png", "blank/a.png", "--camera", "cam.yml"],
        "broken.png",
    );
    fails(
        d,
        &["missing.png", "blank/a.png", "--camera", "cam.yml"],
        "missing.png",
    );
    fails(d, &["blank", "--camera", "nocam.yml"], "nocam.yml");
    fails(
        d,
        &["blank", "--camera", "cam.yml", "--origin", "5000"],
        "5000",
    );
    // GStreamer prints its own lines while probing a bad video: check the last line only.
    std::fs::write(d.join("junk.avi"), "not a video").unwrap();
    let out = track(&[])
        .current_dir(d)
        .args(["map", "junk.avi", "--camera", "cam.yml", "-o", "out.json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let last = stderr.lines().last().unwrap_or_default();
    assert!(last.starts_with("tarantula: junk.avi"), "{stderr}");
    assert!(!d.join("out.json").exists());
    std::fs::create_dir(d.join("empty")).unwrap();
    fails(d, &["empty", "--camera", "cam.yml"], "no images");
    let small = Camera::pinhole(640, 480, 500.0, 500.0, 320.0, 240.0);
    small
        .save(d.join("small.yml").to_str().unwrap(), &[])
        .unwrap();
    fails(
        d,
        &["blank", "--camera", "small.yml"],
        "the camera file is for 640 x 480",
    );
}

#[test]
fn two_markers_with_one_id_are_refused() {
    use tarantula_vision::render::{self, Pattern, RayGrid, RenderOptions, Scene, Target};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    camera()
        .save(d.join("cam.yml").to_str().unwrap(), &[])
        .unwrap();
    // Two printed copies of marker 3 side by side, 1.2 m in front of the camera.
    let dictionary =
        tarantula_vision::markers::dictionary::Dictionary::load("ARUCO_MIP_36H12").unwrap();
    let face = nalgebra::UnitQuaternion::from_axis_angle(
        &nalgebra::Vector3::x_axis(),
        std::f64::consts::PI,
    );
    let targets = [-0.15, 0.15]
        .map(|x| Target {
            pose: nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(x, 0.0, 1.2), face),
            pattern: Pattern::Marker {
                id: 3,
                size: SIZE,
                margin: 0.02,
            },
        })
        .to_vec();
    let scene = Scene {
        targets,
        dictionary,
    };
    let cam = camera();
    let image = render::render(
        &cam,
        &RayGrid::new(&cam).unwrap(),
        &scene,
        &nalgebra::Isometry3::identity(),
        &RenderOptions::default(),
        &mut <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1),
    )
    .unwrap();
    std::fs::create_dir(d.join("frames")).unwrap();
    image
        .write(d.join("frames/twins.png").to_str().unwrap())
        .unwrap();
    blank_png(d.join("frames/zz.png"));
    fails(
        d,
        &["frames", "--camera", "cam.yml"],
        "frames/twins.png: marker id 3 is seen twice",
    );
}

#[test]
fn maps_from_a_video_taking_every_other_frame() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let truth = three_boards();
    let mut map = MarkerMap::new("ARUCO_MIP_36H12", SIZE);
    map.markers = truth
        .iter()
        .map(|(id, p)| MapMarker::at_pose(*id, SIZE, p))
        .collect();
    map.save(d.join("truth.json").to_str().unwrap()).unwrap();
    camera()
        .save(d.join("cam.yml").to_str().unwrap(), &[])
        .unwrap();
    let mut poses = TableWriter::create(Some(d.join("views.csv").to_str().unwrap())).unwrap();
    poses
        .header(&["x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"])
        .unwrap();
    for cam in views(&truth, 24, 21) {
        poses.pose(&cam).unwrap();
        poses.end_row().unwrap();
    }
    poses.finish().unwrap();
    track(&[])
        .current_dir(d)
        .args(["render", "--camera", "cam.yml", "--map", "truth.json"])
        .args(["--poses", "views.csv", "--output", "views.avi", "--quiet"])
        .assert()
        .success();
    let out = track(&[])
        .current_dir(d)
        .args(["map", "views.avi", "--camera", "cam.yml", "--step", "2"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let placed = doc["views"].as_array().unwrap();
    assert!(placed.len() <= 12 && placed.len() >= 10, "{}", placed.len());
    assert!(
        placed[0]["source"]
            .as_str()
            .unwrap()
            .contains("views.avi frame 0")
    );
    let m = corners_of(&doc);
    let (rms, _) = corner_rms(&truth, &m);
    assert!(m.markers.len() >= 18, "{}", m.markers.len());
    assert!(rms < 2e-3, "{rms}");
}
