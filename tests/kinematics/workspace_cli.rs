//! `tarantula workspace`: the grid and its summary against the model's closed form, and
//! `--summary-only` giving the summary of the points it does not write.

use crate::support::{MODEL, bin, csv_rows, runs};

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
fn summary_only_writes_the_summary_of_the_points_it_does_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let d = |f: &str| dir.path().join(f);
    let args = ["workspace", "-m", MODEL, "--samples", "3000", "--seed", "5"];
    runs(
        bin()
            .args(args)
            .arg("-o")
            .arg(d("points.csv"))
            .arg("--summary")
            .arg(d("full.json")),
    );
    let printed = runs(
        bin()
            .args(args)
            .arg("--summary-only")
            .arg("--summary")
            .arg(d("only.json")),
    );
    assert_eq!(printed, "", "no point table");
    let only: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d("only.json")).unwrap()).unwrap();
    // the extents, from the points the other run wrote
    let points = std::fs::read_to_string(d("points.csv")).unwrap();
    let lines: Vec<Vec<&str>> = points
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(lines.len(), 4 * 3000);
    for (k, axis) in ["x_m", "y_m", "z_m"].iter().enumerate() {
        let v: Vec<f64> = lines.iter().map(|l| l[k + 1].parse().unwrap()).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(only["extent"][axis][0].as_f64().unwrap(), lo, "{axis}");
        assert_eq!(only["extent"][axis][1].as_f64().unwrap(), hi, "{axis}");
        let leg1: Vec<f64> = lines
            .iter()
            .filter(|l| l[0] == "leg1")
            .map(|l| l[k + 1].parse().unwrap())
            .collect();
        let hi1 = leg1.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(only["legs"]["leg1"][axis][1].as_f64().unwrap(), hi1);
    }
    assert_eq!(
        std::fs::read_to_string(d("only.json")).unwrap(),
        std::fs::read_to_string(d("full.json")).unwrap()
    );
}
