//! What `tarantula track` prints on damaged input: its own one line, nothing from OpenCV or
//! the decoders under it (libpng, FFmpeg); and `track map` keeps the markers whose edges it
//! cannot fit, with their cornerSubPix corners.

use assert_cmd::Command;
use std::path::Path;

macro_rules! data {
    ($file:literal) => {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../data/", $file)
    };
}

fn track(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tarantula-track"));
    c.args(args);
    c
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A 10-frame MJPG video of a rendered six-marker wall in `dir`, and the wall's map.
fn video(dir: &Path) -> (String, String) {
    let map = dir.join("wall.json");
    track(&["markers", "--ids", "0-5", "--cols", "3", "--gap-mm", "400"])
        .args(["-o", s(&dir.join("wall.svg")), "--map", s(&map)])
        .assert()
        .success();
    let path = dir.join("path.csv");
    let rows: String = std::fs::read_to_string(data!("synthetic/path.csv"))
        .unwrap()
        .lines()
        .take(11)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&path, rows).unwrap();
    let avi = dir.join("walk.avi");
    track(&["render", "-c", data!("paper_camera.yml"), "-m", s(&map)])
        .args(["-p", s(&path), "-o", s(&avi), "--fourcc", "MJPG", "-q"])
        .assert()
        .success();
    (s(&avi).to_string(), s(&map).to_string())
}

/// The lines of a command's stderr.
fn stderr_lines(out: &std::process::Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stderr)
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn a_corrupt_png_and_a_cut_video_give_only_the_tools_line() {
    let dir = tempfile::tempdir().unwrap();
    let (avi, map) = video(dir.path());
    // the first 3000 bytes of a PNG frame: libpng itself reports "Read Error"
    let frames = dir.path().join("frames");
    std::fs::create_dir(&frames).unwrap();
    let png = std::fs::read(data!("real/gboriginal.png")).unwrap();
    let bad = frames.join("bad.png");
    std::fs::write(&bad, &png[..3000]).unwrap();
    let camera = data!("paper_camera.yml");
    for args in [
        vec![
            "poses",
            s(&bad),
            "-c",
            camera,
            "-m",
            &map,
            "--fps",
            "40",
            "-q",
        ],
        vec!["detect", s(&bad), "-q"],
        vec!["map", s(&frames), "-c", camera, "-q"],
    ] {
        let out = track(&args).output().unwrap();
        let lines = stderr_lines(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {lines:?}");
        assert_eq!(lines.len(), 1, "{args:?}: {lines:?}");
        assert!(lines[0].starts_with("tarantula: ") && lines[0].contains("bad.png"));
    }
    // the video cut in half: FFmpeg's decoder complains about the last, partial frame
    let bytes = std::fs::read(&avi).unwrap();
    let cut = dir.path().join("cut.avi");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = track(&["poses", s(&cut), "-c", camera, "-m", &map, "-q"])
        .args(["-o", s(&dir.path().join("poses.csv"))])
        .output()
        .unwrap();
    let lines = stderr_lines(&out);
    assert!(out.status.success(), "{lines:?}");
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].starts_with("tarantula: warning: ") && lines[0].contains("announces 10 frames"),
        "{lines:?}"
    );
}

#[test]
fn map_keeps_markers_whose_edges_cannot_be_fitted() {
    // OpenCV's ChArUco photo: 17 markers, small and close to the chessboard's squares; all 17
    // are in the map, edge-fitted or (where an edge fit fails) with cornerSubPix corners
    let dir = tempfile::tempdir().unwrap();
    let out = track(&[
        "map",
        data!("real/choriginal.jpg"),
        "--dictionary",
        "DICT_6X6_250",
    ])
    .args([
        "-c",
        data!("real/tutorial_camera_params.yml"),
        "--marker-size-m",
        "0.02",
    ])
    .args(["-o", s(&dir.path().join("map.json"))])
    .output()
    .unwrap();
    let lines = stderr_lines(&out);
    assert!(out.status.success(), "{lines:?}");
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("map.json")).unwrap()).unwrap();
    let ids: Vec<u64> = doc["markers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_u64().unwrap())
        .collect();
    assert_eq!(ids, (0..17).collect::<Vec<_>>(), "{lines:?}");
}
