//! Accuracy of the joint-axis fit and of the DH identification, on simulated ground truth.
//!
//! 1. Arc fits over 300 seeded trials (radius 100 mm, evenly spaced points): RMS over trials
//!    of the axis-direction error and of the axis-position error (distance from the true
//!    centre to the fitted axis line), the RMS of the reported 1-sigma uncertainties beside
//!    them, and the radius bias against Kasa's algebraic fit.
//! 2. Noise-free round trip model -> sweeps -> fits -> DH -> forward kinematics on the four
//!    Tarantula legs: largest wheel-position difference.
//! 3. A full leg with camera-like noise (3 mm): DH errors in units of the reported sigmas.
//! 4. The kind decision without a joint column (F-test at level 1e-3): arcs and lines.
//! 5. `--robust`: good points rejected on clean sweeps, and the cost of gross outliers against
//!    a fit of the true inliers.
//! 6. Axis fits from poses (1 mm, 0.05 deg) against the points alone, marker 20-50 mm off axis.
//! 7. Whole-leg refinement on sweeps of the as-built robot (Table 4): wheel-position error
//!    along the limit sweep against the true robot, geometric and refined, and the refined
//!    leg's predicted error.
//!
//! Run: `cargo run --release --example accuracy_identify`. The trials of sections 1 and 7 are
//! the tests' own (tests/support/trials.rs), run here with more seeds.

#[path = "../tests/support/trials.rs"]
mod trials;

