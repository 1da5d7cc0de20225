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
mod refine;
mod simulate;
mod sweeps;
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

/// What `fit-joint` found about the axis of `joint` in the document `value` read from `file`:
/// its verdict (`ok`, `warn`, or `unchecked` for a document without `checks`), its warnings and
/// the rows it rejected, as an entry of a leg report's `axes`.
pub fn axis_checks(file: &str, joint: &str, value: &Value) -> Value {
    let checks = value.get("checks");
    let verdict = checks
        .and_then(|c| c.get("verdict"))
        .and_then(Value::as_str)
        .unwrap_or("unchecked");
    let warnings = checks
        .and_then(|c| c.get("warnings"))
        .cloned()
        .unwrap_or_else(|| Value::Array(Vec::new()));
    serde_json::json!({
        "file": file,
        "joint": joint,
        "verdict": verdict,
        "warnings": warnings,
        "rejected_lines": axis_rejected_lines(value),
    })
}

/// The input lines a `tarantula-joint-axis/1` document lists as rejected by `fit-joint`
/// (`rejected_lines`; none when absent).
pub fn axis_rejected_lines(value: &Value) -> Vec<u64> {
    value
        .get("rejected_lines")
        .and_then(Value::as_array)
        .map(|a| a.iter().filter_map(Value::as_u64).collect())
        .unwrap_or_default()
}

impl From<&AxisFit> for Axis {
    fn from(f: &AxisFit) -> Self {
        Axis {
            kind: f.kind,
            direction: f.direction,
            point: f.point,
            direction_sigma: f.direction_sigma,
            position_sigma: f.position_sigma,
            along_sigma: f.along_sigma,
        }
    }
}

/// Diagnostic keys of a joint-axis document that `extract-dh` does not need.
const AXIS_DIAGNOSTICS: &[&str] = &[
    "source",
    "kind_reason",
    "radius_m",
    "radius_sigma_m",
    "arc_span_deg",
    "stroke_m",
    "n_points",
    "n_used",
    "rms_residual_m",
    "max_residual_m",
    "noise_sigma_m",
    "singular_values_m",
    "plane",
    "sign_from",
    "rejected_lines",
    "orientation_noise_sigma_deg",
    "rotation_span_deg",
    "joint_span_deg",
    "joint_span_m",
    "checks",
    "lost_rows",
];

impl Axis {
    /// Reads a `tarantula-joint-axis/1` document (what `fit-joint` writes); `file` names it.
    pub fn from_json(file: &str, value: Value) -> Result<Axis> {
        let mut f = Fields::new(file, "", value)?;
        let format = f.string("format")?;
        if format != fit::AXIS_FORMAT {
            return Err(f.error(
                "format",
                format!("expected \"{}\", found \"{format}\"", fit::AXIS_FORMAT),
            ));
        }
        let kind = match f.string("kind")?.as_str() {
            "revolute" => JointKind::Revolute,
            "prismatic" => JointKind::Prismatic,
            other => {
                return Err(f.error(
                    "kind",
                    format!("expected \"revolute\" or \"prismatic\", found \"{other}\""),
                ));
            }
        };
        let direction = match f.take("direction") {
            Some(v) => vector3(&f, "direction", &v)?,
            None => return Err(f.error("direction", "missing key (a unit vector [x, y, z])")),
        };
        let norm = direction.norm();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(f.error(
                "direction",
                format!("expected a unit vector, its length is {norm}"),
            ));
        }
        let point = f
            .opt_quantity_array("point", Quantity::Length)?
            .ok_or_else(|| f.error("point_m", "missing key (a point [x, y, z] on the axis)"))?;
        if point.len() != 3 {
            return Err(f.error(
                "point_m",
                format!("expected 3 numbers, found {}", point.len()),
            ));
        }
        let direction_sigma = f.quantity("direction_sigma", Quantity::Angle)?;
        let position_sigma = f.quantity("position_sigma", Quantity::Length)?;
        let along_sigma = f
            .opt_quantity("along_sigma", Quantity::Length)?
            .unwrap_or(0.0);
        for (key, v) in [
            ("direction_sigma_deg", direction_sigma),
            ("position_sigma_m", position_sigma),
            ("along_sigma_m", along_sigma),
        ] {
            if v < 0.0 {
                return Err(f.error(key, "an uncertainty must not be negative"));
            }
        }
        for k in AXIS_DIAGNOSTICS {
            f.take(k);
        }
        f.finish()?;
        Ok(Axis {
            kind,
            direction: direction / norm,
            point: Vector3::new(point[0], point[1], point[2]),
            direction_sigma,
            position_sigma,
            along_sigma,
        })
    }
}

