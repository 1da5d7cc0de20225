//! The joint kind decided from the evidence: the joint column's unit, else a circle-against-line
//! F-test at level 1e-3, scored on seeded Monte Carlo sweeps made here (own generators).

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use tarantula::dh::JointKind;
use tarantula::fit::{self, FitOptions, KindChoice, SweepTable};

const AUTO: FitOptions = FitOptions {
    kind: KindChoice::Auto,
    robust: false,
};

fn noise(rng: &mut ChaCha8Rng, sigma: f64) -> Vector3<f64> {
    Vector3::from_fn(|_, _| {
        let z: f64 = StandardNormal.sample(rng);
        sigma * z
    })
}

/// `n` points on an arc of `span_deg` and radius `r` in a tilted plane.
fn arc(n: usize, r: f64, span_deg: f64, sigma: f64, rng: &mut ChaCha8Rng) -> Vec<Vector3<f64>> {
    let (u, w) = (Vector3::new(0.6, 0.8, 0.0), Vector3::new(-0.48, 0.36, 0.8));
    let c = Vector3::new(0.3, -0.2, 1.1);
    (0..n)
        .map(|i| {
            let a = (span_deg * i as f64 / (n - 1) as f64).to_radians();
            c + r * (a.cos() * u + a.sin() * w) + noise(rng, sigma)
        })
        .collect()
}

/// `n` points along a `stroke` of a line.
fn line(n: usize, stroke: f64, sigma: f64, rng: &mut ChaCha8Rng) -> Vec<Vector3<f64>> {
    let d = Vector3::new(0.2, -0.4, 0.9).normalize();
    let start = Vector3::new(rng.random_range(-1.0..1.0), 0.5, -0.3);
    (0..n)
        .map(|i| start + d * (stroke * i as f64 / (n - 1) as f64) + noise(rng, sigma))
        .collect()
}

/// (revolute, prismatic, refused) counts over `trials` sweeps.
fn decide(trials: u64, mut make: impl FnMut(&mut ChaCha8Rng) -> Vec<Vector3<f64>>) -> [usize; 3] {
    let mut count = [0; 3];
    for seed in 0..trials {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        match fit::fit_axis(&make(&mut rng), None, AUTO) {
            Ok(f) if f.kind == JointKind::Revolute => count[0] += 1,
            Ok(_) => count[1] += 1,
            Err(e) => {
                assert!(e.to_string().contains("too flat to tell"), "{e}");
                count[2] += 1
            }
        }
    }
    count
}

#[test]
fn noisy_arcs_are_revolute() {
    // The paper's 3 mm camera noise on a 90 deg sweep of a 100 mm radius (the fixed
    // singular-value ratio called 57 of these 300 prismatic).
    assert_eq!(decide(300, |r| arc(50, 0.1, 90.0, 3e-3, r)), [300, 0, 0]);
    // A steering joint's small circle: 50 mm radius, 2 mm noise (at 5 mm the arc's 15 mm
    // sagitta is within the noise of some sweeps: only the joint column's unit tells then).
    assert_eq!(decide(300, |r| arc(50, 0.05, 90.0, 2e-3, r)), [300, 0, 0]);
}

#[test]
fn noisy_lines_are_prismatic_at_the_stated_rate() {
    // Level 1e-3: at most a few false decisions in 300; a false circle is never returned.
    for n in [5, 10] {
        let [rev, pri, refused] = decide(300, |r| line(n, 0.2, 1e-3, r));
        assert_eq!(rev, 0, "{n} points");
        assert!(
            pri >= 297 && refused <= 3,
            "{n} points: {pri} prismatic, {refused} refused"
        );
    }
    // The rate itself, on 3000 lines of 20 points: 1e-3 expected, 4e-3 allowed.
    let [rev, _, refused] = decide(3000, |r| line(20, 0.3, 2e-3, r));
    assert!(rev + refused <= 12, "{rev} circles, {refused} refused");
}

/// A sweep table of `points` whose joint column `header` moves by `step` (SI) a row.
fn table(
    points: Vec<Vector3<f64>>,
    header: &str,
    quantity: tarantula::units::Quantity,
    step: f64,
) -> SweepTable {
    let n = points.len();
    SweepTable {
        values: Some((0..n).map(|i| i as f64 * step).collect()),
        values_header: Some(header.to_string()),
        values_quantity: Some(quantity),
        lines: (0..n as u64).map(|k| k + 2).collect(),
        points,
        ..Default::default()
    }
}

#[test]
fn the_joint_columns_unit_decides_and_a_conflict_is_an_error() {
    use tarantula::units::Quantity;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // An arc so flat that the F-test would take it for a line, named an angle: revolute.
    let pts = arc(50, 0.5, 20.0, 3e-3, &mut rng);
    // The joint column follows the arc (20 deg over the 49 steps).
    let step = 20f64.to_radians() / 49.0;
    let f = fit::fit_sweep(&table(pts.clone(), "q_deg", Quantity::Angle, step), AUTO).unwrap();
    assert_eq!(f.kind, JointKind::Revolute);
    assert!(
        f.kind_reason.contains("'q_deg' is an angle"),
        "{}",
        f.kind_reason
    );
    let f = fit::fit_sweep(&table(pts.clone(), "q_mm", Quantity::Length, 1e-3), AUTO).unwrap();
    assert_eq!(f.kind, JointKind::Prismatic);
    let forced = FitOptions {
        kind: KindChoice::Prismatic,
        robust: false,
    };
    let e = fit::fit_sweep(&table(pts, "q_deg", Quantity::Angle, step), forced)
        .unwrap_err()
        .to_string();
    assert!(e.contains("conflicts with the joint column 'q_deg'"), "{e}");
}
