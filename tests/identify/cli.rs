//! Command tests of `synth`, `fit-joint` (among them `--joint-column`) and `extract-dh`.

use crate::support::{bin, runs};
use predicates::prelude::*;
use std::path::{Path, PathBuf};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
const JOINTS: [&str; 4] = ["theta1", "b2", "theta3", "theta4"];

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Synthesizes the sweeps of a leg, fits every axis and identifies the leg; returns the leg file.
fn identify_leg(dir: &Path, leg: &str, sigma: &str, seed: &str) -> PathBuf {
    identify_leg_with(dir, leg, sigma, seed, &[])
}

/// `fit-joint` on every sweep of `leg` in `dir`; the axis files.
fn fit_sweeps(dir: &Path, leg: &str) -> Vec<PathBuf> {
    JOINTS
        .iter()
        .map(|j| {
            let out = dir.join(format!("{leg}.{j}.json"));
            bin()
                .arg("fit-joint")
                .arg(dir.join(format!("{leg}.{j}.csv")))
                .arg("-o")
                .arg(&out)
                .assert()
                .success();
            out
        })
        .collect()
}

/// `extract-dh` on the leg-1 axis files in `dir` with its tool and home tables, `--nominal`,
/// `--wheel-diff`, `extra` options and, with `refine`, `--refine` on its sweep tables; the
/// leg document.
fn extract_with_nominal(
    dir: &Path,
    nominal: &str,
    extra: &[&str],
    refine: bool,
) -> serde_json::Value {
    let file = |j: &str, ext: &str| dir.join(format!("leg1.{j}.{ext}"));
    let out = dir.join("leg.json");
    let mut cmd = bin();
    cmd.arg("extract-dh")
        .args(JOINTS.map(|j| file(j, "json")))
        .arg("--tool")
        .arg(file("tool", "csv"))
        .arg("--home")
        .arg(file("home", "csv"))
        .args(["--nominal", nominal])
        .args(extra)
        .arg("--wheel-diff")
        .arg(dir.join("wd.csv"))
        .arg("-o")
        .arg(&out);
    if refine {
        cmd.arg("--refine").args(JOINTS.map(|j| file(j, "csv")));
    }
    cmd.assert().success();
    json(&out)
}

/// [`identify_leg`] with more `synth` options.
fn identify_leg_with(dir: &Path, leg: &str, sigma: &str, seed: &str, synth: &[&str]) -> PathBuf {
    bin()
        .args([
            "synth",
            "--model",
            MODEL,
            "--leg",
            leg,
            "--sigma-m",
            sigma,
            "--seed",
            seed,
        ])
        .args(synth)
        .arg("--out-dir")
        .arg(dir)
        .assert()
        .success();
    let axes = fit_sweeps(dir, leg);
    let out = dir.join(format!("{leg}.json"));
    bin()
        .arg("extract-dh")
        .args(&axes)
        .arg("--tool")
        .arg(dir.join(format!("{leg}.tool.csv")))
        .arg("--home")
        .arg(dir.join(format!("{leg}.home.csv")))
        .args(["--name", leg, "--nominal", MODEL, "-o"])
        .arg(&out)
        .assert()
        .success();
    out
}

