//! `tarantula track markers | calibrate | poses | render` on real photographs and on
//! synthetic frames with known truth, and every bad-input case.

use crate::support::tracking;
use crate::support::{data, s, track};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use predicates::str::contains;
use std::path::Path;
use tarantula_vision::camera::Camera;
use tarantula_vision::image::Gray;
use tarantula_vision::markers::detect::{Detector, Refinement};
use tarantula_vision::markers::dictionary::Dictionary;

/// A file of the repository's data folder (not the `vision/data` link, not the current
/// directory).
const CAMERA: &str = data!("paper_camera.yml");

/// Poses (frame, pose) of a pose table with the columns `track poses` writes.
fn poses(path: &Path) -> Vec<(u64, Option<Isometry3<f64>>, String)> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let f = col("frame");
    let st = h.iter().position(|x| x == "status");
    let p = ["x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"].map(col);
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            let v: Vec<Option<f64>> = p.iter().map(|&i| rec[i].parse().ok()).collect();
            let pose = v.iter().copied().collect::<Option<Vec<f64>>>().map(|v| {
                Isometry3::from_parts(
                    Translation3::new(v[0], v[1], v[2]),
                    UnitQuaternion::from_quaternion(Quaternion::new(v[3], v[4], v[5], v[6])),
                )
            });
            (
                rec[f].parse().unwrap(),
                pose,
                st.map_or("ok", |i| &rec[i]).to_string(),
            )
        })
        .collect()
}

#[test]
fn real_photographs_give_the_known_ids() {
    let detect = |file: &str, dict: &str| -> Vec<u32> {
        let d = Detector::new(&Dictionary::load(dict).unwrap(), Refinement::Subpix(5)).unwrap();
        d.detect(&Gray::read(file).unwrap())
            .unwrap()
            .iter()
            .map(|d| d.id)
            .collect()
    };
    assert_eq!(
        detect(data!("real/singlemarkersoriginal.jpg"), "DICT_6X6_250"),
        [23, 40, 62, 98, 124, 203]
    );
    assert_eq!(
        detect(data!("real/choriginal.jpg"), "DICT_6X6_250"),
        (0..17).collect::<Vec<_>>()
    );
    assert_eq!(
        detect(
            data!("real/gboriginal.png"),
            data!("real/tutorial_dict.yml")
        ),
        (0..35).collect::<Vec<_>>()
    );
}

#[test]
fn markers_sheet_prints_detectable_markers_and_its_map() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("sheet.png");
    let map = dir.path().join("sheet.json");
    track(&[
        "markers",
        "--ids",
        "4-6,200",
        "--cols",
        "2",
        "--size-mm",
        "30",
        "--dpi",
        "150",
    ])
    .args(["-o", s(&png), "--map", s(&map)])
    .assert()
    .success();
    let img = Gray::read(s(&png)).unwrap();
    let dict = Dictionary::load("ARUCO_MIP_36H12").unwrap();
    let found = Detector::new(&dict, Refinement::Subpix(5))
        .unwrap()
        .detect(&img)
        .unwrap();
    assert_eq!(
        found.iter().map(|d| d.id).collect::<Vec<_>>(),
        [4, 5, 6, 200]
    );
    // The marker's side in pixels is 30 mm at 150 dpi.
    let side = (found[0].corners[1] - found[0].corners[0]).norm();
    assert!((side - 30.0 / 25.4 * 150.0).abs() < 1.5, "side {side} px");
    let m = tarantula_vision::map::marker_map::MarkerMap::load(s(&map)).unwrap();
    assert_eq!(m.markers.len(), 4);
    assert!((m.marker_size_m - 0.03).abs() < 1e-12);

    let svg = dir.path().join("one.svg");
    track(&[
        "markers",
        "--ids",
        "23",
        "-d",
        "DICT_6X6_250",
        "--size-mm",
        "50",
        "-o",
        s(&svg),
    ])
    .assert()
    .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("mm\" height=") && text.contains("DICT_6X6_250 id 23  50 mm"));
    // A custom dictionary file works too.
    let custom = dir.path().join("custom.svg");
    track(&[
        "markers",
        "--ids",
        "34",
        "-d",
        data!("real/tutorial_dict.yml"),
        "-o",
        s(&custom),
    ])
    .assert()
    .success();
}

