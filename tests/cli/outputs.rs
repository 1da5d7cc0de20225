//! Behaviours the README promises that no other command test checked for their effect: output
//! files left as they were by a failed run and written together or not at all, line numbers
//! after comment and blank lines, quintic samples at via points off the sample grid, and the
//! flags `--summary-only`, `--via-velocity zero`, via velocity columns, `--joint-column`,
//! `--start`, `--centre-m` and `ik | head`, each against a value computed here.

#[path = "identify_support/truth.rs"]
mod support;
#[path = "plot_support/svg.rs"]
mod svg;

#[path = "cli_support/mod.rs"]
mod cli_support;

use assert_cmd::Command;
use cli_support::{MODEL, bin, entries, runs};
use std::path::Path;

/// Runs a command that must fail with `code`; its stderr.
fn fails(cmd: &mut Command, code: i32) -> String {
    let out = cmd.output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(code),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stderr).unwrap()
}

/// A CSV text as its header and numeric rows.
fn table(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The values of column `name` of a CSV text.
fn column(text: &str, name: &str) -> Vec<f64> {
    let (h, rows) = table(text);
    let i = h
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name} in {h:?}"));
    rows.iter().map(|r| r[i]).collect()
}

#[test]
fn a_failed_run_leaves_the_existing_output_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("poses.csv");
    std::fs::write(&out, "an earlier result\n").unwrap();
    // the bad cell is in the 40,000th row, after the first block has been computed and written
    let mut input = String::from("leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n");
    input += &"10,0.1,-10,0\n".repeat(39_999);
    input += "10,oops,-10,0\n";
    let err = fails(
        bin()
            .args(["fk", "-m", MODEL, "--legs", "leg1", "-o"])
            .arg(&out)
            .write_stdin(input),
        1,
    );
    assert!(
        err.contains("line 40001") && err.contains("'oops'"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "an earlier result\n"
    );
    assert_eq!(entries(dir.path()), ["poses.csv"]);
}

/// Runs `cmd`, whose last output path is a folder, and checks that it fails and that none of
/// `outputs` (files of an earlier run, holding "earlier") changed, nor any file appeared.
fn none_written(cmd: &mut Command, dir: &Path, outputs: &[&str]) {
    for o in outputs {
        std::fs::write(dir.join(o), "earlier\n").unwrap();
    }
    let before = entries(dir);
    let err = fails(cmd, 1);
    assert!(err.contains("is a folder"), "{err}");
    for o in outputs {
        assert_eq!(
            std::fs::read_to_string(dir.join(o)).unwrap(),
            "earlier\n",
            "{o}"
        );
    }
    assert_eq!(entries(dir), before);
}

#[test]
fn the_outputs_of_one_run_are_written_together_or_not_at_all() {
    // workspace: the point table and the summary
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("summary.json")).unwrap();
    none_written(
        bin()
            .args([
                "workspace",
                "-m",
                MODEL,
                "--legs",
                "leg1",
                "--steps",
                "4",
                "-o",
            ])
            .arg(d.join("points.csv"))
            .arg("--summary")
            .arg(d.join("summary.json")),
        d,
        &["points.csv"],
    );
    // synth: the sweep tables, the tool samples and the home row
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("leg1.home.csv")).unwrap();
    let sweeps = [
        "leg1.theta1.csv",
        "leg1.b2.csv",
        "leg1.theta3.csv",
        "leg1.theta4.csv",
        "leg1.tool.csv",
    ];
    none_written(
        bin()
            .args(["synth", "-m", MODEL, "--leg", "leg1", "--out-dir"])
            .arg(d),
        d,
        &sweeps,
    );
    // the same run with a writable folder writes all six
    std::fs::remove_dir(d.join("leg1.home.csv")).unwrap();
    runs(
        bin()
            .args(["synth", "-m", MODEL, "--leg", "leg1", "--out-dir"])
            .arg(d),
    );
    for f in sweeps.iter().chain(&["leg1.home.csv"]) {
        assert!(
            std::fs::read_to_string(d.join(f)).unwrap().lines().count() > 1,
            "{f}"
        );
    }
    // extract-dh --model: the wheel table, the model and the report, from noise-free legs
    let legs: Vec<String> = ["leg1", "leg2", "leg3", "leg4"]
        .iter()
        .map(|l| identified_leg(d, l))
        .collect();
    std::fs::create_dir(d.join("report.json")).unwrap();
    none_written(
        bin()
            .args(["extract-dh", "--model"])
            .args(&legs)
            .args(["--nominal", MODEL, "--wheel-diff"])
            .arg(d.join("diff.csv"))
            .arg("-o")
            .arg(d.join("model.json"))
            .arg("--report")
            .arg(d.join("report.json")),
        d,
        &["diff.csv", "model.json"],
    );
}

