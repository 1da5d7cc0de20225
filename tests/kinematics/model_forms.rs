//! The model file's link forms (standard DH with Hayati's beta, modified DH, general joints):
//! read, written back, and honoured by forward kinematics.

use approx::assert_relative_eq;
use nalgebra::{Isometry3, Matrix4, Rotation3, Unit, Vector3};
use serde_json::json;
use tarantula::fk::{self, Frame};
use tarantula::model::Model;

fn rot(axis: Vector3<f64>, angle: f64) -> Matrix4<f64> {
    Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle).to_homogeneous()
}

fn trans(v: Vector3<f64>) -> Matrix4<f64> {
    Matrix4::new_translation(&v)
}

fn pose(t: &Isometry3<f64>) -> Matrix4<f64> {
    t.to_homogeneous()
}

/// A two-joint standard-DH leg with Hayati's beta on the first link (nearly parallel axes).
fn beta_model() -> serde_json::Value {
    json!({
        "format": "tarantula-model/1",
        "legs": [{
            "name": "arm",
            "base": {"translation_m": [0.1, 0.0, 0.2], "rpy_deg": [0.0, 0.0, 30.0]},
            "tool": {"translation_mm": [0.0, 0.0, 50.0]},
            "joints": [
                {"name": "q1", "kind": "revolute", "a_m": 0.4, "alpha_deg": 0.5, "b_m": 0.05,
                 "theta_deg": 10.0, "beta_deg": 1.5},
                {"name": "q2", "kind": "prismatic", "a_m": 0.0, "alpha_deg": 0.0, "b_m": 0.1,
                 "theta_deg": 0.0, "min_m": 0.0, "max_m": 0.3}
            ]
        }]
    })
}

#[test]
fn hayati_beta_is_read_honoured_by_fk_and_written_back() {
    let m = Model::from_json("beta.json", beta_model()).unwrap();
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    let d = |v: f64| v.to_radians();
    for &(q1, q2) in &[(0.0, 0.0), (0.7, 0.12), (-2.1, 0.3)] {
        let got = fk::tool_pose(&m.legs[0], &[q1, q2], Frame::Trunk);
        // trunk -> base, link 1 with beta about its new y, link 2 (prismatic), tool
        let expected = trans(Vector3::new(0.1, 0.0, 0.2))
            * rot(z, d(30.0))
            * trans(z * 0.05)
            * rot(z, d(10.0) + q1)
            * trans(x * 0.4)
            * rot(x, d(0.5))
            * rot(y, d(1.5))
            * trans(z * (0.1 + q2))
            * trans(z * 0.05);
        assert_relative_eq!(pose(&got), expected, epsilon = 1e-14);
    }
    let doc = m.to_json();
    let joints = &doc["legs"][0]["joints"];
    assert_relative_eq!(
        joints[0]["beta_deg"].as_f64().unwrap(),
        1.5,
        epsilon = 1e-12
    );
    assert!(joints[1].get("beta_deg").is_none(), "beta 0 is not written");
    let again = Model::from_json("again.json", doc).unwrap();
    for (a, b) in m.legs[0].joints.iter().zip(&again.legs[0].joints) {
        let (a, b) = (a.dh().unwrap(), b.dh().unwrap());
        assert_relative_eq!(a.beta, b.beta, epsilon = 1e-15);
        assert_relative_eq!(a.alpha, b.alpha, epsilon = 1e-15);
    }
}

#[test]
fn beta_in_other_units_and_without_a_unit() {
    let mut v = beta_model();
    v["legs"][0]["joints"][0]
        .as_object_mut()
        .unwrap()
        .remove("beta_deg");
    v["legs"][0]["joints"][0]["beta_rad"] = json!(0.02);
    let m = Model::from_json("rad.json", v.clone()).unwrap();
    assert_eq!(m.legs[0].joints[0].dh().unwrap().beta, 0.02);
    v["legs"][0]["joints"][0]
        .as_object_mut()
        .unwrap()
        .remove("beta_rad");
    v["legs"][0]["joints"][0]["beta"] = json!(0.02);
    let e = Model::from_json("bare.json", v).unwrap_err().to_string();
    assert!(
        e.contains("legs[0].joints[0].beta") && e.contains("unit"),
        "{e}"
    );
}

