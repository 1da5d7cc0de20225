//! Inverse kinematics against forward kinematics: random reachable targets (joint values drawn
//! within the limits, their contact poses computed by `fk`) must be reached to 1e-9 m, by the
//! closed form and by the numerical solver, on every leg, at psi 0 and +-10 deg.

use nalgebra::{Isometry3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tarantula::dh::{Dh, Link};
use tarantula::fk::{self, Frame};
use tarantula::ik::{Goal, LegSolver, Method, Status, Target};
use tarantula::model::{Leg, Model};
use tarantula::units::deg;

fn nominal() -> Model {
    Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap()
}

/// Joint values of leg `l` within its limits that satisfy the leg's ground constraint
/// (`theta3 = -theta1 + gain psi`, the gain read from the model).
fn draw(model: &Model, l: usize, psi: f64, rng: &mut ChaCha8Rng) -> Option<Vec<f64>> {
    let leg = &model.legs[l];
    let mut q: Vec<f64> = leg
        .joints
        .iter()
        .map(|j| j.min + (j.max - j.min) * rng.random::<f64>())
        .collect();
    let o = model.leg_offset(l);
    let gain = model
        .constraints
        .iter()
        .find(|c| c.joint == o + 2)
        .unwrap()
        .psi_gain;
    q[2] = -q[0] + gain * psi;
    leg.joints
        .iter()
        .zip(&q)
        .all(|(j, &v)| j.within_limits(v))
        .then_some(q)
}

fn check_leg(model: &Model, method: Method, goal: fn(&Isometry3<f64>) -> Goal, trials: usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for psi_deg in [0.0, 10.0, -10.0] {
        let psi = deg(psi_deg);
        for l in 0..model.legs.len() {
            let solver = LegSolver::new(model, l, psi, method).unwrap();
            assert_eq!(solver.has_closed_form(), method != Method::Numeric);
            let leg = &model.legs[l];
            let mut reference = solver.default_seed();
            let mut q = vec![0.0; 4];
            let mut solved = 0;
            while solved < trials {
                let Some(truth) = draw(model, l, psi, &mut rng) else {
                    continue;
                };
                let pose = fk::tool_pose(leg, &truth, Frame::Trunk);
                let target = Target {
                    position: pose.translation.vector,
                    goal: goal(&pose),
                };
                let s = solver.solve(&target, &reference, &mut q);
                assert_eq!(
                    s.status,
                    Status::Ok,
                    "leg {l} psi {psi_deg}: {truth:?} -> {s:?}"
                );
                let back = fk::tool_pose(leg, &q, Frame::Trunk);
                let err = (back.translation.vector - target.position).norm();
                assert!(
                    err <= 1e-9,
                    "leg {l} psi {psi_deg}: miss {err} m for {truth:?}, got {q:?}"
                );
                for (j, v) in leg.joints.iter().zip(&q) {
                    assert!(j.within_limits(*v), "{q:?} outside the limits");
                }
                if let Goal::Rotation(r) = target.goal {
                    assert!(back.rotation.angle_to(&r) <= 1e-9, "{truth:?} -> {q:?}");
                }
                if let Goal::Heading(h) = target.goal {
                    let x = back.rotation * Vector3::x();
                    assert!(tarantula::units::wrap_pi(x.y.atan2(x.x) - h).abs() <= 1e-9);
                }
                // the ground constraint holds in the answer unless the orientation was given
                if !matches!(target.goal, Goal::Rotation(_)) {
                    assert!((q[0] + q[2] - (truth[0] + truth[2])).abs() <= 1e-12);
                }
                reference = q.clone();
                solved += 1;
            }
        }
    }
}

fn position(_: &Isometry3<f64>) -> Goal {
    Goal::Position
}

fn heading(p: &Isometry3<f64>) -> Goal {
    let x = p.rotation * Vector3::x();
    Goal::Heading(x.y.atan2(x.x))
}

fn rotation(p: &Isometry3<f64>) -> Goal {
    Goal::Rotation(p.rotation)
}

#[test]
fn closed_form_reaches_random_targets_on_every_leg() {
    let m = nominal();
    check_leg(&m, Method::ClosedForm, position, 300);
    check_leg(&m, Method::ClosedForm, heading, 300);
    check_leg(&m, Method::ClosedForm, rotation, 300);
}

#[test]
fn numerical_solver_reaches_random_targets_on_every_leg() {
    let m = nominal();
    check_leg(&m, Method::Numeric, position, 60);
    check_leg(&m, Method::Numeric, heading, 60);
    check_leg(&m, Method::Numeric, rotation, 60);
}

/// The nominal leg with its distal axis tilted 10 deg out of parallel: no closed form.
fn tilted_leg_model() -> Model {
    use std::f64::consts::FRAC_PI_2 as H;
    let m = nominal();
    let l = &m.legs[0];
    let mut joints = l.joints.clone();
    let dh = *joints[1].dh().expect("the nominal leg is standard DH");
    joints[1] = joints[1].relinked(Link::Standard(Dh {
        alpha: -H + deg(10.0),
        ..dh
    }));
    let leg = Leg::new("leg1", *l.base(), *l.tool(), joints);
    Model::new("tilted", vec![leg], vec![], m.wheel_radius, None).unwrap()
}

#[test]
fn a_chain_without_closed_form_goes_to_the_numerical_solver() {
    let m = tilted_leg_model();
    assert!(LegSolver::new(&m, 0, 0.0, Method::ClosedForm).is_err());
    let solver = LegSolver::new(&m, 0, 0.0, Method::Auto).unwrap();
    assert!(!solver.has_closed_form());
    let leg = &m.legs[0];
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut q = vec![0.0; 4];
    let mut reference = solver.default_seed();
    for _ in 0..100 {
        let truth: Vec<f64> = leg
            .joints
            .iter()
            .map(|j| j.min + (j.max - j.min) * rng.random::<f64>())
            .collect();
        let pose = fk::tool_pose(leg, &truth, Frame::Trunk);
        for goal in [Goal::Rotation(pose.rotation), heading(&pose)] {
            let target = Target {
                position: pose.translation.vector,
                goal,
            };
            let s = solver.solve(&target, &reference, &mut q);
            assert_eq!(s.status, Status::Ok, "{truth:?}: {s:?}");
            let back = fk::tool_pose(leg, &q, Frame::Trunk);
            assert!((back.translation.vector - target.position).norm() <= 1e-9);
        }
        reference = q.clone();
    }
}

#[test]
fn targets_out_of_reach_or_limits_get_a_status_and_the_distance_left() {
    let m = nominal();
    for method in [Method::ClosedForm, Method::Numeric] {
        let solver = LegSolver::new(&m, 0, 0.0, method).unwrap();
        let leg = &m.legs[0];
        let base = leg.base().translation.vector;
        let seed = solver.default_seed();
        let mut q = vec![0.0; 4];
        // theta1 = -30 deg mirrors leg 1 across its hip, outside 0..180 deg: the nearest point
        // within the limits is straight below the hip, 0.67 sin 30 deg = 0.335 m away; 3 m
        // below the hip, the leg stretched down (0.47 + 0.48 + 0.1 + 0.035 m) is 1.915 m short.
        let mirrored = [deg(-30.0), 0.2, deg(30.0), 0.0];
        let cases = [
            (
                fk::tool_pose(leg, &mirrored, Frame::Trunk)
                    .translation
                    .vector,
                Status::Limit,
                0.335,
            ),
            (
                base - Vector3::new(0.0, 0.0, 3.0),
                Status::Unreachable,
                1.915,
            ),
        ];
        for (p, status, left) in cases {
            let target = Target {
                position: p,
                goal: Goal::Position,
            };
            let s = solver.solve(&target, &seed, &mut q);
            assert_eq!(s.status, status, "{method:?}");
            assert!((s.miss.distance - left).abs() < 1e-6, "{method:?} {s:?}");
            assert!(leg.joints.iter().zip(&q).all(|(j, v)| j.within_limits(*v)));
            let back = fk::tool_pose(leg, &q, Frame::Trunk).translation.vector;
            assert!(((back - p).norm() - s.miss.distance).abs() < 1e-12);
        }
    }
}