/// A leg identified from noise-free sweeps into `dir`; the leg document's path.
fn identified_leg(dir: &Path, leg: &str) -> String {
    let model: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    let doc = model["legs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == leg)
        .unwrap();
    support::identify(dir, MODEL, doc, 0.0, 1);
    dir.join(format!("{leg}.json"))
        .to_string_lossy()
        .to_string()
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

/// The quintic from `start` to `end` (each position, velocity, acceleration) over `t` s, at
/// `s` (0..t): its six coefficients solved here in closed form.
fn quintic(start: [f64; 3], end: [f64; 3], t: f64, s: f64) -> f64 {
    let ([q0, v0, a0], [q1, v1, a1]) = (start, end);
    let h = q1 - q0;
    let c3 = (20.0 * h - (8.0 * v1 + 12.0 * v0) * t - (3.0 * a0 - a1) * t * t) / (2.0 * t.powi(3));
    let c4 = (-30.0 * h + (14.0 * v1 + 16.0 * v0) * t + (3.0 * a0 - 2.0 * a1) * t * t)
        / (2.0 * t.powi(4));
    let c5 = (12.0 * h - 6.0 * (v1 + v0) * t - (a0 - a1) * t * t) / (2.0 * t.powi(5));
    q0 + v0 * s + 0.5 * a0 * s * s + c3 * s.powi(3) + c4 * s.powi(4) + c5 * s.powi(5)
}

#[test]
fn quintic_via_points_off_the_sample_grid_get_no_extra_row() {
    // knot times in ms, so that the samples are counted here in integers
    let knots_ms: [i64; 5] = [10_000_273, 10_000_300, 10_000_400, 10_000_500, 10_000_512];
    let dir = tempfile::tempdir().unwrap();
    let via = dir.path().join("via.csv");
    let mut text = String::from("t_s,leg1.theta1_deg\n");
    for (i, k) in knots_ms.iter().enumerate() {
        text += &format!("{}.{:03},{}\n", k / 1000, k % 1000, 10 * i);
    }
    std::fs::write(&via, text).unwrap();
    let out = runs(
        bin()
            .args(["quintic", "--via"])
            .arg(&via)
            .args(["--rate-hz", "100"]),
    );
    // 100 Hz: every 10 ms from each knot, before the next one, then the last knot
    let mut want: Vec<i64> = Vec::new();
    for w in knots_ms.windows(2) {
        want.extend((w[0]..w[1]).step_by(10));
    }
    want.push(*knots_ms.last().unwrap());
    let got = column(&out, "t_s");
    assert_eq!(got.len(), want.len(), "{got:?}");
    for (g, w) in got.iter().zip(&want) {
        assert!((g - *w as f64 / 1e3).abs() < 1e-8, "{g} vs {w} ms");
    }
}

#[test]
fn via_velocity_zero_and_velocity_columns_shape_the_segments() {
    let dir = tempfile::tempdir().unwrap();
    let via = dir.path().join("via.csv");
    std::fs::write(&via, "t_s,leg1.theta1_deg\n0,0\n2,40\n4,100\n").unwrap();
    let run = |mode: &str| {
        runs(bin().args(["quintic", "--via"]).arg(&via).args([
            "--rate-hz",
            "4",
            "--via-velocity",
            mode,
        ]))
    };
    // zero: rest to rest on each segment, so each is the 3-4-5 polynomial of its own
    let zero = run("zero");
    let (t, q, v) = (
        column(&zero, "t_s"),
        column(&zero, "leg1.theta1_deg"),
        column(&zero, "leg1.theta1_deg_s"),
    );
    assert_eq!(t.len(), 17);
    for k in 0..t.len() {
        let (a, b, t0) = if t[k] < 2.0 {
            (0.0, 40.0, 0.0)
        } else {
            (40.0, 100.0, 2.0)
        };
        let want = quintic([a, 0.0, 0.0], [b, 0.0, 0.0], 2.0, t[k] - t0);
        assert!((q[k] - want).abs() < 1e-9, "t {}: {} vs {want}", t[k], q[k]);
    }
    assert_eq!(v[8], 0.0, "stops at the via point");
    // the default does not stop there: the mean of the slopes, (20 + 30) / 2 deg/s
    let heuristic = run("heuristic");
    assert!((column(&heuristic, "leg1.theta1_deg_s")[8] - 25.0).abs() < 1e-9);
    // a velocity column sets it, and the segments are the quintics with those end rates
    std::fs::write(
        &via,
        "t_s,leg1.theta1_deg,leg1.theta1_deg_s\n0,0,5\n2,40,-10\n4,100,0\n",
    )
    .unwrap();
    let given = run("zero");
    let (t, q, v) = (
        column(&given, "t_s"),
        column(&given, "leg1.theta1_deg"),
        column(&given, "leg1.theta1_deg_s"),
    );
    assert_eq!((v[0], v[8], v[16]), (5.0, -10.0, 0.0));
    for k in 0..t.len() {
        let want = if t[k] < 2.0 {
            quintic([0.0, 5.0, 0.0], [40.0, -10.0, 0.0], 2.0, t[k])
        } else {
            quintic([40.0, -10.0, 0.0], [100.0, 0.0, 0.0], 2.0, t[k] - 2.0)
        };
        assert!((q[k] - want).abs() < 1e-9, "t {}: {} vs {want}", t[k], q[k]);
    }
}

#[test]
fn summary_only_writes_the_summary_of_the_points_it_does_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let d = |f: &str| dir.path().join(f);
    let args = ["workspace", "-m", MODEL, "--samples", "3000", "--seed", "5"];
    runs(
        bin()
            .args(args)
            .arg("-o")
            .arg(d("points.csv"))
            .arg("--summary")
            .arg(d("full.json")),
    );
    let printed = runs(
        bin()
            .args(args)
            .arg("--summary-only")
            .arg("--summary")
            .arg(d("only.json")),
    );
    assert_eq!(printed, "", "no point table");
    let only: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d("only.json")).unwrap()).unwrap();
    // the extents, from the points the other run wrote
    let points = std::fs::read_to_string(d("points.csv")).unwrap();
    let lines: Vec<Vec<&str>> = points
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(lines.len(), 4 * 3000);
    for (k, axis) in ["x_m", "y_m", "z_m"].iter().enumerate() {
        let v: Vec<f64> = lines.iter().map(|l| l[k + 1].parse().unwrap()).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(only["extent"][axis][0].as_f64().unwrap(), lo, "{axis}");
        assert_eq!(only["extent"][axis][1].as_f64().unwrap(), hi, "{axis}");
        let leg1: Vec<f64> = lines
            .iter()
            .filter(|l| l[0] == "leg1")
            .map(|l| l[k + 1].parse().unwrap())
            .collect();
        let hi1 = leg1.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(only["legs"]["leg1"][axis][1].as_f64().unwrap(), hi1);
    }
    assert_eq!(
        std::fs::read_to_string(d("only.json")).unwrap(),
        std::fs::read_to_string(d("full.json")).unwrap()
    );
}

