//! Command tests of `tarantula maneuverability`, among them `odometry --start` and
//! `ik --centre-m` against closed forms.

use crate::support::{bin, column, runs};
use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;
use std::path::Path;

const MODEL: &str = "data/tarantula.json";

fn tarantula() -> Command {
    let mut c = bin();
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn man(args: &[&str]) -> Command {
    let mut c = tarantula();
    c.arg("maneuverability").args(args);
    c
}

/// Runs with `stdin`, expects success, returns stdout.
fn piped(args: &[&str], stdin: impl Into<Vec<u8>>) -> Vec<u8> {
    man(args)
        .write_stdin(stdin)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone()
}

fn json(args: &[&str]) -> Value {
    let out = man(args).assert().success().get_output().stdout.clone();
    serde_json::from_slice(&out).unwrap()
}

fn rows(text: &[u8]) -> Vec<Vec<String>> {
    String::from_utf8(text.to_vec())
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap()
}

/// Fails with exit 1 and a one-line message containing every `needle`.
fn fails(c: &mut Command, needles: &[&str]) {
    let out = c.assert().code(1).get_output().clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "'{n}' not in: {err}");
    }
}

#[test]
fn coordinated_steering_is_mobility_one_steerability_two() {
    let r = json(&[
        "analyze",
        "-m",
        MODEL,
        "--theta1-deg",
        "30",
        "--b2-m",
        "0.2",
        "--icr-m",
        "1.5,0.3",
    ]);
    assert_eq!(r["format"], "tarantula-maneuverability/1");
    assert_eq!(r["rank_c_s"], 2);
    assert_eq!(r["mobility"], 1);
    assert_eq!(r["steerability"], 2);
    assert_eq!(r["maneuverability"], 3);
    assert!((r["icr"]["x_m"].as_f64().unwrap() - 1.5).abs() < 1e-9);
    assert!((r["icr"]["y_m"].as_f64().unwrap() - 0.3).abs() < 1e-9);
    assert!(
        r["verdict"]
            .as_str()
            .unwrap()
            .starts_with("coordinated steering")
    );
    // Eq. 6 with the closed-form contact point of the legs
    let half_x = 0.0848 + 0.67 * 0.5;
    let w = &r["wheels"][0];
    assert!((w["x_m"].as_f64().unwrap() + half_x).abs() < 1e-12);
    assert!((w["l_m"].as_f64().unwrap() - half_x.hypot(0.14275)).abs() < 1e-12);
    let gamma = 0.14275f64.atan2(-half_x).to_degrees();
    assert!((w["gamma_deg"].as_f64().unwrap() - gamma).abs() < 1e-9);
    // Every wheel rolls square to its line from the ICR, all in the same sense of rotation
    // about it, and its steering joint is 180 deg - heading (data/tarantula.json), each checked
    // against the closed-form contact points (+-half_x, +-0.14275) rather than the report's.
    let mut senses = Vec::new();
    for (k, w) in r["wheels"].as_array().unwrap().iter().enumerate() {
        let x = if k == 0 || k == 3 { -half_x } else { half_x };
        let y = if k < 2 { 0.14275 } else { -0.14275 };
        let (dx, dy) = (x - 1.5, y - 0.3);
        let h = w["heading_deg"].as_f64().unwrap().to_radians();
        let (hx, hy) = (h.cos(), h.sin());
        assert!((dx * hx + dy * hy).abs() < 1e-9, "wheel {}", k + 1);
        senses.push((dx * hy - dy * hx).signum());
        let joint = w["steering_joint_deg"].as_f64().unwrap();
        let expected = (180.0 - h.to_degrees()).rem_euclid(360.0);
        let diff = (joint - expected).rem_euclid(360.0);
        assert!(
            diff.min(360.0 - diff) < 1e-9,
            "wheel {}: joint {joint}",
            k + 1
        );
    }
    assert!(senses.iter().all(|&s| s == senses[0]), "{senses:?}");
}

#[test]
fn inconsistent_steering_is_the_papers_zero_plus_three() {
    let r = json(&["analyze", "-m", MODEL, "--heading-deg", "0,40,-30,100"]);
    assert_eq!(r["rank_c_s"], 3);
    assert_eq!(r["mobility"], 0);
    assert_eq!(r["steerability"], 3);
    assert!(r["icr"].is_null());
    let v = r["verdict"].as_str().unwrap();
    assert!(v.contains("inconsistent") && v.contains("0 + 3"), "{v}");
}