#[test]
fn markers_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.svg");
    track(&["markers", "--ids", "1", "-d", "DICT_4X4_51", "-o", s(&out)])
        .assert()
        .code(1)
        .stderr(contains("unknown dictionary 'DICT_4X4_51'"));
    track(&["markers", "--ids", "250", "-o", s(&out)])
        .assert()
        .code(1)
        .stderr(contains(
            "marker id 250 is outside dictionary ARUCO_MIP_36H12 (ids 0 to 249)",
        ));
    track(&[
        "markers",
        "--ids",
        "3",
        "-d",
        data!("real/tutorial_dict.yml"),
        "-o",
        s(&out),
    ])
    .assert()
    .success();
    std::fs::remove_file(&out).unwrap();
    track(&[
        "markers",
        "--ids",
        "35",
        "-d",
        data!("real/tutorial_dict.yml"),
        "-o",
        s(&out),
    ])
    .assert()
    .code(1)
    .stderr(contains("outside dictionary"));
    assert!(!out.exists());
}

#[test]
fn calibrates_from_the_real_charuco_photos() {
    let dir = tempfile::tempdir().unwrap();
    let cam = dir.path().join("cam.yml");
    let report = dir.path().join("views.csv");
    let imgs: Vec<String> = (0..4)
        .map(|i| format!(concat!(data!("real/img_0"), "{}.jpg"), i))
        .collect();
    track(&[
        "calibrate",
        "--charuco",
        "5x7",
        "--square-mm",
        "40",
        "--marker-mm",
        "20",
    ])
    .args(&imgs)
    .args(["-o", s(&cam), "--report", s(&report)])
    .assert()
    .success();
    let c = Camera::load(s(&cam)).unwrap();
    assert_eq!(c.size, Some((640, 480)));
    let text = std::fs::read_to_string(&cam).unwrap();
    let rms: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("rms_px: "))
        .unwrap()
        .parse()
        .unwrap();
    assert!(rms > 0.0 && rms < 0.3, "RMS {rms} px");
    let rep = std::fs::read_to_string(&report).unwrap();
    assert_eq!(
        rep.lines().filter(|l| l.contains(",used,")).count(),
        4,
        "{rep}"
    );
}

#[test]
fn synthetic_chessboard_calibration_recovers_the_camera() {
    let dir = tempfile::tempdir().unwrap();
    let views = dir.path().join("views");
    track(&[
        "render",
        "-c",
        CAMERA,
        "--chessboard",
        "9x6",
        "--square-mm",
        "7.8",
    ])
    .args([
        "-p",
        data!("synthetic/chessboard_views.csv"),
        "-o",
        s(&views),
        "-q",
    ])
    .assert()
    .success();
    let cam = dir.path().join("cam.yml");
    track(&[
        "calibrate",
        s(&views),
        "--chessboard",
        "9x6",
        "--square-mm",
        "7.8",
        "-o",
        s(&cam),
        "-q",
    ])
    .assert()
    .success();
    let got = Camera::load(s(&cam)).unwrap();
    let truth = Camera::load(CAMERA).unwrap();
    assert!(
        (got.fx / truth.fx - 1.0).abs() < 0.002,
        "fx {} vs {}",
        got.fx,
        truth.fx
    );
    assert!(
        (got.fy / truth.fy - 1.0).abs() < 0.002,
        "fy {} vs {}",
        got.fy,
        truth.fy
    );
    assert!(
        (got.cx - truth.cx).abs() < 1.0 && (got.cy - truth.cy).abs() < 1.0,
        "{got:?}"
    );
}

/// A wall map of 3 x 2 markers 0.5 m apart, from `track markers`.
fn wall(dir: &Path) -> String {
    let map = dir.join("wall.json");
    track(&["markers", "--ids", "0-5", "--cols", "3", "--gap-mm", "400"])
        .args(["-o", s(&dir.join("wall.svg")), "--map", s(&map)])
        .assert()
        .success();
    s(&map).to_string()
}

