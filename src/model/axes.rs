//! The DH chain through located joint axes, fitted ones (`extract-dh`, [`crate::identify`]) or
//! a model's at zero joint values (`model dh`, [`Leg::through_axes`]): per pair of successive axes either the common
//! normal (standard DH) or, where that normal would leave the measured geometry because the
//! axes are nearly parallel, Hayati's frame (b = 0, the extra rotation beta about y), so that
//! every identified offset stays bounded and the chain runs exactly along the given axes.
//!
//! The rule, per pair (axis i-1, axis i), with E the extent of the measured geometry (the
//! largest distance between the fitted axis points and the tool point):
//! - the common normal is used when it exists and its length |a|, its foot's offset |b| from
//!   the previous origin and its other foot's distance from axis i's fitted point are all
//!   within 2 E (`skew`, or `intersecting` when a is within 3 sigma of the fits);
//! - otherwise, for axes within 45 deg of parallel, Hayati's frame: the origin where axis i
//!   crosses the plane through the previous origin normal to axis i-1 (b = 0), x toward it,
//!   alpha and beta turning z_{i-1} onto z_i (`parallel` or `antiparallel`; `coincident`
//!   when that point is the previous origin itself, x then kept);
//! - otherwise the common normal, however long: the data demand it.
//!
//! No axis is moved or turned: the chain's forward kinematics is that of the given axes.

use super::Leg;
use crate::dh::{Dh, Joint, JointKind, Link};
use crate::units::{to_deg, wrap_pi};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Floor of the position tolerance (m) for noise-free fits.
const POSITION_FLOOR: f64 = 1e-10;
/// How many extents of the measured geometry a common normal may reach.
pub const EXTENT_FACTOR: f64 = 2.0;
/// Below this |sin| of the angle between two axes their common normal is not computed.
const SIN_FLOOR: f64 = 1e-14;

/// How many fitted sigmas make two axes "the same" in direction or position.
pub const SIGMAS: f64 = 3.0;

/// A located joint axis: what the construction takes, from fitted sweeps (`extract-dh`) or
/// from a model at zero joint values (`model dh`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// Revolute or prismatic (then only the direction is meaningful).
    pub kind: JointKind,
    /// Unit direction, signed by the right-hand rule for increasing joint value.
    pub direction: Vector3<f64>,
    /// A point on the axis (circle centre or mean point) (m).
    pub point: Vector3<f64>,
    /// 1-sigma direction uncertainty (rad).
    pub direction_sigma: f64,
    /// 1-sigma position uncertainty across the axis (m).
    pub position_sigma: f64,
    /// 1-sigma uncertainty of the point along the axis (m).
    pub along_sigma: f64,
}

impl Axis {
    /// An axis known exactly (no uncertainty): a model's.
    pub fn exact(kind: JointKind, direction: Vector3<f64>, point: Vector3<f64>) -> Self {
        Axis {
            kind,
            direction,
            point,
            direction_sigma: 0.0,
            position_sigma: 0.0,
            along_sigma: 0.0,
        }
    }
}

/// How the common normal between two successive axes was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalCase {
    /// A unique common normal.
    Skew,
    /// The axes meet (distance within uncertainty): a = 0 up to the reported gap.
    Intersecting,
    /// Parallel (within uncertainty): normal through the previous origin.
    Parallel,
    /// Antiparallel (within uncertainty): normal through the previous origin.
    Antiparallel,
    /// The same line (within uncertainty): a = 0.
    Coincident,
    /// The last frame: normal toward the tool point.
    Tool,
}

impl NormalCase {
    /// Lower-case name for reports.
    pub fn name(self) -> &'static str {
        match self {
            NormalCase::Skew => "skew",
            NormalCase::Intersecting => "intersecting",
            NormalCase::Parallel => "parallel",
            NormalCase::Antiparallel => "antiparallel",
            NormalCase::Coincident => "coincident",
            NormalCase::Tool => "tool",
        }
    }
}

/// What was decided for one link.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkReport {
    /// The case of the common normal between the joint's axis and the next one.
    pub case: NormalCase,
    /// Angle between the two axes (rad, 0..pi/2 folded for parallel detection).
    pub angle: f64,
    /// Distance between the two axes (m) along their common normal (or between parallels).
    pub distance: f64,
    /// Whether the next axis is prismatic and its line was placed by convention.
    pub placed: bool,
    /// Plain-text explanation of the choice.
    pub note: String,
}

/// A unit vector perpendicular to `v` (deterministic).
pub fn any_perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let a = v.abs();
    let e = if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    v.cross(&e).normalize()
}

