//! Nearly parallel successive axes, simulated by the library's `synth::measure` (the tests in
//! `tests/identify/parallel.rs` make their data with a simulator of their own): PRPR chains
//! whose second prismatic axis is 0.25-8 deg from the revolute axis after it (its line placed
//! through the previous origin) and RRRR chains with two revolute pairs 0.05-2 deg from
//! parallel, 20 random chains per row, swept one joint at a time (90 deg, 0.2 m, 50 points).
//!
//! Per row: the largest identified |a| or |b| over the extent of the measured points (no noise
//! and 1 mm); with 1 mm, the extracted chain's RMS tool error against the truth over that of a
//! product-of-exponentials model of the same fitted axes (inside the swept range and over
//! +-180 deg / +-0.3 m; largest ratio over the chains) and their largest difference; without
//! noise, the largest round-trip tool error.
//!
//! Run: `cargo run --release --example accuracy_parallel`.

#[path = "../tests/support/poe.rs"]
mod poe;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use poe::{diameter, poe};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};
use tarantula::dh::{Joint, JointKind};
use tarantula::fk::{self, Frame};
use tarantula::identify::{self, Axis, ToolPoint};
use tarantula::model::Leg;
use tarantula::synth::{self, Noise};

const CHAINS: u64 = 20;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("Nearly parallel axes, {CHAINS} random chains per row (library simulator)");
    println!(
        "{:>6} {:>9} | {:>10} {:>10} | {:>11} {:>11} {:>11} | {:>11}",
        "chain",
        "delta_deg",
        "ab/ext_0",
        "ab/ext_1mm",
        "ratio_swept",
        "ratio_full",
        "dh-poe_m",
        "roundtrip_m"
    );
    let rows: Vec<(&str, f64)> = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0]
        .iter()
        .map(|&d| ("PRPR", d))
        .chain(
            [0.001, 0.01, 0.05, 0.2, 0.5, 1.0, 2.0]
                .iter()
                .map(|&d| ("RRRR", d)),
        )
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(2019);
    for (family, delta) in rows {
        let (mut bound0, mut bound1, mut swept, mut full, mut gap, mut trip) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for seed in 0..CHAINS {
            let leg = match family {
                "PRPR" => prpr(delta.to_radians(), &mut rng),
                _ => rrrr(delta.to_radians(), &mut rng),
            };
            for sigma in [0.0, 1e-3] {
                let (axes, tool, extent) = measure(&leg, sigma, seed)?;
                let names: Vec<String> = leg.joints.iter().map(|j| j.name.clone()).collect();
                let home = vec![0.0; leg.joints.len()];
                let id = identify::identify_leg("chain", &names, &axes, &tool, &home)?;
                let ab = id
                    .leg
                    .joints
                    .iter()
                    .filter_map(Joint::dh)
                    .map(|d| d.a.abs().max(d.b.abs()))
                    .fold(0.0, f64::max)
                    / extent;
                let [inside, over] = samples(&leg, seed);
                let truth = |q: &[f64]| fk::tool_pose(&leg, q, Frame::Trunk).translation.vector;
                let dh = |q: &[f64]| fk::tool_pose(&id.leg, q, Frame::Trunk).translation.vector;
                if sigma == 0.0 {
                    bound0 = bound0.max(ab);
                    for q in inside.iter().chain(&over) {
                        trip = trip.max((dh(q) - truth(q)).norm());
                    }
                    continue;
                }
                bound1 = bound1.max(ab);
                for (qs, worst) in [(&inside, &mut swept), (&over, &mut full)] {
                    let (mut e_dh, mut e_poe) = (0.0, 0.0);
                    for q in qs {
                        let p = poe(&axes, &tool.point, q);
                        e_dh += (dh(q) - truth(q)).norm_squared();
                        e_poe += (p - truth(q)).norm_squared();
                        gap = gap.max((dh(q) - p).norm());
                    }
                    *worst = worst.max((e_dh / e_poe).sqrt());
                }
            }
        }
        println!(
            "{family:>6} {delta:>9} | {bound0:>10.3} {bound1:>10.3} | {swept:>11.6} {full:>11.6} {gap:>11.2e} | {trip:>11.2e}"
        );
    }
    Ok(())
}