fn vector3(f: &Fields<'_>, key: &str, v: &Value) -> Result<Vector3<f64>> {
    let items = v
        .as_array()
        .filter(|a| a.len() == 3)
        .ok_or_else(|| f.error(key, "expected an array of 3 numbers"))?;
    let mut out = Vector3::zeros();
    for (o, x) in out.iter_mut().zip(items) {
        *o = x
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| f.error(key, "expected an array of 3 finite numbers"))?;
    }
    Ok(out)
}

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

/// The least-squares rectangle through four corner points.
#[derive(Debug, Clone, PartialEq)]
pub struct Rectangle {
    /// Centre (the centroid) (m).
    pub centre: Vector3<f64>,
    /// Columns: x (from the left corners 1, 4 to the right ones 2, 3), y (from the rear corners
    /// 3, 4 to the front ones 1, 2), z = x cross y.
    pub rotation: Rotation3<f64>,
    /// Side along y (m): the trunk length lt.
    pub length: f64,
    /// Side along x (m): the trunk breadth dt.
    pub breadth: f64,
    /// Distance of each corner from its fitted corner (m).
    pub residuals: [f64; 4],
    /// Signed distance of each corner from the rectangle's plane (m).
    pub out_of_plane: [f64; 4],
}

impl Rectangle {
    /// The rectangle's frame (centre, x right, y forward, z up) as a pose.
    pub fn frame(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.centre),
            UnitQuaternion::from_rotation_matrix(&self.rotation),
        )
    }

    /// RMS of the corner residuals (m).
    pub fn rms(&self) -> f64 {
        (self.residuals.iter().map(|r| r * r).sum::<f64>() / 4.0).sqrt()
    }
}

/// Corner signs (x, y) of legs 1 (front left), 2 (front right), 3 (rear right), 4 (rear left).
const CORNERS: [(f64, f64); 4] = [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)];

/// Fits the rectangle (centre, rotation, sides) minimising the squared corner distances to the
/// four points, given in the order front left, front right, rear right, rear left.
pub fn fit_rectangle(p: &[Vector3<f64>; 4]) -> Result<Rectangle> {
    let centre = p.iter().sum::<Vector3<f64>>() / 4.0;
    let d: Vec<Vector3<f64>> = p.iter().map(|q| q - centre).collect();
    // Start: sides from the midpoints of opposite sides.
    let ys = 0.5 * ((d[0] + d[1]) - (d[2] + d[3]));
    let xs = 0.5 * ((d[1] + d[2]) - (d[0] + d[3]));
    let (mut length, mut breadth) = (ys.norm(), xs.norm());
    let scale = d.iter().map(|v| v.norm()).fold(0.0, f64::max);
    if length <= 1e-9 * (1.0 + scale) || breadth <= 1e-9 * (1.0 + scale) {
        return Err(Error::geometry(format!(
            "the four corners do not span a rectangle: sides {length:.3e} m and {breadth:.3e} m"
        )));
    }
    let mut rotation = Rotation3::identity();
    for _ in 0..100 {
        let m: Matrix3<f64> = (0..4)
            .map(|k| {
                let c = Vector3::new(
                    CORNERS[k].0 * 0.5 * breadth,
                    CORNERS[k].1 * 0.5 * length,
                    0.0,
                );
                d[k] * c.transpose()
            })
            .sum();
        // Planar corners: complete the rank-2 correlation with x cross y.
        let svd = m.svd(true, true);
        let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
            return Err(Error::geometry("the rectangle fit failed (SVD)"));
        };
        let mut r = u * vt;
        if r.determinant() < 0.0 {
            let mut u = u;
            let k = (0..3)
                .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
                .unwrap_or(2);
            u.column_mut(k).neg_mut();
            r = u * vt;
        }
        rotation = Rotation3::from_matrix_unchecked(r);
        let local: Vec<Vector3<f64>> = d.iter().map(|v| rotation.inverse() * v).collect();
        let b = 0.5 * (0..4).map(|k| CORNERS[k].0 * local[k].x).sum::<f64>();
        let l = 0.5 * (0..4).map(|k| CORNERS[k].1 * local[k].y).sum::<f64>();
        let done = (b - breadth).abs() < 1e-15 * scale && (l - length).abs() < 1e-15 * scale;
        (breadth, length) = (b, l);
        if done {
            break;
        }
    }
    if length <= 0.0 || breadth <= 0.0 {
        return Err(Error::geometry(
            "the corners are not in the order front left, front right, rear right, rear left (legs 1, 2, 3, 4)",
        ));
    }
    let mut residuals = [0.0; 4];
    let mut out_of_plane = [0.0; 4];
    for k in 0..4 {
        let c = Vector3::new(
            CORNERS[k].0 * 0.5 * breadth,
            CORNERS[k].1 * 0.5 * length,
            0.0,
        );
        residuals[k] = (d[k] - rotation * c).norm();
        out_of_plane[k] = (rotation.inverse() * d[k]).z;
    }
    Ok(Rectangle {
        centre,
        rotation,
        length,
        breadth,
        residuals,
        out_of_plane,
    })
}

