//! The numerical solver on arms written as their makers publish them: a UR5-like 6-DoF arm and
//! a Panda-like redundant 7-DoF arm (rpy origins, offsets along the links, a tool frame on a
//! fixed joint) and a quadruped leg with wide-range joints (ANYmal style, a fixed frame with an
//! rpy turn before the first joint), as URDF text written here and read by the URDF reader;
//! every reached pose is checked by a forward kinematics written here from the same numbers
//! (rpy matrices and Rodrigues' rotations multiplied out as 4x4 matrices).
//!
//! - 100,000 random reachable full-pose targets on each arm from a fixed start: every one
//!   reached (no false `unreachable` or `limit`), within the limits, the pose to 1e-9;
//! - smooth paths, each row from the previous row's answer: the answer follows the path that
//!   made the targets (no branch changes, no whole turns) on the leg and the 6-DoF arm, and
//!   moves as little as the path on the redundant arm and on position-only targets.

use nalgebra::{Matrix4, Rotation3, Unit, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};
use tarantula::ik::{Goal, LegSolver, Method, Status, Target};
use tarantula::model::Model;

/// One joint of a published chain: origin (xyz, rpy), axis, limits; `None` limits = fixed.
struct J {
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    limits: Option<(f64, f64)>,
}

const fn rev(xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3], lo: f64, hi: f64) -> J {
    J {
        xyz,
        rpy,
        axis,
        limits: Some((lo, hi)),
    }
}

const fn fixed(xyz: [f64; 3], rpy: [f64; 3]) -> J {
    J {
        xyz,
        rpy,
        axis: [1.0, 0.0, 0.0],
        limits: None,
    }
}

/// ur_description's ur5 (tool0 on wrist 3, the elbow limited to half a turn each way).
fn ur5() -> Vec<J> {
    let z = [0.0, 0.0, 1.0];
    let y = [0.0, 1.0, 0.0];
    vec![
        rev([0.0, 0.0, 0.089159], [0.0; 3], z, -TAU, TAU),
        rev([0.0, 0.13585, 0.0], [0.0, FRAC_PI_2, 0.0], y, -TAU, TAU),
        rev([0.0, -0.1197, 0.425], [0.0; 3], y, -PI, PI),
        rev([0.0, 0.0, 0.39225], [0.0, FRAC_PI_2, 0.0], y, -TAU, TAU),
        rev([0.0, 0.093, 0.0], [0.0; 3], z, -TAU, TAU),
        rev([0.0, 0.0, 0.09465], [0.0; 3], y, -TAU, TAU),
        fixed([0.0, 0.0823, 0.0], [-FRAC_PI_2, 0.0, 0.0]),
    ]
}

/// franka_description's panda arm, flange and hand (the TCP 0.1034 m past the hand).
fn panda() -> Vec<J> {
    let z = [0.0, 0.0, 1.0];
    vec![
        rev([0.0, 0.0, 0.333], [0.0; 3], z, -2.8973, 2.8973),
        rev([0.0; 3], [-FRAC_PI_2, 0.0, 0.0], z, -1.7628, 1.7628),
        rev(
            [0.0, -0.316, 0.0],
            [FRAC_PI_2, 0.0, 0.0],
            z,
            -2.8973,
            2.8973,
        ),
        rev(
            [0.0825, 0.0, 0.0],
            [FRAC_PI_2, 0.0, 0.0],
            z,
            -3.0718,
            -0.0698,
        ),
        rev(
            [-0.0825, 0.384, 0.0],
            [-FRAC_PI_2, 0.0, 0.0],
            z,
            -2.8973,
            2.8973,
        ),
        rev([0.0; 3], [FRAC_PI_2, 0.0, 0.0], z, -0.0175, 3.7525),
        rev([0.088, 0.0, 0.0], [FRAC_PI_2, 0.0, 0.0], z, -2.8973, 2.8973),
        fixed([0.0, 0.0, 0.107], [0.0; 3]),
        fixed([0.0; 3], [0.0, 0.0, -FRAC_PI_4]),
        fixed([0.0, 0.0, 0.1034], [0.0; 3]),
    ]
}

/// An ANYmal-style left-front leg: joints of a turn and a half each way, the hip frame turned
/// 150 deg about x and back, the foot off the shank's axis.
fn quadruped_leg() -> Vec<J> {
    let (x, y) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    let turn = 2.61799387799;
    vec![
        fixed([0.2999, 0.104, 0.0], [turn, 0.0, 0.0]),
        rev([0.0; 3], [-turn, 0.0, 0.0], x, -9.42, 9.42),
        rev([0.0599, 0.08381, 0.0], [0.0; 3], y, -9.42, 9.42),
        rev([0.0, 0.1003, -0.285], [0.0; 3], y, -9.42, 9.42),
        fixed([0.08795, 0.01305, -0.33797], [0.0; 3]),
    ]
}

