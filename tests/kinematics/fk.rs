//! Properties of the Tarantula model under the coupling constraints, and fk against closed forms.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use tarantula::fk::{self, Frame};
use tarantula::model::Model;
use tarantula::units::deg;

fn nominal() -> Model {
    Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap()
}

/// Joint vector of the nominal model from the independent joints (theta1 of leg 1, b2 and theta4
/// of each leg) under Eq. 4/5.
fn constrained(m: &Model, theta1: f64, b2: [f64; 4], theta4: [f64; 4], psi: f64) -> Vec<f64> {
    let mut q = vec![0.0; m.joint_count()];
    q[m.joint_index("leg1.theta1").unwrap()] = theta1;
    for k in 0..4 {
        q[m.joint_index(&format!("leg{}.b2", k + 1)).unwrap()] = b2[k];
        q[m.joint_index(&format!("leg{}.theta4", k + 1)).unwrap()] = theta4[k];
    }
    m.apply_constraints(&mut q, psi);
    q
}

fn leg_q<'a>(m: &Model, q: &'a [f64], leg: usize) -> &'a [f64] {
    &q[m.leg_offset(leg)..m.leg_offset(leg) + m.legs[leg].joints.len()]
}

#[test]
fn both_models_put_the_legs_where_the_frame_conventions_say() {
    for file in ["tarantula.json", "tarantula-identified.json"] {
        let m = Model::load(&format!("{}/data/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        assert_eq!(m.legs.len(), 4);
        assert_eq!(m.joint_count(), 16);
        let trunk = m.trunk.as_ref().unwrap();
        for (l, leg) in m.legs.iter().enumerate() {
            // Frame 0 at the trunk corner: legs 1 and 4 left (x < 0), 1 and 2 front (y > 0).
            let o = leg.base().translation.vector;
            let left = l == 0 || l == 3;
            let front = l < 2;
            let corner = Vector3::new(
                if left { -0.5 } else { 0.5 } * trunk.breadth,
                if front { 0.5 } else { -0.5 } * trunk.length,
                0.0,
            );
            assert!((o - corner).norm() < 1e-12, "{file} leg {}: {o:?}", l + 1);
            // z0 along the proximal axis (trunk y), y0 up.
            let r = leg.base().rotation;
            assert!((r * Vector3::y() - Vector3::z()).norm() < 1e-12, "{file}");
            assert!(
                (r * Vector3::z()).cross(&Vector3::y()).norm() < 1e-12,
                "{file}"
            );
            // theta1 = 0 points the leg straight down; a 10 deg swing inside the limits moves
            // the wheel outward, by the leg's length times the sine of the swing.
            let mut q = [0.0; 4];
            let down = fk::tool_pose(leg, &q, Frame::Trunk).translation.vector;
            assert!(
                (down.x - o.x).abs() < 1e-12 && down.z < -0.5,
                "{file}: {down:?}"
            );
            let j1 = &leg.joints[0];
            q[0] = if j1.max > 0.0 { deg(10.0) } else { deg(-10.0) };
            q[2] = -q[0];
            assert!(
                j1.within_limits(q[0]) && leg.joints[2].within_limits(q[2]),
                "{file}"
            );
            let out = fk::tool_pose(leg, &q, Frame::Trunk).translation.vector;
            let swing = (out.x - o.x) * if left { -1.0 } else { 1.0 };
            let reach = leg.joints[1].dh().expect("standard DH").b;
            assert!(
                (swing - reach * deg(10.0).sin()).abs() < 0.01 * reach,
                "{file} leg {}: swing {swing} m",
                l + 1
            );
        }
        // Independent joints: leg1.theta1 and every b2 and theta4.
        let independent: Vec<usize> = (0..16).filter(|&j| !m.is_dependent(j)).collect();
        assert_eq!(independent.len(), 9, "{file}");
    }
}

#[test]
fn leg_frame_pose_matches_the_closed_form_of_erratum_1() {
    // In DH frame 0: p = (a1 C1 + b2 S1 + b4' S13, a1 S1 - b2 C1 - b4' C13, 0), b4' = b4 + r.
    let m = nominal();
    let leg = &m.legs[0];
    let b4 = leg.joints[3].dh().unwrap().b + m.wheel_radius;
    for &(t1, stroke, t3) in &[(0.4, 0.1, -0.9), (1.5, 0.48, -0.2), (0.0, 0.0, 0.0)] {
        let b2 = leg.joints[1].dh().unwrap().b + stroke;
        let p = fk::tool_pose(leg, &[t1, stroke, t3, 0.7], Frame::Leg)
            .translation
            .vector;
        let e = Vector3::new(
            b2 * t1.sin() + b4 * (t1 + t3).sin(),
            -b2 * t1.cos() - b4 * (t1 + t3).cos(),
            0.0,
        );
        assert_relative_eq!(p, e, epsilon = 1e-15);
    }
}

proptest! {
    // Reproducible runs: a fixed seed, and no regression files written into the source tree.
    #![proptest_config(ProptestConfig {
        rng_seed: RngSeed::Fixed(0x7a4a_0415),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn ground_constraint_keeps_steering_axes_vertical_and_legs_in_their_planes(
        theta1 in 0.0..std::f64::consts::PI,
        b2 in proptest::array::uniform4(0.0..0.48f64),
        theta4 in proptest::array::uniform4(0.0..std::f64::consts::TAU),
    ) {
        let m = nominal();
        let q = constrained(&m, theta1, b2, theta4, 0.0);
        let mut contacts = Vec::new();
        for (l, leg) in m.legs.iter().enumerate() {
            let t = fk::tool_pose(leg, leg_q(&m, &q, l), Frame::Trunk);
            // The steering axis (tool z) points straight down, normal to level ground.
            let z = t.rotation * Vector3::z();
            prop_assert!((z - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12, "leg {}: {:?}", l + 1, z);
            // The leg stays in its frontal plane: y is the base's y.
            prop_assert!((t.translation.y - leg.base().translation.y).abs() < 1e-12);
            // Contact height: b2 cos(theta1) + b4 + r below the trunk.
            let h = (leg.joints[1].dh().unwrap().b + b2[l]) * theta1.cos() + leg.joints[3].dh().unwrap().b + m.wheel_radius;
            prop_assert!((t.translation.z + h).abs() < 1e-12);
            contacts.push(t.translation.vector);
        }
        // Mirror symmetry about the sagittal plane x = 0 for equal strokes of a pair.
        let qs = constrained(&m, theta1, [b2[0]; 4], theta4, 0.0);
        let p: Vec<Vector3<f64>> = (0..4).map(|l| fk::tool_pose(&m.legs[l], leg_q(&m, &qs, l), Frame::Trunk).translation.vector).collect();
        for (a, b) in [(0, 1), (3, 2)] {
            prop_assert!((p[a].x + p[b].x).abs() < 1e-12 && (p[a].y - p[b].y).abs() < 1e-12 && (p[a].z - p[b].z).abs() < 1e-12);
        }
        for (a, b) in [(0, 3), (1, 2)] {
            prop_assert!((p[a].x - p[b].x).abs() < 1e-12 && (p[a].y + p[b].y).abs() < 1e-12);
        }
    }

    #[test]
    fn inclined_pavement_keeps_steering_axes_normal_to_it(theta1 in 0.2..2.9f64, psi in 0.0..0.2f64) {
        // psi > 0: both pavements slope down toward the centre channel. The left pavement's
        // upward normal leans right (+x), the right one's left (-x).
        let m = nominal();
        let q = constrained(&m, theta1, [0.2; 4], [0.0; 4], psi);
        for (l, leg) in m.legs.iter().enumerate() {
            let t = fk::tool_pose(leg, leg_q(&m, &q, l), Frame::Trunk);
            let left = leg.base().translation.x < 0.0;
            let up = Vector3::new(if left { psi.sin() } else { -psi.sin() }, 0.0, psi.cos());
            let z = t.rotation * Vector3::z();
            prop_assert!((z + up).norm() < 1e-12, "leg {}: {:?} vs {:?}", l + 1, z, -up);
        }
    }
}

#[test]
fn constraints_follow_eq_4() {
    let m = nominal();
    let q = constrained(&m, deg(30.0), [0.1; 4], [0.0; 4], 0.0);
    let t = |n: &str| q[m.joint_index(n).unwrap()];
    assert_eq!(t("leg1.theta1"), t("leg4.theta1"));
    assert_eq!(t("leg1.theta1"), -t("leg2.theta1"));
    assert_eq!(t("leg1.theta1"), -t("leg3.theta1"));
    assert_eq!(t("leg2.theta3"), -t("leg2.theta1"));
}
