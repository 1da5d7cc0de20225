//! Behaviours the README promises that no other test exercised: the `track` dispatch to
//! `tarantula-track`, refused constraint cycles and bad transforms in a model, `#` comment
//! lines, `--limits`, an unknown plot kind, and quiet ends on a closed pipe.

use assert_cmd::Command;
use predicates::str::contains;

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
const BIN: &str = env!("CARGO_BIN_EXE_tarantula");

fn tarantula() -> Command {
    Command::new(BIN)
}

#[cfg(unix)]
#[test]
fn track_runs_the_program_beside_it_with_every_argument() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("tarantula");
    std::fs::copy(BIN, &bin).unwrap();
    // Without tarantula-track beside it: one message that says where it was looked for.
    Command::new(&bin)
        .args(["track", "poses"])
        .env("PATH", "/usr/bin:/bin")
        .assert()
        .failure()
        .stderr(contains("tarantula-track").and(contains("neither beside")));
    // With a stand-in that prints its arguments.
    let sibling = dir.path().join("tarantula-track");
    std::fs::write(&sibling, "#!/bin/sh\nprintf '%s|' \"$@\"\nexit 3\n").unwrap();
    std::fs::set_permissions(&sibling, std::fs::Permissions::from_mode(0o755)).unwrap();
    Command::new(&bin)
        .args(["track", "poses", "a b.avi", "--fps", "-1"])
        .assert()
        .code(3)
        // a negative value is joined to its option, as `tarantula-track` reads it
        .stdout("poses|a b.avi|--fps=-1|");
}

use predicates::prelude::PredicateBooleanExt;

/// Writes a copy of the nominal model with `edit` applied and returns `fk`'s failure on it.
fn model_refused(edit: impl Fn(&mut serde_json::Value), needles: &[&str]) {
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    edit(&mut m);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m.json");
    std::fs::write(&file, m.to_string()).unwrap();
    let out = tarantula()
        .args(["fk", "--model", file.to_str().unwrap()])
        .write_stdin("leg1.theta1_deg\n0\n")
        .assert()
        .code(1)
        .get_output()
        .stderr
        .clone();
    let err = String::from_utf8(out).unwrap();
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "'{n}' not in: {err}");
    }
}

#[test]
fn models_with_cycles_or_bad_rotations_are_refused_naming_the_key() {
    model_refused(
        |m| {
            // leg1.theta1 <- leg4.theta1 <- leg1.theta1 (the model has leg4 <- leg1)
            m["constraints"]
                .as_array_mut()
                .unwrap()
                .push(serde_json::json!(
                    {"joint": "leg1.theta1", "terms": [{"joint": "leg4.theta1", "gain": 1}]}
                ));
        },
        &["m.json", "constraints", "cycle"],
    );
    model_refused(
        |m| {
            let base = &mut m["legs"][0]["base"];
            base.as_object_mut().unwrap().remove("rotation");
            base["quaternion"] = serde_json::json!([1, 1, 0, 0]);
        },
        &["legs[0].base", "quaternion", "not a unit quaternion"],
    );
    model_refused(
        |m| {
            let tool = &mut m["legs"][2]["tool"];
            tool.as_object_mut().unwrap().remove("rotation");
            tool["rpy_deg"] = serde_json::json!([0, 90]);
        },
        &["legs[2].tool", "rpy_deg", "expected 3 angles"],
    );
    model_refused(
        |m| {
            m["legs"][1]["base"]["rotation"] = serde_json::json!([[1, 0, 0], [0, 1, 0], [0, 0, -1]])
        },
        &["legs[1].base", "rotation", "not a rotation"],
    );
}

#[test]
fn comment_lines_are_skipped_and_limits_enforced_warned_or_ignored() {
    let table = "# stance, hand-written\nleg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n\
                 0,0,0,0\n# the next row is outside theta1's 0..180 deg\n-10,0,10,0\n";
    let run = |limits: &str| {
        let mut c = tarantula();
        c.args(["fk", "--model", MODEL, "--legs", "leg1", "--limits", limits])
            .write_stdin(table);
        c
    };
    let err = String::from_utf8(run("error").assert().code(1).get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("leg1.theta1") && err.contains("-10 deg"),
        "{err}"
    );
    let ok = run("warn").assert().success().get_output().clone();
    assert!(String::from_utf8_lossy(&ok.stderr).contains("warning"));
    let ignored = run("ignore").assert().success().get_output().clone();
    assert!(ignored.stderr.is_empty(), "{:?}", ignored.stderr);
    assert_eq!(ok.stdout, ignored.stdout);
    // Two rows of poses; the second swings the wheel the other way: x = 0.0848 + 0.47 sin 10 deg
    // under leg 1's base (the wheel's offset b4 + r stays vertical with theta3 = -theta1).
    let text = String::from_utf8(ignored.stdout).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2);
    let x = -0.0848 + 0.47 * 10f64.to_radians().sin();
    assert!((rows[1][0] - x).abs() < 1e-12, "{:?}", rows[1]);
}

#[test]
fn an_unknown_plot_kind_lists_the_kinds() {
    let out = tarantula()
        .args(["plot", "histogram", "x.csv", "-o", "x.png"])
        .assert()
        .failure()
        .get_output()
        .stderr
        .clone();
    let err = String::from_utf8(out).unwrap();
    for kind in [
        "workspace",
        "pose",
        "trajectory",
        "comparison",
        "path",
        "wheels",
        "map",
        "joint-fit",
    ] {
        assert!(err.contains(kind), "'{kind}' not listed: {err}");
    }
}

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
