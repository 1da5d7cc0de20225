//! Camera topics of ROS 2 bags as frame sources, and tracked poses back to MCAP.
//!
//! The bags (`tests/fixtures/log/camera/`) were written by `mcap-ros2-support` and `rosbags`
//! (`scripts/camera_bag_fixtures.py`) from frames `track render` drew, kept beside them as
//! files: `track poses` of a topic must be `track poses` of the files, to the last digit (the
//! same grey frames: mono8, rgb8, padded bgr8 and mono16 hold the PNGs' levels, PNG and
//! JPEG messages the files' own bytes), its t_s the messages' header stamps (or log times).

use crate::support::track;
use assert_cmd::Command;
use std::path::Path;

macro_rules! fixture {
    ($file:literal) => {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../tests/fixtures/log/camera/",
            $file
        )
    };
}

const BAG: &str = fixture!("cam.mcap");
const DB3: &str = fixture!("db3");
const FAULTS: &str = fixture!("faults.mcap");
const CAMERA: &str = fixture!("camera.yml");
const MAP: &str = fixture!("map.json");
const FRAMES: &str = fixture!("frames");
const JPEG_FRAMES: &str = fixture!("frames_jpeg");

/// Runs, expects success, returns stdout.
fn runs(args: &[&str]) -> String {
    let out = track(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs, expects exit 1 or 2 as given, returns the one-line stderr.
fn fails(args: &[&str], code: i32) -> String {
    let out = track(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    err
}

/// The table's rows as fields, the header first.
fn rows(table: &str) -> Vec<Vec<String>> {
    table
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The expected header stamps (or log times, `column` 2) of the frames.
fn stamps(column: usize) -> Vec<String> {
    std::fs::read_to_string(fixture!("stamps.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(column).unwrap().to_string())
        .collect()
}

/// `poses` (from a bag) is `files` (from the frames as files) but for t_s, which is `t_s`.
fn same_but_time(poses: &str, files: &str, t_s: &[String]) {
    let (a, b) = (rows(poses), rows(files));
    assert_eq!(a.len(), b.len(), "{poses}\n{files}");
    assert_eq!(a[0], b[0]);
    assert_eq!(a.len() - 1, t_s.len());
    for (i, (x, y)) in a[1..].iter().zip(&b[1..]).enumerate() {
        assert_eq!(x[0], y[0]);
        assert_eq!(x[1].parse::<f64>().unwrap(), t_s[i].parse::<f64>().unwrap());
        assert_eq!(x[2..], y[2..], "frame {i}");
        assert_eq!(x.last().unwrap(), "ok", "{poses}");
    }
}

fn poses_of_files(folder: &str) -> String {
    runs(&[
        "poses", folder, "-c", CAMERA, "--map", MAP, "--fps", "15", "-q",
    ])
}

#[test]
fn every_image_encoding_tracks_as_the_files_do() {
    let png = poses_of_files(FRAMES);
    let jpeg = poses_of_files(JPEG_FRAMES);
    let header = stamps(1);
    for (bag, topic, files) in [
        (BAG, "/camera/image_raw", &png),
        (BAG, "/camera/image_rgb", &png),
        (BAG, "/camera/image_bgr", &png),
        (BAG, "/camera/image_mono16", &png),
        (BAG, "/camera/image/compressed", &png),
        (BAG, "/camera/jpeg/compressed", &jpeg),
        (DB3, "/camera/image_raw", &png),
    ] {
        let out = runs(&[
            "poses", bag, "--topic", topic, "-c", CAMERA, "--map", MAP, "-q",
        ]);
        same_but_time(&out, files, &header);
    }
}

#[test]
fn log_times_by_option_and_the_camera_from_the_bag() {
    // the camera from the bag's CameraInfo is the camera file's: the same poses
    let out = runs(&[
        "poses",
        DB3,
        "--time",
        "log",
        "-c",
        DB3,
        "--camera-topic",
        "/camera/camera_info",
        "--map",
        MAP,
        "-q",
    ]);
    same_but_time(&out, &poses_of_files(FRAMES), &stamps(2));
    // its only CameraInfo topic, without naming it; detect and map read bags too
    let detect = runs(&[
        "detect",
        BAG,
        "--topic",
        "/camera/image_raw",
        "-c",
        BAG,
        "-q",
    ]);
    let files = runs(&["detect", FRAMES, "-c", CAMERA, "-q"]);
    let corners = |t: &str| -> Vec<String> {
        rows(t)
            .into_iter()
            .skip(1)
            .map(|r| r[r.len() - 6..].join(","))
            .collect()
    };
    assert_eq!(corners(&detect), corners(&files));
    assert_eq!(corners(&detect).len(), 3 * 4 * 4);
}

/// `track map` from a bag's camera topic is the map from the same frames as files, every
/// number of it; a bag's frames are counted from its indexes before they are read (the
/// progress bar's total).
#[test]
fn map_of_a_bag_is_the_map_of_its_frames_as_files() {
    let of = |inputs: &[&str]| {
        let mut args = vec!["map"];
        args.extend_from_slice(inputs);
        args.extend(["-c", CAMERA, "--dictionary", "ARUCO_MIP_36H12", "-q"]);
        let v: serde_json::Value = serde_json::from_str(&runs(&args)).unwrap();
        v
    };
    let files = of(&[FRAMES]);
    for (bag, topic) in [
        (BAG, "/camera/image_raw"),
        (BAG, "/camera/image/compressed"),
        (DB3, "/camera/image_raw"),
    ] {
        let map = of(&[bag, "--topic", topic]);
        assert_eq!(map["markers"], files["markers"], "{bag} {topic}");
        assert!(map["markers"].as_array().unwrap().len() >= 4, "{map}");
        assert_eq!(map["views"].as_array().map(Vec::len), Some(3), "{map}");
        let source = tarantula_vision::video::source::FrameSource::open_with(
            &[bag.to_string()],
            &tarantula_vision::video::source::BagTopic {
                topic: Some(topic.to_string()),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(source.len_hint(), 3, "{bag} {topic}");
    }
}

#[test]
fn poses_to_mcap_read_back_by_log_export_equal_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("poses.mcap");
    let mcap = mcap.to_str().unwrap();
    let table = runs(&[
        "poses",
        BAG,
        "--topic",
        "/camera/image_raw",
        "-c",
        CAMERA,
        "--map",
        MAP,
        "--mcap",
        mcap,
        "-q",
    ]);
    let tarantula = Path::new(env!("CARGO_BIN_EXE_tarantula-track"))
        .with_file_name("tarantula")
        .to_str()
        .unwrap()
        .to_string();
    for topic in ["/track/pose", "/tf"] {
        let out = Command::new(&tarantula)
            .args(["log", "export", mcap, "--topic", topic, "-q"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let back = rows(&String::from_utf8(out.stdout).unwrap());
        let want = rows(&table);
        assert_eq!(back[0][1..], want[0][2..9], "{topic}");
        assert_eq!(back.len(), want.len());
        for (b, w) in back[1..].iter().zip(&want[1..]) {
            // the stamps are t_s as written, to the nanosecond
            assert_eq!(b[0], w[1], "{topic}");
            // the export normalises the quaternion: to the last bit or two
            for (x, y) in b[1..].iter().zip(&w[2..9]) {
                let (x, y) = (x.parse::<f64>().unwrap(), y.parse::<f64>().unwrap());
                assert!((x - y).abs() < 4.0 * f64::EPSILON, "{topic}: {x} {y}");
            }
        }
    }
}

#[test]
fn bag_faults_name_the_topic_and_message() {
    let poses = |bag: &str, topic: &str| {
        vec![
            "poses".to_string(),
            bag.to_string(),
            "--topic".to_string(),
            topic.to_string(),
            "-c".to_string(),
            CAMERA.to_string(),
            "--map".to_string(),
            MAP.to_string(),
            "-q".to_string(),
        ]
    };
    let run = |args: Vec<String>, code: i32| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        fails(&args, code)
    };
    let e = run(poses(BAG, "/camera/nothing"), 1);
    assert!(
        e.contains("'/camera/nothing'")
            && e.contains("no such topic")
            && e.contains("/camera/image_raw (sensor_msgs/msg/Image)"),
        "{e}"
    );
    let e = run(poses(BAG, "/camera/camera_info"), 1);
    assert!(
        e.contains("is sensor_msgs/msg/CameraInfo, expected sensor_msgs/msg/Image or"),
        "{e}"
    );
    let e = run(poses(FAULTS, "/camera/yuv"), 1);
    assert!(
        e.contains("'/camera/yuv'") && e.contains("message 1: image encoding 'yuv422' is not read"),
        "{e}"
    );
    let e = run(poses(FAULTS, "/camera/cut"), 1);
    assert!(
        e.contains("'/camera/cut'") && e.contains("message 1: truncated image data"),
        "{e}"
    );
    let e = run(poses(FAULTS, "/camera/tiff/compressed"), 1);
    assert!(
        e.contains("message 1: compressed image format 'tiff'"),
        "{e}"
    );
    // several image topics and none named
    let mut a = poses(BAG, "");
    a.drain(2..4);
    let e = run(a, 2);
    assert!(e.contains("several") && e.contains("--topic"), "{e}");
    // an uncalibrated camera: K all zeros
    let e = fails(
        &[
            "poses",
            BAG,
            "--topic",
            "/camera/image_raw",
            "-c",
            FAULTS,
            "--map",
            MAP,
        ],
        1,
    );
    assert!(e.contains("all zeros: the camera is not calibrated"), "{e}");
    // --topic for files is bad usage
    let e = fails(
        &[
            "poses", FRAMES, "--topic", "/x", "-c", CAMERA, "--map", MAP, "--fps", "1",
        ],
        2,
    );
    assert!(e.contains("--topic"), "{e}");
}
