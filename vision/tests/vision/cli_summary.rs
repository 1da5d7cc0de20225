//! The one-line summaries `track poses --truth` and `track path` print on stderr, against
//! figures computed here from the files (poses) and against closed-form geometry (path).

use crate::support::s;
use assert_cmd::Command;
use nalgebra::Isometry3;
use std::path::Path;
use tarantula_vision::track::read_poses;

fn track(args: &[&str]) -> Command {
    let mut c = Command::cargo_bin("tarantula").unwrap();
    c.arg("track").args(args);
    c
}

/// Runs, expects success, returns stderr.
fn stderr_of(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{err}");
    err
}

/// (frame, pose) of every row with a pose.
fn poses(path: &Path) -> Vec<(u64, Isometry3<f64>)> {
    read_poses(Some(s(path)))
        .unwrap()
        .into_iter()
        .map(|r| (r.frame.unwrap(), r.pose))
        .collect()
}

/// Position (mm) and orientation (deg) RMS of `got` against `truth`, frame by frame.
fn rms(got: &[(u64, Isometry3<f64>)], truth: &[(u64, Isometry3<f64>)]) -> (f64, f64) {
    let (mut p, mut o) = (0.0, 0.0);
    for (f, g) in got {
        let t = &truth.iter().find(|(k, _)| k == f).unwrap().1;
        p += (g.translation.vector - t.translation.vector).norm_squared();
        o += g.rotation.angle_to(&t.rotation).powi(2);
    }
    let n = got.len() as f64;
    (1e3 * (p / n).sqrt(), (o / n).sqrt().to_degrees())
}

/// The two numbers of "position RMS A mm, orientation RMS B deg".
fn printed_rms(line: &str) -> (f64, f64) {
    let after = |key: &str| -> f64 {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    (after("position RMS "), after("orientation RMS "))
}

#[test]
fn poses_summary_gives_the_errors_against_the_truth() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("wall.json");
    track(&["markers", "--ids", "0-5", "--cols", "3", "--gap-mm", "400"])
        .args(["-o", s(&dir.path().join("wall.svg")), "--map", s(&map)])
        .assert()
        .success();
    let path = std::fs::read_to_string("data/synthetic/path.csv").unwrap();
    let table = dir.path().join("path.csv");
    std::fs::write(
        &table,
        path.lines().take(9).collect::<Vec<_>>().join("\n") + "\n",
    )
    .unwrap();
    let frames = dir.path().join("frames");
    let camera = "data/paper_camera.yml";
    track(&[
        "render",
        "-c",
        camera,
        "-m",
        s(&map),
        "-p",
        s(&table),
        "-o",
        s(&frames),
        "-q",
    ])
    .assert()
    .success();
    let truth = frames.join("truth.csv");
    // the same truth moved 10 mm along x and turned 1 deg about z
    let moved = dir.path().join("moved.csv");
    let offset = Isometry3::new(
        nalgebra::Vector3::new(0.010, 0.0, 0.0),
        nalgebra::Vector3::z() * 1f64.to_radians(),
    );
    let mut text = String::from("frame,x_m,y_m,z_m,qw,qx,qy,qz\n");
    for (f, p) in poses(&truth) {
        let m = offset * p;
        let (t, q) = (m.translation.vector, m.rotation.into_inner());
        text += &format!(
            "{f},{},{},{},{},{},{},{}\n",
            t.x, t.y, t.z, q.w, q.i, q.j, q.k
        );
    }
    std::fs::write(&moved, text).unwrap();

    for against in [&truth, &moved] {
        let out = dir.path().join("poses.csv");
        let err = stderr_of(
            track(&[
                "poses",
                s(&frames),
                "--fps",
                "40",
                "-c",
                camera,
                "-m",
                s(&map),
            ])
            .args(["-o", s(&out), "--truth", s(against)]),
        );
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 2, "{err}");
        assert!(
            lines[0].starts_with("tarantula: 8 frames, 8 located, 0 lost"),
            "{err}"
        );
        let line = lines[1];
        let head = format!("tarantula: against {}: 8 frames, position RMS ", s(against));
        assert!(line.starts_with(&head), "{line}");
        let (p, o) = printed_rms(line);
        let (want_p, want_o) = rms(&poses(&out), &poses(against));
        assert!(
            (p - want_p).abs() <= 0.05 + 1e-9,
            "position RMS {p} mm printed, {want_p} mm computed"
        );
        assert!(
            (o - want_o).abs() <= 0.0005 + 1e-9,
            "orientation RMS {o} deg printed, {want_o} computed"
        );
        if against == &truth {
            assert!(want_p < 6.0 && want_o < 0.1, "{line}");
        } else {
            // 1 deg about z moves the camera 4.5 m from the origin by about 80 mm
            assert!(want_p > 20.0 && (want_o - 1.0).abs() < 0.1, "{line}");
        }
    }
}

/// A path through `corners` sampled every 0.1 m, as `t_s,x_m,y_m`.
fn polyline(dir: &Path, corners: &[(f64, f64)]) -> std::path::PathBuf {
    let mut text = String::from("t_s,x_m,y_m\n");
    let mut k = 0;
    for w in corners.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let n = (10.0 * ((x1 - x0).hypot(y1 - y0))).round() as usize;
        let start = if k == 0 { 0 } else { 1 };
        for i in start..=n {
            let a = i as f64 / n as f64;
            text += &format!(
                "{},{},{}\n",
                0.1 * k as f64,
                x0 + a * (x1 - x0),
                y0 + a * (y1 - y0)
            );
            k += 1;
        }
    }
    let f = dir.join("path.csv");
    std::fs::write(&f, text).unwrap();
    f
}

#[test]
fn path_summary_gives_lengths_turns_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    // the Fig. 16 run: 4 m forward, a right-angle turn, 1 m
    let l = polyline(dir.path(), &[(0.0, 0.0), (0.0, 4.0), (1.0, 4.0)]);
    let err = stderr_of(
        track(&["path", s(&l), "-o", s(&dir.path().join("l.json"))]).args([
            "--reference-m",
            "4,1",
            "--reference-angles-deg",
            "90",
        ]),
    );
    assert_eq!(
        err,
        "tarantula: 2 segments, 4.0000 and 1.0000 m (errors +0.00 and +0.00 mm), turn 90.000 deg \
         (error +0.000 deg), RMS from the lines 0.0 and 0.0 mm\n"
    );
    // a U: 2 m up, 1 m right, 1.5 m down; the closing turn is 180 deg; references off by
    // +10 mm, -20 mm, +0 mm and -1, +2 deg
    let u = polyline(
        dir.path(),
        &[(0.0, 0.0), (0.0, 2.0), (1.0, 2.0), (1.0, 0.5)],
    );
    let err = stderr_of(
        track(&["path", s(&u), "-o", s(&dir.path().join("u.json"))]).args([
            "--reference-m",
            "1.99,1.02,1.5",
            "--reference-angles-deg",
            "91,88",
        ]),
    );
    assert_eq!(
        err,
        "tarantula: 3 segments, 2.0000, 1.0000 and 1.5000 m (errors +10.00, -20.00 and +0.00 mm), \
         turns 90.000, 90.000 and 180.000 deg (errors -1.000 and +2.000 deg), RMS from the lines \
         0.0, 0.0 and 0.0 mm\n"
    );
    // --quiet: nothing
    let out = track(&["path", s(&l), "-q", "-o", s(&dir.path().join("q.json"))])
        .output()
        .unwrap();
    assert!(out.status.success() && out.stderr.is_empty());
}