#[test]
fn noise_free_pipeline_recovers_the_nominal_leg_and_fk_runs_on_it() {
    let dir = tempfile::tempdir().unwrap();
    let leg = identify_leg(dir.path(), "leg2", "0", "1");
    let doc = json(&leg);
    assert_eq!(doc["format"], "tarantula-leg/1");
    for d in doc["report"]["nominal"]["joints"].as_array().unwrap() {
        for k in ["da_m", "db_m"] {
            assert!(d[k].as_f64().unwrap().abs() < 1e-9, "{d}");
        }
        for k in ["dalpha_deg", "dtheta_deg"] {
            assert!(d[k].as_f64().unwrap().abs() < 1e-7, "{d}");
        }
    }
    // fk on the identified leg equals fk on the nominal leg 2 in its leg frame.
    let q = "theta1_deg,b2_m,theta3_deg,theta4_deg\n-40,0.3,40,25\n";
    let out = bin()
        .args(["fk", "--frame", "leg", "--model"])
        .arg(&leg)
        .write_stdin(q)
        .assert()
        .success();
    let got = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let q2 = "leg2.theta1_deg,leg2.b2_m,leg2.theta3_deg,leg2.theta4_deg\n-40,0.3,40,25\n";
    let out = bin()
        .args(["fk", "--frame", "leg", "--legs", "leg2", "--model", MODEL])
        .write_stdin(q2)
        .assert()
        .success();
    let want = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let row = |s: &str| -> Vec<f64> {
        s.lines()
            .nth(1)
            .unwrap()
            .split(',')
            .take(3)
            .map(|x| x.parse().unwrap())
            .collect()
    };
    for (a, b) in row(&got).iter().zip(row(&want)) {
        assert!((a - b).abs() < 1e-9, "{got} vs {want}");
    }
}

#[test]
fn model_mode_assembles_four_legs_and_writes_the_wheel_difference_table() {
    let dir = tempfile::tempdir().unwrap();
    let legs: Vec<PathBuf> = ["leg1", "leg2", "leg3", "leg4"]
        .iter()
        .enumerate()
        .map(|(i, l)| identify_leg(dir.path(), l, "0.0005", &(i + 10).to_string()))
        .collect();
    let model = dir.path().join("model.json");
    let diff = dir.path().join("diff.csv");
    let report = dir.path().join("report.json");
    bin()
        .args(["extract-dh", "--model"])
        .args(&legs)
        .args(["--nominal", MODEL, "--wheel-diff"])
        .arg(&diff)
        .arg("--report")
        .arg(&report)
        .arg("-o")
        .arg(&model)
        .assert()
        .success();
    let m = json(&model);
    assert_eq!(m["format"], "tarantula-model/1");
    let lt = m["trunk"]["length_m"].as_f64().unwrap();
    let dt = m["trunk"]["breadth_m"].as_f64().unwrap();
    assert!(
        (lt - 0.2855).abs() < 3e-3 && (dt - 0.1696).abs() < 3e-3,
        "{lt} {dt}"
    );
    assert_eq!(m["constraints"].as_array().unwrap().len(), 7);
    let r = json(&report);
    let rms = r["wheel_difference"]["rms_m"].as_f64().unwrap();
    assert!(rms > 0.0 && rms < 0.02, "{rms}");
    let text = std::fs::read_to_string(&diff).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with(
            "t_s,leg1.nominal.x_m,leg1.nominal.y_m,leg1.nominal.z_m,leg1.identified.x_m"
        )
    );
    assert!(header.contains("leg4.dx_m,leg4.dy_m,leg4.dz_m,leg4.d_m"));
    assert_eq!(text.lines().count(), 102);
    // The identified model runs through fk with the constraints.
    bin()
        .args(["fk", "--constrained", "--model"])
        .arg(&model)
        .write_stdin("leg1.theta1_deg,leg1.b2_m,leg2.b2_m,leg3.b2_m,leg4.b2_m,leg1.theta4_deg,leg2.theta4_deg,leg3.theta4_deg,leg4.theta4_deg\n30,0.1,0.1,0.1,0.1,0,0,0,0\n")
        .assert()
        .success();
}

#[test]
fn trunk_of_the_paper() {
    let dir = tempfile::tempdir().unwrap();
    let pts = dir.path().join("j.csv");
    std::fs::write(
        &pts,
        "x_m,y_m,z_m\n-0.7038,-1.8386,0.1208\n-0.8728,-1.8400,0.1219\n-0.8693,-2.1265,0.1205\n-0.6994,-2.1242,0.1205\n",
    )
    .unwrap();
    let out = bin()
        .args(["extract-dh", "--trunk"])
        .arg(&pts)
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["format"], "tarantula-trunk/1");
    assert!((v["length_m"].as_f64().unwrap() - 0.28608).abs() < 5e-6);
    assert!((v["breadth_m"].as_f64().unwrap() - 0.16946).abs() < 5e-6);
    std::fs::write(&pts, "x_m,y_m,z_m\n0,0,0\n1,0,0\n").unwrap();
    bin()
        .args(["extract-dh", "--trunk"])
        .arg(&pts)
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("4 proximal joint centres")
                .and(predicate::str::contains("found 2")),
        );
}

