//! Numbers as every subcommand writes them: the shortest text that reads back to the same
//! float, `1` rather than `1.0`, `0` for `-0`, canonical quaternions, exact closed forms.

use crate::support::bin;

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
const STANCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/stance.csv");

fn run(args: &[&str], stdin: &str) -> String {
    let out = bin()
        .args(args)
        .write_stdin(stdin.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Every number cell of a CSV or every number of a JSON text.
fn numbers(text: &str) -> Vec<String> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '+')))
        .filter(|w| w.parse::<f64>().is_ok() && !w.is_empty())
        .map(str::to_string)
        .collect()
}

fn assert_shortest(text: &str) {
    for w in numbers(text) {
        let v: f64 = w.parse().unwrap();
        assert!(!w.ends_with(".0"), "'{w}' is written with a trailing .0");
        assert!(!w.starts_with("-0") || v != 0.0, "'{w}' is a negative zero");
        assert_eq!(w.parse::<f64>().unwrap().to_bits(), v.to_bits());
    }
}

#[test]
fn integral_values_are_written_without_a_fraction() {
    let q = run(
        &[
            "quintic",
            "-j",
            "leg1.theta1_deg=0:90",
            "--duration-s",
            "2",
            "--rate-hz",
            "1",
        ],
        "",
    );
    assert_eq!(q.lines().nth(2), Some("1,45,84.375,0"));
    assert_shortest(&q);
    let report = run(
        &[
            "maneuverability",
            "analyze",
            "-m",
            MODEL,
            "--theta1-deg",
            "30",
            "--b2-m",
            "0.2",
            "--icr-m",
            "1.5,0",
        ],
        "",
    );
    assert_shortest(&report);
    let fk = run(&["fk", "-m", MODEL, "--constrained", STANCE], "");
    assert_shortest(&fk);
}

#[test]
fn quaternions_are_canonical_at_half_turns() {
    // leg 1's base rotation is a half turn: every written qw is >= 0, never -6.8e-17
    let fk = run(&["fk", "-m", MODEL, "--constrained", STANCE], "");
    let mut lines = fk.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let qw: Vec<usize> = (0..header.len())
        .filter(|&i| header[i].ends_with("qw"))
        .collect();
    assert!(!qw.is_empty());
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        for &i in &qw {
            assert!(!cells[i].starts_with('-'), "{} = {}", header[i], cells[i]);
        }
    }
}

#[test]
fn a_straight_run_keeps_an_exact_heading() {
    // 4 m forward, steer 90 deg, 1 m: the closed form is (0, 4) then (1, 4), heading 0
    let twists = "t_s,vx_m_s,vy_m_s,omega_deg_s\n0,0,0.5,0\n8,0.5,0,0\n10,0,0,0\n";
    let config = ["-m", MODEL, "--theta1-deg", "30", "--b2-m", "0.2"];
    let commands = run(
        &[&["maneuverability", "ik"][..], &config[..]].concat(),
        twists,
    );
    let poses = run(
        &[&["maneuverability", "odometry"][..], &config[..]].concat(),
        &commands,
    );
    assert_eq!(
        poses,
        "t_s,x_m,y_m,heading_deg\n0,0,0,0\n8,0,4,0\n10,1,4,0\n"
    );
}
