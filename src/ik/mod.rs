//! Inverse kinematics of a leg: the joint values that put its wheel contact at a point, with
//! optionally a steering heading or a full orientation.
//!
//! Every leg is solved on its own, in the trunk frame; the model's constraints between the
//! joints of one leg (the ground constraint of Eq. 5, `theta3 = -theta1 +/- psi`) hold in the
//! answer, constraints between legs (Eq. 4) are not imposed (see [`crate::stance`]). Where the
//! leg is the Tarantula RPRR chain ([`closed_form::Rprr`]) the answer is in closed form; any
//! other chain, or a problem the closed form does not cover, goes to the numerical solver
//! ([`numeric`]). Among several answers within the joint limits the one nearest a reference
//! (the previous row of a trajectory, or a seed) is taken. A target that cannot be reached gets
//! a [`Status`] and the distance that remains, with the nearest joint values within the limits.

pub mod closed_form;
pub mod numeric;
pub mod stream;
pub mod table;

use crate::dh::JointKind;
use crate::error::{Error, Result};
use crate::fk::{self, Frame};
use crate::model::{Leg, Model};
use closed_form::{Roll, Rprr};
use nalgebra::Vector3;
pub use numeric::{Bounds, Dependent, Descent, Goal, Miss};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

/// Where the wheel contact must be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Contact position in the trunk frame (m).
    pub position: Vector3<f64>,
    /// Heading or orientation, if given.
    pub goal: Goal,
}

/// Whether a target was reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Reached within the tolerance, every joint within its limits.
    Ok,
    /// Within the leg's reach (its slides' strokes) but only with a revolute joint outside its
    /// limits.
    Limit,
    /// Out of the leg's reach, whatever the revolute joints' limits.
    Unreachable,
}

impl Status {
    /// `ok`, `limit` or `unreachable`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Limit => "limit",
            Status::Unreachable => "unreachable",
        }
    }
}

/// The outcome of one solve (the joint values are written to the caller's slice).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// Reached or why not.
    pub status: Status,
    /// What remains between the answer and the target.
    pub miss: Miss,
    /// Reached, but not from the reference (the previous row's answer): the numerical
    /// solver found no answer on the reference's branch and took one from another start.
    pub branch: bool,
}

impl Solution {
    /// The status as the `ik` table writes it: [`Status::name`], or `branch` for an answer
    /// on another branch than the reference's.
    pub fn status_name(&self) -> &'static str {
        if self.branch && self.status == Status::Ok {
            "branch"
        } else {
            self.status.name()
        }
    }
}

/// Which solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The closed form where the leg has one, else the numerical solver.
    Auto,
    /// The closed form only (an error for a leg without one).
    ClosedForm,
    /// The numerical solver for every leg.
    Numeric,
}

/// A leg ready to be solved for many targets (immutable, shareable across threads).
#[derive(Debug, Clone)]
pub struct LegSolver<'a> {
    leg: &'a Leg,
    closed: Option<Rprr>,
    /// `q1 + q3` fixed by the leg's ground constraint, if it has one, with what depends on
    /// it alone.
    phi: Option<Fixed>,
    free: Vec<usize>,
    dependent: Vec<Dependent>,
    bounds: Vec<(f64, f64)>,
    /// Every joint, and its limits: what a full orientation is solved over.
    all: Vec<usize>,
    all_bounds: Vec<(f64, f64)>,
    scale: f64,
    tolerance: f64,
}

/// What a fixed `phi = q1 + q3` decides in the closed form.
#[derive(Debug, Clone, Copy)]
struct Fixed {
    phi: f64,
    distal: nalgebra::Vector2<f64>,
    roll: Roll,
}

impl Fixed {
    fn new(rprr: &Rprr, phi: f64) -> Self {
        Fixed {
            phi,
            distal: rprr.distal(phi),
            roll: rprr.roll(phi),
        }
    }
}

