//! Rolling and no-sliding constraints of steered standard wheels (Siegwart & Nourbakhsh; the
//! consistent form of the paper's Eq. 8-12), their ranks and the degree of maneuverability.
//!
//! For a wheel at polar `(l, gamma)` with steering angle `beta`, on the body twist `xi`:
//! rolling `[sin(gamma+beta), -cos(gamma+beta), -l cos(beta)] xi = r phi_dot` (a row of J1),
//! no sliding `[cos(gamma+beta), sin(gamma+beta), l sin(beta)] xi = 0` (a row of C_s).

use super::base::{Base, beta as beta_of};
use crate::units::to_deg;
use nalgebra::DMatrix;

/// The classification of a four-wheel-steer base as designed, and why the paper's differs.
pub const DESIGN: &str = "As designed (every wheel steered, steering coordinated so that all wheel axles meet in one instantaneous centre of rotation) the no-sliding matrix C_s has rank 2: degree of mobility 1, steerability 2, maneuverability 3 (Siegwart's type (1,2)). The paper's 'M = 0 + 3' takes rank C_s = 3, which happens only when the steering is inconsistent: the axles meet in no common point, the only twist satisfying every no-sliding row is zero, and the base cannot move without slip. That is the immobile case, not a more manoeuvrable one.";

/// The instantaneous centre of rotation of the base, when the steering admits motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Icr {
    /// A point of the base frame (m).
    Point {
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
    },
    /// At infinity: the base translates along `direction` (rad, base frame).
    Infinity {
        /// Direction of travel (rad).
        direction: f64,
    },
}

/// Constraint matrices and what they say about the base's motion for one set of steering angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Steering angle beta of each wheel (rad).
    pub beta: Vec<f64>,
    /// Rolling matrix, one row per wheel; columns multiply vx, vy (unitless) and omega (m).
    pub j1: Vec<[f64; 3]>,
    /// No-sliding matrix, one row per wheel, same columns.
    pub cs: Vec<[f64; 3]>,
    /// Singular values of J1, largest first (unitless when the base is scaled to 1 m; m in general).
    pub sv_j1: [f64; 3],
    /// Singular values of C_s, largest first.
    pub sv_cs: [f64; 3],
    /// Relative rank tolerance: singular values below `tolerance x largest` count as zero.
    pub tolerance: f64,
    /// Rank of J1.
    pub rank_j1: usize,
    /// Rank of C_s.
    pub rank_cs: usize,
    /// Degree of mobility, 3 - rank C_s.
    pub mobility: usize,
    /// Degree of steerability, rank C_s (all wheels are steered).
    pub steerability: usize,
    /// Degree of maneuverability, mobility + steerability.
    pub maneuverability: usize,
    /// The unit twist `(vx, vy, omega)` the steering allows without slip (when mobility is 1).
    pub motion: Option<[f64; 3]>,
    /// The instantaneous centre of rotation (when mobility is 1).
    pub icr: Option<Icr>,
}

/// The J1 and C_s rows of one wheel at polar `(l, gamma)` with steering angle `beta`.
#[inline]
pub fn rows(l: f64, gamma: f64, beta: f64) -> ([f64; 3], [f64; 3]) {
    let (s, c) = (gamma + beta).sin_cos();
    let (sb, cb) = beta.sin_cos();
    ([s, -c, -l * cb], [c, s, l * sb])
}

/// Steering angles beta (rad) from wheel headings (rad).
pub fn betas_from_headings(base: &Base, headings: &[f64]) -> Vec<f64> {
    base.wheels
        .iter()
        .zip(headings)
        .map(|(w, &h)| beta_of(w.gamma, h))
        .collect()
}

/// Analyses the constraints for steering angles `beta` (one per wheel, rad); ranks use the
/// relative tolerance `tolerance` (e.g. 1e-9).
pub fn analyze(base: &Base, beta: &[f64], tolerance: f64) -> Analysis {
    let (j1, cs): (Vec<_>, Vec<_>) = base
        .wheels
        .iter()
        .zip(beta)
        .map(|(w, &b)| rows(w.l, w.gamma, b))
        .unzip();
    let (sv_j1, _) = svd3(&j1);
    let (sv_cs, null) = svd3(&cs);
    let rank = |sv: &[f64; 3]| sv.iter().filter(|&&s| s > tolerance * sv[0]).count();
    let rank_j1 = rank(&sv_j1);
    let rank_cs = rank(&sv_cs);
    let mobility = 3 - rank_cs;
    let (motion, icr) = if mobility == 1 {
        let scale = base.reach();
        let [vx, vy, w] = null;
        let icr = if w.abs() * scale * 1e9 <= vx.hypot(vy) {
            Icr::Infinity {
                direction: vy.atan2(vx),
            }
        } else {
            Icr::Point {
                x: -vy / w,
                y: vx / w,
            }
        };
        (Some(null), Some(icr))
    } else {
        (None, None)
    };
    Analysis {
        beta: beta.to_vec(),
        j1,
        cs,
        sv_j1,
        sv_cs,
        tolerance,
        rank_j1,
        rank_cs,
        mobility,
        steerability: rank_cs,
        maneuverability: mobility + rank_cs,
        motion,
        icr,
    }
}

