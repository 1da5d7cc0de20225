//! Accuracy of the wheel kinematics against closed forms and WPILib's published vectors.
//! Prints one row per check: what, the largest error found, and the bound it is held to.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use tarantula::units::{deg, to_deg, wrap_pi};
use tarantula::wheels::base::beta;
use tarantula::wheels::constraints;
use tarantula::wheels::swerve::{self, Command, Twist};
use tarantula::wheels::{Base, Pose};

/// A published case: twist, centre of rotation, (speed, angle deg) per module.
type Vector = (Twist, [f64; 2], [(f64, f64); 4]);

fn row(what: &str, error: f64, bound: &str) {
    println!("{what:<66} {error:>12.3e}  {bound}");
}

fn main() {
    println!("{:<66} {:>12}  bound", "check", "max error");
    let w = Base::planar(
        &[(12.0, 12.0), (12.0, -12.0), (-12.0, 12.0), (-12.0, -12.0)],
        1.0,
    )
    .expect("a valid base");
    // WPILib vectors (speed, angle deg), printed to 2-3 decimals
    let cases: [Vector; 3] = [
        (
            Twist {
                vx: 0.0,
                vy: 0.0,
                omega: 2.0 * PI,
            },
            [0.0, 0.0],
            [
                (106.63, 135.0),
                (106.63, 45.0),
                (106.63, -135.0),
                (106.63, -45.0),
            ],
        ),
        (
            Twist {
                vx: 0.0,
                vy: 0.0,
                omega: 2.0 * PI,
            },
            [12.0, 12.0],
            [
                (0.0, 0.0),
                (150.796, 0.0),
                (150.796, -90.0),
                (213.258, -45.0),
            ],
        ),
        (
            Twist {
                vx: 0.0,
                vy: 3.0,
                omega: 1.5,
            },
            [24.0, 0.0],
            [
                (23.43, -140.19),
                (23.43, -39.81),
                (54.08, -109.44),
                (54.08, -70.56),
            ],
        ),
    ];
    let mut e_speed = 0.0f64;
    let mut e_angle = 0.0f64;
    for (t, c, expected) in cases {
        let mut s = [Command::default(); 4];
        swerve::inverse(&w, t, c, &mut s);
        for (got, (v, a)) in s.iter().zip(expected) {
            e_speed = e_speed.max((got.speed - v).abs());
            e_angle = e_angle.max((to_deg(got.heading) - a).abs());
        }
    }
    row(
        "WPILib inverse vectors: speed (published to 0.01)",
        e_speed,
        "< 0.005",
    );
    row(
        "WPILib inverse vectors: angle deg (published to 0.01)",
        e_angle,
        "< 0.005",
    );
    let published = cases[2].2.map(|(speed, a)| Command {
        heading: deg(a),
        speed,
    });
    let (t, _) = swerve::forward(&w, &published);
    let e = (t.vx.abs())
        .max((t.vy + 33.0).abs())
        .max((t.omega - 1.5).abs());
    row(
        "WPILib forward vector (0, -33, 1.5) from rounded states",
        e,
        "< 0.01",
    );

    let square = Base::planar(&[(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)], 0.1)
        .expect("a valid base");
    let spin: Vec<f64> = square.wheels.iter().map(|w| w.gamma + PI / 2.0).collect();
    let a = constraints::analyze(
        &square,
        &constraints::betas_from_headings(&square, &spin),
        1e-9,
    );
    row(
        "spin on a square: |sigma1,2 - sqrt 2|",
        (a.sv_cs[0] - 2f64.sqrt())
            .abs()
            .max((a.sv_cs[1] - 2f64.sqrt()).abs()),
        "< 1e-12",
    );
    row(
        "spin on a square: sigma3 / sigma1 (rank 2)",
        a.sv_cs[2] / a.sv_cs[0],
        "< 1e-9",
    );

    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut round_trip, mut rows, mut circle) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..100_000 {
        let pts: Vec<(f64, f64)> = (0..4)
            .map(|k| {
                let (sx, sy) = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)][k];
                (
                    sx * rng.random_range(0.1..1.0),
                    sy * rng.random_range(0.1..1.0),
                )
            })
            .collect();
        let b = Base::planar(&pts, 0.035).expect("a valid base");
        let t = Twist {
            vx: rng.random_range(-2.0..2.0),
            vy: rng.random_range(-2.0..2.0),
            omega: rng.random_range(-3.0..3.0),
        };
        let mut c = [Command::default(); 4];
        swerve::inverse(&b, t, [0.0, 0.0], &mut c);
        let (back, _) = swerve::forward(&b, &c);
        round_trip = round_trip
            .max((back.vx - t.vx).abs())
            .max((back.vy - t.vy).abs())
            .max((back.omega - t.omega).abs());
        for (w, cmd) in b.wheels.iter().zip(&c) {
            let (j1, cs) = constraints::rows(w.l, w.gamma, beta(w.gamma, cmd.heading));
            let dot = |r: [f64; 3]| r[0] * t.vx + r[1] * t.vy + r[2] * t.omega;
            rows = rows.max((dot(j1) - cmd.speed).abs()).max(dot(cs).abs());
        }
        if t.omega.abs() > 1e-3 {
            let (cx, cy) = (-t.vy / t.omega, t.vx / t.omega);
            let r = t.vx.hypot(t.vy) / t.omega.abs();
            let mut p = Pose::default();
            for _ in 0..10 {
                p = p.step(t, rng.random_range(0.0..1.0));
                circle = circle.max(((p.x - cx).hypot(p.y - cy) - r).abs() / (1.0 + r));
            }
        }
    }
    row(
        "IK then FK, 1e5 random bases and twists (m/s, rad/s)",
        round_trip,
        "< 1e-12",
    );
    row(
        "consistent commands: rolling and no-sliding rows (m/s)",
        rows,
        "< 1e-12",
    );
    row(
        "odometry of a constant twist: distance from the circle / (1 + r)",
        circle,
        "< 1e-12",
    );

    // the paper's test: 4 m forward (+y), steer 90 deg, 1 m to the right
    let p = Pose::default()
        .step(
            Twist {
                vx: 0.0,
                vy: 0.5,
                omega: 0.0,
            },
            8.0,
        )
        .step(
            Twist {
                vx: 0.5,
                vy: 0.0,
                omega: 0.0,
            },
            2.0,
        );
    let e = (p.x - 1.0)
        .abs()
        .max((p.y - 4.0).abs())
        .max(wrap_pi(p.heading).abs());
    row(
        "paper trajectory end pose (1, 4) m, heading 0",
        e,
        "< 1e-12",
    );
}
