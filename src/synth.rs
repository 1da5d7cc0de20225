//! Simulated measurements with known truth: the paper's Algorithm 1 (move one joint of a leg at
//! a time, the others locked, and record a point on the last link), with seeded Gaussian noise
//! and optional outliers.

use crate::dh::JointKind;
use crate::error::{Error, Result};
use crate::fit::{SweepRows, any_perpendicular, write_sweep};
use crate::fk::{self, Frame};
use crate::io::{Outputs, TableWriter};
use crate::model::Leg;
use crate::units;
use nalgebra::{Point3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Measurement noise: isotropic Gaussian per coordinate plus a fraction of gross outliers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Standard deviation per coordinate (m).
    pub sigma: f64,
    /// Fraction of points replaced by outliers (0..1).
    pub outlier_fraction: f64,
    /// Standard deviation of an outlier's displacement per coordinate (m).
    pub outlier_sigma: f64,
    /// Standard deviation of the orientation noise, a small rotation per axis (rad).
    pub rotation_sigma: f64,
    /// Standard deviation of an outlier's extra rotation per axis (rad).
    pub outlier_rotation_sigma: f64,
}

impl Noise {
    /// No noise.
    pub const NONE: Noise = Noise {
        sigma: 0.0,
        outlier_fraction: 0.0,
        outlier_sigma: 0.0,
        rotation_sigma: 0.0,
        outlier_rotation_sigma: 0.0,
    };

    /// Adds noise to a point; returns whether it was made an outlier.
    pub fn apply(&self, p: &mut Vector3<f64>, rng: &mut ChaCha8Rng) -> bool {
        if self.sigma > 0.0 {
            *p += self.sigma * gaussian3(rng);
        }
        let outlier = self.outlier_fraction > 0.0 && rng.random::<f64>() < self.outlier_fraction;
        if outlier {
            *p += self.outlier_sigma * gaussian3(rng);
        }
        outlier
    }

    /// A measured orientation: `r` turned by a Gaussian rotation vector of `rotation_sigma`
    /// per axis, and of `outlier_rotation_sigma` more for an `outlier`.
    pub fn rotate(
        &self,
        r: &UnitQuaternion<f64>,
        outlier: bool,
        rng: &mut ChaCha8Rng,
    ) -> UnitQuaternion<f64> {
        let mut r = *r;
        if self.rotation_sigma > 0.0 {
            r = UnitQuaternion::from_scaled_axis(self.rotation_sigma * gaussian3(rng)) * r;
        }
        if outlier && self.outlier_rotation_sigma > 0.0 {
            r = UnitQuaternion::from_scaled_axis(self.outlier_rotation_sigma * gaussian3(rng)) * r;
        }
        r
    }
}

/// Seed offset of the orientation noise stream.
const ROTATION_STREAM: u64 = 0x0123_4567_89ab_cdef;

fn gaussian3(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    Vector3::from_fn(|_, _| StandardNormal.sample(rng))
}

/// `n` points evenly spaced over an arc of `span` (rad) of radius `r` about `axis` through
/// `centre`, starting from an arbitrary perpendicular, with Gaussian noise `sigma` (m).
pub fn arc(
    centre: &Vector3<f64>,
    axis: &Vector3<f64>,
    r: f64,
    span: f64,
    n: usize,
    sigma: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<Vector3<f64>> {
    let axis = axis.normalize();
    let u = any_perpendicular(&axis);
    let w = axis.cross(&u);
    let sigma = sigma.max(0.0);
    (0..n)
        .map(|i| {
            let a = span * i as f64 / (n.max(2) - 1) as f64;
            let p = centre + r * (a.cos() * u + a.sin() * w);
            p + sigma * gaussian3(rng)
        })
        .collect()
}

/// How to sweep a leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Values every joint is locked at while another one moves (SI).
    pub home: Vec<f64>,
    /// Range swept by each joint (rad or m), centred on its home value and shifted into limits.
    pub spans: Vec<f64>,
    /// Points per sweep.
    pub points: usize,
    /// The measured point in the tool frame (m): a marker offset from the tool point.
    pub marker: Vector3<f64>,
    /// Frame the points are expressed in.
    pub frame: Frame,
    /// Measurements of the tool point itself at the home configuration.
    pub tool_samples: usize,
    /// Random seed.
    pub seed: u64,
}

