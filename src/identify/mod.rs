//! Kinematic identification (the paper's Algorithm 1 and Sec. 4.3): DH parameters of a leg from
//! its fitted joint axes by common normals, the trunk rectangle through the proximal joint
//! centres, and the comparison with a nominal model.
//!
//! Standard DH: joint i moves about or along z_{i-1}; frame i has z_i on the axis of joint
//! i+1 and x_i along the common normal from z_{i-1} to z_i, or, where successive axes are so
//! nearly parallel that their common normal leaves the measured geometry, Hayati's frame
//! (b = 0 and an extra rotation beta about y; the rule is in [`crate::model::axes`]'s module
//! doc). Conventions where DH leaves a choice, all reported per link:
//! - frame 0: origin on axis 1 at its common normal with axis 2 (or at the fitted point of
//!   axis 1 when that normal is not taken), x_0 such that joint 1 has zero offsets;

//! - intersecting axes (distance within 3 sigma): x along z_{i-1} x z_i, a the signed tiny gap;

//! - an axis through the previous origin nearly parallel to the previous axis: a = 0, x kept;

//! - a prismatic axis has a direction only: its line is placed through the previous origin;

//! - the last frame: z_n parallel to z_{n-1}, x_n toward the tool point (a_n = its distance
//!   from the last axis), so the tool transform is a pure translation of (almost) zero.
//!
//! No fitted axis is moved or turned: the identified chain's forward kinematics is that of the
//! fitted axes themselves.

use crate::dh::{Joint, JointKind};
use crate::document::Fields;
use crate::error::{Error, Result};
use crate::fit::{self, AxisFit};
use crate::fk::{self, Frame};
use crate::model::Leg;
use crate::units::{Quantity, to_deg, wrap_pi};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;

pub mod assemble;
mod axes;
mod refine;
mod report;
mod simulate;
mod sweeps;
mod trunk;
pub use crate::model::axes::{Axis, EXTENT_FACTOR, LinkReport, NormalCase, SIGMAS, extent};
use crate::model::axes::{Decision, any_perpendicular, construct, is_hayati};
pub use refine::{
    CHI_SQUARE_P, CUT_P_MAX, Check, Combination, FALSE_REJECTIONS, NEARLY_PARALLEL_DEG, Parameter,
    RefineOptions, Refinement, SweepSamples, SweepSource, outlier_cut, refine, refine_with,
};

pub use simulate::{
    fitted_axes, noisy_leg_scores, round_trip_error, simulate_identification,
    simulated_axes_and_tool, test_plan,
};

pub use sweeps::{SPAN_RATIO, SweepInput, refine_sweeps};

pub use assemble::limit_sweep;
pub use axes::{axis_checks, axis_rejected_lines};
pub use report::{differences_json, effective_parameters, leg_document, parameter_differences};
pub use trunk::{Rectangle, fit_rectangle};

/// The measured tool point (mean of its samples) with the 1-sigma uncertainty of the mean
/// per coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolPoint {
    /// Position (m).
    pub point: Vector3<f64>,
    /// 1-sigma per coordinate (m).
    pub sigma: f64,
}

impl ToolPoint {
    /// The mean of repeated measurements and its standard error (0 for one sample).
    pub fn from_samples(samples: &[Vector3<f64>]) -> Result<Self> {
        let n = samples.len();
        if n == 0 {
            return Err(Error::geometry("the tool point table has no rows"));
        }
        let mean = samples.iter().sum::<Vector3<f64>>() / n as f64;
        let var = if n > 1 {
            samples
                .iter()
                .map(|p| (p - mean).norm_squared())
                .sum::<f64>()
                / (3 * (n - 1)) as f64
        } else {
            0.0
        };
        Ok(ToolPoint {
            point: mean,
            sigma: (var / n as f64).sqrt(),
        })
    }
}

/// An identified leg: DH chain with base (DH frame 0 in the measurement frame) and tool.
#[derive(Debug, Clone, PartialEq)]
pub struct Identified {
    /// The leg.
    pub leg: Leg,
    /// One report per joint.
    pub links: Vec<LinkReport>,
    /// 1-sigma of (a m, alpha rad, b m, theta rad, beta rad) per joint, propagated from the
    /// fits.
    pub sigmas: Vec<[f64; 5]>,
    /// The proximal joint centre: the fitted point of axis 1 (m).
    pub proximal_centre: Vector3<f64>,
}

