//! Workspace analysis: sample joint values within the limits (grid or seeded random), the wheel
//! contact points they reach, and the figures that say which drain cross-sections the robot
//! fits (trunk height above the ground, lateral wheel track).

pub mod report;

use crate::error::{Error, Result};
use crate::fk::{self, Frame};
use crate::model::Model;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// How joint values are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// Every combination of `steps` evenly spaced values per sampled joint, limits included.
    Grid {
        /// Values per joint (>= 2).
        steps: u64,
    },
    /// Uniform random values, reproducible for a seed whatever the chunking.
    Random {
        /// Number of samples.
        samples: u64,
        /// Seed of the ChaCha8 stream.
        seed: u64,
    },
}

/// A drain cross-section (Fig. 1b/2): walls `width` apart, a centre channel of width
/// `channel`, depth `depth`; the pavement inclination is the constraint's psi.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Drain {
    /// Width W between the walls (m).
    #[serde(rename = "width_m")]
    pub width: f64,
    /// Width w of the centre channel the wheels straddle (m).
    #[serde(rename = "channel_m")]
    pub channel: f64,
    /// Depth h of the drain (m): the trunk must stay below its top.
    #[serde(rename = "depth_m")]
    pub depth: f64,
}

/// A drain to judge every sample against: how far a wheel contact may be from its pavement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrainCheck {
    /// The cross-section.
    pub drain: Drain,
    /// Largest distance of a wheel contact from its pavement line (m).
    pub tolerance: f64,
}

/// Where a sample's wheels are on a drain placed under the trunk (see [`DrainCheck::place`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The largest distance of a contact from its pavement line (m).
    pub distance: f64,
    /// Height of the trunk origin above the channel's lips (m).
    pub height: f64,
}

impl DrainCheck {
    /// Places the drain under a level trunk, centred on the trunk's x = 0, at the height that
    /// brings the contacts nearest their pavements: the pavement of a contact is the line on
    /// its side (sign of x) from the channel lip at |x| = w/2 to the wall at |x| = W/2, rising
    /// by `psi` (rad) toward the wall, both lips at one height. `None` when a contact is
    /// laterally off its pavement (in the channel or beyond the wall).
    pub fn place(&self, contacts: &[nalgebra::Vector3<f64>], psi: f64) -> Option<Placement> {
        let (lip, wall) = (0.5 * self.drain.channel, 0.5 * self.drain.width);
        let slope = psi.tan();
        // the lips' height each contact calls for, from the pavement through it
        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in contacts {
            let x = p.x.abs();
            if !(lip..=wall).contains(&x) {
                return None;
            }
            let z0 = p.z - (x - lip) * slope;
            low = low.min(z0);
            high = high.max(z0);
        }
        // lips midway: every contact within half the spread (vertically) of its line
        let z0 = 0.5 * (low + high);
        Some(Placement {
            distance: 0.5 * (high - low) * psi.cos(),
            height: -z0,
        })
    }

    /// Whether a placement stands on the drain: every contact within the tolerance of its
    /// pavement line, the trunk origin above the lips and at most the drain's depth.
    pub fn stands(&self, p: &Placement) -> bool {
        p.distance <= self.tolerance && p.height > 0.0 && p.height <= self.drain.depth
    }
}

/// What is sampled: which legs, which independent joints over which ranges, which held fixed.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Legs whose contact points are computed.
    pub legs: Vec<usize>,
    /// Sampled joints (global index) with their (min, max).
    pub sampled: Vec<(usize, f64, f64)>,
    /// Joints held at a value (global index, SI value).
    pub fixed: Vec<(usize, f64)>,
    /// Apply the model's constraints (dependent joints follow the sampled ones).
    pub constrained: bool,
    /// Pavement inclination for the ground constraint (rad).
    pub psi: f64,
    /// How values are drawn.
    pub sampling: Sampling,
    /// The dependent joints of the legs (checked against their limits per sample).
    pub dependent: Vec<usize>,
}

