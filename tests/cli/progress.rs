//! Progress bars as a person at an 80-column terminal sees them: each command runs under the
//! pseudo-terminal of `script` (util-linux), and what it draws is read back. One bar with the
//! right total, rates with three significant digits, no line past 80 columns; nothing with
//! `-q` or when stderr is not a terminal.

use crate::support::bin;
use std::path::Path;

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
const BIN: &str = env!("CARGO_BIN_EXE_tarantula");

/// Runs `tarantula <args>` on an 80 x 24 pseudo-terminal; returns what it drew, split into
/// the lines and carriage-return redraws a person sees, escape sequences removed.
fn on_terminal(args: &[&str]) -> Vec<String> {
    let quoted: Vec<String> = std::iter::once(BIN)
        .chain(args.iter().copied())
        .map(|a| format!("'{}'", a.replace('\'', r"'\''")))
        .collect();
    let out = std::process::Command::new("script")
        .args([
            "-qec",
            &format!("stty cols 80 rows 24; {}", quoted.join(" ")),
        ])
        .arg("/dev/null")
        .stdin(std::process::Stdio::null())
        .output()
        .expect("`script` (util-linux) runs commands on a pseudo-terminal");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut plain = String::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            // CSI: ESC [ parameters final-letter
            if chars.next_if_eq(&'[').is_some() {
                while chars.next().is_some_and(|c| !c.is_ascii_alphabetic()) {}
            }
            continue;
        }
        plain.push(c);
    }
    plain
        .split(['\r', '\n'])
        .filter(|s| !s.trim().is_empty())
        .map(String::from)
        .collect()
}

/// The bar's lines: those that start with `label`.
fn bar_lines<'a>(drawn: &'a [String], label: &str) -> Vec<&'a str> {
    drawn
        .iter()
        .map(String::as_str)
        .filter(|l| l.starts_with(label))
        .collect()
}

/// Checks what every drawn line shares: at most 80 columns, rates of three significant digits.
fn check_lines(drawn: &[String]) {
    for l in drawn {
        assert!(
            l.chars().count() <= 80,
            "{} columns: {l}",
            l.chars().count()
        );
        for rate in l.split('(').skip(1).filter_map(|r| r.split_once("/s")) {
            let number = rate
                .0
                .trim_end_matches(|c: char| c.is_ascii_alphabetic())
                .trim();
            let digits: String = number.chars().filter(char::is_ascii_digit).collect();
            let significant = digits.trim_start_matches('0');
            assert!(
                number == "0" || significant.len() == 3,
                "rate '{}' in {l}",
                rate.0
            );
        }
    }
}

fn synth(dir: &Path, points: &str, extra: &[&str]) -> Vec<String> {
    let out = dir.join(format!("synth{}", extra.len()));
    let mut args = vec![
        "synth", "-m", MODEL, "--leg", "leg1", "--points", points, "-o",
    ];
    args.push(out.to_str().unwrap());
    args.extend(extra);
    on_terminal(&args)
}

#[test]
fn synth_draws_one_bar_over_the_rows_it_writes() {
    let dir = tempfile::tempdir().unwrap();
    // four joints of 250,000 points and 10 tool samples
    let drawn = synth(dir.path(), "250000", &[]);
    let bar = bar_lines(&drawn, "synth [");
    assert!(!bar.is_empty(), "{drawn:?}");
    assert!(bar.iter().all(|l| l.contains("/1,000,010 (")), "{bar:?}");
    check_lines(&drawn);
    // quiet, or stderr not a terminal: nothing
    assert!(synth(dir.path(), "250000", &["-q"]).is_empty());
    let out = bin()
        .args(["synth", "-m", MODEL, "--points", "50000", "-o"])
        .arg(dir.path().join("piped"))
        .output()
        .unwrap();
    assert!(out.status.success() && out.stderr.is_empty());
}

#[test]
fn plot_of_a_large_table_draws_the_bytes_read_of_the_whole_file() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = dir.path().join("cloud.csv");
    let out = bin()
        .args(["workspace", "-m", MODEL, "--samples", "40000", "-o"])
        .arg(&cloud)
        .output()
        .unwrap();
    assert!(out.status.success());
    let size = std::fs::metadata(&cloud).unwrap().len();
    assert!(size >= 1 << 24, "{size} bytes: too small to show a bar");
    let png = dir.path().join("cloud.png");
    let drawn = on_terminal(&[
        "plot",
        "workspace",
        cloud.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    let bar = bar_lines(&drawn, "plot: reading [");
    assert!(!bar.is_empty(), "{drawn:?}");
    let total = format!("/{:.2} MiB (", size as f64 / f64::from(1u32 << 20));
    assert!(bar.iter().all(|l| l.contains(&total)), "{total} in {bar:?}");
    // the rate in the sizes' binary units: MiB/s beside MiB, never MB/s
    let binary = |l: &&str| {
        let rate = l.split(" (").nth(1).unwrap_or("");
        rate.contains(" B/s") || rate.contains("iB/s")
    };
    assert!(bar.iter().all(binary), "{bar:?}");
    check_lines(&drawn);
    // the bar changes nothing of the picture: the same PNG as drawn with stderr on a pipe
    let quiet = dir.path().join("quiet.png");
    let out = bin()
        .args(["plot", "workspace"])
        .arg(&cloud)
        .arg("-o")
        .arg(&quiet)
        .output()
        .unwrap();
    assert!(out.status.success() && out.stderr.is_empty());
    assert!(std::fs::read(&png).unwrap() == std::fs::read(&quiet).unwrap());
}

#[test]
fn fit_joint_counts_points_without_a_total_it_cannot_know() {
    let dir = tempfile::tempdir().unwrap();
    let sweeps = dir.path().join("sweeps");
    bin()
        .args([
            "synth", "-m", MODEL, "--leg", "leg1", "--points", "400000", "-q", "-o",
        ])
        .arg(&sweeps)
        .assert()
        .success();
    let drawn = on_terminal(&[
        "fit-joint",
        sweeps.join("leg1.theta1.csv").to_str().unwrap(),
        "-o",
        dir.path().join("axis.json").to_str().unwrap(),
    ]);
    let bar = bar_lines(&drawn, "reading points ");
    assert!(!bar.is_empty(), "{drawn:?}");
    for l in &bar {
        let count = l["reading points ".len()..].split(' ').next().unwrap();
        assert!(count.chars().all(|c| c.is_ascii_digit() || c == ','), "{l}");
        assert!(!l.contains('/') || l.contains("/s"), "a total in {l}");
    }
    check_lines(&drawn);
}
