//! `tarantula fk` against closed forms: the constrained Tarantula, every frame and the leg
//! frame, and `quintic | fk`.

use crate::support::{MODEL, bin, csv_rows, write};

const INDEPENDENT: &str = "leg1.theta1_deg,leg1.b2_m,leg1.theta4_deg,leg2.b2_m,leg2.theta4_deg,leg3.b2_m,leg3.theta4_deg,leg4.b2_m,leg4.theta4_deg";

#[test]
fn fk_constrained_matches_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "j.csv",
        &format!("t_s,{INDEPENDENT}\n0.5,30,0.2,10,0.2,10,0.2,10,0.2,10\n"),
    );
    let out = bin()
        .args(["fk", "--model", MODEL, "--constrained"])
        .arg(&input)
        .output()
        .unwrap();
    assert!(out.status.success());
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(rows[0][0], "t_s");
    assert_eq!(rows[1][0], "0.5");
    let col = |name: &str| rows[0].iter().position(|h| h == name).unwrap();
    let v = |name: &str| rows[1][col(name)].parse::<f64>().unwrap();
    // Leg 1 (front left): x = -dt/2 - b2 sin(theta1), z = -(b2 cos(theta1) + b4 + r).
    let (b2, t1) = (0.47 + 0.2, 30f64.to_radians());
    assert!((v("leg1.x_m") - (-0.0848 - b2 * t1.sin())).abs() < 1e-12);
    assert!((v("leg1.y_m") - 0.14275).abs() < 1e-12);
    assert!((v("leg1.z_m") + (b2 * t1.cos() + 0.135)).abs() < 1e-12);
    assert!((v("leg2.x_m") - (0.0848 + b2 * t1.sin())).abs() < 1e-12);
}

#[test]
fn fk_all_frames_and_leg_frame() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "j.csv",
        "leg1.theta1_deg,leg1.b2_mm,leg1.theta3_deg,leg1.theta4_deg\n0,0,0,0\n",
    );
    let out = bin()
        .args([
            "fk", "-m", MODEL, "--legs", "leg1", "--frames", "all", "--frame", "leg",
        ])
        .arg(&input)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = csv_rows(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(rows[0].len(), 6 * 7);
    assert_eq!(rows[0][0], "leg1.f0.x_m");
    // In the leg frame the straight-down leg's contact is at y0 = -(b2 + b4 + r).
    let y = rows[1][rows[0].iter().position(|h| h == "leg1.y_m").unwrap()]
        .parse::<f64>()
        .unwrap();
    assert!((y + 0.605).abs() < 1e-12);
}

#[test]
fn quintic_pipes_into_fk() {
    let q = bin()
        .args([
            "quintic",
            "-j",
            "leg1.theta1_deg=0:90",
            "-j",
            "leg1.b2_m=0.1",
            "-j",
            "leg1.theta3_deg=0:-90",
            "-j",
            "leg1.theta4_deg=0",
            "--duration-s",
            "2",
            "--rate-hz",
            "10",
        ])
        .output()
        .unwrap();
    assert!(q.status.success());
    let fk = bin()
        .args(["fk", "-m", MODEL, "--legs", "leg1"])
        .write_stdin(q.stdout)
        .output()
        .unwrap();
    assert!(
        fk.status.success(),
        "{}",
        String::from_utf8_lossy(&fk.stderr)
    );
    let rows = csv_rows(&String::from_utf8(fk.stdout).unwrap());
    assert_eq!(rows.len(), 1 + 21);
    assert_eq!(rows[0][0], "t_s");
    assert_eq!(rows[11][0], "1");
}
