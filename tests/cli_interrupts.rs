//! Interrupts and output paths: Ctrl-C (SIGINT) or SIGTERM leaves no temporary file behind
//! and exits 130 or 143; `-o` naming a symbolic link writes through it.
#![cfg(unix)]

#[path = "cli_support/mod.rs"]
mod cli_support;

use cli_support::{MODEL, STANCE, entries};
use std::path::Path;
use std::process::{Command, Stdio};

/// Starts a long workspace run into `dir/big.csv`, waits until its temporary file exists, sends
/// `signal`, and returns the exit status.
fn interrupted(dir: &Path, signal: &str) -> Option<i32> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tarantula"))
        .args(["workspace", "-m", MODEL, "--samples", "900000000", "-o"])
        .arg(dir.join("big.csv"))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // the run takes minutes: its temporary file shows up well before it could end
    while entries(dir).is_empty() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended before it was interrupted: {status}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let tmp = entries(dir);
    assert!(
        tmp[0].starts_with(".big.csv.") && tmp[0].ends_with(".tmp"),
        "{tmp:?}"
    );
    let killed = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    child.wait().unwrap().code()
}

#[test]
fn an_interrupt_removes_the_temporary_output() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(interrupted(dir.path(), signal), Some(code), "SIG{signal}");
        assert_eq!(entries(dir.path()), Vec::<String>::new(), "SIG{signal}");
    }
}

#[test]
fn output_through_a_symbolic_link_keeps_the_link() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("results")).unwrap();
    let target = dir.path().join("results/poses.csv");
    std::fs::write(&target, "old\n").unwrap();
    let link = dir.path().join("latest.csv");
    std::os::unix::fs::symlink("results/poses.csv", &link).unwrap();
    // and a link to a file that does not exist yet
    let dangling = dir.path().join("next.csv");
    std::os::unix::fs::symlink("results/next.csv", &dangling).unwrap();
    for l in [&link, &dangling] {
        let status = Command::new(env!("CARGO_BIN_EXE_tarantula"))
            .args(["fk", "-m", MODEL, "--constrained", STANCE, "-o"])
            .arg(l)
            .status()
            .unwrap();
        assert!(status.success());
        assert!(
            std::fs::symlink_metadata(l)
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }
    let written = std::fs::read_to_string(&target).unwrap();
    assert!(written.starts_with("t_s,leg1.x_m"), "{written}");
    let next = std::fs::read_to_string(dir.path().join("results/next.csv")).unwrap();
    assert_eq!(next, written);
}
