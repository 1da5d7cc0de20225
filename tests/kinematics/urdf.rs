//! URDF in and out: a hand-written robot read against the product of its own transforms,
//! every refused element named with its line, the Tarantula exported and checked by
//! `check_urdf`, and `tarantula model` on the command line.

use crate::support::bin;
use assert_cmd::Command;
use nalgebra::{Isometry3, Matrix4, Translation3, Unit, UnitQuaternion, Vector3};
use std::path::Path;
use tarantula::fk::{self, Frame};
use tarantula::model::Model;

const MINI: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/mini.urdf");
const TARANTULA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");

/// Runs a command that must succeed; its standard output.
fn stdout_of(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    String::from_utf8(out.stdout).unwrap()
}

/// URDF's `<origin xyz rpy>`: translation, then `Rot_z(yaw) Rot_y(pitch) Rot_x(roll)`.
fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Matrix4<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
    .to_homogeneous()
}

fn turn(axis: [f64; 3], q: f64) -> Matrix4<f64> {
    UnitQuaternion::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), q).to_homogeneous()
}

fn slide(axis: [f64; 3], q: f64) -> Matrix4<f64> {
    Matrix4::new_translation(&(Vector3::from(axis).normalize() * q))
}

fn close(got: &Isometry3<f64>, expected: &Matrix4<f64>) -> f64 {
    (got.to_homogeneous() - expected).abs().max()
}

#[test]
fn a_hand_written_urdf_gives_the_product_of_its_transforms() {
    let read =
        tarantula::urdf::read("mini.urdf", &std::fs::read_to_string(MINI).unwrap(), &[]).unwrap();
    let m = &read.model;
    assert_eq!(m.name, "mini");
    // the leaves: leg a, leg b ending at the wheel; the imu is fixed to the base, no leg
    let legs: Vec<&str> = m.legs.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(legs, ["a", "b_wheel"]);
    // `a_hip`, `a_knee` on leg `a` are called `hip`, `knee`; fixed joints are folded away
    assert_eq!(
        m.joint_names(),
        [
            "a.hip",
            "a.knee",
            "b_wheel.b_slide",
            "b_wheel.b_knee",
            "b_wheel.b_spin"
        ]
    );
    let knee = m.joint(1);
    assert_eq!((knee.min, knee.max), (-2.0, 0.0));
    let spin = m.joint(4);
    assert!(spin.min == f64::NEG_INFINITY && spin.max == f64::INFINITY);
    // the mimic joint: b_knee = -a_knee + 0.1
    assert!(m.is_dependent(3) && !m.is_dependent(1));
    let mut q = vec![0.3, -1.1, 0.2, 0.0, 2.5];
    m.apply_constraints(&mut q, 0.0);
    assert!((q[3] - (1.1 + 0.1)).abs() < 1e-15);
    let notes = read.notes.join("; ");
    assert!(
        notes.contains("'imu'") && notes.contains("<visual>") && notes.contains("<inertial>"),
        "{notes}"
    );
    assert!(
        notes.contains("<transmission>") && notes.contains("<material>"),
        "{notes}"
    );

    let leg_a = origin([0.2, 0.1, 0.0], [0.0, 0.0, 0.3])
        * turn([1.0, 0.0, 0.0], q[0])
        * origin([0.0, 0.05, 0.0], [0.1, 0.2, 0.3])
        * origin([0.0, 0.0, -0.2], [0.0; 3])
        * turn([0.0, 1.0, 0.0], q[1])
        * origin([0.0, 0.0, -0.25], [0.0, std::f64::consts::FRAC_PI_2, 0.0]);
    let got = fk::tool_pose(&m.legs[0], &q[..2], Frame::Trunk);
    assert!(close(&got, &leg_a) < 1e-15, "{}", close(&got, &leg_a));
    let leg_b = origin([-0.2, 0.1, 0.0], [std::f64::consts::PI, 0.0, 0.0])
        * slide([0.0, 0.0, 2.0], q[2])
        * origin([0.01, 0.0, 0.1], [0.0, 0.0, -0.4])
        * turn([0.0, 1.0, 0.0], q[3])
        * origin([0.0, 0.0, 0.2], [0.0; 3])
        * turn([0.0, -1.0, 0.0], q[4]);
    let got = fk::tool_pose(&m.legs[1], &q[2..], Frame::Trunk);
    assert!(close(&got, &leg_b) < 1e-15, "{}", close(&got, &leg_b));
}

