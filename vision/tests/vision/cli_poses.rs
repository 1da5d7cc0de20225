//! `track poses` with `--corners subpix`, `--outlier-px`, `--threshold-px` and a closed pipe,
//! against the truth of rendered frames; `track map` and `track poses` on a video with no
//! frames.

use crate::support::{TRACK, data, rows, run, s, track};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::path::Path;

/// A file of the repository's data folder.
const CAMERA: &str = data!("paper_camera.yml");

#[test]
fn a_video_with_no_frames_is_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let video = dir.path().join("zero.mkv");
    tarantula_vision::video::sink::FrameSink::create(s(&video), (1280, 1024), 25.0, "FFV1")
        .unwrap()
        .commit()
        .unwrap();
    let (map, wall) = (dir.path().join("map.json"), wall(dir.path()));
    for (args, out) in [
        (vec!["map", s(&video), "--camera", CAMERA, "-o"], &map),
        (
            vec!["poses", s(&video), "-c", CAMERA, "-m", &wall, "-o"],
            &dir.path().join("p.csv"),
        ),
    ] {
        let result = track(&args).arg(out).output().unwrap();
        let err = String::from_utf8(result.stderr).unwrap();
        assert_eq!(result.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        // OpenCV's FFmpeg back end cannot open such a file at all: either message will do
        assert!(
            err.contains("zero.mkv") && (err.contains("no frames") || err.contains("cannot open")),
            "{err}"
        );
        assert!(!out.exists());
    }
}

/// The 3 x 2 wall of markers 0.5 m apart, its map written into `dir`: the map's path.
fn wall(dir: &Path) -> String {
    let map = dir.join("wall.json");
    run(
        track(&["markers", "--ids", "0-5", "--cols", "3", "--gap-mm", "400"]).args([
            "-o",
            s(&dir.join("wall.svg")),
            "--map",
            s(&map),
        ]),
    );
    s(&map).to_string()
}

/// The first 12 frames of the synthetic walk, rendered into `dir` with the [`wall`]:
/// (video, map, truth).
fn walk(dir: &Path) -> (String, String, String) {
    let map = wall(dir);
    let path: Vec<&str> = include_str!("../../../data/synthetic/path.csv")
        .lines()
        .take(13)
        .collect();
    let poses = dir.join("path.csv");
    std::fs::write(&poses, path.join("\n") + "\n").unwrap();
    let video = dir.join("walk.mkv");
    run(&mut track(&[
        "render",
        "-c",
        CAMERA,
        "-m",
        &map,
        "-p",
        s(&poses),
        "-o",
        s(&video),
        "-q",
    ]));
    (
        s(&video).to_string(),
        map,
        s(&dir.join("walk.truth.csv")).to_string(),
    )
}

/// Position of a pose row, and its rotation.
fn pose(r: &std::collections::HashMap<String, String>) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let v = |k: &str| r[k].parse::<f64>().unwrap();
    (
        Vector3::new(v("x_m"), v("y_m"), v("z_m")),
        UnitQuaternion::from_quaternion(Quaternion::new(v("qw"), v("qx"), v("qy"), v("qz"))),
    )
}

/// `track poses` of the walk with `extra` options: its rows and the position RMS error (m)
/// of the located frames against the truth.
fn tracked(
    dir: &Path,
    walk: &(String, String, String),
    map: &str,
    extra: &[&str],
) -> (Vec<std::collections::HashMap<String, String>>, f64) {
    let out = dir.join("poses.csv");
    run(track(&[
        "poses",
        &walk.0,
        "-c",
        CAMERA,
        "-m",
        map,
        "-o",
        s(&out),
        "-q",
    ])
    .args(extra));
    let got = rows(&out);
    let truth = rows(Path::new(&walk.2));
    assert_eq!(got.len(), truth.len());
    let (mut sum, mut n) = (0.0, 0);
    for (g, t) in got.iter().zip(&truth) {
        if g["status"] == "ok" {
            sum += (pose(g).0 - pose(t).0).norm_squared();
            n += 1;
        }
    }
    (got, (sum / n.max(1) as f64).sqrt())
}