use nalgebra::{Unit, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use tarantula::dh::JointKind;
use tarantula::fit::{self, Algebraic, FitOptions, KindChoice};
use tarantula::identify;
use tarantula::model::Model;
use tarantula::synth;

const TRIALS: u64 = 300;

struct Case {
    sigma: f64,
    points: usize,
    span_deg: f64,
    max_dir_deg: f64,
    max_pos_m: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // `-- poses refinement` runs only those sections (of kinds, robust, poses, refinement).
    let only: Vec<String> = std::env::args().skip(1).collect();
    if !only.is_empty() {
        let mut ok = true;
        for section in &only {
            ok &= match section.as_str() {
                "kinds" => kind_decision(),
                "robust" => robust(),
                "poses" => poses(),
                "refinement" => refinement(&identified()?)?,
                other => return Err(format!("unknown section '{other}'").into()),
            };
        }
        finish(ok);
    }
    let options = FitOptions {
        kind: KindChoice::Revolute,
        robust: false,
    };
    println!("Arc fits, radius 100 mm, {TRIALS} seeded trials");
    println!(
        "{:>9} {:>6} {:>8} | {:>9} {:>9} {:>8} | {:>9} {:>9} {:>8}",
        "sigma_mm",
        "points",
        "arc_deg",
        "dir_deg",
        "sigma_deg",
        "bound",
        "pos_mm",
        "sigma_mm",
        "bound"
    );
    let cases = [
        Case {
            sigma: 1e-3,
            points: 10,
            span_deg: 90.0,
            max_dir_deg: 2.0,
            max_pos_m: 3.3e-3,
        },
        Case {
            sigma: 1e-3,
            points: 10,
            span_deg: 180.0,
            max_dir_deg: 0.62,
            max_pos_m: 1.1e-3,
        },
        Case {
            sigma: 3e-5,
            points: 10,
            span_deg: 90.0,
            max_dir_deg: 0.06,
            max_pos_m: 0.11e-3,
        },
    ];
    let axis = Vector3::new(0.3, -0.2, 0.9).normalize();
    let centre = Vector3::new(0.5, -1.0, 2.0);
    let mut ok = true;
    for c in &cases {
        let [e_dir, e_pos, s_dir, s_pos] =
            trials::arc_trials(&centre, &axis, c.sigma, c.points, c.span_deg, 0..TRIALS)?;
        let (e_dir, s_dir) = (e_dir.to_degrees(), s_dir.to_degrees());
        ok &= e_dir <= c.max_dir_deg && e_pos <= c.max_pos_m;
        ok &=
            (e_dir / s_dir).max(s_dir / e_dir) <= 1.5 && (e_pos / s_pos).max(s_pos / e_pos) <= 1.5;
        println!(
            "{:>9.3} {:>6} {:>8.0} | {:>9.4} {:>9.4} {:>8.3} | {:>9.4} {:>9.4} {:>8.3}",
            c.sigma * 1e3,
            c.points,
            c.span_deg,
            e_dir,
            s_dir,
            c.max_dir_deg,
            e_pos * 1e3,
            s_pos * 1e3,
            c.max_pos_m * 1e3
        );
    }

    println!();
    println!(
        "Radius bias, 90 deg arc, sigma 3 mm, 50 points, {TRIALS} trials (mean fitted - true)"
    );
    let (mut geo, mut taubin, mut kasa) = (0.0, 0.0, 0.0);
    for seed in 0..TRIALS {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
        let pts = synth::arc(&centre, &axis, 0.1, 90f64.to_radians(), 50, 3e-3, &mut rng);
        geo += fit::fit_axis(&pts, None, options)?
            .radius
            .unwrap_or(f64::NAN)
            - 0.1;
        taubin += fit::algebraic_circle(&pts, Algebraic::Taubin)?.radius - 0.1;
        kasa += fit::algebraic_circle(&pts, Algebraic::Kasa)?.radius - 0.1;
    }
    let n = TRIALS as f64;
    println!("{:>28} {:>10}", "fit", "bias_mm");
    println!("{:>28} {:>10.3}", "geometric (fit-joint)", geo / n * 1e3);
    println!("{:>28} {:>10.3}", "Taubin (its start)", taubin / n * 1e3);
    println!("{:>28} {:>10.3}", "Kasa (not used)", kasa / n * 1e3);
    ok &= (geo / n).abs() < 1e-3;

    println!();
    let model = Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json"))?;
    println!(
        "Noise-free round trip on {} (max wheel-position error over 200 random joint values)",
        model.name
    );
    for leg in &model.legs {
        let err = identify::round_trip_error(leg, 0.0, 200, 7)?;
        println!("{:>8} {:>12.3e} m", leg.name, err);
        ok &= err < 1e-9;
    }

    println!();
    println!(
        "Full leg with 3 mm camera noise, 100 trials: DH error / reported sigma (RMS over trials)"
    );
    let z = identify::noisy_leg_scores(&model.legs[0], 3e-3, 100)?;
    println!(
        "{:>8} {:>8} {:>8} {:>8} {:>8}",
        "joint", "a", "alpha", "b", "theta"
    );
    for (j, row) in z.iter().enumerate() {
        println!(
            "{:>8} {:>8.2} {:>8.2} {:>8.2} {:>8.2}",
            model.legs[0].joints[j].name, row[0], row[1], row[2], row[3]
        );
    }
    ok &= kind_decision();
    ok &= robust();
    ok &= poses();
    ok &= refinement(&identified()?)?;
    println!();
    finish(ok);
}

/// The as-built robot of Table 4, whose sweeps the refinement section simulates.
fn identified() -> Result<Model, Box<dyn std::error::Error>> {
    Ok(Model::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/tarantula-identified.json"
    ))?)
}

/// Prints the verdict over every figure and exits 1 when one is out of bounds.
fn finish(ok: bool) -> ! {
    println!(
        "{}",
        if ok {
            "all figures within bounds"
        } else {
            "SOME FIGURES OUT OF BOUNDS"
        }
    );
    std::process::exit(if ok { 0 } else { 1 });
}

fn gauss(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    Vector3::from_fn(|_, _| {
        let z: f64 = StandardNormal.sample(rng);
        z
    })
}

fn rms(sum2: f64, n: f64) -> f64 {
    (sum2 / n).sqrt()
}

/// Points on a line with noise.
fn line(n: usize, stroke: f64, sigma: f64, rng: &mut ChaCha8Rng) -> Vec<Vector3<f64>> {
    let d = Vector3::new(0.2, -0.4, 0.9).normalize();
    (0..n)
        .map(|i| d * (stroke * i as f64 / (n - 1) as f64) + sigma * gauss(rng))
        .collect()
}