fn arc_csv(n: usize, span_deg: f64, unit_mm: bool) -> String {
    let mut s = String::from(if unit_mm {
        "t_s,x_mm,y_mm,z_mm\n"
    } else {
        "x_m,y_m,z_m\n"
    });
    for i in 0..n {
        let a = (span_deg * i as f64 / (n - 1) as f64).to_radians();
        let (x, y) = (0.2 * a.cos() + 0.1, 0.2 * a.sin() - 0.3);
        if unit_mm {
            s += &format!("{i},{},{},500\n", x * 1e3, y * 1e3);
        } else {
            s += &format!("{x},{y},0.5\n");
        }
    }
    s
}

#[test]
fn fit_joint_reads_mm_explains_the_kind_and_signs_by_the_right_hand_rule() {
    let out = bin()
        .arg("fit-joint")
        .write_stdin(arc_csv(20, 120.0, true))
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["format"], "tarantula-joint-axis/1");
    assert_eq!(v["kind"], "revolute");
    assert!(
        v["kind_reason"]
            .as_str()
            .unwrap()
            .contains("curvature is significant")
    );
    let d: Vec<f64> = serde_json::from_value(v["direction"].clone()).unwrap();
    assert!((d[2] - 1.0).abs() < 1e-12, "{d:?}");
    let p: Vec<f64> = serde_json::from_value(v["point_m"].clone()).unwrap();
    assert!((p[0] - 0.1).abs() < 1e-9 && (p[1] + 0.3).abs() < 1e-9 && (p[2] - 0.5).abs() < 1e-9);
    assert!((v["radius_m"].as_f64().unwrap() - 0.2).abs() < 1e-9);
    assert!((v["arc_span_deg"].as_f64().unwrap() - 120.0).abs() < 1e-6);
    assert!(v["sign_from"].as_str().unwrap().contains("t_s"));
}

#[test]
fn fit_joint_robust_lists_rejected_lines() {
    let mut text = arc_csv(30, 90.0, false);
    text += "0.9,0.9,0.9\n";
    let out = bin()
        .args(["fit-joint", "--robust", "--kind", "revolute", "-q"])
        .write_stdin(text)
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["rejected_lines"], serde_json::json!([32]));
    assert_eq!(v["n_used"], 30);
}

#[test]
fn fit_joint_bad_inputs() {
    let cases: [(&str, &[&str], &str); 6] = [
        ("x_m,y_m\n1,2\n", &[], "'z_m'"),
        ("x_m,y_m,z_m\n1,2,3\n1,2,4\n", &[], "found 2"),
        (
            "x_m,y_m,z_m\n0,0,0\n1,0,0\n2,0,0\n3,0,0\n",
            &["--kind", "revolute"],
            "collinear",
        ),
        // (rows that repeat each other are refused first, unless allowed)
        (
            "x_m,y_m,z_m\n1,1,1\n1,1,1\n1,1,1\n",
            &["--allow-duplicates"],
            "coincide",
        ),
        ("x_m,y_m,z_m\n1,2,3\n1,NaN,3\n", &[], "line 3, 'y_m'"),
        ("x_furlong,y_m,z_m\n1,2,3\n", &[], "unknown unit 'furlong'"),
    ];
    for (input, flags, message) in cases {
        bin()
            .arg("fit-joint")
            .args(flags)
            .write_stdin(input)
            .assert()
            .code(1)
            .stderr(
                predicate::str::starts_with("tarantula: ").and(predicate::str::contains(message)),
            );
    }
    bin()
        .args(["fit-joint", "--kind", "spiral"])
        .write_stdin("x_m,y_m,z_m\n")
        .assert()
        .code(2);
}

