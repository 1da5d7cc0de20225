//! Body twist <-> wheel commands of an independently steered base, with the behaviour swerve
//! drives rely on (after WPILib's SwerveDriveKinematics): zero speed keeps the previous heading,
//! the shorter of heading and heading + 180 deg with reversed speed, desaturation.

use super::base::{Base, Steering};
use std::f64::consts::{FRAC_PI_2, PI};

/// A planar body twist: base-frame velocity of the base centre (m/s) and yaw rate (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    /// Velocity along base x (m/s).
    pub vx: f64,
    /// Velocity along base y (m/s).
    pub vy: f64,
    /// Yaw rate, counter-clockwise (rad/s).
    pub omega: f64,
}

/// One wheel's command: the heading it rolls along (rad, base frame) and its ground speed (m/s,
/// negative when rolling backwards along the heading).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Heading (rad).
    pub heading: f64,
    /// Speed (m/s).
    pub speed: f64,
}

/// Wheel commands for `twist` applied about the point `centre` of the base frame (m): the base
/// turns at `twist.omega` about `centre` while `centre` moves at `(vx, vy)`. `out` holds the
/// previous commands on entry; a wheel with no speed (all of them for a zero twist) keeps its
/// previous heading. Speeds are non-negative, headings in (-pi, pi].
#[inline]
pub fn inverse(base: &Base, twist: Twist, centre: [f64; 2], out: &mut [Command]) {
    let velocity = |x: f64, y: f64| {
        (
            twist.vx - twist.omega * (y - centre[1]),
            twist.vy + twist.omega * (x - centre[0]),
        )
    };
    // a wheel at the centre of rotation gets rounding noise only: it keeps its heading
    let reach = base.reach() + centre[0].abs() + centre[1].abs();
    let scale = twist.vx.abs() + twist.vy.abs() + twist.omega.abs() * reach;
    let floor = 1e-24 * scale * scale;
    for (w, c) in base.wheels.iter().zip(out.iter_mut()) {
        let (vx, vy) = velocity(w.x, w.y);
        let s2 = vx * vx + vy * vy;
        if s2 > floor {
            c.heading = atan2(vy, vx);
            c.speed = s2.sqrt();
        } else {
            c.speed = 0.0;
        }
    }
}

/// `atan(k / 8)` for k = 0..8.
const ATAN_EIGHTHS: [f64; 9] = [
    0.0,
    0.12435499454676144,
    0.24497866312686414,
    0.35877067027057225,
    0.4636476090008061,
    0.5585993153435624,
    0.6435011087932844,
    0.7188299996216245,
    std::f64::consts::FRAC_PI_4,
];

/// `y.atan2(x)` to within a few ulps, inlined and about twice as fast as the C library's:
/// reduce to t in [0, 1], then atan(t) = atan(c) + atan((t - c) / (1 + t c)) with c the nearest
/// eighth, where |u| <= 1/16 lets eight terms of the series reach full precision.
#[inline]
fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (num, den) = (ax.min(ay), ax.max(ay));
    if !(den > 0.0 && den.is_finite()) {
        return y.atan2(x);
    }
    let t = num / den;
    // t >= 0: the cast rounds to the nearest eighth without a call to the C library's round
    let k = (t * 8.0 + 0.5) as usize;
    let c = k as f64 * 0.125;
    let u = (t - c) / (1.0 + t * c);
    let u2 = u * u;
    let series = 1.0
        - u2 * (1.0 / 3.0
            - u2 * (1.0 / 5.0
                - u2 * (1.0 / 7.0
                    - u2 * (1.0 / 9.0
                        - u2 * (1.0 / 11.0 - u2 * (1.0 / 13.0 - u2 * (1.0 / 15.0)))))));
    let a = ATAN_EIGHTHS[k.min(8)] + u * series;
    let a = if ay > ax { FRAC_PI_2 - a } else { a };
    let a = if x.is_sign_negative() { PI - a } else { a };
    a.copysign(y)
}

/// Scales every speed by the same factor so that none exceeds `max_speed` (m/s): the base keeps
/// its direction of travel and its ICR. Returns the factor (1 when nothing exceeds).
#[inline]
pub fn desaturate(commands: &mut [Command], max_speed: f64) -> f64 {
    let top = commands.iter().fold(0.0f64, |m, c| m.max(c.speed.abs()));
    if top <= max_speed || top == 0.0 {
        return 1.0;
    }
    let k = max_speed / top;
    for c in commands {
        c.speed *= k;
    }
    k
}