/// The fitted axes and tool point of `leg`'s sweeps with noise `sigma`, and the extent (the
/// diameter) of every measured point.
fn measure(
    leg: &Leg,
    sigma: f64,
    seed: u64,
) -> Result<(Vec<Axis>, ToolPoint, f64), Box<dyn std::error::Error>> {
    // (the joints are unbounded: home 0)
    let plan = identify::test_plan(leg, 50, seed);
    let noise = Noise {
        sigma,
        ..Noise::NONE
    };
    let m = synth::measure(leg, &plan, &noise)?;
    let axes = identify::fitted_axes(leg, &m)?;
    let all: Vec<Vector3<f64>> = m
        .sweeps
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .chain(m.tool.iter().copied())
        .collect();
    Ok((axes, ToolPoint::from_samples(&m.tool)?, diameter(&all)))
}

/// 200 joint vectors inside the swept ranges and 200 over +-180 deg / +-0.3 m.
fn samples(leg: &Leg, seed: u64) -> [Vec<Vec<f64>>; 2] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xfeed);
    let mut draw = |wide: bool| -> Vec<Vec<f64>> {
        (0..200)
            .map(|_| {
                leg.joints
                    .iter()
                    .map(|j| {
                        let h = match (wide, j.kind) {
                            (false, k) => 0.5 * synth::default_span(k),
                            (true, JointKind::Revolute) => PI,
                            (true, JointKind::Prismatic) => 0.3,
                        };
                        rng.random_range(-h..h)
                    })
                    .collect()
            })
            .collect()
    };
    [draw(false), draw(true)]
}

fn base(rng: &mut ChaCha8Rng) -> Isometry3<f64> {
    let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
    Isometry3::from_parts(
        Translation3::new(u(-0.5, 0.5), u(-0.5, 0.5), u(-0.5, 0.5)),
        UnitQuaternion::from_euler_angles(u(-3.0, 3.0), u(-1.5, 1.5), u(-3.0, 3.0)),
    )
}

/// The PRPR chain: the second prismatic axis `delta` from the revolute axis after it.
fn prpr(delta: f64, rng: &mut ChaCha8Rng) -> Leg {
    let b = base(rng);
    let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
    let joints = vec![
        Joint::prismatic("q1", u(0.02, 0.1), FRAC_PI_2, u(0.05, 0.15), u(-1.0, 1.0)),
        Joint::revolute(
            "q2",
            u(0.05, 0.15),
            -FRAC_PI_2 + u(-0.2, 0.2),
            u(-0.05, 0.05),
            u(-1.0, 1.0),
        ),
        Joint::prismatic("q3", u(0.03, 0.1), delta, -0.089, u(-1.0, 1.0)),
        Joint::revolute("q4", u(0.03, 0.08), u(-1.0, 1.0), -0.103, u(-1.0, 1.0)),
    ];
    Leg::new("prpr", b, Isometry3::identity(), joints)
}

/// Four revolute joints, the pairs (2, 3) and (3, 4) `delta` from parallel.
fn rrrr(delta: f64, rng: &mut ChaCha8Rng) -> Leg {
    let b = base(rng);
    let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
    let sign = if u(0.0, 1.0) < 0.5 { -1.0 } else { 1.0 };
    let joints = vec![
        Joint::revolute("q1", u(0.05, 0.15), FRAC_PI_2, u(0.0, 0.1), u(-1.0, 1.0)),
        Joint::revolute(
            "q2",
            u(0.15, 0.3),
            sign * delta,
            u(-0.05, 0.05),
            u(-1.0, 1.0),
        ),
        Joint::revolute(
            "q3",
            u(0.1, 0.25),
            -0.7 * delta,
            u(-0.05, 0.05),
            u(-1.0, 1.0),
        ),
        Joint::revolute(
            "q4",
            u(0.03, 0.08),
            u(-1.0, 1.0),
            u(-0.05, 0.05),
            u(-1.0, 1.0),
        ),
    ];
    Leg::new("rrrr", b, Isometry3::identity(), joints)
}