/// One simulated one-joint sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Index of the moving joint in the leg.
    pub joint: usize,
    /// Its values (rad or m).
    pub values: Vec<f64>,
    /// The measured points (m).
    pub points: Vec<Vector3<f64>>,
    /// The measured orientations of the marker (the tool frame's, with noise).
    pub rotations: Vec<UnitQuaternion<f64>>,
    /// Which points are outliers.
    pub outlier: Vec<bool>,
}

/// Simulated measurements of one leg: a sweep per joint and samples of the tool point.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurements {
    /// The sweeps, in joint order.
    pub sweeps: Vec<Sweep>,
    /// Noisy measurements of the tool point at the home configuration (no outliers).
    pub tool: Vec<Vector3<f64>>,
}

/// The default span of a joint: 90 deg or 0.2 m.
pub fn default_span(kind: JointKind) -> f64 {
    match kind {
        JointKind::Revolute => std::f64::consts::FRAC_PI_2,
        JointKind::Prismatic => 0.2,
    }
}

/// The range a joint sweeps: `span` centred on `home`, shifted to lie within the limits (the
/// whole range when the span exceeds it).
pub fn sweep_range(min: f64, max: f64, home: f64, span: f64) -> (f64, f64) {
    if span >= max - min {
        return (min, max);
    }
    let lo = (home - 0.5 * span).max(min);
    let lo = lo.min(max - span);
    (lo, lo + span)
}