#[test]
fn spin_in_place_on_a_square_base_keeps_rank_two() {
    // spin about the centre of the nominal (rectangular) base: the square case is a unit test
    let r = json(&["analyze", "-m", MODEL, "--icr-m", "0,0"]);
    let sv: Vec<f64> = r["singular_values_c_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(sv[2] < 1e-14 * sv[0], "{sv:?}");
    assert_eq!(r["rank_c_s"], 2);
}

#[test]
fn paper_trajectory_through_ik_and_odometry() {
    let twists = "t_s,vx_m_s,vy_m_s,omega_deg_s\n0,0,0.5,0\n8,0.5,0,0\n10,0,0,0\n";
    let cmds = piped(&["ik", "-m", MODEL], twists);
    let c = rows(&cmds);
    assert_eq!(c[0][1], "leg1.theta4_deg");
    // forward: every wheel at theta4 90 deg; then steered 90 deg to roll right
    assert_eq!(num(&c[1][1]), 90.0);
    assert_eq!(num(&c[2][1]), 180.0);
    // phi_dot = speed / radius
    assert!((num(&c[1][2]) - (0.5f64 / 0.035).to_degrees()).abs() < 1e-9);
    let poses = piped(&["odometry", "-m", MODEL], cmds);
    let p = rows(&poses);
    assert_eq!(p[0], ["t_s", "x_m", "y_m", "heading_deg"]);
    let last = &p[3];
    assert!((num(&last[1]) - 1.0).abs() < 1e-12 && (num(&last[2]) - 4.0).abs() < 1e-12);
    assert!(num(&last[3]).abs() < 1e-12);
}

#[test]
fn fk_recovers_the_twist_and_measures_slip() {
    let twists = "t_s,vx_m_s,vy_m_s,omega_rad_s\n0,0.1,0.2,0.3\n";
    let cmds = piped(&["ik", "-m", MODEL, "--theta1-deg", "10"], twists);
    let out = man(&["fk", "-m", MODEL, "--theta1-deg", "10"])
        .write_stdin(cmds.clone())
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let r = rows(&out);
    assert_eq!(
        r[0],
        ["t_s", "vx_m_s", "vy_m_s", "omega_deg_s", "residual_m_s"]
    );
    assert!((num(&r[1][1]) - 0.1).abs() < 1e-12 && (num(&r[1][2]) - 0.2).abs() < 1e-12);
    assert!((num(&r[1][3]) - 0.3f64.to_degrees()).abs() < 1e-9);
    assert!(num(&r[1][4]) < 1e-12);
    // turn one wheel by 20 deg: the wheels disagree and the residual shows it
    let mut c = rows(&cmds);
    c[1][1] = (num(&c[1][1]) + 20.0).to_string();
    let text: String = c.iter().map(|r| r.join(",") + "\n").collect();
    let out = piped(&["fk", "-m", MODEL, "--theta1-deg", "10"], text);
    assert!(num(&rows(&out)[1][4]) > 1e-3);
}

#[test]
fn sweep_rebuilds_the_base_per_configuration() {
    let table = "t_s,leg1.theta1_deg,leg1.b2_m,leg2.b2_m,leg3.b2_m,leg4.b2_m,leg1.theta4_deg,leg2.theta4_deg,leg3.theta4_deg,leg4.theta4_deg\n\
                 0,0,0,0,0,0,90,90,90,90\n1,30,0.2,0.2,0.2,0.2,90,90,90,90\n2,30,0.2,0.2,0.2,0.2,0,40,200,100\n";
    let out = piped(&["sweep", "-m", MODEL], table);
    let r = rows(&out);
    let col = |name: &str| r[0].iter().position(|h| h == name).unwrap();
    let l = col("leg1.l_m");
    assert!((num(&r[1][l]) - 0.0848f64.hypot(0.14275)).abs() < 1e-12);
    assert!((num(&r[2][l]) - (0.0848 + 0.67 * 0.5f64).hypot(0.14275)).abs() < 1e-12);
    let rank = col("rank_c_s");
    assert_eq!(
        (
            r[1][rank].as_str(),
            r[2][rank].as_str(),
            r[3][rank].as_str()
        ),
        ("2", "2", "3")
    );
    assert_eq!(r[1][col("maneuverability")], "3");
    assert_eq!(r[1][col("icr_x_m")], "");
}

#[test]
fn bad_configurations_exit_1() {
    fails(
        &mut man(&["analyze", "-m", MODEL, "--b2-m", "0.6"]),
        &["leg1.b2", "outside the joint limits", "--b2-m"],
    );
    fails(
        &mut man(&["analyze", "-m", MODEL, "--theta1-deg", "-10"]),
        &["leg1.theta1", "outside the joint limits"],
    );
}

#[test]
fn zero_wheel_radius_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(MODEL)).unwrap();
    let model = text.replace("\"wheel_radius_m\": 0.035", "\"wheel_radius_m\": 0");
    let path = dir.path().join("flat.json");
    std::fs::write(&path, model).unwrap();
    fails(
        man(&["ik", "-m", path.to_str().unwrap()])
            .write_stdin("vx_m_s,vy_m_s,omega_deg_s\n0,1,0\n"),
        &["flat.json", "wheel_radius_m", "must be positive"],
    );
}

