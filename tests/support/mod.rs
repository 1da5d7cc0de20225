//! What the command tests share: the binary, the nominal model, running a command and
//! reading its result.
#![allow(dead_code)] // each test file uses a part of it

use assert_cmd::Command;
use std::borrow::BorrowMut;
use std::path::{Path, PathBuf};

pub const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
pub const STANCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/stance.csv");

pub fn bin() -> Command {
    Command::cargo_bin("tarantula").unwrap()
}

pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Names in a folder, sorted.
pub fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

/// Runs, expects exit `code` and no partial output (unless a usage error), returns stderr.
pub fn fails(mut cmd: impl BorrowMut<Command>, code: i32) -> String {
    let out = cmd.borrow_mut().output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(code), "stderr: {err}");
    assert!(out.stdout.is_empty() || code == 2, "no partial output");
    err
}

/// Runs, expects success, returns stdout.
pub fn runs(mut cmd: impl BorrowMut<Command>) -> String {
    let out = cmd.borrow_mut().output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// `maneuverability SUB` at the configuration theta1 30 deg, b2 0.3 m.
pub fn config(sub: &str) -> Command {
    let mut c = bin();
    c.args([
        "maneuverability",
        sub,
        "-m",
        MODEL,
        "--theta1-deg",
        "30",
        "--b2-m",
        "0.3",
    ]);
    c
}

/// `stance` on the paper's drain (walls 1.5 m apart, a 0.4 m channel, 0.8 m deep) at psi
/// 10 deg, to be given more arguments.
pub fn drain_stance() -> Command {
    let mut c = bin();
    c.args([
        "stance",
        "-m",
        MODEL,
        "--drain-m",
        "1.5,0.4,0.8",
        "--psi-deg",
        "10",
    ]);
    c
}
