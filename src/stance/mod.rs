//! Stance planning on a terrain cross-section: the configuration of the whole robot that
//! stands on a profile with the trunk level and every wheel on a pavement, its steering axis
//! normal to it (Eq. 5 with each pavement's own inclination), the legs' coupling (Eq. 4) and
//! every joint limit kept, best for a stated objective.
//!
//! The search runs over the independent proximal joint and the trunk's lateral position and
//! height: for each, every leg's slide is solved in closed form ([`crate::ik::closed_form`]) so
//! that its wheel lands on a pavement, and the candidate is scored or rejected with its
//! reason. A coarse grid is refined around the best candidate of each set of pavements the
//! wheels stand on until the steps are below 1e-10 of the ranges; the best of those wins.

pub mod profile;

use crate::error::{Error, Result};
use crate::fk::{self, Frame};
use crate::ik::{LegSolver, Method};
use crate::model::Model;
use nalgebra::{Vector2, Vector3};
use profile::Profile;
use rayon::prelude::*;
use std::f64::consts::FRAC_PI_2;

/// What the best stance maximises (every candidate first meets the constraints).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// The trunk's clearance to the profile.
    Clearance,
    /// The smallest distance of a wheel from the end of its pavement.
    Margin,
    /// The height margin: the trunk as low as it may be.
    Low,
}

impl Objective {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Clearance => "clearance",
            Objective::Margin => "margin",
            Objective::Low => "low",
        }
    }

    /// What it means, in words.
    pub fn statement(self) -> &'static str {
        match self {
            Objective::Clearance => "the most clearance between the trunk and the profile",
            Objective::Margin => {
                "the wheels farthest from the ends of their pavements (the largest smallest width margin)"
            }
            Objective::Low => "the lowest trunk",
        }
    }
}

/// The constraints every stance meets, besides the joint limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// What is maximised.
    pub objective: Objective,
    /// Least clearance between the trunk and the profile (m).
    pub min_clearance: f64,
    /// Least distance of each wheel from the ends of its pavement (m).
    pub min_margin: f64,
}

/// One leg of a stance.
#[derive(Debug, Clone, PartialEq)]
pub struct LegStance {
    /// The leg's joint values (SI).
    pub q: Vec<f64>,
    /// The wheel's contact point in the profile frame (m).
    pub contact: Vector2<f64>,
    /// Index of the profile segment it stands on.
    pub segment: usize,
    /// Inclination of that pavement (rad, positive rising to the right).
    pub slope: f64,
    /// Distance of the contact from the nearer end of its pavement (m).
    pub margin: f64,
}

/// The planned stance.
#[derive(Debug, Clone, PartialEq)]
pub struct Stance {
    /// Every joint of the model (global order, SI): a joint-table row.
    pub q: Vec<f64>,
    /// Per leg.
    pub legs: Vec<LegStance>,
    /// The trunk origin in the profile frame (m).
    pub trunk: Vector2<f64>,
    /// Least distance between the trunk (a segment as wide as its breadth at its origin's
    /// height) and the profile (m).
    pub clearance: f64,
    /// Ceiling minus trunk height (m), when the profile has a ceiling.
    pub height_margin: Option<f64>,
    /// The smallest of the wheels' margins (m).
    pub width_margin: f64,
    /// The objective's value (m).
    pub score: f64,
}

/// Why candidates were rejected, with how many.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rejections {
    /// Candidates searched.
    pub searched: u64,
    /// Per reason: count.
    pub counts: [u64; REASONS.len()],
}

/// The reasons a candidate is rejected, in the order they are checked.
pub const REASONS: [(&str, &str); 7] = [
    (
        "slide",
        "a wheel reaches no pavement within its slide's stroke",
    ),
    (
        "distal_limit",
        "a wheel reaches a pavement only with its distal joint outside its limits (the steering axis normal to the pavement)",
    ),
    ("leg_crosses_profile", "a leg passes through the profile"),
    (
        "trunk",
        "the trunk is in the ground or closer to it than the least clearance",
    ),
    ("ceiling", "the trunk is above the ceiling"),
    (
        "margin",
        "a wheel is closer to the end of its pavement than the least margin",
    ),
    ("coupling", "a leg's proximal joint is outside its limits"),
];

/// The closest miss when nothing fits.
#[derive(Debug, Clone, PartialEq)]
pub struct Miss {
    /// How far from feasible (m): the largest shortfall of a leg or the trunk.
    pub distance: f64,
    /// What falls short, in words.
    pub what: String,
}