#[test]
fn tool_links_end_the_legs() {
    let text = std::fs::read_to_string(MINI).unwrap();
    let tools = ["a_shank".to_string(), "imu".to_string()];
    let e = tarantula::urdf::read("mini.urdf", &text, &tools)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'imu'") && e.contains("no joint moves it"),
        "{e}"
    );
    let m = tarantula::urdf::read("mini.urdf", &text, &tools[..1])
        .unwrap()
        .model;
    assert_eq!(m.legs.len(), 1);
    assert_eq!(m.joint_names(), ["a_shank.a_hip", "a_shank.a_knee"]);
    let expected = origin([0.2, 0.1, 0.0], [0.0, 0.0, 0.3])
        * turn([1.0, 0.0, 0.0], 0.4)
        * origin([0.0, 0.05, 0.0], [0.1, 0.2, 0.3])
        * origin([0.0, 0.0, -0.2], [0.0; 3])
        * turn([0.0, 1.0, 0.0], -0.7);
    let got = fk::tool_pose(&m.legs[0], &[0.4, -0.7], Frame::Trunk);
    assert!(close(&got, &expected) < 1e-15);
    let e = tarantula::urdf::read("mini.urdf", &text, &["foot".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("no link 'foot'") && e.contains("a_shank"), "{e}");
}

