//! Wheel kinematics throughput: twist -> four wheel commands (inverse kinematics), with and
//! without the steering optimisation, and the least-squares forward kinematics.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use tarantula::model::Model;
use tarantula::wheels::swerve::{self, Command, Twist};
use tarantula::wheels::{Base, config};

fn nominal_base() -> Base {
    let model = Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap();
    let settings = config::Settings {
        theta1: Some(0.4),
        b2: Some(0.2),
        constrained: true,
        ..Default::default()
    };
    let q = config::resolve(&model, &settings).unwrap();
    Base::from_model(&model, &q).unwrap()
}

fn twists(n: usize) -> Vec<Twist> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 0.001;
            Twist {
                vx: 0.3 * t.sin(),
                vy: 0.5 * t.cos(),
                omega: 0.7 * (2.0 * t).sin(),
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let base = nominal_base();
    let input = twists(1000);
    let mut g = c.benchmark_group("wheels");
    g.throughput(Throughput::Elements(input.len() as u64));
    g.bench_function("inverse (twist -> 4 wheel headings and speeds)", |b| {
        let mut out = [Command::default(); 4];
        b.iter(|| {
            for &t in &input {
                swerve::inverse(&base, black_box(t), [0.0, 0.0], &mut out);
                black_box(&out);
            }
        })
    });
    g.bench_function("inverse + desaturate + optimise within limits", |b| {
        let mut out = [Command::default(); 4];
        let mut joint = [std::f64::consts::FRAC_PI_2; 4];
        b.iter(|| {
            for &t in &input {
                swerve::inverse(&base, black_box(t), [0.0, 0.0], &mut out);
                swerve::desaturate(&mut out, 0.6);
                for ((w, c), q) in base.wheels.iter().zip(&out).zip(joint.iter_mut()) {
                    if let Some((nq, _)) = swerve::optimise(&w.steering, *c, *q) {
                        *q = nq;
                    }
                }
                black_box(&joint);
            }
        })
    });
    g.bench_function("forward (4 wheel commands -> twist and residual)", |b| {
        let mut cmds = Vec::with_capacity(input.len());
        for &t in &input {
            let mut out = [Command::default(); 4];
            swerve::inverse(&base, t, [0.0, 0.0], &mut out);
            cmds.push(out);
        }
        b.iter(|| {
            for c in &cmds {
                black_box(swerve::forward(&base, black_box(c)));
            }
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