impl Plan {
    /// A plan sampling every independent joint of `legs` (or every joint, unconstrained) within
    /// its limits, except those in `fixed`. A sampled joint without finite limits is an error.
    pub fn new(
        model: &Model,
        legs: Vec<usize>,
        fixed: Vec<(usize, f64)>,
        constrained: bool,
        psi: f64,
        sampling: Sampling,
    ) -> Result<Self> {
        let joints = model.leg_joints(&legs);
        let inputs = if constrained {
            model.independent_inputs(joints.iter().copied())
        } else {
            joints.clone()
        };
        let names = model.joint_names();
        let mut sampled = Vec::new();
        for j in inputs {
            if fixed.iter().any(|&(f, _)| f == j) {
                continue;
            }
            let jt = model.joint(j);
            if !(jt.min.is_finite() && jt.max.is_finite()) {
                return Err(Error::geometry(format!(
                    "joint '{}' has no finite limits to sample between: give them in the model or hold it with --fix",
                    names[j]
                )));
            }
            sampled.push((j, jt.min, jt.max));
        }
        if constrained {
            narrow_to_limits(model, &joints, &mut sampled, &fixed, psi)?;
        }
        if let Sampling::Grid { steps } = sampling {
            if steps < 2 {
                return Err(Error::geometry(format!(
                    "a grid needs at least 2 steps per joint, found {steps}"
                )));
            }
        }
        let dependent = joints
            .iter()
            .copied()
            .filter(|&j| constrained && model.is_dependent(j))
            .collect();
        Ok(Plan {
            legs,
            sampled,
            fixed,
            constrained,
            psi,
            sampling,
            dependent,
        })
    }

    /// Whether the joints of the plan's legs in `q` are all within their limits (the sampled
    /// ones always are; a dependent one set by several sampled joints may not be).
    pub fn within_limits(&self, model: &Model, q: &[f64]) -> bool {
        model
            .limit_violation(q, self.dependent.iter().copied())
            .is_none()
    }

    /// Number of samples the plan draws (`None` when a grid's count overflows).
    pub fn count(&self) -> Option<u64> {
        match self.sampling {
            Sampling::Grid { steps } => {
                (0..self.sampled.len()).try_fold(1u64, |acc, _| acc.checked_mul(steps))
            }
            Sampling::Random { samples, .. } => Some(samples),
        }
    }

    /// A stream positioned at sample `index` (for chunks processed in parallel).
    pub fn draws_from(&self, index: u64) -> Draws<'_> {
        let rng = match self.sampling {
            Sampling::Random { seed, .. } => {
                let mut r = ChaCha8Rng::seed_from_u64(seed);
                // Each sample uses one u64 (two 32-bit words) per sampled joint.
                r.set_word_pos(u128::from(index) * 2 * self.sampled.len() as u128);
                Some(r)
            }
            Sampling::Grid { .. } => None,
        };
        Draws {
            plan: self,
            index,
            rng,
        }
    }
}

/// Narrows the range of each sampled joint so that the dependent joints (of `joints`) that it
/// alone sets stay within their limits: the constraints are affine, `q_d = g q_k + c`, so the
/// range is the interval where `min_d <= g q_k + c <= max_d`. A dependent joint that the fixed
/// joints alone put outside its limits, or an empty range, is an error naming the joints and
/// psi. (A dependent set by several sampled joints is checked per sample instead.)
fn narrow_to_limits(
    model: &Model,
    joints: &[usize],
    sampled: &mut [(usize, f64, f64)],
    fixed: &[(usize, f64)],
    psi: f64,
) -> Result<()> {
    let names = model.joint_names();
    let shown = |j: usize, v: f64| {
        let u = crate::joint_table::joint_default_unit(model, j);
        format!("{} {}", v / u.to_si, u.suffix)
    };
    let mut base = vec![0.0; model.joint_count()];
    for &(j, v) in fixed {
        base[j] = v;
    }
    model.apply_constraints(&mut base, psi);
    let gains: Vec<Vec<f64>> = sampled
        .iter()
        .map(|&(k, _, _)| {
            let mut q = base.clone();
            q[k] += 1.0;
            model.apply_constraints(&mut q, psi);
            q.iter().zip(&base).map(|(a, b)| a - b).collect()
        })
        .collect();
    let deg = |v: f64| crate::units::to_deg(v);
    for &d in joints.iter().filter(|&&d| model.is_dependent(d)) {
        let jd = model.joint(d);
        let on: Vec<usize> = (0..sampled.len()).filter(|&i| gains[i][d] != 0.0).collect();
        match on.as_slice() {
            [] if !jd.within_limits(base[d]) => {
                return Err(Error::geometry(format!(
                    "the held joints and psi {} deg set '{}' to {}, outside its limits {}..{}",
                    deg(psi),
                    names[d],
                    shown(d, base[d]),
                    shown(d, jd.min),
                    shown(d, jd.max)
                )));
            }
            &[i] => {
                let g = gains[i][d];
                let (a, b) = ((jd.min - base[d]) / g, (jd.max - base[d]) / g);
                let (k, lo, hi) = sampled[i];
                let (nlo, nhi) = (lo.max(a.min(b)), hi.min(a.max(b)));
                if nlo > nhi {
                    return Err(Error::geometry(format!(
                        "no value of '{}' within its limits {}..{} keeps '{}' within its limits {}..{} at psi {} deg (it would need {}..{})",
                        names[k],
                        shown(k, lo),
                        shown(k, hi),
                        names[d],
                        shown(d, jd.min),
                        shown(d, jd.max),
                        deg(psi),
                        shown(k, a.min(b)),
                        shown(k, a.max(b))
                    )));
                }
                sampled[i] = (k, nlo, nhi);
            }
            _ => {}
        }
    }
    Ok(())
}