/// A located line in the construction.
#[derive(Clone, Copy)]
pub(crate) struct Line {
    pub(crate) p: Vector3<f64>,
    pub(crate) z: Vector3<f64>,
}

/// Per-link decisions, fixed while propagating uncertainty.
#[derive(Clone, Copy)]
pub(crate) struct Decision {
    case: NormalCase,
    /// x reversed (a negated) to keep the joint's theta offset within +-90 deg.
    flip: bool,
}

/// Feet of the common normal of two non-parallel lines: points on `a` and on `b`.
pub(crate) fn common_normal(a: &Line, b: &Line) -> (Vector3<f64>, Vector3<f64>) {
    let w = a.p - b.p;
    let ab = a.z.dot(&b.z);
    let (d, e) = (a.z.dot(&w), b.z.dot(&w));
    // 1 - ab^2 without cancellation for nearly parallel lines.
    let den = a.z.cross(&b.z).norm_squared();
    let s = (ab * e - d) / den;
    let t = (e - ab * d) / den;
    (a.p + s * a.z, b.p + t * b.z)
}

/// Where `line` crosses the plane through `origin` normal to `z` (`line` not parallel to it).
fn plane_point(origin: &Vector3<f64>, z: &Vector3<f64>, line: &Line) -> Vector3<f64> {
    line.p + ((origin - line.p).dot(z) / line.z.dot(z)) * line.z
}

/// Angle between two lines (0..pi/2), accurate for nearly parallel ones.
fn line_angle(u: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    u.cross(v).norm().atan2(u.dot(v).abs())
}

/// Signed angle from `u` to `v` about `axis`.
fn angle_about(u: &Vector3<f64>, v: &Vector3<f64>, axis: &Vector3<f64>) -> f64 {
    u.cross(v).dot(axis).atan2(u.dot(v))
}

/// The extent of the measured geometry: the largest distance between the fitted axis points
/// and the tool point (m).
pub fn extent(axes: &[Axis], tool: &Vector3<f64>) -> f64 {
    let points: Vec<Vector3<f64>> = axes.iter().map(|a| a.point).chain([*tool]).collect();
    points
        .iter()
        .enumerate()
        .flat_map(|(i, p)| points[i + 1..].iter().map(move |q| (p - q).norm()))
        .fold(0.0, f64::max)
}

/// Tolerances and bounds of one construction.
struct Limits<'a> {
    axes: &'a [Axis],
    /// How many extents a common normal may reach.
    reach: f64,
    /// The largest |a|, |b| a common normal may give (m).
    bound: f64,
    /// A distance below which two points are one (m).
    floor: f64,
}

impl Limits<'_> {
    fn position(&self, i: usize, j: usize) -> f64 {
        let a = self.axes;
        (SIGMAS * a[i].position_sigma.hypot(a[j].position_sigma)).max(POSITION_FLOOR)
    }

    /// The case of the pair `prev` (axis `i - 1`, its frame origin at `origin`) and `next`
    /// (axis `i`, located at its fitted point) by the rule of the module.
    fn classify(&self, i: usize, prev: &Line, origin: &Vector3<f64>, next: &Line) -> NormalCase {
        let sin = prev.z.cross(&next.z).norm();
        let cos = prev.z.dot(&next.z);
        let bound = self.bound + self.position(i - 1, i);
        if sin > SIN_FLOOR {
            let (f0, f1) = common_normal(prev, next);
            let a = (f1 - f0).norm();
            let b = (f0 - origin).dot(&prev.z);
            if a <= bound && b.abs() <= bound && (f1 - next.p).norm() <= bound {
                return if a <= self.position(i - 1, i) {
                    NormalCase::Intersecting
                } else {
                    NormalCase::Skew
                };
            }
        }
        if cos.abs() < std::f64::consts::FRAC_1_SQRT_2 {
            NormalCase::Skew
        } else if (plane_point(origin, &prev.z, next) - origin).norm() <= self.floor {
            NormalCase::Coincident
        } else if cos > 0.0 {
            NormalCase::Parallel
        } else {
            NormalCase::Antiparallel
        }
    }
}

/// Whether a case uses Hayati's frame.
pub(crate) fn is_hayati(case: NormalCase) -> bool {
    matches!(
        case,
        NormalCase::Parallel | NormalCase::Antiparallel | NormalCase::Coincident
    )
}

