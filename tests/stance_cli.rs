//! Command tests of `stance` and `plot stance`: the JSON and the joint row agree with `fk`,
//! profiles in any unit, the reconfiguration, and bad input (one message, exit 1 or 2).

use assert_cmd::Command;
use serde_json::Value;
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
        // and its picture
        let png = dir.path().join("stance.png");
        let out = bin()
            .args(["plot", "stance", "-m", MODEL])
            .arg(&json)
            .arg("-o")
            .arg(&png)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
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
    assert_eq!(last[0], "5.0");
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
