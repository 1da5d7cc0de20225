//! `tarantula track path` on files: happy paths and bad input.

use crate::support::track;
use predicates::prelude::*;
use std::path::Path;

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

fn json(bytes: &[u8]) -> serde_json::Value {
    serde_json::from_slice(bytes).unwrap()
}

#[test]
fn reports_segments_turn_and_evaluation() {
    let dir = tempfile::tempdir().unwrap();
    let input = l_table(dir.path());
    let segments = dir.path().join("seg.csv");
    let samples = dir.path().join("smp.csv");
    let out = track(&[])
        .args(["path"])
        .arg(&input)
        .arg("--segments")
        .arg(&segments)
        .arg("--samples")
        .arg(&samples)
        .args(["--reference-m", "4,1", "--reference-angles-deg", "90"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = json(&out.stdout);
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
    let out = track(&[])
        .args(["path", "--split-at-s", "2.025", "--reference"])
        .arg(&reference)
        .arg(&input)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = json(&out.stdout);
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
    let out = track(&[])
        .args(["path", "-"])
        .write_stdin(text)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = json(&out.stdout);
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