/// Identifies a leg's DH table from its ordered axes, the tool point and the home joint values
/// (the values every joint was locked at while the others were swept).
pub fn identify_leg(
    name: &str,
    joint_names: &[String],
    axes: &[Axis],
    tool: &ToolPoint,
    home: &[f64],
) -> Result<Identified> {
    let n = axes.len();
    if n == 0 {
        return Err(Error::geometry("no joint axes given"));
    }
    if joint_names.len() != n || home.len() != n {
        return Err(Error::geometry(format!(
            "{n} axes, {} joint names and {} home values: give one of each per joint",
            joint_names.len(),
            home.len()
        )));
    }
    for (i, a) in axes.iter().enumerate() {
        if (a.direction.norm() - 1.0).abs() > 1e-6 {
            return Err(Error::geometry(format!(
                "axis {} direction has length {}, expected a unit vector",
                i + 1,
                a.direction.norm()
            )));
        }
    }
    let (leg, links, decisions) = construct(
        name,
        joint_names,
        axes,
        &tool.point,
        home,
        None,
        EXTENT_FACTOR,
    );
    let sigmas = propagate(name, joint_names, axes, tool, home, &decisions)?;
    Ok(Identified {
        leg,
        links,
        sigmas,
        proximal_centre: axes[0].point,
    })
}

/// The joint axes of `leg` (base in the measurement frame) at the joint values `home`, with
/// the uncertainties of `like` (the fitted axes they refine) and their points moved onto the
/// refined lines, and its tool point: what
/// [`identify_leg`] needs to write a refined leg in the same conventions as the geometric one.
pub fn axes_of(leg: &Leg, home: &[f64], like: &[Axis]) -> (Vec<Axis>, Vector3<f64>) {
    let mut frames = Vec::new();
    fk::frames(leg, home, Frame::Trunk, &mut frames);
    let axes = like
        .iter()
        .zip(&frames)
        .map(|(a, f)| {
            // The point of the refined line nearest the fitted one (for a revolute axis, the
            // circle centre's foot), so that frame 0 follows the same rule.
            let d = f.rotation * Vector3::z();
            let o = f.translation.vector;
            Axis {
                direction: d,
                point: o + (a.point - o).dot(&d) * d,
                ..*a
            }
        })
        .collect();
    let tool = frames
        .last()
        .map_or(Vector3::zeros(), |f| f.translation.vector);
    (axes, tool)
}

/// [`identify_leg`] of a refined leg (base in the measurement frame), in the conventions of
/// the geometric identification from `axes` (frame 0, x axes, offsets): its axes at `home`
/// with the uncertainties of the fits, its tool point with the measured one's.
pub fn identify_refined(
    name: &str,
    joint_names: &[String],
    axes: &[Axis],
    tool: &ToolPoint,
    home: &[f64],
    refined: &Leg,
) -> Result<Identified> {
    let (lines, point) = axes_of(refined, home, axes);
    let tool = ToolPoint { point, ..*tool };
    identify_leg(name, joint_names, &lines, &tool, home)
}

