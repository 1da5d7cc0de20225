//! The track subcommands' vocabulary and readers: one name for a marker size, `--map` for a
//! map, a camera mounting (`--extrinsic`) that must state all of itself, focal lengths that
//! overflow, keys given twice, and a folder among several inputs.

use crate::support::{data, s, track};
use assert_cmd::Command;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};
use std::borrow::BorrowMut;
use std::path::Path;

const PHOTO: &str = data!("real/singlemarkersoriginal.jpg");
const CAMERA: &str = data!("real/tutorial_camera_params.yml");

/// Runs, expects success, returns stdout.
fn runs(mut cmd: impl BorrowMut<Command>) -> String {
    let out = cmd.borrow_mut().output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs, expects exit `code`, returns stderr.
fn fails(mut cmd: impl BorrowMut<Command>, code: i32) -> String {
    let out = cmd.borrow_mut().output().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(code), "{err}");
    err
}

/// A map of the photo's markers 23 and 40 (6x6 dictionary), from `track markers`.
fn photo_map(dir: &Path) -> String {
    let map = dir.join("map.json");
    runs(
        track(&[
            "markers",
            "--ids",
            "23,40",
            "-d",
            "DICT_6X6_250",
            "--cols",
            "2",
        ])
        .args(["-o", s(&dir.join("m.svg")), "--map", s(&map)]),
    );
    s(&map).to_string()
}

/// `track poses` of the photo with `extra` arguments: the one data row's cells.
fn pose_row(extra: &[&str]) -> Vec<String> {
    let out = runs(track(&["poses", PHOTO, "-c", CAMERA, "--fps", "1", "-q"]).args(extra));
    let row = out.lines().nth(1).unwrap();
    row.split(',').map(String::from).collect()
}

fn pose_of(row: &[String]) -> Isometry3<f64> {
    let v: Vec<f64> = row[2..9].iter().map(|c| c.parse().unwrap()).collect();
    Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(v[3], v[4], v[5], v[6])),
    )
}

#[test]
fn a_marker_size_is_marker_mm_and_the_old_spellings_still_work() {
    let dir = tempfile::tempdir().unwrap();
    let sheet = |flag: &str, name: &str| {
        let map = dir.path().join(format!("{name}.json"));
        runs(track(&["markers", "--ids", "3", flag, "50"]).args([
            "-o",
            s(&dir.path().join(format!("{name}.svg"))),
            "--map",
            s(&map),
        ]));
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&map).unwrap()).unwrap();
        doc
    };
    let new = sheet("--marker-mm", "new");
    assert_eq!(sheet("--size-mm", "old"), new);
    // the map holds the side in m: 50 mm
    let text = new.to_string();
    assert!(text.contains("0.05"), "{text}");
    // map: --marker-mm, the former --marker-size-m (m) refused beside it
    let err = fails(track(&["map", PHOTO, "-c", CAMERA, "--marker-mm", "0"]), 2);
    assert!(
        err.contains("--marker-mm must be a positive length"),
        "{err}"
    );
    fails(
        track(&[
            "map",
            PHOTO,
            "-c",
            CAMERA,
            "--marker-mm",
            "99",
            "--marker-size-m",
            "0.099",
        ]),
        2,
    );
}

