//! Whole-leg refinement: after the geometric extraction, every parameter of the leg (DH link
//! parameters with the joint zero offsets, beta in place of b in Hayati's links, base pose, the measured marker's place and, with
//! orientations, its rotation in the last frame, and the tool point) adjusted to every sample
//! of every sweep at once by Levenberg–Marquardt on the weighted position (and orientation)
//! residuals. The covariance comes from the weighted Jacobian's SVD; the directions it does not
//! constrain (one-joint-at-a-time sweeps leave some) are named instead of given a sigma.

use crate::dh::{Dh, Joint, JointKind, Link};
use crate::error::{Error, Result};
use crate::fit::nearest_rotation;
use crate::fk::{self, Frame};
use crate::model::Leg;
use crate::units::{to_deg, wrap_pi};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn, Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rayon::prelude::*;

/// A singular value below this fraction of the largest marks a combination of parameters the
/// sweeps do not determine.
pub const UNIDENTIFIABLE: f64 = 1e-6;
/// Rounds of re-estimating the noise levels.
const ROUNDS: usize = 4;
/// The share of the data sets of good samples in which one good sample is rejected: each
/// sample's position and rotation residuals are cut where a good one exceeds the cut with
/// probability this over the number of tests (at most [`CUT_P_MAX`]).
pub const FALSE_REJECTIONS: f64 = 0.1;
/// The largest per-test probability of the cut (3.85 sigmas), for small data sets.
pub const CUT_P_MAX: f64 = 0.002;

/// The outlier cut (in noise sigmas of a 3-component residual's norm) for `tests` residuals
/// and its per-test probability: the square root of the chi-square (3 dof) quantile a good
/// residual exceeds with probability [`FALSE_REJECTIONS`] / `tests` (at most
/// [`CUT_P_MAX`]).
pub fn outlier_cut(tests: usize) -> (f64, f64) {
    let p = (FALSE_REJECTIONS / tests.max(1) as f64).min(CUT_P_MAX);
    (crate::fit::chi2_quantile_upper(p, 3.0).sqrt(), p)
}

/// The median of the norm of a 3-component residual, in sigmas per component (Maxwell).
const MAXWELL_MEDIAN: f64 = 1.538_172;
/// At most this many rounds of rejecting outliers and solving again.
const OUTLIER_ROUNDS: usize = 10;

/// How the refinement treats its samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineOptions {
    /// Reject the samples whose residual is beyond [`outlier_cut`] noise sigmas and solve again
    /// (default); `false` keeps every sample (plain least squares).
    pub reject: bool,
    /// The position noise per coordinate (m) the user states: the weights, the outlier cut
    /// and the chi-square tests use it; `None` estimates it from the residuals.
    pub noise_m: Option<f64>,
    /// The orientation noise per axis (rad) the user states, likewise.
    pub rotation_noise_rad: Option<f64>,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            reject: true,
            noise_m: None,
            rotation_noise_rad: None,
        }
    }
}

/// One sweep: joint `joint` moved through `values` (SI), the others at home.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSamples {
    /// Index of the moving joint.
    pub joint: usize,
    /// Its values (rad or m).
    pub values: Vec<f64>,
    /// The measured marker positions (m).
    pub points: Vec<Vector3<f64>>,
    /// The measured marker orientations, when the sweep has them.
    pub rotations: Option<Vec<UnitQuaternion<f64>>>,
}

/// One refined parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Name, e.g. `theta1.alpha_rad`, `base.x_m`.
    pub name: String,
    /// Value from the geometric extraction (SI; base and marker rotations are increments).
    pub start: f64,
    /// Refined value (SI).
    pub value: f64,
    /// 1-sigma (SI); `None` when the parameter is part of an unidentifiable combination.
    pub sigma: Option<f64>,
}

/// A combination of parameters the sweeps cannot identify.
#[derive(Debug, Clone, PartialEq)]
pub struct Combination {
    /// Its singular value relative to the largest.
    pub ratio: f64,
    /// The terms (parameter name, coefficient) with |coefficient| >= 0.1, largest first.
    pub terms: Vec<(String, f64)>,
}

/// The refined leg with its diagnostics.
#[derive(Debug, Clone)]
pub struct Refinement {
    /// The refined leg (standard DH, base in the measurement frame, tool = the tool point).
    pub leg: Leg,
    /// Every parameter.
    pub parameters: Vec<Parameter>,
    /// The unidentifiable combinations.
    pub unidentifiable: Vec<Combination>,
    /// RMS position residual per sweep (m), then of the tool samples.
    pub sweep_rms: Vec<f64>,
    /// RMS orientation residual angle per sweep (rad), where the sweep has orientations.
    pub sweep_rotation_rms: Vec<Option<f64>>,
    /// Position noise per coordinate estimated from the residuals (m).
    pub noise: f64,
    /// Orientation noise per axis estimated from the residuals (rad), with orientations.
    pub rotation_noise: Option<f64>,
    /// Per sweep, then for the tool samples, the indices of the samples rejected as outliers.
    pub rejected: Vec<Vec<usize>>,
    /// How many samples there were in all (sweeps and tool).
    pub samples: usize,
    /// The extent of the measured geometry (m) the refined offsets are bounded by.
    pub extent: f64,
    /// Per joint: whether its link was refined in Hayati's form, and why in that form.
    pub forms: Vec<(bool, String)>,
    /// The self-checks of the refinement.
    pub checks: Vec<Check>,
    /// Per sweep, then for the tool samples, the input line of each sample (for the report).
    lines: Option<Vec<Vec<u64>>>,
    /// Per sweep, then for the tool samples, how many samples.
    sizes: Vec<usize>,
    /// Per sweep, the index of its joint.
    sweep_joints: Vec<usize>,
    /// Per sweep, where it came from, when known.
    sources: Option<Vec<SweepSource>>,
    /// The options it ran with.
    options: RefineOptions,
    /// The outlier cut (sigmas), its per-test probability and the number of tests.
    cut: (f64, f64, usize),
    covariance: DMatrix<f64>,
    model: Parameterization,
    x: DVector<f64>,
}

/// Where a sweep of the refinement came from, for the report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepSource {
    /// The sweep table.
    pub file: String,
    /// The axis document given at its position.
    pub axis_file: String,
    /// The input lines `fit-joint` rejected (left out before the refinement).
    pub fit_joint_rejected_lines: Vec<u64>,
}

/// How the parameter vector maps to legs.
#[derive(Debug, Clone)]
struct Parameterization {
    start: Leg,
    /// Per joint: Hayati's link (beta refined, b fixed at its start) rather than plain DH.
    hayati: Vec<bool>,
    rotations: bool,
    marker_rotation: UnitQuaternion<f64>,
}

const BASE: usize = 6;

impl Parameterization {
    fn joints(&self) -> usize {
        self.start.joints.len()
    }

    fn len(&self) -> usize {
        BASE + 4 * self.joints() + 6 + if self.rotations { 3 } else { 0 }
    }

    fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = ["x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad"]
            .iter()
            .map(|c| format!("base.{c}"))
            .collect();
        for (j, &h) in self.start.joints.iter().zip(&self.hayati) {
            let third = if h { "beta_rad" } else { "b_m" };
            for p in ["a_m", "alpha_rad", third, "theta_rad"] {
                v.push(format!("{}.{p}", j.name));
            }
        }
        for c in ["x_m", "y_m", "z_m"] {
            v.push(format!("marker.{c}"));
        }
        for c in ["x_m", "y_m", "z_m"] {
            v.push(format!("tool.{c}"));
        }
        if self.rotations {
            for c in ["rx_rad", "ry_rad", "rz_rad"] {
                v.push(format!("marker.{c}"));
            }
        }
        v
    }

    /// The start vector: the geometric leg's parameters, a marker place and the tool point.
    fn start_vector(&self, marker: &Vector3<f64>) -> DVector<f64> {
        let mut x = DVector::zeros(self.len());
        for (i, j) in self.start.joints.iter().enumerate() {
            let d = model_dh(j);
            let third = if self.hayati[i] { d.beta } else { d.b };
            for (k, v) in [d.a, d.alpha, third, d.theta].into_iter().enumerate() {
                x[BASE + 4 * i + k] = v;
            }
        }
        let m = BASE + 4 * self.joints();
        let t = self.start.tool().translation.vector;
        for k in 0..3 {
            x[m + k] = marker[k];
            x[m + 3 + k] = t[k];
        }
        x
    }

    /// (the leg measuring the marker, the leg ending at the tool point).
    fn legs(&self, x: &DVector<f64>) -> (Leg, Leg) {
        let b0 = self.start.base();
        let base = Isometry3::from_parts(
            Translation3::from(b0.translation.vector + Vector3::new(x[0], x[1], x[2])),
            UnitQuaternion::from_scaled_axis(Vector3::new(x[3], x[4], x[5])) * b0.rotation,
        );
        let joints: Vec<Joint> = self
            .start
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let p = |k: usize| x[BASE + 4 * i + k];
                let (b, beta) = if self.hayati[i] {
                    (model_dh(j).b, p(2))
                } else {
                    (p(2), 0.0)
                };
                j.relinked(Link::Standard(Dh {
                    a: p(0),
                    alpha: p(1),
                    b,
                    theta: p(3),
                    beta,
                }))
            })
            .collect();
        let m = BASE + 4 * self.joints();
        let v = |k: usize| Vector3::new(x[k], x[k + 1], x[k + 2]);
        let rot = if self.rotations {
            self.marker_rotation * UnitQuaternion::from_scaled_axis(v(m + 6))
        } else {
            UnitQuaternion::identity()
        };
        let marker = Isometry3::from_parts(Translation3::from(v(m)), rot);
        let tool = Isometry3::translation(x[m + 3], x[m + 4], x[m + 5]);
        let name = self.start.name.clone();
        (
            Leg::new(name.clone(), base, marker, joints.clone()),
            Leg::new(name, base, tool, joints),
        )
    }
}

/// The data and the weights of the least-squares problem.
struct Problem<'a> {
    model: &'a Parameterization,
    home: &'a [f64],
    sweeps: &'a [SweepSamples],
    tool: &'a [Vector3<f64>],
    /// 1 / sigma of positions and orientations.
    weights: [f64; 2],
    /// Which residual rows are orientations (see [`Problem::rotation_rows`]).
    is_rotation: Vec<bool>,
    /// The sample of each residual row (sweep samples in order, then the tool samples).
    row_sample: Vec<usize>,
    /// Which samples take part (the others are outliers, their rows weighted 0).
    active: Vec<bool>,
    /// The noise levels the user stated (positions, orientations).
    stated: [Option<f64>; 2],
    x: DVector<f64>,
}