/// The steering joint value and signed speed that realise `command` with the least steering
/// travel from `prev` (rad): the heading itself, or heading + 180 deg with reversed speed,
/// within the joint limits. A zero-speed command keeps `prev`. `None` when the limits allow
/// neither.
#[inline]
pub fn optimise(steering: &Steering, command: Command, prev: f64) -> Option<(f64, f64)> {
    if command.speed == 0.0 {
        return Some((prev, 0.0));
    }
    let ahead = steering.joint(command.heading, prev);
    let back = steering.joint(command.heading + PI, prev);
    match (ahead, back) {
        (Some(a), Some(b)) if (b - prev).abs() < (a - prev).abs() => Some((b, -command.speed)),
        (Some(a), _) => Some((a, command.speed)),
        (None, Some(b)) => Some((b, -command.speed)),
        (None, None) => None,
    }
}

/// Wheel commands for a run of twists (about `centre`, desaturated to `max_speed` when given),
/// each wheel's steering joint chosen by [`optimise`] from the previous row's; `joints` holds
/// the joint values before the first row on entry and after the last on return. `out` gets
/// `base.len()` commands per twist, with `heading` holding the steering *joint value* (rad) and
/// `speed` the signed wheel speed. The twists are resolved in parallel, the steering in order.
/// On failure, the row and wheel whose heading the steering limits cannot reach.
pub fn commands(
    base: &Base,
    twists: &[Twist],
    centre: [f64; 2],
    max_speed: Option<f64>,
    joints: &mut [f64],
    out: &mut [Command],
) -> std::result::Result<(), (usize, usize)> {
    use rayon::prelude::*;
    let n = base.len();
    out[..twists.len() * n]
        .par_chunks_mut(n)
        .zip(twists.par_iter())
        .with_min_len(1024)
        .for_each(|(c, &t)| {
            // no previous heading needed: a zero-speed wheel keeps its joint in `optimise`
            inverse(base, t, centre, c);
            if let Some(m) = max_speed {
                desaturate(c, m);
            }
        });
    for (row, c) in out[..twists.len() * n].chunks_mut(n).enumerate() {
        for (k, (w, cmd)) in base.wheels.iter().zip(c.iter_mut()).enumerate() {
            let (q, v) = optimise(&w.steering, *cmd, joints[k]).ok_or((row, k))?;
            joints[k] = q;
            *cmd = Command {
                heading: q,
                speed: v,
            };
        }
    }
    Ok(())
}