use nalgebra::{Translation3, UnitQuaternion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tarantula::dh::{Convention, Dh, Joint, JointKind, Link};
use tarantula::model::{EXACT, Leg};

/// The standard-DH chain as a product of elementary 4x4 matrices (Eq. A1 with beta), straight
/// from its parameters: the truth the other forms are compared with.
fn standard_product(
    base: &Isometry3<f64>,
    rows: &[(JointKind, Dh)],
    tool: &Isometry3<f64>,
    q: &[f64],
) -> Matrix4<f64> {
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    let mut t = pose(base);
    for (&(kind, d), &qi) in rows.iter().zip(q) {
        let (theta, b) = match kind {
            JointKind::Revolute => (d.theta + qi, d.b),
            JointKind::Prismatic => (d.theta, d.b + qi),
        };
        t *= trans(z * b) * rot(z, theta) * trans(x * d.a) * rot(x, d.alpha) * rot(y, d.beta);
    }
    t * pose(tool)
}

fn random_pose(rng: &mut ChaCha8Rng) -> Isometry3<f64> {
    let mut v = || rng.random_range(-1.0..1.0);
    Isometry3::from_parts(
        Translation3::new(v(), v(), v()),
        UnitQuaternion::from_euler_angles(3.0 * v(), 1.5 * v(), 3.0 * v()),
    )
}

/// A random angle, one time in three an axis-aligned one (0, +-90, 180 deg) as DH tables have.
fn random_angle(rng: &mut ChaCha8Rng) -> f64 {
    if rng.random_range(0..3) == 0 {
        f64::from(rng.random_range(-1..3)) * std::f64::consts::FRAC_PI_2
    } else {
        rng.random_range(-3.1..3.1)
    }
}

/// A random standard-DH chain of 1 to 7 mixed joints (beta only on the last, where it has a
/// modified-DH form), with a random base and tool.
fn random_chain(rng: &mut ChaCha8Rng) -> (Isometry3<f64>, Vec<(JointKind, Dh)>, Isometry3<f64>) {
    let n = rng.random_range(1..8);
    let rows = (0..n)
        .map(|i| {
            let kind = if rng.random_range(0..3) == 0 {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            let d = Dh {
                a: rng.random_range(-0.5..0.5),
                alpha: random_angle(rng),
                b: rng.random_range(-0.5..0.5),
                theta: random_angle(rng),
                beta: if i == n - 1 {
                    rng.random_range(-0.1..0.1)
                } else {
                    0.0
                },
            };
            (kind, d)
        })
        .collect();
    (random_pose(rng), rows, random_pose(rng))
}

fn leg_of(base: &Isometry3<f64>, rows: &[(JointKind, Dh)], tool: &Isometry3<f64>) -> Leg {
    let joints = rows
        .iter()
        .enumerate()
        .map(|(i, &(kind, d))| {
            let inf = f64::INFINITY;
            let (min, max) = match kind {
                JointKind::Revolute => (-inf, inf),
                JointKind::Prismatic => (-1.0, 1.0),
            };
            Joint::with_link(format!("q{i}"), kind, Link::Standard(d), min, max)
        })
        .collect();
    Leg::new("leg", *base, *tool, joints)
}

fn assert_same_pose(got: &Isometry3<f64>, expected: &Matrix4<f64>, what: &str) {
    let g = pose(got);
    let dp = (g.fixed_view::<3, 1>(0, 3) - expected.fixed_view::<3, 1>(0, 3)).norm();
    let dr = (g.fixed_view::<3, 3>(0, 0) - expected.fixed_view::<3, 3>(0, 0))
        .abs()
        .max();
    assert!(
        dp < 1e-12 && dr < 1e-12,
        "{what}: position off by {dp:.3e} m, rotation by {dr:.3e}"
    );
}

#[test]
fn random_chains_give_the_same_poses_in_every_form_and_through_urdf() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut through_axes = 0;
    for chain in 0..200 {
        let (base, rows, tool) = random_chain(&mut rng);
        let standard = leg_of(&base, &rows, &tool);
        let modified = standard.to_modified(EXACT).unwrap();
        let general = standard.to_general();
        // back from the general form, which checks the exactness test of each origin
        let modified_again = general.to_modified(EXACT).unwrap();
        let standard_again = modified.to_standard(EXACT).unwrap();
        assert_eq!(modified.convention(), Some(Convention::Modified));
        assert_eq!(standard_again.convention(), Some(Convention::Standard));
        let model = Model::new("r", vec![general.clone()], vec![], 0.0, None).unwrap();
        let text = tarantula::urdf::write(&model, 0.0).unwrap();
        let urdf = tarantula::urdf::read("r.urdf", &text, &[]).unwrap().model;
        assert_eq!(urdf.legs.len(), 1);
        // beta on a joint before the last: no modified form of its own frames, one through
        // its axes (here never within 0.5 deg of parallel)
        // its axes (0.57 deg from parallel where alpha is 0 or 180 deg: a long normal)
        let mut with_beta = rows.clone();
        let mut beta_modified = None;
        if rows.len() > 1 {
            with_beta[0].1.beta = 0.01;
            let leg = leg_of(&base, &with_beta, &tool);
            beta_modified = Some(leg.to_modified(EXACT).unwrap());
            through_axes += 1;
        }
        for _ in 0..5 {
            let q: Vec<f64> = rows
                .iter()
                .map(|(k, _)| match k {
                    JointKind::Revolute => rng.random_range(-3.1..3.1),
                    JointKind::Prismatic => rng.random_range(-1.0..1.0),
                })
                .collect();
            let expected = standard_product(&base, &rows, &tool, &q);
            for (what, leg) in [
                ("standard", &standard),
                ("modified", &modified),
                ("general", &general),
                ("general -> modified", &modified_again),
                ("modified -> standard", &standard_again),
                ("URDF round trip", &urdf.legs[0]),
            ] {
                let got = fk::tool_pose(leg, &q, Frame::Trunk);
                assert_same_pose(&got, &expected, &format!("chain {chain}, {what}"));
            }
            if let Some(m) = &beta_modified {
                // through axes up to 0.57 deg apart, whose common normal runs 100 lengths out
                let got = pose(&fk::tool_pose(m, &q, Frame::Trunk));
                let expected = standard_product(&base, &with_beta, &tool, &q);
                let d = (got - expected).abs().max();
                assert!(d < 1e-9, "chain {chain}, beta -> modified: {d:.3e}");
            }
        }
    }
    assert!(through_axes > 100);
}

#[test]
fn random_general_chains_agree_with_their_matrix_product_and_urdf() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for chain in 0..200 {
        let n = rng.random_range(1..8);
        let joints: Vec<Joint> = (0..n)
            .map(|i| {
                let kind = if rng.random_range(0..3) == 0 {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                };
                let axis = Unit::new_normalize(Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(0.1..1.0),
                ));
                let link = Link::General {
                    origin: random_pose(&mut rng),
                    axis,
                };
                Joint::with_link(format!("j{i}"), kind, link, -2.0, 2.0)
            })
            .collect();
        let (base, tool) = (random_pose(&mut rng), random_pose(&mut rng));
        let leg = Leg::new("leg", base, tool, joints.clone());
        let model = Model::new("g", vec![leg.clone()], vec![], 0.0, None).unwrap();
        let text = tarantula::urdf::write(&model, 0.0).unwrap();
        let back = tarantula::urdf::read("g.urdf", &text, &[]).unwrap().model;
        let json = Model::from_json("g.json", model.to_json()).unwrap();
        let q: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let mut expected = pose(&base);
        for (j, &qi) in joints.iter().zip(&q) {
            let Link::General { origin, axis } = j.link() else {
                unreachable!()
            };
            expected *= pose(origin)
                * match j.kind {
                    JointKind::Revolute => rot(axis.into_inner(), qi),
                    JointKind::Prismatic => trans(axis.into_inner() * qi),
                };
        }
        expected *= pose(&tool);
        for (what, l) in [
            ("general", &leg),
            ("URDF", &back.legs[0]),
            ("JSON", &json.legs[0]),
        ] {
            let got = fk::tool_pose(l, &q, Frame::Trunk);
            assert_same_pose(&got, &expected, &format!("chain {chain}, {what}"));
        }
    }
}

