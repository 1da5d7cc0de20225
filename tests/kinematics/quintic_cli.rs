//! `tarantula quintic` against closed forms: the normalised 3-4-5 polynomial, via tables,
//! via points off the sample grid, `--via-velocity zero` and via velocity columns (the
//! quintic's six coefficients solved here).

use crate::support::{bin, column, csv_rows, runs, write};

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
fn quintic_values_are_the_normalised_345_polynomial() {
    let out = bin()
        .args([
            "quintic",
            "-j",
            "a_deg=10:30",
            "--duration-s",
            "1000",
            "--rate-hz",
            "0.01",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(rows[0], ["t_s", "a_deg", "a_deg_s", "a_deg_s2"]);
    assert_eq!(rows.len(), 1 + 11);
    let at = |i: usize, c: usize| rows[i][c].parse::<f64>().unwrap();
    assert!((at(6, 1) - 20.0).abs() < 1e-12 * 20.0);
    assert!((at(6, 2) - 1.875 * 20.0 / 1000.0).abs() < 1e-12 * 0.0375);
    assert!((at(2, 3) - 4.32 * 20.0 / 1e6).abs() < 1e-12 * 8.64e-5);
    assert_eq!(at(11, 0), 1000.0);
}

#[test]
fn quintic_via_table() {
    let dir = tempfile::tempdir().unwrap();
    let via = write(dir.path(), "via.csv", "t_s,q_deg\n0,0\n1,10\n3,30\n4,0\n");
    let out = bin()
        .args(["quintic", "--via"])
        .arg(&via)
        .args(["--rate-hz", "1"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    let q: Vec<f64> = rows[1..].iter().map(|r| r[1].parse().unwrap()).collect();
    let t: Vec<f64> = rows[1..].iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(t, [0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!((q[0], q[1], q[3], q[4]), (0.0, 10.0, 30.0, 0.0));
    // Via at t = 1 s continues at the mean slope (10 deg/s), at 3 s it reverses: 0.
    let v1: f64 = rows[2][2].parse().unwrap();
    let v3: f64 = rows[4][2].parse().unwrap();
    assert!((v1 - 10.0).abs() < 1e-12 && v3.abs() < 1e-12);
}