/// Linear propagation by central differences: each axis tilted, shifted across and along by
/// its 1-sigma (split over two perpendicular components), the tool point by its sigma per axis.
fn propagate(
    name: &str,
    joint_names: &[String],
    axes: &[Axis],
    tool: &ToolPoint,
    home: &[f64],
    decisions: &[Decision],
) -> Result<Vec<[f64; 5]>> {
    let n = axes.len();
    let mut var = vec![[0.0; 5]; n];
    let params = |l: &Leg| -> Vec<[f64; 5]> {
        l.joints
            .iter()
            .filter_map(Joint::dh)
            .map(|d| [d.a, d.alpha, d.b, d.theta, d.beta])
            .collect()
    };
    let mut add = |plus: &Leg, minus: &Leg| {
        let (p, m) = (params(plus), params(minus));
        for i in 0..n {
            for k in 0..5 {
                let mut d = p[i][k] - m[i][k];
                if k % 2 == 1 || k == 4 {
                    d = wrap_pi(d);
                }
                var[i][k] += (0.5 * d).powi(2);
            }
        }
    };
    let h = std::f64::consts::FRAC_1_SQRT_2;
    for i in 0..n {
        let a = axes[i];
        let t1 = any_perpendicular(&a.direction);
        let t2 = a.direction.cross(&t1);
        // (tilt or shift, unit vector, 1-sigma amount)
        let mut steps = Vec::new();
        for t in [t1, t2] {
            steps.push((true, t, a.direction_sigma * h));
            if a.kind == JointKind::Revolute {
                steps.push((false, t, a.position_sigma * h));
            }
        }
        steps.push((false, a.direction, a.along_sigma));
        for &(tilt, v, amount) in &steps {
            let mut plus = axes.to_vec();
            let mut minus = axes.to_vec();
            for (ax, sign) in [(&mut plus[i], 1.0), (&mut minus[i], -1.0)] {
                if tilt {
                    ax.direction = (ax.direction + sign * amount * v).normalize();
                } else {
                    ax.point += sign * amount * v;
                }
            }
            let (lp, _, _) = construct(
                name,
                joint_names,
                &plus,
                &tool.point,
                home,
                Some(decisions),
                EXTENT_FACTOR,
            );
            let (lm, _, _) = construct(
                name,
                joint_names,
                &minus,
                &tool.point,
                home,
                Some(decisions),
                EXTENT_FACTOR,
            );
            add(&lp, &lm);
        }
    }
    for k in 0..3 {
        let mut e = Vector3::zeros();
        e[k] = tool.sigma;
        let (lp, _, _) = construct(
            name,
            joint_names,
            axes,
            &(tool.point + e),
            home,
            Some(decisions),
            EXTENT_FACTOR,
        );
        let (lm, _, _) = construct(
            name,
            joint_names,
            axes,
            &(tool.point - e),
            home,
            Some(decisions),
            EXTENT_FACTOR,
        );
        add(&lp, &lm);
    }
    Ok(var.into_iter().map(|v| v.map(|x: f64| x.sqrt())).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_parallel_axes_get_hayatis_beta_and_keep_their_place() {
        // Axes 0.01 deg apart (inside 3 sigma of their fits): their common normal lies 1.7 km
        // away; the chain must neither go there nor turn the axes parallel.
        let tilt = 0.01f64.to_radians();
        let axis = |p: Vector3<f64>, d: Vector3<f64>| Axis {
            kind: JointKind::Revolute,
            direction: d.normalize(),
            point: p,
            direction_sigma: 0.05f64.to_radians(),
            position_sigma: 1e-3,
            along_sigma: 1e-3,
        };
        let axes = [
            axis(Vector3::zeros(), Vector3::z()),
            axis(Vector3::new(0.3, 0.0, 0.1), Vector3::new(tilt, 0.0, 1.0)),
            axis(Vector3::new(0.3, 0.2, 0.1), Vector3::new(-tilt, 0.0, -1.0)),
        ];
        let tool = ToolPoint {
            point: Vector3::new(0.5, 0.3, 0.2),
            sigma: 1e-4,
        };
        let names: Vec<String> = ["q1", "q2", "q3"].map(String::from).to_vec();
        let id = identify_leg("l", &names, &axes, &tool, &[0.0; 3]).unwrap();
        assert_eq!(id.links[0].case, NormalCase::Parallel);
        assert_eq!(id.links[1].case, NormalCase::Antiparallel);
        let e = extent(&axes, &tool.point);
        for j in &id.leg.joints {
            let d = j.dh().unwrap();
            assert!(d.a.abs() <= 2.0 * e && d.b.abs() <= 2.0 * e, "{j:?}");
        }
        let d0 = id.leg.joints[0].dh().unwrap();
        // Axis 2 crosses the plane z = 0 at x = 0.3 - 0.1 tilt; its tilt is all in beta.
        assert!((d0.a.abs() - (0.3 - 0.1 * tilt)).abs() < 1e-12, "{d0:?}");
        assert!((d0.beta.abs() - tilt.atan()).abs() < 1e-12 && d0.alpha.abs() < 1e-12);
        assert_eq!(d0.b, 0.0);
        // At home every frame z axis runs along its fitted axis, through its fitted point.
        let mut frames = Vec::new();
        fk::frames(&id.leg, &[0.0; 3], Frame::Trunk, &mut frames);
        for (f, a) in frames.iter().zip(&axes) {
            let z = f.rotation * Vector3::z();
            let w = a.point - f.translation.vector;
            assert!((z - a.direction).norm() < 1e-12, "{z} vs {}", a.direction);
            assert!((w - w.dot(&z) * z).norm() < 1e-12);
        }
        let p = frames.last().unwrap().translation.vector;
        assert!((p - tool.point).norm() < 1e-12);
        assert!(id.sigmas[0][4] > 0.0);
    }
}
