//! One command line for every subcommand: time columns in any unit, values the model refuses,
//! duplicate JSON keys, 1-based rows, negative list values, exit codes, quoted cells.

use crate::support::{MODEL, STANCE, bin, config, drain_stance, fails, runs, write};
use std::path::Path;

fn column(table: &str, name: &str) -> Vec<String> {
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap_or_else(|| {
        panic!("no column {name} in {header:?}");
    });
    lines
        .map(|l| l.split(',').nth(i).unwrap().to_string())
        .collect()
}

/// A constrained joint table for leg 1 with the time column `time` and its values.
fn leg1_table(time: &str, times: &[&str]) -> String {
    let mut t = format!("{time},leg1.theta1_deg,leg1.b2_m,leg1.theta4_deg\n");
    for (k, v) in times.iter().enumerate() {
        t.push_str(&format!("{v},{},0.2,0\n", 10 * k));
    }
    t
}

#[test]
fn a_time_column_in_any_unit_is_written_as_seconds() {
    // (unit, values as written, the same instants in s)
    let cases = [
        ("t_ms", ["0", "1500"], ["0", "1.5"]),
        ("t_us", ["0", "2500000"], ["0", "2.5"]),
        ("t_ns", ["0", "1500000000"], ["0", "1.5"]),
        ("t_min", ["0", "2"], ["0", "120"]),
        ("t_s", ["0", "0.25"], ["0", "0.25"]),
    ];
    for (unit, written, seconds) in cases {
        let table = leg1_table(unit, &written);
        for args in [
            vec!["fk", "-m", MODEL, "--constrained", "--legs", "leg1"],
            vec!["maneuverability", "sweep", "-m", MODEL],
        ] {
            let input = if args[0] == "fk" {
                table.clone()
            } else {
                // sweep reads every leg's independent joints
                let stance = std::fs::read_to_string(STANCE).unwrap();
                let mut lines: Vec<String> = stance.lines().take(3).map(str::to_string).collect();
                lines[0] = lines[0].replacen("t_s", unit, 1);
                for (l, w) in lines[1..].iter_mut().zip(written) {
                    let rest = l.split_once(',').unwrap().1.to_string();
                    *l = format!("{w},{rest}");
                }
                lines.join("\n") + "\n"
            };
            let out = runs(bin().args(&args).write_stdin(input));
            assert_eq!(column(&out, "t_s"), seconds, "{unit} in {args:?}");
        }
    }
}

#[test]
fn a_time_cell_that_is_not_a_finite_number_is_refused() {
    for bad in ["abc", "NaN", "1e400", "inf"] {
        let table = leg1_table("t_s", &["0", bad]);
        let err = fails(
            bin()
                .args(["fk", "-m", MODEL, "--constrained", "--legs", "leg1"])
                .write_stdin(table),
            1,
        );
        assert!(err.contains("line 3, 't_s'") && err.contains(bad), "{err}");
    }
    let err = fails(
        bin()
            .args(["fk", "-m", MODEL, "--constrained", "--legs", "leg1"])
            .write_stdin(leg1_table("t_fortnight", &["0"])),
        1,
    );
    assert!(err.contains("unknown unit 'fortnight'"), "{err}");
}

/// The limits of every joint of the model file, read from the JSON itself (deg or m).
fn limits() -> Vec<(String, f64, f64)> {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    let mut out = Vec::new();
    for leg in m["legs"].as_array().unwrap() {
        for j in leg["joints"].as_array().unwrap() {
            let name = j["name"].as_str().unwrap();
            let (lo, hi, unit) = match j.get("min_deg") {
                Some(lo) => (lo, &j["max_deg"], "deg"),
                None => (&j["min_m"], &j["max_m"], "m"),
            };
            out.push((
                format!("{}.{name}_{unit}", leg["name"].as_str().unwrap()),
                lo.as_f64().unwrap(),
                hi.as_f64().unwrap(),
            ));
        }
    }
    out
}