/// Starts of the numerical solver when the reference fails: spread over the limits by a
/// Kronecker sequence, then drawn at random within them (seeded: the same every solve).
const SPREAD_STARTS: usize = 12;
const RANDOM_STARTS: usize = 200;
const RANDOM_SEED: u64 = 0x7a72_616e_7475_6c61;
/// Iterations from each start (`ik_LM` gives a search 30: a start that has not converged by
/// then seldom does; one that stalls is given up sooner), and for refining the nearest miss
/// when no start reaches the target (to the end).
const START_ITERATIONS: usize = 30;
const POLISH_ITERATIONS: usize = 500;
/// Orientation tolerance (rad).
const ANGLE_TOLERANCE: f64 = 1e-9;

impl<'a> LegSolver<'a> {
    /// The solver of leg `leg` of `model`, with the leg's own constraints for pavement
    /// inclination `psi` (rad).
    pub fn new(model: &'a Model, leg: usize, psi: f64, method: Method) -> Result<Self> {
        let l = &model.legs[leg];
        let offset = model.leg_offset(leg);
        let n = l.joints.len();
        if n > numeric::MAX_JOINTS {
            return Err(Error::geometry(format!(
                "leg '{}' has {n} joints; inverse kinematics handles up to {}",
                l.name,
                numeric::MAX_JOINTS
            )));
        }
        let local = |j: usize| (offset..offset + n).contains(&j).then(|| j - offset);
        let mut dependent: Vec<Dependent> = model
            .constraints
            .iter()
            .filter_map(|c| {
                let joint = local(c.joint)?;
                let terms = c
                    .terms
                    .iter()
                    .map(|&(k, g)| local(k).map(|k| (k, g)))
                    .collect::<Option<Vec<_>>>()?;
                Some(Dependent {
                    joint,
                    terms,
                    constant: c.psi_gain * psi + c.offset,
                })
            })
            .collect();
        // express every dependent joint in free joints (the model has no cycles)
        for _ in 0..n {
            let snapshot = dependent.clone();
            for d in &mut dependent {
                let mut terms = Vec::new();
                for &(k, g) in &d.terms {
                    match snapshot.iter().find(|s| s.joint == k) {
                        Some(s) => {
                            terms.extend(s.terms.iter().map(|&(m, h)| (m, g * h)));
                            d.constant += g * s.constant;
                        }
                        None => terms.push((k, g)),
                    }
                }
                d.terms = terms;
            }
        }
        let free: Vec<usize> = (0..n)
            .filter(|i| !dependent.iter().any(|d| d.joint == *i))
            .collect();
        if free.len() > numeric::MAX_FREE {
            return Err(Error::geometry(format!(
                "leg '{}' has {} free joints; inverse kinematics handles up to {}",
                l.name,
                free.len(),
                numeric::MAX_FREE
            )));
        }
        let bounds = free
            .iter()
            .map(|&i| (l.joints[i].min, l.joints[i].max))
            .collect();
        let closed = match method {
            Method::Numeric => None,
            _ => Rprr::detect(l),
        };
        // the closed form keeps q1 + q3 as the only relation inside the leg
        let phi = match dependent.as_slice() {
            [] => Some(None),
            [d] if matches!((d.joint, d.terms.as_slice()), (2, [(0, g)]) | (0, [(2, g)]) if *g == -1.0) => {
                Some(Some(d.constant))
            }
            _ => None,
        };
        let (closed, phi) = match (closed, phi) {
            (Some(c), Some(phi)) => {
                let turned = phi.map(|phi| Fixed::new(&c, phi));
                (Some(c), turned)
            }
            _ => (None, None),
        };
        if method == Method::ClosedForm && closed.is_none() {
            return Err(Error::geometry(format!(
                "leg '{}' is not an RPRR chain with parallel first and third axes, a slide normal to them and the contact on the steering axis (or its constraints relate other joints than theta3 = -theta1 + c): it has no closed form, use the numerical solver",
                l.name
            )));
        }
        let scale = reach(l);
        Ok(LegSolver {
            leg: l,
            closed,
            phi,
            free,
            dependent,
            bounds,
            all: (0..n).collect(),
            all_bounds: l.joints.iter().map(|j| (j.min, j.max)).collect(),
            scale,
            tolerance: 1e-9 * scale.max(1.0),
        })
    }

