//! Simulated paths with known truth, shared by the path tests and the accuracy report.
#![allow(dead_code)]

use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use tarantula::path::{Key, Path, Sample};

/// Samples every `step` m along the polyline through `corners`, with Gaussian noise.
pub fn sampled(corners: &[Vector3<f64>], step: f64, sigma: f64, seed: u64) -> Path {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma).unwrap();
    let mut pts = vec![corners[0]];
    for w in corners.windows(2) {
        let n = ((w[1] - w[0]).norm() / step).round() as usize;
        pts.extend((1..=n).map(|i| w[0] + (w[1] - w[0]) * (i as f64 / n as f64)));
    }
    Path {
        key: Key::Time,
        samples: pts
            .iter()
            .enumerate()
            .map(|(i, p)| Sample {
                key: 0.1 * i as f64,
                position: p + Vector3::from_fn(|_, _| noise.sample(&mut rng)),
                orientation: None,
            })
            .collect(),
        skipped: 0,
    }
}

/// Standard deviation of the direction of a line fitted to `n` samples spread over `length`
/// with per-axis noise `sigma` (rad): sigma / sqrt(sum (s_i - s_mean)^2).
pub fn direction_sigma(n: usize, length: f64, sigma: f64) -> f64 {
    let n = n as f64;
    sigma / (length * (n * (n + 1.0) / (12.0 * (n - 1.0))).sqrt())
}

/// Three unit directions with the given pairwise angles (12, 23, 31).
pub fn directions(a12: f64, a23: f64, a31: f64) -> [Vector3<f64>; 3] {
    let (c12, c23, c31) = (a12.cos(), a23.cos(), a31.cos());
    let gram = Matrix3::new(1.0, c12, c31, c12, 1.0, c23, c31, c23, 1.0);
    let l = gram.cholesky().unwrap().l();
    [0, 1, 2].map(|i| l.row(i).transpose())
}
