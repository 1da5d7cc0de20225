//! `tarantula track path`, which the `tarantula` program runs itself: reports, segment and
//! sample tables on an L path, a reference document, odometry from stdin, the summary line
//! against closed-form geometry, and bad input and usage.

use crate::support::{bin, runs};
use assert_cmd::Command;
use predicates::prelude::*;
use std::path::Path;

/// `tarantula track ARGS`.
fn track(args: &[&str]) -> Command {
    let mut c = bin();
    c.arg("track").args(args);
    c
}

/// An L path, 4 m forward then 1 m to the right, sampled every 0.1 m, with `status` rows.
fn l_table(dir: &Path) -> std::path::PathBuf {
    let mut text = String::from("frame,t_s,x_m,y_m,z_m,qw,qx,qy,qz,status\n");
    let mut pts: Vec<(f64, f64)> = (0..=40).map(|i| (0.0, 0.1 * i as f64)).collect();
    pts.extend((1..=10).map(|i| (0.1 * i as f64, 4.0)));
    for (k, (x, y)) in pts.iter().enumerate() {
        // A tiny deterministic wiggle, and a lost frame far off the path.
        let w = 0.001 * ((k * 7 % 5) as f64 - 2.0) / 2.0;
        text += &format!("{k},{},{},{},{w},1,0,0,0,ok\n", 0.05 * k as f64, x + w, y);
        if k == 20 {
            text += "999,1.001,9,9,9,1,0,0,0,lost\n";
        }
    }
    let f = dir.join("l.csv");
    std::fs::write(&f, text).unwrap();
    f
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap()
}

#[test]
fn reports_segments_turn_and_evaluation() {
    let dir = tempfile::tempdir().unwrap();
    let input = l_table(dir.path());
    let segments = dir.path().join("seg.csv");
    let samples = dir.path().join("smp.csv");
    let r = json(&runs(
        track(&[])
            .args(["path"])
            .arg(&input)
            .arg("--segments")
            .arg(&segments)
            .arg("--samples")
            .arg(&samples)
            .args(["--reference-m", "4,1", "--reference-angles-deg", "90"]),
    ));
    assert_eq!(r["format"], "tarantula-path-report/1");
    assert_eq!(r["skipped_rows"], 1);
    assert_eq!(r["segments"].as_array().unwrap().len(), 2);
    let turn = r["turns"][0]["angle_deg"].as_f64().unwrap();
    assert!((turn - 90.0).abs() < 0.1, "{turn}");
    let total = r["total_distance_m"].as_f64().unwrap();
    assert!((total - 5.0).abs() < 0.005, "{total}");
    let e = r["evaluation"]["lengths"][0]["error_m"].as_f64().unwrap();
    assert!(e.abs() < 0.003, "{e}");
    assert_eq!(r["segments"][0]["end_kind"], "corner");
    let seg = std::fs::read_to_string(&segments).unwrap();
    assert!(
        seg.starts_with("segment,start_t_s,end_t_s,points,start_x_m"),
        "{seg}"
    );
    assert_eq!(seg.lines().count(), 3);
    let smp = std::fs::read_to_string(&samples).unwrap();
    assert!(smp.starts_with("t_s,x_m,y_m,z_m,segment,along_m,offset_m\n"));
    assert_eq!(smp.lines().count(), 52);
}

#[test]
fn splits_at_times_and_reads_a_reference_document() {
    let dir = tempfile::tempdir().unwrap();
    let input = l_table(dir.path());
    let reference = dir.path().join("ref.json");
    std::fs::write(
        &reference,
        r#"{"format": "tarantula-path-reference/1", "lengths_mm": [4000, 1000], "angles_deg": [90]}"#,
    )
    .unwrap();
    let r = json(&runs(
        track(&[])
            .args(["path", "--split-at-s", "2.025", "--reference"])
            .arg(&reference)
            .arg(&input),
    ));
    let start = r["segments"][1]["start_t_s"].as_f64().unwrap();
    assert!((start - 2.05).abs() < 1e-12, "{start}");
    let e = r["evaluation"]["angles"][0]["error_deg"].as_f64().unwrap();
    assert!(e.abs() < 0.2, "{e}");
}

