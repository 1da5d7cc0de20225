//! Command tests of `fk`, `workspace` and `quintic`: results against closed forms, and every
//! kind of bad input (one line naming the place, exit 1; bad usage exit 2; no partial file).

use assert_cmd::Command;
use std::path::{Path, PathBuf};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");

fn bin() -> Command {
    Command::cargo_bin("tarantula").unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs, expects exit `code`, returns stderr; checks the message is one line.
fn fails(cmd: &mut Command, code: i32) -> String {
    let out = cmd.output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(code),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8(out.stderr).unwrap();
    if code == 1 {
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
        assert!(err.starts_with("tarantula: "), "{err}");
    }
    err
}

fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

const INDEPENDENT: &str = "leg1.theta1_deg,leg1.b2_m,leg1.theta4_deg,leg2.b2_m,leg2.theta4_deg,leg3.b2_m,leg3.theta4_deg,leg4.b2_m,leg4.theta4_deg";

#[test]
fn fk_constrained_matches_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "j.csv",
        &format!("t_s,{INDEPENDENT}\n0.5,30,0.2,10,0.2,10,0.2,10,0.2,10\n"),
    );
    let out = bin()
        .args(["fk", "--model", MODEL, "--constrained"])
        .arg(&input)
        .output()
        .unwrap();
    assert!(out.status.success());
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(rows[0][0], "t_s");
    assert_eq!(rows[1][0], "0.5");
    let col = |name: &str| rows[0].iter().position(|h| h == name).unwrap();
    let v = |name: &str| rows[1][col(name)].parse::<f64>().unwrap();
    // Leg 1 (front left): x = -dt/2 - b2 sin(theta1), z = -(b2 cos(theta1) + b4 + r).
    let (b2, t1) = (0.47 + 0.2, 30f64.to_radians());
    assert!((v("leg1.x_m") - (-0.0848 - b2 * t1.sin())).abs() < 1e-12);
    assert!((v("leg1.y_m") - 0.14275).abs() < 1e-12);
    assert!((v("leg1.z_m") + (b2 * t1.cos() + 0.135)).abs() < 1e-12);
    assert!((v("leg2.x_m") - (0.0848 + b2 * t1.sin())).abs() < 1e-12);
}

#[test]
fn fk_all_frames_and_leg_frame() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "j.csv",
        "leg1.theta1_deg,leg1.b2_mm,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n",
    );
    let out = bin()
        .args([
            "fk", "-m", MODEL, "--legs", "leg1", "--frames", "all", "--frame", "leg",
        ])
        .arg(&input)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(rows[0].len(), 6 * 7);
    assert_eq!(rows[0][0], "leg1.f0.x_m");
    // In the leg frame the straight-down leg's contact is at y0 = -(b2 + b4 + r).
    let y = rows[1][rows[0].iter().position(|h| h == "leg1.y_m").unwrap()]
        .parse::<f64>()
        .unwrap();
    assert!((y + 0.605).abs() < 1e-12);
}

#[test]
fn quintic_pipes_into_fk() {
    let q = bin()
        .args([
            "quintic",
            "-j",
            "leg1.theta1_deg=0:90",
            "-j",
            "leg1.b2_m=0.1",
            "-j",
            "leg1.theta3_deg=0:-90",
            "-j",
            "leg1.theta4_deg=0",
            "--duration-s",
            "2",
            "--rate-hz",
            "10",
        ])
        .output()
        .unwrap();
    assert!(q.status.success());
    let fk = bin()
        .args(["fk", "-m", MODEL, "--legs", "leg1"])
        .write_stdin(q.stdout)
        .output()
        .unwrap();
    assert!(
        fk.status.success(),
        "{}",
        String::from_utf8_lossy(&fk.stderr)
    );
    let rows = csv_rows(&String::from_utf8(fk.stdout).unwrap());
    assert_eq!(rows.len(), 1 + 21);
    assert_eq!(rows[0][0], "t_s");
    assert_eq!(rows[11][0], "1");
}

