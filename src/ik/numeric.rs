//! The numerical solver for any chain: damped least squares (Levenberg–Marquardt, as Robotics
//! Toolbox's `ikine_LM`) over the leg's free joints, the joint limits as bounds (each step is
//! projected onto them), with the analytic Jacobian of the residual: one pass of the leg's
//! forward kinematics gives every joint's axis in the trunk frame and the tool's pose, so any
//! joint convention works; each trial step's pass gives the Jacobian of the point it reaches.
//! Nothing is allocated: the matrices are sized to the number of free joints at compile time
//! (one instance per size up to [`MAX_FREE`]) and live on the stack.

use crate::dh::JointKind;
use crate::model::Leg;
use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, UnitQuaternion, Vector3};

/// Most free joints a leg may have for this solver.
pub const MAX_FREE: usize = 8;
/// Most joints (free and dependent) a leg may have for this solver.
pub const MAX_JOINTS: usize = 16;

/// A joint of the leg set by the others: `q[joint] = sum gain * q[term] + constant`
/// (local joint indices; the terms are free joints).
#[derive(Debug, Clone, PartialEq)]
pub struct Dependent {
    /// The dependent joint.
    pub joint: usize,
    /// (free joint, gain) terms.
    pub terms: Vec<(usize, f64)>,
    /// Constant part (pavement term and offset), in the joint's SI unit.
    pub constant: f64,
}

/// What the orientation of the tool must be, besides its position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Goal {
    /// Nothing.
    Position,
    /// The tool x axis (rolling direction) points along this heading in the trunk's x-y
    /// plane (rad).
    Heading(f64),
    /// The tool frame has this orientation (trunk frame).
    Rotation(UnitQuaternion<f64>),
}

/// One inverse-kinematics problem of a leg, in the trunk frame.
pub struct Problem<'a> {
    /// The leg.
    pub leg: &'a Leg,
    /// Local indices of the joints solved for.
    pub free: &'a [usize],
    /// Joints that follow the free ones.
    pub dependent: &'a [Dependent],
    /// Lower and upper bound of each free joint (the limits, or infinite).
    pub bounds: &'a [(f64, f64)],
    /// Target contact position (m, trunk frame).
    pub position: Vector3<f64>,
    /// Target orientation, if any.
    pub goal: Goal,
    /// Length (m) one radian of orientation error counts as.
    pub scale: f64,
}

/// How close a solve came.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Miss {
    /// Distance of the contact from the target (m).
    pub distance: f64,
    /// Angle between the tool's orientation (or heading) and the target's (rad).
    pub angle: f64,
}

/// The outcome of [`Problem::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Descent {
    /// How close it came.
    pub miss: Miss,
    /// Every point tried lay strictly within every free joint's limits: held within them
    /// ([`Bounds::All`]), the solve would have taken the same steps to the same answer.
    pub inside: bool,
}

/// Which joint limits bound the solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bounds {
    /// Every joint's.
    All,
    /// Only the prismatic joints' (the leg's reach).
    Slides,
}

type Residual = SVector<f64, 6>;
/// Each joint's axis in the trunk frame: a point on it and its direction.
type Axes = [(Vector3<f64>, Vector3<f64>); MAX_JOINTS];

/// The tool's pose at some joint values: its residual, its point and its x axis.
struct Pose {
    r: Residual,
    p: Vector3<f64>,
    x: Vector3<f64>,
}