/// The leg through `axes` (in order) ending at `tool` with joint values `home`, one report per
/// link, and the decisions taken (or reused from `fixed`); a common normal may reach `reach`
/// extents ([`EXTENT_FACTOR`] for fitted axes).
pub(crate) fn construct(
    name: &str,
    joint_names: &[String],
    axes: &[Axis],
    tool: &Vector3<f64>,
    home: &[f64],
    fixed: Option<&[Decision]>,
    reach: f64,
) -> (Leg, Vec<LinkReport>, Vec<Decision>) {
    let e = extent(axes, tool);
    let limits = Limits {
        axes,
        reach,
        bound: reach * e,
        floor: POSITION_FLOOR * e.max(1.0),
    };
    let mut chain = Chain::start(&limits, home, fixed);
    for i in 1..axes.len() {
        chain.link(i, e);
    }
    chain.last(tool);
    chain.frame0_x();
    let leg = chain.leg(name, joint_names, tool);
    (leg, chain.links, chain.decisions)
}

/// The frames of a construction as they are placed, frame 0 first.
struct Chain<'a> {
    limits: &'a Limits<'a>,
    home: &'a [f64],
    fixed: Option<&'a [Decision]>,
    /// The axes as lines (frame 0's origin and prismatic axes placed by convention).
    lines: Vec<Line>,
    /// Frame origins, x axes (x[0] set last) and z axes.
    o: Vec<Vector3<f64>>,
    x: Vec<Vector3<f64>>,
    z: Vec<Vector3<f64>>,
    /// The normals the joint angles are measured to: the x axes but in Hayati's frames.
    normals: Vec<Vector3<f64>>,
    /// Per joint (a, alpha, beta, b) at home.
    dh: Vec<[f64; 4]>,
    links: Vec<LinkReport>,
    decisions: Vec<Decision>,
    /// The last frame's origin.
    on: Vector3<f64>,
}

/// Where frame i goes: the foot of its normal on axis i-1, the normal, its origin on axis i,
/// the signed length a and the note of the choice.
struct Placement {
    foot: Vector3<f64>,
    normal: Vector3<f64>,
    origin: Vector3<f64>,
    a: f64,
    note: String,
}

impl<'a> Chain<'a> {
    /// The lines of the axes, frame 0's origin on axis 1: at the common normal with axis 2
    /// when the rule takes it.
    fn start(limits: &'a Limits<'a>, home: &'a [f64], fixed: Option<&'a [Decision]>) -> Self {
        let axes = limits.axes;
        let n = axes.len();
        let mut lines: Vec<Line> = axes
            .iter()
            .map(|a| Line {
                p: a.point,
                z: a.direction,
            })
            .collect();
        let mut chain = Chain {
            limits,
            home,
            fixed,
            lines: Vec::new(),
            o: Vec::new(),
            x: vec![Vector3::zeros()],
            z: vec![lines[0].z],
            normals: vec![Vector3::zeros()],
            dh: vec![[0.0; 4]; n],
            links: Vec::with_capacity(n),
            decisions: Vec::with_capacity(n),
            on: Vector3::zeros(),
        };
        let mut origin = lines[0].p;
        if n > 1 && axes[1].kind == JointKind::Revolute {
            let (l0, l1) = (lines[0], lines[1]);
            if matches!(
                chain.decide(1, &l0, &origin, &l1),
                NormalCase::Skew | NormalCase::Intersecting
            ) {
                origin = common_normal(&l0, &l1).0;
            }
        }
        lines[0].p = origin;
        chain.lines = lines;
        chain.o.push(origin);
        chain
    }

    /// The case of the pair (axis i-1, axis i): the one fixed, or by the rule.
    fn decide(&self, i: usize, prev: &Line, origin: &Vector3<f64>, next: &Line) -> NormalCase {
        match self.fixed {
            Some(d) => d[i - 1].case,
            None => self.limits.classify(i, prev, origin, next),
        }
    }

    /// Whether the normal after joint k should be reversed to keep its theta offset small.
    fn flip_for(
        &self,
        k: usize,
        x_prev: &Vector3<f64>,
        x: &Vector3<f64>,
        z_prev: &Vector3<f64>,
    ) -> bool {
        let q = match self.limits.axes[k].kind {
            JointKind::Revolute => self.home[k],
            JointKind::Prismatic => 0.0,
        };
        wrap_pi(angle_about(x_prev, x, z_prev) - q).abs() > std::f64::consts::FRAC_PI_2
    }