#[test]
fn poses_flags_change_what_is_tracked_as_the_truth_says() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let walk = walk(d);
    let (rows_edges, edges) = tracked(d, &walk, &walk.1, &[]);
    assert!(
        rows_edges
            .iter()
            .all(|r| r["status"] == "ok" && r["markers"] == "6")
    );
    assert!(edges < 0.003, "{edges} m");
    // cornerSubPix corners: every marker found, the poses several times further from the truth
    // (the README's accuracy table: 7-13 mm against 1 mm at this blur)
    let (rows_subpix, subpix) = tracked(d, &walk, &walk.1, &["--corners", "subpix"]);
    assert!(
        rows_subpix
            .iter()
            .all(|r| r["status"] == "ok" && r["markers"] == "6")
    );
    assert!(subpix > 2.0 * edges, "subpix {subpix} m, edges {edges} m");
    // one window near the cell size finds every marker and the same poses
    let (rows_one, one) = tracked(d, &walk, &walk.1, &["--threshold-px", "15,15,10"]);
    assert!(
        rows_one
            .iter()
            .all(|r| r["status"] == "ok" && r["markers"] == "6")
    );
    assert!((one - edges).abs() < 0.2 * edges, "{one} vs {edges} m");

    // a map with marker 5 moved 30 mm along x: at 4.5 m it misfits the others' pose by about
    // 30 mm x 2083 px / 4.5 m = 14 px
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&walk.1).unwrap()).unwrap();
    let marker = m["markers"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|k| k["id"] == 5)
        .unwrap();
    for c in marker["corners_m"].as_array_mut().unwrap() {
        c[0] = (c[0].as_f64().unwrap() + 0.03).into();
    }
    let moved = d.join("moved.json");
    std::fs::write(&moved, m.to_string()).unwrap();
    let moved = s(&moved);
    // Kept (a threshold no marker reaches), the frame's RMS R is the marker's share of the
    // misfit: its own RMS in that pose is at most R sqrt(6), at least about R.
    let (kept, e_kept) = tracked(
        d,
        &walk,
        moved,
        &["--outlier-px", "1000", "--max-rms-px", "100"],
    );
    let r: Vec<f64> = kept
        .iter()
        .map(|row| row["rms_px"].parse().unwrap())
        .collect();
    for row in &kept {
        assert_eq!(
            (row["markers"].as_str(), row["rejected"].as_str()),
            ("6", "0")
        );
    }
    let (lo, hi) = r
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(lo > 1.0, "{r:?}");
    assert!(
        e_kept > 2.0 * edges,
        "the moved marker pulls the pose: {e_kept} m"
    );
    // dropped by default (10 corner sigmas) and below R; kept above R sqrt(6)
    let below = format!("{}", 0.5 * lo);
    let above = format!("{}", 1.1 * 6f64.sqrt() * hi);
    for (extra, kept_it) in [
        (vec![], false),
        (vec!["--outlier-px", &below], false),
        (vec!["--outlier-px", &above, "--max-rms-px", "100"], true),
    ] {
        let (rows, e) = tracked(d, &walk, moved, &extra);
        for row in &rows {
            let want = if kept_it { ("6", "0") } else { ("5", "1") };
            assert_eq!(
                (row["markers"].as_str(), row["rejected"].as_str()),
                want,
                "{extra:?}"
            );
            assert_eq!(row["status"], "ok", "{extra:?}");
        }
        if !kept_it {
            assert!(e < 0.004, "{extra:?}: {e} m");
        }
    }
}

#[cfg(unix)]
#[test]
fn poses_end_quietly_when_the_reader_goes_away() {
    let dir = tempfile::tempdir().unwrap();
    let (video, map, _) = walk(dir.path());
    // `true` exits at once: the first row written meets a closed pipe
    for reader in ["true", "head -n 0"] {
        let out = std::process::Command::new("bash")
            .arg("-c")
            .arg(format!(
                "set -o pipefail; '{TRACK}' poses '{video}' -c '{CAMERA}' -m '{map}' | {reader}"
            ))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "| {reader}: {:?} {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(String::from_utf8_lossy(&out.stderr), "", "| {reader}");
    }
}
