//! The command line against hostile values: every option that takes a number refuses
//! non-finite ones, mistakes on the command line exit 2, and every message is one line that
//! quotes at most about 100 characters of any value, however long the value or path.

use crate::support::{MODEL, STANCE, bin, fails, write};
use serde_json::Value;

/// Runs `args`, expects exit `code`, returns stderr after checking it is one line.
fn one_line(args: &[&str], code: i32) -> String {
    let out = bin().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    let shown: String = err.chars().take(600).collect();
    assert_eq!(out.status.code(), Some(code), "{args:.200?}: {shown}");
    assert!(
        err.ends_with('\n') && err.trim_end_matches('\n').lines().count() == 1,
        "{args:.200?}: not one line: {shown:?}"
    );
    err
}

/// The options that take a number of every subcommand: (subcommand path, long name).
fn number_options() -> Vec<(Vec<String>, String)> {
    let out = bin().arg("--cli-spec-json").output().unwrap();
    assert!(out.status.success());
    let tree: Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut found = Vec::new();
    let mut todo = vec![(Vec::<String>::new(), &tree)];
    while let Some((path, cmd)) = todo.pop() {
        for a in cmd["args"].as_array().into_iter().flatten() {
            if a["number"] == true && a["positional"] == false {
                let long = a["long"].as_str().expect("a number option has a long name");
                found.push((path.clone(), long.to_string()));
            }
        }
        for sub in cmd["subcommands"].as_array().into_iter().flatten() {
            let mut p = path.clone();
            p.push(sub["name"].as_str().unwrap().to_string());
            todo.push((p, sub));
        }
    }
    found
}

#[test]
fn every_number_option_refuses_non_finite_values() {
    let options = number_options();
    // the tree is walked, not listed: a few of the options it must find
    for (path, long) in [
        ("fk", "psi-deg"),
        ("workspace", "psi-deg"),
        ("quintic", "rate-hz"),
    ] {
        assert!(
            options.iter().any(|(p, l)| p == &[path] && l == long),
            "{path} --{long} not found among {options:?}"
        );
    }
    assert!(options.len() >= 30, "{options:?}");
    for (path, long) in &options {
        for value in ["nan", "inf", "-inf", "1e400", "NaN", "infinity"] {
            let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
            let word = format!("--{long}={value}");
            args.push(&word);
            let err = one_line(&args, 2);
            assert!(
                err.contains(&format!("--{long}")) && err.contains(value),
                "{path:?} --{long} {value}: the message names neither: {err}"
            );
        }
    }
}

#[test]
fn workspace_refuses_a_non_finite_psi_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for value in ["nan", "inf", "1e400"] {
        let w = dir.path().join("w.csv");
        let s = dir.path().join("s.json");
        let err = one_line(
            &[
                "workspace",
                "-m",
                MODEL,
                "--constrained",
                "--psi-deg",
                value,
                "--samples",
                "1000",
                "-o",
                w.to_str().unwrap(),
                "--summary",
                s.to_str().unwrap(),
            ],
            2,
        );
        assert!(err.contains("--psi-deg"), "{err}");
        assert!(!w.exists() && !s.exists());
    }
}

#[test]
fn command_line_mistakes_exit_2() {
    let analyze = ["maneuverability", "analyze", "-m", MODEL];
    for extra in [
        ["--icr-m", "abc,0"],
        ["--icr-m", "1"],
        ["--icr-m", "nan,0"],
        ["--heading-deg", "nan"],
        ["--heading-deg", "1,2"],
        ["--steer-deg", "x"],
    ] {
        let args: Vec<&str> = analyze.iter().chain(&extra).copied().collect();
        let err = one_line(&args, 2);
        assert!(err.contains(extra[0]), "{err}");
    }
    let err = one_line(&["quintic", "-j", "a=0:1", "--duration-s", "1"], 2);
    assert!(err.contains("--joint") && err.contains("'a'"), "{err}");
    for value in ["nan", "inf", "1e400"] {
        let err = one_line(
            &[
                "fk",
                "-m",
                MODEL,
                "--constrained",
                "--psi-deg",
                value,
                STANCE,
            ],
            2,
        );
        assert!(err.contains("--psi-deg"), "{err}");
        assert!(!err.contains("stance.csv"), "blames the table: {err}");
    }
}