/// The least-squares body twist (about the base centre) from each wheel's heading and speed,
/// and the root-mean-square disagreement of the wheels with it (m/s): 0 when they agree, more
/// when the commands imply slip.
pub fn forward(base: &Base, commands: &[Command]) -> (Twist, f64) {
    let mut atb = nalgebra::Vector3::zeros();
    for (w, c) in base.wheels.iter().zip(commands) {
        let (s, co) = crate::units::sin_cos_exact(c.heading);
        let (vx, vy) = (c.speed * co, c.speed * s);
        atb += nalgebra::Vector3::new(vx, vy, w.x * vy - w.y * vx);
    }
    let xi = base.normal_inverse() * atb;
    let twist = Twist {
        vx: xi[0],
        vy: xi[1],
        omega: xi[2],
    };
    let mut sq = 0.0;
    for (w, c) in base.wheels.iter().zip(commands) {
        let (s, co) = crate::units::sin_cos_exact(c.heading);
        let ex = c.speed * co - (twist.vx - twist.omega * w.y);
        let ey = c.speed * s - (twist.vy + twist.omega * w.x);
        sq += ex * ex + ey * ey;
    }
    (twist, (sq / base.len() as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{deg, to_deg};

    /// WPILib's test modules: front-left, front-right, back-left, back-right at (+-12, +-12).
    fn wpilib() -> Base {
        Base::planar(
            &[(12.0, 12.0), (12.0, -12.0), (-12.0, 12.0), (-12.0, -12.0)],
            1.0,
        )
        .unwrap()
    }

    /// A twist spinning at one turn per second.
    const SPIN: Twist = Twist {
        vx: 0.0,
        vy: 0.0,
        omega: 2.0 * PI,
    };

    /// WPILib's states for (0, 3, 1.5) about (24, 0): (speed, angle deg) per module.
    const ABOUT_24_0: [(f64, f64); 4] = [
        (23.43, -140.19),
        (23.43, -39.81),
        (54.08, -109.44),
        (54.08, -70.56),
    ];

    fn check(states: &[Command], expected: &[(f64, f64)]) {
        for (c, &(speed, angle)) in states.iter().zip(expected) {
            assert!((c.speed - speed).abs() < 0.01, "{c:?} vs {speed}");
            assert!((to_deg(c.heading) - angle).abs() < 0.01, "{c:?} vs {angle}");
        }
    }

    #[test]
    fn wpilib_turn_in_place() {
        let b = wpilib();
        let mut s = [Command::default(); 4];
        inverse(&b, SPIN, [0.0, 0.0], &mut s);
        check(
            &s,
            &[
                (106.63, 135.0),
                (106.63, 45.0),
                (106.63, -135.0),
                (106.63, -45.0),
            ],
        );
    }

    #[test]
    fn wpilib_off_centre_rotation() {
        let b = wpilib();
        let mut s = [Command::default(); 4];
        inverse(&b, SPIN, [12.0, 12.0], &mut s);
        check(
            &s,
            &[
                (0.0, 0.0),
                (150.796, 0.0),
                (150.796, -90.0),
                (213.258, -45.0),
            ],
        );
    }

    #[test]
    fn wpilib_translation_and_rotation_about_a_point_and_back() {
        let b = wpilib();
        let mut s = [Command::default(); 4];
        let t = Twist {
            vx: 0.0,
            vy: 3.0,
            omega: 1.5,
        };
        inverse(&b, t, [24.0, 0.0], &mut s);
        check(&s, &ABOUT_24_0);
        // WPILib's forward-kinematics vector: those four states give (0, -33, 1.5)
        let published = ABOUT_24_0.map(|(speed, a)| Command {
            heading: deg(a),
            speed,
        });
        let (tw, _) = forward(&b, &published);
        assert!(tw.vx.abs() < 0.01 && (tw.vy + 33.0).abs() < 0.01 && (tw.omega - 1.5).abs() < 0.01);
        let (tw, residual) = forward(&b, &s);
        assert!(tw.vx.abs() < 1e-12 && (tw.vy + 33.0).abs() < 1e-12);
        assert!((tw.omega - 1.5).abs() < 1e-12 && residual < 1e-12);
    }

    #[test]
    fn wpilib_desaturate() {
        let mut s = [5.0, 6.0, 4.0, 7.0].map(|speed| Command {
            heading: 0.0,
            speed,
        });
        let k = desaturate(&mut s, 5.5);
        let f = 5.5 / 7.0;
        assert!((k - f).abs() < 1e-15);
        for (c, v) in s.iter().zip([5.0, 6.0, 4.0, 7.0]) {
            assert!((c.speed - v * f).abs() < 1e-12);
        }
    }

    #[test]
    fn atan2_matches_the_c_library() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut worst = 0.0f64;
        for i in 0..1_000_000 {
            let scale = 10f64.powi(rng.random_range(-6..6));
            let (y, x) = if i < 16 {
                // the axes, diagonals and signed zeros
                let v = [0.0, -0.0, 1.0, -1.0];
                (v[i / 4], v[i % 4])
            } else {
                (
                    rng.random_range(-1.0..1.0) * scale,
                    rng.random_range(-1.0..1.0) * scale,
                )
            };
            let (got, want) = (atan2(y, x), y.atan2(x));
            assert_eq!(got.is_sign_negative(), want.is_sign_negative(), "{y} {x}");
            worst = worst.max((got - want).abs() / want.abs().max(1e-300));
        }
        assert!(worst < 5e-16, "{worst:e}");
    }

    #[test]
    fn zero_twist_keeps_previous_headings() {
        let b = wpilib();
        let mut s = [0.3, -1.0, 2.0, 3.0].map(|h| Command {
            heading: h,
            speed: 1.0,
        });
        inverse(&b, Twist::default(), [0.0, 0.0], &mut s);
        for (c, h) in s.iter().zip([0.3, -1.0, 2.0, 3.0]) {
            assert_eq!((c.heading, c.speed), (h, 0.0));
        }
    }

    #[test]
    fn optimise_takes_the_shorter_turn_within_limits() {
        let s = Steering {
            min: 0.0,
            max: 2.0 * PI,
            ..Steering::IDENTITY
        };
        // from 10 deg, heading 170 deg: 180 deg away from -10 = 350, which the limits forbid
        // reaching by wrapping; 170 directly (160 deg travel) beats 350 (340 deg travel)
        let c = Command {
            heading: deg(170.0),
            speed: 1.0,
        };
        let (q, v) = optimise(&s, c, deg(10.0)).unwrap();
        assert!((to_deg(q) - 170.0).abs() < 1e-9 && v == 1.0);
        // from 100 deg, heading -90 deg (= 270): 170 deg travel; reversed 90 deg: 10 deg travel
        let c = Command {
            heading: deg(-90.0),
            speed: 2.0,
        };
        let (q, v) = optimise(&s, c, deg(100.0)).unwrap();
        assert!((to_deg(q) - 90.0).abs() < 1e-9 && v == -2.0);
        // from 350 deg, heading 10 deg: the joint cannot pass 360, so reversed at 190 deg
        let c = Command {
            heading: deg(10.0),
            speed: 1.0,
        };
        let (q, v) = optimise(&s, c, deg(350.0)).unwrap();
        assert!((to_deg(q) - 190.0).abs() < 1e-9 && v == -1.0);
    }
}