#[test]
fn bad_tables_exit_1_without_partial_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmd.csv");
    let mut c = man(&["ik", "-m", MODEL, "-o", out.to_str().unwrap()]);
    c.write_stdin("t_s,vx_m_s,vy_m_s,omega_deg_s\n0,0,1,0\n1,0,NaN,0\n");
    fails(&mut c, &["<stdin>, line 3, 'vy_m_s'", "finite number"]);
    assert!(!out.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);

    // a steering table for three wheels
    let three = "leg1.theta4_deg,leg1.speed_m_s,leg2.theta4_deg,leg2.speed_m_s,leg3.theta4_deg,leg3.speed_m_s\n90,1,90,1,90,1\n";
    fails(
        man(&["fk", "-m", MODEL]).write_stdin(three),
        &["leg4.theta4_deg", "missing column"],
    );
    // and for five
    let five = "leg1.theta4_deg,leg1.speed_m_s,leg2.theta4_deg,leg2.speed_m_s,leg3.theta4_deg,leg3.speed_m_s,leg4.theta4_deg,leg4.speed_m_s,leg5.theta4_deg,leg5.speed_m_s\n90,1,90,1,90,1,90,1,90,1\n";
    fails(
        man(&["fk", "-m", MODEL]).write_stdin(five),
        &["'leg5.theta4_deg'", "not in the model, which has 4 wheels"],
    );
    fails(
        man(&["odometry", "-m", MODEL])
            .write_stdin("t_s,vx_m_s,vy_m_s,omega_deg_s\n1,0,1,0\n0,0,1,0\n"),
        &["line 3", "time goes backwards"],
    );
    fails(
        man(&["odometry", "-m", MODEL]).write_stdin("vx_m_s,vy_m_s,omega_deg_s\n0,1,0\n"),
        &["'t_s'", "missing column"],
    );
    fails(
        man(&["ik", "-m", MODEL]).write_stdin("vx_m_s,vy_m_s,omega\n0,1,0\n"),
        &["'omega'", "no unit"],
    );
}

#[test]
fn ik_reports_the_first_bad_row_of_a_long_table() {
    // rows are parsed in parallel blocks: the error must still be the first in file order
    let mut text = String::from("t_s,vx_m_s,vy_m_s,omega_deg_s\n");
    for i in 0..5000 {
        let vy = if i == 100 || i == 4000 { "x" } else { "0.5" };
        text.push_str(&format!("{i},0,{vy},0\n"));
    }
    fails(
        man(&["ik", "-m", MODEL]).write_stdin(text),
        &["<stdin>, line 102, 'vy_m_s'", "finite number, found 'x'"],
    );
}

#[test]
fn usage_errors_exit_2() {
    man(&[
        "analyze",
        "-m",
        MODEL,
        "--heading-deg",
        "0",
        "--beta-deg",
        "0",
    ])
    .assert()
    .code(2);
    // the values of an option are a mistake on the command line
    for (args, needles) in [
        (
            ["--heading-deg", "1,2,3"],
            ["--heading-deg", "3 values for 4 wheels"],
        ),
        (["--beta-deg", "NaN"], ["--beta-deg", "finite number"]),
    ] {
        let out = man(&["analyze", "-m", MODEL, args[0], args[1]])
            .assert()
            .code(2)
            .get_output()
            .clone();
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        for n in needles {
            assert!(err.contains(n), "'{n}' not in: {err}");
        }
    }
    man(&["ik", "-m", MODEL, "--max-speed-m-s", "0"])
        .write_stdin("vx_m_s,vy_m_s,omega_deg_s\n0,1,0\n")
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--max-speed-m-s"));
}