    /// Hayati's frame i: its origin where axis i crosses the plane through the previous
    /// origin normal to axis i-1 (`e` the extent, for the note).
    fn hayati(&self, i: usize, case: NormalCase, prev: &Line, next: &Line, e: f64) -> Placement {
        let angle = line_angle(&prev.z, &next.z);
        let foot = self.o[i - 1];
        let origin = plane_point(&foot, &prev.z, next);
        let w = origin - foot;
        if case == NormalCase::Coincident {
            let normal = if i == 1 {
                any_perpendicular(&prev.z)
            } else {
                self.x[i - 1]
            };
            return Placement {
                foot,
                normal,
                origin,
                a: w.dot(&normal),
                note: format!(
                    "axis {} passes through the previous origin (angle {:.3e} deg): Hayati's frame with a = 0, x kept, b = 0",
                    i + 1,
                    to_deg(angle)
                ),
            };
        }
        let a = w.norm();
        let why = if prev.z.cross(&next.z).norm() > SIN_FLOOR {
            format!(
                "would lie beyond {} x the extent of the measured geometry ({e:.4} m)",
                self.limits.reach
            )
        } else {
            "is not unique".to_string()
        };
        Placement {
            foot,
            normal: w / a,
            origin,
            a,
            note: format!(
                "axes {i} and {} are {} within {:.3e} deg: their common normal {why}, so Hayati's frame: origin where axis {} crosses the plane normal to axis {i} through the previous origin (b = 0), x toward it, the tilt in beta",
                i + 1,
                case.name(),
                to_deg(angle),
                i + 1
            ),
        }
    }

    /// Frame i on the common normal of axes i-1 and i.
    fn normal(i: usize, case: NormalCase, prev: &Line, next: &Line) -> Placement {
        let angle = line_angle(&prev.z, &next.z);
        let (f0, f1) = common_normal(prev, next);
        let gap = f1 - f0;
        let (normal, a, note) = if case == NormalCase::Skew {
            // along z_{i-1} x z_i, not gap / |gap|: a gap of roundings (axes that meet far
            // out) has no direction
            let c = prev.z.cross(&next.z).normalize();
            let normal = if gap.dot(&c) < 0.0 { -c } else { c };
            let a = gap.dot(&normal);
            let note = format!(
                "axes {i} and {} are skew (angle {:.6} deg): unique common normal, a = {a:.6} m",
                i + 1,
                to_deg(angle)
            );
            (normal, a, note)
        } else {
            let normal = prev.z.cross(&next.z).normalize();
            let note = format!(
                "axes {i} and {} intersect (gap {:.3e} m, within {SIGMAS} sigma): x along z{} x z{i}",
                i + 1,
                gap.norm(),
                i - 1
            );
            (normal, gap.dot(&normal), note)
        };
        Placement {
            foot: f0,
            normal,
            origin: f1,
            a,
            note,
        }
    }

    /// Places frame i (on axis i+1 in the paper's numbering) and its link's parameters.
    fn link(&mut self, i: usize, e: f64) {
        let prev = self.lines[i - 1];
        let placed = self.limits.axes[i].kind == JointKind::Prismatic;
        if placed {
            self.lines[i].p = self.o[i - 1];
        }
        let next = self.lines[i];
        let case = self.decide(i, &prev, &self.o[i - 1], &next);
        let p = if is_hayati(case) {
            self.hayati(i, case, &prev, &next, e)
        } else {
            Self::normal(i, case, &prev, &next)
        };
        let flip = match self.fixed {
            Some(d) => d[i - 1].flip,
            None => {
                case != NormalCase::Coincident
                    && i >= 2
                    && self.flip_for(i - 1, &self.x[i - 1], &p.normal, &prev.z)
            }
        };
        let (normal, a) = if flip {
            (-p.normal, -p.a)
        } else {
            (p.normal, p.a)
        };
        self.decisions.push(Decision { case, flip });
        // z_i in the frame (normal, z_{i-1} x normal, z_{i-1}) is
        // (sin beta, -sin alpha cos beta, cos alpha cos beta).
        let y = prev.z.cross(&normal);
        let (zx, zy, zz) = (next.z.dot(&normal), next.z.dot(&y), next.z.dot(&prev.z));
        let alpha = (-zy).atan2(zz);
        let (beta, xi) = if is_hayati(case) {
            let beta = zx.atan2(zy.hypot(zz));
            let (sa, ca) = alpha.sin_cos();
            let (sb, cb) = beta.sin_cos();
            (beta, normal * cb + y * (sa * sb) - prev.z * (ca * sb))
        } else {
            (0.0, normal)
        };
        let note = if placed {
            format!(
                "{}; axis {} is prismatic: its line is placed through the previous origin",
                p.note,
                i + 1
            )
        } else {
            p.note
        };
        self.links.push(LinkReport {
            case,
            angle: line_angle(&prev.z, &next.z),
            distance: a.abs(),
            placed,
            note,
        });
        self.dh[i - 1] = [a, alpha, beta, (p.foot - self.o[i - 1]).dot(&prev.z)];
        self.o.push(p.origin);
        self.x.push(xi);
        self.normals.push(normal);
        self.z.push(next.z);
    }