#[test]
fn tracks_rendered_video_against_the_truth_and_keeps_lost_frames() {
    let dir = tempfile::tempdir().unwrap();
    let map = wall(dir.path());
    // Six frames of the synthetic path, then one looking away from the wall.
    let path = std::fs::read_to_string(data!("synthetic/path.csv")).unwrap();
    let mut table: Vec<&str> = path.lines().take(7).collect();
    table.push("6,0.15,0.9,-0.7,4.5,1,0,0,0");
    let table_path = dir.path().join("path.csv");
    std::fs::write(&table_path, table.join("\n") + "\n").unwrap();
    let video = dir.path().join("walk.mkv");
    track(&[
        "render",
        "-c",
        CAMERA,
        "-m",
        &map,
        "-p",
        s(&table_path),
        "-o",
        s(&video),
        "-q",
    ])
    .assert()
    .success();
    let truth = dir.path().join("walk.truth.csv");
    assert!(truth.exists());
    let out = dir.path().join("poses.csv");
    track(&[
        "poses",
        s(&video),
        "-c",
        CAMERA,
        "-m",
        &map,
        "-o",
        s(&out),
        "-q",
    ])
    .assert()
    .success();
    let got = poses(&out);
    let want = poses(&truth);
    assert_eq!(got.len(), 7);
    // The README's bound for `track render`'s default look (blur 0.8 px, noise 2) at 4-5 m:
    // 1 mm and 0.015 deg RMS.
    let (mut sp, mut sa) = (0.0, 0.0);
    for ((f, p, st), (_, t, _)) in got.iter().zip(&want).take(6) {
        assert_eq!(st, "ok", "frame {f}");
        let (p, t) = (p.unwrap(), t.unwrap());
        sp += (p.translation.vector - t.translation.vector).norm_squared() / 6.0;
        sa += p.rotation.angle_to(&t.rotation).to_degrees().powi(2) / 6.0;
    }
    let (e, a) = (sp.sqrt() * 1000.0, sa.sqrt());
    assert!(e <= 1.0 && a <= 0.015, "RMS {e} mm, {a} deg");
    assert_eq!(got[6].2, "lost");
    assert!(got[6].1.is_none());
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with(
        "frame,t_s,x_m,y_m,z_m,qw,qx,qy,qz,markers,detected,rejected,undecoded,rms_px,status\n0,0,"
    ));
    assert!(
        text.lines().nth(2).unwrap().starts_with("1,0.025,"),
        "{text}"
    );
    assert!(
        text.lines()
            .nth(7)
            .unwrap()
            .ends_with(",,,,,,,0,0,0,0,,lost"),
        "{text}"
    );
}

/// The README's tracking bounds (accuracy table and `track poses`), on the same views imaged
/// by the library's renderer and by the tests' homography warp: position and orientation
/// RMS against the truth, every frame located, every marker used, the corners unbiased.
#[test]
fn tracking_meets_the_readme_bounds_on_two_independent_renderers() {
    use tracking::Renderer;
    let poses = tracking::views(12, 5);
    for r in [Renderer::Library, Renderer::Warp] {
        // ... and the corners' RMS distance from their true projections, px
        for (blur, noise, mm, deg, px) in [
            (0.8, 2.0, 1.0, 0.015, 0.03),
            (1.2, 2.0, 2.0, 0.025, 0.045),
            (1.6, 2.0, 3.0, 0.035, 0.065),
        ] {
            let frames = tracking::frames(r, &poses, blur, noise, 11);
            let s = tracking::score(r, &poses, &frames, Default::default());
            let at = format!("{r:?}, blur {blur} px, noise {noise}: {s:?}");
            assert_eq!(s.lost, 0, "{at}");
            assert!(s.markers >= 5.0, "{at}");
            assert!(s.position_mm <= mm, "{at}");
            assert!(s.orientation_deg <= deg, "{at}");
            // no bias in or out: a scale error of the whole map as seen
            assert!(s.corner_rms_px <= px, "{at}");
            assert!(s.corner_bias_px.abs() <= 0.005, "{at}");
        }
    }
}

#[test]
fn extrinsic_moves_the_pose_to_the_robot() {
    let dir = tempfile::tempdir().unwrap();
    let map = wall(dir.path());
    let table: Vec<String> = std::fs::read_to_string(data!("synthetic/path.csv"))
        .unwrap()
        .lines()
        .take(3)
        .map(String::from)
        .collect();
    let table_path = dir.path().join("path.csv");
    std::fs::write(&table_path, table.join("\n") + "\n").unwrap();
    let frames = dir.path().join("frames");
    track(&[
        "render",
        "-c",
        CAMERA,
        "-m",
        &map,
        "-p",
        s(&table_path),
        "-o",
        s(&frames),
        "-q",
    ])
    .assert()
    .success();
    let ext = dir.path().join("ext.json");
    std::fs::write(
        &ext,
        r#"{"translation_m": [0.1, 0.0, 0.2], "rpy_deg": [0, 0, 90]}"#,
    )
    .unwrap();
    let robot_csv = dir.path().join("robot.csv");
    track(&[
        "poses",
        s(&frames),
        "--fps",
        "40",
        "-c",
        CAMERA,
        "-m",
        &map,
        "-o",
        s(&robot_csv),
        "-q",
    ])
    .args(["--extrinsic", s(&ext)])
    .assert()
    .success();
    // The robot's pose from the rendering truth (map <- camera) and the extrinsic
    // (robot <- camera): map <- robot = (map <- camera) (robot <- camera)^-1.
    let robot_from_camera = Isometry3::from_parts(
        Translation3::new(0.1, 0.0, 0.2),
        UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
    );
    let truth = poses(&frames.join("truth.csv"));
    let robot = poses(&robot_csv);
    assert_eq!(robot.len(), truth.len());
    for ((f, cam, _), (g, got, status)) in truth.iter().zip(&robot) {
        assert_eq!((f, status.as_str()), (g, "ok"));
        let expected = cam.unwrap() * robot_from_camera.inverse();
        let got = got.unwrap();
        let dp = (got.translation.vector - expected.translation.vector).norm();
        let da = got.rotation.angle_to(&expected.rotation).to_degrees();
        assert!(dp < 0.01 && da < 0.2, "frame {f}: {dp} m, {da} deg off");
    }
}

