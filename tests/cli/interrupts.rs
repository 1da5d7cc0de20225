//! Interrupts and output paths: Ctrl-C (SIGINT), SIGTERM, a closed terminal (SIGHUP) or
//! SIGQUIT leaves no temporary file behind and exits 128 + the signal (130, 143, 129, 131);
//! `-o` naming a symbolic link writes through it; a file replaced keeps its mode, and a
//! read-only file, an input or a loop of links is refused as an output.
#![cfg(unix)]

use crate::support::{MODEL, STANCE, entries};
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Stdio};

/// Starts a long workspace run into `dir/big.csv`, waits until its temporary file exists, sends
/// `signal`, and returns the exit status.
fn interrupted(dir: &Path, signal: &str) -> Option<i32> {
    let child = Command::new(env!("CARGO_BIN_EXE_tarantula"));
    started_and_signalled(child, dir, signal)
        .wait()
        .unwrap()
        .code()
}

/// Runs `cmd` (tarantula, or a program that runs it) as a long workspace run into
/// `dir/big.csv`, waits until its temporary file exists and sends `signal`.
fn started_and_signalled(mut cmd: Command, dir: &Path, signal: &str) -> std::process::Child {
    let mut child = cmd
        .args(["workspace", "-m", MODEL, "--samples", "900000000"])
        .args(["--max-rows", "4000000000", "-o"])
        .arg(dir.join("big.csv"))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // the run takes minutes: its temporary file shows up well before it could end (and within
    // a deadline far beyond any machine's start-up)
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    while entries(dir).is_empty() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended before it was interrupted: {status}");
        }
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            panic!("no temporary output after 120 s");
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
    assert_eq!(
        child.try_wait().unwrap(),
        None,
        "a SIGHUP under nohup ended the run"
    );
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

fn fk_into(output: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tarantula"))
        .args(["fk", "-m", MODEL, "--constrained", STANCE, "-o"])
        .arg(output)
        .output()
        .unwrap()
}

fn mode(path: &Path) -> u32 {
    std::fs::metadata(path).unwrap().permissions().mode() & 0o7777
}

#[test]
fn a_file_replaced_keeps_its_mode() {
    let dir = tempfile::tempdir().unwrap();
    for m in [0o600, 0o664, 0o640] {
        let out = dir.path().join(format!("{m:o}.csv"));
        std::fs::write(&out, "old\n").unwrap();
        std::fs::set_permissions(&out, std::fs::Permissions::from_mode(m)).unwrap();
        assert!(fk_into(&out).status.success());
        assert!(std::fs::read_to_string(&out).unwrap().starts_with("t_s,"));
        assert_eq!(mode(&out), m, "{m:o}");
    }
}

/// The run's exit status and its one line of message, with the folder left as `before`.
fn refused(out: std::process::Output, dir: &Path, before: &[&str]) -> (Option<i32>, String) {
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(out.stdout.is_empty());
    assert_eq!(entries(dir), before, "{err}");
    (out.status.code(), err)
}

#[test]
fn a_read_only_file_is_not_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("kept.csv");
    std::fs::write(&out, "old\n").unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o444)).unwrap();
    let (code, err) = refused(fk_into(&out), dir.path(), &["kept.csv"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(&format!("{}: is read-only", out.display())),
        "{err}"
    );
    assert!(err.contains("remove it first"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n");
    assert_eq!(mode(&out), 0o444);
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("stance.csv");
    std::fs::copy(STANCE, &input).unwrap();
    let before = std::fs::read_to_string(&input).unwrap();
    let model = dir.path().join("model.json");
    std::fs::copy(MODEL, &model).unwrap();
    // the same path, a hard link and a symbolic link to the input, and the model file
    std::fs::hard_link(&input, dir.path().join("hard.csv")).unwrap();
    std::os::unix::fs::symlink("stance.csv", dir.path().join("soft.csv")).unwrap();
    let names = ["hard.csv", "model.json", "soft.csv", "stance.csv"];
    for (out, named) in [
        ("stance.csv", &input),
        ("hard.csv", &input),
        ("soft.csv", &input),
        ("model.json", &model),
    ] {
        let out = dir.path().join(out);
        let run = Command::new(env!("CARGO_BIN_EXE_tarantula"))
            .args(["fk", "--constrained", "-m"])
            .arg(&model)
            .arg(&input)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        let (code, err) = refused(run, dir.path(), &names);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains(&out.display().to_string()), "{err}");
        assert!(err.contains(&named.display().to_string()), "{err}");
        assert!(err.contains("the same file"), "{err}");
        assert!(
            std::fs::symlink_metadata(dir.path().join("soft.csv"))
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }
    // and standard input redirected from the output file
    let out = dir.path().join("stance.csv");
    let run = Command::new(env!("CARGO_BIN_EXE_tarantula"))
        .args(["fk", "--constrained", "-m"])
        .arg(&model)
        .arg("-o")
        .arg(&out)
        .stdin(std::fs::File::open(&input).unwrap())
        .output()
        .unwrap();
    let (code, err) = refused(run, dir.path(), &names);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "{}: the same file as the input '<stdin>'",
            out.display()
        )),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&input).unwrap(), before);
}

#[test]
fn a_loop_of_links_is_refused_as_an_output_as_an_input() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.csv");
    std::os::unix::fs::symlink("b.csv", &a).unwrap();
    std::os::unix::fs::symlink("a.csv", dir.path().join("b.csv")).unwrap();
    let input = Command::new(env!("CARGO_BIN_EXE_tarantula"))
        .args(["fk", "-m", MODEL, "--constrained"])
        .arg(&a)
        .output()
        .unwrap();
    let (_, input_err) = refused(input, dir.path(), &["a.csv", "b.csv"]);
    let (code, err) = refused(fk_into(&a), dir.path(), &["a.csv", "b.csv"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("Too many levels of symbolic links"), "{err}");
    assert_eq!(err, input_err);
    assert!(
        std::fs::symlink_metadata(&a)
            .unwrap()
            .file_type()
            .is_symlink()
    );
}
