//! Inverse-kinematics throughput on one core: single-leg solves per second, closed form
//! (position, position + heading) and the numerical solver (position + heading), targets from
//! `fk` of joint values spread within the limits, each solve starting from the previous answer.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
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
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