/// `mini.urdf` with `from` replaced by `to` (which must be there).
fn edited(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(MINI).unwrap();
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn what_a_leg_cannot_be_is_refused_naming_the_element_and_line() {
    let cases = [
        (
            edited(
                "name=\"b_spin\" type=\"continuous\"",
                "name=\"b_spin\" type=\"floating\"",
            ),
            "b_spin",
            "floating joint is not supported",
        ),
        (
            edited(
                "name=\"b_knee\" type=\"revolute\"",
                "name=\"b_knee\" type=\"planar\"",
            ),
            "b_knee",
            "planar joint is not supported",
        ),
        // a second parent of a_shank closes a loop
        (
            edited("<child link=\"b_shank\"/>", "<child link=\"a_shank\"/>"),
            "b_knee",
            "closed loops",
        ),
        (
            edited("<mimic joint=\"a_knee\"", "<mimic joint=\"a_ankle\""),
            "b_knee",
            "no joint 'a_ankle'",
        ),
        (
            edited("<mimic joint=\"a_knee\"", "<mimic joint=\"b_slide\""),
            "b_knee",
            "not of one kind",
        ),
        (
            edited(
                "<limit lower=\"-2\" upper=\"0\" effort=\"10\" velocity=\"2\"/>",
                "",
            ),
            "a_knee",
            "needs a <limit>",
        ),
        (
            edited(
                "<limit lower=\"-2\" upper=\"0\"",
                "<limit lower=\"2\" upper=\"0\"",
            ),
            "a_knee",
            "reversed",
        ),
        (
            edited("<origin xyz=\"0 0 -0.2\"/>", "<origin xyz=\"0 0\"/>"),
            "a_knee",
            "expected 3 finite numbers",
        ),
        (
            edited(
                "<axis xyz=\"0 1 0\"/>\n    <limit lower=\"-2\"",
                "<axis xyz=\"0 0 0\"/>\n    <limit lower=\"-2\"",
            ),
            "a_knee",
            "not a direction",
        ),
        (
            edited("<parent link=\"a_mount\"/>", "<parent link=\"a_mont\"/>"),
            "a_knee",
            "no link 'a_mont'",
        ),
        (
            edited(
                "name=\"a_knee\" type=\"revolute\"",
                "name=\"a.knee\" type=\"revolute\"",
            ),
            "a.knee",
            "no '.'",
        ),
    ];
    for (text, joint, message) in cases {
        let e = tarantula::urdf::read("bad.urdf", &text, &[])
            .unwrap_err()
            .to_string();
        let line = line_of(&text, &format!("<joint name=\"{joint}\""));
        assert!(e.contains(message), "{message}: {e}");
        assert!(e.starts_with("bad.urdf, line "), "{e}");
        if message == "no joint 'a_ankle'" || message == "not of one kind" {
            assert!(
                e.contains(&format!("line {}", line_of(&text, "<mimic"))),
                "{e}"
            );
        } else {
            assert!(
                e.contains(&format!("line {line}")) && e.contains(joint),
                "line {line}: {e}"
            );
        }
    }
    let e = tarantula::urdf::read("bad.urdf", "<robot><link name=\"x\"", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.urdf, line 1") && e.contains("XML"), "{e}");
    let e = tarantula::urdf::read(
        "bad.urdf",
        "<robot><link name=\"x\"/><link name=\"y\"/></robot>",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("several root links (x, y)"), "{e}");
    let e = tarantula::urdf::read("bad.urdf", "<model/>", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("<robot>"), "{e}");
}

fn check_urdf(path: &Path) -> String {
    let out = std::process::Command::new("check_urdf")
        .arg(path)
        .output()
        .expect("check_urdf (Debian's liburdfdom-tools, installed by scripts/setup.sh)");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "check_urdf failed: {text}");
    text
}

#[test]
fn the_tarantula_exports_to_a_urdf_that_check_urdf_accepts_and_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tarantula.urdf");
    bin()
        .args(["model", "urdf", TARANTULA, "--psi-deg", "5", "-o"])
        .arg(&path)
        .assert()
        .success();
    let report = check_urdf(&path);
    assert!(
        report.contains("robot name is: tarantula-nominal"),
        "{report}"
    );
    assert!(
        report.contains("root Link: trunk has 4 child(ren)"),
        "{report}"
    );
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("<box size=\"0.1696 0.2855 0.02\"/>"),
        "the trunk box"
    );
    // Eq. 4 and 5 as mimic joints, psi = 5 deg in the offsets
    assert!(text.contains("<mimic joint=\"leg1_theta1\" multiplier=\"-1\" offset=\"0\"/>"));
    assert!(text.contains(
        "<mimic joint=\"leg1_theta1\" multiplier=\"-1\" offset=\"0.08726646259971647\"/>"
    ));
    assert!(text.contains("leg2.theta3 = leg1.theta1 - psi, written for psi = 5 deg"));

    let nominal = Model::load(TARANTULA).unwrap();
    let back = Model::load(path.to_str().unwrap()).unwrap();
    assert_eq!(back.joint_names(), nominal.joint_names());
    assert_eq!(back.constraints.len(), nominal.constraints.len());
    let psi = 5f64.to_radians();
    for k in 0..50 {
        let s = f64::from(k) / 50.0;
        let mut q = vec![0.0; 16];
        q[0] = 3.0 * s;
        for l in 0..4 {
            q[4 * l + 1] = 0.48 * s;
            q[4 * l + 3] = 6.0 * s - 1.0;
        }
        let mut q_back = q.clone();
        nominal.apply_constraints(&mut q, psi);
        back.apply_constraints(&mut q_back, psi);
        // the mimic offsets hold psi = 5 deg: the same joint values
        assert!(q.iter().zip(&q_back).all(|(a, b)| (a - b).abs() < 1e-15));
        for l in 0..4 {
            let a = fk::tool_pose(&nominal.legs[l], &q[4 * l..], Frame::Trunk);
            let b = fk::tool_pose(&back.legs[l], &q[4 * l..], Frame::Trunk);
            assert!((a.to_homogeneous() - b.to_homogeneous()).abs().max() < 1e-12);
        }
    }
}

