//! Test harnesses of the identification on simulated sweeps: the plan of a round trip, the
//! axes fitted to noisy measurements, the round-trip error and the calibration of the reported
//! uncertainties over many noisy trials.

use super::{Axis, Identified, ToolPoint, identify_leg, parameter_differences};
use crate::dh::JointKind;
use crate::error::Result;
use crate::fit::{self, FitOptions, KindChoice};
use crate::fk::{self, Frame};
use crate::model::Leg;
use crate::synth::{self, Noise, Plan};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};

/// The plan `extract-dh` round trips use: each joint swept over 90 deg or 0.2 m (within
/// limits) from a home inside the limits, with a marker offset off every axis.
pub fn test_plan(leg: &Leg, points: usize, seed: u64) -> Plan {
    let home = leg
        .joints
        .iter()
        .map(|j| 0.0f64.clamp(j.min, j.max))
        .collect();
    Plan {
        home,
        spans: leg
            .joints
            .iter()
            .map(|j| synth::default_span(j.kind))
            .collect(),
        points,
        marker: Vector3::new(0.05, 0.03, 0.02),
        frame: Frame::Trunk,
        tool_samples: 10,
        seed,
    }
}

/// Simulates the sweeps of `leg` with noise `sigma`, fits each axis, identifies the leg and
/// returns the identification with the plan used.
pub fn simulate_identification(
    leg: &Leg,
    sigma: f64,
    points: usize,
    seed: u64,
) -> Result<(Identified, Plan)> {
    let plan = test_plan(leg, points, seed);
    let (axes, tool) = simulated_axes_and_tool(leg, &plan, sigma)?;
    let names: Vec<String> = leg.joints.iter().map(|j| j.name.clone()).collect();
    Ok((
        identify_leg(&leg.name, &names, &axes, &tool, &plan.home)?,
        plan,
    ))
}

/// The fitted axes and the measured tool point of the simulated sweeps of `leg` under `plan`
/// (noise `sigma`).
pub fn simulated_axes_and_tool(
    leg: &Leg,
    plan: &Plan,
    sigma: f64,
) -> Result<(Vec<Axis>, ToolPoint)> {
    let noise = Noise {
        sigma,
        ..Noise::NONE
    };
    let m = synth::measure(leg, plan, &noise)?;
    let axes = fitted_axes(leg, &m)?;
    Ok((axes, ToolPoint::from_samples(&m.tool)?))
}

/// The axes fitted to simulated sweeps of `leg`, each with its joint's kind.
pub fn fitted_axes(leg: &Leg, m: &synth::Measurements) -> Result<Vec<Axis>> {
    m.sweeps
        .iter()
        .zip(&leg.joints)
        .map(|(s, j)| {
            let kind = match j.kind {
                JointKind::Revolute => KindChoice::Revolute,
                JointKind::Prismatic => KindChoice::Prismatic,
            };
            let options = FitOptions {
                kind,
                robust: false,
            };
            fit::fit_axis(&s.points, Some(&s.values), options).map(|f| Axis::from(&f))
        })
        .collect()
}

/// Noise-free round trip: sweeps of `leg` -> fits -> DH -> forward kinematics; the largest
/// tool-position difference (m) over `samples` random joint values within +-pi (or +-0.5 m),
/// clamped to the limits.
pub fn round_trip_error(leg: &Leg, sigma: f64, samples: usize, seed: u64) -> Result<f64> {
    let (id, _) = simulate_identification(leg, sigma, 12, seed)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let mut worst: f64 = 0.0;
    let mut q = vec![0.0; leg.joints.len()];
    for _ in 0..samples {
        for (qi, j) in q.iter_mut().zip(&leg.joints) {
            let r = match j.kind {
                JointKind::Revolute => std::f64::consts::PI,
                JointKind::Prismatic => 0.5,
            };
            *qi = rng.random_range(-r..r).clamp(j.min, j.max);
        }
        let a = fk::tool_pose(leg, &q, Frame::Trunk).translation.vector;
        let b = fk::tool_pose(&id.leg, &q, Frame::Trunk).translation.vector;
        worst = worst.max((a - b).norm());
    }
    Ok(worst)
}

/// Over `trials` noisy identifications of `leg` (noise `sigma`, 50 points per sweep): the RMS
/// of (identified - true) / reported sigma for (a, alpha, b, theta) of each joint, the truth
/// being the noise-free identification in the same conventions. Near 1 when the reported
/// uncertainties are right; parameters fixed by convention (sigma 0, error 0) give 0.
pub fn noisy_leg_scores(leg: &Leg, sigma: f64, trials: u64) -> Result<Vec<[f64; 4]>> {
    let (truth, _) = simulate_identification(leg, 0.0, 50, 0)?;
    let n = leg.joints.len();
    let mut z2 = vec![[0.0; 4]; n];
    for seed in 0..trials {
        let (id, _) = simulate_identification(leg, sigma, 50, seed + 1)?;
        let d = parameter_differences(&id.leg, &truth.leg)?;
        for i in 0..n {
            for k in 0..4 {
                let s = id.sigmas[i][k];
                if s > 0.0 {
                    z2[i][k] += (d[i][k] / s).powi(2);
                }
            }
        }
    }
    Ok(z2
        .into_iter()
        .map(|r| r.map(|x| (x / trials as f64).sqrt()))
        .collect())
}
