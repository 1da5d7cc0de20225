//! DH chains with non-zero link lengths and twists, theta offsets on prismatic joints and
//! offsets on revolute ones, against Peter Corke's Robotics Toolbox for Python (version 1.5.0,
//! standard DH, `DHRobot.fkine`): the Puma 560 and Stanford arm models it ships
//! (`rtb.models.DH.Puma560()`, `rtb.models.DH.Stanford()`) and a chain with general twists,
//! through the library and through `tarantula fk`, positions and orientations.
//!
//! The expected matrices were computed once with the toolbox and are printed here to the
//! 16-17 digits it gives; the toolbox's `RevoluteDH(d, a, alpha, offset)` is our
//! `revolute(a, alpha, b = d, theta = offset)`, its `PrismaticDH(theta, a, alpha, offset)` our
//! `prismatic(a, alpha, b = offset, theta)`.

use crate::support::bin;
use nalgebra::{Matrix3, Matrix4, Quaternion, UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;
use tarantula::dh::{Joint, chain};

/// A 4x4 homogeneous matrix from its 12 top rows.
fn homogeneous(rows: [[f64; 4]; 3]) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    for (i, r) in rows.iter().enumerate() {
        for (j, v) in r.iter().enumerate() {
            m[(i, j)] = *v;
        }
    }
    m
}

fn assert_chain(joints: &[Joint], q: &[f64], expected: [[f64; 4]; 3]) {
    let got = chain(joints, q).to_homogeneous();
    let e = homogeneous(expected);
    let err = (got - e).abs().max();
    assert!(err < 1e-12, "q = {q:?}: error {err:e}\n{got}\nvs\n{e}");
}

fn puma560() -> Vec<Joint> {
    use FRAC_PI_2 as H;
    vec![
        Joint::revolute("q1", 0.0, H, 0.67183, 0.0),
        Joint::revolute("q2", 0.4318, 0.0, 0.0, 0.0),
        Joint::revolute("q3", 0.0203, -H, 0.15005, 0.0),
        Joint::revolute("q4", 0.0, H, 0.4318, 0.0),
        Joint::revolute("q5", 0.0, -H, 0.0, 0.0),
        Joint::revolute("q6", 0.0, 0.0, 0.0, 0.0),
    ]
}

#[test]
fn puma_560_of_the_robotics_toolbox() {
    let p = puma560();
    // qz: the arm stretched out along x, 0.4521 = a2 + a3 forward, d3 to the side.
    assert_chain(
        &p,
        &[0.0; 6],
        [
            [1.0, 0.0, 0.0, 0.4521],
            [0.0, 1.0, 0.0, -0.15005],
            [0.0, 0.0, 1.0, 1.10363],
        ],
    );
    // qr: the arm straight up.
    assert_chain(
        &p,
        &[0.0, FRAC_PI_2, -FRAC_PI_2, 0.0, 0.0, 0.0],
        [
            [1.0, 0.0, 0.0, 0.0203],
            [0.0, 1.0, 0.0, -0.15005],
            [0.0, 0.0, 1.0, 1.53543],
        ],
    );
    assert_chain(
        &p,
        &[0.1, 0.7, -1.3, 0.4, 0.9, -2.1],
        [
            [
                -0.09192014936431783,
                0.9727601282987116,
                -0.21281075849946085,
                0.6028541256382991,
            ],
            [
                -0.9311030572577018,
                -0.15972412535199054,
                -0.3279257546242785,
                -0.0903162177947086,
            ],
            [
                -0.35298411140758496,
                0.1680057635107081,
                0.9204217948967646,
                1.2949208736573148,
            ],
        ],
    );
}

#[test]
fn stanford_arm_with_its_prismatic_joint() {
    use FRAC_PI_2 as H;
    let s = [
        Joint::revolute("q1", 0.0, -H, 0.412, 0.0),
        Joint::revolute("q2", 0.0, H, 0.154, 0.0),
        Joint::prismatic("q3", 0.0203, 0.0, 0.0, -H),
        Joint::revolute("q4", 0.0, -H, 0.0, 0.0),
        Joint::revolute("q5", 0.0, H, 0.0, 0.0),
        Joint::revolute("q6", 0.0, 0.0, 0.0, 0.0),
    ];
    assert_chain(
        &s,
        &[0.3, -0.8, 0.5, 1.1, -0.6, 2.0],
        [
            [
                -0.05369821553047012,
                -0.2099417853243464,
                -0.9762381617329192,
                -0.38216927629703074,
            ],
            [
                0.9947240071473155,
                -0.09682699794336186,
                -0.03389221258731657,
                0.02173187847989472,
            ],
            [
                -0.08741081885917125,
                -0.9729074875054167,
                0.21403357097022638,
                0.7603533546735827,
            ],
        ],
    );
}

