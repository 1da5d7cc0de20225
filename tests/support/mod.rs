//! What the test binaries share: the binary, the nominal model, running a command and
//! reading its result; and, by subject, the identification pipeline with a forward kinematics
//! of its own (`truth`), a product-of-exponentials model (`poe`), plots read back (`svg`) and
//! simulated paths (`sim`).
#![allow(dead_code)] // each test binary uses a part of it

pub mod poe;
pub mod sim;
pub mod svg;
pub mod trials;
pub mod truth;

use assert_cmd::Command;
use std::borrow::BorrowMut;
use std::path::{Path, PathBuf};

pub const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
pub const STANCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/stance.csv");

/// The `tarantula` binary of this package.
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

/// Runs, expects exit `code` and no partial output (unless a usage error), returns stderr;
/// a failure on bad input (exit 1) is one line, `tarantula: ...`.
pub fn fails(mut cmd: impl BorrowMut<Command>, code: i32) -> String {
    let out = cmd.borrow_mut().output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(code), "stderr: {err}");
    assert!(out.stdout.is_empty() || code == 2, "no partial output");
    if code == 1 {
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
        assert!(err.starts_with("tarantula: "), "{err}");
    }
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

/// A CSV text as its header and numeric rows.
pub fn table(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The values of column `name` of a CSV text.
pub fn column(text: &str, name: &str) -> Vec<f64> {
    let (h, rows) = table(text);
    let i = h
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name} in {h:?}"));
    rows.iter().map(|r| r[i]).collect()
}

/// A CSV text as rows of cells.
pub fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// Writes an executable script at `path` with mode `mode` through a child process, so that no
/// file descriptor of it is ever open in this process: a test that forks while another writes
/// its script would otherwise hold it open for writing in the child, and running it could fail
/// with "text file busy".
#[cfg(unix)]
pub fn script(path: &Path, text: &str, mode: u32) {
    use std::io::Write;
    use std::process::Stdio;
    let mut sh = std::process::Command::new("sh")
        .args(["-c", "cat > \"$0\" && chmod \"$1\" \"$0\""])
        .arg(path)
        .arg(format!("{mode:o}"))
        .stdin(Stdio::piped())
        .spawn()
        .unwrap();
    sh.stdin.take().unwrap().write_all(text.as_bytes()).unwrap();
    assert!(sh.wait().unwrap().success(), "writing {}", path.display());
}
