//! Noise-free round trips: model -> simulated sweeps -> axis fits -> DH -> forward kinematics.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tarantula::dh::Joint;
use tarantula::identify;
use tarantula::model::{Leg, Model};

fn model() -> Model {
    Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap()
}

#[test]
fn tarantula_legs_round_trip_to_1e_9_m() {
    for leg in &model().legs {
        let err = identify::round_trip_error(leg, 0.0, 100, 3).unwrap();
        assert!(err < 1e-9, "{}: {err:e}", leg.name);
    }
}

/// A random chain mixing parallel, antiparallel, intersecting and skew axes and prismatic joints.
fn random_leg(rng: &mut ChaCha8Rng) -> Leg {
    use std::f64::consts::{FRAC_PI_2, PI};
    let n = rng.random_range(2..=6);
    let joints = (0..n)
        .map(|i| {
            let alpha = match rng.random_range(0..5) {
                0 => 0.0,
                1 => PI,
                2 => FRAC_PI_2,
                3 => -FRAC_PI_2,
                _ => rng.random_range(-3.0..3.0),
            };
            let a = if rng.random_bool(0.4) {
                0.0
            } else {
                rng.random_range(-0.4..0.4)
            };
            let b = rng.random_range(-0.3..0.3);
            let theta = rng.random_range(-3.0..3.0);
            let name = format!("q{}", i + 1);
            if rng.random_bool(0.3) {
                Joint::prismatic(name, a, alpha, b, theta)
            } else {
                Joint::revolute(name, a, alpha, b, theta)
            }
        })
        .collect();
    let base = Isometry3::from_parts(
        Translation3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ),
        UnitQuaternion::from_euler_angles(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        ),
    );
    let tool = Isometry3::translation(
        rng.random_range(-0.2..0.2),
        rng.random_range(-0.2..0.2),
        rng.random_range(-0.2..0.2),
    );
    Leg::new("chain", base, tool, joints)
}

#[test]
fn random_dh_chains_round_trip_to_1e_9_m() {
    let mut rng = ChaCha8Rng::seed_from_u64(2019);
    let mut cases = std::collections::BTreeMap::new();
    for k in 0..200 {
        let leg = random_leg(&mut rng);
        let (id, _) = identify::simulate_identification(&leg, 0.0, 12, k).unwrap();
        for l in &id.links {
            *cases.entry(l.case.name()).or_insert(0) += 1;
        }
        let err = identify::round_trip_error(&leg, 0.0, 50, k).unwrap();
        assert!(err < 1e-9, "chain {k}: {err:e} m");
    }
    for case in [
        "skew",
        "intersecting",
        "parallel",
        "antiparallel",
        "coincident",
    ] {
        assert!(
            cases.get(case).copied().unwrap_or(0) > 0,
            "no {case} case in {cases:?}"
        );
    }
}