impl Problem<'_> {
    fn rows(&self) -> usize {
        let per = |s: &SweepSamples| s.points.len() * if s.rotations.is_some() { 6 } else { 3 };
        self.sweeps.iter().map(per).sum::<usize>() + 3 * self.tool.len()
    }

    /// Unweighted residuals: per sweep sample the position error (3) and, with orientations,
    /// the rotation error (3, rad); then the tool samples (3 each).
    fn raw(&self, x: &DVector<f64>) -> DVector<f64> {
        let (marker_leg, tool_leg) = self.model.legs(x);
        let mut r = Vec::with_capacity(self.rows());
        let mut q = self.home.to_vec();
        for s in self.sweeps {
            for (k, &v) in s.values.iter().enumerate() {
                q[s.joint] = v;
                let pose = fk::tool_pose(&marker_leg, &q, Frame::Trunk);
                r.extend((pose.translation.vector - s.points[k]).iter());
                if let Some(rots) = &s.rotations {
                    r.extend((pose.rotation.inverse() * rots[k]).scaled_axis().iter());
                }
            }
            q[s.joint] = self.home[s.joint];
        }
        let t = fk::tool_pose(&tool_leg, self.home, Frame::Trunk)
            .translation
            .vector;
        for p in self.tool {
            r.extend((t - p).iter());
        }
        DVector::from_vec(r)
    }

    /// How many samples per sweep, then of the tool.
    fn group_sizes(&self) -> Vec<usize> {
        self.sweeps
            .iter()
            .map(|s| s.points.len())
            .chain([self.tool.len()])
            .collect()
    }

    /// The outlier cut of these samples and its per-test probability (see [`outlier_cut`]):
    /// a position test per sample, and a rotation test per sample with orientations.
    fn cut(&self) -> (f64, f64, usize) {
        let rotations: usize = self
            .sweeps
            .iter()
            .filter(|s| s.rotations.is_some())
            .map(|s| s.points.len())
            .sum();
        let tests = self.samples() + rotations;
        let (c, p) = outlier_cut(tests);
        (c, p, tests)
    }

    /// Which rows are orientations, and the sample of each row.
    fn rotation_rows(&self) -> (Vec<bool>, Vec<usize>) {
        let mut v = Vec::with_capacity(self.rows());
        let mut at = Vec::with_capacity(self.rows());
        let mut k = 0;
        for s in self.sweeps {
            for _ in &s.values {
                v.extend([false; 3]);
                if s.rotations.is_some() {
                    v.extend([true; 3]);
                }
                at.resize(v.len(), k);
                k += 1;
            }
        }
        for _ in self.tool {
            v.extend([false; 3]);
            at.resize(v.len(), k);
            k += 1;
        }
        (v, at)
    }

    fn samples(&self) -> usize {
        self.sweeps.iter().map(|s| s.points.len()).sum::<usize>() + self.tool.len()
    }

    fn weighted(&self, x: &DVector<f64>) -> DVector<f64> {
        let mut r = self.raw(x);
        for ((v, &rot), &k) in r.iter_mut().zip(&self.is_rotation).zip(&self.row_sample) {
            *v *= if self.active[k] {
                self.weights[usize::from(rot)]
            } else {
                0.0
            };
        }
        r
    }

    /// Per sample the norm of its position residual and of its rotation residual (0 without).
    fn sample_norms(&self) -> Vec<[f64; 2]> {
        let r = self.raw(&self.x);
        let mut out = vec![[0.0; 2]; self.samples()];
        for ((v, &rot), &k) in r.iter().zip(&self.is_rotation).zip(&self.row_sample) {
            out[k][usize::from(rot)] += v * v;
        }
        for o in &mut out {
            *o = [o[0].sqrt(), o[1].sqrt()];
        }
        out
    }

    /// Least squares on the active samples, the noise levels re-estimated from their
    /// residuals over their share of the degrees of freedom (the weights set to them).
    fn solve(mut self) -> (Self, [f64; 2]) {
        let rotations = self.is_rotation.iter().any(|&r| r);
        let mut noise = [0.0; 2];
        for _ in 0..ROUNDS {
            let solver = LevenbergMarquardt::new().with_ftol(1e-14).with_xtol(1e-14);
            let (solved, _) = solver.minimize(self);
            self = solved;
            let r = self.raw(&self.x);
            let (mut ss, mut m) = ([0.0; 2], [0usize; 2]);
            for ((v, f), &k) in r.iter().zip(&self.is_rotation).zip(&self.row_sample) {
                if self.active[k] {
                    ss[usize::from(*f)] += v * v;
                    m[usize::from(*f)] += 1;
                }
            }
            let rank = identifiable_rank(&self.weighted_jacobian(&self.x));
            let share = 1.0 - rank as f64 / (m[0] + m[1]).max(1) as f64;
            let sigma = |k: usize| (ss[k] / (m[k] as f64 * share).max(1.0)).sqrt();
            let (p, o) = (sigma(0).max(1e-15), sigma(1).max(1e-15));
            // The weights: the stated noise where given, else the estimate.
            let (wp, wo) = (self.stated[0].unwrap_or(p), self.stated[1].unwrap_or(o));
            let settled = (wp - 1.0 / self.weights[0]).abs() <= 1e-3 * wp
                && (!rotations || (wo - 1.0 / self.weights[1]).abs() <= 1e-3 * wo);
            noise = [p, o];
            self.weights = [1.0 / wp, if rotations { 1.0 / wo } else { 1.0 }];
            if settled {
                break;
            }
        }
        (self, noise)
    }

    /// [`Problem::solve`], then outliers out and solved again until the set of outliers
    /// settles: a sample is an outlier when its position residual or its rotation residual
    /// is beyond [`outlier_cut`] times the noise, the first cut from the median residual norms (an
    /// outlier does not inflate it), the later ones from the noise of the inliers.
    fn solve_robust(self, reject: bool) -> (Self, [f64; 2]) {
        let (mut p, mut noise) = self.solve();
        if !reject {
            return (p, noise);
        }
        let stated = p.stated;
        let (cut, _, _) = p.cut();
        let cut_scale =
            |noise: [f64; 2]| [stated[0].unwrap_or(noise[0]), stated[1].unwrap_or(noise[1])];
        let mut scale = {
            let norms = p.sample_norms();
            let median = |k: usize| {
                let mut v: Vec<f64> = norms.iter().map(|n| n[k]).filter(|&v| v > 0.0).collect();
                v.sort_by(f64::total_cmp);
                (v.get(v.len() / 2).copied().unwrap_or(0.0) / MAXWELL_MEDIAN).max(1e-15)
            };
            cut_scale([median(0), median(1)])
        };
        for _ in 0..OUTLIER_ROUNDS {
            let mut active: Vec<bool> = p
                .sample_norms()
                .iter()
                .map(|n| n[0] <= cut * scale[0] && n[1] <= cut * scale[1])
                .collect();
            // A sweep (or the tool samples) losing more than half its samples is kept whole:
            // that is a bad sweep or a wrong model, for the chi-square checks to name, not
            // outliers.
            let mut at = 0;
            for len in p.group_sizes() {
                let group = &mut active[at..at + len];
                if group.iter().filter(|&&a| !a).count() * 2 > len {
                    group.fill(true);
                }
                at += len;
            }
            if active == p.active || active.iter().filter(|&&a| a).count() * 2 < active.len() {
                break;
            }
            p.active = active;
            (p, noise) = p.solve();
            scale = cut_scale(noise);
        }
        (p, noise)
    }

    fn weighted_jacobian(&self, x: &DVector<f64>) -> DMatrix<f64> {
        let n = x.len();
        let cols: Vec<DVector<f64>> = (0..n)
            .into_par_iter()
            .map(|k| {
                let h = 1e-6;
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[k] += h;
                xm[k] -= h;
                (self.weighted(&xp) - self.weighted(&xm)) / (2.0 * h)
            })
            .collect();
        DMatrix::from_columns(&cols)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.weighted(&self.x);
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let j = self.weighted_jacobian(&self.x);
        j.iter().all(|v| v.is_finite()).then_some(j)
    }
}

/// Refines `start` (a standard-DH leg from [`super::identify_leg`], base in the measurement
/// frame, tool at the tool point) on the sweeps, the home values they were taken at and the
/// tool point samples, with the default options (outliers rejected, noise estimated).
pub fn refine(
    start: &Leg,
    home: &[f64],
    sweeps: &[SweepSamples],
    tool: &[Vector3<f64>],
) -> Result<Refinement> {
    refine_with(start, home, sweeps, tool, &RefineOptions::default())
}

