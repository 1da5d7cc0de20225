//! What the readers refuse and how they say it: bad tables named by file, line and column
//! (counted after comment, blank and CRLF lines), bad models by their key (constraint cycles,
//! transforms that are not rotations), one message for a joint value outside its limits in
//! every command (`--limits` error, warn or ignore), rates and durations that must be
//! positive, duplicate keys in every JSON document, `-o/--output` for synth's folder.

use crate::support::{MODEL, bin, drain_stance, entries, fails, runs, write};

/// The text after the last `: ` of a one-line message (what was wrong, without the place).
fn what(err: &str) -> &str {
    err.trim_end().rsplit(": ").next().unwrap()
}

#[test]
fn a_steering_value_outside_its_limits_reads_as_in_fk() {
    let dir = tempfile::tempdir().unwrap();
    // leg1's wheel steering joint at 400 deg, as fk reads it (all joints given)
    let joints = "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n30,0.2,-30,400\n";
    let fk = fails(
        bin()
            .args(["fk", "-m", MODEL, "--legs", "leg1"])
            .write_stdin(joints),
        1,
    );
    // and as maneuverability fk reads it: a command table with the same steering value
    let twist = write(
        dir.path(),
        "twist.csv",
        "vx_m_s,vy_m_s,omega_deg_s\n0.1,0,0\n",
    );
    let config = ["-m", MODEL, "--theta1-deg", "30", "--b2-m", "0.2"];
    let commands = runs(
        bin()
            .args(["maneuverability", "ik"])
            .args(config)
            .arg(&twist),
    );
    let mut lines = commands.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut row: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let k = header.iter().position(|h| *h == "leg1.theta4_deg").unwrap();
    row[k] = "400".into();
    let table = format!("{}\n{}\n", header.join(","), row.join(","));
    let wheels = fails(
        bin()
            .args(["maneuverability", "fk"])
            .args(config)
            .write_stdin(table),
        1,
    );
    assert!(fk.contains("'leg1.theta4_deg'"), "{fk}");
    assert!(wheels.contains("'leg1.theta4_deg'"), "{wheels}");
    assert!(
        what(&fk).starts_with("400 deg is outside the joint limits"),
        "{fk}"
    );
    assert_eq!(what(&fk), what(&wheels));
    // and a --fix of workspace says it the same way
    let fix = fails(
        bin().args([
            "workspace",
            "-m",
            MODEL,
            "--legs",
            "leg1",
            "--steps",
            "2",
            "--fix",
            "leg1.theta4_deg=400",
        ]),
        1,
    );
    assert_eq!(what(&fix), what(&fk), "{fix}");
}

#[test]
fn stance_refuses_a_rate_or_duration_that_is_not_positive() {
    let dir = tempfile::tempdir().unwrap();
    // from the drain stance (a whole joint table row, as stance writes it) to itself
    let from = dir.path().join("from.csv");
    runs(drain_stance().arg("--joint-table").arg(&from));
    let stance = |flag: &str, value: &str| {
        let mut c = drain_stance();
        c.arg("--from").arg(&from).args([flag, value]);
        c
    };
    for (flag, value) in [
        ("--rate-hz", "0"),
        ("--duration-s", "0"),
        ("--rate-hz", "-5"),
    ] {
        let err = fails(&mut stance(flag, value), 2);
        assert!(
            err.contains(&format!("{flag} must be positive, found {value}")),
            "{err}"
        );
    }
    // the same words as quintic's
    let err = fails(
        bin().args([
            "quintic",
            "-j",
            "a_deg=0:1",
            "--duration-s",
            "1",
            "--rate-hz",
            "0",
        ]),
        2,
    );
    assert!(err.contains("--rate-hz must be positive, found 0"), "{err}");
    // a valid rate: every sample is a number
    let doc: serde_json::Value =
        serde_json::from_str(&runs(&mut stance("--rate-hz", "4"))).unwrap();
    let r = &doc["reconfiguration"];
    assert!(r["samples"].as_u64().unwrap() >= 2, "{r}");
}

#[test]
fn every_json_reader_refuses_a_key_given_twice() {
    let dir = tempfile::tempdir().unwrap();
    // a plot input document
    let report = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/plot_maneuverability.json"
    ))
    .unwrap();
    let twice = report.replacen("{", "{\"mobility\": 1, ", 1);
    assert!(
        report.contains("\"mobility\""),
        "the report has a mobility key"
    );
    let p = write(dir.path(), "twice.json", &twice);
    let png = dir.path().join("w.png");
    let err = fails(
        bin().args(["plot", "wheels"]).arg(&p).arg("-o").arg(&png),
        1,
    );
    assert!(err.contains("duplicate key 'mobility'"), "{err}");
    // a fitted axis that extract-dh reads
    let axis = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/plot_axis_j1.json"
    ))
    .unwrap();
    let first_key = axis.split('"').nth(1).unwrap().to_string();
    let twice = axis.replacen("{", &format!("{{\"{first_key}\": 0, "), 1);
    let p = write(dir.path(), "axis.json", &twice);
    let err = fails(bin().args(["extract-dh"]).arg(&p), 1);
    assert!(
        err.contains(&format!("duplicate key '{first_key}'")),
        "{err}"
    );
}