#[test]
fn accepts_an_odometry_table_from_stdin() {
    let mut text = String::from("t_s,x_mm,y_mm\n");
    for i in 0..=20 {
        text += &format!("{},{},0\n", 0.1 * i as f64, 50 * i);
    }
    let r = json(&runs(track(&[]).args(["path", "-"]).write_stdin(text)));
    assert!((r["total_distance_m"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(r["turns"].as_array().unwrap().len(), 0);
}

fn fails(args: &[&str], stdin: &str, message: &str) {
    track(&[])
        .args(["path"])
        .args(args)
        .write_stdin(stdin.to_string())
        .assert()
        .code(1)
        .stdout("")
        .stderr(
            predicate::str::contains(message)
                .and(predicate::str::is_match("^tarantula: [^\n]*\n$").unwrap()),
        );
}

#[test]
fn bad_input_is_named() {
    fails(&[], "", "empty input");
    fails(&[], "a,b\n1,2\n", "'t_s' or 'frame'");
    fails(&[], "t_s,x_m\n0,1\n", "'y_m'");
    fails(&[], "t_s,x,y_m\n0,1,2\n", "no unit");
    fails(
        &[],
        "t_s,x_m,y_m\n0,0,0\n1,oops,0\n",
        "<stdin>, line 3, 'x_m'",
    );
    fails(&[], "t_s,x_m,y_m\n1,0,0\n0,1,0\n", "must increase");
    fails(&[], "t_s,x_m,y_m\n0,0,0\n", "at least 2");
    fails(&[], "t_s,x_m,y_m\n0,0,0\n1,0,0\n2,0,0\n", "same place");
    fails(&[], "t_s,x_m,y_m,qw\n0,0,0,1\n", "qw,qx,qy,qz");
    fails(&[], "t_s,x_m,y_m,qw,qx,qy,qz\n0,0,0,2,0,0,0\n", "norm");
    let line = "t_s,x_m,y_m\n0,0,0\n1,1,0\n2,2,0\n";
    fails(&["--split-at-s", "0.5"], line, "at least 2");
    fails(&["--split-at-s", "1.5,0.5"], line, "must increase");
    fails(
        &["--reference-m", "1,2"],
        line,
        "2 reference lengths for 1 segments",
    );
    fails(&["--reference-m", "-1"], line, "positive");
    fails(
        &["--reference", "/nonexistent/ref.json"],
        line,
        "/nonexistent/ref.json",
    );
    fails(&["/nonexistent/poses.csv"], "", "/nonexistent/poses.csv");
    fails(
        &["--split-at-s", "1"],
        "frame,x_m,y_m\n0,0,0\n1,1,0\n2,2,0\n",
        "time column",
    );
}

#[test]
fn failed_runs_leave_no_output_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report.json");
    let seg = dir.path().join("seg.csv");
    track(&[])
        .args(["path", "--reference-m", "1,2,3", "-o"])
        .arg(&out)
        .arg("--segments")
        .arg(&seg)
        .write_stdin("t_s,x_m,y_m\n0,0,0\n1,1,0\n2,2,0\n")
        .assert()
        .code(1);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn bad_usage_exits_2() {
    track(&[])
        .args(["path", "--tolerance-m", "0"])
        .write_stdin("t_s,x_m,y_m\n0,0,0\n1,1,0\n")
        .assert()
        .code(2);
}

/// Runs, expects success, returns stderr.
fn stderr_of(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{err}");
    err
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
        track(&[
            "path",
            l.to_str().unwrap(),
            "-o",
            dir.path().join("l.json").to_str().unwrap(),
        ])
        .args(["--reference-m", "4,1", "--reference-angles-deg", "90"]),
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
        track(&[
            "path",
            u.to_str().unwrap(),
            "-o",
            dir.path().join("u.json").to_str().unwrap(),
        ])
        .args([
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
    let out = track(&[
        "path",
        l.to_str().unwrap(),
        "-q",
        "-o",
        dir.path().join("q.json").to_str().unwrap(),
    ])
    .output()
    .unwrap();
    assert!(out.status.success() && out.stderr.is_empty());
}

#[test]
fn a_reference_document_with_a_key_twice_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference.json");
    std::fs::write(
        &reference,
        r#"{"format": "tarantula-path-reference/1", "lengths_m": [1], "lengths_m": [2]}"#,
    )
    .unwrap();
    fails(
        &["--reference", reference.to_str().unwrap()],
        "t_s,x_m,y_m\n0,0,0\n1,1,0\n2,2,0\n",
        "duplicate key 'lengths_m'",
    );
}
