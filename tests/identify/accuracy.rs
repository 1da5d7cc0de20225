//! Accuracy of the axis fit and of the identification on simulated ground truth (fewer trials
//! than examples/accuracy_identify.rs, same bounds).

use crate::support::trials::arc_trials;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tarantula::fit::{self, Algebraic, FitOptions, KindChoice};
use tarantula::identify;
use tarantula::model::Model;
use tarantula::synth;

const REVOLUTE: FitOptions = FitOptions {
    kind: KindChoice::Revolute,
    robust: false,
};

fn check(sigma: f64, span_deg: f64, max_dir_deg: f64, max_pos: f64) {
    let axis = Vector3::new(-0.4, 0.1, 0.9).normalize();
    let centre = Vector3::new(0.2, 0.3, -1.0);
    let [e_dir, e_pos, s_dir, s_pos] =
        arc_trials(&centre, &axis, sigma, 10, span_deg, 0..300).unwrap();
    assert!(
        e_dir.to_degrees() <= max_dir_deg,
        "direction {} deg",
        e_dir.to_degrees()
    );
    assert!(e_pos <= max_pos, "position {e_pos} m");
    // The reported 1-sigma agrees with the actual scatter within a factor 1.5.
    for (e, s) in [(e_dir, s_dir), (e_pos, s_pos)] {
        assert!(e / s <= 1.5 && s / e <= 1.5, "actual {e} vs reported {s}");
    }
}

#[test]
fn quarter_arc_1_mm() {
    check(1e-3, 90.0, 2.0, 3.3e-3);
}

#[test]
fn half_arc_1_mm() {
    check(1e-3, 180.0, 0.62, 1.1e-3);
}

#[test]
fn quarter_arc_30_um() {
    check(3e-5, 90.0, 0.06, 0.11e-3);
}

#[test]
fn radius_bias_below_1_mm_where_kasa_is_biased() {
    let axis = Vector3::z();
    let (mut geo, mut kasa) = (0.0, 0.0);
    let trials = 200;
    for seed in 0..trials {
        let mut rng = ChaCha8Rng::seed_from_u64(500 + seed);
        let pts = synth::arc(
            &Vector3::zeros(),
            &axis,
            0.1,
            90f64.to_radians(),
            50,
            3e-3,
            &mut rng,
        );
        geo += fit::fit_axis(&pts, None, REVOLUTE).unwrap().radius.unwrap() - 0.1;
        kasa += fit::algebraic_circle(&pts, Algebraic::Kasa).unwrap().radius - 0.1;
    }
    let (geo, kasa) = (geo / trials as f64, kasa / trials as f64);
    assert!(geo.abs() < 1e-3, "geometric bias {geo}");
    assert!(kasa < -5e-3, "Kasa bias {kasa}");
}

#[test]
fn noisy_leg_is_recovered_within_the_reported_uncertainty() {
    let model = Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap();
    let z = identify::noisy_leg_scores(&model.legs[1], 3e-3, 30).unwrap();
    let mut all = Vec::new();
    for (j, row) in z.iter().enumerate() {
        for (k, &v) in row.iter().enumerate() {
            assert!(v < 2.0, "joint {j} parameter {k}: RMS error {v} sigma");
            if v > 0.0 {
                all.push(v * v);
            }
        }
    }
    let overall = (all.iter().sum::<f64>() / all.len() as f64).sqrt();
    assert!((0.6..1.5).contains(&overall), "overall {overall} sigma");
}