/// Checks that a message of a run with a long value stays short and says how long it was.
fn short(err: &str, long: usize) {
    assert!(err.len() < 600, "{} bytes: {:.300}", err.len(), err);
    assert!(
        err.contains(&format!("({long} bytes)")),
        "does not give the length {long}: {err}"
    );
}

#[test]
fn long_values_are_cut_in_messages() {
    let long = "x".repeat(100_000);
    let err = one_line(&["fk", "-m", MODEL, "--legs", &long, STANCE], 2);
    short(&err, long.len());
    let spec = format!("leg1.theta1_deg=0:{long}");
    let err = one_line(&["quintic", "-j", &spec, "--duration-s", "1"], 2);
    short(&err, long.len());
    let icr = format!("{long},0");
    let err = one_line(
        &["maneuverability", "analyze", "-m", MODEL, "--icr-m", &icr],
        2,
    );
    short(&err, long.len());
    // clap's own messages too
    let err = one_line(&["quintic", "-j", "a_deg=0:1", "--duration-s", &long], 2);
    short(&err, long.len());
    let flag = format!("--{long}");
    let err = one_line(&["fk", &flag], 2);
    short(&err, flag.len());
}

#[test]
fn long_headers_and_paths_are_cut_in_messages() {
    let dir = tempfile::tempdir().unwrap();
    let header: Vec<String> = (0..100_000).map(|i| format!("c{i}_m")).collect();
    let header = header.join(",");
    let table = dir.path().join("wide.csv");
    std::fs::write(&table, format!("{header}\n")).unwrap();
    let png = dir.path().join("p.png");
    let err = one_line(
        &[
            "plot",
            "trajectory",
            table.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
        ],
        1,
    );
    short(&err, header.len());
    // a path of 5,000 characters that does not exist
    let path = format!("{}/{}.csv", dir.path().display(), "d/".repeat(2500));
    let err = one_line(&["fk", "-m", MODEL, &path], 1);
    short(&err, path.len());
    let err = one_line(&["fk", "-m", &path, STANCE], 1);
    short(&err, path.len());
}

#[test]
fn a_cell_holding_a_newline_gives_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("nl.csv");
    std::fs::write(
        &table,
        "t_s,leg1.theta1_deg,leg1.b2_m,leg1.theta4_deg,leg2.b2_m,leg2.theta4_deg,leg3.b2_m,leg3.theta4_deg,leg4.b2_m,leg4.theta4_deg\n0,\"1\n2\",0,0,0,0,0,0,0,0\n",
    )
    .unwrap();
    let err = one_line(
        &["fk", "-m", MODEL, "--constrained", table.to_str().unwrap()],
        1,
    );
    assert!(err.contains("1\\n2"), "{err}");
}

#[test]
fn usage_errors_are_one_line() {
    for args in [
        &["fk", "--bogus"][..],
        &["quintic", "-j", "a_deg=0:1"],
        &["fk", "-m", MODEL, "--constrained", "--unconstrained"],
        &["bogus"],
        &["fk", "--psi-deg"],
    ] {
        let err = one_line(args, 2);
        assert!(err.starts_with("tarantula: "), "{err}");
    }
    // help and version are unchanged, on stdout
    let out = bin().args(["fk", "--help"]).output().unwrap();
    assert!(out.status.success() && String::from_utf8_lossy(&out.stdout).lines().count() > 10);
}

/// Out of memory (an address-space limit far below what `fk` needs for a chunk of rows) ends
/// with one line and exit 1, leaving no temporary output file.
#[cfg(target_os = "linux")]
#[test]
fn out_of_memory_is_one_line_and_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let stance = std::fs::read_to_string(STANCE).unwrap();
    let mut lines = stance.lines();
    let header = lines.next().unwrap();
    let row = lines.next().unwrap();
    let mut table = format!("{header}\n");
    for _ in 0..40_000 {
        table.push_str(row);
        table.push('\n');
    }
    let input = dir.path().join("in.csv");
    std::fs::write(&input, table).unwrap();
    let output = dir.path().join("out.csv");
    let out = std::process::Command::new("sh")
        .args(["-c", "ulimit -v 50000 && exec \"$0\" \"$@\""])
        .arg(assert_cmd::cargo::cargo_bin("tarantula"))
        .args(["fk", "--constrained", "-m", MODEL])
        .arg(&input)
        .arg("-o")
        .arg(&output)
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("tarantula: out of memory"), "{err}");
    assert_eq!(crate::support::entries(dir.path()), ["in.csv"]);
}