/// The DH parameters of a leg's standard-DH joints with a pure-z tool translation folded into
/// the last b, so that legs whose last frames differ only by where along the last axis they sit
/// compare equal.
pub fn effective_parameters(leg: &Leg) -> Vec<[f64; 4]> {
    let mut p: Vec<[f64; 4]> = leg
        .joints
        .iter()
        .filter_map(Joint::dh)
        .map(|d| [d.a, d.alpha, d.b, d.theta])
        .collect();
    let t = leg.tool().translation.vector;
    let pure_z = leg.tool().rotation.angle() < 1e-12 && t.x.hypot(t.y) < 1e-12;
    if let (true, Some(last)) = (pure_z, p.last_mut()) {
        last[2] += t.z;
    }
    p
}

/// Identified minus nominal (a m, alpha rad, b m, theta rad) per joint, angles wrapped, with
/// tool offsets along the last axis folded into the last b (see [`effective_parameters`]).
pub fn parameter_differences(identified: &Leg, nominal: &Leg) -> Result<Vec<[f64; 4]>> {
    if identified.joints.len() != nominal.joints.len() {
        return Err(Error::geometry(format!(
            "the identified leg has {} joints, the nominal leg '{}' has {}",
            identified.joints.len(),
            nominal.name,
            nominal.joints.len()
        )));
    }
    let nominal = &nominal.to_standard(crate::model::EXACT)?;
    let (pi, pn) = (
        effective_parameters(identified),
        effective_parameters(nominal),
    );
    Ok(pi
        .iter()
        .zip(&pn)
        .map(|(a, b)| {
            [
                a[0] - b[0],
                wrap_pi(a[1] - b[1]),
                a[2] - b[2],
                wrap_pi(a[3] - b[3]),
            ]
        })
        .collect())
}

/// A `tarantula-leg/1` document of an identified leg (loadable by `fk --model`), with the
/// per-link report, the propagated 1-sigma of every DH parameter and `extra` report entries.
pub fn leg_document(
    id: &Identified,
    wheel_radius: f64,
    tool: &ToolPoint,
    extra: serde_json::Map<String, Value>,
) -> Value {
    let links: Vec<Value> = id
        .leg
        .joints
        .iter()
        .zip(&id.links)
        .zip(&id.sigmas)
        .map(|((j, l), s)| {
            let mut v = serde_json::json!({
                "joint": j.name,
                "kind": j.kind.name(),
                "normal": l.case.name(),
                "angle_deg": to_deg(l.angle),
                "distance_m": l.distance,
                "placed": l.placed,
                "note": l.note,
                "a_sigma_m": s[0],
                "alpha_sigma_deg": to_deg(s[1]),
                "b_sigma_m": s[2],
                "theta_sigma_deg": to_deg(s[3]),
            });
            if is_hayati(l.case) {
                v["beta_sigma_deg"] = to_deg(s[4]).into();
            }
            v
        })
        .collect();
    let mut report = serde_json::Map::new();
    report.insert("dh_convention".into(), "standard".into());
    report.insert(
        "proximal_centre_m".into(),
        id.proximal_centre.as_slice().to_vec().into(),
    );
    report.insert("tool_point_m".into(), tool.point.as_slice().to_vec().into());
    report.insert("tool_sigma_m".into(), tool.sigma.into());
    report.insert("links".into(), links.into());
    report.extend(extra);
    let mut doc = serde_json::json!({
        "format": crate::model::LEG_FORMAT,
        "wheel_radius_m": wheel_radius,
        "notes": "identified from joint-axis fits by common normals (standard DH), with Hayati's beta (b = 0) where successive axes are nearly parallel and their common normal would lie beyond 2 x the extent of the measured geometry; conventions per link in report.links",
    });
    if let (Some(d), Value::Object(l)) = (doc.as_object_mut(), crate::model::leg_json(&id.leg)) {
        d.extend(l);
        d.insert("report".into(), Value::Object(report));
    }
    doc
}