#[test]
fn workspace_on_a_slope_samples_only_within_the_limits() {
    let limits = limits();
    for args in [
        vec!["--samples", "4000"],
        vec!["--steps", "5"],
        vec!["--samples", "4000", "--fix", "leg1.b2_m=0.3"],
    ] {
        let out = runs(
            bin()
                .args(["workspace", "-m", MODEL, "--constrained", "--psi-deg", "10"])
                .args(&args),
        );
        let mut lines = out.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let mut rows = 0;
        for l in lines {
            let cells: Vec<&str> = l.split(',').collect();
            for (h, v) in header.iter().zip(&cells).skip(4) {
                let full = format!("{}.{h}", cells[0]);
                let (_, lo, hi) = limits.iter().find(|(n, ..)| *n == full).unwrap();
                let v: f64 = v.parse().unwrap();
                let tol = 1e-9 * (hi - lo);
                assert!(
                    v >= lo - tol && v <= hi + tol,
                    "{full} = {v} outside {lo}..{hi}"
                );
            }
            rows += 1;
        }
        assert!(rows > 0);
    }
    // a slope no configuration meets is refused, naming the joints
    let err = fails(
        bin().args([
            "workspace",
            "-m",
            MODEL,
            "--constrained",
            "--psi-deg",
            "200",
            "--steps",
            "3",
        ]),
        1,
    );
    assert!(err.contains("theta1") && err.contains("theta3"), "{err}");
}