#[test]
fn the_hand_written_urdf_passes_check_urdf_too() {
    // the fixture is valid URDF, so the reader's tests are about real files
    check_urdf(Path::new(MINI));
}

#[test]
fn model_check_prints_the_joints_and_what_sets_them() {
    let out = bin().args(["model", "check", TARANTULA]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines[0].starts_with("model 'tarantula-nominal': 4 legs, 16 joints, 9 independent"),
        "{text}"
    );
    let row = |leg: &str, joint: &str| {
        lines
            .iter()
            .find(|l| l.split_whitespace().take(2).eq([leg, joint]))
            .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
            .unwrap()
    };
    assert_eq!(
        row("leg1", "theta1"),
        "leg1 theta1 revolute standard 0 deg 180 deg input"
    );
    assert_eq!(
        row("leg2", "theta1"),
        "leg2 theta1 revolute standard -180 deg 0 deg = -leg1.theta1"
    );
    assert_eq!(
        row("leg2", "theta3"),
        "leg2 theta3 revolute standard 0 deg 180 deg = leg1.theta1 - psi"
    );
    assert_eq!(
        row("leg1", "b2"),
        "leg1 b2 prismatic standard 0 m 0.48 m input"
    );

    let out = bin().args(["model", "check", MINI]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    // the mimic joint: multiplier -1, offset 0.1 rad
    let knee = text.lines().find(|l| l.contains("b_knee")).unwrap();
    assert!(
        knee.ends_with("= -a.knee + 5.729577951308232 deg"),
        "{knee}"
    );
    assert!(
        text.contains("note: link 'imu' is fixed to the root link: not a leg"),
        "{text}"
    );
}

#[test]
fn model_dh_writes_the_modified_table_and_the_model_that_goes_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let converted = dir.path().join("mdh.json");
    let text = stdout_of(
        bin()
            .args(["model", "dh", "--convention", "modified", TARANTULA])
            .arg("--model-out")
            .arg(&converted),
    );
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows[0], "leg,joint,kind,alpha_deg,a_m,theta_deg,d_m");
    // Table 2's alphas move one row down in Craig's convention: alpha_{i-1}
    assert_eq!(rows[1], "leg1,theta1,revolute,0,0,0,0");
    assert_eq!(rows[2], "leg1,b2,prismatic,90,0,0,0.47");
    assert_eq!(rows[3], "leg1,theta3,revolute,-90,0,0,0");
    assert_eq!(rows[4], "leg1,theta4,revolute,90,0,0,0.1");
    assert_eq!(rows.len(), 17);
    let nominal = Model::load(TARANTULA).unwrap();
    let mdh = Model::load(converted.to_str().unwrap()).unwrap();
    let q = [0.7, 0.2, -0.5, 1.9];
    for l in 0..4 {
        let a = fk::tool_pose(&nominal.legs[l], &q, Frame::Trunk).to_homogeneous();
        let b = fk::tool_pose(&mdh.legs[l], &q, Frame::Trunk).to_homogeneous();
        assert!((a - b).abs().max() < 1e-12, "leg {l}: {a} {b}");
    }
    // standard DH of the standard model is the model's own table
    let out = bin()
        .args(["model", "dh", "--convention", "standard", TARANTULA])
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().nth(2), Some("leg1,b2,prismatic,0,-90,0.47,0"));
}