fn kind_decision() -> bool {
    println!();
    println!("Kind without a joint column (F-test, level 1e-3), 1000 seeded sweeps each");
    println!(
        "{:>34} {:>9} {:>9} {:>9}",
        "sweep", "revolute", "prismatic", "refused"
    );
    let auto = FitOptions {
        kind: KindChoice::Auto,
        robust: false,
    };
    let axis = Vector3::new(0.3, -0.2, 0.9).normalize();
    let mut ok = true;
    let cases: [(&str, usize, f64, f64, bool); 5] = [
        ("arc r 100 mm, 90 deg, 50 pts, 3 mm", 50, 0.1, 3e-3, true),
        ("arc r 50 mm, 90 deg, 50 pts, 2 mm", 50, 0.05, 2e-3, true),
        ("line 200 mm, 5 pts, 1 mm", 5, 0.2, 1e-3, false),
        ("line 200 mm, 10 pts, 1 mm", 10, 0.2, 1e-3, false),
        ("line 300 mm, 20 pts, 2 mm", 20, 0.3, 2e-3, false),
    ];
    for (name, n, size, sigma, arc) in cases {
        let mut count = [0; 3];
        for seed in 0..1000 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let pts = if arc {
                synth::arc(
                    &Vector3::zeros(),
                    &axis,
                    size,
                    90f64.to_radians(),
                    n,
                    sigma,
                    &mut rng,
                )
            } else {
                line(n, size, sigma, &mut rng)
            };
            match fit::fit_axis(&pts, None, auto) {
                Ok(f) if f.kind == JointKind::Revolute => count[0] += 1,
                Ok(_) => count[1] += 1,
                Err(_) => count[2] += 1,
            }
        }
        println!("{name:>34} {:>9} {:>9} {:>9}", count[0], count[1], count[2]);
        ok &= if arc {
            count[0] == 1000
        } else {
            count[0] == 0 && count[2] <= 4
        };
    }
    ok
}

/// A 90 deg arc of radius 100 mm with 1 mm noise and `bad` points displaced 20-50 mm.
fn arc_with_outliers(n: usize, bad: usize, rng: &mut ChaCha8Rng) -> (Vec<Vector3<f64>>, Vec<bool>) {
    let axis = Vector3::new(0.0, 0.6, 0.8);
    let mut pts = synth::arc(
        &Vector3::zeros(),
        &axis,
        0.1,
        90f64.to_radians(),
        n,
        1e-3,
        rng,
    );
    let mut is_bad = vec![false; n];
    while is_bad.iter().filter(|b| **b).count() < bad {
        is_bad[rng.random_range(0..n)] = true;
    }
    for (p, b) in pts.iter_mut().zip(&is_bad) {
        if *b {
            *p += rng.random_range(0.02..0.05) * gauss(rng).normalize();
        }
    }
    (pts, is_bad)
}

fn robust() -> bool {
    println!();
    println!("--robust, 90 deg arc of 100 mm, 1 mm noise, 300 trials");
    let opts = |robust| FitOptions {
        kind: KindChoice::Revolute,
        robust,
    };
    let axis = Vector3::new(0.0, 0.6, 0.8);
    let mut ok = true;
    println!(
        "{:>7} {:>9} | {:>9} {:>12} {:>14} {:>10}",
        "points", "outliers", "rejected", "dir_err_deg", "inliers_only", "sigma/err"
    );
    for (n, bad) in [(10, 0), (20, 2), (20, 4), (50, 5), (50, 10)] {
        let (mut rejected, mut e2, mut t2, mut s2) = (0usize, 0.0, 0.0, 0.0);
        for seed in 0..300 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (pts, is_bad) = arc_with_outliers(n, bad, &mut rng);
            let f = fit::fit_axis(&pts, None, opts(true)).unwrap_or_else(|e| panic!("{e}"));
            let good: Vec<_> = pts
                .iter()
                .zip(&is_bad)
                .filter(|(_, b)| !**b)
                .map(|(p, _)| *p)
                .collect();
            let t = fit::fit_axis(&good, None, opts(false)).unwrap_or_else(|e| panic!("{e}"));
            rejected += f.rejected.iter().filter(|&&i| !is_bad[i]).count();
            e2 += f.direction.angle(&axis).powi(2);
            t2 += t.direction.angle(&axis).powi(2);
            s2 += f.direction_sigma.powi(2);
        }
        let rate = rejected as f64 / (300 * (n - bad)) as f64;
        let (e, t, s) = (rms(e2, 300.0), rms(t2, 300.0), rms(s2, 300.0));
        println!(
            "{n:>7} {bad:>9} | {:>8.2}% {:>12.3} {:>14.3} {:>10.2}",
            100.0 * rate,
            e.to_degrees(),
            t.to_degrees(),
            s / e
        );
        ok &= rate <= 0.01 && (bad == 0 || n < 20 || e <= 1.2 * t) && (s / e).max(e / s) <= 1.5;
    }
    ok
}