#[test]
fn extract_dh_bad_inputs_leave_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let axis = dir.path().join("a.json");
    let out = dir.path().join("leg.json");
    let good = serde_json::json!({
        "format": "tarantula-joint-axis/1", "kind": "revolute", "direction": [0, 0, 1],
        "point_m": [0, 0, 0], "direction_sigma_deg": 0.1, "position_sigma_m": 0.001
    });
    let cases = [
        (
            serde_json::json!({"format": "something/1"}),
            "expected \"tarantula-joint-axis/1\"",
        ),
        (
            {
                let mut v = good.clone();
                v["colour"] = "red".into();
                v
            },
            "'colour': unknown key",
        ),
        (
            {
                let mut v = good.clone();
                v["direction"] = serde_json::json!([0, 0, 2]);
                v
            },
            "unit vector",
        ),
        (
            {
                let mut v = good.clone();
                v.as_object_mut().unwrap().remove("point_m");
                v
            },
            "'point_m'",
        ),
    ];
    for (doc, message) in cases {
        std::fs::write(&axis, doc.to_string()).unwrap();
        bin()
            .arg("extract-dh")
            .arg(&axis)
            .arg("-o")
            .arg(&out)
            .assert()
            .code(1)
            .stderr(predicate::str::contains("a.json").and(predicate::str::contains(message)));
        assert!(!out.exists());
    }
    // A home table whose unit does not match the joint kind.
    std::fs::write(&axis, good.to_string()).unwrap();
    let home = dir.path().join("home.csv");
    std::fs::write(&home, "q1_m\n0\n").unwrap();
    bin()
        .arg("extract-dh")
        .arg(&axis)
        .arg("--home")
        .arg(&home)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("'q1_m'").and(predicate::str::contains("angle")));
    bin().arg("extract-dh").assert().code(2);
    bin()
        .args(["extract-dh", "--model"])
        .arg(&axis)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("four leg documents"));
}