fn urdf(name: &str, chain: &[J]) -> String {
    let mut s =
        format!("<?xml version=\"1.0\"?>\n<robot name=\"{name}\">\n  <link name=\"base_link\"/>\n");
    let f = |v: [f64; 3]| format!("{} {} {}", v[0], v[1], v[2]);
    for (i, j) in chain.iter().enumerate() {
        let (parent, child) = (
            if i == 0 {
                "base_link".to_string()
            } else {
                format!("link{i}")
            },
            if i + 1 == chain.len() {
                "tool0".to_string()
            } else {
                format!("link{}", i + 1)
            },
        );
        s += &format!("  <link name=\"{child}\"/>\n");
        match j.limits {
            Some((lo, hi)) => {
                s += &format!(
                    "  <joint name=\"joint{}\" type=\"revolute\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/>\n    <axis xyz=\"{}\"/>\n    <limit lower=\"{lo}\" upper=\"{hi}\" effort=\"150\" velocity=\"3.15\"/>\n  </joint>\n",
                    i + 1,
                    f(j.xyz),
                    f(j.rpy),
                    f(j.axis)
                );
            }
            None => {
                s += &format!(
                    "  <joint name=\"fixed{}\" type=\"fixed\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/>\n  </joint>\n",
                    i + 1,
                    f(j.xyz),
                    f(j.rpy)
                );
            }
        }
    }
    s + "</robot>\n"
}

fn load(name: &str, chain: &[J]) -> Model {
    tarantula::urdf::read(name, &urdf(name, chain), &["tool0".to_string()])
        .unwrap()
        .model
}

/// The chain's tool pose by 4x4 matrices: origin = Trans(xyz) Rz(y) Ry(p) Rx(r), then the
/// rotation about the axis by the joint value.
fn forward(chain: &[J], q: &[f64]) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    let mut k = 0;
    let rot = |axis: [f64; 3], a: f64| -> Matrix4<f64> {
        Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), a).to_homogeneous()
    };
    for j in chain {
        let origin = Matrix4::new_translation(&Vector3::from(j.xyz))
            * rot([0.0, 0.0, 1.0], j.rpy[2])
            * rot([0.0, 1.0, 0.0], j.rpy[1])
            * rot([1.0, 0.0, 0.0], j.rpy[0]);
        t *= origin;
        if j.limits.is_some() {
            t *= rot(j.axis, q[k]);
            k += 1;
        }
    }
    t
}

fn limits(chain: &[J]) -> Vec<(f64, f64)> {
    chain.iter().filter_map(|j| j.limits).collect()
}

fn target(chain: &[J], q: &[f64], full: bool) -> Target {
    let t = forward(chain, q);
    let r = Rotation3::from_matrix(&t.fixed_view::<3, 3>(0, 0).into_owned());
    Target {
        position: t.fixed_view::<3, 1>(0, 3).into_owned(),
        goal: if full {
            Goal::Rotation(UnitQuaternion::from_rotation_matrix(&r))
        } else {
            Goal::Position
        },
    }
}

/// Position (m) and orientation (rad) error of `q` against `target` by this file's kinematics.
fn error(chain: &[J], q: &[f64], target: &Target) -> (f64, f64) {
    let t = forward(chain, q);
    let p: Vector3<f64> = t.fixed_view::<3, 1>(0, 3).into_owned();
    let angle = match target.goal {
        Goal::Rotation(r) => {
            let m = Rotation3::from_matrix(&t.fixed_view::<3, 3>(0, 0).into_owned());
            UnitQuaternion::from_rotation_matrix(&m).angle_to(&r)
        }
        _ => 0.0,
    };
    ((p - target.position).norm(), angle)
}

fn within(lim: &[(f64, f64)], q: &[f64]) -> bool {
    lim.iter()
        .zip(q)
        .all(|(&(lo, hi), &v)| v >= lo - 1e-9 && v <= hi + 1e-9)
}

/// Random in-limit joint vectors' poses from the default start: how many not reached.
fn random_targets(chain: &[J], model: &Model, full: bool, count: usize, seed: u64) {
    let solver = LegSolver::new(model, 0, 0.0, Method::Numeric).unwrap();
    let lim = limits(chain);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let start = solver.default_seed();
    let mut q = start.clone();
    let mut missed = Vec::new();
    for _ in 0..count {
        let truth: Vec<f64> = lim
            .iter()
            .map(|&(lo, hi)| lo + (hi - lo) * rng.random::<f64>())
            .collect();
        let t = target(chain, &truth, full);
        let s = solver.solve(&t, &start, &mut q);
        let (dp, da) = error(chain, &q, &t);
        if s.status != Status::Ok || dp > 2e-9 || da > 2e-9 || !within(&lim, &q) {
            missed.push((truth, s, dp, da));
        }
    }
    assert!(
        missed.is_empty(),
        "{} of {count} reachable targets not reached, e.g. {:?}",
        missed.len(),
        &missed[..missed.len().min(3)]
    );
}

#[test]
fn every_random_reachable_full_pose_of_a_six_dof_arm_is_reached() {
    let chain = ur5();
    random_targets(&chain, &load("ur5", &chain), true, 100_000, 1);
}