/// Draws joint vectors of a plan in order.
pub struct Draws<'a> {
    plan: &'a Plan,
    index: u64,
    rng: Option<ChaCha8Rng>,
}

impl Draws<'_> {
    /// Writes the next sample's joint values into `q` (global order, SI; dependents filled).
    pub fn next_into(&mut self, model: &Model, q: &mut [f64]) {
        let plan = self.plan;
        for &(j, v) in &plan.fixed {
            q[j] = v;
        }
        match (&mut self.rng, plan.sampling) {
            (Some(rng), _) => {
                for &(j, lo, hi) in &plan.sampled {
                    let u: f64 = rng.random();
                    q[j] = lo + (hi - lo) * u;
                }
            }
            (None, Sampling::Grid { steps }) => {
                let mut rest = self.index;
                for &(j, lo, hi) in plan.sampled.iter().rev() {
                    let d = rest % steps;
                    rest /= steps;
                    q[j] = if d + 1 == steps {
                        hi
                    } else {
                        lo + (hi - lo) * d as f64 / (steps - 1) as f64
                    };
                }
            }
            (None, Sampling::Random { .. }) => unreachable!("random plans carry a generator"),
        }
        if plan.constrained {
            model.apply_constraints(q, plan.psi);
        }
        self.index += 1;
    }
}

/// Running (min, max) of a quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    /// Smallest value seen.
    pub min: f64,
    /// Largest value seen.
    pub max: f64,
}

impl Default for Range {
    fn default() -> Self {
        Range {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl Range {
    /// Widens the range to include `v`.
    pub fn add(&mut self, v: f64) {
        self.min = self.min.min(v);
        self.max = self.max.max(v);
    }

    /// The union of two ranges.
    pub fn merge(&mut self, o: &Range) {
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
    }

    /// Whether anything was added.
    pub fn is_empty(&self) -> bool {
        self.min > self.max
    }
}

/// Extents of a point cloud.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Extent {
    /// x range (m).
    pub x: Range,
    /// y range (m).
    pub y: Range,
    /// z range (m).
    pub z: Range,
}

impl Extent {
    fn add(&mut self, p: &nalgebra::Vector3<f64>) {
        self.x.add(p.x);
        self.y.add(p.y);
        self.z.add(p.z);
    }

    fn merge(&mut self, o: &Extent) {
        self.x.merge(&o.x);
        self.y.merge(&o.y);
        self.z.merge(&o.z);
    }
}

/// The whole-robot figures of one sample with every leg on the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stance {
    /// Height of the trunk origin above the mean of the contact points (m).
    pub height: f64,
    /// Lateral distance between the mean left and mean right contact points (m).
    pub track: f64,
    /// Distance between the mean front and mean rear contact points (m).
    pub wheelbase: f64,
}

/// Accumulated figures of a sweep.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    /// Samples within the limits (those written and summarised).
    pub samples: u64,
    /// Draws left out because a dependent joint fell outside its limits.
    pub rejected: u64,
    /// Extent of every contact point.
    pub all: Extent,
    /// Extent per leg, in the plan's leg order.
    pub per_leg: Vec<Extent>,
    /// Trunk height range over the samples (with all four sides present).
    pub height: Range,
    /// Lateral track range.
    pub track: Range,
    /// Wheelbase range.
    pub wheelbase: Range,
    /// Samples that stand on the drain, if one was given.
    pub fitting: u64,
    /// Over the samples whose contacts are all laterally on the pavements: the range of the
    /// largest distance of a contact from its pavement line.
    pub pavement_distance: Range,
    /// Trunk height above the channel's lips over the fitting samples.
    pub fitting_height: Range,
    /// Track range over the fitting samples.
    pub fitting_track: Range,
}