/// Generators refuse an output over `--max-rows` before writing anything, and write exactly
/// the rows they announced when allowed.
#[test]
fn generators_refuse_outputs_over_the_row_limit() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    let o = out.to_str().unwrap();
    // 10^18 rows by default
    let err = one_line(
        &[
            "quintic",
            "-j",
            "a_deg=0:1",
            "--duration-s",
            "1e6",
            "--rate-hz",
            "1e12",
            "-o",
            o,
        ],
        2,
    );
    assert!(err.contains("--max-rows"), "{err}");
    assert!(!out.exists());
    // 1 s at 100 Hz is 101 rows (both ends): 100 is refused, 101 written in full
    let q = [
        "quintic",
        "-j",
        "a_deg=0:1",
        "--duration-s",
        "1",
        "--rate-hz",
        "100",
        "-o",
        o,
    ];
    let err = one_line(&[&q[..], &["--max-rows", "100"]].concat(), 2);
    assert!(err.contains("101 rows"), "{err}");
    assert!(!out.exists());
    assert!(
        bin()
            .args(q)
            .args(["--max-rows", "101"])
            .output()
            .unwrap()
            .status
            .success()
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), 102);
    std::fs::remove_file(&out).unwrap();
    // workspace: one row per leg and sample (4 legs)
    let w = ["workspace", "-m", MODEL, "--samples", "26", "-o", o];
    let err = one_line(&[&w[..], &["--max-rows", "100"]].concat(), 2);
    assert!(err.contains("104 rows"), "{err}");
    assert!(!out.exists());
    // synth: one row per point of each joint's sweep and per tool sample
    let d = dir.path().join("sweeps");
    let s = [
        "synth",
        "-m",
        MODEL,
        "--points",
        "20",
        "--tool-samples",
        "5",
        "-o",
        d.to_str().unwrap(),
    ];
    let err = one_line(&[&s[..], &["--max-rows", "84"]].concat(), 2);
    assert!(err.contains("85 rows"), "{err}");
    assert!(!d.exists());
    assert!(
        bin()
            .args(s)
            .args(["--max-rows", "85", "-q"])
            .output()
            .unwrap()
            .status
            .success()
    );
}

/// Runs `args` with at most `seconds` of CPU time (the shell's `ulimit -t`): a bound that
/// separates work growing linearly from work growing with the square of the size by more
/// than ten times on any machine, not a timing.
fn runs_within_cpu(args: &[&str], seconds: u32) -> std::process::Output {
    let exe = assert_cmd::cargo::cargo_bin("tarantula");
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -t {seconds}; exec \"$0\" \"$@\""))
        .arg(exe)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{:.200?}: {:?} {}",
        args,
        out.status,
        String::from_utf8_lossy(&out.stderr)
            .chars()
            .take(400)
            .collect::<String>()
    );
    out
}