#[test]
fn joint_column_chooses_the_values_that_sign_the_axis() {
    // a quarter arc counter-clockwise about +z, in increasing `a_deg`; `q_deg` decreases along it
    let mut text = String::from("q_deg,a_deg,x_m,y_m,z_m\n");
    for i in 0..20 {
        let a = 90.0 * i as f64 / 19.0;
        let (s, c) = a.to_radians().sin_cos();
        text += &format!(
            "{},{a},{},{},0.3\n",
            100.0 - a,
            0.1 + 0.2 * c,
            -0.2 + 0.2 * s
        );
    }
    let direction = |extra: &[&str]| -> Vec<f64> {
        let out = runs(bin().arg("fit-joint").args(extra).write_stdin(text.clone()));
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        serde_json::from_value(v["direction"].clone()).unwrap()
    };
    // right-hand rule about the increasing joint value
    let by_a = direction(&["--joint-column", "a"]);
    assert!((by_a[2] - 1.0).abs() < 1e-12, "{by_a:?}");
    let by_q = direction(&[]);
    assert!((by_q[2] + 1.0).abs() < 1e-12, "{by_q:?}");
}

#[test]
fn odometry_start_pose_places_and_turns_the_path() {
    // 0.1 m/s forward (base y) for 2 s, and a quarter turn in place over the next 2 s
    let twists = "t_s,vx_m_s,vy_m_s,omega_deg_s\n0,0,0.1,0\n2,0,0,45\n4,0,0,0\n";
    let run = |start: &str| {
        runs(
            bin()
                .args(["maneuverability", "odometry", "-m", MODEL])
                .args(["--theta1-deg", "30", "--b2-m", "0.2"])
                .arg(format!("--start={start}"))
                .write_stdin(twists),
        )
    };
    let out = run("-1,2,90");
    let (x, y, h) = (
        column(&out, "x_m"),
        column(&out, "y_m"),
        column(&out, "heading_deg"),
    );
    // heading 90 deg turns the base's forward y axis to the inertial -x
    let want = [(-1.0, 2.0, 90.0), (-1.2, 2.0, 90.0), (-1.2, 2.0, 180.0)];
    for (k, (wx, wy, wh)) in want.iter().enumerate() {
        assert!(
            (x[k] - wx).abs() < 1e-12 && (y[k] - wy).abs() < 1e-12,
            "row {k}: {} {} vs {wx} {wy}",
            x[k],
            y[k]
        );
        let dh = (h[k] - wh + 180.0).rem_euclid(360.0) - 180.0;
        assert!(dh.abs() < 1e-9, "row {k}: heading {} vs {wh}", h[k]);
    }
}

