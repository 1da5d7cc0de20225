//! Interrupts and output paths: Ctrl-C (SIGINT), SIGTERM, a closed terminal (SIGHUP) or
//! SIGQUIT leaves no temporary file behind and exits 128 + the signal (130, 143, 129, 131);
//! `-o` naming a symbolic link writes through it.
#![cfg(unix)]

#[path = "cli_support/mod.rs"]
mod cli_support;

use cli_support::{MODEL, STANCE, entries};
use std::path::Path;
use std::process::{Command, Stdio};

/// Starts a long workspace run into `dir/big.csv`, waits until its temporary file exists, sends
/// `signal`, and returns the exit status.
fn interrupted(dir: &Path, signal: &str) -> Option<i32> {
    let child = Command::new(env!("CARGO_BIN_EXE_tarantula"));
    started_and_signalled(child, dir, signal).wait().unwrap().code()
}

/// Runs `cmd` (tarantula, or a program that runs it) as a long workspace run into
/// `dir/big.csv`, waits until its temporary file exists and sends `signal`.
fn started_and_signalled(mut cmd: Command, dir: &Path, signal: &str) -> std::process::Child {
    let mut child = cmd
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
    child
}

#[test]
fn an_interrupt_removes_the_temporary_output() {
    for (signal, code) in [("INT", 130), ("TERM", 143), ("HUP", 129), ("QUIT", 131)] {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(interrupted(dir.path(), signal), Some(code), "SIG{signal}");
        assert_eq!(entries(dir.path()), Vec::<String>::new(), "SIG{signal}");
    }
}

#[test]
fn a_hangup_ignored_by_nohup_stays_ignored() {
    let dir = tempfile::tempdir().unwrap();
    let mut nohup = Command::new("nohup");
    nohup.arg(env!("CARGO_BIN_EXE_tarantula"));
    let mut child = started_and_signalled(nohup, dir.path(), "HUP");
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert_eq!(child.try_wait().unwrap(), None, "a SIGHUP under nohup ended the run");
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert_eq!(child.wait().unwrap().code(), Some(143));
    assert_eq!(entries(dir.path()), Vec::<String>::new());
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
