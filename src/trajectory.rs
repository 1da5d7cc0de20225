//! Quintic (3-4-5) joint trajectories, the paper's Eq. 17, evaluated in normalised time.
//!
//! `q(t) = sum c_i tau^i` with `tau = t / T` in [0, 1]: the coefficients are those of the unit
//! interval, so the conditioning does not depend on the duration (a raw 6x6 solve in `t` is
//! ill-conditioned for T = 1e-3 s or 1e3 s).

pub mod plan;

pub use plan::{JointPath, Overshoot, Plan, ViaVelocity, from_joint_specs, from_via_table};

use crate::error::{Error, Result};

/// Position, velocity and acceleration of a joint at a boundary (any consistent units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Position.
    pub q: f64,
    /// Velocity (position unit per second).
    pub v: f64,
    /// Acceleration (position unit per second squared).
    pub a: f64,
}

impl State {
    /// A state at rest at `q`.
    pub fn rest(q: f64) -> Self {
        State { q, v: 0.0, a: 0.0 }
    }
}

/// A quintic segment between two states over a duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quintic {
    c: [f64; 6],
    duration: f64,
}

impl Quintic {
    /// The unique quintic from `start` to `end` in `duration` seconds (> 0, finite).
    pub fn new(start: State, end: State, duration: f64) -> Result<Self> {
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(Error::geometry(format!(
                "a trajectory segment needs a positive finite duration, found {duration} s"
            )));
        }
        let t = duration;
        let h = end.q - start.q;
        let (v0, vf) = (start.v * t, end.v * t);
        let (a0, af) = (start.a * t * t, end.a * t * t);
        let c = [
            start.q,
            v0,
            0.5 * a0,
            10.0 * h - 6.0 * v0 - 4.0 * vf - 0.5 * (3.0 * a0 - af),
            -15.0 * h + 8.0 * v0 + 7.0 * vf + 0.5 * (3.0 * a0 - 2.0 * af),
            6.0 * h - 3.0 * (v0 + vf) + 0.5 * (af - a0),
        ];
        // The rates are the normalised ones over T and T^2: a duration too short for them
        // (1e-200 s) would give infinities, then NaN.
        let rates = c.iter().map(|x| x.abs()).sum::<f64>() * 20.0 / (t * t);
        if !(rates.is_finite() && c.iter().all(|x| x.is_finite())) {
            return Err(Error::geometry(format!(
                "a trajectory segment of {duration} s is too short: its velocity or acceleration exceeds the range of 64-bit numbers"
            )));
        }
        Ok(Quintic { c, duration })
    }

    /// The rest-to-rest 3-4-5 polynomial from `q0` to `qf`.
    pub fn rest_to_rest(q0: f64, qf: f64, duration: f64) -> Result<Self> {
        Self::new(State::rest(q0), State::rest(qf), duration)
    }

    /// State at time `t` (s), clamped to the segment.
    pub fn eval(&self, t: f64) -> State {
        self.eval_normalised((t / self.duration).clamp(0.0, 1.0))
    }

    /// State at normalised time `tau` in [0, 1] (velocity and acceleration per real second).
    pub fn eval_normalised(&self, tau: f64) -> State {
        let c = &self.c;
        let q = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
        let dq =
            c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
        let ddq = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
        let t = self.duration;
        State {
            q,
            v: dq / t,
            a: ddq / (t * t),
        }
    }
}

/// Velocities at interior via points when none are given: zero where the motion reverses (or
/// stops), else the mean of the two adjacent average slopes (a common heuristic, as in
/// Biagiotti & Melchiorri, "Trajectory Planning for Automatic Machines and Robots").
pub fn via_velocities(times: &[f64], positions: &[f64], v_start: f64, v_end: f64) -> Vec<f64> {
    let n = positions.len();
    let mut v = vec![0.0; n];
    if n == 0 {
        return v;
    }
    v[0] = v_start;
    v[n - 1] = v_end;
    for k in 1..n.saturating_sub(1) {
        let d0 = (positions[k] - positions[k - 1]) / (times[k] - times[k - 1]);
        let d1 = (positions[k + 1] - positions[k]) / (times[k + 1] - times[k]);
        v[k] = if d0.signum() == d1.signum() && d0 != 0.0 && d1 != 0.0 {
            0.5 * (d0 + d1)
        } else {
            0.0
        };
    }
    v
}