impl Problem<'_> {
    /// Fills the dependent joints of `q` from its free ones.
    pub fn complete(&self, q: &mut [f64]) {
        for d in self.dependent {
            q[d.joint] = d.terms.iter().map(|&(k, g)| g * q[k]).sum::<f64>() + d.constant;
        }
    }

    /// The residual of the joint values `q` (all of the leg's, dependents filled), with every
    /// joint's axis (what the Jacobian is made of) written to `axes`.
    fn pose(&self, q: &[f64], axes: &mut Axes, target: &Matrix3<f64>) -> Pose {
        let leg = self.leg;
        debug_assert!(leg.joints.len() <= MAX_JOINTS);
        let mut t = *leg.base_affine();
        for ((j, &qi), axis) in leg.joints.iter().zip(q).zip(axes.iter_mut()) {
            *axis = t.then_link_axis(j, qi);
        }
        t.then(leg.tool_affine());
        let (p, rot) = (t.p, t.r);
        let mut r = Residual::zeros();
        r.fixed_rows_mut::<3>(0).copy_from(&(p - self.position));
        let x = rot.column(0).into_owned();
        match self.goal {
            Goal::Position => {}
            Goal::Heading(h) => {
                r[3] = self.scale * crate::units::wrap_pi(x.y.atan2(x.x) - h);
            }
            Goal::Rotation(_) => {
                let e = rotation_vector(&(rot * target.transpose()));
                r.fixed_rows_mut::<3>(3).copy_from(&(e * self.scale));
            }
        }
        Pose { r, p, x }
    }

    /// The target rotation as a matrix (the identity when there is none).
    fn target_matrix(&self) -> Matrix3<f64> {
        match self.goal {
            Goal::Rotation(target) => *target.to_rotation_matrix().matrix(),
            _ => Matrix3::identity(),
        }
    }

    /// The Jacobian of the residual over the `N` free joints at `pose`, from the joints' `axes`.
    fn jacobian<const N: usize>(&self, axes: &Axes, pose: &Pose, jac: &mut SMatrix<f64, 6, N>) {
        let leg = self.leg;
        let (p, x) = (pose.p, pose.x);
        // each joint's column: linear velocity of the tool point, angular velocity (per unit
        // joint rate); a free joint's column gathers those of the joints that follow it
        let column = |i: usize| -> (Vector3<f64>, Vector3<f64>) {
            let (o, z) = axes[i];
            match leg.joints[i].kind {
                JointKind::Revolute => (z.cross(&(p - o)), z),
                JointKind::Prismatic => (z, Vector3::zeros()),
            }
        };
        let heading_rate = x.x * x.x + x.y * x.y;
        jac.fill(0.0);
        for (k, &j) in self.free.iter().enumerate() {
            let (mut v, mut w) = column(j);
            for d in self.dependent {
                for &(m, g) in &d.terms {
                    if m == j {
                        let (dv, dw) = column(d.joint);
                        v += dv * g;
                        w += dw * g;
                    }
                }
            }
            jac.fixed_view_mut::<3, 1>(0, k).copy_from(&v);
            match self.goal {
                Goal::Position => {}
                Goal::Heading(_) => {
                    // d atan2(x.y, x.x) with dx = w x x
                    let dx = w.cross(&x);
                    if heading_rate > 0.0 {
                        jac[(3, k)] = self.scale * (x.x * dx.y - x.y * dx.x) / heading_rate;
                    }
                }
                Goal::Rotation(_) => jac
                    .fixed_view_mut::<3, 1>(3, k)
                    .copy_from(&(w * self.scale)),
            }
        }
    }

    /// How far the joint values `q` leave the contact from the target.
    pub fn miss(&self, q: &[f64]) -> Miss {
        let mut axes = [(Vector3::zeros(), Vector3::zeros()); MAX_JOINTS];
        miss(
            &self.pose(q, &mut axes, &self.target_matrix()).r,
            self.scale,
        )
    }

    /// Refines `q` (the leg's joint values: the start in, the result out) until the residual is
    /// below `tolerance` (m), the steps stall or `iterations` run out; every step is
    /// projected onto the `bounds` chosen. With `give_up`, also once the cost has fallen by
    /// less than a tenth over the last five iterations, from the tenth on (a start caught in a
    /// local minimum, or crawling towards one: another start is cheaper).
    pub fn solve(
        &self,
        q: &mut [f64],
        bounds: Bounds,
        tolerance: f64,
        (iterations, give_up): (usize, bool),
    ) -> Descent {
        let args = (q, bounds, tolerance, iterations, give_up);
        // the matrices sized to the free joints, on the stack
        match self.free.len() {
            0 => {
                self.complete(args.0);
                Descent {
                    miss: self.miss(args.0),
                    inside: true,
                }
            }
            1 => self.solve_n::<1>(args),
            2 => self.solve_n::<2>(args),
            3 => self.solve_n::<3>(args),
            4 => self.solve_n::<4>(args),
            5 => self.solve_n::<5>(args),
            6 => self.solve_n::<6>(args),
            7 => self.solve_n::<7>(args),
            _ => self.solve_n::<MAX_FREE>(args),
        }
    }

    /// [`Problem::solve`] over `N` free joints: Levenberg–Marquardt with the damping scaled by
    /// the diagonal of `J^T J` and updated from the gain ratio (Nielsen's rule: cut by up to 3
    /// after a step that gains what the model predicted, raised twice as fast after each step
    /// refused in a row).
    fn solve_n<const N: usize>(
        &self,
        (q, bounds, tolerance, iterations, give_up): (&mut [f64], Bounds, f64, usize, bool),
    ) -> Descent {
        debug_assert_eq!(self.free.len(), N);
        let mut lo = SVector::<f64, N>::repeat(f64::NEG_INFINITY);
        let mut hi = SVector::<f64, N>::repeat(f64::INFINITY);
        let mut x = SVector::<f64, N>::zeros();
        for (i, &j) in self.free.iter().enumerate() {
            if bounds == Bounds::All || self.leg.joints[j].kind == JointKind::Prismatic {
                (lo[i], hi[i]) = self.bounds[i];
            }
            x[i] = q[j].clamp(lo[i], hi[i]);
        }
        let strictly_within = |x: &SVector<f64, N>| {
            (0..N).all(|i| x[i] > self.bounds[i].0 && x[i] < self.bounds[i].1)
        };
        let mut inside = strictly_within(&x);
        let work = q;
        let set = |x: &SVector<f64, N>, work: &mut [f64]| {
            for (i, &j) in self.free.iter().enumerate() {
                work[j] = x[i];
            }
            self.complete(work);
        };
        set(&x, work);
        let target = self.target_matrix();
        let mut axes: Axes = [(Vector3::zeros(), Vector3::zeros()); MAX_JOINTS];
        let mut trial_axes = axes;
        let mut jac = SMatrix::<f64, 6, N>::zeros();
        let mut pose = self.pose(work, &mut axes, &target);
        self.jacobian(&axes, &pose, &mut jac);
        let mut cost = pose.r.norm_squared();
        let (mut lambda, mut raise) = (1e-3, 2.0);
        let goal = tolerance * tolerance;
        // the cost of the last five iterations
        let mut costs = [f64::INFINITY; 5];
        for i in 0..iterations {
            if cost <= goal || (give_up && i >= 10 && cost > 0.9 * costs[i % 5]) {
                break;
            }
            costs[i % 5] = cost;
            // held still this step: a joint that moves the tool a 1e-12 as much as the others
            // (it only moves by rounding, e.g. a wrist turning about the tool point), and a
            // joint at a bound that the descent pushes beyond it (projected, its step would
            // only shrink the others')
            let largest = (0..N)
                .map(|i| jac.column(i).norm_squared())
                .fold(0.0, f64::max);
            let mut g = jac.tr_mul(&pose.r);
            for i in 0..N {
                if jac.column(i).norm_squared() <= 1e-24 * largest
                    || (x[i] <= lo[i] && g[i] > 0.0)
                    || (x[i] >= hi[i] && g[i] < 0.0)
                {
                    // a held joint's column and its gradient (the column's product) are zero
                    jac.column_mut(i).fill(0.0);
                    g[i] = 0.0;
                }
            }
            let a = jac.tr_mul(&jac);
            let floor = 1e-12 * (0..N).map(|i| a[(i, i)]).fold(1e-300, f64::max);
            let mut accepted = false;
            while lambda < 1e12 {
                let mut h = a;
                for i in 0..N {
                    h[(i, i)] += lambda * (a[(i, i)] + floor);
                }
                let Some(chol) = h.cholesky() else {
                    lambda *= raise;
                    raise *= 2.0;
                    continue;
                };
                let step = chol.solve(&(-g));
                inside &= strictly_within(&(x + step));
                let xn = (x + step).zip_zip_map(&lo, &hi, |v, l, h| v.clamp(l, h));
                set(&xn, work);
                let trial = self.pose(work, &mut trial_axes, &target);
                let cn = trial.r.norm_squared();
                if cn < cost {
                    // the gain against the linear model's, for the step taken (projected)
                    let s = xn - x;
                    let predicted = -(2.0 * g.dot(&s) + s.dot(&(a * s)));
                    let rho = if predicted > 0.0 {
                        (cost - cn) / predicted
                    } else {
                        0.0
                    };
                    let moved = s.norm();
                    x = xn;
                    pose = trial;
                    std::mem::swap(&mut axes, &mut trial_axes);
                    cost = cn;
                    lambda =
                        (lambda * (1.0 / 3.0f64).max(1.0 - (2.0 * rho - 1.0).powi(3))).max(1e-12);
                    raise = 2.0;
                    accepted = moved > 1e-15 * (1.0 + x.norm());
                    break;
                }
                lambda *= raise;
                raise *= 2.0;
            }
            if !accepted {
                break;
            }
            if cost > goal {
                // the Jacobian at the new point
                self.jacobian(&axes, &pose, &mut jac);
            }
        }
        set(&x, work);
        Descent {
            miss: miss(&pose.r, self.scale),
            inside,
        }
    }
}

/// The rotation vector (axis times angle) of a rotation matrix, accurate for small angles
/// (the angle from both its sine and its cosine, not from the trace alone).
fn rotation_vector(m: &Matrix3<f64>) -> Vector3<f64> {
    let v = 0.5
        * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
    let (s, c) = (v.norm(), 0.5 * (m.trace() - 1.0));
    if c > 0.0 || s > 1e-6 {
        if s == 0.0 { v } else { v * (s.atan2(c) / s) }
    } else {
        // near half a turn the skew part vanishes: the axis from the quaternion
        Rotation3::from_matrix_unchecked(*m).scaled_axis()
    }
}

fn miss(r: &Residual, scale: f64) -> Miss {
    Miss {
        distance: r.fixed_rows::<3>(0).norm(),
        angle: r.fixed_rows::<3>(3).norm() / scale,
    }
}
