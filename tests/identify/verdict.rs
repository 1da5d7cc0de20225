//! `fit-joint`'s self-checks through the command line, on sweep files written here: positions in
//! millimetres, orientations as quaternions with their noise applied in the world frame, joint
//! values in radians from an encoder of their own noise, samples unevenly spaced over the arc.
//! The checks must stay quiet on good data with the true noise stated, and warn (or refuse with
//! --strict) when the residuals contradict the stated noise or an outlier is left in.

use crate::support::bin;
use crate::support::svg::{Axes, inked, png_has, png_of, svg_of};
use nalgebra::{Unit, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::fmt::Write as _;
use std::path::Path;

const SIGMA_MM: f64 = 1.5;
const SIGMA_DEG: f64 = 0.15;

/// A revolute sweep of `n` poses as CSV text; `outlier` moves one row (by index) 80 mm.
fn sweep(seed: u64, n: usize, outlier: Option<usize>) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let g = Normal::new(0.0, 1.0).unwrap();
    let mut v = || Vector3::new(g.sample(&mut rng), g.sample(&mut rng), g.sample(&mut rng));
    let axis = Unit::new_normalize(v());
    let centre = v() * 300.0;
    let radial = axis.cross(&v()).normalize();
    let marker = centre + 45.0 * radial;
    let r0 = UnitQuaternion::from_scaled_axis(v());
    let noise: Vec<Vector3<f64>> = (0..2 * n).map(|_| v()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let mut out = String::from("q_rad,x_mm,y_mm,z_mm,qw,qx,qy,qz\n");
    for k in 0..n {
        let a = (50.0 * (k as f64 + rng.random_range(0.0..0.8)) / n as f64).to_radians();
        let turn = UnitQuaternion::from_axis_angle(&axis, a);
        let mut p = centre + turn * (marker - centre) + SIGMA_MM * noise[2 * k];
        if outlier == Some(k) {
            p += 80.0 * radial.cross(&axis);
        }
        let q =
            UnitQuaternion::from_scaled_axis(SIGMA_DEG.to_radians() * noise[2 * k + 1]) * turn * r0;
        let enc = a + rng.random_range(-1e-4..1e-4);
        writeln!(
            out,
            "{enc},{},{},{},{},{},{},{}",
            p.x, p.y, p.z, q.w, q.i, q.j, q.k
        )
        .unwrap();
    }
    out
}

/// Runs `fit-joint` on `csv` with `args`; (exit code, stderr, document).
fn fit(dir: &Path, csv: &str, args: &[&str]) -> (i32, String, Option<serde_json::Value>) {
    let input = dir.join("sweep.csv");
    let output = dir.join("axis.json");
    let _ = std::fs::remove_file(&output);
    std::fs::write(&input, csv).unwrap();
    let o = bin()
        .arg("fit-joint")
        .arg(&input)
        .arg("-o")
        .arg(&output)
        .args(args)
        .output()
        .unwrap();
    let doc = std::fs::read_to_string(&output)
        .ok()
        .map(|t| serde_json::from_str(&t).unwrap());
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        doc,
    )
}

fn stated(mm: f64, deg: f64) -> [String; 4] {
    [
        "--sigma-m".into(),
        format!("{}", mm * 1e-3),
        "--sigma-deg".into(),
        format!("{deg}"),
    ]
}

#[test]
fn true_noise_stated_passes_and_wrong_noise_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let truth = stated(SIGMA_MM, SIGMA_DEG);
    let truth: Vec<&str> = truth.iter().map(String::as_str).collect();
    let (mut quiet, mut too_small, mut too_large) = (0, 0, 0);
    let trials = 30;
    for seed in 0..trials {
        let csv = sweep(seed, 25, None);
        let (code, err, doc) = fit(dir.path(), &csv, &truth);
        assert_eq!(code, 0, "{err}");
        let checks = &doc.unwrap()["checks"];
        if checks["verdict"] == "ok" && !err.contains("warning") {
            quiet += 1;
        }
        // half the true position noise stated: the position residuals are too large
        let half = stated(SIGMA_MM / 2.0, SIGMA_DEG);
        let half: Vec<&str> = half.iter().map(String::as_str).collect();
        let (_, err, doc) = fit(dir.path(), &csv, &half);
        if doc.unwrap()["checks"]["verdict"] == "warn"
            && err.contains("warning")
            && err.contains("position residuals")
        {
            too_large += 1;
        }
        // four times the true orientation noise stated: too small
        let over = stated(SIGMA_MM, 4.0 * SIGMA_DEG);
        let over: Vec<&str> = over.iter().map(String::as_str).collect();
        let (_, err, _) = fit(dir.path(), &csv, &over);
        if err.contains("orientation residuals") && err.contains("less noise than stated") {
            too_small += 1;
        }
    }
    assert!(
        quiet >= trials - 1,
        "{quiet} of {trials} good sweeps passed quietly"
    );
    assert!(
        too_large >= trials - 1,
        "{too_large} of {trials} understated noises named"
    );
    assert!(
        too_small >= trials - 1,
        "{too_small} of {trials} overstated noises named"
    );
}