#[test]
fn workspace_fix_is_checked_like_fk() {
    let err = fails(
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
    assert!(err.contains("outside the joint limits"), "{err}");
    let err = fails(
        bin().args([
            "workspace",
            "-m",
            MODEL,
            "--constrained",
            "--steps",
            "2",
            "--fix",
            "leg2.theta1_deg=-10",
        ]),
        2,
    );
    assert!(err.contains("set by a constraint"), "{err}");
}

#[test]
fn maneuverability_refuses_what_its_planar_model_cannot_answer() {
    let err = fails(config("analyze").args(["--psi-deg", "10"]), 2);
    assert!(err.contains("planar"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let mut cmds = String::from("t_s");
    for l in 1..=4 {
        cmds.push_str(&format!(",leg{l}.theta4_deg,leg{l}.speed_m_s"));
    }
    cmds.push_str("\n0,400,0.1,90,0.1,90,0.1,90,0.1\n");
    let p = write(dir.path(), "cmds.csv", &cmds);
    let err = fails(config("fk").args([p.to_str().unwrap()]), 1);
    assert!(
        err.contains("line 2, 'leg1.theta4_deg'") && err.contains("outside the joint limits"),
        "{err}"
    );
}

#[test]
fn quintic_refuses_what_it_cannot_write_and_reads_accelerations() {
    let err = fails(
        bin().args([
            "quintic",
            "-j",
            "leg1.theta1_deg=0:90",
            "--duration-s",
            "1e-200",
        ]),
        1,
    );
    assert!(err.contains("too short"), "{err}");
    let err = fails(
        bin().args([
            "quintic",
            "-j",
            "leg1.theta1_deg=0:90",
            "-j",
            "leg1.theta1_rad=0:1",
            "--duration-s",
            "1",
        ]),
        2,
    );
    assert!(err.contains("twice"), "{err}");
    // an acceleration column at the via points is the acceleration there
    let dir = tempfile::tempdir().unwrap();
    let via = write(
        dir.path(),
        "via.csv",
        "t_s,leg1.theta1_deg,leg1.theta1_deg_s,leg1.theta1_deg_s2\n0,0,0,0\n1,10,5,-7\n2,30,0,0\n",
    );
    let out = runs(bin().args(["quintic", "--via", via.to_str().unwrap(), "--rate-hz", "4"]));
    let t = column(&out, "t_s");
    let a = column(&out, "leg1.theta1_deg_s2");
    let k = t.iter().position(|t| t == "1").unwrap();
    assert!(
        (a[k].parse::<f64>().unwrap() + 7.0).abs() < 1e-9,
        "{}",
        a[k]
    );
}

#[test]
fn json_with_a_key_twice_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let model = std::fs::read_to_string(MODEL).unwrap();
    let twice = model.replacen(
        "\"wheel_radius_m\": 0.035,",
        "\"wheel_radius_m\": 0.035, \"wheel_radius_m\": 0.05,",
        1,
    );
    assert_ne!(twice, model, "the model file has a wheel_radius_m key");
    let p = write(dir.path(), "twice.json", &twice);
    let err = fails(
        bin()
            .args(["fk", "-m", p.to_str().unwrap(), STANCE])
            .arg("--constrained"),
        1,
    );
    assert!(err.contains("duplicate key 'wheel_radius_m'"), "{err}");
}

#[test]
fn rows_are_counted_from_one_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let err = fails(
        bin().args([
            "maneuverability",
            "analyze",
            "-m",
            MODEL,
            "--config",
            STANCE,
            "--row",
            "0",
        ]),
        2,
    );
    assert!(err.contains("--row"), "{err}");
    // plot wheels --row 1 is the first data row: a table with one row draws with --row 1
    let report = runs(&mut config("analyze"));
    let report = write(dir.path(), "report.json", &report);
    let twist = write(
        dir.path(),
        "twist.csv",
        "vx_m_s,vy_m_s,omega_deg_s\n0,0.2,0\n",
    );
    let cmds = runs(config("ik").args([twist.to_str().unwrap()]));
    let cmds = write(dir.path(), "cmds.csv", &cmds);
    let png = dir.path().join("w.png");
    let wheels = |row: &str| {
        let mut c = bin();
        c.args(["plot", "wheels", report.to_str().unwrap(), "--commands"])
            .arg(&cmds)
            .args(["--row", row, "-o", png.to_str().unwrap()]);
        c
    };
    runs(&mut wheels("1"));
    let err = fails(&mut wheels("2"), 1);
    assert!(
        err.contains("row 2 asked for, the table has 1 data rows"),
        "{err}"
    );
    fails(&mut wheels("0"), 2);
}

#[test]
fn negative_values_need_no_equals_sign() {
    for (flag, value) in [
        ("--icr-m", "-1.5,0"),
        ("--heading-deg", "-90,90,90,60"),
        ("--beta-deg", "-10,10,10,10"),
    ] {
        let spaced = runs(config("analyze").args([flag, value]));
        let joined = runs(config("analyze").arg(format!("{flag}={value}")));
        assert_eq!(spaced, joined, "{flag} {value}");
    }
    let twist = "t_s,vx_m_s,vy_m_s,omega_deg_s\n0,0,0.1,0\n1,0,0.1,0\n";
    let with = |extra: &[&str]| runs(config("odometry").args(extra).write_stdin(twist));
    let out = with(&["--start", "-1,0,0"]);
    assert_eq!(column(&out, "x_m"), ["-1", "-1"]);
    assert_eq!(with(&["--start=-1,0,0"]), out);
}

#[test]
fn an_unknown_leg_is_a_usage_error() {
    for args in [
        vec!["fk", "-m", MODEL, "--legs", "leg9", STANCE],
        vec!["workspace", "-m", MODEL, "--legs", "leg9", "--steps", "2"],
    ] {
        let err = fails(bin().args(&args), 2);
        assert!(err.contains("unknown leg 'leg9'"), "{err}");
    }
}

#[test]
fn messages_quote_a_long_cell_only_in_part_and_name_folders() {
    let long = "7".repeat(100_000) + "x";
    let table = leg1_table("t_s", &["0", &long]);
    let err = fails(
        bin()
            .args(["fk", "-m", MODEL, "--constrained", "--legs", "leg1"])
            .write_stdin(table),
        1,
    );
    assert!(err.len() < 400, "{} bytes: {}", err.len(), &err[..400]);
    assert!(err.contains("(100001 bytes)"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let err = fails(
        bin().args(["fk", "-m", dir.path().to_str().unwrap(), STANCE]),
        1,
    );
    assert!(err.contains("is a folder"), "{err}");
    let err = fails(
        bin().args([
            "fk",
            "-m",
            MODEL,
            "--constrained",
            dir.path().to_str().unwrap(),
        ]),
        1,
    );
    assert!(err.contains("is a folder"), "{err}");
}

#[test]
fn every_subcommand_takes_quiet_and_plot_takes_output() {
    runs(bin().args(["fk", "-q", "-m", MODEL, "--constrained", STANCE]));
    runs(bin().args(["quintic", "-q", "-j", "a_deg=0:1", "--duration-s", "1"]));
    let dir = tempfile::tempdir().unwrap();
    let fixture = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/plot_workspace.csv"
    );
    let mut drawn = Vec::new();
    for flag in ["-o", "--output", "--out"] {
        let png = dir.path().join(format!("w{flag}.png"));
        runs(bin().args([
            "plot",
            "workspace",
            fixture,
            "-q",
            flag,
            png.to_str().unwrap(),
        ]));
        drawn.push(std::fs::read(&png).unwrap());
    }
    // the three spellings are one option: the same picture, a PNG
    assert!(drawn[0].starts_with(b"\x89PNG\r\n\x1a\n"));
    assert!(drawn.iter().all(|d| *d == drawn[0]));
}

#[test]
fn quintic_warns_of_overshoot_and_offers_a_monotone_choice() {
    let dir = tempfile::tempdir().unwrap();
    // rising via points of a prismatic joint with a 0.48 m limit
    let via = write(
        dir.path(),
        "via.csv",
        "t_s,leg1.b2_m\n0,0\n1,0.1\n1.2,0.47\n3,0.48\n",
    );
    let run = |mode: &str| {
        let out = bin()
            .args([
                "quintic",
                "--via",
                via.to_str().unwrap(),
                "--rate-hz",
                "500",
            ])
            .args(["--via-velocity", mode])
            .output()
            .unwrap();
        assert!(out.status.success());
        (
            String::from_utf8(out.stdout).unwrap(),
            String::from_utf8(out.stderr).unwrap(),
        )
    };
    let (table, err) = run("heuristic");
    let b2: Vec<f64> = column(&table, "leg1.b2_m")
        .iter()
        .map(|v| v.parse().unwrap())
        .collect();
    let top = b2.iter().copied().fold(f64::MIN, f64::max);
    assert!(top > 0.48 + 1e-3, "the heuristic overshoots here: {top}");
    assert!(
        err.contains("warning: leg1.b2_m") && err.contains("monotone"),
        "{err}"
    );
    let (table, err) = run("monotone");
    assert_eq!(err, "");
    let b2: Vec<f64> = column(&table, "leg1.b2_m")
        .iter()
        .map(|v| v.parse().unwrap())
        .collect();
    // rising via points give a rising motion, ending exactly at the last one
    for w in b2.windows(2) {
        assert!(w[1] >= w[0] - 1e-15, "{} after {}", w[1], w[0]);
    }
    assert_eq!(*b2.last().unwrap(), 0.48);
    // and -q silences the warning
    let out = bin()
        .args(["quintic", "-q", "--via", via.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success() && out.stderr.is_empty());
}

/// The drain summary of `workspace --constrained --psi-deg 10` with `args`.
fn drain_summary(dir: &Path, args: &[String]) -> serde_json::Value {
    let summary = dir.join("s.json");
    runs(
        bin()
            .args(["workspace", "-m", MODEL, "--constrained", "--psi-deg", "10"])
            .args(["--drain-m", "1.5,0.4,0.8", "--summary-only", "--summary"])
            .arg(&summary)
            .args(args),
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    s["drain"].clone()
}

#[test]
fn the_drain_verdict_checks_each_contact_against_its_pavement() {
    let dir = tempfile::tempdir().unwrap();
    // the stance planner's configuration on this drain: every wheel on a pavement
    let row = dir.path().join("row.csv");
    let plan: serde_json::Value =
        serde_json::from_str(&runs(drain_stance().arg("--joint-table").arg(&row))).unwrap();
    let height = plan["trunk"]["z_m"].as_f64().unwrap();
    // workspace with every independent joint held there: one sample, which stands
    let text = std::fs::read_to_string(&row).unwrap();
    let (names, values) = text.split_once('\n').unwrap();
    // the independent joints: the columns of a constrained joint table
    let stance = std::fs::read_to_string(STANCE).unwrap();
    let independent: Vec<&str> = stance.lines().next().unwrap().split(',').skip(1).collect();
    let fixes = |nudge: f64| -> Vec<String> {
        names
            .split(',')
            .zip(values.trim().split(','))
            .filter(|(n, _)| independent.contains(n))
            .flat_map(|(n, v)| {
                let mut v: f64 = v.parse().unwrap();
                if n == "leg2.b2_m" {
                    v += nudge;
                }
                ["--fix".to_string(), format!("{n}={v}")]
            })
            .chain(["--steps".to_string(), "2".to_string()])
            .collect()
    };
    let d = drain_summary(dir.path(), &fixes(0.0));
    let verdict = d["verdict"].as_str().unwrap();
    assert!(verdict.starts_with("fits: 1 of 1 samples"), "{verdict}");
    assert!(
        verdict.contains("every wheel contact within 0.001 m of its pavement line"),
        "{verdict}"
    );
    let h = d["trunk_height_m"][0].as_f64().unwrap();
    assert!(
        (h - height).abs() < 1e-9,
        "{h} against the planner's {height}"
    );
    assert!(d["closest_m"].as_f64().unwrap() < 1e-9, "{d}");
    // leg 2 stretched by 5 mm: its wheel leaves the pavement line by more than 1 mm
    let d = drain_summary(dir.path(), &fixes(0.005));
    assert_eq!(d["fitting_samples"], 0, "{d}");
    let closest = d["closest_m"].as_f64().unwrap();
    assert!(closest > 0.001 && closest < 0.005, "{d}");
    assert!(
        d["verdict"]
            .as_str()
            .unwrap()
            .starts_with("does not fit: no sample stands on the drain"),
        "{d}"
    );
    // and a tolerance that takes it in
    let mut loose = fixes(0.005);
    loose.extend(["--drain-tolerance-m".into(), "0.005".into()]);
    assert_eq!(drain_summary(dir.path(), &loose)["fitting_samples"], 1);
}

#[test]
fn plot_writes_to_stdout_and_names_no_stdin_file() {
    let fixture = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/plot_workspace.csv"
    ))
    .unwrap();
    let png = bin()
        .args(["plot", "workspace", "-", "-o", "-"])
        .write_stdin(fixture.clone())
        .output()
        .unwrap();
    assert!(
        png.status.success(),
        "{}",
        String::from_utf8_lossy(&png.stderr)
    );
    assert_eq!(&png.stdout[..8], b"\x89PNG\r\n\x1a\n");
    let svg = runs(
        bin()
            .args(["plot", "workspace", "-", "-o", "-", "--format", "svg"])
            .write_stdin(fixture),
    );
    assert!(svg.starts_with("<svg"), "{}", &svg[..40]);
    let title = svg
        .lines()
        .find(|l| l.contains("Workspace"))
        .unwrap_or_default();
    assert_eq!(
        title.trim(),
        "Workspace",
        "the default title of a plot of stdin"
    );
}

/// A box in pixels: x, y of its top-left corner, width, height.
type Rect = (i64, i64, i64, i64);

/// The legend box and the data dots of a plot's SVG: `(x, y, width, height)` and dot centres
/// (the dots of the data are 2 px, the legend's own symbols larger).
fn legend_and_dots(svg: &str) -> (Rect, Vec<(i64, i64)>) {
    let attr = |tag: &str, name: &str| -> i64 {
        let at = tag.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        tag[at..].split('"').next().unwrap().parse().unwrap()
    };
    let tags: Vec<&str> = svg.split('<').collect();
    let legend = tags
        .iter()
        .find(|t| t.starts_with("rect ") && t.contains("opacity=\"0.85\""))
        .expect("a legend box");
    let dots = tags
        .iter()
        .filter(|t| t.starts_with("circle ") && t.contains(" r=\"2\""))
        .map(|t| (attr(t, "cx"), attr(t, "cy")))
        .collect();
    (
        (
            attr(legend, "x"),
            attr(legend, "y"),
            attr(legend, "width"),
            attr(legend, "height"),
        ),
        dots,
    )
}

#[test]
fn a_legend_covers_no_data() {
    // four legs' points on a grid over a 4:3 x-z rectangle, as the plotting area is, except
    // its lower-left corner: the upper-right corner, where legends used to go, is full
    let mut table = String::from("leg,x_m,y_m,z_m\n");
    for i in 0..40 {
        for k in 0..40 {
            let (x, z) = (1.33 * f64::from(i) / 39.0, f64::from(k) / 39.0);
            if x > 0.35 * 1.33 || z > 0.35 {
                table.push_str(&format!("leg{},{x},0,{z}\n", (i + k) % 4 + 1));
            }
        }
    }
    let svg = runs(
        bin()
            .args([
                "plot",
                "workspace",
                "-",
                "--plane",
                "xz",
                "-o",
                "-",
                "--format",
                "svg",
            ])
            .write_stdin(table),
    );
    let ((x, y, w, h), dots) = legend_and_dots(&svg);
    assert!(dots.len() > 1000);
    let under: Vec<_> = dots
        .iter()
        .filter(|&&(cx, cy)| cx >= x - 2 && cx <= x + w + 2 && cy >= y - 2 && cy <= y + h + 2)
        .collect();
    assert!(
        under.is_empty(),
        "legend at ({x}, {y}) {w}x{h} covers {under:?}"
    );
}