/// Shape-preserving velocities at the via points (Fritsch and Carlson's monotone
/// interpolation, with Fritsch and Butland's weighted harmonic mean of the adjacent slopes):
/// zero where the motion reverses or stops, and every segment's quintic (zero accelerations at
/// the via points) stays between its end values; where the harmonic mean would still
/// overshoot, the velocities at that segment's ends are halved until it does not.
pub fn monotone_via_velocities(times: &[f64], positions: &[f64]) -> Vec<f64> {
    let n = positions.len();
    let mut v = vec![0.0; n];
    for k in 1..n.saturating_sub(1) {
        let (h0, h1) = (times[k] - times[k - 1], times[k + 1] - times[k]);
        let d0 = (positions[k] - positions[k - 1]) / h0;
        let d1 = (positions[k + 1] - positions[k]) / h1;
        if d0 * d1 > 0.0 {
            let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
            v[k] = (w0 + w1) / (w0 / d0 + w1 / d1);
        }
    }
    for _ in 0..64 {
        let mut changed = false;
        for k in 0..n.saturating_sub(1) {
            let seg = |v: &[f64]| {
                Quintic::new(
                    State {
                        q: positions[k],
                        v: v[k],
                        a: 0.0,
                    },
                    State {
                        q: positions[k + 1],
                        v: v[k + 1],
                        a: 0.0,
                    },
                    times[k + 1] - times[k],
                )
            };
            let rise = (positions[k + 1] - positions[k]).abs();
            if seg(&v).is_ok_and(|s| s.overshoot() > 1e-12 * rise.max(f64::MIN_POSITIVE)) {
                v[k] *= 0.5;
                v[k + 1] *= 0.5;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    v
}

impl Quintic {
    /// How far the segment goes beyond the range of its end positions (0 if it stays within):
    /// the extremes are where the velocity, a quartic, changes sign, found by bisection.
    pub fn overshoot(&self) -> f64 {
        const PIECES: usize = 64;
        let (q0, q1) = (self.eval_normalised(0.0).q, self.eval_normalised(1.0).q);
        let (lo, hi) = (q0.min(q1), q0.max(q1));
        let v = |t: f64| self.eval_normalised(t).v;
        let mut worst = 0.0f64;
        for i in 0..PIECES {
            let (mut a, mut b) = (i as f64 / PIECES as f64, (i + 1) as f64 / PIECES as f64);
            let (va, vb) = (v(a), v(b));
            if va == 0.0 || va.signum() == vb.signum() {
                continue;
            }
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if v(m).signum() == va.signum() {
                    a = m;
                } else {
                    b = m;
                }
            }
            let q = self.eval_normalised(0.5 * (a + b)).q;
            worst = worst.max(q - hi).max(lo - q);
        }
        worst
    }
}

/// Number of samples of a segment from `t0` to `t1` s at `rate` Hz before its end: the times
/// `t0 + k / rate` that fall before `t1` by more than a millionth of a sample period and more
/// than the rounding of the times themselves (a knot off the grid by rounding alone, such as
/// 10000.3 + 0.1 next to 10000.4, gets no second row just before it). The end, `t1`, is
/// sampled by the caller.
pub fn sample_count(t0: f64, t1: f64, rate: f64) -> u64 {
    let rounding = 8.0 * f64::EPSILON * t0.abs().max(t1.abs());
    let margin = (1e-6 / rate).max(rounding);
    ((t1 - t0 - margin) * rate).ceil().max(1.0) as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn normalised_345_values_for_every_duration() {
        for &t in &[1e-3, 0.37, 1.0, 42.0, 1e3] {
            let (q0, qf) = (-0.3, 1.7);
            let h = qf - q0;
            let s = Quintic::rest_to_rest(q0, qf, t).unwrap();
            let mid = s.eval(0.5 * t);
            assert!(rel(mid.q, 0.5 * (q0 + qf)) < 1e-12);
            assert!(rel(mid.v, 1.875 * h / t) < 1e-12, "T={t}: {}", mid.v);
            let early = s.eval(0.1 * t);
            assert!(
                rel(early.a, 4.32 * h / (t * t)) < 1e-12,
                "T={t}: {}",
                early.a
            );
            let end = s.eval(t);
            assert!(
                rel(end.q, qf) < 1e-15
                    && end.v.abs() < 1e-12 * h / t
                    && end.a.abs() < 1e-12 * h / (t * t)
            );
        }
    }

    #[test]
    fn meets_general_boundary_conditions() {
        let (a, b) = (
            State {
                q: 1.0,
                v: -2.0,
                a: 3.0,
            },
            State {
                q: -4.0,
                v: 5.0,
                a: -6.0,
            },
        );
        for &t in &[1e-3, 2.5, 1e3] {
            let s = Quintic::new(a, b, t).unwrap();
            let (s0, s1) = (s.eval(0.0), s.eval(t));
            for (x, y) in [
                (s0.q, a.q),
                (s0.v, a.v),
                (s0.a, a.a),
                (s1.q, b.q),
                (s1.v, b.v),
                (s1.a, b.a),
            ] {
                // Relative to the segment's scale: position swing and the boundary values.
                let scale = 5.0 + y.abs() + (b.q - a.q).abs() / t + (b.q - a.q).abs() / (t * t);
                assert!((x - y).abs() <= 1e-12 * scale, "T={t}: {x} vs {y}");
            }
        }
    }

    #[test]
    fn rejects_bad_durations() {
        assert!(Quintic::rest_to_rest(0.0, 1.0, 0.0).is_err());
        assert!(Quintic::rest_to_rest(0.0, 1.0, f64::NAN).is_err());
    }

    #[test]
    fn sample_counts_include_the_end() {
        assert_eq!(sample_count(0.0, 1.0, 100.0), 100);
        assert_eq!(sample_count(0.0, 1.005, 100.0), 101);
        assert_eq!(sample_count(0.0, 1e-3, 10.0), 1);
        assert_eq!(sample_count(0.0, 1e3, 1e3), 1_000_000);
        // 10000.4 - 10000.3 is 0.10000000000036 in binary: 10 samples, not 11
        assert_eq!(sample_count(10000.3, 10000.4, 100.0), 10);
        assert_eq!(sample_count(123456.8, 123457.16, 1000.0), 360);
    }
}