/// [`refine`] with `options`.
pub fn refine_with(
    start: &Leg,
    home: &[f64],
    sweeps: &[SweepSamples],
    tool: &[Vector3<f64>],
    options: &RefineOptions,
) -> Result<Refinement> {
    let stated = [options.noise_m, options.rotation_noise_rad];
    for (v, what) in stated
        .iter()
        .zip(["position noise (m)", "orientation noise (rad)"])
    {
        if v.is_some_and(|v| !(v.is_finite() && v > 0.0)) {
            return Err(Error::geometry(format!(
                "the stated {what} must be positive, found {}",
                v.unwrap_or_default()
            )));
        }
    }
    let n = start.joints.len();
    if home.len() != n {
        return Err(Error::geometry(format!(
            "{} home values for {n} joints",
            home.len()
        )));
    }
    for s in sweeps {
        if s.joint >= n || s.values.len() != s.points.len() {
            return Err(Error::geometry(format!(
                "a sweep of joint {} with {} values for {} points",
                s.joint + 1,
                s.values.len(),
                s.points.len()
            )));
        }
        if s.rotations
            .as_ref()
            .is_some_and(|r| r.len() != s.points.len())
        {
            return Err(Error::geometry(
                "a sweep with fewer orientations than points",
            ));
        }
    }
    if let Some(j) = start.joints.iter().find(|j| j.dh().is_none()) {
        return Err(Error::geometry(format!(
            "joint '{}' is not in standard DH: the refinement works on standard-DH legs",
            j.name
        )));
    }
    let rotations = sweeps.iter().any(|s| s.rotations.is_some());
    // A link with Hayati's beta (nearly parallel axes) keeps b fixed and refines beta: b and
    // the next joint's offset move along nearly the same line, beta turns what b cannot.
    let hayati: Vec<bool> = start
        .joints
        .iter()
        .map(|j| j.dh().is_some_and(|d| d.beta != 0.0))
        .collect();
    let mut why: Vec<String> = hayati
        .iter()
        .map(|&h| {
            if h {
                "Hayati's form from the geometric extraction".to_string()
            } else {
                "standard DH".to_string()
            }
        })
        .collect();
    // The marker in the last frame, from the geometric leg: the mean of the points brought
    // into that frame, and likewise its rotation.
    let mut model = Parameterization {
        start: start.clone(),
        hayati,
        rotations,
        marker_rotation: UnitQuaternion::identity(),
    };
    let bare = Leg::new(
        start.name.clone(),
        *start.base(),
        Isometry3::identity(),
        start.joints.clone(),
    );
    let (mut marker, mut count) = (Vector3::zeros(), 0.0);
    let mut rot_sum = Matrix3::zeros();
    let mut q = home.to_vec();
    for s in sweeps {
        for (k, &v) in s.values.iter().enumerate() {
            q[s.joint] = v;
            let last = fk::tool_pose(&bare, &q, Frame::Trunk);
            marker += last.inverse_transform_point(&s.points[k].into()).coords;
            count += 1.0;
            if let Some(r) = &s.rotations {
                rot_sum += (last.rotation.inverse() * r[k])
                    .to_rotation_matrix()
                    .into_inner();
            }
        }
        q[s.joint] = home[s.joint];
    }
    if count == 0.0 {
        return Err(Error::geometry("no sweep samples to refine on"));
    }
    marker /= count;
    if rotations {
        model.marker_rotation = nearest_rotation(&rot_sum);
    }
    let extent = measured_extent(start, home, sweeps, tool);
    let x_start = model.start_vector(&marker);
    let (mut x, mut noise, mut active) = fit(&model, home, sweeps, tool, x_start.clone(), options);
    let mut x0 = x_start;
    // Links refined in standard DH whose axes are nearly parallel, or whose refined a or b
    // left the measured geometry: refined again in Hayati's form (bounded offsets).
    let (_, refined) = model.legs(&x);
    let redo = hayati_candidates(&refined, home, &model.hayati, extent);
    if !redo.is_empty() {
        let (mut geometric, mut from) = (start.clone(), refined);
        for (k, reason) in &redo {
            geometric = hayati_form(&geometric, home, *k);
            from = hayati_form(&from, home, *k);
            model.hayati[*k] = true;
            why[*k] = format!("Hayati's form: {reason}");
        }
        model.start = geometric;
        x0 = model.start_vector(&marker);
        let mut xh = x0.clone();
        xh.rows_mut(0, BASE).copy_from(&x.rows(0, BASE));
        let m = BASE + 4 * model.joints();
        xh.rows_mut(m, x.len() - m)
            .copy_from(&x.rows(m, x.len() - m));
        for (i, j) in from.joints.iter().enumerate() {
            let d = model_dh(j);
            let third = if model.hayati[i] { d.beta } else { d.b };
            for (k, v) in [d.a, d.alpha, third, d.theta].into_iter().enumerate() {
                xh[BASE + 4 * i + k] = v;
            }
        }
        (x, noise, active) = fit(&model, home, sweeps, tool, xh, options);
    }
    let problem = Problem {
        model: &model,
        home,
        sweeps,
        tool,
        weights: [
            1.0 / stated[0].unwrap_or(noise[0]),
            if rotations {
                1.0 / stated[1].unwrap_or(noise[1])
            } else {
                1.0
            },
        ],
        is_rotation: Vec::new(),
        row_sample: Vec::new(),
        active: active.clone(),
        stated,
        x: x.clone(),
    };
    let (is_rotation, row_sample) = problem.rotation_rows();
    let problem = Problem {
        is_rotation,
        row_sample,
        ..problem
    };
    let j = problem.weighted_jacobian(&problem.x);
    let names = model.names();
    let (covariance, unidentifiable, free) = covariance(&j, &names);
    let parameters = names
        .iter()
        .enumerate()
        .map(|(k, name)| Parameter {
            name: name.clone(),
            start: x0[k],
            value: x[k],
            sigma: (!free[k]).then(|| covariance[(k, k)].max(0.0).sqrt()),
        })
        .collect();
    let (sweep_rms, sweep_rotation_rms) = per_sweep(&problem);
    let mut rejected = Vec::new();
    let mut at = 0;
    let sizes: Vec<usize> = sweeps
        .iter()
        .map(|s| s.points.len())
        .chain([tool.len()])
        .collect();
    for &len in &sizes {
        rejected.push((0..len).filter(|&k| !active[at + k]).collect());
        at += len;
    }
    let checks = chi_square_checks(&problem, noise);
    let (_, leg) = model.legs(&x);
    let forms = model
        .hayati
        .iter()
        .zip(why)
        .map(|(&h, why)| (h, why))
        .collect();
    Ok(Refinement {
        leg,
        parameters,
        unidentifiable,
        sweep_rms,
        sweep_rotation_rms,
        noise: noise[0],
        rotation_noise: rotations.then_some(noise[1]),
        rejected,
        samples: active.len(),
        extent,
        forms,
        checks,
        lines: None,
        sizes,
        sweep_joints: sweeps.iter().map(|s| s.joint).collect(),
        sources: None,
        options: *options,
        cut: problem.cut(),
        covariance,
        model,
        x,
    })
}

/// The robust least squares of [`Problem::solve_robust`] from `x0`: the solution, the noise
/// levels and which samples are inliers.
fn fit(
    model: &Parameterization,
    home: &[f64],
    sweeps: &[SweepSamples],
    tool: &[Vector3<f64>],
    x0: DVector<f64>,
    options: &RefineOptions,
) -> (DVector<f64>, [f64; 2], Vec<bool>) {
    let stated = [options.noise_m, options.rotation_noise_rad];
    let mut problem = Problem {
        model,
        home,
        sweeps,
        tool,
        weights: [
            1.0 / stated[0].unwrap_or(1.0),
            1.0 / stated[1].unwrap_or(1.0),
        ],
        is_rotation: Vec::new(),
        row_sample: Vec::new(),
        active: Vec::new(),
        stated,
        x: x0,
    };
    (problem.is_rotation, problem.row_sample) = problem.rotation_rows();
    problem.active = vec![true; problem.samples()];
    let (p, noise) = problem.solve_robust(options.reject);
    (p.x, noise, p.active)
}

/// Successive revolute axes within this angle of parallel are refined in Hayati's form.
pub const NEARLY_PARALLEL_DEG: f64 = 5.0;

/// The extent of the measured geometry, as [`super::extent`] has it: the largest distance
/// between the axis points (the foot on each axis of its sweep's mean point, where a
/// circle's centre lies; the mean point itself for a prismatic axis) and the tool point.
fn measured_extent(leg: &Leg, home: &[f64], sweeps: &[SweepSamples], tool: &[Vector3<f64>]) -> f64 {
    let mut frames = Vec::new();
    fk::frames(leg, home, Frame::Trunk, &mut frames);
    let mut points: Vec<Vector3<f64>> = sweeps
        .iter()
        .filter(|s| !s.points.is_empty())
        .map(|s| {
            let c = s.points.iter().sum::<Vector3<f64>>() / s.points.len() as f64;
            let f = &frames[s.joint];
            let (o, z) = (f.translation.vector, f.rotation * Vector3::z());
            match leg.joints[s.joint].kind {
                JointKind::Revolute => o + (c - o).dot(&z) * z,
                JointKind::Prismatic => c,
            }
        })
        .collect();
    points.push(if tool.is_empty() {
        fk::tool_pose(leg, home, Frame::Trunk).translation.vector
    } else {
        tool.iter().sum::<Vector3<f64>>() / tool.len() as f64
    });
    let mut e: f64 = 0.0;
    for (i, p) in points.iter().enumerate() {
        for q in &points[i + 1..] {
            e = e.max((p - q).norm());
        }
    }
    e
}