#[test]
fn an_outlier_left_in_is_named_by_its_line() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 0..5 {
        let csv = sweep(100 + seed, 20, Some(7));
        // robust by default: the row is rejected and nothing is wrong
        let (code, err, doc) = fit(dir.path(), &csv, &[]);
        assert_eq!(code, 0, "{err}");
        let doc = doc.unwrap();
        assert_eq!(doc["rejected_lines"], serde_json::json!([9]), "{doc}");
        assert_eq!(doc["checks"]["verdict"], "ok", "{doc}");
        // --no-robust: the fit keeps it and says which line
        let (code, err, doc) = fit(dir.path(), &csv, &["--no-robust"]);
        assert_eq!(code, 0, "{err}");
        assert!(err.contains("warning") && err.contains("line 9:"), "{err}");
        assert_eq!(doc.unwrap()["checks"]["verdict"], "warn");
        // --strict: refused with the same line, exit 1, no output
        let (code, err, doc) = fit(dir.path(), &csv, &["--no-robust", "--strict"]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("line 9:") && err.lines().count() == 1, "{err}");
        assert!(doc.is_none());
    }
}

#[test]
fn stated_noise_must_be_a_positive_number() {
    let dir = tempfile::tempdir().unwrap();
    let csv = sweep(7, 12, None);
    for bad in ["0", "-1", "nan", "inf"] {
        let (code, err, _) = fit(dir.path(), &csv, &["--sigma-m", bad]);
        assert_eq!(code, 2, "--sigma-m {bad}: {err}");
        let (code, err, _) = fit(dir.path(), &csv, &["--sigma-deg", bad]);
        assert_eq!(code, 2, "--sigma-deg {bad}: {err}");
    }
}

#[test]
fn extract_dh_carries_each_axis_verdict_into_the_leg_report() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
    let run = |args: &[&str]| bin().current_dir(d).args(args).output().unwrap();
    let o = run(&[
        "synth",
        "--model",
        model,
        "--leg",
        "leg1",
        "--sigma-m",
        "0.001",
        "--outliers",
        "0.1",
        "--outlier-sigma-m",
        "0.1",
        "--seed",
        "3",
        "-o",
        ".",
    ]);
    assert!(o.status.success());
    let joints = ["theta1", "b2", "theta3", "theta4"];
    for j in joints {
        // theta1 keeps its outliers: its axis warns
        let robust: &[&str] = if j == "theta1" { &["--no-robust"] } else { &[] };
        let (csv, json) = (format!("leg1.{j}.csv"), format!("leg1.{j}.json"));
        let mut args = vec!["fit-joint", csv.as_str(), "-o", json.as_str()];
        args.extend(robust);
        assert!(run(&args).status.success());
    }
    let mut args = vec!["extract-dh"];
    let files: Vec<String> = joints.iter().map(|j| format!("leg1.{j}.json")).collect();
    args.extend(files.iter().map(String::as_str));
    args.extend([
        "--tool",
        "leg1.tool.csv",
        "--home",
        "leg1.home.csv",
        "-o",
        "leg.json",
    ]);
    let o = run(&args);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("leg1.theta1.json (joint theta1): fit-joint warned"),
        "{err}"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("leg.json")).unwrap()).unwrap();
    let axes = &doc["report"]["axes"];
    assert_eq!(axes[0]["verdict"], "warn", "{axes}");
    for k in 1..4 {
        assert_eq!(axes[k]["verdict"], "ok", "{axes}");
        assert!(
            !axes[k]["rejected_lines"].as_array().unwrap().is_empty(),
            "{axes}"
        );
    }
}

#[test]
fn the_fit_report_marks_the_rejected_row_and_names_the_outlier_left_in() {
    use tarantula::fit::verdict::StatedNoise;
    use tarantula::plot::fit_report::FitReport;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.csv");
    std::fs::write(&path, sweep(42, 20, Some(7))).unwrap();
    let paths = [path.to_string_lossy().into_owned()];
    let robust = FitReport::read(&paths, StatedNoise::default(), true).unwrap();
    let s = &robust.sweeps[0];
    let rejected: Vec<usize> = (0..s.rejected.len()).filter(|&i| s.rejected[i]).collect();
    assert_eq!(rejected, vec![7]);
    assert_eq!(s.verdict, "ok");
    // the outlier's residual is far beyond the cut, every kept row's within it
    assert!(s.position[7] > 10.0 * s.cut, "{}", s.position[7]);
    assert!((0..20).filter(|&i| i != 7).all(|i| s.position[i] < s.cut));
    assert!(s.orientation.is_some());
    let kept = FitReport::read(&paths, StatedNoise::default(), false).unwrap();
    assert!(
        kept.sweeps[0].verdict.starts_with("WARN line 9:"),
        "{}",
        kept.sweeps[0].verdict
    );
    // and the command draws it: the rejected row as a red cross at its input line (9: the
    // header, then rows 0 to 7), at the top edge of the chart (4 cuts: a gross outlier is drawn
    // there), where the picture's own axes (the tick labels of its SVG) place that point
    let args = ["fit-report", &paths[0], "--size", "700x450"];
    let axes = Axes::of(&svg_of(&args, ""));
    let cross = [axes.pixel(9.0, 4.0 * s.cut)];
    png_has(&args, "", &[(&cross, [214, 39, 40])], "plot fit-report");
    // no cross where a kept row is drawn
    let kept_row = [axes.pixel(10.0, s.position[8])];
    let img = png_of(&args, "");
    assert_eq!(img.dimensions(), (700, 450));
    assert!(
        !inked(&img, kept_row[0], [214, 39, 40], 2),
        "row 8 drawn as rejected"
    );
}