/// Twists that are not multiples of 90 deg, theta offsets on both kinds, negative a and b.
fn general() -> Vec<Joint> {
    vec![
        Joint::revolute("q1", 0.25, 0.7, 0.12, 0.3),
        Joint::prismatic("q2", 0.15, -1.1, 0.05, 0.4),
        Joint::revolute("q3", 0.3, 2.5, -0.08, -0.2),
        Joint::prismatic("q4", -0.05, 0.3, 0.0, -1.2),
    ]
}

#[test]
fn general_twists_and_offsets() {
    assert_chain(
        &general(),
        &[0.9, 0.2, -1.4, 0.35],
        [
            [
                0.6303777733934092,
                0.7724337781739652,
                0.07726526481842354,
                0.6268937702273678,
            ],
            [
                0.7625310236139327,
                -0.597476131157117,
                -0.24813043087016096,
                0.09666209320330027,
            ],
            [
                -0.14550017470043064,
                0.2153330699948734,
                -0.9656403927595031,
                0.10694552439218868,
            ],
        ],
    );
}

/// The general chain as a one-leg model file, in mixed units, with a base given as rpy and a
/// tool as a quaternion (the toolbox: `base = SE3(0.1, -0.2, 0.3) * SE3.RPY([10, -20, 30],
/// unit='deg')`, `tool = SE3(0.01, 0.02, 0.05) * UnitQuaternion([0.5, -0.5, 0.5, 0.5])`).
const GENERAL_MODEL: &str = r#"{
  "format": "tarantula-model/1", "name": "general",
  "legs": [{
    "name": "arm",
    "base": {"translation_m": [0.1, -0.2, 0.3], "rpy_deg": [10, -20, 30]},
    "tool": {"translation_mm": [10, 20, 50], "quaternion": [0.5, -0.5, 0.5, 0.5]},
    "joints": [
      {"name": "q1", "kind": "revolute", "a_mm": 250, "alpha_rad": 0.7, "b_m": 0.12, "theta_rad": 0.3},
      {"name": "q2", "kind": "prismatic", "a_m": 0.15, "alpha_rad": -1.1, "b_cm": 5, "theta_rad": 0.4},
      {"name": "q3", "kind": "revolute", "a_m": 0.3, "alpha_rad": 2.5, "b_m": -0.08, "theta_rad": -0.2},
      {"name": "q4", "kind": "prismatic", "a_m": -0.05, "alpha_rad": 0.3, "b_m": 0, "theta_rad": -1.2}
    ]
  }]
}"#;

#[test]
fn fk_command_positions_and_quaternions_match_the_toolbox() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("general.json");
    std::fs::write(&model, GENERAL_MODEL).unwrap();
    // q = [0.9 rad, 0.2 m, -1.4 rad, 0.35 m] and [-2.5 rad, -0.1 m, 3.0 rad, 0 m], in mixed units
    let joints = format!(
        "t_s,q1_deg,q2_mm,q3_rad,q4_m\n0,{},200,-1.4,0.35\n1,{},-100,3.0,0\n",
        0.9f64.to_degrees(),
        (-2.5f64).to_degrees()
    );
    let out = bin()
        .args(["fk", "--model", model.to_str().unwrap()])
        .write_stdin(joints)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t_s,arm.x_m,arm.y_m,arm.z_m,arm.qw,arm.qx,arm.qy,arm.qz"
    );
    let expected = [
        [
            [
                -0.39565582008273864,
                -0.1281157364122549,
                0.9094189519238101,
                0.5749381197254781,
            ],
            [
                -0.13989062204992386,
                -0.9702604204085955,
                -0.1975482990334794,
                0.15276573256418358,
            ],
            [
                0.9076822604288028,
                -0.20538031714865287,
                0.36596699226949114,
                0.5931414135303161,
            ],
        ],
        [
            [
                -0.30430309214113754,
                0.7731947559475588,
                0.5563896993012517,
                0.21921357843167175,
            ],
            [
                0.34910872967970713,
                -0.45292765992894995,
                0.820353356629146,
                -0.33472007654455194,
            ],
            [
                0.8862971978827213,
                0.44387656420054467,
                -0.13210175161123425,
                0.17658702154948586,
            ],
        ],
    ];
    for (line, e) in lines.zip(expected) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let e = homogeneous(e);
        let p = Vector3::new(v[1], v[2], v[3]);
        let err = (p - e.fixed_view::<3, 1>(0, 3)).abs().max();
        assert!(err < 1e-12, "{line}: position error {err:e}");
        // qw >= 0, unit norm, and the rotation it stands for is the toolbox's matrix.
        assert!(v[4] >= 0.0, "{line}");
        let q = Quaternion::new(v[4], v[5], v[6], v[7]);
        assert!((q.norm() - 1.0).abs() < 1e-12, "{line}");
        let r = UnitQuaternion::from_quaternion(q).to_rotation_matrix();
        let er: Matrix3<f64> = e.fixed_view::<3, 3>(0, 0).into_owned();
        let err = (r.matrix() - er).abs().max();
        assert!(err < 1e-12, "{line}: rotation error {err:e}");
    }
}
