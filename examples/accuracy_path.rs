//! Path-analysis accuracy: the paper's Fig. 16 run (4 m forward, 90 deg turn, 1 m) sampled
//! every 0.1 m with Gaussian position noise, automatic split; RMS errors over 200 seeds beside
//! the standard deviation expected from the noise. Then Table 3: a path with the paper's
//! measured values against its ideal ones.

#[path = "../tests/support/sim.rs"]
mod sim;

use nalgebra::Vector3;
use sim::{direction_sigma, directions, sampled};
use tarantula::path::{self, Reference, Split};
use tarantula::units::{deg, to_deg};

fn main() {
    let corners = [
        Vector3::zeros(),
        Vector3::new(0.0, 4.0, 0.0),
        Vector3::new(1.0, 4.0, 0.0),
    ];
    println!("L path 4 m + 1 m, 0.1 m steps, automatic split (tolerance 6 sigma), 200 seeds");
    println!(
        "{:>9} {:>10} {:>15} {:>15} {:>15} {:>14}",
        "noise_mm", "segments", "turn_rms_deg", "turn_sigma_deg", "len4_rms_mm", "len1_rms_mm"
    );
    for sigma in [0.001, 0.002, 0.005] {
        let (mut t2, mut a2, mut b2, mut ok) = (0.0, 0.0, 0.0, 0);
        let runs = 200;
        for seed in 0..runs {
            let p = sampled(&corners, 0.1, sigma, seed);
            let split = Split::Auto {
                tolerance: 6.0 * sigma,
                min_length: 0.05,
            };
            let a = path::analyse(&p, &split).expect("analysis");
            if a.segments.len() != 2 {
                continue;
            }
            ok += 1;
            t2 += (a.turns[0].angle - deg(90.0)).powi(2);
            a2 += (a.segments[0].length() - 4.0).powi(2);
            b2 += (a.segments[1].length() - 1.0).powi(2);
        }
        let n = f64::from(ok);
        let expected = direction_sigma(41, 4.0, sigma).hypot(direction_sigma(10, 1.0, sigma));
        println!(
            "{:>9} {:>6}/{runs} {:>15.4} {:>15.4} {:>15.3} {:>14.3}",
            sigma * 1e3,
            ok,
            to_deg((t2 / n).sqrt()),
            to_deg(expected),
            (a2 / n).sqrt() * 1e3,
            (b2 / n).sqrt() * 1e3
        );
    }
    println!();
    println!("Table 3: measured 0.3987, 0.7235, 0.7494 m, 89.89, 89.84, 90.07 deg vs ideal");
    let measured = [0.3987, 0.7235, 0.7494];
    let u = directions(deg(89.89), deg(89.84), deg(90.07));
    let mut c = vec![Vector3::zeros()];
    for k in 0..3 {
        c.push(c[k] + u[k] * measured[k]);
    }
    let p = sampled(&c, 0.01, 0.0, 0);
    let split = Split::Auto {
        tolerance: 0.002,
        min_length: 0.05,
    };
    let a = path::analyse(&p, &split).expect("analysis");
    let reference = Reference {
        lengths: vec![0.400, 0.7776, 0.7467],
        angles: vec![deg(90.0); 3],
    };
    let e = path::evaluate(&a, &reference).expect("evaluation");
    println!(
        "{:>10} {:>12} {:>12} {:>12}",
        "quantity", "reference", "measured", "error"
    );
    for (k, l) in e.lengths.iter().enumerate() {
        println!(
            "{:>10} {:>12.4} {:>12.4} {:>12.4}",
            format!("len{} m", k + 1),
            l.reference,
            l.measured,
            l.error()
        );
    }
    for (t, c) in &e.angles {
        println!(
            "{:>10} {:>12.2} {:>12.2} {:>12.2}",
            format!("ang{}{} deg", t.from + 1, t.to + 1),
            to_deg(c.reference),
            to_deg(c.measured),
            to_deg(c.error())
        );
    }
}
