//! Properties of the wheel kinematics on random bases, twists and steering.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::f64::consts::{PI, TAU};
use tarantula::units::wrap_pi;
use tarantula::wheels::base::{Steering, beta};
use tarantula::wheels::constraints::{self, Icr};
use tarantula::wheels::swerve::{self, Command, Twist};
use tarantula::wheels::{Base, Pose};

/// Four wheels near the corners of a rectangle, in the base frame.
fn base_strategy() -> impl Strategy<Value = Base> {
    (
        0.1..1.0f64,
        0.1..1.0f64,
        prop::collection::vec(-0.05..0.05f64, 8),
    )
        .prop_map(|(hx, hy, jitter)| {
            let corners = [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)];
            let pts: Vec<(f64, f64)> = corners
                .iter()
                .enumerate()
                .map(|(i, &(x, y))| (x + jitter[2 * i], y + jitter[2 * i + 1]))
                .collect();
            Base::planar(&pts, 0.035).unwrap()
        })
}

fn twist_strategy() -> impl Strategy<Value = Twist> {
    (-2.0..2.0f64, -2.0..2.0f64, -3.0..3.0f64).prop_map(|(vx, vy, omega)| Twist { vx, vy, omega })
}

proptest! {
    // Reproducible runs: a fixed seed, and no regression files written into the source tree.
    #![proptest_config(ProptestConfig {
        rng_seed: RngSeed::Fixed(0x7a4a_0416),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn inverse_then_forward_returns_the_twist(
        b in base_strategy(), t in twist_strategy(), cx in -1.0..1.0f64, cy in -1.0..1.0f64
    ) {
        let mut c = [Command::default(); 4];
        swerve::inverse(&b, t, [cx, cy], &mut c);
        let (back, residual) = swerve::forward(&b, &c);
        // the same rigid motion, seen at the base origin instead of the centre of rotation
        let (vx, vy) = (t.vx + t.omega * cy, t.vy - t.omega * cx);
        let scale = 1.0 + vx.abs() + vy.abs() + t.omega.abs();
        prop_assert!((back.vx - vx).abs() < 1e-12 * scale);
        prop_assert!((back.vy - vy).abs() < 1e-12 * scale);
        prop_assert!((back.omega - t.omega).abs() < 1e-12 * scale);
        prop_assert!(residual < 1e-12 * scale);
    }

    #[test]
    fn consistent_commands_satisfy_both_constraint_rows(b in base_strategy(), t in twist_strategy()) {
        let mut c = [Command::default(); 4];
        swerve::inverse(&b, t, [0.0, 0.0], &mut c);
        let xi = [t.vx, t.vy, t.omega];
        for (w, cmd) in b.wheels.iter().zip(&c) {
            let (j1, cs) = constraints::rows(w.l, w.gamma, beta(w.gamma, cmd.heading));
            let dot = |r: [f64; 3]| r[0] * xi[0] + r[1] * xi[1] + r[2] * xi[2];
            // rolling: r phi_dot = wheel speed; no sliding: 0
            prop_assert!((dot(j1) - cmd.speed).abs() < 1e-12, "{} vs {}", dot(j1), cmd.speed);
            prop_assert!(dot(cs).abs() < 1e-12, "{}", dot(cs));
        }
    }

    #[test]
    fn coordinated_steering_has_rank_two_and_the_twists_icr(b in base_strategy(), t in twist_strategy()) {
        prop_assume!(t.vx.hypot(t.vy) > 1e-3 || t.omega.abs() > 1e-3);
        let mut c = [Command::default(); 4];
        swerve::inverse(&b, t, [0.0, 0.0], &mut c);
        prop_assume!(c.iter().all(|c| c.speed > 1e-6));
        let headings: Vec<f64> = c.iter().map(|c| c.heading).collect();
        let a = constraints::analyze(&b, &constraints::betas_from_headings(&b, &headings), 1e-9);
        prop_assert_eq!((a.rank_cs, a.mobility, a.steerability, a.maneuverability), (2, 1, 2, 3));
        if let Some(Icr::Point { x, y }) = a.icr {
            let (ex, ey) = (-t.vy / t.omega, t.vx / t.omega);
            let scale = 1.0 + ex.hypot(ey);
            prop_assert!((x - ex).abs() < 1e-6 * scale * scale && (y - ey).abs() < 1e-6 * scale * scale);
        }
    }

    #[test]
    fn optimised_commands_drive_the_same_and_turn_at_most_90_deg(
        h in -PI..PI, speed in 0.01..2.0f64, prev in 0.0..TAU
    ) {
        let free = Steering::IDENTITY;
        let (q, v) = swerve::optimise(&free, Command { heading: h, speed }, prev).unwrap();
        prop_assert!((q - prev).abs() <= PI / 2.0 + 1e-12);
        let limited = Steering { min: 0.0, max: TAU, ..Steering::IDENTITY };
        let (q2, v2) = swerve::optimise(&limited, Command { heading: h, speed }, prev).unwrap();
        prop_assert!((0.0..=TAU).contains(&q2));
        for (q, v) in [(q, v), (q2, v2)] {
            // same ground velocity of the wheel
            let (ex, ey) = (speed * h.cos() - v * q.cos(), speed * h.sin() - v * q.sin());
            prop_assert!(ex.hypot(ey) < 1e-12);
        }
    }

    #[test]
    fn odometry_of_a_constant_twist_is_an_exact_circle(
        t in twist_strategy(), steps in prop::collection::vec(0.001..0.5f64, 1..60)
    ) {
        prop_assume!(t.omega.abs() > 1e-3);
        let speed = t.vx.hypot(t.vy);
        let radius = speed / t.omega.abs();
        // centre of the circle the base origin runs on, inertial frame, start pose at the origin
        let (cx, cy) = (-t.vy / t.omega, t.vx / t.omega);
        let mut p = Pose::default();
        let mut time = 0.0;
        for dt in steps {
            p = p.step(t, dt);
            time += dt;
            prop_assert!(((p.x - cx).hypot(p.y - cy) - radius).abs() < 1e-12 * (1.0 + radius));
            prop_assert!(wrap_pi(p.heading - t.omega * time).abs() < 1e-9);
        }
        let once = Pose::default().step(t, time);
        prop_assert!((once.x - p.x).abs() < 1e-9 * (1.0 + radius));
        prop_assert!((once.y - p.y).abs() < 1e-9 * (1.0 + radius));
    }
}