impl Summary {
    /// Merges the figures of another chunk.
    pub fn merge(&mut self, o: &Summary) {
        self.samples += o.samples;
        self.rejected += o.rejected;
        self.all.merge(&o.all);
        if self.per_leg.len() < o.per_leg.len() {
            self.per_leg.resize(o.per_leg.len(), Extent::default());
        }
        for (a, b) in self.per_leg.iter_mut().zip(&o.per_leg) {
            a.merge(b);
        }
        self.height.merge(&o.height);
        self.track.merge(&o.track);
        self.wheelbase.merge(&o.wheelbase);
        self.fitting += o.fitting;
        self.pavement_distance.merge(&o.pavement_distance);
        self.fitting_height.merge(&o.fitting_height);
        self.fitting_track.merge(&o.fitting_track);
    }
}

/// The stance of one sample from the contact points of the plan's legs, when the legs include
/// both sides and both ends of the trunk (by the sign of their base position).
pub fn stance(
    model: &Model,
    legs: &[usize],
    contacts: &[nalgebra::Vector3<f64>],
) -> Option<Stance> {
    let mut side = [(0.0, 0u32); 2];
    let mut end = [(0.0, 0u32); 2];
    let mut z = 0.0;
    for (&l, p) in legs.iter().zip(contacts) {
        let b = model.legs[l].base().translation.vector;
        let s = &mut side[usize::from(b.x > 0.0)];
        s.0 += p.x;
        s.1 += 1;
        let e = &mut end[usize::from(b.y > 0.0)];
        e.0 += p.y;
        e.1 += 1;
        z += p.z;
    }
    if side.iter().chain(&end).any(|s| s.1 == 0) {
        return None;
    }
    let mean = |s: (f64, u32)| s.0 / f64::from(s.1);
    Some(Stance {
        height: -z / contacts.len() as f64,
        track: mean(side[1]) - mean(side[0]),
        wheelbase: mean(end[1]) - mean(end[0]),
    })
}

