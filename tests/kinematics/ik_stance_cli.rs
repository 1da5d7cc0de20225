//! Command tests of `ik`, `stance` and `plot stance`. `fk | ik` reproduces the joint values of
//! a long trajectory across several blocks (the answer of each row starts the next); targets
//! out of reach get their status; a stance's JSON and joint row agree with `fk`, profiles come
//! in any unit, the reconfiguration starts and ends where it should; bad input gets one
//! message naming the place (exit 1) or is a usage error (exit 2).

use crate::support::bin;
use crate::support::svg::{Axes, png_has, svg_of};
use serde_json::Value;
use std::path::{Path, PathBuf};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The nominal model with the steering joints allowed two turns either way, so that only
/// continuity along the rows tells which turn a heading is on.
fn multi_turn_model(dir: &Path) -> PathBuf {
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    for leg in m["legs"].as_array_mut().unwrap() {
        let j = &mut leg["joints"][3];
        j["min_deg"] = (-720.0).into();
        j["max_deg"] = 720.0.into();
    }
    write(dir, "model.json", &m.to_string())
}

fn column(header: &[&str], name: &str) -> usize {
    header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no {name} in {header:?}"))
}

#[test]
fn fk_then_ik_gives_back_a_long_trajectory_across_blocks() {
    let dir = tempfile::tempdir().unwrap();
    let model = multi_turn_model(dir.path());
    // 80,000 rows: three blocks of the stream; the steering turns from -50 to 650 deg
    let rows = 80_000;
    let mut joints = String::from(
        "t_s,leg1.theta1_deg,leg1.b2_m,leg1.theta4_deg,leg2.b2_m,leg2.theta4_deg,leg3.b2_m,leg3.theta4_deg,leg4.b2_m,leg4.theta4_deg\n",
    );
    for i in 0..rows {
        let s = i as f64 / (rows - 1) as f64;
        let t4 = -50.0 + 700.0 * s;
        joints.push_str(&format!(
            "{i},{},{},{t4},{},{t4},{},{t4},{},{t4}\n",
            10.0 + 50.0 * s,
            0.1 + 0.3 * s,
            0.4 - 0.3 * s,
            0.2,
            0.05 + 0.4 * s
        ));
    }
    let joints_file = write(dir.path(), "joints.csv", &joints);
    let poses = bin()
        .args(["fk", "--constrained", "--psi-deg", "-5", "-m"])
        .arg(&model)
        .arg(&joints_file)
        .output()
        .unwrap();
    assert!(
        poses.status.success(),
        "{}",
        String::from_utf8_lossy(&poses.stderr)
    );
    let poses_file = dir.path().join("poses.csv");
    std::fs::write(&poses_file, &poses.stdout).unwrap();
    for seed in [&["--seed", "leg1.theta4_deg=-50"][..], &[]] {
        let out = bin()
            .args(["ik", "--psi-deg", "-5", "-m"])
            .arg(&model)
            .arg(&poses_file)
            .args(seed)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let given: Vec<&str> = joints.lines().next().unwrap().split(',').collect();
        let mut n = 0;
        for (line, input) in lines.zip(joints.lines().skip(1)) {
            let got: Vec<f64> = line
                .split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect();
            let want: Vec<f64> = input.split(',').map(|v| v.parse().unwrap()).collect();
            for (k, name) in given.iter().enumerate().skip(1) {
                let v = got[column(&header, name)];
                let w = want[k];
                assert!((v - w).abs() <= 1e-9, "line {}: {name} {v} != {w}", n + 2);
            }
            for leg in ["leg1", "leg2", "leg3", "leg4"] {
                let s = line
                    .split(',')
                    .nth(column(&header, &format!("{leg}.status")))
                    .unwrap();
                assert_eq!(s, "ok", "line {}", n + 2);
                assert!(got[column(&header, &format!("{leg}.error_m"))] <= 1e-9);
            }
            n += 1;
        }
        assert_eq!(n, rows);
    }
}

#[test]
fn out_of_reach_rows_carry_their_status_and_distance() {
    let dir = tempfile::tempdir().unwrap();
    // reachable; 3 m below the hip (1.915 m short); mirrored across the hip (theta1 < 0)
    let input = write(
        dir.path(),
        "p.csv",
        "t_s,leg1.x_mm,leg1.y_mm,leg1.z_mm\n0,-84.8,142.75,-605\n1,-84.8,142.75,-3000\n2,250.2,142.75,-715.2370205355735\n",
    );
    let out = bin()
        .args(["ik", "-m", MODEL, "--legs", "leg1"])
        .arg(&input)
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("2 of 3 leg targets were not reached") && err.contains("line 3"),
        "{err}"
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows[0],
        [
            "t_s",
            "leg1.theta1_deg",
            "leg1.b2_m",
            "leg1.theta3_deg",
            "leg1.theta4_deg",
            "leg1.status",
            "leg1.error_m"
        ]
    );
    assert_eq!(rows[1][5], "ok");
    assert_eq!(rows[2][5], "unreachable");
    assert!((rows[2][6].parse::<f64>().unwrap() - 1.915).abs() < 1e-6);
    assert_eq!(rows[3][5], "limit");
    assert!((rows[3][6].parse::<f64>().unwrap() - 0.335).abs() < 1e-6);
}