/// A via table of 200,000 joints (quadratic column binding took minutes) and a model of
/// 20,000 legs bound to a table of its 80,000 joints (quadratic name lookups took hours) are
/// read in time proportional to their size, and give the right numbers.
#[test]
fn wide_tables_and_large_models_cost_what_their_size_does() {
    let dir = tempfile::tempdir().unwrap();
    let n = 200_000;
    let mut via = String::from("t_s");
    for j in 0..n {
        via.push_str(&format!(",j{j}_deg"));
    }
    via.push('\n');
    for t in 0..2 {
        via.push_str(&t.to_string());
        for j in 0..n {
            via.push_str(&format!(",{}", t * (j % 7)));
        }
        via.push('\n');
    }
    let via_path = dir.path().join("via.csv");
    std::fs::write(&via_path, via).unwrap();
    let out = runs_within_cpu(
        &[
            "quintic",
            "--via",
            via_path.to_str().unwrap(),
            "--rate-hz",
            "2",
            "-q",
        ],
        60,
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    // t = 0, 0.5, 1: the rest-to-rest quintic is at half way at mid-time
    assert_eq!(rows.len(), 3);
    for j in [0usize, 6, 199_999] {
        let end = (j % 7) as f64;
        assert_eq!(rows[2][1 + 3 * j], end);
        assert!((rows[1][1 + 3 * j] - 0.5 * end).abs() < 1e-12 * end.max(1.0));
    }

    // the nominal model's first leg, 20,000 times under other names
    let nominal: Value = serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    let legs = 20_000;
    let leg = &nominal["legs"][0];
    let mut model = nominal.clone();
    model["constraints"] = Value::Array(vec![]);
    model["legs"] = Value::Array(
        (0..legs)
            .map(|i| {
                let mut l = leg.clone();
                l["name"] = Value::from(format!("leg{i}"));
                l
            })
            .collect(),
    );
    let model_path = dir.path().join("big.json");
    std::fs::write(&model_path, model.to_string()).unwrap();
    let joints = ["theta1_deg", "b2_m", "theta3_deg", "theta4_deg"];
    let values = ["30", "0.2", "-40", "10"];
    let mut header = Vec::new();
    let mut row = Vec::new();
    for i in 0..legs {
        for (j, v) in joints.iter().zip(values) {
            header.push(format!("leg{i}.{j}"));
            row.push(v);
        }
    }
    let table = dir.path().join("q.csv");
    std::fs::write(&table, format!("{}\n{}\n", header.join(","), row.join(","))).unwrap();
    let out = runs_within_cpu(
        &[
            "fk",
            "-m",
            model_path.to_str().unwrap(),
            table.to_str().unwrap(),
            "--unconstrained",
            "-q",
        ],
        60,
    );
    // every leg is the nominal leg1 at the same joints: the same pose as fk on the nominal
    // model's leg1
    let big = String::from_utf8(out.stdout).unwrap();
    let one = crate::support::runs(
        bin()
            .args(["fk", "-m", MODEL, "--legs", "leg1", "--unconstrained"])
            .write_stdin(format!(
                "{}\n{}\n",
                joints.map(|j| format!("leg1.{j}")).join(","),
                values.join(",")
            )),
    );
    let pose = |text: &str, col: usize| -> Vec<f64> {
        text.lines()
            .nth(1)
            .unwrap()
            .split(',')
            .skip(col)
            .take(7)
            .map(|x| x.parse().unwrap())
            .collect()
    };
    let reference = pose(&one, 0);
    let big_header: Vec<&str> = big.lines().next().unwrap().split(',').collect();
    assert_eq!(big_header.len(), 7 * legs);
    for i in [0, 1, 12_345, legs - 1] {
        let at = big_header
            .iter()
            .position(|h| *h == format!("leg{i}.x_m"))
            .unwrap();
        assert_eq!(pose(&big, at), reference, "leg{i}");
    }
}

#[test]
fn bad_usage_and_names() {
    let err = fails(
        bin()
            .args(["fk", "-m", MODEL, "--legs", "leg7"])
            .write_stdin("x\n1\n"),
        2,
    );
    assert!(
        err.contains("unknown leg 'leg7'") && err.contains("leg1, leg2"),
        "{err}"
    );
    fails(bin().args(["fk", "--bogus"]), 2);
    fails(bin().args(["workspace", "-m", MODEL]), 2);
    fails(bin().args(["quintic", "-j", "a_deg=0:1"]), 2);
    let err = fails(
        bin().args(["quintic", "-j", "a_furlong=0:1", "--duration-s", "1"]),
        2,
    );
    assert!(err.contains("a_furlong"), "{err}");
    fails(
        bin().args(["quintic", "-j", "a_deg=0:x", "--duration-s", "1"]),
        2,
    );
    let err = fails(
        bin().args([
            "workspace",
            "-m",
            MODEL,
            "--legs",
            "leg1",
            "--steps",
            "3",
            "--fix",
            "leg1.nope_deg=0",
        ]),
        2,
    );
    assert!(err.contains("unknown joint"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let via = write(dir.path(), "via.csv", "t_s,q_deg\n0,0\n0,10\n");
    let err = fails(bin().args(["quintic", "--via"]).arg(&via), 1);
    assert!(
        err.contains("line 3") && err.contains("times must increase"),
        "{err}"
    );
}
