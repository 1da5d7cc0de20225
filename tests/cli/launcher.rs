//! `tarantula track` runs `tarantula-track`: the one beside its own executable, else the first
//! on the PATH, else it says what is missing (exit 1, one line). Here `tarantula` is linked
//! into folders of its own and `tarantula-track` is a shell script that names itself.
#![cfg(unix)]

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

/// One test at a time: a script written while another test forks could be held open for
/// writing in the child ("text file busy" when it is run).
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// A folder under the target directory (so that `tarantula` can be hard-linked into it).
fn folder() -> tempfile::TempDir {
    tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap()
}

/// `tarantula`, alone in `dir`.
fn tarantula_in(dir: &Path) -> PathBuf {
    let exe = dir.join("tarantula");
    let built = env!("CARGO_BIN_EXE_tarantula");
    if std::fs::hard_link(built, &exe).is_err() {
        std::fs::copy(built, &exe).unwrap();
    }
    exe
}

/// A `tarantula-track` in `dir` that prints `label: ARGS` and exits 3; `executable` false
/// leaves it without execute permission.
fn stub_in(dir: &Path, label: &str, executable: bool) {
    let p = dir.join("tarantula-track");
    std::fs::write(&p, format!("#!/bin/sh\necho \"{label}: $*\"\nexit 3\n")).unwrap();
    let mode = if executable { 0o755 } else { 0o644 };
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(mode)).unwrap();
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
    let _one = serial();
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
    let _one = serial();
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
    let _one = serial();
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
    let _one = serial();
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