#[test]
fn centre_m_turns_the_wheels_about_the_given_point() {
    let config = ["--theta1-deg", "30", "--b2-m", "0.2"];
    let report = runs(
        bin()
            .args(["maneuverability", "analyze", "-m", MODEL])
            .args(config),
    );
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    let (c, omega) = ([1.0, 0.5], 30f64.to_radians());
    let out = runs(
        bin()
            .args(["maneuverability", "ik", "-m", MODEL])
            .args(config)
            .arg("--centre-m=1,0.5")
            .write_stdin("vx_m_s,vy_m_s,omega_deg_s\n0,0,30\n"),
    );
    for w in report["wheels"].as_array().unwrap() {
        let name = w["name"].as_str().unwrap();
        let p = [w["x_m"].as_f64().unwrap(), w["y_m"].as_f64().unwrap()];
        // a rotation about c: the wheel moves at omega z x (p - c)
        let want = [-omega * (p[1] - c[1]), omega * (p[0] - c[0])];
        let speed = column(&out, &format!("{name}.speed_m_s"))[0];
        // the rolling direction: heading = 180 deg - theta4 for this model
        let heading = (180.0 - column(&out, &format!("{name}.theta4_deg"))[0]).to_radians();
        let got = [speed * heading.cos(), speed * heading.sin()];
        for k in 0..2 {
            assert!(
                (got[k] - want[k]).abs() < 1e-12,
                "{name}: {got:?} vs {want:?}"
            );
        }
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
fn drain_floor_z_m_places_the_drain_floor() {
    let dir = tempfile::tempdir().unwrap();
    let points = dir.path().join("points.csv");
    // three points; the lowest at z = -0.3 m
    let xz = [(-0.5, -0.3), (0.5, 0.2), (0.0, -0.1)];
    let mut text = String::from("x_m,y_m,z_m\n");
    for (x, z) in xz {
        text += &format!("{x},0,{z}\n");
    }
    std::fs::write(&points, text).unwrap();
    let floor = |extra: &[&str]| -> (f64, f64) {
        let svg = dir.path().join("drain.svg");
        runs(
            bin()
                .args(["plot", "workspace"])
                .arg(&points)
                .args(["--drain-m", "1.5,0.4,0.8", "--psi-deg", "10", "-o"])
                .arg(&svg)
                .args(extra),
        );
        let svg = std::fs::read_to_string(&svg).unwrap();
        // the pixel positions of the points give the picture's (x, z) -> pixel map
        let c: Vec<(f64, f64)> = svg::elements(&svg, "circle")
            .iter()
            .filter(|e| e.contains("r="))
            .filter_map(|e| Some((svg::attr(e, "cx")?, svg::attr(e, "cy")?)))
            .collect();
        assert_eq!(c.len(), 3, "{svg}");
        let to_x = |px: f64| xz[0].0 + (px - c[0].0) / (c[1].0 - c[0].0) * (xz[1].0 - xz[0].0);
        let to_z = |py: f64| xz[0].1 + (py - c[0].1) / (c[1].1 - c[0].1) * (xz[1].1 - xz[0].1);
        // the drain: one black line of 8 points, walls, pavements and the channel's notch
        let drain: Vec<Vec<(f64, f64)>> = svg::elements(&svg, "polyline")
            .into_iter()
            .filter(|e| e.contains("stroke-width=\"2\""))
            .map(svg::points)
            .collect();
        assert_eq!(drain.len(), 1, "{svg}");
        let p = &drain[0];
        assert_eq!(p.len(), 8);
        // the inner end of the left pavement, (-w/2, floor)
        (to_x(p[2].0), to_z(p[2].1))
    };
    // 2 px at the picture's scale (about 640 px/m)
    let tol = 3e-3;
    let (x, z) = floor(&[]);
    assert!(
        (x + 0.2).abs() < tol && (z + 0.3).abs() < tol,
        "{x} {z}: at the lowest point"
    );
    let (x, z) = floor(&["--drain-floor-z-m", "-0.5"]);
    assert!((x + 0.2).abs() < tol && (z + 0.5).abs() < tol, "{x} {z}");
}