#[test]
fn ik_keeps_headings_at_rest_and_reverses_rather_than_turning_round() {
    let twists = "t_s,vx_m_s,vy_m_s,omega_deg_s\n0,0.5,0,0\n1,0,0,0\n2,0,-0.5,0\n3,0,0.5,0\n";
    // start with every wheel forward (theta4 90)
    let mut args = vec!["ik", "-m", MODEL];
    let start: Vec<String> = (1..=4)
        .map(|k| format!("--joint=leg{k}.theta4_deg=90"))
        .collect();
    args.extend(start.iter().map(String::as_str));
    let c = rows(&piped(&args, twists));
    let steer = |r: usize| num(&c[r][1]);
    let speed = |r: usize| num(&c[r][3]);
    // crab right: theta4 180 (90 deg of travel; reversed, theta4 0 is a tie: the direct one)
    assert_eq!((steer(1), speed(1)), (180.0, 0.5));
    // at rest the heading stays, speed 0
    assert_eq!((steer(2), speed(2)), (180.0, 0.0));
    // backwards: theta4 270 or, reversed, 90 - both 90 deg away: the direct one
    assert!((steer(3) - 270.0).abs() < 1e-9 && speed(3) == 0.5);
    // forward again: theta4 90 is 180 deg away, rolling backwards at 270 needs no turn
    assert!(
        (steer(4) - 270.0).abs() < 1e-9 && speed(4) == -0.5,
        "{:?}",
        c[4]
    );
}

#[test]
fn desaturation_scales_every_wheel_alike() {
    let twists = "vx_m_s,vy_m_s,omega_deg_s\n0,0.3,40\n";
    let free = rows(&piped(&["ik", "-m", MODEL], twists));
    let capped = rows(&piped(
        &["ik", "-m", MODEL, "--max-speed-m-s", "0.2"],
        twists,
    ));
    let speeds =
        |r: &Vec<Vec<String>>| -> Vec<f64> { (0..4).map(|k| num(&r[1][2 + 3 * k])).collect() };
    let (a, b) = (speeds(&free), speeds(&capped));
    let top = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(top > 0.2);
    for (x, y) in a.iter().zip(&b) {
        assert!((y - x * 0.2 / top).abs() < 1e-12);
    }
    for k in 0..4 {
        assert_eq!(free[1][3 * k], capped[1][3 * k], "steering unchanged");
    }
}

#[test]
fn configuration_from_a_joint_table_row_or_full_joint_values() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("q.csv");
    std::fs::write(
        &table,
        "leg1.theta1_deg,leg1.b2_m,leg2.b2_m,leg3.b2_m,leg4.b2_m,leg1.theta4_deg,leg2.theta4_deg,leg3.theta4_deg,leg4.theta4_deg\n\
         0,0,0,0,0,90,90,90,90\n30,0.2,0.2,0.2,0.2,90,90,90,90\n",
    )
    .unwrap();
    let from_row = json(&[
        "analyze",
        "-m",
        MODEL,
        "--config",
        table.to_str().unwrap(),
        "--row",
        "2",
    ]);
    let from_flags = json(&[
        "analyze",
        "-m",
        MODEL,
        "--theta1-deg",
        "30",
        "--b2-m",
        "0.2",
        "--steer-deg",
        "90",
    ]);
    assert_eq!(from_row["wheels"], from_flags["wheels"]);
    assert_eq!(from_row["rank_c_s"], 2);
    // every joint by value, constraints off: the same legs
    let mut args = vec!["analyze", "-m", MODEL, "--unconstrained"];
    let joints: Vec<String> = [
        ("leg1", 30.0),
        ("leg2", -30.0),
        ("leg3", -30.0),
        ("leg4", 30.0),
    ]
    .iter()
    .flat_map(|(l, t)| {
        [
            format!("--joint={l}.theta1_deg={t}"),
            format!("--joint={l}.theta3_deg={}", -t),
            format!("--joint={l}.b2_mm=200"),
            format!("--joint={l}.theta4_deg=90"),
        ]
    })
    .collect();
    args.extend(joints.iter().map(String::as_str));
    let full = json(&args);
    for k in 0..4 {
        for key in ["x_m", "y_m", "l_m"] {
            let (a, b) = (
                full["wheels"][k][key].as_f64().unwrap(),
                from_row["wheels"][k][key].as_f64().unwrap(),
            );
            assert!((a - b).abs() < 1e-12, "{key}: {a} {b}");
        }
    }
    let mut c = man(&[
        "analyze",
        "-m",
        MODEL,
        "--config",
        table.to_str().unwrap(),
        "--row",
        "3",
    ]);
    fails(&mut c, &["fewer data rows"]);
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