/// Craig's Puma 560 (Introduction to Robotics, 3rd ed., Fig. 3.21 and Eq. 3.14):
/// a2 = 431.8 mm, a3 = 20.32 mm, d3 = 124.46 mm, d4 = 431.8 mm.
const PUMA: (f64, f64, f64, f64) = (0.4318, 0.02032, 0.12446, 0.4318);

/// `data/puma560.json`: the arm in Craig's modified DH, as shipped.
fn puma_modified() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/puma560.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The same arm in standard DH, converted by hand: row i takes theta_i, d_i of modified row i
/// and a, alpha of modified row i + 1.
fn puma_standard() -> serde_json::Value {
    let (a2, a3, d3, d4) = PUMA;
    let row = |n: usize, a: f64, alpha: f64, b: f64| {
        json!({"name": format!("q{n}"), "kind": "revolute", "a_m": a, "alpha_deg": alpha,
               "b_m": b, "theta_deg": 0.0})
    };
    json!({
        "format": "tarantula-model/1",
        "legs": [{"name": "arm", "dh_convention": "standard", "joints": [
            row(1, 0.0, -90.0, 0.0), row(2, a2, 0.0, 0.0), row(3, a3, -90.0, d3),
            row(4, 0.0, 90.0, d4), row(5, 0.0, -90.0, 0.0), row(6, 0.0, 0.0, 0.0)
        ]}]
    })
}

