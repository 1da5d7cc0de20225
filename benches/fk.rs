//! Forward-kinematics throughput: single-leg wheel-contact poses per second on one core.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use tarantula::fk::{self, Frame};
use tarantula::model::Model;

fn bench(c: &mut Criterion) {
    let model = Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap();
    let leg = &model.legs[0];
    let n = 1000;
    let qs: Vec<[f64; 4]> = (0..n)
        .map(|i| {
            let s = i as f64 / n as f64;
            [s * 3.0, s * 0.48, -s * 3.0, s * 6.0]
        })
        .collect();
    let mut g = c.benchmark_group("fk");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("leg wheel pose", |b| {
        b.iter(|| {
            for q in &qs {
                black_box(fk::tool_pose(leg, black_box(q), Frame::Trunk));
            }
        })
    });
    let mut constrained = vec![0.0; model.joint_count()];
    g.bench_function("robot: constraints + 4 wheel poses (per leg)", |b| {
        b.iter(|| {
            for q in qs.iter().step_by(4) {
                constrained[0] = q[0];
                model.apply_constraints(&mut constrained, 0.0);
                for (l, leg) in model.legs.iter().enumerate() {
                    let o = model.leg_offset(l);
                    black_box(fk::tool_pose(leg, &constrained[o..], Frame::Trunk));
                }
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