#[test]
fn model_dh_goes_through_the_axes_where_the_frames_have_no_dh_form() {
    // mini's a_mount turns the knee axis off the DH form of its own frames
    let dir = tempfile::tempdir().unwrap();
    let model = Model::load(MINI).unwrap();
    for convention in ["standard", "modified"] {
        let out = dir.path().join(format!("{convention}.json"));
        stdout_of(
            bin()
                .args([
                    "model",
                    "dh",
                    "--convention",
                    convention,
                    MINI,
                    "--model-out",
                ])
                .arg(&out),
        );
        let table = Model::load(out.to_str().unwrap()).unwrap();
        for (a, b) in model.legs.iter().zip(&table.legs) {
            for k in 0..50 {
                let q: Vec<f64> = (0..a.joints.len())
                    .map(|i| ((k * 7 + i * 3) % 11) as f64 * 0.3 - 1.5)
                    .collect();
                let pa = fk::tool_pose(a, &q, Frame::Trunk).to_homogeneous();
                let pb = fk::tool_pose(b, &q, Frame::Trunk).to_homogeneous();
                assert!(
                    (pa - pb).abs().max() < 1e-12,
                    "{convention}, leg {}: {pa} {pb}",
                    a.name
                );
            }
        }
    }
    let out = bin()
        .args(["model", "check", TARANTULA, "--tool-links", "x"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("URDF"));
}

#[test]
fn model_dh_refuses_modified_dh_only_for_nearly_parallel_axes_saying_why() {
    // the second axis is the first's turned by 1e-5 rad toward their offset: Hayati's beta
    let urdf = r#"<robot name="p">
  <link name="l0"/><link name="l1"/><link name="l2"/>
  <joint name="j1" type="continuous"><parent link="l0"/><child link="l1"/><axis xyz="0 1 0"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3" rpy="1e-5 0 0"/><axis xyz="0 1 0"/></joint>
</robot>"#;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.urdf");
    std::fs::write(&path, urdf).unwrap();
    let out = bin()
        .args(["model", "dh", "--convention", "modified"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8(out.stderr).unwrap();
    assert!(
        e.contains(
            "joint 'j1' has no modified-DH form: axes 1 and 2 are parallel within 5.730e-4 deg"
        ) && e.contains("modified DH has no beta"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1);
    let table = stdout_of(
        bin()
            .args(["model", "dh", "--convention", "standard"])
            .arg(&path),
    );
    assert!(
        table.starts_with("leg,joint,kind,a_m,alpha_deg,b_m,theta_deg,beta_deg\n"),
        "{table}"
    );
}

#[test]
fn fk_reads_a_urdf_model_and_gives_the_poses_of_the_json_model() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("t.urdf");
    bin()
        .args(["model", "urdf", TARANTULA, "-o"])
        .arg(&urdf)
        .assert()
        .success();
    let table = "leg1.theta1_deg,leg1.b2_m,leg1.theta3_deg,leg1.theta4_deg\n30,0.2,-30,45\n120,0.4,-100,300\n";
    let run = |model: &Path| {
        stdout_of(
            bin()
                .args(["fk", "--legs", "leg1", "--model"])
                .arg(model)
                .write_stdin(table),
        )
    };
    let (a, b) = (run(Path::new(TARANTULA)), run(&urdf));
    assert_eq!(a.lines().next(), b.lines().next());
    for (ra, rb) in a.lines().zip(b.lines()).skip(1) {
        for (x, y) in ra.split(',').zip(rb.split(',')) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!((x - y).abs() < 1e-12, "{ra} / {rb}");
        }
    }
}

#[test]
fn tool_links_end_the_legs_of_fk_too() {
    let table = "a_shank.a_hip_rad,a_shank.a_knee_rad\n0.4,-0.7\n";
    let text = stdout_of(
        bin()
            .args(["fk", "--model", MINI, "--tool-links", "a_shank"])
            .write_stdin(table),
    );
    let row: Vec<f64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let expected = origin([0.2, 0.1, 0.0], [0.0, 0.0, 0.3])
        * turn([1.0, 0.0, 0.0], 0.4)
        * origin([0.0, 0.05, 0.0], [0.1, 0.2, 0.3])
        * origin([0.0, 0.0, -0.2], [0.0; 3])
        * turn([0.0, 1.0, 0.0], -0.7);
    for k in 0..3 {
        assert!((row[k] - expected[(k, 3)]).abs() < 1e-15, "{text}");
    }
    let out = bin()
        .args(["fk", "--model", MINI, "--tool-links", ","])
        .write_stdin(table)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_joint_on_two_legs_chains_moves_both() {
    let text = r#"<robot name="spine">
  <link name="base"/><link name="torso"/><link name="left"/><link name="right"/>
  <joint name="waist" type="continuous"><parent link="base"/><child link="torso"/><axis xyz="0 0 1"/></joint>
  <joint name="l" type="revolute"><origin xyz="0 0.2 0"/><parent link="torso"/><child link="left"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1"/></joint>
  <joint name="r" type="revolute"><origin xyz="0 -0.2 0"/><parent link="torso"/><child link="right"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1"/></joint>
</robot>"#;
    let m = tarantula::urdf::read("spine.urdf", text, &[])
        .unwrap()
        .model;
    assert_eq!(
        m.joint_names(),
        ["left.waist", "left.l", "right.waist", "right.r"]
    );
    assert!(m.is_dependent(2) && !m.is_dependent(0));
    let mut q = vec![0.5, 0.1, 0.0, -0.2];
    m.apply_constraints(&mut q, 0.0);
    assert_eq!(q[2], 0.5);
    // the right leg's tool turns with the waist: (0, -0.2, 0) rotated by 0.5 rad about z
    let p = fk::tool_pose(&m.legs[1], &q[2..], Frame::Trunk)
        .translation
        .vector;
    let (s, c) = 0.5f64.sin_cos();
    assert!(
        (p - Vector3::new(0.2 * s, -0.2 * c, 0.0)).norm() < 1e-15,
        "{p}"
    );
}

#[test]
fn couplings_without_a_mimic_form_and_unbounded_prismatic_joints() {
    let model = |constraints: serde_json::Value, max_m: serde_json::Value| {
        let doc = serde_json::json!({
            "format": "tarantula-model/1",
            "legs": [{"name": "l", "joints": [
                {"name": "a", "kind": "revolute", "a_m": 0.1, "alpha_deg": 0, "b_m": 0, "theta_deg": 0},
                {"name": "b", "kind": "revolute", "a_m": 0.1, "alpha_deg": 0, "b_m": 0, "theta_deg": 0},
                {"name": "c", "kind": "revolute", "a_m": 0.1, "alpha_deg": 0, "b_m": 0, "theta_deg": 0},
                {"name": "p", "kind": "prismatic", "a_m": 0, "alpha_deg": 0, "b_m": 0, "theta_deg": 0,
                 "min_m": 0, "max_m": max_m}
            ]}],
            "constraints": constraints
        });
        Model::from_json("c.json", doc).unwrap()
    };
    // c = 30 deg: a fixed joint at that value, with the same poses
    let m = model(
        serde_json::json!([{"joint": "c", "offset_deg": 30}]),
        serde_json::json!(0.2),
    );
    let text = tarantula::urdf::write(&m, 0.0).unwrap();
    assert!(
        text.contains("<joint name=\"l_c\" type=\"fixed\">"),
        "{text}"
    );
    let back = tarantula::urdf::read("c.urdf", &text, &[]).unwrap().model;
    assert_eq!(back.joint_names(), ["l.a", "l.b", "l.p"]);
    let mut q = vec![0.3, -0.4, 0.0, 0.1];
    m.apply_constraints(&mut q, 0.0);
    let a = fk::tool_pose(&m.legs[0], &q, Frame::Trunk).to_homogeneous();
    let b = fk::tool_pose(&back.legs[0], &[0.3, -0.4, 0.1], Frame::Trunk).to_homogeneous();
    assert!((a - b).abs().max() < 1e-15);
    // c = a + b follows two joints: no mimic
    let two = serde_json::json!([{"joint": "c", "terms": [{"joint": "a"}, {"joint": "b"}]}]);
    let e = tarantula::urdf::write(&model(two, serde_json::json!(0.2)), 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("'l.c' follows 2 joints"), "{e}");
    // a prismatic joint needs both limits
    let mut m = model(serde_json::json!([]), serde_json::json!(0.2));
    m.legs[0].joints[3].max = f64::INFINITY;
    let e = tarantula::urdf::write(&m, 0.0).unwrap_err().to_string();
    assert!(e.contains("'l.p'") && e.contains("limits"), "{e}");
}