    /// Whether the closed form solves this leg.
    pub fn has_closed_form(&self) -> bool {
        self.closed.is_some()
    }

    /// The leg.
    pub fn leg(&self) -> &Leg {
        self.leg
    }

    /// The RPRR geometry, when the leg has it.
    pub fn rprr(&self) -> Option<&Rprr> {
        self.closed.as_ref()
    }

    /// Distance (m) within which a target counts as reached: 1e-9 of the leg's reach (at least 1e-9 m).
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The leg's reach: the farthest contact from its base over spread joint values (m).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Joint values to start from when nothing else is known: each joint's 0 moved into its
    /// limits, the leg's constraints applied.
    pub fn default_seed(&self) -> Vec<f64> {
        let mut q: Vec<f64> = self
            .leg
            .joints
            .iter()
            .map(|j| 0f64.clamp(j.min, j.max))
            .collect();
        self.problem(&Target {
            position: Vector3::zeros(),
            goal: Goal::Position,
        })
        .complete(&mut q);
        q
    }

    /// The numerical problem: over the free joints with the leg's constraints, or, for a full
    /// orientation (which sets `q1 + q3` itself), over every joint.
    fn problem(&self, target: &Target) -> numeric::Problem<'_> {
        let (free, dependent, bounds): (&[usize], &[Dependent], &[(f64, f64)]) = match target.goal {
            Goal::Rotation(_) => (&self.all, &[], &self.all_bounds),
            _ => (&self.free, &self.dependent, &self.bounds),
        };
        numeric::Problem {
            leg: self.leg,
            free,
            dependent,
            bounds,
            position: target.position,
            goal: target.goal,
            scale: self.scale,
        }
    }

    fn reached(&self, m: &Miss) -> bool {
        m.distance <= self.tolerance && m.angle <= ANGLE_TOLERANCE
    }

    /// Solves for `target`, nearest to `reference` (the leg's joint values, SI); writes the
    /// answer, always within the joint limits, to `q`.
    pub fn solve(&self, target: &Target, reference: &[f64], q: &mut [f64]) -> Solution {
        if let Some(rprr) = &self.closed {
            if let Some(s) = self.closed_form(rprr, target, reference, q) {
                return s;
            }
        }
        self.numeric(target, reference, q)
    }

    /// The closed form's branches `[q1, q2, q3]` (slide within its limits) and its `q4`,
    /// before the revolute limits; `None` when it cannot decide.
    fn branches(
        &self,
        rprr: &Rprr,
        target: &Target,
        reference: &[f64],
    ) -> Option<(closed_form::Branches, f64)> {
        let fixed = match (target.goal, self.phi) {
            (Goal::Rotation(r), _) => {
                let (phi, miss) = rprr.phi_for_axis(&(r * rprr.steering_axis()))?;
                if miss > ANGLE_TOLERANCE {
                    return None;
                }
                Fixed::new(rprr, phi)
            }
            (_, Some(fixed)) => fixed,
            (_, None) => Fixed::new(rprr, reference[0] + reference[2]),
        };
        let Fixed { phi, distal, roll } = fixed;
        let slide = &self.leg.joints[1];
        let (branches, off_plane) =
            rprr.position(&target.position, phi, &distal, |q2| slide.within_limits(q2));
        if off_plane > self.tolerance || branches.count == 0 {
            return None;
        }
        let q4 = match target.goal {
            Goal::Position => reference[3],
            Goal::Heading(h) => roll.steering(h)?,
            Goal::Rotation(r) => {
                let (q4, left) = rprr.steering_for_rotation(phi, r.to_rotation_matrix().matrix());
                if left > ANGLE_TOLERANCE {
                    return None;
                }
                q4
            }
        };
        Some((branches, q4))
    }

    /// The closed form; `None` when it cannot decide (the numerical solver takes over).
    fn closed_form(
        &self,
        rprr: &Rprr,
        target: &Target,
        reference: &[f64],
        q: &mut [f64],
    ) -> Option<Solution> {
        let (branches, q4) = self.branches(rprr, target, reference)?;
        let joints = &self.leg.joints;
        let mut best: Option<([f64; 4], f64)> = None;
        for b in &branches.q[..branches.count] {
            let c = [
                turn_into(&joints[0], b[0], reference[0]),
                Some(b[1].clamp(joints[1].min, joints[1].max)),
                turn_into(&joints[2], b[2], reference[2]),
                turn_into(&joints[3], q4, reference[3]),
            ];
            let [Some(q1), Some(q2), Some(q3), Some(q4)] = c else {
                continue;
            };
            let cand = [q1, q2, q3, q4];
            // the distance decides only between two branches
            let d = if branches.count > 1 {
                self.distance(&cand, reference)
            } else {
                0.0
            };
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((cand, d));
            }
        }
        let (cand, _) = best?;
        q.copy_from_slice(&cand);
        Some(Solution {
            status: Status::Ok,
            miss: Miss {
                distance: 0.0,
                angle: 0.0,
            },
            branch: false,
        })
    }

    /// Every answer of the closed form within the joint limits (each branch, each whole turn
    /// of each revolute joint that stays within its limits; one turn, the nearest the
    /// reference, for a joint without limits), nearest the reference first, into `out`.
    /// `None` for a leg without closed form.
    pub fn solutions(
        &self,
        target: &Target,
        reference: &[f64],
        out: &mut Vec<[f64; 4]>,
    ) -> Option<()> {
        let rprr = self.closed.as_ref()?;
        out.clear();
        let Some((branches, q4)) = self.branches(rprr, target, reference) else {
            return Some(());
        };
        let j = &self.leg.joints;
        for b in &branches.q[..branches.count] {
            let q2 = b[1].clamp(j[1].min, j[1].max);
            for q1 in turns(&j[0], b[0], reference[0]) {
                for q3 in turns(&j[2], b[2], reference[2]) {
                    for q4 in turns(&j[3], q4, reference[3]) {
                        out.push([q1, q2, q3, q4]);
                    }
                }
            }
        }
        out.sort_by(|a, b| {
            self.distance(a, reference)
                .total_cmp(&self.distance(b, reference))
        });
        Some(())
    }

    /// The numerical solver from the reference, then from further starts (spread over the
    /// limits, then random within them): from each, first with the revolute joints free (the
    /// answer then moved by whole turns into the limits, as `ikine_LM` rejects answers outside
    /// them), then with every step held within the limits (preferred to an answer a turn
    /// away; the first solve stands for it when it tried only points strictly within them). Every answer's revolute joints take the turn nearest the reference. `unreachable` or `limit` only when no start
    /// reaches the target within the limits; the nearest miss found is then written.
    fn numeric(&self, target: &Target, reference: &[f64], q: &mut [f64]) -> Solution {
        let problem = self.problem(target);
        let n = q.len();
        let goal = 0.1 * self.tolerance;
        let mut best = [0.0; numeric::MAX_JOINTS];
        best[..n].copy_from_slice(q);
        let mut best_miss: Option<Miss> = None;
        let mut start = [0.0; numeric::MAX_JOINTS];
        let start = &mut start[..n];
        let mut turned_answer = [0.0; numeric::MAX_JOINTS];
        let mut solved = [0.0; numeric::MAX_JOINTS];
        let mut rng: Option<ChaCha8Rng> = None;
        let mut reachable = false;
        for restart in 0..=SPREAD_STARTS + RANDOM_STARTS {
            match restart {
                0 => start.copy_from_slice(reference),
                k if k <= SPREAD_STARTS => spread(&problem, k, reference, self.scale, start),
                _ => {
                    let rng = rng.get_or_insert_with(|| ChaCha8Rng::seed_from_u64(RANDOM_SEED));
                    random(&problem, rng, reference, self.scale, start);
                }
            }
            let found = |m: Miss, far: bool| Solution {
                status: Status::Ok,
                miss: m,
                branch: restart > 0 || far,
            };
            q.copy_from_slice(start);
            let slides = problem.solve(q, Bounds::Slides, goal, (START_ITERATIONS, true));
            // a solve that tried only points strictly within the limits is the one held
            // within them: its answer, before any turn, stands for both
            solved[..n].copy_from_slice(q);
            let m = slides.miss;
            let mut turned = false;
            if self.reached(&m) {
                reachable = true;
                match self.wrap(&problem, q, reference) {
                    Wrapped::Near => return found(problem.miss(q), false),
                    // a joint past its limit brought back by a turn: another branch, kept
                    // unless the solve held within the limits reaches the target
                    Wrapped::Turned => {
                        turned_answer[..n].copy_from_slice(q);
                        turned = true;
                    }
                    Wrapped::Outside => {}
                }
            }
            let m = if slides.inside {
                q.copy_from_slice(&solved[..n]);
                m
            } else {
                q.copy_from_slice(start);
                problem
                    .solve(q, Bounds::All, goal, (START_ITERATIONS, true))
                    .miss
            };
            if self.reached(&m) {
                let far = matches!(self.wrap(&problem, q, reference), Wrapped::Turned);
                return found(m, far);
            }
            if turned {
                q.copy_from_slice(&turned_answer[..n]);
                return found(problem.miss(q), true);
            }
            if best_miss.is_none_or(|b| cost(&m, self.scale) < cost(&b, self.scale)) {
                best[..n].copy_from_slice(q);
                best_miss = Some(m);
            }
        }
        // the nearest miss within the limits, refined to the end (a descent: never farther)
        q.copy_from_slice(&best[..n]);
        let miss = problem
            .solve(q, Bounds::All, goal, (POLISH_ITERATIONS, false))
            .miss;
        let status = if self.reached(&miss) {
            self.wrap(&problem, q, reference);
            Status::Ok
        } else if reachable {
            Status::Limit
        } else {
            Status::Unreachable
        };
        Solution {
            status,
            miss,
            branch: status == Status::Ok,
        }
    }

    /// Moves each free revolute joint by whole turns to the value within its limits nearest
    /// the reference and refills the dependent ones; whether every joint is then within its
    /// limits, and whether one is more than half a turn from the reference.
    fn wrap(&self, problem: &numeric::Problem<'_>, q: &mut [f64], reference: &[f64]) -> Wrapped {
        let mut far = false;
        for &j in problem.free {
            let joint = &self.leg.joints[j];
            if joint.kind == JointKind::Revolute {
                if let Some(v) = turn_into(joint, q[j], reference[j]) {
                    q[j] = v;
                }
                far |= (q[j] - reference[j]).abs() > PI;
            }
        }
        problem.complete(q);
        if !self
            .leg
            .joints
            .iter()
            .zip(q.iter())
            .all(|(j, &v)| j.within_limits(v))
        {
            Wrapped::Outside
        } else if far {
            Wrapped::Turned
        } else {
            Wrapped::Near
        }
    }

    /// How far apart two sets of joint values are: the sum of squared changes, angles in rad
    /// and lengths as fractions of the leg's reach (so that both measure the wheel's motion).
    pub fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.leg
            .joints
            .iter()
            .zip(a.iter().zip(b))
            .map(|(j, (x, y))| {
                let d = x - y;
                let d = if j.kind == JointKind::Prismatic {
                    d / self.scale
                } else {
                    d
                };
                d * d
            })
            .sum()
    }
}