#[test]
fn synth_writes_into_its_output_folder_under_o_and_out_dir() {
    let dir = tempfile::tempdir().unwrap();
    let mut listings = Vec::new();
    for flag in ["-o", "--output", "--out-dir"] {
        let out = dir.path().join(flag.trim_start_matches('-'));
        runs(
            bin()
                .args(["synth", "-m", MODEL, "--leg", "leg2", "--points", "5", "-q"])
                .arg(flag)
                .arg(&out),
        );
        let names = entries(&out);
        let theta1 = std::fs::read_to_string(out.join("leg2.theta1.csv")).unwrap();
        listings.push((names, theta1));
    }
    assert!(listings[0].0.contains(&"leg2.home.csv".to_string()));
    assert!(listings.windows(2).all(|w| w[0] == w[1]));
}

/// `leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg` / `30,0.2,-30,0`, gzip-compressed.
const GZIP_JOINTS: [u8; 65] = [
    31, 139, 8, 0, 0, 0, 0, 0, 0, 3, 203, 73, 77, 55, 212, 43, 201, 72, 45, 73, 52, 140, 79, 73,
    77, 215, 201, 1, 241, 147, 140, 226, 115, 33, 44, 176, 140, 49, 66, 6, 204, 55, 1, 241, 185,
    140, 13, 116, 12, 244, 140, 116, 116, 65, 52, 23, 0, 190, 66, 250, 7, 71, 0, 0, 0,
];

#[test]
fn a_gzip_compressed_input_is_named_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("joints.csv.gz");
    std::fs::write(&table, GZIP_JOINTS).unwrap();
    let model = dir.path().join("model.json.gz");
    std::fs::write(&model, GZIP_JOINTS).unwrap();
    let axis = dir.path().join("axis.json.gz");
    std::fs::write(&axis, GZIP_JOINTS).unwrap();
    let sweep = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/plot_sweep_revolute.csv"
    );
    let fit = format!("{sweep},{}", axis.display());
    let cases: Vec<(String, assert_cmd::Command)> = vec![
        (table.display().to_string(), {
            let mut c = bin();
            c.args(["fk", "-m", MODEL, "--legs", "leg1"]).arg(&table);
            c
        }),
        ("<stdin>".to_string(), {
            let mut c = bin();
            c.args(["fk", "-m", MODEL, "--legs", "leg1"])
                .write_stdin(GZIP_JOINTS.to_vec());
            c
        }),
        (model.display().to_string(), {
            let mut c = bin();
            c.args(["fk", "--legs", "leg1", "-m"])
                .arg(&model)
                .arg(&table);
            c
        }),
        (axis.display().to_string(), {
            let mut c = bin();
            c.args(["plot", "joint-fit", "--fit", &fit, "-o"])
                .arg(dir.path().join("fit.png"));
            c
        }),
    ];
    for (name, cmd) in cases {
        let err = fails(cmd, 1);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains(&format!("{name}: gzip-compressed: decompress it first")),
            "{err}"
        );
        assert!(err.contains("zcat"), "{err}");
    }
    assert_eq!(
        entries(dir.path()),
        ["axis.json.gz", "joints.csv.gz", "model.json.gz"]
    );
}

#[test]
fn messages_name_the_line_after_comment_blank_and_crlf_lines() {
    let header = "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg";
    let cases = [
        format!("{header}\n0,0,0,0\n# a comment\nx,0,0,0\n"),
        format!("# before the header\n{header}\n# after it\n\n0,0,0,0\n# one\n# two\nx,0,0,0"),
        format!("{header}\r\n0,0,0,0\r\n# a comment\r\n\r\nx,0,0,0\r\n"),
        format!("{header}\n0,0,\"0\n\",0\n\nx,0,0,0\n"),
    ];
    for text in cases {
        // the line the bad cell is on, counted here
        let line = text.lines().position(|l| l.starts_with("x,")).unwrap() + 1;
        let err = fails(
            bin()
                .args(["fk", "-m", MODEL, "--legs", "leg1"])
                .write_stdin(text.clone()),
            1,
        );
        assert!(
            err.contains(&format!("<stdin>, line {line}, 'leg1.theta1_deg'")),
            "line {line} of {text:?}: {err}"
        );
    }
    // a short row and a duplicate column after comments
    let err = fails(
        bin()
            .args(["fk", "-m", MODEL, "--legs", "leg1"])
            .write_stdin(format!("{header}\n# c\n\n0,0\n")),
        1,
    );
    assert!(err.contains("line 4: row has 2 fields"), "{err}");
    let err = fails(
        bin()
            .args(["fk", "-m", MODEL, "--legs", "leg1"])
            .write_stdin("# c\n# d\nleg1.theta1_deg,leg1.theta1_deg\n"),
        1,
    );
    assert!(
        err.contains("line 3, 'leg1.theta1_deg': duplicate"),
        "{err}"
    );
}