/// Craig's closed form of the Puma's 0T6 (Eq. 3.14).
fn puma_closed_form(q: &[f64]) -> Matrix4<f64> {
    let (a2, a3, d3, d4) = PUMA;
    let (s1, c1) = q[0].sin_cos();
    let (s2, c2) = q[1].sin_cos();
    let (s4, c4) = q[3].sin_cos();
    let (s5, c5) = q[4].sin_cos();
    let (s6, c6) = q[5].sin_cos();
    let (s23, c23) = (q[1] + q[2]).sin_cos();
    let r11 = c1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) + s1 * (s4 * c5 * c6 + c4 * s6);
    let r21 = s1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) - c1 * (s4 * c5 * c6 + c4 * s6);
    let r31 = -s23 * (c4 * c5 * c6 - s4 * s6) - c23 * s5 * c6;
    let r12 =
        c1 * (c23 * (-c4 * c5 * s6 - s4 * c6) + s23 * s5 * s6) + s1 * (c4 * c6 - s4 * c5 * s6);
    let r22 =
        s1 * (c23 * (-c4 * c5 * s6 - s4 * c6) + s23 * s5 * s6) - c1 * (c4 * c6 - s4 * c5 * s6);
    let r32 = -s23 * (-c4 * c5 * s6 - s4 * c6) + c23 * s5 * s6;
    let r13 = -c1 * (c23 * c4 * s5 + s23 * c5) - s1 * s4 * s5;
    let r23 = -s1 * (c23 * c4 * s5 + s23 * c5) + c1 * s4 * s5;
    let r33 = s23 * c4 * s5 - c23 * c5;
    let px = c1 * (a2 * c2 + a3 * c23 - d4 * s23) - d3 * s1;
    let py = s1 * (a2 * c2 + a3 * c23 - d4 * s23) + d3 * c1;
    let pz = -a3 * s23 - a2 * s2 - d4 * c23;
    Matrix4::new(
        r11, r12, r13, px, //
        r21, r22, r23, py, //
        r31, r32, r33, pz, //
        0.0, 0.0, 0.0, 1.0,
    )
}

#[test]
fn craigs_puma_560_in_modified_dh_matches_its_closed_form_and_standard_dh() {
    let modified = Model::from_json("puma-mdh.json", puma_modified()).unwrap();
    let standard = Model::from_json("puma-dh.json", puma_standard()).unwrap();
    let converted = modified.legs[0].to_standard(EXACT).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(560);
    for _ in 0..200 {
        let q: Vec<f64> = (0..6).map(|_| rng.random_range(-3.1..3.1)).collect();
        let truth = puma_closed_form(&q);
        for (what, leg) in [
            ("modified", &modified.legs[0]),
            ("standard", &standard.legs[0]),
            ("modified -> standard", &converted),
        ] {
            assert_same_pose(&fk::tool_pose(leg, &q, Frame::Trunk), &truth, what);
        }
    }
    // The conversion gives the hand-converted table.
    for (c, h) in converted.joints.iter().zip(&standard.legs[0].joints) {
        let (c, h) = (c.dh().unwrap(), h.dh().unwrap());
        for (x, y) in [
            (c.a, h.a),
            (c.alpha, h.alpha),
            (c.b, h.b),
            (c.theta, h.theta),
        ] {
            assert!((x - y).abs() < 1e-15, "{c:?} vs {h:?}");
        }
    }
}