#[test]
fn every_random_reachable_full_pose_of_a_redundant_arm_is_reached() {
    let chain = panda();
    random_targets(&chain, &load("panda", &chain), true, 100_000, 2);
}

/// A smooth path of joint values `q(s)`, `s` in `0..1`, as (start, amplitude, frequency) per joint.
fn path(spec: &[(f64, f64, f64)], rows: usize) -> Vec<Vec<f64>> {
    (0..rows)
        .map(|i| {
            let s = i as f64 / (rows - 1) as f64;
            spec.iter()
                .map(|&(c, a, f)| c + a * (TAU * f * s).sin())
                .collect()
        })
        .collect()
}

/// Solves the targets of `truth` row by row, each from the previous answer (the first from
/// the first row), checking every pose; the answers.
fn follow(chain: &[J], model: &Model, truth: &[Vec<f64>], full: bool) -> Vec<Vec<f64>> {
    let solver = LegSolver::new(model, 0, 0.0, Method::Numeric).unwrap();
    let lim = limits(chain);
    let mut reference = truth[0].clone();
    let mut q = reference.clone();
    let mut out = Vec::new();
    for (i, row) in truth.iter().enumerate() {
        let t = target(chain, row, full);
        let s = solver.solve(&t, &reference, &mut q);
        let (dp, da) = error(chain, &q, &t);
        assert!(
            s.status == Status::Ok && !s.branch && dp <= 2e-9 && da <= 2e-9 && within(&lim, &q),
            "row {i}: {s:?}, {dp} m, {da} rad, {q:?}"
        );
        reference.copy_from_slice(&q);
        out.push(q.clone());
    }
    out
}

/// The largest change of any joint from one row to the next.
fn largest_step(rows: &[Vec<f64>]) -> f64 {
    rows.windows(2)
        .flat_map(|w| w[0].iter().zip(&w[1]).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f64::max)
}

/// The largest joint difference between the answers and the path that made the targets.
fn largest_departure(got: &[Vec<f64>], truth: &[Vec<f64>]) -> f64 {
    got.iter()
        .zip(truth)
        .flat_map(|(g, t)| g.iter().zip(t).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f64::max)
}

/// The UR5 path: clear of the elbow's and the wrist's singularities, the last wrist over most
/// of its two turns.
fn ur5_path() -> Vec<Vec<f64>> {
    path(
        &[
            (0.3, 2.0, 1.0),
            (-1.2, 0.6, 1.5),
            (1.4, 0.8, 1.0),
            (-1.0, 1.5, 2.0),
            (1.2, 0.9, 1.0),
            (0.5, 5.0, 0.5),
        ],
        500,
    )
}

#[test]
fn a_leg_with_wide_range_joints_follows_a_path_across_whole_turns() {
    // by position: the hip's abduction over more than a turn of its range, the leg pointing
    // down (clear of the stretched, folded and level-foot singularities): the answer is the
    // path itself (the same branch, the same turn)
    let leg = quadruped_leg();
    let truth = path(&[(1.0, 4.0, 0.5), (0.4, 0.4, 1.0), (-1.2, 0.6, 1.5)], 400);
    let got = follow(&leg, &load("quadruped", &leg), &truth, false);
    assert!(largest_departure(&got, &truth) < 1e-6);
}

#[test]
fn a_six_dof_arm_follows_a_full_pose_path() {
    let arm = ur5();
    let truth = ur5_path();
    let got = follow(&arm, &load("ur5", &arm), &truth, true);
    assert!(
        largest_departure(&got, &truth) < 1e-6,
        "{}",
        largest_departure(&got, &truth)
    );
}

#[test]
fn a_six_dof_arm_by_position_keeps_its_free_wrist() {
    // three joints free: each row moves little, the last wrist (which moves no point of its
    // axis, where the tool point is) never
    let arm = ur5();
    let truth = ur5_path();
    let got = follow(&arm, &load("ur5", &arm), &truth, false);
    let step = largest_step(&truth);
    assert!(
        largest_step(&got) <= 5.0 * step,
        "{} against {step}",
        largest_step(&got)
    );
    let wrist = got
        .iter()
        .map(|q| (q[5] - truth[0][5]).abs())
        .fold(0.0, f64::max);
    assert!(wrist < 1e-9, "the free wrist moved {wrist} rad");
}

#[test]
fn a_redundant_arm_moves_as_little_as_its_path() {
    let arm = panda();
    let panda = load("panda", &arm);
    let truth = path(
        &[
            (0.2, 1.5, 1.0),
            (0.3, 0.8, 1.5),
            (-0.4, 1.2, 1.0),
            (-1.6, 0.9, 2.0),
            (0.3, 1.5, 1.0),
            (1.8, 1.2, 1.0),
            (0.0, 2.0, 0.5),
        ],
        500,
    );
    let step = largest_step(&truth);
    for full in [true, false] {
        let got = follow(&arm, &panda, &truth, full);
        assert!(
            largest_step(&got) <= 5.0 * step,
            "full pose {full}: {} against {step}",
            largest_step(&got)
        );
    }
}