    /// The last frame: z along the last axis, x toward the tool point.
    fn last(&mut self, tool: &Vector3<f64>) {
        let n = self.lines.len();
        let last = self.lines[n - 1];
        let foot = self.o[n - 1] + (tool - self.o[n - 1]).dot(&last.z) * last.z;
        let radial = tool - foot;
        let r = radial.norm();
        let on_axis = r <= self.limits.position(n - 1, n - 1);
        let xn = if on_axis {
            if n == 1 {
                any_perpendicular(&last.z)
            } else {
                self.x[n - 1]
            }
        } else {
            radial / r
        };
        let flip = match self.fixed {
            Some(d) => d[n - 1].flip,
            None => !on_axis && n >= 2 && self.flip_for(n - 1, &self.x[n - 1], &xn, &last.z),
        };
        self.decisions.push(Decision {
            case: NormalCase::Tool,
            flip,
        });
        let xn = if flip { -xn } else { xn };
        let an = match (on_axis, flip) {
            (true, _) => 0.0,
            (false, false) => r,
            (false, true) => -r,
        };
        self.dh[n - 1] = [an, 0.0, 0.0, (foot - self.o[n - 1]).dot(&last.z)];
        self.on = foot + an * xn;
        self.links.push(LinkReport {
            case: NormalCase::Tool,
            angle: 0.0,
            distance: r,
            placed: false,
            note: if on_axis {
                format!(
                    "the tool point lies on axis {n} (distance {r:.3e} m): last frame origin at its foot, x kept"
                )
            } else {
                format!("last frame: x toward the tool point, a = {r:.6} m from axis {n}")
            },
        });
        self.x.push(xn);
        self.normals.push(xn);
        self.z.push(last.z);
    }

    /// Frame 0's x axis, such that joint 1 gets zero offsets.
    fn frame0_x(&mut self) {
        let (kind, home) = (self.limits.axes[0].kind, self.home[0]);
        let z0 = self.z[0];
        let x1 = self.normals[1];
        self.x[0] = match kind {
            JointKind::Revolute => {
                UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(z0), -home) * x1
            }
            JointKind::Prismatic => x1,
        };
        if kind == JointKind::Prismatic {
            self.o[0] -= home * z0;
            self.dh[0][3] += home;
        }
    }

    /// The leg of the placed frames: the DH rows at zero joint values, frame 0 as the base and
    /// the tool point in the last frame.
    fn leg(&self, name: &str, joint_names: &[String], tool: &Vector3<f64>) -> Leg {
        let axes = self.limits.axes;
        let n = axes.len();
        let mut joints = Vec::with_capacity(n);
        for i in 0..n {
            let theta_home = angle_about(&self.x[i], &self.normals[i + 1], &self.z[i]);
            let [a, alpha, beta, b_home] = self.dh[i];
            let (theta, b) = match axes[i].kind {
                JointKind::Revolute => (wrap_pi(theta_home - self.home[i]), b_home),
                JointKind::Prismatic => (theta_home, b_home - self.home[i]),
            };
            let link = Link::Standard(Dh {
                a,
                alpha,
                b,
                theta,
                beta,
            });
            joints.push(Joint::with_link(
                joint_names[i].clone(),
                axes[i].kind,
                link,
                f64::NEG_INFINITY,
                f64::INFINITY,
            ));
        }
        let frame = |o: &Vector3<f64>, x: &Vector3<f64>, z: &Vector3<f64>| {
            let y = z.cross(x);
            let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[*x, y, *z]));
            Isometry3::from_parts(
                Translation3::from(*o),
                UnitQuaternion::from_rotation_matrix(&r),
            )
        };
        let base = frame(&self.o[0], &self.x[0], &self.z[0]);
        let last_frame = frame(&self.on, &self.x[n], &self.z[n]);
        let tool_local = last_frame.inverse_transform_vector(&(tool - self.on));
        Leg::new(
            name,
            base,
            Isometry3::translation(tool_local.x, tool_local.y, tool_local.z),
            joints,
        )
    }
}