#[test]
fn bad_tables_name_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str, &str)] = &[
        ("empty.csv", "", "empty input"),
        (
            "missing.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg\n0,0,0\n",
            "leg1.theta4_deg",
        ),
        (
            "dup.csv",
            "leg1.theta1_deg,leg1.theta1_deg\n0,0\n",
            "duplicate column",
        ),
        (
            "text.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n0,abc,0,0\n",
            "line 3, 'leg1.b2_m'",
        ),
        (
            "nan.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\nNaN,0,0,0\n",
            "finite number",
        ),
        (
            "inf.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,inf,0,0\n",
            "finite number",
        ),
        (
            "unit.csv",
            "leg1.theta1_furlong,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n",
            "unknown unit 'furlong'",
        ),
        (
            "wrongunit.csv",
            "leg1.theta1_m,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n",
            "measures length",
        ),
        (
            "ragged.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0\n",
            "line 2",
        ),
        (
            "limits.csv",
            "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n190,0,0,0\n",
            "line 3, 'leg1.theta1_deg': 190 deg is outside the joint limits 0..180 deg",
        ),
    ];
    for (name, text, expected) in cases {
        let input = write(dir.path(), name, text);
        let output = dir.path().join(format!("{name}.out"));
        let err = fails(
            bin()
                .args(["fk", "-m", MODEL, "--legs", "leg1", "-o"])
                .arg(&output)
                .arg(&input),
            1,
        );
        assert!(
            err.contains(expected) && err.contains(name),
            "{name}: {err}"
        );
        assert!(!output.exists(), "{name}: partial output left behind");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        cases.len(),
        "no temporary files left"
    );
    // Out-of-limit rows can be let through.
    let input = write(
        dir.path(),
        "lim.csv",
        "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n190,0,0,0\n",
    );
    let out = bin()
        .args(["fk", "-m", MODEL, "--legs", "leg1", "--limits", "warn"])
        .arg(&input)
        .output()
        .unwrap();
    assert!(out.status.success() && String::from_utf8_lossy(&out.stderr).contains("warning"));
}

#[test]
fn bad_models_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let good: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut m = good.clone();
        f(&mut m);
        m.to_string()
    };
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unknown.json",
            edit(&|m| m["legs"][0]["joints"][0]["colour"] = "red".into()),
            "'legs[0].joints[0].colour': unknown key",
        ),
        (
            "nounit.json",
            edit(&|m| {
                let j = m["legs"][1]["joints"][1].as_object_mut().unwrap();
                let v = j.remove("a_m").unwrap();
                j.insert("a".into(), v);
            }),
            "'legs[1].joints[1].a': no unit",
        ),
        (
            "rot.json",
            edit(&|m| m["legs"][2]["base"]["rotation"][0][0] = 0.5.into()),
            "'legs[2].base.rotation': not a rotation",
        ),
        (
            "limits.json",
            edit(&|m| m["legs"][0]["joints"][0]["min_deg"] = 200.0.into()),
            "limits are reversed",
        ),
        (
            "cons.json",
            edit(&|m| m["constraints"][0]["terms"][0]["joint"] = "leg9.theta1".into()),
            "unknown joint 'leg9.theta1'",
        ),
        (
            "format.json",
            edit(&|m| m["format"] = "something/2".into()),
            "'format'",
        ),
        ("syntax.json", "{\"format\": ".to_string(), "syntax.json"),
    ];
    let input = write(
        dir.path(),
        "j.csv",
        "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n",
    );
    for (name, text, expected) in &cases {
        let model = write(dir.path(), name, text);
        let err = fails(bin().args(["fk", "-m"]).arg(&model).arg(&input), 1);
        assert!(
            err.contains(expected) && err.contains(name),
            "{name}: {err}"
        );
    }
}

/// Writes a copy of the nominal model with `edit` applied and returns `fk`'s failure on it.
fn model_refused(edit: impl Fn(&mut serde_json::Value), needles: &[&str]) {
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    edit(&mut m);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m.json");
    std::fs::write(&file, m.to_string()).unwrap();
    let out = bin()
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
        let mut c = bin();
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