/// The differences from a nominal leg as JSON: per joint da_m, dalpha_deg, db_m, dtheta_deg
/// (and, with `sigmas`, each difference in units of the identified 1-sigma; `dbeta_deg` where
/// either leg has Hayati's beta).
pub fn differences_json(
    identified: &Leg,
    nominal: &Leg,
    sigmas: Option<&[[f64; 5]]>,
) -> Result<Value> {
    let d = parameter_differences(identified, nominal)?;
    let rows: Vec<Value> = d
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut v = serde_json::json!({
                "joint": identified.joints[i].name,
                "da_m": r[0],
                "dalpha_deg": to_deg(r[1]),
                "db_m": r[2],
                "dtheta_deg": to_deg(r[3]),
            });
            let beta = |l: &Leg| l.joints[i].dh().map_or(0.0, |d| d.beta);
            let (bi, bn) = (beta(identified), beta(nominal));
            if bi != 0.0 || bn != 0.0 {
                v["dbeta_deg"] = to_deg(wrap_pi(bi - bn)).into();
            }
            if let Some(s) = sigmas {
                let z: Vec<Value> = (0..4)
                    .map(|k| {
                        if s[i][k] > 0.0 {
                            (r[k] / s[i][k]).into()
                        } else {
                            Value::Null
                        }
                    })
                    .collect();
                v["in_sigmas_a_alpha_b_theta"] = z.into();
            }
            v
        })
        .collect();
    Ok(serde_json::json!({
        "leg": nominal.name,
        "note": "identified minus nominal; a tool offset along the last axis is folded into the last b",
        "joints": rows,
    }))
}

impl Rectangle {
    /// The fit as a `tarantula-trunk/1` report.
    pub fn to_json(&self) -> Value {
        let m = self.rotation.matrix();
        serde_json::json!({
            "format": "tarantula-trunk/1",
            "length_m": self.length,
            "breadth_m": self.breadth,
            "centre_m": self.centre.as_slice(),
            "rotation": (0..3).map(|i| (0..3).map(|j| m[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "residuals_m": self.residuals,
            "rms_residual_m": self.rms(),
            "out_of_plane_m": self.out_of_plane,
            "corners": "legs 1, 2, 3, 4 = front left, front right, rear right, rear left; x right, y forward, z = x cross y",
        })
    }
}

/// A trajectory through a model's joint space: `steps + 1` rows (global joint order) moving
/// every independent joint linearly from its lower to its upper limit (0 when unbounded),
/// the constraints filling the coupled ones (psi = 0).
pub fn limit_sweep(model: &crate::model::Model, steps: usize) -> Vec<Vec<f64>> {
    let n = model.joint_count();
    (0..=steps)
        .map(|k| {
            let s = k as f64 / steps.max(1) as f64;
            let mut q: Vec<f64> = (0..n)
                .map(|j| {
                    let jt = model.joint(j);
                    if jt.min.is_finite() && jt.max.is_finite() {
                        jt.min + s * (jt.max - jt.min)
                    } else {
                        0.0
                    }
                })
                .collect();
            model.apply_constraints(&mut q, 0.0);
            q
        })
        .collect()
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

    #[test]
    fn paper_trunk_rectangle() {
        let j = [
            Vector3::new(-0.7038, -1.8386, 0.1208),
            Vector3::new(-0.8728, -1.8400, 0.1219),
            Vector3::new(-0.8693, -2.1265, 0.1205),
            Vector3::new(-0.6994, -2.1242, 0.1205),
        ];
        let r = fit_rectangle(&j).unwrap();
        assert!((r.length - 0.28608).abs() < 5e-6, "{}", r.length);
        assert!((r.breadth - 0.16946).abs() < 5e-6, "{}", r.breadth);
        assert!(r.rms() < 3e-3);
    }

    #[test]
    fn exact_rectangle_is_recovered() {
        let rot = Rotation3::from_euler_angles(0.3, -0.2, 1.1);
        let c = Vector3::new(1.0, 2.0, 3.0);
        let p = CORNERS.map(|(sx, sy)| c + rot * Vector3::new(sx * 0.1, sy * 0.25, 0.0));
        let r = fit_rectangle(&p).unwrap();
        assert!((r.length - 0.5).abs() < 1e-12 && (r.breadth - 0.2).abs() < 1e-12);
        assert!((r.rotation.matrix() - rot.matrix()).amax() < 1e-12);
        let swapped = [p[0], p[2], p[1], p[3]];
        assert!(fit_rectangle(&swapped).is_err());
    }
}
