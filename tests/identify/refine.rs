//! Whole-leg refinement on simulated sweeps of an as-built robot (the paper's Table 4 legs):
//! the wheel positions along the limit sweep against the true robot's, independent of any DH
//! convention, for the geometric extraction and for the refinement.

use nalgebra::Vector3;
use tarantula::dh::JointKind;
use tarantula::fit::{self, FitOptions, KindChoice};
use tarantula::fk::{self, Frame};
use tarantula::identify::{self, SweepSamples, ToolPoint};
use tarantula::model::{Leg, Model};
use tarantula::synth::{self, Noise};

fn as_built() -> Model {
    Model::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/tarantula-identified.json"
    ))
    .unwrap()
}

/// Joint values from every lower to every upper limit, together, in `steps` steps.
fn limit_sweep(leg: &Leg, steps: usize) -> Vec<Vec<f64>> {
    (0..=steps)
        .map(|k| {
            let s = k as f64 / steps as f64;
            leg.joints
                .iter()
                .map(|j| j.min + s * (j.max - j.min))
                .collect()
        })
        .collect()
}

/// Per trial: (squared wheel errors of the geometric leg, of the refined leg, the refined
/// leg's predicted variance), summed over the limit sweep.
fn trial(truth: &Leg, sigma: f64, sigma_deg: Option<f64>, seed: u64) -> [f64; 3] {
    let plan = identify::test_plan(truth, 50, seed);
    let noise = Noise {
        sigma,
        rotation_sigma: sigma_deg.unwrap_or(0.0).to_radians(),
        ..Noise::NONE
    };
    let m = synth::measure(truth, &plan, &noise).unwrap();
    let axes: Vec<identify::Axis> = m
        .sweeps
        .iter()
        .zip(&truth.joints)
        .map(|(s, j)| {
            let kind = match j.kind {
                JointKind::Revolute => KindChoice::Revolute,
                JointKind::Prismatic => KindChoice::Prismatic,
            };
            let rotations = sigma_deg.map(|_| s.rotations.as_slice());
            let options = FitOptions {
                kind,
                robust: false,
            };
            let f = fit::fit_poses(&s.points, rotations, Some(&s.values), options).unwrap();
            identify::Axis::from(&f)
        })
        .collect();
    let names: Vec<String> = truth.joints.iter().map(|j| j.name.clone()).collect();
    let tool = ToolPoint::from_samples(&m.tool).unwrap();
    let geo = identify::identify_leg("leg", &names, &axes, &tool, &plan.home).unwrap();
    let sweeps: Vec<SweepSamples> = m
        .sweeps
        .iter()
        .map(|s| SweepSamples {
            joint: s.joint,
            values: s.values.clone(),
            points: s.points.clone(),
            rotations: sigma_deg.map(|_| s.rotations.clone()),
        })
        .collect();
    let refined = identify::refine(&geo.leg, &plan.home, &sweeps, &m.tool).unwrap();
    let mut acc = [0.0; 3];
    for q in limit_sweep(truth, 50) {
        let wheel =
            |l: &Leg| -> Vector3<f64> { fk::tool_pose(l, &q, Frame::Trunk).translation.vector };
        let t = wheel(truth);
        acc[0] += (wheel(&geo.leg) - t).norm_squared();
        acc[1] += (wheel(&refined.leg) - t).norm_squared();
        acc[2] += refined.tool_covariance(&q).trace();
    }
    acc
}

/// `gain` bounds refined / geometric wheel error: with orientations the pose fits already use the
/// rotations, which leaves the refinement less to gain.
fn check(sigma: f64, sigma_deg: Option<f64>, trials: u64, gain: f64) {
    let model = as_built();
    for leg in [&model.legs[0], &model.legs[2]] {
        let mut acc = [0.0; 3];
        for seed in 0..trials {
            let t = trial(leg, sigma, sigma_deg, seed + 1);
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
