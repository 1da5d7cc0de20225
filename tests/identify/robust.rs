//! `--robust` on seeded Monte Carlo sweeps made here: on clean data it keeps the good points
//! and reports calibrated sigmas; with gross outliers it is as good as a fit of the true inliers.

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use tarantula::fit::{self, AxisFit, FitOptions, KindChoice};

const AXIS: Vector3<f64> = Vector3::new(0.0, 0.6, 0.8);

fn gauss(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    Vector3::from_fn(|_, _| {
        let z: f64 = StandardNormal.sample(rng);
        z
    })
}

/// A 90 deg arc of radius 100 mm about AXIS with 1 mm noise; `outliers` of the points (at
/// random places) displaced 20-50 mm in a random direction. Returns the points and which are
/// outliers.
fn sweep(n: usize, outliers: usize, rng: &mut ChaCha8Rng) -> (Vec<Vector3<f64>>, Vec<bool>) {
    let u = Vector3::new(1.0, 0.0, 0.0);
    let w = AXIS.cross(&u);
    let c = Vector3::new(0.4, -0.1, 0.7);
    let mut bad = vec![false; n];
    while bad.iter().filter(|b| **b).count() < outliers {
        bad[rng.random_range(0..n)] = true;
    }
    let pts = (0..n)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_2 * i as f64 / (n - 1) as f64;
            let mut p = c + 0.1 * (a.cos() * u + a.sin() * w) + 1e-3 * gauss(rng);
            if bad[i] {
                p += rng.random_range(0.02..0.05) * gauss(rng).normalize();
            }
            p
        })
        .collect();
    (pts, bad)
}

fn fit(points: &[Vector3<f64>], robust: bool) -> AxisFit {
    let options = FitOptions {
        kind: KindChoice::Revolute,
        robust,
    };
    fit::fit_axis(points, None, options).unwrap()
}

fn angle(f: &AxisFit) -> f64 {
    f.direction.angle(&AXIS)
}

#[test]
fn clean_sweeps_of_10_points_keep_their_points_and_calibrated_sigmas() {
    let trials = 300;
    let (mut rejected, mut e2, mut s2, mut e2_plain) = (0, 0.0, 0.0, 0.0);
    for seed in 0..trials {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (pts, _) = sweep(10, 0, &mut rng);
        let f = fit(&pts, true);
        rejected += f.rejected.len();
        e2 += angle(&f).powi(2);
        s2 += f.direction_sigma.powi(2);
        e2_plain += angle(&fit(&pts, false)).powi(2);
    }
    let rate = rejected as f64 / (10 * trials) as f64;
    assert!(rate <= 0.01, "{rejected} good points rejected ({rate})");
    let ratio = (s2 / e2).sqrt();
    assert!(
        (1.0 / 1.5..=1.5).contains(&ratio),
        "reported / actual {ratio}"
    );
    assert!(
        (e2 / e2_plain).sqrt() < 1.1,
        "{} vs {}",
        e2.sqrt(),
        e2_plain.sqrt()
    );
}

#[test]
fn gross_outliers_cost_at_most_20_percent_over_a_fit_of_the_true_inliers() {
    for (n, bad) in [(20, 2), (20, 4), (50, 5), (50, 10)] {
        let trials = 200;
        let (mut e2, mut e2_truth) = (0.0, 0.0);
        for seed in 0..trials {
            let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
            let (pts, is_bad) = sweep(n, bad, &mut rng);
            let f = fit(&pts, true);
            let good: Vec<_> = pts
                .iter()
                .zip(&is_bad)
                .filter(|(_, b)| !**b)
                .map(|(p, _)| *p)
                .collect();
            e2 += angle(&f).powi(2);
            e2_truth += angle(&fit(&good, false)).powi(2);
        }
        let ratio = (e2 / e2_truth).sqrt();
        assert!(ratio <= 1.2, "{n} points, {bad} outliers: {ratio}");
    }
}