#[test]
fn quintic_values_are_the_normalised_345_polynomial() {
    let out = bin()
        .args([
            "quintic",
            "-j",
            "a_deg=10:30",
            "--duration-s",
            "1000",
            "--rate-hz",
            "0.01",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(rows[0], ["t_s", "a_deg", "a_deg_s", "a_deg_s2"]);
    assert_eq!(rows.len(), 1 + 11);
    let at = |i: usize, c: usize| rows[i][c].parse::<f64>().unwrap();
    assert!((at(6, 1) - 20.0).abs() < 1e-12 * 20.0);
    assert!((at(6, 2) - 1.875 * 20.0 / 1000.0).abs() < 1e-12 * 0.0375);
    assert!((at(2, 3) - 4.32 * 20.0 / 1e6).abs() < 1e-12 * 8.64e-5);
    assert_eq!(at(11, 0), 1000.0);
}

#[test]
fn quintic_via_table() {
    let dir = tempfile::tempdir().unwrap();
    let via = write(dir.path(), "via.csv", "t_s,q_deg\n0,0\n1,10\n3,30\n4,0\n");
    let out = bin()
        .args(["quintic", "--via"])
        .arg(&via)
        .args(["--rate-hz", "1"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    let q: Vec<f64> = rows[1..].iter().map(|r| r[1].parse().unwrap()).collect();
    let t: Vec<f64> = rows[1..].iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(t, [0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!((q[0], q[1], q[3], q[4]), (0.0, 10.0, 30.0, 0.0));
    // Via at t = 1 s continues at the mean slope (10 deg/s), at 3 s it reverses: 0.
    let v1: f64 = rows[2][2].parse().unwrap();
    let v3: f64 = rows[4][2].parse().unwrap();
    assert!((v1 - 10.0).abs() < 1e-12 && v3.abs() < 1e-12);
}

#[test]
fn workspace_grid_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("s.json");
    let out = bin()
        .args([
            "workspace",
            "-m",
            MODEL,
            "--constrained",
            "--steps",
            "5",
            "--fix",
            "leg1.theta4_deg=0",
            "--fix",
            "leg2.theta4_deg=0",
            "--fix",
            "leg3.theta4_deg=0",
            "--fix",
            "leg4.theta4_deg=0",
        ])
        .args([
            "--fix",
            "leg2.b2_m=0.24",
            "--fix",
            "leg3.b2_m=0.24",
            "--fix",
            "leg4.b2_m=0.24",
            "--drain-m",
            "1.5,0.5,0.8",
            "--summary",
        ])
        .arg(&summary)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(
        rows[0],
        [
            "leg",
            "x_m",
            "y_m",
            "z_m",
            "theta1_deg",
            "b2_m",
            "theta3_deg",
            "theta4_deg"
        ]
    );
    assert_eq!(rows.len(), 1 + 25 * 4);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["format"], "tarantula-workspace-summary/1");
    assert_eq!(s["samples"], 25);
    // Track at theta1 = 90 deg with b2 = 0.47 + 0.48 on leg 1 and 0.71 on the others:
    // dt + (0.95 + 0.71 + ... ) -> largest track = 0.1696 + (0.95 + 0.71 + 0.71 + 0.71) / 2.
    let track = s["track_m"][1].as_f64().unwrap();
    assert!(
        (track - (0.1696 + (0.95 + 0.71 * 3.0) / 2.0)).abs() < 1e-9,
        "{track}"
    );
    // only where leg 1's stroke is the others' (the grid's 0.24 m) are the four wheels at one
    // height on the level pavements: one theta1 of the five per stroke at most
    let fitting = s["drain"]["fitting_samples"].as_u64().unwrap();
    assert!((1..=5).contains(&fitting), "{}", s["drain"]);
}

#[test]
fn bad_tables_name_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str, &str)] = &[
        ("empty.csv", "", "empty input"),
        (
            "missing.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg\n0,0,0\n",
            "leg1.theta4_deg",
        ),
        (
            "dup.csv",
            "leg1.theta1_deg,leg1.theta1_deg\n0,0\n",
            "duplicate column",
        ),
        (
            "text.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n0,abc,0,0\n",
            "line 3, 'leg1.b2_m'",
        ),
        (
            "nan.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\nNaN,0,0,0\n",
            "finite number",
        ),
        (
            "inf.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,inf,0,0\n",
            "finite number",
        ),
        (
            "unit.csv",
            "leg1.theta1_furlong,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n",
            "unknown unit 'furlong'",
        ),
        (
            "wrongunit.csv",
            "leg1.theta1_m,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n",
            "measures length",
        ),
        (
            "ragged.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0\n",
            "line 2",
        ),
        (
            "limits.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n190,0,0,0\n",
            "line 3, 'leg1.theta1_deg': 190 deg is outside the joint limits 0..180 deg",
        ),
    ];
    for (name, text, expected) in cases {
        let input = write(dir.path(), name, text);
        let output = dir.path().join(format!("{name}.out"));
        let err = fails(
            bin()
                .args(["fk", "-m", MODEL, "--legs", "leg1", "-o"])
                .arg(&output)
                .arg(&input),
            1,
        );
        assert!(
            err.contains(expected) && err.contains(name),
            "{name}: {err}"
        );
        assert!(!output.exists(), "{name}: partial output left behind");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        cases.len(),
        "no temporary files left"
    );
    // Out-of-limit rows can be let through.
    let input = write(
        dir.path(),
        "lim.csv",
        "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n190,0,0,0\n",
    );
    let out = bin()
        .args(["fk", "-m", MODEL, "--legs", "leg1", "--limits", "warn"])
        .arg(&input)
        .output()
        .unwrap();
    assert!(out.status.success() && String::from_utf8_lossy(&out.stderr).contains("warning"));
}

#[test]
fn bad_models_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let good: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut m = good.clone();
        f(&mut m);
        m.to_string()
    };
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unknown.json",
            edit(&|m| m["legs"][0]["joints"][0]["colour"] = "red".into()),
            "'legs[0].joints[0].colour': unknown key",
        ),
        (
            "nounit.json",
            edit(&|m| {
                let j = m["legs"][1]["joints"][1].as_object_mut().unwrap();
                let v = j.remove("a_m").unwrap();
                j.insert("a".into(), v);
            }),
            "'legs[1].joints[1].a': no unit",
        ),
        (
            "rot.json",
            edit(&|m| m["legs"][2]["base"]["rotation"][0][0] = 0.5.into()),
            "'legs[2].base.rotation': not a rotation",
        ),
        (
            "limits.json",
            edit(&|m| m["legs"][0]["joints"][0]["min_deg"] = 200.0.into()),
            "limits are reversed",
        ),
        (
            "cons.json",
            edit(&|m| m["constraints"][0]["terms"][0]["joint"] = "leg9.theta1".into()),
            "unknown joint 'leg9.theta1'",
        ),
        (
            "format.json",
            edit(&|m| m["format"] = "something/2".into()),
            "'format'",
        ),
        ("syntax.json", "{\"format\": ".to_string(), "syntax.json"),
    ];
    let input = write(
        dir.path(),
        "j.csv",
        "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n",
    );
    for (name, text, expected) in &cases {
        let model = write(dir.path(), name, text);
        let err = fails(bin().args(["fk", "-m"]).arg(&model).arg(&input), 1);
        assert!(
            err.contains(expected) && err.contains(name),
            "{name}: {err}"
        );
    }
}