#[test]
fn synth_bad_usage() {
    let dir = tempfile::tempdir().unwrap();
    bin()
        .args(["synth", "--model", MODEL, "--leg", "leg9", "--out-dir"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("unknown leg 'leg9'"));
    bin()
        .args(["synth", "--model", MODEL, "--home", "0,0,0", "--out-dir"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("3 values"));
    bin()
        .args([
            "synth",
            "--model",
            MODEL,
            "--home",
            "-10,0,0,0",
            "--out-dir",
        ])
        .arg(dir.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("outside its limits"));
}

#[test]
fn robust_fit_rejects_the_simulated_outliers() {
    let dir = tempfile::tempdir().unwrap();
    bin()
        .args([
            "synth",
            "--model",
            MODEL,
            "--leg",
            "leg3",
            "--sigma-m",
            "0.001",
        ])
        .args([
            "--outliers",
            "0.1",
            "--points",
            "80",
            "--seed",
            "4",
            "--out-dir",
        ])
        .arg(dir.path())
        .assert()
        .success();
    for j in JOINTS {
        let csv = dir.path().join(format!("leg3.{j}.csv"));
        let text = std::fs::read_to_string(&csv).unwrap();
        let outliers: Vec<u64> = text
            .lines()
            .enumerate()
            .filter(|(_, l)| l.ends_with(",1"))
            .map(|(i, _)| i as u64 + 1)
            .collect();
        assert!(!outliers.is_empty());
        let out = bin()
            .args(["fit-joint", "--robust", "-q"])
            .arg(&csv)
            .assert()
            .success();
        let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
        let rejected: Vec<u64> = serde_json::from_value(v["rejected_lines"].clone()).unwrap();
        assert_eq!(rejected, outliers, "{j}");
    }
}

#[test]
fn base_frame_and_trunk_from_axis_files() {
    let dir = tempfile::tempdir().unwrap();
    let leg = identify_leg(dir.path(), "leg1", "0", "2");
    let plain = json(&leg);
    let base = dir.path().join("base.json");
    std::fs::write(
        &base,
        r#"{"translation_m": [0, 0, 0.1], "rpy_deg": [0, 0, 90]}"#,
    )
    .unwrap();
    let axes: Vec<PathBuf> = JOINTS
        .iter()
        .map(|j| dir.path().join(format!("leg1.{j}.json")))
        .collect();
    let out = bin()
        .arg("extract-dh")
        .args(&axes)
        .arg("--tool")
        .arg(dir.path().join("leg1.tool.csv"))
        .arg("--home")
        .arg(dir.path().join("leg1.home.csv"))
        .args(["--name", "leg1", "--nominal", MODEL, "--base"])
        .arg(&base)
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let p: Vec<f64> = serde_json::from_value(plain["base"]["translation_m"].clone()).unwrap();
    let q: Vec<f64> = serde_json::from_value(v["base"]["translation_m"].clone()).unwrap();
    // Rotated by -90 deg about z and lowered by 0.1 m into the given frame.
    for (a, b) in [(q[0], p[1]), (q[1], -p[0]), (q[2], p[2] - 0.1)] {
        assert!((a - b).abs() < 1e-12, "{q:?} from {p:?}");
    }
    assert_eq!(v["joints"], plain["joints"]);
    // Trunk from the first-joint axis files of the four legs of the nominal model.
    let mut firsts = vec![dir.path().join("leg1.theta1.json")];
    for l in ["leg2", "leg3", "leg4"] {
        identify_leg(dir.path(), l, "0", "2");
        firsts.push(dir.path().join(format!("{l}.theta1.json")));
    }
    let out = bin()
        .args(["extract-dh", "--trunk"])
        .args(&firsts)
        .assert()
        .success();
    let t: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert!(
        (t["length_m"].as_f64().unwrap() - 0.2855).abs() < 1e-9,
        "{t}"
    );
    assert!(
        (t["breadth_m"].as_f64().unwrap() - 0.1696).abs() < 1e-9,
        "{t}"
    );
}

/// Runs `tarantula args` on `stdin`, expects exit `code` and a message containing every `parts`.
fn fails(args: &[&str], stdin: &str, code: i32, parts: &[&str]) {
    let out = bin().args(args).write_stdin(stdin).assert().code(code);
    let err = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    for p in parts {
        assert!(err.contains(p), "{args:?}: '{p}' not in {err}");
    }
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn no_silent_fallbacks_in_fit_joint() {
    let arc = arc_csv(20, 120.0, true);
    fails(
        &["fit-joint", "--joint-column", "nosuch"],
        &arc,
        1,
        &["'nosuch'", "no joint column"],
    );
    let no_unit = arc.replacen("t_s", "q", 1);
    fails(&["fit-joint"], &no_unit, 1, &["'q'", "no unit"]);
    fails(
        &["fit-joint", "--kind", "prismatic"],
        &arc.replacen("t_s", "q_deg", 1),
        1,
        &["conflicts with the joint column 'q_deg'"],
    );
    // All-equal times cannot order the points: the sign says it came from the point order.
    let mut flat = String::from("t_s,x_m,y_m,z_m\n");
    for line in arc_csv(20, 120.0, false).lines().skip(1) {
        flat += &format!("5,{line}\n");
    }
    let out = bin().arg("fit-joint").write_stdin(flat).assert().success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let sign = v["sign_from"].as_str().unwrap();
    assert!(
        sign.starts_with("point order (the joint values are all equal)"),
        "{sign}"
    );
    // An output into a missing folder names the folder, not a temporary file.
    fails(
        &["fit-joint", "-o", "no/such/folder/axis.json"],
        &arc,
        1,
        &["the folder 'no/such/folder' does not exist"],
    );
}

#[test]
fn synth_and_extract_dh_refuse_what_they_cannot_honour() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    fn synth<'a>(d: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        let mut a = vec!["synth", "--model", MODEL, "--out-dir", d];
        a.extend_from_slice(extra);
        a
    }
    // A marker on the last (steering) axis does not move while that joint turns.
    fails(
        &synth(d, &["--marker-m", "0,0,0.3"]),
        "",
        1,
        &["does not move while joint 'theta4'", "on the joint's axis"],
    );
    fails(
        &synth(d, &["--points", "1000000000000"]),
        "",
        2,
        &["--points"],
    );
    fails(
        &synth(d, &["--tool-samples", "0"]),
        "",
        2,
        &["--tool-samples"],
    );
    fails(
        &synth(d, &["--sigma-m", "nan"]),
        "",
        2,
        &["--sigma-m", "finite"],
    );
    fails(
        &synth(d, &["--home", "-10,0,0,0"]),
        "",
        1,
        &["home value -10 deg", "limits 0..180 deg"],
    );
    // extract-dh: a home table of two rows, a negative uncertainty named by its key.
    let axis = dir.path().join("a.json");
    let mut doc = serde_json::json!({
        "format": "tarantula-joint-axis/1", "kind": "revolute", "direction": [0, 0, 1],
        "point_m": [0, 0, 0], "direction_sigma_deg": 0.1, "position_sigma_m": 0.001
    });
    std::fs::write(&axis, doc.to_string()).unwrap();
    let home = dir.path().join("home.csv");
    std::fs::write(&home, "q1_deg\n0\n10\n").unwrap();
    let (a, h) = (axis.to_str().unwrap(), home.to_str().unwrap());
    fails(
        &["extract-dh", a, "--home", h],
        "",
        1,
        &["line 3", "one row"],
    );
    doc["position_sigma_m"] = (-0.001).into();
    std::fs::write(&axis, doc.to_string()).unwrap();
    fails(
        &["extract-dh", a],
        "",
        1,
        &["'position_sigma_m'", "negative"],
    );
}

#[test]
fn the_readme_pipeline_holds_at_camera_noise_with_default_options() {
    // Noise 0.1 to 5 mm (the fixed singular-value ratio failed theta4 at 3 mm in every seed).
    let dir = tempfile::tempdir().unwrap();
    for sigma in ["0.0001", "0.001", "0.003", "0.005"] {
        for seed in ["1", "2", "3"] {
            let leg = identify_leg(dir.path(), "leg1", sigma, seed);
            assert_eq!(json(&leg)["format"], "tarantula-leg/1");
            // The same from pose tables (orientations with 0.05 deg noise).
            let leg = identify_leg_with(dir.path(), "leg1", sigma, seed, &["--sigma-deg", "0.05"]);
            let doc = json(&leg);
            assert_eq!(doc["format"], "tarantula-leg/1");
            let axis = json(&dir.path().join("leg1.theta4.json"));
            let r = axis["orientation_noise_sigma_deg"].as_f64().unwrap();
            assert!((r - 0.05).abs() < 0.02, "{r}");
        }
    }
}

#[test]
fn extract_dh_refine_brings_the_wheels_closer_to_the_as_built_robot() {
    // Sweeps of the as-built robot (Table 4); --nominal is that robot, so the wheel
    // difference is the identification's error along the limit sweep.
    let as_built = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/tarantula-identified.json"
    );
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The points are in the trunk frame: --base identity compares the wheels there, whatever
    // frame 0 each leg chose.
    let base = d.join("base.json");
    std::fs::write(
        &base,
        r#"{"translation_m": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}"#,
    )
    .unwrap();
    // At 3 mm from points, and at 0.1 mm with 0.05 deg orientations.
    let (mut geometric, mut refined) = (0.0, 0.0);
    let cases = [
        ("1", "0.003", None),
        ("2", "0.003", None),
        ("3", "0.0001", Some("0.05")),
        ("4", "0.0001", Some("0.05")),
    ];
    for (seed, sigma, poses) in cases {
        let poses: Vec<&str> = poses.map_or(vec![], |p| vec!["--sigma-deg", p]);
        bin()
            .args([
                "synth",
                "--model",
                as_built,
                "--sigma-m",
                sigma,
                "--seed",
                seed,
            ])
            .args(&poses)
            .arg("--out-dir")
            .arg(d)
            .assert()
            .success();
        fit_sweeps(d, "leg1");
        let extra = ["--base", base.to_str().unwrap()];
        let run = |refine: bool| extract_with_nominal(d, as_built, &extra, refine);
        let g = run(false);
        let r = run(true);
        let wheel =
            |v: &serde_json::Value| v["report"]["wheel_difference"]["rms_m"].as_f64().unwrap();
        let ratio = wheel(&r) / wheel(&g);
        assert!(ratio <= 1.0, "seed {seed}: refined / geometric {ratio}");
        geometric += wheel(&g).powi(2);
        refined += wheel(&r).powi(2);
        let report = &r["report"]["refinement"];
        let noise = report["noise_sigma_m"].as_f64().unwrap();
        let sigma: f64 = sigma.parse().unwrap();
        assert!((noise - sigma).abs() < 0.2 * sigma, "{noise}");
        assert_eq!(report["sweep_rms_m"].as_array().unwrap().len(), 4);
        assert!(!report["unidentifiable"].as_array().unwrap().is_empty());
    }
    assert!(refined <= 0.49 * geometric, "{refined} vs {geometric}");
    // One sweep table per axis; the joint values are needed.
    let axes: Vec<PathBuf> = JOINTS
        .iter()
        .map(|j| d.join(format!("leg1.{j}.json")))
        .collect();
    bin()
        .arg("extract-dh")
        .args(&axes)
        .arg("--refine")
        .arg(d.join("leg1.theta1.csv"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("one sweep table per axis"));
    let tool = d.join("leg1.tool.csv");
    bin()
        .arg("extract-dh")
        .args(&axes)
        .arg("--refine")
        .args([&tool, &tool, &tool, &tool])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("needs the joint values"));
}

