//! Whole-leg refinement on simulated sweeps of an as-built robot (the paper's Table 4 legs):
//! the wheel positions along the limit sweep against the true robot's, independent of any DH
//! convention, for the geometric extraction and for the refinement.

use crate::support::trials::refine_trial;
use tarantula::model::Model;

fn as_built() -> Model {
    Model::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/tarantula-identified.json"
    ))
    .unwrap()
}

/// `gain` bounds refined / geometric wheel error: with orientations the pose fits already use the
/// rotations, which leaves the refinement less to gain.
fn check(sigma: f64, sigma_deg: Option<f64>, trials: u64, gain: f64) {
    let model = as_built();
    for leg in [&model.legs[0], &model.legs[2]] {
        let mut acc = [0.0; 3];
        for seed in 0..trials {
            let t = refine_trial(leg, sigma, sigma_deg, seed + 1).unwrap();
            for k in 0..3 {
                acc[k] += t[k];
            }
        }
        let [geo, refined, predicted] = acc;
        let ratio = (refined / geo).sqrt();
        assert!(
            ratio <= gain,
            "{} at {sigma} m: refined / geometric = {ratio}",
            leg.name
        );
        let calibration = (predicted / refined).sqrt();
        assert!(
            (1.0 / 1.5..=1.5).contains(&calibration),
            "{} at {sigma} m: predicted / actual = {calibration}",
            leg.name
        );
    }
}

#[test]
fn refinement_beats_the_geometric_extraction_at_1_mm() {
    check(1e-3, None, 12, 0.7);
}

#[test]
fn refinement_beats_the_geometric_extraction_at_3_mm() {
    check(3e-3, None, 12, 0.7);
}

#[test]
fn refinement_with_orientations() {
    check(1e-3, Some(0.05), 8, 0.8);
}
