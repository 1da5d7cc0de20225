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

/// Ctrl-C typed at a terminal (the terminal's SIGINT to every process of the pipeline, the
/// writer often blocked on a full pipe) leaves no progress bar on the screen: nothing is drawn
/// after the ^C but the line's clearing.
#[test]
fn ctrl_c_typed_at_a_terminal_leaves_no_bar() {
    use std::io::{Read, Write};
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fk.csv");
    // minutes of rows, with a bar over them, into an fk reading its stdin
    let cmd = format!(
        "'{BIN}' quintic -j leg1.theta1_deg=0:180 -j leg1.b2_m=0:0.4 -j leg1.theta3_deg=-10:-90 -j leg1.theta4_deg=0:300 --duration-s 1000 --rate-hz 90000 | '{BIN}' fk -m '{MODEL}' --legs leg1 --unconstrained -o '{}'",
        out.display()
    );
    let mut child = Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .env("TERM", "xterm")
        .env("COLUMNS", "100")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let shown = std::sync::Arc::new(std::sync::Mutex::new(Vec::<u8>::new()));
    let reader = {
        let shown = shown.clone();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = stdout.read(&mut buf) {
                if n == 0 {
                    break;
                }
                shown.lock().unwrap().extend_from_slice(&buf[..n]);
            }
        })
    };
    // the bar is drawn a few times before Ctrl-C
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    while String::from_utf8_lossy(&shown.lock().unwrap())
        .matches("quintic [")
        .count()
        < 3
    {
        assert!(
            std::time::Instant::now() < deadline,
            "no bar: {:?}",
            String::from_utf8_lossy(&shown.lock().unwrap())
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.stdin.as_mut().unwrap().write_all(b"\x03").unwrap();
    child.wait().unwrap();
    reader.join().unwrap();
    let shown = String::from_utf8_lossy(&shown.lock().unwrap()).to_string();
    let after = &shown[shown.rfind("^C").expect("the terminal echoes ^C")..];
    assert!(
        !after.contains("quintic [") && !after.contains("fk ["),
        "drawn after Ctrl-C: {after:?}"
    );
    assert!(
        !out.exists() && is_empty_dir(dir.path()),
        "{:?}",
        std::fs::read_dir(dir.path())
    );
}

/// No temporary file left in `dir`.
fn is_empty_dir(dir: &Path) -> bool {
    std::fs::read_dir(dir).unwrap().next().is_none()
}