/// The links of `leg` (refined in standard DH) to refine in Hayati's form, with the reason:
/// a revolute joint followed by a revolute joint whose axis is within
/// [`NEARLY_PARALLEL_DEG`] of parallel, or within 45 deg with a refined |a| or |b| (its own or
/// the next joint's) beyond [`super::EXTENT_FACTOR`] times the extent.
fn hayati_candidates(
    leg: &Leg,
    home: &[f64],
    hayati: &[bool],
    extent: f64,
) -> Vec<(usize, String)> {
    let mut frames = Vec::new();
    fk::frames(leg, home, Frame::Trunk, &mut frames);
    let n = leg.joints.len();
    let bound = super::EXTENT_FACTOR * extent;
    let mut out = Vec::new();
    for k in 0..n.saturating_sub(1) {
        let (j, next) = (&leg.joints[k], &leg.joints[k + 1]);
        if hayati[k] || j.kind != JointKind::Revolute || next.kind != JointKind::Revolute {
            continue;
        }
        let (u, v) = (
            frames[k].rotation * Vector3::z(),
            frames[k + 1].rotation * Vector3::z(),
        );
        let angle = u.cross(&v).norm().atan2(u.dot(&v).abs());
        let (d, dn) = (model_dh(j), model_dh(next));
        let far = [("a", d.a), ("b", d.b), ("next b", dn.b)]
            .into_iter()
            .find(|(_, v)| v.abs() > bound);
        if to_deg(angle) < NEARLY_PARALLEL_DEG {
            out.push((
                k,
                format!(
                    "axes {} and {} are {:.3} deg from parallel (below {NEARLY_PARALLEL_DEG} deg)",
                    k + 1,
                    k + 2,
                    to_deg(angle)
                ),
            ));
        } else if let (Some((what, v)), true) = (far, angle < std::f64::consts::FRAC_PI_4) {
            out.push((
                k,
                format!(
                    "axes {} and {} are {:.3} deg from parallel and the standard-DH refinement put {what} at {v:.4} m, beyond {} x the extent {extent:.4} m",
                    k + 1,
                    k + 2,
                    to_deg(angle),
                    super::EXTENT_FACTOR
                ),
            ));
        }
    }
    out
}

/// The standard-DH parameters of a joint (zero for a joint in another form).
fn model_dh(j: &Joint) -> Dh {
    j.dh().copied().unwrap_or(Dh {
        a: 0.0,
        alpha: 0.0,
        b: 0.0,
        theta: 0.0,
        beta: 0.0,
    })
}

/// `leg` with the link of revolute joint `k` in Hayati's form (b = 0: the origin where axis
/// k + 2 crosses the plane through frame k's origin normal to axis k + 1, x toward it and
/// the tilt in beta; x reversed when that keeps theta within +-90 deg), and the next joint's
/// b and theta taking up the moved frame: the forward kinematics is unchanged.
fn hayati_form(leg: &Leg, home: &[f64], k: usize) -> Leg {
    let mut frames = Vec::new();
    fk::frames(leg, home, Frame::Trunk, &mut frames);
    let (f0, f1) = (frames[k], frames[k + 1]);
    // Axis k + 2 in the frame before joint k.
    let local = f0.inverse() * f1;
    let p = local.translation.vector;
    let zn = local.rotation * Vector3::z();
    let o = p - (p.z / zn.z) * zn;
    let d = model_dh(&leg.joints[k]);
    let (mut normal, mut a) = if o.norm() > 1e-12 {
        (o / o.norm(), o.norm())
    } else {
        // Through the origin: x kept.
        (
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), d.theta + home[k]) * Vector3::x(),
            0.0,
        )
    };
    let mut theta = wrap_pi(normal.y.atan2(normal.x) - home[k]);
    if theta.abs() > std::f64::consts::FRAC_PI_2 {
        normal = -normal;
        a = -a;
        theta = wrap_pi(theta + std::f64::consts::PI);
    }
    let y = Vector3::z().cross(&normal);
    let (zx, zy, zz) = (zn.dot(&normal), zn.dot(&y), zn.z);
    let alpha = (-zy).atan2(zz);
    let beta = zx.atan2(zy.hypot(zz));
    let mut joints = leg.joints.clone();
    joints[k] = joints[k].relinked(Link::Standard(Dh {
        a,
        alpha,
        b: 0.0,
        theta,
        beta,
    }));
    let moved = Leg::new(leg.name.clone(), *leg.base(), *leg.tool(), joints.clone());
    fk::frames(&moved, home, Frame::Trunk, &mut frames);
    // The new frame is the old one screwed along their common z.
    let screw = f1.inverse() * frames[k + 1];
    let shift = screw.translation.vector.z;
    let x = screw.rotation * Vector3::x();
    let turn = x.y.atan2(x.x);
    let dn = model_dh(&joints[k + 1]);
    let next_theta = match joints[k + 1].kind {
        JointKind::Revolute => wrap_pi(dn.theta - turn),
        JointKind::Prismatic => dn.theta - turn,
    };
    joints[k + 1] = joints[k + 1].relinked(Link::Standard(Dh {
        b: dn.b - shift,
        theta: next_theta,
        ..dn
    }));
    Leg::new(leg.name.clone(), *leg.base(), *leg.tool(), joints)
}

/// Below this p a sweep's residuals are named as beyond the noise of all sweeps.
pub const CHI_SQUARE_P: f64 = 1e-6;
/// A sweep with more than this share of its samples rejected as outliers is named.
const REJECTED_SHARE: f64 = 0.2;

/// One self-check of the refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What was checked, e.g. `sweep 2 (joint b2) positions`, `refinement rotations`.
    pub subject: String,
    /// The sweep it is about (0-based), `None` for the whole refinement.
    pub sweep: Option<usize>,
    /// Whether it passed.
    pub ok: bool,
    /// One line: the figures, and what a failure may mean.
    pub detail: String,
    /// The chi-square statistic and its degrees of freedom, for a chi-square test.
    pub chi_square: Option<(f64, f64)>,
    /// Its p value (the upper tail; the lower one for a stated noise larger than the
    /// residuals show).
    pub p: Option<f64>,
}

/// The noise the sweeps' own axis fits estimate, pooled over the sweeps, with the degrees of
/// freedom of the pool, for positions and orientations (`None` where no sweep has them).
fn sweep_fit_noise(p: &Problem<'_>) -> [Option<(f64, f64)>; 2] {
    let mut at = 0;
    let (mut ss, mut dof) = ([0.0; 2], [0.0; 2]);
    for s in p.sweeps {
        let keep: Vec<usize> = (0..s.values.len()).filter(|&k| p.active[at + k]).collect();
        at += s.values.len();
        let kind = match p.model.start.joints[s.joint].kind {
            JointKind::Revolute => crate::fit::KindChoice::Revolute,
            JointKind::Prismatic => crate::fit::KindChoice::Prismatic,
        };
        let points: Vec<_> = keep.iter().map(|&k| s.points[k]).collect();
        let values: Vec<_> = keep.iter().map(|&k| s.values[k]).collect();
        let rots: Option<Vec<_>> = s
            .rotations
            .as_ref()
            .map(|r| keep.iter().map(|&k| r[k]).collect());
        let options = crate::fit::FitOptions {
            kind,
            robust: false,
        };
        let Ok(f) = crate::fit::fit_poses(&points, rots.as_deref(), Some(&values), options) else {
            continue;
        };
        let n = keep.len() as f64;
        // A circle (or line) has 6 (or 4) parameters in the positions, the orientations 3.
        let d = (3.0 * n - 6.0).max(0.0);
        if f.noise.is_finite() && d > 0.0 {
            ss[0] += f.noise * f.noise * d;
            dof[0] += d;
        }
        if let Some(o) = f.orientation_noise.filter(|o| o.is_finite()) {
            let d = (3.0 * n - 3.0).max(0.0);
            ss[1] += o * o * d;
            dof[1] += d;
        }
    }
    [0, 1].map(|k| (dof[k] > 0.0).then(|| ((ss[k] / dof[k]).sqrt(), dof[k])))
}