fn poses() -> bool {
    println!();
    println!("Axis from poses, 90 deg, 50 samples, 1 mm and 0.05 deg noise, 300 trials");
    println!(
        "{:>10} | {:>11} {:>11} {:>9} | {:>11} {:>11}",
        "offset_mm", "points_deg", "poses_deg", "sigma/err", "noise_mm", "noise_deg"
    );
    let opts = FitOptions {
        kind: KindChoice::Revolute,
        robust: false,
    };
    let axis = Vector3::new(0.3, -0.5, 0.81).normalize();
    let radial = axis.cross(&Vector3::x()).normalize();
    let r0 = UnitQuaternion::from_euler_angles(0.4, -1.1, 2.0);
    let mut ok = true;
    for offset in [0.02, 0.035, 0.05] {
        let mut acc = [0.0; 5];
        for seed in 0..300 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (mut pts, mut rots) = (Vec::new(), Vec::new());
            for k in 0..50 {
                let q = std::f64::consts::FRAC_PI_2 * k as f64 / 49.0;
                let turn = UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), q);
                pts.push(turn * (offset * radial) + 1e-3 * gauss(&mut rng));
                let e = UnitQuaternion::from_scaled_axis(0.05f64.to_radians() * gauss(&mut rng));
                rots.push(e * turn * r0);
            }
            let p = fit::fit_axis(&pts, None, opts).unwrap_or_else(|e| panic!("{e}"));
            let f = fit::fit_poses(&pts, Some(&rots), None, opts).unwrap_or_else(|e| panic!("{e}"));
            acc[0] += p.direction.angle(&axis).powi(2);
            acc[1] += f.direction.angle(&axis).powi(2);
            acc[2] += f.direction_sigma.powi(2);
            acc[3] += f.noise;
            acc[4] += f.orientation_noise.unwrap_or(f64::NAN);
        }
        let (p, f, s) = (rms(acc[0], 300.0), rms(acc[1], 300.0), rms(acc[2], 300.0));
        println!(
            "{:>10.0} | {:>11.4} {:>11.4} {:>9.2} | {:>11.4} {:>11.4}",
            offset * 1e3,
            p.to_degrees(),
            f.to_degrees(),
            s / f,
            acc[3] / 300.0 * 1e3,
            (acc[4] / 300.0).to_degrees()
        );
        ok &= p >= 3.0 * f && (s / f).max(f / s) <= 1.5;
    }
    ok
}

fn refinement(model: &Model) -> Result<bool, Box<dyn std::error::Error>> {
    println!();
    println!(
        "Whole-leg refinement, sweeps of {} (Table 4), 50 points per sweep, 30 trials: RMS wheel error along the limit sweep",
        model.name
    );
    println!(
        "{:>6} {:>9} {:>9} | {:>13} {:>11} {:>7} {:>12}",
        "leg", "sigma_mm", "sigma_deg", "geometric_mm", "refined_mm", "ratio", "predicted_mm"
    );
    let mut ok = true;
    for leg in [&model.legs[0], &model.legs[2]] {
        for (sigma, sigma_deg) in [(1e-3, None), (3e-3, None), (1e-3, Some(0.05))] {
            let mut acc = [0.0; 3];
            let trials = 30;
            for seed in 1..=trials {
                let t = trials::refine_trial(leg, sigma, sigma_deg, seed)?;
                for k in 0..3 {
                    acc[k] += t[k];
                }
            }
            let n = (51 * trials) as f64;
            let [g, r, p] = acc.map(|x| rms(x, n));
            println!(
                "{:>6} {:>9.1} {:>9} | {:>13.2} {:>11.2} {:>7.2} {:>12.2}",
                leg.name,
                sigma * 1e3,
                sigma_deg.map_or("-".to_string(), |d| format!("{d}")),
                g * 1e3,
                r * 1e3,
                r / g,
                p * 1e3
            );
            ok &= r <= 0.7 * g && (p / r).max(r / p) <= 1.5;
        }
    }
    Ok(ok)
}