/// Legs ready for planning: each leg's closed form and its coupling to the independent joint.
pub struct Planner<'a> {
    model: &'a Model,
    legs: Vec<PlannedLeg<'a>>,
    /// The independent proximal joint (global index) and its limits.
    driver: usize,
    range: (f64, f64),
    half_breadth: f64,
    /// +1 if a steering axis points up at phi = 0, -1 if down.
    axis_sign: f64,
}

struct PlannedLeg<'a> {
    solver: LegSolver<'a>,
    offset: usize,
}

/// A candidate's evaluation.
#[derive(Debug, Clone)]
enum Outcome {
    Fits(Box<Stance>),
    Rejected { reason: usize, miss: Miss },
}

impl<'a> Planner<'a> {
    /// Planning for a model whose legs are RPRR chains turning about the trunk's y axis (their
    /// plane the frontal plane) with their proximal joints coupled to one independent joint.
    pub fn new(model: &'a Model) -> Result<Self> {
        let mut legs = Vec::new();
        let mut drivers = Vec::new();
        let mut axis_sign = 0.0;
        for (l, leg) in model.legs.iter().enumerate() {
            let solver = LegSolver::new(model, l, 0.0, Method::ClosedForm)?;
            let rprr = solver.rprr().expect("closed form checked");
            if rprr.axis().y.abs() < 1.0 - 1e-9 {
                let a = rprr.axis();
                return Err(Error::geometry(format!(
                    "leg '{}' turns about ({:.4}, {:.4}, {:.4}), not the trunk's y axis: stance planning needs legs moving in the trunk's frontal plane",
                    leg.name, a.x, a.y, a.z
                )));
            }
            let slide = &leg.joints[1];
            if !(slide.min.is_finite() && slide.max.is_finite()) {
                return Err(Error::geometry(format!(
                    "leg '{}': '{}' needs finite limits to search between",
                    leg.name, slide.name
                )));
            }
            let s0 = rprr.steering(0.0);
            axis_sign = if s0.z >= 0.0 { 1.0 } else { -1.0 };
            let offset = model.leg_offset(l);
            drivers.extend(model.independent_inputs([offset]));
            legs.push(PlannedLeg { solver, offset });
        }
        drivers.sort_unstable();
        drivers.dedup();
        let [driver] = drivers[..] else {
            return Err(Error::geometry(format!(
                "stance planning needs the legs' proximal joints driven by one joint (Eq. 4); this model's depend on {}",
                drivers
                    .iter()
                    .map(|&j| model.joint_names()[j].clone())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        };
        let d = model.joint(driver);
        if !(d.min.is_finite() && d.max.is_finite()) {
            return Err(Error::geometry(format!(
                "'{}' needs finite limits to search between",
                model.joint_names()[driver]
            )));
        }
        let half_breadth = match model.trunk {
            Some(t) => 0.5 * t.breadth,
            None => legs
                .iter()
                .map(|l| l.solver.leg().base().translation.x.abs())
                .fold(0.0, f64::max),
        };
        Ok(Planner {
            model,
            legs,
            driver,
            range: (d.min, d.max),
            half_breadth,
            axis_sign,
        })
    }

    /// Half the trunk's breadth (m): the trunk is drawn and cleared as a segment this wide
    /// either side of its origin.
    pub fn half_breadth(&self) -> f64 {
        self.half_breadth
    }

    /// The best stance on `profile`, with the rejection counts of the coarse search; when
    /// nothing fits, the closest miss.
    pub fn plan(
        &self,
        profile: &Profile,
        options: &Options,
    ) -> std::result::Result<(Stance, Rejections), (Miss, Rejections)> {
        let (xmin, xmax, zmin, zmax) = profile.bounds();
        // no wheel is farther below the trunk origin than this: the trunk is never higher
        let reach = self
            .legs
            .iter()
            .map(|l| {
                let slide = &l.solver.leg().joints[1];
                l.solver
                    .rprr()
                    .expect("closed form checked")
                    .farthest(slide.min, slide.max)
            })
            .fold(0.0, f64::max);
        let lo = [self.range.0, xmin, zmin];
        let hi = [self.range.1, xmax, zmax + reach];
        const COARSE: usize = 25;
        let grid = |lo: &[f64; 3], hi: &[f64; 3], n: usize| -> Vec<[f64; 3]> {
            let at = |k: usize, i: usize| lo[k] + (hi[k] - lo[k]) * i as f64 / (n - 1) as f64;
            (0..n * n * n)
                .map(|i| [at(0, i / (n * n)), at(1, (i / n) % n), at(2, i % n)])
                .collect()
        };
        let coarse = grid(&lo, &hi, COARSE);
        let outcomes: Vec<Outcome> = coarse
            .par_iter()
            .map(|c| self.evaluate(profile, options, c))
            .collect();
        let mut rejections = Rejections {
            searched: outcomes.len() as u64,
            ..Default::default()
        };
        // the best of each set of pavements the wheels stand on: each its own basin
        let mut best: Vec<(Vec<usize>, Stance, [f64; 3])> = Vec::new();
        let mut closest: Option<(Miss, [f64; 3])> = None;
        for (c, o) in coarse.iter().zip(outcomes) {
            match o {
                Outcome::Fits(s) => {
                    let on: Vec<usize> = s.legs.iter().map(|l| l.segment).collect();
                    match best.iter_mut().find(|b| b.0 == on) {
                        Some(b) if s.score > b.1.score => (b.1, b.2) = (*s, *c),
                        Some(_) => {}
                        None => best.push((on, *s, *c)),
                    }
                }
                Outcome::Rejected { reason, miss } => {
                    rejections.counts[reason] += 1;
                    if closest
                        .as_ref()
                        .is_none_or(|m| miss.distance < m.0.distance)
                    {
                        closest = Some((miss, *c));
                    }
                }
            }
        }
        let step: [f64; 3] = std::array::from_fn(|k| (hi[k] - lo[k]) / (COARSE - 1) as f64);
        let refined = best
            .into_iter()
            .map(|(_, s, at)| {
                self.refine(at, step, s, |c| match self.evaluate(profile, options, c) {
                    Outcome::Fits(s) => Some((s.score, *s)),
                    Outcome::Rejected { .. } => None,
                })
            })
            .max_by(|a, b| a.score.total_cmp(&b.score));
        match (refined, closest) {
            (Some(s), _) => Ok((s, rejections)),
            (None, Some((m, at))) => {
                let m = self.refine(at, step, m, |c| match self.evaluate(profile, options, c) {
                    Outcome::Rejected { miss, .. } => Some((-miss.distance, miss)),
                    Outcome::Fits(_) => None,
                });
                Err((m, rejections))
            }
            (None, None) => unreachable!("the coarse grid is not empty"),
        }
    }

    /// Refines the best of a coarse grid (at `at`, grid steps `step`): a finer grid one step
    /// either side of the best so far, until the steps are below 1e-10 of the coarse grid's span.
    /// `eval` scores a candidate (higher is better) or drops it.
    fn refine<T: Send>(
        &self,
        mut at: [f64; 3],
        mut step: [f64; 3],
        mut best: T,
        eval: impl Fn(&[f64; 3]) -> Option<(f64, T)> + Sync,
    ) -> T {
        const FINE: usize = 9;
        let span = step.map(|s| s * 24.0);
        let mut score = eval(&at).map_or(f64::NEG_INFINITY, |e| e.0);
        while (0..3).any(|k| step[k] > 1e-10 * span[k]) {
            let lo: [f64; 3] = std::array::from_fn(|k| at[k] - step[k]);
            let found = (0..FINE * FINE * FINE)
                .into_par_iter()
                .filter_map(|i| {
                    let idx = [i / (FINE * FINE), (i / FINE) % FINE, i % FINE];
                    let c: [f64; 3] = std::array::from_fn(|k| {
                        lo[k] + 2.0 * step[k] * idx[k] as f64 / (FINE - 1) as f64
                    });
                    eval(&c).map(|(s, t)| (s, c, t))
                })
                .max_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((s, c, t)) = found {
                if s >= score {
                    (score, at, best) = (s, c, t);
                }
            }
            step = step.map(|s| s * 2.0 / (FINE - 1) as f64);
        }
        best
    }

    /// Scores or rejects one candidate: independent proximal joint `c[0]`, trunk origin at
    /// `(c[1], c[2])` in the profile frame.
    fn evaluate(&self, profile: &Profile, options: &Options, c: &[f64; 3]) -> Outcome {
        let model = self.model;
        let mut q = vec![0.0; model.joint_count()];
        q[self.driver] = c[0];
        model.apply_constraints(&mut q, 0.0);
        let trunk = Vector2::new(c[1], c[2]);
        let mut legs = Vec::with_capacity(self.legs.len());
        // the legs that fall short: the first one's reason, the worst one's shortfall
        let mut short: Option<(usize, Miss)> = None;
        for pl in &self.legs {
            let leg = pl.solver.leg();
            let q1 = q[pl.offset];
            let landing = if leg.joints[0].within_limits(q1) {
                self.land(pl, profile, trunk, q1)
            } else {
                Err((
                    6,
                    f64::INFINITY,
                    "its proximal joint is outside its limits".into(),
                ))
            };
            match landing {
                Ok(s) => legs.push(s),
                Err((reason, distance, what)) => {
                    let what = format!("{}: {what}", leg.name);
                    match &mut short {
                        None => short = Some((reason, Miss { distance, what })),
                        Some((_, m)) if distance > m.distance => *m = Miss { distance, what },
                        Some(_) => {}
                    }
                }
            }
        }
        if let Some((reason, miss)) = short {
            return Outcome::Rejected { reason, miss };
        }
        // the trunk: a level segment at the origin's height, breadth wide
        let (left, right) = (
            trunk - Vector2::new(self.half_breadth, 0.0),
            trunk + Vector2::new(self.half_breadth, 0.0),
        );
        let below = trunk.y - profile.highest_over(left.x, right.x);
        let clearance = if below > 0.0 {
            profile.distance_to_segment(&left, &right)
        } else {
            below
        };
        if clearance < options.min_clearance || clearance <= 0.0 {
            return rejected(
                3,
                options.min_clearance.max(0.0) - clearance,
                format!("the trunk's clearance {clearance:.4} m"),
            );
        }
        let height_margin = profile.ceiling.map(|top| top - trunk.y);
        if let Some(h) = height_margin {
            if h < 0.0 {
                return rejected(4, -h, format!("the trunk {:.4} m above the ceiling", -h));
            }
        }
        let width_margin = legs.iter().map(|l| l.margin).fold(f64::INFINITY, f64::min);
        if width_margin < options.min_margin {
            return rejected(
                5,
                options.min_margin - width_margin,
                format!("a wheel {width_margin:.4} m from the end of its pavement"),
            );
        }
        for (pl, ls) in self.legs.iter().zip(&legs) {
            q[pl.offset..pl.offset + ls.q.len()].copy_from_slice(&ls.q);
        }
        // ties broken by the other figure, a thousandth as heavy
        let score = match options.objective {
            Objective::Clearance => clearance + 1e-3 * width_margin,
            Objective::Margin => width_margin + 1e-3 * clearance,
            Objective::Low => -trunk.y + 1e-3 * width_margin,
        };
        Outcome::Fits(Box::new(Stance {
            q,
            legs,
            trunk,
            clearance,
            height_margin,
            width_margin,
            score,
        }))
    }

    /// Where leg `pl` lands with proximal joint `q1`, the trunk origin at `trunk`: the first
    /// pavement its slide reaches with the steering axis normal to it, or why none.
    fn land(
        &self,
        pl: &PlannedLeg<'_>,
        profile: &Profile,
        trunk: Vector2<f64>,
        q1: f64,
    ) -> std::result::Result<LegStance, (usize, f64, String)> {
        let leg = pl.solver.leg();
        let rprr = pl.solver.rprr().expect("closed form checked");
        let (slide, distal) = (&leg.joints[1], &leg.joints[2]);
        let flat = |v: Vector3<f64>| Vector2::new(v.x, v.z);
        let mut best: Option<LegStance> = None;
        // the shortfall nearest a landing: (reason, metres, what)
        let mut near: Option<(usize, f64, String)> = None;
        let mut keep = |reason: usize, miss: f64, what: String| {
            if near.as_ref().is_none_or(|n| miss < n.1) {
                near = Some((reason, miss, what));
            }
        };
        for (i, a, b) in profile.segments() {
            if !profile.pavement[i] {
                continue;
            }
            let d = b - a;
            let len = d.norm();
            let up = Vector2::new(-d.y, d.x) / len;
            let axis = Vector3::new(up.x, 0.0, up.y) * self.axis_sign;
            let Some((phi, _)) = rprr.phi_for_axis(&axis) else {
                continue;
            };
            // the contact along the slide: p(q2) = p0 + q2 v (trunk frame)
            let p0 = rprr.pose(&[q1, 0.0, phi - q1, 0.0]).0;
            let v = rprr.pose(&[q1, 1.0, phi - q1, 0.0]).0 - p0;
            let (p0, v) = (flat(p0) + trunk, flat(v));
            let denom = v.x * d.y - v.y * d.x;
            if denom.abs() < 1e-12 {
                continue;
            }
            let w = a - p0;
            let q2 = (w.x * d.y - w.y * d.x) / denom;
            let t = (w.x * v.y - w.y * v.x) / denom;
            let outside_segment = (-t).max(t - 1.0).max(0.0) * len;
            let beyond_stroke = (slide.min - q2).max(q2 - slide.max).max(0.0);
            if outside_segment > 0.0 || beyond_stroke > 0.0 {
                let miss = outside_segment + beyond_stroke;
                keep(
                    0,
                    miss,
                    format!("{miss:.4} m short of a pavement within its stroke"),
                );
                continue;
            }
            let Some(q3) = crate::ik::turn_into(distal, phi - q1, 0.0) else {
                let over = (distal.min - (phi - q1)).max(phi - q1 - distal.max).abs();
                keep(
                    1,
                    over * pl.solver.scale(),
                    format!(
                        "its distal joint {:.2} deg outside its limits",
                        over.to_degrees()
                    ),
                );
                continue;
            };
            let contact = a + d * t;
            let knee = flat(rprr.knee(q1, q2)) + trunk;
            let hip = flat(leg.base().translation.vector) + trunk;
            if profile.crossed_before(&hip, &knee, 0.0)
                || profile.crossed_before(&knee, &contact, 1e-9)
            {
                // no distance measures this: it is never the closest miss
                keep(2, f64::INFINITY, "passes through the profile".into());
                continue;
            }
            let stance = LegStance {
                q: vec![q1, q2, q3, 0.0],
                contact,
                segment: i,
                slope: d.y.atan2(d.x),
                margin: len * t.min(1.0 - t),
            };
            if best.as_ref().is_none_or(|s| stance.q[1] < s.q[1]) {
                best = Some(stance);
            }
        }
        let mut s =
            best.ok_or_else(|| near.unwrap_or((0, f64::INFINITY, "reaches no pavement".into())))?;
        // steer to roll along the drain (the trunk's y axis)
        let phi = s.q[0] + s.q[2];
        if let Some(q4) = rprr.roll(phi).steering(FRAC_PI_2) {
            if let Some(q4) = crate::ik::turn_into(&leg.joints[3], q4, 0.0) {
                s.q[3] = q4;
            }
        }
        Ok(s)
    }

    /// The largest distance of a planned wheel from the profile, and of its steering axis from
    /// the pavement's normal (rad), by the model's forward kinematics.
    pub fn check(&self, profile: &Profile, stance: &Stance) -> (f64, f64) {
        let mut worst = (0.0f64, 0.0f64);
        for (pl, ls) in self.legs.iter().zip(&stance.legs) {
            let leg = pl.solver.leg();
            let t = fk::tool_pose(leg, &ls.q, Frame::Trunk);
            let p = Vector2::new(t.translation.x, t.translation.z) + stance.trunk;
            worst.0 = worst.0.max(profile.distance_to_point(&p));
            let axis = t.rotation * pl.solver.rprr().expect("closed form").steering_axis();
            let normal = Vector3::new(-ls.slope.sin(), 0.0, ls.slope.cos()) * self.axis_sign;
            worst.1 = worst.1.max(axis.angle(&normal));
        }
        worst
    }
}

fn rejected(reason: usize, distance: f64, what: String) -> Outcome {
    Outcome::Rejected {
        reason,
        miss: Miss { distance, what },
    }
}

/// A rest-to-rest quintic (Eq. 17) of every joint from one configuration to another.
#[derive(Debug, Clone, PartialEq)]
pub struct Reconfiguration {
    /// Sample times (s) and the joint values there (global order, SI).
    pub samples: Vec<(f64, Vec<f64>)>,
    /// The first sample with a joint outside its limits: time and joint.
    pub violation: Option<(f64, usize)>,
}

/// The reconfiguration from `from` to `to` in `duration` s sampled at `rate` Hz, checked
/// against the joint limits at every sample.
pub fn reconfigure(
    model: &Model,
    from: &[f64],
    to: &[f64],
    duration: f64,
    rate: f64,
) -> Result<Reconfiguration> {
    let segments = from
        .iter()
        .zip(to)
        .map(|(&a, &b)| crate::trajectory::Quintic::rest_to_rest(a, b, duration))
        .collect::<Result<Vec<_>>>()?;
    let n = crate::trajectory::sample_count(0.0, duration, rate);
    let mut samples = Vec::with_capacity(n as usize + 1);
    let mut violation = None;
    for k in 0..=n {
        let t = if k == n { duration } else { k as f64 / rate };
        let q: Vec<f64> = segments.iter().map(|s| s.eval(t).q).collect();
        if violation.is_none() {
            violation = model.limit_violation(&q, 0..q.len()).map(|j| (t, j));
        }
        samples.push((t, q));
    }
    Ok(Reconfiguration { samples, violation })
}