#[test]
fn home_is_a_list_or_a_table_in_synth_and_extract_dh() {
    let root = tempfile::tempdir().unwrap();
    let run_synth = |name: &str, home: &str| -> PathBuf {
        let d = root.path().join(name);
        bin()
            .args([
                "synth",
                "--model",
                MODEL,
                "--sigma-m",
                "0.001",
                "--seed",
                "4",
            ])
            .args(["--home", home, "--out-dir"])
            .arg(&d)
            .assert()
            .success();
        d
    };
    let numbers = |p: PathBuf| -> Vec<f64> {
        let text = std::fs::read_to_string(p).unwrap();
        text.lines()
            .skip(1)
            .flat_map(|l| {
                l.split(',')
                    .map(|x| x.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let close = |a: &[f64], b: &[f64]| {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + x.abs()))
    };
    // A list in deg and m, the table synth wrote for it, and a table in other units.
    let list = run_synth("list", "30,0.25,-20,90");
    let table = run_synth("table", list.join("leg1.home.csv").to_str().unwrap());
    let other = root.path().join("other.csv");
    std::fs::write(
        &other,
        format!(
            "theta1_rad,b2_mm,theta3_deg,theta4_rad\n{},250,-20,{}\n",
            30f64.to_radians(),
            90f64.to_radians()
        ),
    )
    .unwrap();
    let units = run_synth("units", other.to_str().unwrap());
    let want = numbers(list.join("leg1.home.csv"));
    assert!(close(&want, &[30.0, 0.25, -20.0, 90.0]), "{want:?}");
    for d in [&table, &units] {
        assert!(close(&numbers(d.join("leg1.home.csv")), &want));
        for j in JOINTS {
            let f = format!("leg1.{j}.csv");
            assert!(close(&numbers(d.join(&f)), &numbers(list.join(&f))), "{f}");
        }
    }
    // extract-dh gives the same leg from the list (with --names) as from the table.
    let axes = fit_sweeps(&list, "leg1");
    let extract = |home: &str, extra: &[&str]| -> serde_json::Value {
        let out = bin()
            .arg("extract-dh")
            .args(&axes)
            .arg("--tool")
            .arg(list.join("leg1.tool.csv"))
            .args(["--home", home])
            .args(extra)
            .assert()
            .success();
        serde_json::from_slice(&out.get_output().stdout).unwrap()
    };
    let from_table = extract(list.join("leg1.home.csv").to_str().unwrap(), &[]);
    let from_list = extract("30,0.25,-20,90", &["--names", "theta1,b2,theta3,theta4"]);
    assert_eq!(from_table["joints"], from_list["joints"]);
    let theta3 = &from_table["joints"][2];
    assert_eq!(theta3["name"], "theta3");
    // Mistakes name the option or the column.
    let a: Vec<&str> = axes.iter().map(|p| p.to_str().unwrap()).collect();
    let mut args = vec!["extract-dh"];
    args.extend(&a);
    let with = |extra: &[&'static str]| {
        let mut v = args.clone();
        v.extend_from_slice(extra);
        v
    };
    fails(
        &with(&["--home", "0,0"]),
        "",
        2,
        &["--home gives 2 values for 4 joints"],
    );
    fails(
        &with(&["--home", "nosuch.csv"]),
        "",
        2,
        &["--home", "'nosuch.csv' is neither"],
    );
    fails(
        &with(&["--home", "-"]),
        "theta1_deg,b2_deg,theta3_deg,theta4_deg\n0,0,0,0\n",
        1,
        &["'b2_deg'", "length"],
    );
    let renamed = root.path().join("renamed.csv");
    std::fs::write(
        &renamed,
        "theta1_deg,stroke_m,theta3_deg,theta4_deg\n0,0.1,0,0\n",
    )
    .unwrap();
    let d = root.path().join("bad");
    fails(
        &[
            "synth",
            "--model",
            MODEL,
            "--home",
            renamed.to_str().unwrap(),
            "--out-dir",
            d.to_str().unwrap(),
        ],
        "",
        1,
        &[
            "'stroke' is no joint of leg 'leg1'",
            "its joints: theta1, b2",
        ],
    );
}

#[test]
fn extract_dh_refine_finishes_on_the_sweeps_whose_mean_marker_turn_never_settled() {
    // These sweeps (1 mm, 0.05 deg, seed 2) once kept the refinement's start, an iterative
    // projection of the summed marker rotations, running forever.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let extra = ["--sigma-deg", "0.05"];
    identify_leg_with(d, "leg1", "0.001", "2", &extra);
    let rms = |refine: bool| {
        let v = extract_with_nominal(d, MODEL, &["--name", "leg1"], refine);
        v["report"]["wheel_difference"]["rms_m"].as_f64().unwrap()
    };
    let (geometric, refined) = (rms(false), rms(true));
    assert!(refined < geometric, "{refined} vs {geometric}");
}

#[test]
fn joint_column_chooses_the_values_that_sign_the_axis() {
    // a quarter arc counter-clockwise about +z, in increasing `a_deg`; `q_deg` decreases along it
    let mut text = String::from("q_deg,a_deg,x_m,y_m,z_m\n");
    for i in 0..20 {
        let a = 90.0 * i as f64 / 19.0;
        let (s, c) = a.to_radians().sin_cos();
        text += &format!(
            "{},{a},{},{},0.3\n",
            100.0 - a,
            0.1 + 0.2 * c,
            -0.2 + 0.2 * s
        );
    }
    let direction = |extra: &[&str]| -> Vec<f64> {
        let out = runs(bin().arg("fit-joint").args(extra).write_stdin(text.clone()));
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        serde_json::from_value(v["direction"].clone()).unwrap()
    };
    // right-hand rule about the increasing joint value
    let by_a = direction(&["--joint-column", "a"]);
    assert!((by_a[2] - 1.0).abs() < 1e-12, "{by_a:?}");
    let by_q = direction(&[]);
    assert!((by_q[2] + 1.0).abs() < 1e-12, "{by_q:?}");
}