/// Where [`LegSolver::wrap`] leaves an answer.
enum Wrapped {
    /// Within the limits, every revolute joint within half a turn of the reference.
    Near,
    /// Within the limits, a revolute joint more than half a turn from the reference.
    Turned,
    /// A joint outside its limits.
    Outside,
}

/// A start spread over the limits (or around the reference where there are none).
fn spread(
    problem: &numeric::Problem<'_>,
    restart: usize,
    reference: &[f64],
    scale: f64,
    q: &mut [f64],
) {
    for (i, (&j, &(lo, hi))) in problem.free.iter().zip(problem.bounds).enumerate() {
        // a Kronecker sequence: the fractional parts of sqrt(5), sqrt(2), sqrt(3), ... per joint
        const STEPS: [f64; numeric::MAX_FREE] = [
            0.618_034, 0.414_214, 0.732_051, 0.236_068, 0.645_751, 0.316_625, 0.123_106, 0.358_899,
        ];
        let f = (0.5 + restart as f64 * STEPS[i]).fract();
        q[j] = start_value(problem, j, (lo, hi), reference[j], scale, f, 1.0);
    }
    problem.complete(q);
}

/// The value of free joint `j` at the fraction `f` (0..1) of its limits, or, where it has
/// none, of `widths` turns (or reaches, for a prismatic joint) centred on `reference`.
fn start_value(
    problem: &numeric::Problem<'_>,
    j: usize,
    (lo, hi): (f64, f64),
    reference: f64,
    scale: f64,
    f: f64,
    widths: f64,
) -> f64 {
    if lo.is_finite() && hi.is_finite() {
        lo + (hi - lo) * f
    } else {
        let span = match problem.leg.joints[j].kind {
            JointKind::Prismatic => scale,
            _ => TAU,
        };
        (reference + (f - 0.5) * (widths * span)).clamp(lo, hi)
    }
}