/// The upper tail of the standard normal distribution (half the chi-square (1 dof) tail of z^2).
fn normal_tail(z: f64) -> f64 {
    let half = 0.5 * crate::fit::chi2_upper(z * z, 1.0);
    if z >= 0.0 { half } else { 1.0 - half }
}

/// Per sweep, the chi-square of its inliers' position (and rotation) residuals against the
/// stated noise, else the noise estimated from all sweeps, and its share of outliers; for the
/// whole refinement, the chi-square of every inlier against the stated noise, else the
/// refinement's noise against the noise the sweeps' own axis fits show (sweeps that do not
/// fit one chain).
fn chi_square_checks(p: &Problem<'_>, noise: [f64; 2]) -> Vec<Check> {
    let reference = [
        p.stated[0].unwrap_or(noise[0]),
        p.stated[1].unwrap_or(noise[1]),
    ];
    let r = p.raw(&p.x);
    let rank = identifiable_rank(&p.weighted_jacobian(&p.x));
    let rows = p.row_sample.iter().filter(|&&k| p.active[k]).count().max(1);
    let share = 1.0 - rank as f64 / rows as f64;
    let kinds_rot: [(usize, &str, f64, &str); 2] = [
        (0, "positions", 1e3, "mm"),
        (1, "rotations", 180.0 / std::f64::consts::PI, "deg"),
    ];
    let against = |k: usize| {
        if p.stated[k].is_some() {
            "the stated noise"
        } else {
            "the noise of all sweeps"
        }
    };
    let mut checks = Vec::new();
    let mut at = 0; // row
    let mut sample = 0;
    let mut total = ([0.0; 2], [0usize; 2]);
    for (i, s) in p.sweeps.iter().enumerate() {
        let (mut ss, mut n, mut out) = ([0.0; 2], 0usize, 0usize);
        for _ in &s.values {
            let per = if s.rotations.is_some() { 6 } else { 3 };
            if p.active[sample] {
                ss[0] += r.rows(at, 3).norm_squared();
                if per == 6 {
                    ss[1] += r.rows(at + 3, 3).norm_squared();
                }
                n += 1;
            } else {
                out += 1;
            }
            at += per;
            sample += 1;
        }
        total.0[0] += ss[0];
        total.1[0] += 3 * n;
        if s.rotations.is_some() {
            total.0[1] += ss[1];
            total.1[1] += 3 * n;
        }
        let name = format!(
            "sweep {} (joint {})",
            i + 1,
            p.model.start.joints[s.joint].name
        );
        let count = s.values.len().max(1);
        let bad = out as f64 > REJECTED_SHARE * count as f64;
        checks.push(Check {
            subject: format!("{name} outliers"),
            sweep: Some(i),
            ok: !bad,
            detail: format!(
                "{name}: {out} of {count} samples rejected as outliers{}",
                if bad {
                    format!(
                        ", more than {:.0} %: a bad sweep, a wrong model or a wrong unit",
                        100.0 * REJECTED_SHARE
                    )
                } else {
                    String::new()
                }
            ),
            chi_square: None,
            p: None,
        });
        let kinds = if s.rotations.is_some() {
            &kinds_rot[..]
        } else {
            &kinds_rot[..1]
        };
        for &(k, what, scale, unit) in kinds {
            let dof = 3.0 * n as f64 * share;
            let x = ss[k] / (reference[k] * reference[k]);
            let pv = crate::fit::chi2_upper(x, dof);
            let rms = (ss[k] / (3.0 * n.max(1) as f64)).sqrt();
            let ok = pv >= CHI_SQUARE_P;
            checks.push(Check {
                subject: format!("{name} {what}"),
                sweep: Some(i),
                ok,
                detail: format!(
                    "{name} {what}: RMS {:.4} {unit} per component against {} {:.4} {unit}, chi-square {x:.1} on {dof:.1} dof, p = {pv:.2e}{}",
                    rms * scale,
                    against(k),
                    reference[k] * scale,
                    if ok {
                        String::new()
                    } else if p.stated[k].is_some() {
                        format!(" below {CHI_SQUARE_P:e}: beyond the stated noise (outliers left in, a bad sweep, a wrong model or a wrong unit)")
                    } else {
                        format!(" below {CHI_SQUARE_P:e}: far beyond the other sweeps (a bad sweep, a wrong model or a wrong unit)")
                    }
                ),
                chi_square: Some((x, dof)),
                p: Some(pv),
            });
        }
    }
    // The whole refinement.
    let pooled = sweep_fit_noise(p);
    for &(k, what, scale, unit) in &kinds_rot {
        let m = total.1[k];
        if m == 0 {
            continue;
        }
        let dof = m as f64 * share;
        let rms = (total.0[k] / m as f64).sqrt();
        if let Some(sigma) = p.stated[k] {
            let x = total.0[k] / (sigma * sigma);
            let upper = crate::fit::chi2_upper(x, dof);
            let lower = 1.0 - upper;
            let ok = upper >= CHI_SQUARE_P && lower >= CHI_SQUARE_P;
            checks.push(Check {
                subject: format!("refinement {what}"),
                sweep: None,
                ok,
                detail: format!(
                    "refinement {what}: RMS {:.4} {unit} per component against the stated noise {:.4} {unit}, chi-square {x:.1} on {dof:.1} dof, p = {:.2e}{}",
                    rms * scale,
                    sigma * scale,
                    upper.min(lower),
                    if upper < CHI_SQUARE_P {
                        format!(" below {CHI_SQUARE_P:e}: the residuals are beyond the stated noise (outliers left in, a bad sweep, a wrong model or the noise understated)")
                    } else if lower < CHI_SQUARE_P {
                        format!(" below {CHI_SQUARE_P:e}: the residuals are well within the stated noise (the noise overstated; the sigmas are too large)")
                    } else {
                        String::new()
                    }
                ),
                chi_square: Some((x, dof)),
                p: Some(upper.min(lower)),
            });
        } else if let Some((own, own_dof)) = pooled[k] {
            // The variance ratio of the refinement (one chain) over the sweeps' own fits (one
            // axis each, free): its logarithm is normal with variance 2/d1 + 2/d2.
            let est = noise[k];
            let ratio = (est * est) / (own * own).max(1e-300);
            let z = ratio.ln() / (2.0 / dof.max(1.0) + 2.0 / own_dof).sqrt();
            let pv = normal_tail(z);
            let ok = pv >= CHI_SQUARE_P;
            checks.push(Check {
                subject: format!("refinement {what}"),
                sweep: None,
                ok,
                detail: format!(
                    "refinement {what}: noise {:.4} {unit} per component, the sweeps' own axis fits {:.4} {unit}, variance ratio {ratio:.3} on {dof:.1} and {own_dof:.1} dof, p = {pv:.2e}{}",
                    est * scale,
                    own * scale,
                    if ok {
                        String::new()
                    } else {
                        format!(" below {CHI_SQUARE_P:e}: the sweeps do not fit one chain (wrong home values, a sweep of another joint or leg, a wrong model or a wrong unit)")
                    }
                ),
                chi_square: Some((ratio * dof, dof)),
                p: Some(pv),
            });
        }
    }
    checks
}

