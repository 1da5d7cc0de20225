//! Whole-leg refinement: after the geometric extraction, every parameter of the leg (DH link
//! parameters with the joint zero offsets, beta in place of b in Hayati's links, base pose, the measured marker's place and, with
//! orientations, its rotation in the last frame, and the tool point) adjusted to every sample
//! of every sweep at once by Levenberg–Marquardt on the weighted position (and orientation)
//! residuals. The covariance comes from the weighted Jacobian's SVD; the directions it does not
//! constrain (one-joint-at-a-time sweeps leave some) are named instead of given a sigma.

use crate::dh::{Dh, Joint, Link};
use crate::error::{Error, Result};
use crate::fk::{self, Frame};
use crate::model::Leg;
use crate::units::to_deg;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn, Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rayon::prelude::*;

/// A singular value below this fraction of the largest marks a combination of parameters the
/// sweeps do not determine.
pub const UNIDENTIFIABLE: f64 = 1e-6;
/// Rounds of re-estimating the noise levels.
const ROUNDS: usize = 4;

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
    covariance: DMatrix<f64>,
    model: Parameterization,
    x: DVector<f64>,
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

    /// The standard-DH parameters of a joint of the start leg.
    fn start_dh(&self, j: &Joint) -> Dh {
        j.dh().copied().unwrap_or(Dh {
            a: 0.0,
            alpha: 0.0,
            b: 0.0,
            theta: 0.0,
            beta: 0.0,
        })
    }

    /// The start vector: the geometric leg's parameters, a marker place and the tool point.
    fn start_vector(&self, marker: &Vector3<f64>) -> DVector<f64> {
        let mut x = DVector::zeros(self.len());
        for (i, j) in self.start.joints.iter().enumerate() {
            let d = self.start_dh(j);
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
                    (self.start_dh(j).b, p(2))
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

    /// Which rows are orientations.
    fn rotation_rows(&self) -> Vec<bool> {
        let mut v = Vec::with_capacity(self.rows());
        for s in self.sweeps {
            for _ in &s.values {
                v.extend([false; 3]);
                if s.rotations.is_some() {
                    v.extend([true; 3]);
                }
            }
        }
        v.extend(std::iter::repeat_n(false, 3 * self.tool.len()));
        v
    }

    fn weighted(&self, x: &DVector<f64>) -> DVector<f64> {
        let mut r = self.raw(x);
        for (v, &rot) in r.iter_mut().zip(&self.is_rotation) {
            *v *= self.weights[usize::from(rot)];
        }
        r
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
/// tool point samples.
pub fn refine(
    start: &Leg,
    home: &[f64],
    sweeps: &[SweepSamples],
    tool: &[Vector3<f64>],
) -> Result<Refinement> {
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
    let hayati = start
        .joints
        .iter()
        .map(|j| j.dh().is_some_and(|d| d.beta != 0.0))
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
    let mut problem = Problem {
        model: &model,
        home,
        sweeps,
        tool,
        weights: [1.0, 1.0],
        is_rotation: Vec::new(),
        x: model.start_vector(&marker),
    };
    problem.is_rotation = problem.rotation_rows();
    let x0 = problem.x.clone();
    let (mut noise, mut rotation_noise) = (0.0, 0.0);
    for _ in 0..ROUNDS {
        let solver = LevenbergMarquardt::new().with_ftol(1e-14).with_xtol(1e-14);
        let (solved, _) = solver.minimize(problem);
        problem = solved;
        // Noise levels from each kind of residual, over its share of the degrees of freedom.
        let r = problem.raw(&problem.x);
        let (mut ss, mut m) = ([0.0; 2], [0usize; 2]);
        for (v, f) in r.iter().zip(&problem.is_rotation) {
            ss[usize::from(*f)] += v * v;
            m[usize::from(*f)] += 1;
        }
        let rank = identifiable_rank(&problem.weighted_jacobian(&problem.x));
        let share = 1.0 - rank as f64 / (m[0] + m[1]).max(1) as f64;
        let sigma = |k: usize| (ss[k] / (m[k] as f64 * share).max(1.0)).sqrt();
        let (p, o) = (sigma(0).max(1e-15), sigma(1).max(1e-15));
        let settled = (p - noise).abs() <= 1e-3 * p && (o - rotation_noise).abs() <= 1e-3 * o;
        (noise, rotation_noise) = (p, o);
        problem.weights = [1.0 / p, if rotations { 1.0 / o } else { 1.0 }];
        if settled {
            break;
        }
    }
    let j = problem.weighted_jacobian(&problem.x);
    let (covariance, unidentifiable, free) = covariance(&j, &model.names());
    let names = model.names();
    let parameters = names
        .iter()
        .enumerate()
        .map(|(k, name)| Parameter {
            name: name.clone(),
            start: x0[k],
            value: problem.x[k],
            sigma: (!free[k]).then(|| covariance[(k, k)].max(0.0).sqrt()),
        })
        .collect();
    let x = problem.x.clone();
    let (sweep_rms, sweep_rotation_rms) = per_sweep(&problem);
    let (_, leg) = model.legs(&x);
    Ok(Refinement {
        leg,
        parameters,
        unidentifiable,
        sweep_rms,
        sweep_rotation_rms,
        noise,
        rotation_noise: rotations.then_some(rotation_noise),
        covariance,
        model,
        x,
    })
}

/// The rotation nearest to `m` in the Frobenius norm (`U V^T` of its SVD, a reflection turned
/// into a rotation): the mean orientation of summed rotation matrices, in closed form where an
/// iterative projection of a sum far from orthonormal may never settle.
fn nearest_rotation(m: &Matrix3<f64>) -> UnitQuaternion<f64> {
    let svd = m.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return UnitQuaternion::identity();
    };
    let d = (u * vt).determinant().signum();
    let r = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(r))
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

    /// The report of the refinement as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        let params: Vec<_> = self
            .parameters
            .iter()
            .map(|p| {
                serde_json::json!({
                    "name": p.name,
                    "geometric": p.start,
                    "refined": p.value,
                    "sigma": p.sigma,
                })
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
        serde_json::json!({
            "method": "Levenberg-Marquardt on every sample of every sweep and the tool samples; covariance from the SVD of the weighted Jacobian",
            "noise_sigma_m": self.noise,
            "orientation_noise_sigma_deg": self.rotation_noise.map(to_deg),
            "sweep_rms_m": self.sweep_rms[..n].to_vec(),
            "sweep_orientation_rms_deg": self.sweep_rotation_rms.iter().map(|r| r.map(to_deg)).collect::<Vec<_>>(),
            "tool_rms_m": self.sweep_rms[n],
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
