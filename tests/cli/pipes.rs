//! A closed pipe ends every streaming command quietly (`fk`, `quintic`, `maneuverability ik`,
//! `ik`, `workspace`, ... | head): exit 0, nothing on stderr, the rows before it right.

use crate::support::{MODEL, bin, runs};

const BIN: &str = env!("CARGO_BIN_EXE_tarantula");

#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_fk_quintic_and_ik_quietly() {
    let fk_input = "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n".to_string()
        + &"10,0.1,-10,0\n".repeat(200_000);
    let twists = "vx_m_s,vy_m_s,omega_deg_s\n".to_string() + &"0.1,0.2,5\n".repeat(200_000);
    let cases: [(&str, String); 3] = [
        ("fk --model MODEL --legs leg1", fk_input),
        (
            "quintic -j leg1.theta1_deg=0:90 --duration-s 1000 --rate-hz 1000",
            String::new(),
        ),
        (
            "maneuverability ik -m MODEL --theta1-deg 30 --b2-m 0.2",
            twists,
        ),
    ];
    for (args, input) in cases {
        let cmd = format!(
            "set -o pipefail; '{BIN}' {} | head -n 2 > /dev/null",
            args.replace("MODEL", MODEL)
        );
        let out = std::process::Command::new("bash")
            .args(["-c", &cmd])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .and_then(|mut c| {
                use std::io::Write;
                let mut stdin = c.stdin.take().unwrap();
                // the program may stop reading once its output is closed
                let _ = stdin.write_all(input.as_bytes());
                drop(stdin);
                c.wait_with_output()
            })
            .unwrap();
        assert!(
            out.status.success(),
            "{args}: {:?} {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.stderr.is_empty(),
            "{args}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[cfg(unix)]
#[test]
fn ik_ends_quietly_on_a_closed_pipe() {
    let poses = runs(
        bin()
            .args(["fk", "-m", MODEL, "--legs", "leg1"])
            .write_stdin(
                "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n".to_string()
                    + &"30,0.2,-30,90\n".repeat(150_000),
            ),
    );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("poses.csv");
    std::fs::write(&file, poses).unwrap();
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg(format!(
            "set -o pipefail; '{}' ik -m '{MODEL}' --legs leg1 '{}' | head -n 2",
            env!("CARGO_BIN_EXE_tarantula"),
            file.display()
        ))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{:?} {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .take(4)
        .map(|c| c.parse().unwrap())
        .collect();
    for (g, w) in row.iter().zip([30.0, 0.2, -30.0, 90.0]) {
        assert!((g - w).abs() < 1e-9, "{text}");
    }
}

#[test]
fn closed_pipe_ends_quietly() {
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("tarantula"))
        .args([
            "workspace",
            "-m",
            MODEL,
            "--legs",
            "leg1",
            "--samples",
            "2000000",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{:?}", out.status);
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