#[test]
fn bad_usage_and_names() {
    let err = fails(
        bin()
            .args(["fk", "-m", MODEL, "--legs", "leg7"])
            .write_stdin("x\n1\n"),
        2,
    );
    assert!(
        err.contains("unknown leg 'leg7'") && err.contains("leg1, leg2"),
        "{err}"
    );
    fails(bin().args(["fk", "--bogus"]), 2);
    fails(bin().args(["workspace", "-m", MODEL]), 2);
    fails(bin().args(["quintic", "-j", "a_deg=0:1"]), 2);
    let err = fails(
        bin().args(["quintic", "-j", "a_furlong=0:1", "--duration-s", "1"]),
        2,
    );
    assert!(err.contains("a_furlong"), "{err}");
    fails(
        bin().args(["quintic", "-j", "a_deg=0:x", "--duration-s", "1"]),
        2,
    );
    let err = fails(
        bin().args([
            "workspace",
            "-m",
            MODEL,
            "--legs",
            "leg1",
            "--steps",
            "3",
            "--fix",
            "leg1.nope_deg=0",
        ]),
        2,
    );
    assert!(err.contains("unknown joint"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let via = write(dir.path(), "via.csv", "t_s,q_deg\n0,0\n0,10\n");
    let err = fails(bin().args(["quintic", "--via"]).arg(&via), 1);
    assert!(
        err.contains("line 3") && err.contains("times must increase"),
        "{err}"
    );
}

#[test]
fn closed_pipe_ends_quietly() {
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("tarantula"))
        .args([
            "workspace",
            "-m",
            MODEL,
            "--legs",
            "leg1",
            "--samples",
            "2000000",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{:?}", out.status);
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
