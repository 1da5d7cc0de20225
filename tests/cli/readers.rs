//! What the readers refuse and how they say it: one message for a joint value outside its
//! limits in every command, rates and durations that must be positive, duplicate keys in
//! every JSON document, `-o/--output` for synth's folder.

#[path = "cli_support/mod.rs"]
mod cli_support;

use cli_support::{MODEL, bin, drain_stance, entries, fails, runs, write};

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
