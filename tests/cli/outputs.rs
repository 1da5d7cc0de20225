//! Outputs written together or not at all: a failed run leaves the files of an earlier run as
//! they were, and no file appears, whichever output of a run fails.

use crate::support::{MODEL, bin, entries, fails, runs, truth};
use assert_cmd::Command;
use std::path::Path;

#[test]
fn a_failed_run_leaves_the_existing_output_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("poses.csv");
    std::fs::write(&out, "an earlier result\n").unwrap();
    // the bad cell is in the 40,000th row, after the first block has been computed and written
    let mut input = String::from("leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n");
    input += &"10,0.1,-10,0\n".repeat(39_999);
    input += "10,oops,-10,0\n";
    let err = fails(
        bin()
            .args(["fk", "-m", MODEL, "--legs", "leg1", "-o"])
            .arg(&out)
            .write_stdin(input),
        1,
    );
    assert!(
        err.contains("line 40001") && err.contains("'oops'"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "an earlier result\n"
    );
    assert_eq!(entries(dir.path()), ["poses.csv"]);
}

/// Runs `cmd`, whose last output path is a folder, and checks that it fails and that none of
/// `outputs` (files of an earlier run, holding "earlier") changed, nor any file appeared.
fn none_written(cmd: &mut Command, dir: &Path, outputs: &[&str]) {
    for o in outputs {
        std::fs::write(dir.join(o), "earlier\n").unwrap();
    }
    let before = entries(dir);
    let err = fails(cmd, 1);
    assert!(err.contains("is a folder"), "{err}");
    for o in outputs {
        assert_eq!(
            std::fs::read_to_string(dir.join(o)).unwrap(),
            "earlier\n",
            "{o}"
        );
    }
    assert_eq!(entries(dir), before);
}

#[test]
fn the_outputs_of_one_run_are_written_together_or_not_at_all() {
    // workspace: the point table and the summary
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("summary.json")).unwrap();
    none_written(
        bin()
            .args([
                "workspace",
                "-m",
                MODEL,
                "--legs",
                "leg1",
                "--steps",
                "4",
                "-o",
            ])
            .arg(d.join("points.csv"))
            .arg("--summary")
            .arg(d.join("summary.json")),
        d,
        &["points.csv"],
    );
    // synth: the sweep tables, the tool samples and the home row
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("leg1.home.csv")).unwrap();
    let sweeps = [
        "leg1.theta1.csv",
        "leg1.b2.csv",
        "leg1.theta3.csv",
        "leg1.theta4.csv",
        "leg1.tool.csv",
    ];
    none_written(
        bin()
            .args(["synth", "-m", MODEL, "--leg", "leg1", "--out-dir"])
            .arg(d),
        d,
        &sweeps,
    );
    // the same run with a writable folder writes all six
    std::fs::remove_dir(d.join("leg1.home.csv")).unwrap();
    runs(
        bin()
            .args(["synth", "-m", MODEL, "--leg", "leg1", "--out-dir"])
            .arg(d),
    );
    for f in sweeps.iter().chain(&["leg1.home.csv"]) {
        assert!(
            std::fs::read_to_string(d.join(f)).unwrap().lines().count() > 1,
            "{f}"
        );
    }
    // extract-dh --model: the wheel table, the model and the report, from noise-free legs
    let legs: Vec<String> = ["leg1", "leg2", "leg3", "leg4"]
        .iter()
        .map(|l| identified_leg(d, l))
        .collect();
    std::fs::create_dir(d.join("report.json")).unwrap();
    none_written(
        bin()
            .args(["extract-dh", "--model"])
            .args(&legs)
            .args(["--nominal", MODEL, "--wheel-diff"])
            .arg(d.join("diff.csv"))
            .arg("-o")
            .arg(d.join("model.json"))
            .arg("--report")
            .arg(d.join("report.json")),
        d,
        &["diff.csv", "model.json"],
    );
}

/// A leg identified from noise-free sweeps into `dir`; the leg document's path.
fn identified_leg(dir: &Path, leg: &str) -> String {
    let model: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    let doc = model["legs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == leg)
        .unwrap();
    truth::identify(dir, MODEL, doc, 0.0, 1);
    dir.join(format!("{leg}.json"))
        .to_string_lossy()
        .to_string()
}
