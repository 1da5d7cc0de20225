//! The progress bar on a terminal: shown on stderr when it is one, silenced by `--quiet`, and
//! absent when stderr is a pipe. The terminal is a pseudo-terminal from util-linux's `script`.
#![cfg(unix)]

use std::path::Path;
use std::process::Command;

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
const BIN: &str = env!("CARGO_BIN_EXE_tarantula");

/// Runs `args` (quoted for sh) with stdin, stdout and stderr on a pseudo-terminal, data going
/// to a file; returns what reached the terminal: the program's stderr.
fn on_a_terminal(args: &str, out: &Path) -> String {
    let cmd = format!("'{BIN}' {args} -o '{}'", out.display());
    let run = Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .env("TERM", "xterm")
        .env("COLUMNS", "100")
        .output()
        .expect("util-linux's `script` runs the command on a pseudo-terminal");
    assert!(
        run.status.success(),
        "{cmd}: {:?} {}",
        run.status,
        String::from_utf8_lossy(&run.stdout)
    );
    String::from_utf8_lossy(&run.stdout).to_string()
}

/// The same command with stderr on a pipe: what it printed there.
fn on_a_pipe(args: &str, out: &Path) -> Vec<u8> {
    let cmd = format!("'{BIN}' {args} -o '{}'", out.display());
    let run = Command::new("sh").args(["-c", &cmd]).output().unwrap();
    assert!(run.status.success(), "{cmd}");
    run.stderr
}

#[test]
fn a_progress_bar_shows_on_a_terminal_unless_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let joints = dir.path().join("joints.csv");
    let mut table = String::from("leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n");
    for k in 0..200_000 {
        table += &format!("{},0.2,-30,{}\n", k % 180, k % 360);
    }
    std::fs::write(&joints, table).unwrap();
    let out = dir.path().join("out.csv");
    let summary = dir.path().join("s.json");
    let cases = [
        // a bar over the samples to do
        (
            format!(
                "workspace -m '{MODEL}' --samples 2000000 --seed 1 --summary-only --summary '{}'",
                summary.display()
            ),
            "workspace",
        ),
        // a bar over the bytes of the input table
        (
            format!("fk -m '{MODEL}' --legs leg1 '{}'", joints.display()),
            "fk",
        ),
    ];
    for (args, name) in cases {
        let shown = on_a_terminal(&args, &out);
        // the bar: its message, a bar of progress and the cursor control that redraws it
        assert!(
            shown.contains(name) && shown.contains('\u{1b}') && shown.contains('/'),
            "{args}: {shown:?}"
        );
        assert!(!shown.contains("tarantula:"), "{args}: {shown:?}");
        let quiet = on_a_terminal(&format!("{args} -q"), &out);
        assert_eq!(quiet, "", "{args} -q");
        assert_eq!(on_a_pipe(&args, &out), b"", "{args} with stderr on a pipe");
    }
}