/// The number of singular values of `j` above [`UNIDENTIFIABLE`] times the largest.
fn identifiable_rank(j: &DMatrix<f64>) -> usize {
    let s = j.singular_values();
    let max = s.max();
    s.iter().filter(|&&v| v > UNIDENTIFIABLE * max).count()
}

/// The pseudo-inverse of J^T J over the identifiable directions, the unidentifiable
/// combinations, and which parameters take part in one.
fn covariance(j: &DMatrix<f64>, names: &[String]) -> (DMatrix<f64>, Vec<Combination>, Vec<bool>) {
    let n = j.ncols();
    let svd = j.clone().svd(false, true);
    let vt = svd.v_t.unwrap_or_else(|| DMatrix::identity(n, n));
    let s = &svd.singular_values;
    let max = s.max();
    let mut cov = DMatrix::zeros(n, n);
    let mut combos = Vec::new();
    let mut free = vec![false; n];
    for (i, &si) in s.iter().enumerate() {
        let v = vt.row(i).transpose();
        if si > UNIDENTIFIABLE * max {
            cov += &v * v.transpose() / (si * si);
        } else {
            let mut terms: Vec<(String, f64)> = (0..n)
                .filter(|&k| v[k].abs() >= 0.1)
                .map(|k| (names[k].clone(), v[k]))
                .collect();
            terms.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            for k in 0..n {
                if v[k].abs() >= 0.1 {
                    free[k] = true;
                }
            }
            combos.push(Combination {
                ratio: si / max,
                terms,
            });
        }
    }
    (cov, combos, free)
}

/// RMS residuals per sweep (positions, then orientations), then the tool samples.
fn per_sweep(p: &Problem<'_>) -> (Vec<f64>, Vec<Option<f64>>) {
    let r = p.raw(&p.x);
    let mut at = 0;
    let (mut pos, mut rot) = (Vec::new(), Vec::new());
    for s in p.sweeps {
        let (mut sp, mut sr) = (0.0, 0.0);
        for _ in &s.values {
            sp += r.rows(at, 3).norm_squared();
            at += 3;
            if s.rotations.is_some() {
                sr += r.rows(at, 3).norm_squared();
                at += 3;
            }
        }
        let k = s.values.len().max(1) as f64;
        pos.push((sp / k).sqrt());
        rot.push(s.rotations.as_ref().map(|_| (sr / k).sqrt()));
    }
    let tool = r.rows(at, r.len() - at).norm_squared() / p.tool.len().max(1) as f64;
    pos.push(tool.sqrt());
    (pos, rot)
}

impl Refinement {
    /// The 3 x 3 covariance of the refined tool point at joint values `q` (m^2), from the
    /// identifiable parameters.
    pub fn tool_covariance(&self, q: &[f64]) -> Matrix3<f64> {
        let n = self.x.len();
        let at = |x: &DVector<f64>| {
            let (_, leg) = self.model.legs(x);
            fk::tool_pose(&leg, q, Frame::Trunk).translation.vector
        };
        let mut jw = nalgebra::Matrix3xX::zeros(n);
        for k in 0..n {
            let h = 1e-6;
            let (mut xp, mut xm) = (self.x.clone(), self.x.clone());
            xp[k] += h;
            xm[k] -= h;
            jw.set_column(k, &((at(&xp) - at(&xm)) / (2.0 * h)));
        }
        &jw * &self.covariance * jw.transpose()
    }

    /// Gives the input line of every sample (per sweep, then the tool samples), so that the
    /// report and [`Refinement::outlier_summary`] name the rejected samples by their lines.
    pub fn set_lines(&mut self, lines: Vec<Vec<u64>>) {
        self.lines = Some(lines);
    }

    /// Gives where each sweep came from (the report names the files and the rows
    /// `fit-joint` rejected).
    pub fn set_sources(&mut self, sources: Vec<SweepSource>) {
        self.sources = Some(sources);
    }

    /// `ok` when every check passed, else the failed checks' lines.
    fn verdict(checks: &[&Check]) -> serde_json::Value {
        let bad: Vec<&str> = checks
            .iter()
            .filter(|c| !c.ok)
            .map(|c| c.detail.as_str())
            .collect();
        if bad.is_empty() {
            "ok".into()
        } else {
            bad.into()
        }
    }

    /// The rejected samples of group `g` (a sweep, or the tool samples after the last) by
    /// input line when known, else by 1-based sample number.
    fn rejected_numbers(&self, g: usize) -> Vec<u64> {
        self.rejected[g]
            .iter()
            .map(|&k| match &self.lines {
                Some(l) => l[g].get(k).copied().unwrap_or(k as u64 + 1),
                None => k as u64 + 1,
            })
            .collect()
    }

    /// How many samples were rejected as outliers in all.
    pub fn rejected_count(&self) -> usize {
        self.rejected.iter().map(Vec::len).sum()
    }

    /// One line naming the rejected samples, e.g. `refinement rejected 3 of 204 samples as
    /// outliers (sweep 2: lines 5, 9; tool: lines 3)`; `None` when there are none.
    pub fn outlier_summary(&self) -> Option<String> {
        let n = self.rejected_count();
        if n == 0 {
            return None;
        }
        let what = if self.lines.is_some() {
            "lines"
        } else {
            "samples"
        };
        let last = self.rejected.len() - 1;
        let parts: Vec<String> = (0..self.rejected.len())
            .filter(|&g| !self.rejected[g].is_empty())
            .map(|g| {
                let name = if g == last {
                    "tool".to_string()
                } else {
                    format!("sweep {}", g + 1)
                };
                let list: Vec<String> = self
                    .rejected_numbers(g)
                    .iter()
                    .map(u64::to_string)
                    .collect();
                format!("{name}: {what} {}", list.join(", "))
            })
            .collect();
        Some(format!(
            "refinement rejected {n} of {} samples as outliers ({})",
            self.samples,
            parts.join("; ")
        ))
    }

    /// The checks that failed, one line each.
    pub fn warnings(&self) -> Vec<String> {
        self.checks
            .iter()
            .filter(|c| !c.ok)
            .map(|c| c.detail.clone())
            .collect()
    }