/// Computes samples `[start, start + n)` of a plan: calls `row(leg, contact, q)` for every leg
/// of every sample within the limits, and returns the chunk's summary (the others counted
/// as rejected).
pub fn sweep(
    model: &Model,
    plan: &Plan,
    drain: Option<&DrainCheck>,
    start: u64,
    n: u64,
    mut row: impl FnMut(usize, &nalgebra::Vector3<f64>, &[f64]),
) -> Summary {
    let mut q = vec![0.0; model.joint_count()];
    let mut contacts = vec![nalgebra::Vector3::zeros(); plan.legs.len()];
    let mut summary = Summary {
        per_leg: vec![Extent::default(); plan.legs.len()],
        ..Default::default()
    };
    let mut draws = plan.draws_from(start);
    for _ in 0..n {
        draws.next_into(model, &mut q);
        if plan.constrained && !plan.within_limits(model, &q) {
            summary.rejected += 1;
            continue;
        }
        for (k, &l) in plan.legs.iter().enumerate() {
            let o = model.leg_offset(l);
            let p = fk::tool_pose(&model.legs[l], &q[o..], Frame::Trunk)
                .translation
                .vector;
            contacts[k] = p;
            summary.all.add(&p);
            summary.per_leg[k].add(&p);
            row(l, &p, &q[o..o + model.legs[l].joints.len()]);
        }
        if let Some(s) = stance(model, &plan.legs, &contacts) {
            summary.height.add(s.height);
            summary.track.add(s.track);
            summary.wheelbase.add(s.wheelbase);
            let placed = drain.and_then(|d| Some((d, d.place(&contacts, plan.psi)?)));
            if let Some((d, p)) = placed {
                summary.pavement_distance.add(p.distance);
                if d.stands(&p) {
                    summary.fitting += 1;
                    summary.fitting_height.add(p.height);
                    summary.fitting_track.add(s.track);
                }
            }
        }
        summary.samples += 1;
    }
    summary
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> Model {
        Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap()
    }

    #[test]
    fn grid_covers_the_limits_exactly() {
        let m = nominal();
        let plan = Plan::new(&m, vec![0], vec![], false, 0.0, Sampling::Grid { steps: 3 }).unwrap();
        assert_eq!(plan.count(), Some(81));
        let mut q = vec![0.0; m.joint_count()];
        let mut d = plan.draws_from(80);
        d.next_into(&m, &mut q);
        for &(j, _, hi) in &plan.sampled {
            assert_eq!(q[j], hi);
        }
    }

    #[test]
    fn random_stream_does_not_depend_on_chunking() {
        let m = nominal();
        let plan = Plan::new(
            &m,
            vec![0, 1, 2, 3],
            vec![],
            true,
            0.0,
            Sampling::Random {
                samples: 10,
                seed: 7,
            },
        )
        .unwrap();
        let (mut a, mut b) = (vec![0.0; m.joint_count()], vec![0.0; m.joint_count()]);
        let mut whole = plan.draws_from(0);
        for _ in 0..6 {
            whole.next_into(&m, &mut a);
        }
        plan.draws_from(5).next_into(&m, &mut b);
        assert_eq!(a, b);
    }

    #[test]
    fn a_drain_placement_measures_each_contact_from_its_pavement() {
        use nalgebra::Vector3;
        let check = DrainCheck {
            drain: Drain {
                width: 1.5,
                channel: 0.4,
                depth: 0.8,
            },
            tolerance: 0.001,
        };
        let psi = 10f64.to_radians();
        // the lips 0.3 m below the trunk; a contact at |x| on its line is (|x| - 0.2) tan psi higher
        let on = |x: f64, y: f64| Vector3::new(x, y, -0.3 + (x.abs() - 0.2) * psi.tan());
        let mut c = [on(-0.5, 0.2), on(0.6, 0.2), on(0.7, -0.2), on(-0.25, -0.2)];
        let p = check.place(&c, psi).unwrap();
        assert!(
            p.distance < 1e-15 && (p.height - 0.3).abs() < 1e-15,
            "{p:?}"
        );
        assert!(check.stands(&p));
        // one wheel 3 mm above its line: the lips move up 1.5 mm, each side is 1.5 mm off
        // vertically, 1.5 cos psi mm across the pavement
        c[2].z += 0.003;
        let p = check.place(&c, psi).unwrap();
        assert!((p.distance - 0.0015 * psi.cos()).abs() < 1e-12, "{p:?}");
        assert!((p.height - 0.2985).abs() < 1e-12, "{p:?}");
        assert!(!check.stands(&p));
        // a wheel in the channel or past the wall stands on no pavement
        assert_eq!(check.place(&[on(0.1, 0.0), on(-0.5, 0.0)], psi), None);
        assert_eq!(check.place(&[on(0.76, 0.0), on(-0.5, 0.0)], psi), None);
        // a trunk deeper than the drain does not fit
        let deep = [on(-0.5, 0.2), on(0.5, 0.2)].map(|p| p - Vector3::new(0.0, 0.0, 0.6));
        let p = check.place(&deep, psi).unwrap();
        assert!((p.height - 0.9).abs() < 1e-12 && !check.stands(&p), "{p:?}");
    }

    #[test]
    fn constrained_stance_is_level_and_symmetric() {
        // With Eq. 4/5 at psi = 0 all contacts are at one height and the track is the lateral
        // distance of a mirrored pair: check against the closed form of NOTES erratum 1.
        let m = nominal();
        let plan = Plan::new(
            &m,
            vec![0, 1, 2, 3],
            vec![],
            true,
            0.0,
            Sampling::Random {
                samples: 200,
                seed: 1,
            },
        )
        .unwrap();
        let s = sweep(&m, &plan, None, 0, 200, |_, _, _| {});
        assert_eq!(s.samples, 200);
        // Height b2 C1 + (b4 + r) (for a1 = 0) with b2 <= 0.95 and theta1 in 0..180 deg.
        assert!(
            s.height.min > -0.95 + 0.135 - 1e-9 && s.height.max < 0.95 + 0.135 + 1e-9,
            "{:?}",
            s.height
        );
        assert!(s.track.min >= m.trunk.unwrap().breadth - 1e-9);
    }
}