/// A start drawn uniformly within the limits (a turn either side of the reference, or the
/// reach, where there are none).
fn random(
    problem: &numeric::Problem<'_>,
    rng: &mut ChaCha8Rng,
    reference: &[f64],
    scale: f64,
    q: &mut [f64],
) {
    for (&j, &(lo, hi)) in problem.free.iter().zip(problem.bounds) {
        let f: f64 = rng.random();
        q[j] = start_value(problem, j, (lo, hi), reference[j], scale, f, 2.0);
    }
    problem.complete(q);
}

fn cost(m: &Miss, scale: f64) -> f64 {
    m.distance.hypot(m.angle * scale)
}

/// The value `v + 2 pi k` within a revolute joint's limits nearest `reference`, if any.
pub fn turn_into(joint: &crate::dh::Joint, v: f64, reference: f64) -> Option<f64> {
    // within the limits and half a turn of the reference: no other turn is nearer
    if (v - reference).abs() <= PI && v >= joint.min && v <= joint.max {
        return Some(v);
    }
    let k = ((reference - v) / TAU).round();
    let lowest = ((joint.min - v) / TAU).ceil();
    [k - 1.0, k, k + 1.0, lowest]
        .into_iter()
        .filter(|k| k.is_finite())
        .map(|k| v + TAU * k)
        .filter(|&c| joint.within_limits(c))
        .map(|c| c.clamp(joint.min, joint.max))
        .min_by(|a, b| (a - reference).abs().total_cmp(&(b - reference).abs()))
}

