//! Streams longer than one block (the row-wise commands read, compute and write 32,768 rows at a
//! time, overlapped): 100,000-row runs of `fk`, `maneuverability ik`, `maneuverability odometry`
//! and `quintic` agree row by row with the library or a closed form, and a bad row in the third
//! block is the one reported (by line) even when a later block has one too, with no output file
//! left behind.

use crate::support::bin;
use nalgebra::{Quaternion, UnitQuaternion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::Path;
use tarantula::fk::{self, Frame};
use tarantula::model::Model;
use tarantula::units::{deg, to_deg};
use tarantula::wheels::config::{self, Settings};
use tarantula::wheels::swerve::{self, Command as WheelCommand, Twist};
use tarantula::wheels::{Base, Pose};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
const ROWS: usize = 100_000;
/// Rows per block of the streaming commands.
const BLOCK: usize = tarantula::io::ROWS_PER_BLOCK;
/// A line in the third block (line 1 is the header), and later ones in the same block (in
/// another parallel task) and in the fourth.
const BAD_LINE: usize = 2 * BLOCK + 1 + 1234;
const LATER_BAD_LINES: [usize; 2] = [2 * BLOCK + 1 + 20_000, 3 * BLOCK + 1 + 7];

/// Writes `header` and `rows` (one line each) to `path`.
fn write_table(path: &Path, header: &str, rows: &[String]) {
    let mut text = String::with_capacity(rows.len() * 64);
    text.push_str(header);
    text.push('\n');
    for r in rows {
        text.push_str(r);
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

/// The header and numeric rows of a CSV file.
fn read_table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| {
            rec.unwrap()
                .iter()
                .map(|c| c.parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    (header, rows)
}

/// Replaces the cell `column` of data line `line` (1 = header) with `text`.
fn spoil(rows: &mut [String], line: usize, column: usize, text: &str) {
    let row = &mut rows[line - 2];
    let mut cells: Vec<&str> = row.split(',').collect();
    cells[column] = text;
    *row = cells.join(",");
}

/// Runs `args` expecting bad input: exit 1, one message naming `file` and `BAD_LINE` (not the
/// later bad line), and the output `out` of the previous, good run left as it was.
fn fails_at_bad_line(args: &[&str], file: &Path, column: &str, out: &Path) {
    let before = std::fs::read(out).unwrap();
    let assert = bin().args(args).assert().code(1);
    let err = String::from_utf8_lossy(&assert.get_output().stderr).into_owned();
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let name = file.file_name().unwrap().to_string_lossy();
    assert!(
        err.contains(&*name) && err.contains(&format!("line {BAD_LINE}")) && err.contains(column),
        "{err}"
    );
    for later in LATER_BAD_LINES {
        assert!(!err.contains(&format!("line {later}")), "{err}");
    }
    assert!(
        std::fs::read(out).unwrap() == before,
        "{} changed",
        out.display()
    );
    let siblings = std::fs::read_dir(out.parent().unwrap()).unwrap().count();
    assert_eq!(
        siblings,
        2,
        "a temporary file is left beside {}",
        out.display()
    );
}

/// A quaternion `[w, x, y, z]` in the README's form: w >= 0, and at a half turn (w zero up to
/// rounding) the first nonzero of x, y, z positive.
fn canonical(q: &[f64]) -> bool {
    match q.iter().find(|v| v.abs() > 1e-12) {
        Some(&lead) => lead > 0.0 && q[0] > -1e-12,
        None => false,
    }
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * (scale + b.abs())
}

#[test]
fn fk_of_100k_constrained_rows_matches_the_library_row_by_row() {
    let model = Model::load(MODEL).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("joints.csv");
    let out = dir.path().join("poses.csv");
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let header = "t_s,leg1.theta1_deg,leg1.b2_m,leg1.theta4_deg,leg2.b2_m,leg2.theta4_deg,\
                  leg3.b2_m,leg3.theta4_deg,leg4.b2_m,leg4.theta4_deg";
    let names: Vec<&str> = header.split(',').skip(1).collect();
    let values: Vec<Vec<f64>> = (0..ROWS)
        .map(|_| {
            names
                .iter()
                .map(|n| match n.rsplit_once('_').unwrap().1 {
                    "m" => rng.random_range(0.0..0.48),
                    _ if n.contains("theta1") => rng.random_range(0.0..180.0),
                    _ => rng.random_range(0.0..360.0),
                })
                .collect()
        })
        .collect();
    let mut rows: Vec<String> = values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let mut s = format!("{}", i as f64 * 0.01);
            for x in v {
                write!(s, ",{x}").unwrap();
            }
            s
        })
        .collect();
    write_table(&input, header, &rows);
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    bin()
        .args(["fk", "--model", MODEL, "--constrained", i, "-o", o])
        .assert()
        .success();
    let (got_header, got) = read_table(&out);
    assert_eq!(got_header.len(), 1 + 4 * 7);
    assert_eq!(got.len(), ROWS);
    let mut q = vec![0.0; model.joint_count()];
    for (r, (v, row)) in values.iter().zip(&got).enumerate() {
        assert_eq!(row[0], r as f64 * 0.01, "t_s of row {r}");
        for (n, x) in names.iter().zip(v) {
            let (joint, unit) = n.rsplit_once('_').unwrap();
            q[model.joint_index(joint).unwrap()] = if unit == "deg" { deg(*x) } else { *x };
        }
        model.apply_constraints(&mut q, 0.0);
        for l in 0..4 {
            let t = fk::tool_pose(&model.legs[l], &q[model.leg_offset(l)..], Frame::Trunk);
            let p = &row[1 + 7 * l..1 + 7 * (l + 1)];
            let e = t.translation.vector;
            for k in 0..3 {
                assert!(
                    close(p[k], e[k], 1.0),
                    "row {r} leg {}: {p:?} vs {e:?}",
                    l + 1
                );
            }
            let got_q = UnitQuaternion::from_quaternion(Quaternion::new(p[3], p[4], p[5], p[6]));
            assert!(
                canonical(&p[3..7]),
                "row {r}: {p:?} is not in canonical form"
            );
            assert!(got_q.angle_to(&t.rotation) < 1e-7, "row {r} leg {}", l + 1);
        }
    }
    // A bad cell in the third block and another in the fourth: the first is reported.
    spoil(&mut rows, BAD_LINE, 4, "0.2x");
    for line in LATER_BAD_LINES {
        spoil(&mut rows, line, 2, "abc");
    }
    write_table(&input, header, &rows);
    fails_at_bad_line(
        &["fk", "--model", MODEL, "--constrained", i, "-o", o],
        &input,
        "leg2.b2_m",
        &out,
    );
}

#[test]
fn ik_of_100k_twists_carries_the_steering_across_blocks() {
    let model = Model::load(MODEL).unwrap();
    let q = config::resolve(
        &model,
        &Settings {
            theta1: Some(deg(30.0)),
            b2: Some(0.2),
            constrained: true,
            ..Settings::default()
        },
    )
    .unwrap();
    let base = Base::from_model(&model, &q).unwrap();
    let mut joints: Vec<f64> = (0..4)
        .map(|l| q[model.leg_offset(l) + model.legs[l].joints.len() - 1])
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    // Runs of random twists, reversals and stops; every block starts with stopped rows, whose
    // wheels must keep the headings the previous block ended with.
    let twists: Vec<Twist> = (0..ROWS)
        .map(|i| {
            let stop = i % BLOCK < 3 || rng.random_bool(0.05);
            if stop {
                Twist::default()
            } else {
                Twist {
                    vx: rng.random_range(-0.5..0.5),
                    vy: rng.random_range(-0.5..0.5),
                    omega: deg(rng.random_range(-40.0..40.0)),
                }
            }
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("twists.csv");
    let out = dir.path().join("commands.csv");
    let header = "t_s,vx_m_s,vy_m_s,omega_deg_s";
    let mut rows: Vec<String> = twists
        .iter()
        .enumerate()
        .map(|(i, t)| format!("{},{},{},{}", i, t.vx, t.vy, to_deg(t.omega)))
        .collect();
    write_table(&input, header, &rows);
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    let config = ["-m", MODEL, "--theta1-deg", "30", "--b2-m", "0.2"];
    bin()
        .args(["maneuverability", "ik"])
        .args(config)
        .args([i, "-o", o])
        .assert()
        .success();
    let (_, got) = read_table(&out);
    assert_eq!(got.len(), ROWS);
    let mut c = [WheelCommand::default(); 4];
    let rate = to_deg(1.0) / base.radius;
    for (r, (t, row)) in twists.iter().zip(&got).enumerate() {
        swerve::commands(&base, &[*t], [0.0, 0.0], None, &mut joints, &mut c).unwrap();
        assert_eq!(row[0], r as f64);
        for (k, cmd) in c.iter().enumerate() {
            let g = &row[1 + 3 * k..4 + 3 * k];
            let e = [to_deg(cmd.heading), cmd.speed * rate, cmd.speed];
            for m in 0..3 {
                assert!(
                    (g[m] - e[m]).abs() <= 1e-9 * (1.0 + e[m].abs()),
                    "row {r} wheel {}: {g:?} vs {e:?}",
                    k + 1
                );
            }
        }
    }
    spoil(&mut rows, BAD_LINE, 3, "fast");
    for line in LATER_BAD_LINES {
        spoil(&mut rows, line, 1, "");
    }
    write_table(&input, header, &rows);
    let mut args = vec!["maneuverability", "ik"];
    args.extend(config);
    args.extend([i, "-o", o]);
    fails_at_bad_line(&args, &input, "omega_deg_s", &out);
}

#[test]
fn odometry_of_100k_twists_is_the_chain_of_exact_steps() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut t = 0.0;
    let rows_t: Vec<(f64, Twist)> = (0..ROWS)
        .map(|_| {
            t += rng.random_range(0.001..0.05);
            let tw = Twist {
                vx: rng.random_range(-1.0..1.0),
                vy: rng.random_range(-1.0..1.0),
                omega: deg(rng.random_range(-90.0..90.0)),
            };
            (t, tw)
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("twists.csv");
    let out = dir.path().join("poses.csv");
    let header = "t_s,vx_m_s,vy_m_s,omega_deg_s";
    let mut rows: Vec<String> = rows_t
        .iter()
        .map(|(t, w)| format!("{t},{},{},{}", w.vx, w.vy, to_deg(w.omega)))
        .collect();
    write_table(&input, header, &rows);
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    let config = ["-m", MODEL, "--theta1-deg", "30", "--b2-m", "0.2"];
    let start = "--start=0.5,-2,30";
    bin()
        .args(["maneuverability", "odometry"])
        .args(config)
        .args([start, i, "-o", o])
        .assert()
        .success();
    let (header_out, got) = read_table(&out);
    assert_eq!(header_out, ["t_s", "x_m", "y_m", "heading_deg"]);
    assert_eq!(got.len(), ROWS);
    let mut pose = Pose {
        x: 0.5,
        y: -2.0,
        heading: deg(30.0),
    };
    let mut travelled = 0.0;
    for (r, row) in got.iter().enumerate() {
        if r > 0 {
            let (t0, w) = rows_t[r - 1];
            pose = pose.step(w, rows_t[r].0 - t0);
            travelled += w.vx.hypot(w.vy) * (rows_t[r].0 - t0);
        }
        assert_eq!(row[0], rows_t[r].0);
        // Rounding accumulates over the run: the tolerance grows with the distance travelled.
        let tol = 1e-12 * (1.0 + travelled) * (r as f64 + 1.0).sqrt();
        assert!(
            (row[1] - pose.x).abs() < tol && (row[2] - pose.y).abs() < tol,
            "row {r}: {row:?} vs {pose:?}"
        );
        let dh = tarantula::units::wrap_pi(deg(row[3]) - pose.heading);
        assert!(
            dh.abs() < 1e-9,
            "row {r}: heading {} vs {}",
            row[3],
            to_deg(pose.heading)
        );
    }
    spoil(&mut rows, BAD_LINE, 1, "1..2");
    for line in LATER_BAD_LINES {
        spoil(&mut rows, line, 0, "0");
    }
    write_table(&input, header, &rows);
    let mut args = vec!["maneuverability", "odometry"];
    args.extend(config);
    args.extend([i, "-o", o]);
    fails_at_bad_line(&args, &input, "vx_m_s", &out);
}

/// The 3-4-5 polynomial of Eq. 17 and its derivatives at normalised time `tau`.
fn s345(tau: f64) -> [f64; 3] {
    let t2 = tau * tau;
    [
        t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2),
        60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2),
    ]
}

#[test]
fn quintic_of_100k_rows_follows_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("q.csv");
    let duration = 1000.0;
    bin()
        .args([
            "quintic",
            "-j",
            "leg1.theta1_deg=-30:120",
            "-j",
            "leg1.b2_mm=0:300",
            "--duration-s",
            "1000",
            "--rate-hz",
            "100",
            "-o",
            out.to_str().unwrap(),
        ])
        .assert()
        .success();
    let (header, got) = read_table(&out);
    assert_eq!(header.len(), 7);
    assert_eq!(got.len(), ROWS + 1);
    for (k, row) in got.iter().enumerate() {
        let t = k as f64 / 100.0;
        assert!(close(row[0], t, 1.0), "row {k}: t {}", row[0]);
        let s = s345(t / duration);
        for (j, (q0, h)) in [(-30.0, 150.0), (0.0, 300.0)].into_iter().enumerate() {
            let e = [
                q0 + h * s[0],
                h * s[1] / duration,
                h * s[2] / duration.powi(2),
            ];
            let g = &row[1 + 3 * j..4 + 3 * j];
            for m in 0..3 {
                let scale = h / duration.powi(m as i32);
                assert!(
                    (g[m] - e[m]).abs() <= 1e-12 * scale,
                    "row {k} joint {j}: {g:?} vs {e:?}"
                );
            }
        }
    }
}

#[test]
fn quintic_through_100k_via_points_passes_each_with_the_heuristic_velocity() {
    let n = ROWS;
    // Knot times exactly representable, 1/64 s apart, sampled at 128 Hz.
    let dt = 1.0 / 64.0;
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let mut q = 0.0;
    let knots: Vec<f64> = (0..n)
        .map(|_| {
            q += rng.random_range(-1.0..1.5);
            q
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("via.csv");
    let out = dir.path().join("q.csv");
    let header = "t_s,leg1.theta1_deg";
    let mut rows: Vec<String> = knots
        .iter()
        .enumerate()
        .map(|(i, q)| format!("{},{q}", i as f64 * dt))
        .collect();
    write_table(&input, header, &rows);
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    // Each segment is sampled at its start and its middle.
    bin()
        .args(["quintic", "--via", i, "--rate-hz", "128", "-o", o])
        .assert()
        .success();
    let (_, got) = read_table(&out);
    assert_eq!(got.len(), 2 * (n - 1) + 1);
    // Velocity at a knot: zero at the ends and where the motion reverses, else the mean of the
    // two adjacent slopes; between knots, a quintic with zero end accelerations has
    // q(T/2) = (q0 + q1) / 2 + 5 T (v0 - v1) / 32.
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let v: Vec<f64> = (0..n)
        .map(|k| {
            if k == 0 || k == n - 1 {
                return 0.0;
            }
            let d0 = (knots[k] - knots[k - 1]) / (t[k] - t[k - 1]);
            let d1 = (knots[k + 1] - knots[k]) / (t[k + 1] - t[k]);
            if d0 * d1 > 0.0 { 0.5 * (d0 + d1) } else { 0.0 }
        })
        .collect();
    for k in 0..n {
        let row = &got[2 * k];
        assert!(close(row[0], t[k], 1.0), "knot {k}: t {}", row[0]);
        assert!(
            close(row[1], knots[k], 1.0),
            "knot {k}: {} vs {}",
            row[1],
            knots[k]
        );
        assert!(
            close(row[2], v[k], 1.0),
            "knot {k}: v {} vs {}",
            row[2],
            v[k]
        );
        if k + 1 < n {
            let mid = &got[2 * k + 1];
            let span = t[k + 1] - t[k];
            let e = 0.5 * (knots[k] + knots[k + 1]) + 5.0 * span * (v[k] - v[k + 1]) / 32.0;
            assert!(close(mid[1], e, 1.0), "after knot {k}: {} vs {e}", mid[1]);
        }
    }
    spoil(&mut rows, BAD_LINE, 1, "nan");
    for line in LATER_BAD_LINES {
        spoil(&mut rows, line, 1, "x");
    }
    write_table(&input, header, &rows);
    fails_at_bad_line(
        &["quintic", "--via", i, "--rate-hz", "128", "-o", o],
        &input,
        "leg1.theta1_deg",
        &out,
    );
}