#[test]
fn each_leg_is_written_back_in_its_form() {
    let mut v = puma_modified();
    let std_leg = puma_standard()["legs"][0].clone();
    let mut other = std_leg.clone();
    other["name"] = json!("arm2");
    v["legs"].as_array_mut().unwrap().push(other);
    let m = Model::from_json("two.json", v).unwrap();
    let doc = m.to_json();
    assert_eq!(doc["legs"][0]["dh_convention"], "modified");
    assert!(doc["legs"][0]["joints"][2].get("d_m").is_some());
    assert!(
        doc["legs"][1].get("dh_convention").is_none(),
        "standard is the default"
    );
    assert!(doc["legs"][1]["joints"][2].get("b_m").is_some());
    let again = Model::from_json("again.json", doc).unwrap();
    assert_eq!(again, m);
}

#[test]
fn joint_axes_are_the_same_lines_in_every_form() {
    let m = Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for leg in &m.legs {
        let forms = [
            leg.clone(),
            leg.to_modified(EXACT).unwrap(),
            leg.to_general(),
        ];
        for _ in 0..20 {
            let q: Vec<f64> = (0..4).map(|_| rng.random_range(-1.5..1.5)).collect();
            for i in 0..4 {
                let (p0, u0) = fk::joint_axis(leg, &q, i, Frame::Trunk);
                for f in &forms[1..] {
                    let (p, u) = fk::joint_axis(f, &q, i, Frame::Trunk);
                    assert!((u - u0).norm() < 1e-12, "joint {i}: direction {u} vs {u0}");
                    // the same line: the points differ along it only
                    assert!(
                        (p - p0).cross(&u0).norm() < 1e-12,
                        "joint {i}: {p} off {p0}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_nominal_leg_in_any_form_gives_the_same_differences() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let nominal = Model::load(&format!("{dir}/data/tarantula.json")).unwrap();
    let identified = Model::load(&format!("{dir}/data/tarantula-identified.json")).unwrap();
    for (id, nom) in identified.legs.iter().zip(&nominal.legs) {
        let expected = tarantula::identify::parameter_differences(id, nom).unwrap();
        for form in [nom.to_modified(EXACT).unwrap(), nom.to_general()] {
            let got = tarantula::identify::parameter_differences(id, &form).unwrap();
            assert_eq!(got.len(), expected.len());
            for (g, e) in got.iter().zip(&expected) {
                for k in 0..4 {
                    assert!((g[k] - e[k]).abs() < 1e-12, "{g:?} vs {e:?}");
                }
            }
        }
    }
}

#[test]
fn a_leg_of_mixed_forms_is_written_as_general_joints_and_reads_back() {
    let inf = f64::INFINITY;
    let joints = vec![
        Joint::revolute("s", 0.2, 0.3, 0.1, 0.4),
        Joint::with_link(
            "m",
            JointKind::Prismatic,
            Link::Modified(tarantula::dh::Mdh {
                a: 0.1,
                alpha: -0.5,
                theta: 0.2,
                d: 0.3,
            }),
            -inf,
            inf,
        ),
    ];
    let leg = Leg::new(
        "mixed",
        Isometry3::identity(),
        Isometry3::identity(),
        joints,
    );
    assert_eq!(leg.convention(), None);
    let m = Model::new("mixed", vec![leg], vec![], 0.0, None).unwrap();
    let doc = m.to_json();
    assert_eq!(doc["legs"][0]["dh_convention"], "general");
    let back = Model::from_json("mixed.json", doc).unwrap();
    let q = [0.7, 0.25];
    let (a, b) = (
        fk::tool_pose(&m.legs[0], &q, Frame::Trunk),
        fk::tool_pose(&back.legs[0], &q, Frame::Trunk),
    );
    assert_same_pose(&b, &pose(&a), "mixed leg read back");
}