/// Every value `v + 2 pi k` within a revolute joint's limits (at most 8); for a joint
/// without limits, the one nearest `reference`.
fn turns(joint: &crate::dh::Joint, v: f64, reference: f64) -> Vec<f64> {
    if !(joint.min.is_finite() && joint.max.is_finite()) {
        return turn_into(joint, v, reference).into_iter().collect();
    }
    let first = ((joint.min - v) / TAU).floor();
    (0..10)
        .map(|k| v + TAU * (first + k as f64))
        .filter(|&c| joint.within_limits(c))
        .map(|c| c.clamp(joint.min, joint.max))
        .take(8)
        .collect()
}

/// The farthest contact from the leg's base over joint values spread within the limits
/// (infinite limits taken as a turn or 1 m), at least 1 mm.
fn reach(leg: &Leg) -> f64 {
    let base = leg.base().translation.vector;
    let mut q = vec![0.0; leg.joints.len()];
    let mut far: f64 = 1e-3;
    for s in 0..64 {
        for (i, (j, v)) in leg.joints.iter().zip(q.iter_mut()).enumerate() {
            let f = ((s * 7 + i * 3) % 5) as f64 / 4.0;
            let (lo, hi) = match (j.min.is_finite(), j.max.is_finite(), j.kind) {
                (true, true, _) => (j.min, j.max),
                (_, _, JointKind::Prismatic) => (j.min.max(-1.0), j.max.min(1.0)),
                _ => (j.min.max(-PI), j.max.min(PI)),
            };
            *v = lo + (hi - lo) * f;
        }
        let p = fk::tool_pose(leg, &q, Frame::Trunk).translation.vector;
        far = far.max((p - base).norm());
    }
    far
}