/// Singular values (largest first, padded with zeros) of an n x 3 matrix, and the right
/// singular vector of the least one.
fn svd3(rows: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let n = rows.len().max(3);
    let m = DMatrix::from_fn(n, 3, |i, j| rows.get(i).map_or(0.0, |r| r[j]));
    let svd = m.svd(false, true);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let sv = order.map(|i| svd.singular_values[i]);
    let null = svd
        .v_t
        .map(|vt| {
            let k = order[2];
            let v = [vt[(k, 0)], vt[(k, 1)], vt[(k, 2)]];
            // a sign convention: positive omega, else positive vy, else positive vx
            let key = [v[2], v[1], v[0]]
                .into_iter()
                .find(|x| x.abs() > 1e-12)
                .unwrap_or(1.0);
            v.map(|x| x * key.signum())
        })
        .unwrap_or([0.0; 3]);
    (sv, null)
}

impl Analysis {
    /// A plain-language statement of what the base can do with these steering angles.
    pub fn verdict(&self) -> String {
        let degrees = format!(
            "degree of mobility {}, steerability {}, maneuverability {} + {} = {}",
            self.mobility,
            self.steerability,
            self.mobility,
            self.steerability,
            self.maneuverability
        );
        match (self.rank_cs, self.icr) {
            (3, _) => format!(
                "steering inconsistent: the wheel axles meet in no common ICR, so the base cannot move without slip (rank C_s = 3, {degrees}). This is the paper's '0 + 3': the immobile case, not extra manoeuvrability."
            ),
            (2, Some(Icr::Point { x, y })) => format!(
                "coordinated steering: every wheel axle passes through the ICR at ({x:.4}, {y:.4}) m in the base frame; the base can rotate about it without slip (rank C_s = 2, {degrees})."
            ),
            (2, Some(Icr::Infinity { direction })) => format!(
                "coordinated steering: all wheels parallel, the ICR is at infinity; the base can translate along {:.2} deg without slip (rank C_s = 2, {degrees}).",
                to_deg(direction)
            ),
            _ => format!(
                "under-constrained: rank C_s = {}, the wheels leave more than one twist free ({degrees}); the contact points are degenerate for a planar base.",
                self.rank_cs
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wheels::base::beta;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    fn square() -> Base {
        Base::planar(&[(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)], 0.1).unwrap()
    }

    fn analyze_headings(b: &Base, h: &[f64]) -> Analysis {
        analyze(b, &betas_from_headings(b, h), 1e-9)
    }

    #[test]
    fn straight_line_and_crab_translate() {
        let b = square();
        for h in [FRAC_PI_2, 0.0, 0.3] {
            let a = analyze_headings(&b, &[h; 4]);
            assert_eq!((a.rank_cs, a.mobility, a.steerability), (2, 1, 2));
            assert_eq!(a.maneuverability, 3);
            match a.icr {
                Some(Icr::Infinity { direction }) => {
                    assert!(
                        crate::units::wrap_pi(direction - h).abs() < 1e-12 || {
                            crate::units::wrap_pi(direction - h - PI).abs() < 1e-12
                        }
                    )
                }
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn spin_in_place_has_rank_two_with_a_tiny_third_singular_value() {
        let b = square();
        let h: Vec<f64> = b.wheels.iter().map(|w| w.gamma + FRAC_PI_2).collect();
        let a = analyze_headings(&b, &h);
        // |sum n n^T| = 2 I for the axles pointing at the centre: sqrt 2, sqrt 2
        assert!((a.sv_cs[0] - 2f64.sqrt()).abs() < 1e-12);
        assert!((a.sv_cs[1] - 2f64.sqrt()).abs() < 1e-12);
        assert!(a.sv_cs[2] < 1e-14, "{:?}", a.sv_cs);
        assert_eq!(a.rank_cs, 2);
        match a.icr {
            Some(Icr::Point { x, y }) => assert!(x.abs() < 1e-12 && y.abs() < 1e-12),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn turn_about_a_wheel() {
        let b = square();
        let (cx, cy) = (1.0, 1.0);
        // axles through wheel 1: headings perpendicular to the radius from it; wheel 1 any heading
        let h: Vec<f64> = b
            .wheels
            .iter()
            .map(|w| (w.y - cy).atan2(w.x - cx) + FRAC_PI_2)
            .map(|h| if h.is_nan() { 0.0 } else { h })
            .collect();
        let a = analyze_headings(&b, &h);
        assert_eq!(a.rank_cs, 2);
        match a.icr {
            Some(Icr::Point { x, y }) => {
                assert!((x - cx).abs() < 1e-9 && (y - cy).abs() < 1e-9, "{x} {y}")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn inconsistent_steering_is_rank_three_and_immobile() {
        let b = square();
        let a = analyze(&b, &[0.0, 0.4, -1.0, 2.0], 1e-9);
        assert_eq!((a.rank_cs, a.mobility, a.steerability), (3, 0, 3));
        assert!(a.icr.is_none());
        assert!(a.verdict().contains("inconsistent"));
        assert!(a.sv_cs[2] > 0.1 * a.sv_cs[0]);
        // beta 0 for every wheel: each rolls along its tangent (spin)
        let spin = analyze(&b, &[0.0; 4], 1e-9);
        assert_eq!(spin.rank_cs, 2);
        assert!(beta(FRAC_PI_4, FRAC_PI_4 - FRAC_PI_2).abs() < 1e-12);
    }
}
