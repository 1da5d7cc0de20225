//! The one-line summary `track poses --truth` prints on stderr, against figures computed here
//! from the files. (`track path`'s is tested with the `tarantula` program's tests.)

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
