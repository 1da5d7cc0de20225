//! What the vision tests share: the `tarantula-track` binary, paths of the repository's data
//! folder, and, by subject, a renderer of its own for marker images (`warp`), the tracking
//! scenes and their scores (`tracking`) and the simulated mapping scenes (`scene`).
#![allow(dead_code)] // each test file uses a part of it

pub mod scene;
pub mod tracking;
pub mod warp;

use assert_cmd::Command;
use std::path::Path;

/// A file of the repository's data folder.
macro_rules! data {
    ($file:literal) => {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../data/", $file)
    };
}
pub(crate) use data;

/// This package's own `tarantula-track`, which `tarantula track` runs.
pub const TRACK: &str = env!("CARGO_BIN_EXE_tarantula-track");

/// `tarantula track ARGS`.
pub fn track(args: &[&str]) -> Command {
    let mut c = Command::new(TRACK);
    c.args(args);
    c
}

/// A path as the text of an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs a command that must succeed; its stderr.
pub fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stderr).unwrap()
}

/// The rows of a CSV file by column name.
pub fn rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().clone();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            h.iter()
                .zip(rec.iter())
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}
