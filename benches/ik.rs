//! Inverse-kinematics throughput on one core: single-leg solves per second, closed form
//! (position, position + heading) and the numerical solver (position + heading), targets from
//! `fk` of joint values spread within the limits, each solve starting from the previous answer;
//! the numerical solver on full-pose targets from a fixed start, the problem
//! `scripts/ik_rtb_compare.py` gives Robotics Toolbox's `ikine_LM`; and a UR5's full pose, from
//! random targets and a fixed start (the problem `scripts/ik_rtb_speed.py` gives `ik_LM`) and
//! along a path, each row from the answer before.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use tarantula::fk::{self, Frame};
use tarantula::ik::{Goal, LegSolver, Method, Target};
use tarantula::model::Model;

fn bench(c: &mut Criterion) {
    let model = Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap();
    let leg = &model.legs[0];
    let n = 1000;
    let targets: Vec<(Target, Target)> = (0..n)
        .map(|i| {
            let s = i as f64 / n as f64;
            let t1 = 0.1 + 2.9 * s;
            let q = [t1, 0.48 * s, -t1, 6.0 * s];
            let p = fk::tool_pose(leg, &q, Frame::Trunk);
            let x = p.rotation * Vector3::x();
            let position = p.translation.vector;
            (
                Target {
                    position,
                    goal: Goal::Position,
                },
                Target {
                    position,
                    goal: Goal::Heading(x.y.atan2(x.x)),
                },
            )
        })
        .collect();
    let mut g = c.benchmark_group("ik");
    for (name, method, heading, count) in [
        ("closed form: position", Method::ClosedForm, false, n),
        (
            "closed form: position + heading",
            Method::ClosedForm,
            true,
            n,
        ),
        ("numeric: position + heading", Method::Numeric, true, n / 10),
    ] {
        let solver = LegSolver::new(&model, 0, 0.0, method).unwrap();
        let mut q = solver.default_seed();
        let mut reference = q.clone();
        g.throughput(Throughput::Elements(count as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                for (p, h) in &targets[..count] {
                    let t = if heading { h } else { p };
                    black_box(solver.solve(black_box(t), &reference, &mut q));
                    reference.copy_from_slice(&q);
                }
            })
        });
    }
    // the problem of scripts/ik_rtb_compare.py: full-pose targets from joint values drawn
    // within the limits, every solve from the same start (each joint's 0 moved into its limits)
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let poses: Vec<Target> = (0..100)
        .map(|_| {
            let q: Vec<f64> = leg
                .joints
                .iter()
                .map(|j| j.min + (j.max - j.min) * rng.random::<f64>())
                .collect();
            let p = fk::tool_pose(leg, &q, Frame::Trunk);
            Target {
                position: p.translation.vector,
                goal: Goal::Rotation(p.rotation),
            }
        })
        .collect();
    let solver = LegSolver::new(&model, 0, 0.0, Method::Numeric).unwrap();
    let start = solver.default_seed();
    let mut q = start.clone();
    g.throughput(Throughput::Elements(poses.len() as u64));
    g.bench_function("numeric: full pose from a fixed start", |b| {
        b.iter(|| {
            for t in &poses {
                black_box(solver.solve(black_box(t), &start, &mut q));
            }
        })
    });
    // a UR5 (the URDF of tests/data/ik), full-pose targets: random ones from a fixed start
    // (what scripts/ik_rtb_speed.py gives ik_LM), and along a smooth path from the answer before
    let ur5 = Model::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/ik/ur5.urdf"
    ))
    .unwrap();
    let arm = &ur5.legs[0];
    let full = |q: &[f64]| {
        let p = fk::tool_pose(arm, q, Frame::Trunk);
        Target {
            position: p.translation.vector,
            goal: Goal::Rotation(p.rotation),
        }
    };
    let random: Vec<Target> = (0..200)
        .map(|_| {
            let q: Vec<f64> = arm
                .joints
                .iter()
                .map(|j| j.min + (j.max - j.min) * rng.random::<f64>())
                .collect();
            full(&q)
        })
        .collect();
    let path: Vec<Target> = (0..1000)
        .map(|i| {
            let s = std::f64::consts::TAU * i as f64 / 1000.0;
            full(&[
                0.3 + 2.0 * s.sin(),
                -1.2 + 0.6 * (1.5 * s).sin(),
                1.4 + 0.8 * s.sin(),
                -1.0 + 1.5 * (2.0 * s).sin(),
                1.2 + 0.9 * s.sin(),
                0.5 + 5.0 * (0.5 * s).sin(),
            ])
        })
        .collect();
    let solver = LegSolver::new(&ur5, 0, 0.0, Method::Numeric).unwrap();
    let start = solver.default_seed();
    let mut q = start.clone();
    g.throughput(Throughput::Elements(random.len() as u64));
    g.bench_function("numeric: UR5 full pose from a fixed start", |b| {
        b.iter(|| {
            for t in &random {
                black_box(solver.solve(black_box(t), &start, &mut q));
            }
        })
    });
    let first = [0.3, -1.2, 1.4, -1.0, 1.2, 0.5];
    let mut reference = first.to_vec();
    g.throughput(Throughput::Elements(path.len() as u64));
    g.bench_function("numeric: UR5 full pose along a path", |b| {
        b.iter(|| {
            reference.copy_from_slice(&first);
            for t in &path {
                black_box(solver.solve(black_box(t), &reference, &mut q));
                reference.copy_from_slice(&q);
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