#[test]
fn bad_input_is_refused_with_one_message_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = wall(d);
    let out = d.join("out.csv");
    let run = |args: &[&str], msg: &str| {
        track(args)
            .args(["-o", s(&out)])
            .assert()
            .code(1)
            .stderr(contains(msg));
        assert!(!out.exists(), "partial output after: {msg}");
    };
    run(
        &["poses", "nope.png", "--fps", "40", "-c", CAMERA, "-m", &map],
        "nope.png: no such file",
    );
    let fake = d.join("fake.png");
    std::fs::write(&fake, "not an image").unwrap();
    run(
        &["poses", s(&fake), "--fps", "40", "-c", CAMERA, "-m", &map],
        "cannot read the image",
    );
    let empty = d.join("empty.avi");
    std::fs::write(&empty, "").unwrap();
    run(&["poses", s(&empty), "-c", CAMERA, "-m", &map], "empty.avi");
    let zero = d.join("zero.mkv");
    tarantula_vision::video::sink::FrameSink::create(s(&zero), (64, 48), 40.0, "FFV1")
        .unwrap()
        .commit()
        .unwrap();
    run(&["poses", s(&zero), "-c", CAMERA, "-m", &map], "zero.mkv");
    let bad_cam = d.join("cam.yml");
    std::fs::write(
        &bad_cam,
        "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 3\n   dt: d\n   data: [1., 0., 1., 0., 1., 1.]\n",
    )
    .unwrap();
    run(
        &[
            "poses",
            data!("real/img_00.jpg"),
            "--fps",
            "1",
            "-c",
            s(&bad_cam),
            "-m",
            &map,
        ],
        "'camera_matrix': 2 x 3 matrix: expected 3 x 3",
    );
    let text = std::fs::read_to_string(&map).unwrap();
    let dup = d.join("dup.json");
    std::fs::write(&dup, text.replacen("\"id\": 1,", "\"id\": 0,", 1)).unwrap();
    run(
        &[
            "poses",
            data!("real/img_00.jpg"),
            "--fps",
            "1",
            "-c",
            CAMERA,
            "-m",
            s(&dup),
        ],
        "'markers[1].id': duplicate marker id 0",
    );
    let far = d.join("far.json");
    std::fs::write(&far, text.replacen("\"id\": 1,", "\"id\": 999,", 1)).unwrap();
    run(
        &[
            "poses",
            data!("real/img_00.jpg"),
            "--fps",
            "1",
            "-c",
            CAMERA,
            "-m",
            s(&far),
        ],
        "marker id 999 is outside dictionary",
    );
    let unknown = d.join("unknown.json");
    std::fs::write(&unknown, text.replace("ARUCO_MIP_36H12", "DICT_8X8_50")).unwrap();
    run(
        &[
            "poses",
            data!("real/img_00.jpg"),
            "--fps",
            "1",
            "-c",
            CAMERA,
            "-m",
            s(&unknown),
        ],
        "unknown dictionary 'DICT_8X8_50'",
    );
    run(
        &[
            "calibrate",
            s(&fake),
            "--chessboard",
            "9x6",
            "--square-mm",
            "7.8",
        ],
        "cannot read the image",
    );
    run(
        &[
            "calibrate",
            data!("real/singlemarkersoriginal.jpg"),
            "--chessboard",
            "9x6",
            "--square-mm",
            "7.8",
        ],
        "0 usable views",
    );
    // Images without a rate are a usage error (exit 2).
    track(&["poses", data!("real/img_00.jpg"), "-c", CAMERA, "-m", &map])
        .assert()
        .code(2)
        .stderr(contains("--fps"));
}