    /// The report of the refinement as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        let params: Vec<_> = self
            .parameters
            .iter()
            .map(|p| {
                // The unit is the name's: `theta1.a_m`, `base.rx_rad`.
                let unit = p.name.rsplit('_').next().unwrap_or("si");
                let mut o = serde_json::Map::new();
                o.insert("name".into(), p.name.clone().into());
                o.insert(format!("geometric_{unit}"), p.start.into());
                o.insert(format!("refined_{unit}"), p.value.into());
                o.insert(format!("sigma_{unit}"), p.sigma.into());
                serde_json::Value::Object(o)
            })
            .collect();
        let combos: Vec<_> = self
            .unidentifiable
            .iter()
            .map(|c| {
                let text = c
                    .terms
                    .iter()
                    .map(|(n, v)| format!("{v:+.3} {n}"))
                    .collect::<Vec<_>>()
                    .join(" ");
                serde_json::json!({ "singular_value_ratio": c.ratio, "combination": text })
            })
            .collect();
        let n = self.sweep_rms.len() - 1;
        let key = if self.lines.is_some() {
            "rejected_lines"
        } else {
            "rejected_samples"
        };
        let outliers: Vec<_> = (0..n)
            .map(|g| {
                serde_json::json!({
                    "sweep": g + 1,
                    key: self.rejected_numbers(g),
                    "samples": self.sizes[g],
                })
            })
            .collect();
        let forms: Vec<_> = self
            .model
            .start
            .joints
            .iter()
            .zip(&self.forms)
            .map(|(j, (h, why))| {
                serde_json::json!({
                    "joint": j.name,
                    "form": if *h { "hayati" } else { "standard" },
                    "why": why,
                })
            })
            .collect();

        let check_json = |c: &Check| {
            serde_json::json!({
                "check": c.subject,
                "verdict": if c.ok { "ok" } else { "warning" },
                "chi_square": c.chi_square.map(|v| v.0),
                "dof": c.chi_square.map(|v| v.1),
                "p": c.p,
                "detail": c.detail,
            })
        };
        let per_sweep: Vec<_> = (0..n)
            .map(|g| {
                let mine: Vec<&Check> = self.checks.iter().filter(|c| c.sweep == Some(g)).collect();
                let source = self.sources.as_ref().and_then(|s| s.get(g));
                serde_json::json!({
                    "sweep": g + 1,
                    "joint": self.model.start.joints[self.sweep_joints[g]].name,
                    "file": source.map(|s| s.file.clone()),
                    "axis_file": source.map(|s| s.axis_file.clone()),
                    "samples": self.sizes[g],
                    "fit_joint_rejected_lines": source.map(|s| s.fit_joint_rejected_lines.clone()).unwrap_or_default(),
                    key: self.rejected_numbers(g),
                    "rms_m": self.sweep_rms[g],
                    "orientation_rms_deg": self.sweep_rotation_rms[g].map(to_deg),
                    "checks": mine.iter().map(|c| check_json(c)).collect::<Vec<_>>(),
                    "verdict": Self::verdict(&mine),
                })
            })
            .collect();
        let whole: Vec<&Check> = self.checks.iter().filter(|c| c.sweep.is_none()).collect();
        let all: Vec<&Check> = self.checks.iter().collect();
        let method = if self.options.reject {
            "Levenberg-Marquardt on every sample of every sweep and the tool samples, outliers rejected and solved again until they settle; covariance from the SVD of the weighted Jacobian"
        } else {
            "Levenberg-Marquardt on every sample of every sweep and the tool samples, every sample kept (--keep-outliers); covariance from the SVD of the weighted Jacobian"
        };
        serde_json::json!({
            "method": method,
            "verdict": Self::verdict(&all),
            "reject_outliers": self.options.reject,
            "stated_noise_sigma_m": self.options.noise_m,
            "stated_orientation_noise_sigma_deg": self.options.rotation_noise_rad.map(to_deg),
            "noise_sigma_m": self.noise,
            "orientation_noise_sigma_deg": self.rotation_noise.map(to_deg),
            "sweep_rms_m": self.sweep_rms[..n].to_vec(),
            "sweep_orientation_rms_deg": self.sweep_rotation_rms.iter().map(|r| r.map(to_deg)).collect::<Vec<_>>(),
            "tool_rms_m": self.sweep_rms[n],
            "outliers": {
                "cut_sigmas": self.options.reject.then_some(self.cut.0),
                "rule": if !self.options.reject {
                    "none rejected: every sample kept (--keep-outliers)".to_string()
                } else {
                    format!(
                        "a sample whose position residual or rotation residual (3 components each) exceeds {:.3} noise sigmas (chi-square, 3 dof: a good residual beyond it with probability {:.2e}, {FALSE_REJECTIONS} over the {} tests, at most {CUT_P_MAX}){}, until the set settles; a sweep that would lose more than half its samples is kept whole",
                        self.cut.0,
                        self.cut.1,
                        self.cut.2,
                        if self.options.noise_m.is_some() {
                            " against the stated noise".to_string()
                        } else {
                            format!("; the first cut from the median residual norm / {MAXWELL_MEDIAN}, then from the inliers' noise")
                        }
                    )
                },
                "rejected": self.rejected_count(),
                "samples": self.samples,
                "sweeps": outliers,
                format!("tool_{key}"): self.rejected_numbers(n),
            },
            "extent_m": self.extent,
            "links": forms,
            "sweeps": per_sweep,
            "whole": {
                "checks": whole.iter().map(|c| check_json(c)).collect::<Vec<_>>(),
                "verdict": Self::verdict(&whole),
            },
            "checks": {
                "verdict": if self.checks.iter().all(|c| c.ok) { "ok" } else { "warnings" },
                "list": all.iter().map(|c| check_json(c)).collect::<Vec<_>>(),
            },
            "parameters": params,
            "unidentifiable": combos,
            "note": format!("parameters in SI (m, rad); base and marker rotations are increments (rotation vectors); a parameter in an unidentifiable combination (singular value below {UNIDENTIFIABLE} of the largest) has no sigma"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn the_outlier_cut_is_the_chi_square_quantile() {
        // sqrt of the chi-square (3 dof) quantiles at 0.2 % and 0.05 % (tables).
        assert!((outlier_cut(10).0 - 3.846_494).abs() < 1e-4);
        assert!((outlier_cut(200).0 - 4.210_700).abs() < 1e-4);
        assert!(outlier_cut(2000).0 > outlier_cut(200).0);
    }

    #[test]
    fn nearest_rotation_of_a_sum_of_noisy_rotations_is_their_mean() {
        // 200 copies of R, each turned by up to 0.1 deg about a random axis: the sum is 200 R
        // to first order, far from orthonormal (the sum that kept an iterative projection
        // running forever on a simulated sweep).
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..20 {
            let r = UnitQuaternion::from_euler_angles(
                rng.random_range(-3.0..3.0),
                rng.random_range(-1.5..1.5),
                rng.random_range(-3.0..3.0),
            );
            let (mut sum, mut mean) = (Matrix3::zeros(), Vector3::zeros());
            for _ in 0..200 {
                let e = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0)) * 0.1f64.to_radians();
                sum += (r * UnitQuaternion::from_scaled_axis(e))
                    .to_rotation_matrix()
                    .into_inner();
                mean += e / 200.0;
            }
            // The mean turn, to second order in the 0.1 deg turns (3e-6 rad).
            let want = r * UnitQuaternion::from_scaled_axis(mean);
            let got = nearest_rotation(&sum);
            assert!(got.angle_to(&want) < 1e-6, "{}", got.angle_to(&want));
        }
        // A reflection is turned into the nearest proper rotation.
        let flip = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
        let got = nearest_rotation(&flip).to_rotation_matrix().into_inner();
        assert!((got.determinant() - 1.0).abs() < 1e-12);
    }
}
