//! The numerical solver for any chain: damped least squares (Levenberg–Marquardt, as Robotics
//! Toolbox's `ikine_LM`) over the leg's free joints, the joint limits as bounds (each step is
//! projected onto them), with a Jacobian by forward differences of the leg's forward
//! kinematics — nothing else of the chain is used, so any joint convention works.

use crate::dh::JointKind;
use crate::fk::{self, Frame};
use crate::model::Leg;
use nalgebra::{SMatrix, SVector, UnitQuaternion, Vector3};

/// Most free joints a leg may have for this solver.
pub const MAX_FREE: usize = 8;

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

/// Which joint limits bound the solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bounds {
    /// Every joint's.
    All,
    /// Only the prismatic joints' (the leg's reach).
    Slides,
}

type Residual = SVector<f64, 6>;
type Jacobian = SMatrix<f64, 6, MAX_FREE>;
type Square = SMatrix<f64, MAX_FREE, MAX_FREE>;
type Params = SVector<f64, MAX_FREE>;

const MAX_ITERATIONS: usize = 200;

impl Problem<'_> {
    /// Fills the dependent joints of `q` from its free ones.
    pub fn complete(&self, q: &mut [f64]) {
        for d in self.dependent {
            q[d.joint] = d.terms.iter().map(|&(k, g)| g * q[k]).sum::<f64>() + d.constant;
        }
    }

    /// The residual of the joint values `q` (all of the leg's, dependents filled).
    fn residual(&self, q: &[f64]) -> Residual {
        let t = fk::tool_pose(self.leg, q, Frame::Trunk);
        let dp = t.translation.vector - self.position;
        let mut r = Residual::zeros();
        r.fixed_rows_mut::<3>(0).copy_from(&dp);
        match self.goal {
            Goal::Position => {}
            Goal::Heading(h) => {
                let x = t.rotation * Vector3::x();
                r[3] = self.scale * crate::units::wrap_pi(x.y.atan2(x.x) - h);
            }
            Goal::Rotation(target) => {
                let e = (t.rotation * target.inverse()).scaled_axis();
                r.fixed_rows_mut::<3>(3).copy_from(&(e * self.scale));
            }
        }
        r
    }

    /// How far the joint values `q` leave the contact from the target.
    pub fn miss(&self, q: &[f64]) -> Miss {
        let r = self.residual(q);
        Miss {
            distance: r.fixed_rows::<3>(0).norm(),
            angle: r.fixed_rows::<3>(3).norm() / self.scale,
        }
    }

    /// Refines `q` (the leg's joint values: the start in, the result out) until the residual is
    /// below `tolerance` (m), the steps stall or the iterations run out; every step is
    /// projected onto the `bounds` chosen.
    pub fn solve(&self, q: &mut [f64], bounds: Bounds, tolerance: f64) -> Miss {
        let n = self.free.len();
        debug_assert!(n <= MAX_FREE);
        let mut lo = Params::repeat(f64::NEG_INFINITY);
        let mut hi = Params::repeat(f64::INFINITY);
        let mut x = Params::zeros();
        for (i, &j) in self.free.iter().enumerate() {
            if bounds == Bounds::All || self.leg.joints[j].kind == JointKind::Prismatic {
                (lo[i], hi[i]) = self.bounds[i];
            }
            x[i] = q[j].clamp(lo[i], hi[i]);
        }
        let work = q;
        let set = |x: &Params, work: &mut [f64]| {
            for (i, &j) in self.free.iter().enumerate() {
                work[j] = x[i];
            }
            self.complete(work);
        };
        set(&x, work);
        let mut r = self.residual(work);
        let mut cost = r.norm_squared();
        let mut lambda = 1e-3;
        let goal = tolerance * tolerance;
        for _ in 0..MAX_ITERATIONS {
            if cost <= goal {
                break;
            }
            // forward-difference Jacobian
            let mut jac = Jacobian::zeros();
            for i in 0..n {
                let h = 1e-7 * (1.0 + x[i].abs());
                let mut xi = x;
                xi[i] += h;
                set(&xi, work);
                let ri = self.residual(work);
                jac.set_column(i, &((ri - r) / h));
            }
            let a: Square = jac.transpose() * jac;
            let g: Params = jac.transpose() * r;
            let floor = 1e-12 * (0..n).map(|i| a[(i, i)]).fold(1e-300, f64::max);
            let mut accepted = false;
            while lambda < 1e12 {
                let mut h = a;
                for i in 0..MAX_FREE {
                    h[(i, i)] += lambda * (a[(i, i)] + floor) + if i < n { 0.0 } else { 1.0 };
                }
                let Some(chol) = h.cholesky() else {
                    lambda *= 4.0;
                    continue;
                };
                let step = chol.solve(&(-g));
                let xn = (x + step).zip_zip_map(&lo, &hi, |v, l, h| v.clamp(l, h));
                set(&xn, work);
                let rn = self.residual(work);
                let cn = rn.norm_squared();
                if cn < cost {
                    let moved = (xn - x).norm();
                    x = xn;
                    r = rn;
                    cost = cn;
                    lambda = (lambda / 3.0).max(1e-12);
                    accepted = moved > 1e-15 * (1.0 + x.norm());
                    break;
                }
                lambda *= 4.0;
            }
            if !accepted {
                break;
            }
        }
        set(&x, work);
        Miss {
            distance: r.fixed_rows::<3>(0).norm(),
            angle: r.fixed_rows::<3>(3).norm() / self.scale,
        }
    }
}
