//! Seeded Monte Carlo trials of the identification, shared by the tests (fewer trials) and by
//! `examples/accuracy_identify.rs` (the README's figures): arc fits scored against the true
//! axis, and the whole-leg refinement scored against the true robot's wheel positions.

use nalgebra::Vector3;
use std::error::Error;
use std::ops::Range;
use tarantula::dh::JointKind;
use tarantula::fit::{self, FitOptions, KindChoice};
use tarantula::fk::{self, Frame};
use tarantula::identify::{self, SweepSamples, ToolPoint};
use tarantula::model::Leg;
use tarantula::synth::{self, Noise};

type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// Revolute fits of 100 mm arcs about `axis` through `centre` (`points` points over
/// `span_deg`, noise `sigma` m), one per seed: the RMS over the seeds of (direction error rad,
/// position error m, reported direction sigma, reported position sigma).
pub fn arc_trials(
    centre: &Vector3<f64>,
    axis: &Vector3<f64>,
    sigma: f64,
    points: usize,
    span_deg: f64,
    seeds: Range<u64>,
) -> Result<[f64; 4]> {
    use rand::SeedableRng;
    let options = FitOptions {
        kind: KindChoice::Revolute,
        robust: false,
    };
    let n = (seeds.end - seeds.start) as f64;
    let mut acc = [0.0; 4];
    for seed in seeds {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let pts = synth::arc(
            centre,
            axis,
            0.1,
            span_deg.to_radians(),
            points,
            sigma,
            &mut rng,
        );
        let f = fit::fit_axis(&pts, None, options)?;
        let d = centre - f.point;
        acc[0] += f.direction.angle(axis).powi(2);
        acc[1] += (d - d.dot(&f.direction) * f.direction).norm_squared();
        acc[2] += f.direction_sigma.powi(2);
        acc[3] += f.position_sigma.powi(2);
    }
    Ok(acc.map(|x| (x / n).sqrt()))
}

/// Joint values from every lower to every upper limit, together, in `steps` steps.
pub fn limit_sweep(leg: &Leg, steps: usize) -> Vec<Vec<f64>> {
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

/// One trial of the whole-leg refinement on simulated sweeps of `truth` (50 points a sweep,
/// position noise `sigma` m, rotations measured with `sigma_deg` when given): the squared
/// wheel errors of the geometric leg and of the refined leg, and the refined leg's predicted
/// variance, each summed over the limit sweep (51 rows).
pub fn refine_trial(
    truth: &Leg,
    sigma: f64,
    sigma_deg: Option<f64>,
    seed: u64,
) -> Result<[f64; 3]> {
    let plan = identify::test_plan(truth, 50, seed);
    let noise = Noise {
        sigma,
        rotation_sigma: sigma_deg.unwrap_or(0.0).to_radians(),
        ..Noise::NONE
    };
    let m = synth::measure(truth, &plan, &noise)?;
    let mut axes = Vec::new();
    for (s, j) in m.sweeps.iter().zip(&truth.joints) {
        let kind = match j.kind {
            JointKind::Revolute => KindChoice::Revolute,
            JointKind::Prismatic => KindChoice::Prismatic,
        };
        let rotations = sigma_deg.map(|_| s.rotations.as_slice());
        let options = FitOptions {
            kind,
            robust: false,
        };
        let f = fit::fit_poses(&s.points, rotations, Some(&s.values), options)?;
        axes.push(identify::Axis::from(&f));
    }
    let names: Vec<String> = truth.joints.iter().map(|j| j.name.clone()).collect();
    let tool = ToolPoint::from_samples(&m.tool)?;
    let geo = identify::identify_leg("leg", &names, &axes, &tool, &plan.home)?;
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
    let refined = identify::refine(&geo.leg, &plan.home, &sweeps, &m.tool)?;
    let mut acc = [0.0; 3];
    for q in limit_sweep(truth, 50) {
        let wheel = |l: &Leg| fk::tool_pose(l, &q, Frame::Trunk).translation.vector;
        let t = wheel(truth);
        acc[0] += (wheel(&geo.leg) - t).norm_squared();
        acc[1] += (wheel(&refined.leg) - t).norm_squared();
        acc[2] += refined.tool_covariance(&q).trace();
    }
    Ok(acc)
}
