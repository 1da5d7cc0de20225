//! `tarantula track` runs `tarantula-track`: the one beside its own executable, else the first
//! on the PATH, else it says what is missing (exit 1, one line). Here `tarantula` is linked
//! into folders of its own and `tarantula-track` is a shell script that names itself.
#![cfg(unix)]

use crate::support::{runs, script};
use assert_cmd::assert::OutputAssertExt;
use predicates::prelude::PredicateBooleanExt;
use predicates::str::contains;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A folder under the target directory (so that `tarantula` can be hard-linked into it).
fn folder() -> tempfile::TempDir {
    tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap()
}

/// `tarantula`, alone in `dir`: hard-linked, else copied by `cp` (a copy written in this
/// process could be held open for writing by a child another test forks meanwhile, and fail
/// to run with "text file busy").
fn tarantula_in(dir: &Path) -> PathBuf {
    let exe = dir.join("tarantula");
    let built = env!("CARGO_BIN_EXE_tarantula");
    if std::fs::hard_link(built, &exe).is_err() {
        let copied = Command::new("cp").arg(built).arg(&exe).status().unwrap();
        assert!(copied.success());
    }
    exe
}

/// A `tarantula-track` in `dir` that prints `label: ARGS` and exits 3; `executable` false
/// leaves it without execute permission.
fn stub_in(dir: &Path, label: &str, executable: bool) {
    let text = format!("#!/bin/sh\necho \"{label}: $*\"\nexit 3\n");
    script(
        &dir.join("tarantula-track"),
        &text,
        if executable { 0o755 } else { 0o644 },
    );
}

fn track(exe: &Path, path: &[&Path]) -> Output {
    Command::new(exe)
        .args(["track", "poses", "--help"])
        .env("PATH", std::env::join_paths(path).unwrap())
        .output()
        .unwrap()
}

#[test]
fn runs_the_one_beside_it_first() {
    let (a, b) = (folder(), folder());
    let exe = tarantula_in(a.path());
    stub_in(a.path(), "beside", true);
    stub_in(b.path(), "on the path", true);
    let out = track(&exe, &[b.path()]);
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "beside: poses --help\n"
    );
    assert_eq!(out.status.code(), Some(3), "its exit status is passed on");
}

#[test]
fn runs_the_one_on_the_path_when_none_is_beside_it() {
    let (a, b, empty) = (folder(), folder(), folder());
    let exe = tarantula_in(a.path());
    stub_in(b.path(), "on the path", true);
    let out = track(&exe, &[empty.path(), b.path()]);
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "on the path: poses --help\n"
    );
    assert_eq!(out.status.code(), Some(3));
}

#[test]
fn skips_a_file_it_may_not_execute() {
    let (a, b) = (folder(), folder());
    let exe = tarantula_in(a.path());
    stub_in(a.path(), "not executable", false);
    stub_in(b.path(), "on the path", true);
    let out = track(&exe, &[b.path()]);
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "on the path: poses --help\n"
    );
}

#[test]
fn says_what_is_missing_and_how_to_get_it() {
    let (a, empty) = (folder(), folder());
    let exe = tarantula_in(a.path());
    let out = track(&exe, &[empty.path()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    for part in [
        "'tarantula-track'",
        &format!("neither beside '{}'", exe.display()),
        "nor on the PATH",
        "cargo install --locked --path vision",
    ] {
        assert!(err.contains(part), "{part:?} in: {err}");
    }
}

#[test]
fn track_runs_the_program_beside_it_with_every_argument() {
    let dir = folder();
    let bin = tarantula_in(dir.path());
    // Without tarantula-track beside it: one message that says where it was looked for.
    Command::new(&bin)
        .args(["track", "poses"])
        .env("PATH", "/usr/bin:/bin")
        .assert()
        .failure()
        .stderr(contains("tarantula-track").and(contains("neither beside")));
    // With a stand-in that prints its arguments.
    script(
        &dir.path().join("tarantula-track"),
        "#!/bin/sh\nprintf '%s|' \"$@\"\nexit 3\n",
        0o755,
    );
    Command::new(&bin)
        .args(["track", "poses", "a b.avi", "--fps", "-1"])
        .assert()
        .code(3)
        // a negative value is joined to its option, as `tarantula-track` reads it
        .stdout("poses|a b.avi|--fps=-1|");
}

#[test]
fn track_path_runs_without_the_opencv_program() {
    // `track path` needs only the library: neither beside nor on the PATH, and a stand-in
    // that would answer for it beside the one it forwards to, is not run.
    let (a, empty) = (folder(), folder());
    let exe = tarantula_in(a.path());
    let table = a.path().join("line.csv");
    std::fs::write(&table, "t_s,x_m,y_m\n0,0,0\n1,1,0\n2,2,0\n").unwrap();
    let out = runs(
        assert_cmd::Command::new(&exe)
            .args(["track", "path", "-q"])
            .arg(&table)
            .env("PATH", std::env::join_paths([empty.path()]).unwrap()),
    );
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["format"], "tarantula-path-report/1");
    assert!((report["total_distance_m"].as_f64().unwrap() - 2.0).abs() < 1e-9);
    stub_in(a.path(), "beside", true);
    let out = Command::new(&exe)
        .args(["track", "path", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && help.contains("--reference-angles-deg"),
        "{help}"
    );
    // the other subcommands still go to it
    assert_eq!(
        String::from_utf8_lossy(&track(&exe, &[empty.path()]).stdout),
        "beside: poses --help\n"
    );
}
