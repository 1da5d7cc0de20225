//! Joint-axis fit throughput: a 1,000,000-point arc, CSV reading included (`fit-joint`'s work),
//! and the DH extraction of a leg from four fitted axes.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::io::Write;
use tarantula::fit::{self, FitOptions, KindChoice};
use tarantula::identify;
use tarantula::model::Model;

const N: usize = 1_000_000;

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let axis = Vector3::new(0.1, 0.2, 0.97).normalize();
    let pts = tarantula::synth::arc(
        &Vector3::new(0.3, -0.2, 1.5),
        &axis,
        0.1,
        2.0,
        N,
        1e-3,
        &mut rng,
    );
    let mut file = tempfile::NamedTempFile::new().unwrap();
    {
        let mut w = std::io::BufWriter::new(file.as_file_mut());
        writeln!(w, "q_deg,x_m,y_m,z_m").unwrap();
        for (i, p) in pts.iter().enumerate() {
            writeln!(w, "{},{},{},{}", i as f64 * 1e-4, p.x, p.y, p.z).unwrap();
        }
    }
    let path = file.path().to_str().unwrap().to_string();
    let options = FitOptions {
        kind: KindChoice::Auto,
        robust: false,
    };
    let hidden = indicatif::ProgressBar::hidden();
    let mut g = c.benchmark_group("fit");
    g.sample_size(10);
    g.bench_function("fit-joint 1e6 points: read CSV + fit", |b| {
        b.iter(|| {
            let s = fit::read_sweep(Some(&path), None, &hidden).unwrap();
            black_box(fit::fit_axis(&s.points, s.values.as_deref(), options).unwrap())
        })
    });
    g.bench_function("read CSV of 1e6 points", |b| {
        b.iter(|| black_box(fit::read_sweep(Some(&path), None, &hidden).unwrap()))
    });
    g.bench_function("fit 1e6 points in memory", |b| {
        b.iter(|| black_box(fit::fit_axis(black_box(&pts), None, options).unwrap()))
    });
    let model = Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap();
    let leg = &model.legs[0];
    let plan = identify::test_plan(leg, 50, 1);
    let names: Vec<String> = leg.joints.iter().map(|j| j.name.clone()).collect();
    let (axes, tool) = identify::simulated_axes_and_tool(leg, &plan, 1e-3).unwrap();
    g.sample_size(50);
    g.bench_function("extract-dh: leg of 4 axes with uncertainty", |b| {
        b.iter(|| {
            black_box(identify::identify_leg("leg1", &names, &axes, &tool, &plan.home).unwrap())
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
