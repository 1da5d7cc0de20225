//! Path analysis against simulated ground truth: a noisy L path (the paper's Fig. 16 run:
//! 4 m forward, a 90 deg turn, 1 m) and the paper's Table 3 numbers.

use crate::support::sim;

use nalgebra::Vector3;
use sim::{direction_sigma, directions, sampled};
use tarantula::path::{self, Reference, Split};
use tarantula::units::{deg, to_deg};

#[test]
fn noisy_l_path_recovers_turn_and_lengths() {
    let sigma = 0.002;
    let step = 0.1;
    let corners = [
        Vector3::zeros(),
        Vector3::new(0.0, 4.0, 0.0),
        Vector3::new(1.0, 4.0, 0.0),
    ];
    // Per-run tolerances from the noise: the turn's error is the two directions' errors
    // combined; an end placed at a sample projection errs by sigma along the line, a corner by
    // less; four standard deviations of the sum of two such ends.
    let turn_sigma = direction_sigma(41, 4.0, sigma).hypot(direction_sigma(10, 1.0, sigma));
    let turn_tol = 4.0 * turn_sigma;
    let length_tol = 4.0 * 2f64.sqrt() * sigma;
    let runs = 30;
    let (mut turn_sum, mut l0_sum, mut l1_sum) = (0.0, 0.0, 0.0);
    for seed in 0..runs {
        let p = sampled(&corners, step, sigma, seed);
        let split = Split::Auto {
            tolerance: 6.0 * sigma,
            min_length: 0.05,
        };
        let a = path::analyse(&p, &split).unwrap();
        assert_eq!(a.segments.len(), 2, "seed {seed}: {:?}", a.segments);
        let turn = a.turns[0].angle - deg(90.0);
        let (l0, l1) = (a.segments[0].length() - 4.0, a.segments[1].length() - 1.0);
        assert!(
            turn.abs() < turn_tol,
            "seed {seed}: turn error {} deg, tolerance {}",
            to_deg(turn),
            to_deg(turn_tol)
        );
        assert!(
            l0.abs() < length_tol && l1.abs() < length_tol,
            "seed {seed}: {l0} {l1}"
        );
        assert!(
            a.segments
                .iter()
                .all(|g| g.rms < 2.0 * sigma && g.max < 6.0 * sigma)
        );
        assert!((a.total_distance() - 5.0).abs() < 2.0 * length_tol);
        turn_sum += turn;
        l0_sum += l0;
        l1_sum += l1;
    }
    // No bias: means within four standard errors.
    let n = runs as f64;
    assert!(
        (turn_sum / n).abs() < 4.0 * turn_sigma / n.sqrt(),
        "turn bias {}",
        turn_sum / n
    );
    assert!((l0_sum / n).abs() < 4.0 * 2f64.sqrt() * sigma / n.sqrt());
    assert!((l1_sum / n).abs() < 4.0 * 2f64.sqrt() * sigma / n.sqrt());
}

#[test]
fn table3_errors_match_the_paper() {
    // The paper's measured values (Table 3) as a noise-free connected path A-B-C-D-E-F.
    let measured = [0.3987, 0.7235, 0.7494];
    let u = directions(deg(89.89), deg(89.84), deg(90.07));
    let mut corners = vec![Vector3::new(0.2, -0.1, 0.5)];
    for k in 0..3 {
        corners.push(corners[k] + u[k] * measured[k]);
    }
    let p = sampled(&corners, 0.01, 0.0, 0);
    let a = path::analyse(
        &p,
        &Split::Auto {
            tolerance: 0.002,
            min_length: 0.05,
        },
    )
    .unwrap();
    assert_eq!(a.segments.len(), 3);
    let reference = Reference {
        lengths: vec![0.400, 0.7776, 0.7467],
        angles: vec![deg(90.0); 3],
    };
    let e = path::evaluate(&a, &reference).unwrap();
    // Errors computed by hand from the table: measured minus ideal.
    let length_errors = [-0.0013, -0.0541, 0.0027];
    for (c, want) in e.lengths.iter().zip(length_errors) {
        assert!((c.error() - want).abs() < 1e-9, "{} vs {want}", c.error());
    }
    let angle_errors = [-0.11, -0.16, 0.07];
    assert_eq!(e.angles.len(), 3);
    assert_eq!((e.angles[2].0.from, e.angles[2].0.to), (2, 0));
    for ((_, c), want) in e.angles.iter().zip(angle_errors) {
        assert!(
            (to_deg(c.error()) - want).abs() < 1e-7,
            "{} vs {want}",
            to_deg(c.error())
        );
    }
    let r = path::report(&p, &a, Some(&e));
    let ev = r.evaluation.unwrap();
    assert!((ev.lengths[1].error_pct - 100.0 * -0.0541 / 0.7776).abs() < 1e-6);
}

#[test]
fn time_split_matches_auto_split() {
    let corners = [
        Vector3::zeros(),
        Vector3::new(0.0, 4.0, 0.0),
        Vector3::new(1.0, 4.0, 0.0),
    ];
    let p = sampled(&corners, 0.1, 0.001, 7);
    // Sample 40 (t = 4.0 s) is the corner.
    let by_time = path::analyse(&p, &Split::At(vec![4.05])).unwrap();
    let auto = path::analyse(
        &p,
        &Split::Auto {
            tolerance: 0.006,
            min_length: 0.05,
        },
    )
    .unwrap();
    assert_eq!(by_time.segments.len(), 2);
    assert!((by_time.turns[0].angle - auto.turns[0].angle).abs() < deg(0.2));
    assert!((by_time.total_distance() - 5.0).abs() < 0.01);
}
