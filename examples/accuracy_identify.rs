//! Accuracy of the joint-axis fit and of the DH identification, on simulated ground truth.
//!
//! 1. Arc fits over 300 seeded trials (radius 100 mm, evenly spaced points): RMS over trials
//!    of the axis-direction error and of the axis-position error (distance from the true
//!    centre to the fitted axis line), the RMS of the reported 1-sigma uncertainties beside
//!    them, and the radius bias against Kasa's algebraic fit.
//! 2. Noise-free round trip model -> sweeps -> fits -> DH -> forward kinematics on the four
//!    Tarantula legs: largest wheel-position difference.
//! 3. A full leg with camera-like noise (3 mm): DH errors in units of the reported sigmas.
//!
//! Run: `cargo run --release --example accuracy_identify`.

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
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
        let (mut e_dir, mut e_pos, mut s_dir, mut s_pos) = (0.0, 0.0, 0.0, 0.0);
        for seed in 0..TRIALS {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let pts = synth::arc(
                &centre,
                &axis,
                0.1,
                c.span_deg.to_radians(),
                c.points,
                c.sigma,
                &mut rng,
            );
            let f = fit::fit_axis(&pts, None, options)?;
            e_dir += f.direction.angle(&axis).powi(2);
            let d = centre - f.point;
            e_pos += (d - d.dot(&f.direction) * f.direction).norm_squared();
            s_dir += f.direction_sigma.powi(2);
            s_pos += f.position_sigma.powi(2);
        }
        let rms = |x: f64| (x / TRIALS as f64).sqrt();
        let (e_dir, s_dir) = (rms(e_dir).to_degrees(), rms(s_dir).to_degrees());
        let (e_pos, s_pos) = (rms(e_pos), rms(s_pos));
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
    println!();
    println!(
        "{}",
        if ok {
            "all figures within bounds"
        } else {
            "SOME FIGURES OUT OF BOUNDS"
        }
    );
    if !ok {
        std::process::exit(1);
    }
    Ok(())
}