#[test]
fn bad_input_gets_one_message_naming_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str)] = &[
        (
            "t_s,leg1.x_m,leg1.y_m\n0,0,0\n",
            "'leg1.z_m': missing column",
        ),
        (
            "leg1.x_m,leg1.y_m,leg1.z_m\n0,zero,0\n",
            "line 2, 'leg1.y_m': expected a finite number",
        ),
        (
            "leg1.x_m,leg1.y_m,leg1.z_m,leg1.qw,leg1.qx,leg1.qy,leg1.qz\n0,0,-0.6,1,1,0,0\n",
            "line 2, 'leg1.qw': quaternion norm",
        ),
        (
            "leg1.x_m,leg1.y_m,leg1.z_m,leg1.qw,leg1.qx\n0,0,-0.6,1,0\n",
            "an orientation needs all four columns",
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let input = write(dir.path(), &format!("bad{i}.csv"), text);
        let out = bin()
            .args(["ik", "-m", MODEL, "--legs", "leg1"])
            .arg(&input)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(expected), "{err}");
    }
    let out = bin()
        .args(["ik", "-m", MODEL, "--seed", "leg9.theta4_deg=0"])
        .arg(write(dir.path(), "ok.csv", "leg1.x_m,leg1.y_m,leg1.z_m\n"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// Distance of a point from a polyline.
fn off_profile(points: &[(f64, f64)], x: f64, z: f64) -> f64 {
    points
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (dx, dz) = (b.0 - a.0, b.1 - a.1);
            let t = (((x - a.0) * dx + (z - a.1) * dz) / (dx * dx + dz * dz)).clamp(0.0, 1.0);
            (a.0 + t * dx - x).hypot(a.1 + t * dz - z)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_stance_row_puts_every_wheel_on_the_profile_by_fk() {
    let dir = tempfile::tempdir().unwrap();
    let profile = write(
        dir.path(),
        "steps.csv",
        "y_mm,z_mm\n-1000,0\n-300,0\n-300,120\n300,120\n300,-50\n1000,-50\n",
    );
    let row = dir.path().join("row.csv");
    let json = dir.path().join("stance.json");
    let traj = dir.path().join("traj.csv");
    for (args, points) in [
        (vec!["--drain-m", "1.5,0.4,0.8", "--psi-deg", "10"], None),
        (
            vec![
                "--profile",
                profile.to_str().unwrap(),
                "--objective",
                "margin",
            ],
            Some(vec![
                (-1.0, 0.0),
                (-0.3, 0.0),
                (-0.3, 0.12),
                (0.3, 0.12),
                (0.3, -0.05),
                (1.0, -0.05),
            ]),
        ),
    ] {
        let out = bin()
            .args(["stance", "-m", MODEL])
            .args(&args)
            .arg("--row")
            .arg(&row)
            .arg("-o")
            .arg(&json)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(doc["format"], "tarantula-stance/1");
        let points: Vec<(f64, f64)> = points.unwrap_or_else(|| {
            doc["profile"]["points_m"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
                .collect()
        });
        let (tx, tz) = (
            doc["trunk"]["x_m"].as_f64().unwrap(),
            doc["trunk"]["z_m"].as_f64().unwrap(),
        );
        let fk = bin().args(["fk", "-m", MODEL]).arg(&row).output().unwrap();
        assert!(fk.status.success());
        let text = String::from_utf8(fk.stdout).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let values: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        for (k, leg) in ["leg1", "leg2", "leg3", "leg4"].iter().enumerate() {
            let at = |c: &str| {
                values[header
                    .iter()
                    .position(|h| *h == format!("{leg}.{c}"))
                    .unwrap()]
            };
            let (x, z) = (at("x_m") + tx, at("z_m") + tz);
            assert!(off_profile(&points, x, z) <= 1e-9, "{leg} at ({x}, {z})");
            let c = &doc["legs"][k]["contact_m"];
            assert!((c[0].as_f64().unwrap() - x).abs() <= 1e-9);
            assert!((c[1].as_f64().unwrap() - z).abs() <= 1e-9);
        }
        assert!(doc["check"]["contact_error_m"].as_f64().unwrap() <= 1e-9);
        assert!(doc["trunk"]["clearance_m"].as_f64().unwrap() > 0.0);
        // and its picture: every wheel drawn at its contact, where the picture's own axes
        // (read from the tick labels of its SVG) place it
        let args = ["stance", json.to_str().unwrap(), "-m", MODEL];
        let axes = Axes::of(&svg_of(&args, ""));
        let contacts: Vec<(f64, f64)> = (0..4)
            .map(|k| {
                let c = &doc["legs"][k]["contact_m"];
                axes.pixel(c[0].as_f64().unwrap(), c[1].as_f64().unwrap())
            })
            .collect();
        png_has(&args, "", &[(&contacts, [200, 30, 30])], "plot stance");
    }
    // from the last stance to the drain's, within the limits all the way
    let out = bin()
        .args([
            "stance",
            "-m",
            MODEL,
            "--drain-m",
            "1.5,0.4,0.8",
            "--psi-deg",
            "10",
            "--from",
        ])
        .arg(&row)
        .arg("--trajectory")
        .arg(&traj)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["reconfiguration"]["within_limits"], true);
    let t = std::fs::read_to_string(&traj).unwrap();
    let first: Vec<&str> = t.lines().nth(1).unwrap().split(',').collect();
    let last: Vec<&str> = t.lines().last().unwrap().split(',').collect();
    let row_text = std::fs::read_to_string(&row).unwrap();
    let start: Vec<&str> = row_text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[0], "0");
    assert_eq!(&first[1..], &start[..]);
    assert_eq!(last[0], "5");
    let header: Vec<&str> = t.lines().next().unwrap().split(',').collect();
    let b2 = header.iter().position(|h| *h == "leg1.b2_m").unwrap();
    let goal = doc["joints"]["leg1.b2_m"].as_f64().unwrap();
    assert!((last[b2].parse::<f64>().unwrap() - goal).abs() < 1e-12);
}

#[test]
fn an_impossible_profile_and_bad_input_get_one_message() {
    let dir = tempfile::tempdir().unwrap();
    // narrow lips around a steep V: no pavement both sides can reach from outside the groove
    let groove = write(
        dir.path(),
        "groove.csv",
        "x_m,z_m\n-1.6,0\n-1.5,0\n0,-3\n1.5,0\n1.6,0\n",
    );
    let back = write(dir.path(), "back.csv", "x_m,z_m\n0,0\n1,0\n0.5,0\n");
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (
            vec!["--profile", groove.to_str().unwrap()],
            1,
            "closest miss",
        ),
        (
            vec!["--profile", back.to_str().unwrap()],
            1,
            "back.csv, line 4",
        ),
        (vec![], 2, "--drain-m"),
        (vec!["--drain-m", "1,2,3"], 2, "W > w"),
    ];
    for (args, code, expected) in cases {
        let out = bin()
            .args(["stance", "-m", MODEL])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(code), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

#[test]
fn all_solutions_lists_every_turn_within_the_limits() {
    let dir = tempfile::tempdir().unwrap();
    let model = multi_turn_model(dir.path());
    // leg1 at theta1 30 deg, stroke 0.2 m, steering 30 deg: with the steering allowed -720..720
    // deg it is 30 - 720, 30 - 360, 30 and 30 + 360 deg, the nearest the seed (0) first
    let joints = write(
        dir.path(),
        "j.csv",
        "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n30,0.2,-30,30\n",
    );
    let poses = bin()
        .args(["fk", "--legs", "leg1", "-m"])
        .arg(&model)
        .arg(&joints)
        .output()
        .unwrap();
    assert!(poses.status.success());
    let poses_file = write(
        dir.path(),
        "p.csv",
        &String::from_utf8(poses.stdout).unwrap(),
    );
    let out = bin()
        .args(["ik", "--legs", "leg1", "--all-solutions", "-m"])
        .arg(&model)
        .arg(&poses_file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let steering: Vec<f64> = rows.iter().map(|r| r[4]).collect();
    assert_eq!(rows.len(), 4, "{text}");
    for (got, want) in steering.iter().zip([30.0, -330.0, 390.0, -690.0]) {
        assert!((got - want).abs() < 1e-9, "{steering:?}");
    }
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], (k + 1) as f64);
        assert!(
            (r[1] - 30.0).abs() < 1e-9 && (r[2] - 0.2).abs() < 1e-12 && (r[3] + 30.0).abs() < 1e-9
        );
    }
    // more than one leg is a usage error
    let out = bin()
        .args(["ik", "--all-solutions", "-m"])
        .arg(&model)
        .arg(&poses_file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