/// Simulates Algorithm 1 on `leg`: each joint alone over its span, the others at home.
pub fn measure(leg: &Leg, plan: &Plan, noise: &Noise) -> Result<Measurements> {
    let n = leg.joints.len();
    if plan.home.len() != n || plan.spans.len() != n {
        return Err(Error::geometry(format!(
            "the plan gives {} home values and {} spans for {} joints",
            plan.home.len(),
            plan.spans.len(),
            n
        )));
    }
    if plan.points < 2 {
        return Err(Error::geometry(format!(
            "a sweep needs at least 2 points, asked for {}",
            plan.points
        )));
    }
    for (j, (joint, &h)) in leg.joints.iter().zip(&plan.home).enumerate() {
        if !joint.within_limits(h) {
            let (scale, unit) = match joint.kind {
                JointKind::Revolute => (units::to_deg(1.0), "deg"),
                JointKind::Prismatic => (1.0, "m"),
            };
            return Err(Error::geometry(format!(
                "home value {} {unit} of joint {} ('{}') is outside its limits {}..{} {unit}",
                h * scale,
                j + 1,
                joint.name,
                joint.min * scale,
                joint.max * scale
            )));
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(plan.seed);
    // Orientation noise from its own stream: the points are the same with or without it.
    let mut rotation_rng = ChaCha8Rng::seed_from_u64(plan.seed ^ ROTATION_STREAM);
    let marker = Point3::from(plan.marker);
    let mut q = plan.home.clone();
    let mut sweeps = Vec::with_capacity(n);
    for (j, joint) in leg.joints.iter().enumerate() {
        let (lo, hi) = sweep_range(joint.min, joint.max, plan.home[j], plan.spans[j]);
        let mut values = Vec::with_capacity(plan.points);
        let mut points = Vec::with_capacity(plan.points);
        let mut outlier = Vec::with_capacity(plan.points);
        let mut rotations = Vec::with_capacity(plan.points);
        let (mut first, mut moved) = (None, 0.0f64);
        for k in 0..plan.points {
            q[j] = lo + (hi - lo) * k as f64 / (plan.points - 1) as f64;
            let pose = fk::tool_pose(leg, &q, plan.frame);
            let mut p = (pose * marker).coords;
            let f = *first.get_or_insert(p);
            moved = moved.max((p - f).norm());
            let bad = noise.apply(&mut p, &mut rng);
            outlier.push(bad);
            rotations.push(noise.rotate(&pose.rotation, bad, &mut rotation_rng));
            values.push(q[j]);
            points.push(p);
        }
        q[j] = plan.home[j];
        if let Some(f) = first.filter(|f: &Vector3<f64>| moved <= 1e-9 * (1.0 + f.norm())) {
            return Err(Error::geometry(format!(
                "the marker [{}] m does not move while joint '{}' sweeps (it stays within {moved:.3e} m of [{}] m): it lies on the joint's axis; place it off the axis",
                crate::fit::fmt_values(plan.marker.as_slice()),
                joint.name,
                crate::fit::fmt_values(f.as_slice())
            )));
        }
        sweeps.push(Sweep {
            joint: j,
            values,
            points,
            rotations,
            outlier,
        });
    }
    let exact = fk::tool_pose(leg, &q, plan.frame).translation.vector;
    let tool = (0..plan.tool_samples)
        .map(|_| {
            let mut p = exact;
            if noise.sigma > 0.0 {
                p += noise.sigma * gaussian3(&mut rng);
            }
            p
        })
        .collect();
    Ok(Measurements { sweeps, tool })
}

/// Writes the measurements of `leg` into the folder `dir` as the identification reads them:
/// `<leg>.<joint>.csv` per sweep ([`crate::fit::write_sweep`], with orientations when `poses`),
/// `<leg>.tool.csv` (the tool samples, `x_m,y_m,z_m`) and `<leg>.home.csv` (the locked values
/// as a one-row joint table). Every file or none: all are moved into place once the last is
/// complete.
pub fn write(
    dir: &str,
    leg: &Leg,
    home: &[f64],
    m: &Measurements,
    poses: bool,
    bar: &indicatif::ProgressBar,
) -> Result<()> {
    let path = |what: &str| format!("{dir}/{}.{what}.csv", leg.name);
    let mut outputs = Outputs::new();
    for (s, j) in m.sweeps.iter().zip(&leg.joints) {
        let rows = SweepRows {
            kind: j.kind,
            values: &s.values,
            points: &s.points,
            rotations: poses.then_some(s.rotations.as_slice()),
            outlier: &s.outlier,
        };
        outputs.add(write_sweep(&path(&j.name), rows, bar)?);
    }
    let mut w = TableWriter::create(Some(&path("tool")))?;
    w.header(&["x_m", "y_m", "z_m"])?;
    for p in &m.tool {
        for c in p.iter() {
            w.number(*c)?;
        }
        w.end_row()?;
        bar.inc(1);
    }
    outputs.add(w.close()?);
    let mut w = TableWriter::create(Some(&path("home")))?;
    let header: Vec<String> = leg
        .joints
        .iter()
        .map(|j| match j.kind {
            JointKind::Revolute => format!("{}_deg", j.name),
            JointKind::Prismatic => format!("{}_m", j.name),
        })
        .collect();
    w.header(&header)?;
    for (h, j) in home.iter().zip(&leg.joints) {
        w.number(match j.kind {
            JointKind::Revolute => units::to_deg(*h),
            JointKind::Prismatic => *h,
        })?;
    }
    w.end_row()?;
    outputs.add(w.close()?);
    outputs.commit()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dh::Joint;
    use nalgebra::Isometry3;

    #[test]
    fn ranges_stay_within_limits() {
        assert_eq!(sweep_range(0.0, 3.0, 0.0, 1.0), (0.0, 1.0));
        assert_eq!(sweep_range(0.0, 3.0, 3.0, 1.0), (2.0, 3.0));
        assert_eq!(sweep_range(0.0, 3.0, 1.5, 1.0), (1.0, 2.0));
        assert_eq!(sweep_range(0.0, 0.5, 0.2, 1.0), (0.0, 0.5));
    }

    #[test]
    fn sweeps_trace_circles_about_the_joint_axes() {
        let leg = Leg::new(
            "l",
            Isometry3::identity(),
            Isometry3::translation(0.0, 0.0, 0.1),
            vec![
                Joint::revolute("t1", 0.2, 0.0, 0.0, 0.0),
                Joint::revolute("t2", 0.3, 0.0, 0.0, 0.0),
            ],
        );
        let plan = Plan {
            home: vec![0.0, 0.0],
            spans: vec![1.0, 1.0],
            points: 7,
            marker: Vector3::zeros(),
            frame: Frame::Trunk,
            tool_samples: 1,
            seed: 1,
        };
        let m = measure(&leg, &plan, &Noise::NONE).unwrap();
        // Joint 1 turns about the base z axis: radius 0.5 in the plane z = 0.1.
        for p in &m.sweeps[0].points {
            assert!((p.xy().norm() - 0.5).abs() < 1e-12 && (p.z - 0.1).abs() < 1e-12);
        }
        assert!((m.tool[0] - Vector3::new(0.5, 0.0, 0.1)).norm() < 1e-12);
        assert_eq!(m.sweeps[1].values.first(), Some(&-0.5));
    }
}