#[test]
fn poses_read_the_map_from_map_and_the_robot_from_a_whole_extrinsic() {
    let dir = tempfile::tempdir().unwrap();
    let map = photo_map(dir.path());
    let camera = pose_row(&["--map", &map]);
    assert_eq!(camera.last().unwrap(), "ok");
    // -m, its former short name, reads the same map
    assert_eq!(pose_row(&["-m", &map]), camera);

    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        s(&p).to_string()
    };
    let poses = |extrinsic: &str| {
        let mut c = track(&[
            "poses", PHOTO, "-c", CAMERA, "--fps", "1", "-q", "--map", &map,
        ]);
        c.args(["--extrinsic", extrinsic]);
        c
    };
    let err = fails(&mut poses(&write("empty.json", "{}")), 1);
    assert!(
        err.contains("missing 'translation_m' and one of 'rotation', 'rpy_deg', 'quaternion'"),
        "{err}"
    );
    let err = fails(
        &mut poses(&write("half.json", r#"{"translation_m": [0, 0, 0.1]}"#)),
        1,
    );
    assert!(err.contains("missing one of 'rotation'"), "{err}");
    let err = fails(
        &mut poses(&write(
            "twice.json",
            r#"{"translation_m": [0, 0, 0.1], "translation_m": [0, 0, 0.2], "rpy_deg": [0, 0, 0]}"#,
        )),
        1,
    );
    assert!(err.contains("duplicate key 'translation_m'"), "{err}");

    // camera 0.1 m ahead of the robot along x, turned 90 deg about z: robot = camera * inverse
    let mount = write(
        "mount.json",
        r#"{"translation_mm": [100, 0, 0], "rpy_deg": [0, 0, 90]}"#,
    );
    let robot = pose_of(&pose_row(&["--map", &map, "--extrinsic", &mount]));
    let robot_from_camera = Isometry3::from_parts(
        Translation3::new(0.1, 0.0, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
    );
    let expected = pose_of(&camera) * robot_from_camera.inverse();
    let origin = Point3::origin();
    assert!(
        ((robot * origin) - (expected * origin)).norm() < 1e-9,
        "{robot} against {expected}"
    );
    assert!(robot.rotation.angle_to(&expected.rotation) < 1e-9);
}

#[test]
fn a_focal_length_that_overflows_is_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let opencv = std::fs::read_to_string(CAMERA)
        .unwrap()
        .replacen("628.158", "1e400", 1);
    assert!(opencv.contains("1e400"));
    let ros = "image_width: 640\nimage_height: 480\ncamera_name: tutorial\n\
camera_matrix:\n  rows: 3\n  cols: 3\n  data: [1e400, 0, 324.099, 0, 628.156, 260.908, 0, 0, 1]\n\
distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0.0995485, -0.206384, 0.00754589, 0.00336531, 0]\n\
rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n\
projection_matrix:\n  rows: 3\n  cols: 4\n  data: [628.158, 0, 324.099, 0, 0, 628.156, 260.908, 0, 0, 0, 1, 0]\n";
    for (name, text) in [("opencv.yml", opencv.as_str()), ("ros.yaml", ros)] {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let err = fails(
            track(&["detect", PHOTO, "-d", "DICT_6X6_250", "-c", s(&p)]),
            1,
        );
        assert!(
            err.contains(&format!("{name}, 'camera_matrix'")) && err.contains("finite fx"),
            "{name}: {err}"
        );
    }
    // the file itself, back to its focal length, is read
    let p = dir.path().join("ok.yml");
    std::fs::copy(CAMERA, &p).unwrap();
    runs(track(&["detect", PHOTO, "-d", "DICT_6X6_250", "-c", s(&p)]));
}

#[test]
fn a_map_with_a_key_twice_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let map = photo_map(dir.path());
    let text = std::fs::read_to_string(&map).unwrap();
    let twice = text.replacen("{", "{\"dictionary\": \"DICT_6X6_250\", ", 1);
    let p = dir.path().join("twice.json");
    std::fs::write(&p, twice).unwrap();
    let err = fails(
        track(&["poses", PHOTO, "-c", CAMERA, "--fps", "1", "--map", s(&p)]),
        1,
    );
    assert!(err.contains("duplicate key 'dictionary'"), "{err}");
}

#[test]
fn a_folder_is_named_as_one() {
    let folder = data!("real");
    let err = fails(
        track(&[
            "calibrate",
            data!("real/img_00.jpg"),
            folder,
            "--charuco",
            "5x7",
            "--square-mm",
            "40",
            "--marker-mm",
            "20",
            "-o",
            "never.yml",
        ]),
        1,
    );
    assert!(
        err.contains("is a folder among several inputs: give the folder alone, or image files"),
        "{err}"
    );
    let err = fails(track(&["detect", PHOTO, "-c", folder]), 1);
    assert!(err.contains("is a folder, expected a camera file"), "{err}");
}

#[test]
fn a_map_without_origin_is_in_the_frame_of_its_best_measured_marker() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let wall = d.join("wall.json");
    runs(
        track(&["markers", "--ids", "0-5", "--cols", "3", "--gap-mm", "400"]).args([
            "-o",
            s(&d.join("wall.svg")),
            "--map",
            s(&wall),
        ]),
    );
    // eight views of the wall along the synthetic walk: every marker in every view
    let path: Vec<String> = std::fs::read_to_string(data!("synthetic/path.csv"))
        .unwrap()
        .lines()
        .take(9)
        .map(String::from)
        .collect();
    let poses = d.join("poses.csv");
    std::fs::write(&poses, path.join("\n") + "\n").unwrap();
    let camera = data!("paper_camera.yml");
    runs(
        track(&["render", "-c", camera, "--map", s(&wall), "-q"]).args([
            "-p",
            s(&poses),
            "-o",
            s(&d.join("views")),
        ]),
    );
    let map = |extra: &[&str]| -> serde_json::Value {
        let out = runs(track(&["map", s(&d.join("views")), "--camera", camera, "-q"]).args(extra));
        serde_json::from_str(&out).unwrap()
    };
    let doc = map(&[]);
    let markers = doc["markers"].as_array().unwrap();
    assert_eq!(markers.len(), 6);
    // what the help says: the least corner RMS over the square root of the view count
    let score =
        |m: &serde_json::Value| m["rms_px"].as_f64().unwrap() / m["views"].as_f64().unwrap().sqrt();
    let best = markers
        .iter()
        .min_by(|a, b| score(a).total_cmp(&score(b)))
        .unwrap();
    assert_eq!(doc["origin_id"], best["id"], "{doc}");
    // the map frame is that marker's: its pose is the identity
    let p = &best["pose"];
    for (k, v) in [("x_m", 0.0), ("y_m", 0.0), ("z_m", 0.0), ("qw", 1.0)] {
        assert!((p[k].as_f64().unwrap() - v).abs() < 1e-12, "{p}");
    }
    // --origin names another
    let other = markers.iter().find(|m| m["id"] != best["id"]).unwrap()["id"].clone();
    let id = other.to_string();
    assert_eq!(map(&["--origin", &id])["origin_id"], other);
}
