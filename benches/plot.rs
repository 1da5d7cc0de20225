//! Rendering speed of the plot kinds; the headline is a 1,000,000-point workspace cloud.

use criterion::{Criterion, criterion_group, criterion_main};
use tarantula::plot::data::Loaded;
use tarantula::plot::scene::Projection;
use tarantula::plot::workspace::{Coloring, Workspace};
use tarantula::plot::{Size, render};

/// A workspace-like cloud of `n` points in four legs (a thick annulus per leg).
fn cloud(n: usize) -> Workspace {
    let mut v: Vec<Vec<f64>> = (0..3).map(|_| Vec::with_capacity(n)).collect();
    let mut category = Vec::with_capacity(n);
    for i in 0..n {
        let leg = i % 4;
        let a = i as f64 * 0.618_034 % std::f64::consts::TAU;
        let r = 0.5 + 0.4 * ((i as f64 * 0.754_877) % 1.0);
        let side = if leg == 0 || leg == 3 { -1.0 } else { 1.0 };
        v[0].push(side * (0.2 + r * a.cos().abs()));
        v[1].push(if leg < 2 { 0.14 } else { -0.14 });
        v[2].push(r * a.sin());
        category.push(leg as u32);
    }
    Workspace {
        title: "bench".into(),
        points: Loaded {
            name: "bench".into(),
            rows: n,
            values: v,
            categories: (1..=4).map(|k| format!("leg{k}")).collect(),
            category,
        },
        coloring: Coloring::Category,
        projection: Projection::Xz,
        drain: None,
    }
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let size = Size {
        width: 1200,
        height: 900,
    };
    let mut g = c.benchmark_group("plot");
    g.sample_size(10);
    let big = cloud(1_000_000);
    for ext in ["png", "svg"] {
        let out = dir.path().join(format!("cloud.{ext}"));
        let out = out.to_str().unwrap().to_string();
        g.bench_function(format!("workspace_1e6_points_{ext}"), |b| {
            b.iter(|| render(&big, &out, size).unwrap())
        });
    }
    let mut iso = cloud(1_000_000);
    iso.projection = Projection::Iso(Default::default());
    let out = dir.path().join("iso.png").to_str().unwrap().to_string();
    g.bench_function("workspace_1e6_points_3d_png", |b| {
        b.iter(|| render(&iso, &out, size).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
