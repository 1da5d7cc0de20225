//! One leg written in another link form, with the same poses of the tool for every joint value.
//!
//! Any leg has an exact general form, and an exact standard-DH form through its joint axes at
//! zero joint values (common normals, Hayati's beta for nearly parallel axes, a base and a tool
//! transform), the construction of [`super::axes`]; a leg's own frames are kept when they
//! have the form asked for. A general joint has an exact modified-DH form when its
//! axis, once the frame is turned so that it is z, is perpendicular to the previous frame's x
//! axis and its origin lies in the plane of that x axis and its own axis (the first joint's
//! origin may go into the base instead); a modified-DH chain
//! always has a standard-DH form (its first `a`, `alpha` go into the base). Hayati's beta has
//! no modified-DH form except on the last joint (where it goes into the tool).

use super::axes::{self, EXTENT_FACTOR, LinkReport, construct};
use super::{Leg, Model};
use crate::dh::{Affine, Convention, Dh, Link, Mdh};
use crate::error::{Error, Result};
use crate::units::to_deg;
use nalgebra::{Isometry3, Rotation3, Unit, Vector3};

/// A joint axis.
type Axis = Unit<Vector3<f64>>;

/// How many extents of a leg a common normal may reach in a modified-DH table built through
/// the axes, which has no Hayati beta: far enough for axes a few 1e-4 rad from parallel,
/// near enough that the long normal and its way back lose under 1e4 roundings of the leg's
/// size.
const MODIFIED_REACH: f64 = 1e4;

/// The default tolerance of an exact form: 1e-9 rad for angles, 1e-9 of the leg's size in m.
pub const EXACT: f64 = 1e-9;

impl Leg {
    /// The form of the leg's joints, `None` when they mix forms.
    pub fn convention(&self) -> Option<Convention> {
        let first = self.joints.first()?.link().convention();
        self.joints
            .iter()
            .all(|j| j.link().convention() == first)
            .then_some(first)
    }

    /// The leg in `convention`, or an error naming the first joint that has no exact form in
    /// it (`tolerance` as [`EXACT`]).
    pub fn to_convention(&self, convention: Convention, tolerance: f64) -> Result<Leg> {
        match convention {
            Convention::General => Ok(self.to_general()),
            Convention::Modified => self.to_modified(tolerance),
            Convention::Standard => self.to_standard(tolerance),
        }
    }

    /// The leg with every joint written as origin and axis (always exact). Frame i is then the
    /// frame of joint i (after its motion), as in modified DH.
    pub fn to_general(&self) -> Leg {
        let (links, tool) = self.general_links();
        let joints = self
            .joints
            .iter()
            .zip(links)
            .map(|(j, (origin, axis))| {
                j.relinked(Link::General {
                    origin: origin.to_isometry(),
                    axis,
                })
            })
            .collect();
        Leg::new(self.name.clone(), *self.base(), tool.to_isometry(), joints)
    }

    /// The leg in modified DH: its own frames when they have that form, else the frames
    /// through its joint axes ([`Leg::through_axes`]); an error naming the joint and why when
    /// neither has one.
    pub fn to_modified(&self, tolerance: f64) -> Result<Leg> {
        if self.convention() == Some(Convention::Modified) {
            return Ok(self.clone());
        }
        let (base, rows, tool) = match self.modified_rows(tolerance) {
            Ok(parts) => parts,
            Err(_) => {
                let (built, reports) = self.through_axes(tolerance, MODIFIED_REACH);
                built
                    .modified_rows(tolerance)
                    .map_err(|_| no_modified_form(&built, &reports))?
            }
        };
        let joints = self
            .joints
            .iter()
            .zip(rows)
            .map(|(j, r)| j.relinked(Link::Modified(r)))
            .collect();
        Ok(Leg::new(
            self.name.clone(),
            base.to_isometry(),
            tool.to_isometry(),
            joints,
        ))
    }

    /// The leg in standard DH (with Hayati's beta where successive axes are nearly parallel):
    /// its own frames when they have the modified form, else the frames through its joint axes
    /// ([`Leg::through_axes`]), which always have one.
    pub fn to_standard(&self, tolerance: f64) -> Result<Leg> {
        if self.convention() == Some(Convention::Standard) {
            return Ok(self.clone());
        }
        let Ok((base, rows, tool)) = self.modified_rows(tolerance) else {
            return Ok(self.through_axes(tolerance, EXTENT_FACTOR).0);
        };
        // Frame 0 of standard DH is the modified frame 0 moved along the first a and alpha.
        let first = rows.first().map_or_else(Affine::identity, |r| {
            Affine::rot_x(r.alpha).compose(&Affine::translation(Vector3::new(r.a, 0.0, 0.0)))
        });
        let base = base.compose(&first).to_isometry();
        let joints = self
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let next = rows.get(i + 1);
                j.relinked(Link::Standard(Dh {
                    a: next.map_or(0.0, |n| n.a),
                    alpha: next.map_or(0.0, |n| n.alpha),
                    b: rows[i].d,
                    theta: rows[i].theta,
                    beta: 0.0,
                }))
            })
            .collect();
        Ok(Leg::new(
            self.name.clone(),
            base,
            tool.to_isometry(),
            joints,
        ))
    }

    /// The leg in standard DH through its joint axes at zero joint values, built as
    /// `extract-dh` builds one through fitted axes ([`super::axes`]: common normals, each
    /// origin free along its axis, Hayati's frame where successive axes are nearly parallel),
    /// its base the pose of frame 0 in the trunk frame and its tool the rest of the way to the
    /// tool pose; names, kinds and limits kept, a beta within `tolerance` of 0 taken as 0. A
    /// common normal may reach `reach` times the leg's extent before Hayati's frame is taken.
    /// With the construction's report per link.
    pub fn through_axes(&self, tolerance: f64, reach: f64) -> (Leg, Vec<LinkReport>) {
        if self.joints.is_empty() {
            return (self.clone(), Vec::new());
        }
        let (links, tool) = self.general_links();
        let mut at = *self.base_affine();
        let located: Vec<axes::Axis> = self
            .joints
            .iter()
            .zip(&links)
            .map(|(j, (origin, axis))| {
                at = at.compose(origin);
                axes::Axis::exact(j.kind, (at.r * axis.into_inner()).normalize(), at.p)
            })
            .collect();
        let tool_pose = at.compose(&tool);
        let names: Vec<String> = self.joints.iter().map(|j| j.name.clone()).collect();
        let home = vec![0.0; self.joints.len()];
        let (built, reports, _) = construct(
            &self.name,
            &names,
            &located,
            &tool_pose.p,
            &home,
            None,
            reach,
        );
        let joints = self
            .joints
            .iter()
            .zip(&built.joints)
            .map(|(j, b)| {
                let mut d = *b.dh().expect("the construction writes standard DH");
                if d.beta.abs() <= tolerance {
                    d.beta = 0.0;
                }
                j.relinked(Link::Standard(d))
            })
            .collect();
        let chain = Leg::new(
            self.name.clone(),
            *built.base(),
            Isometry3::identity(),
            joints,
        );
        // The last frame at zero joint values; the tool pose from it.
        let (chain_links, tail) = chain.general_links();
        let last = chain_links
            .iter()
            .fold(*chain.base_affine(), |t, (o, _)| t.compose(o))
            .compose(&tail);
        let tool = last.inverse().compose(&tool_pose).to_isometry();
        let leg = Leg::new(self.name.clone(), *chain.base(), tool, chain.joints);
        (leg, reports)
    }

    /// Each joint's origin and axis, and the tool transform after the last joint's frame.
    fn general_links(&self) -> (Vec<(Affine, Axis)>, Affine) {
        let mut pending = Affine::identity();
        let links = self
            .joints
            .iter()
            .map(|j| {
                let z = Vector3::z_axis();
                let (origin, axis, next) = match j.link() {
                    Link::Standard(d) => (pending.compose(&d.head()), z, d.tail()),
                    Link::Modified(m) => (pending.compose(&m.origin()), z, Affine::identity()),
                    Link::General { origin, axis } => (
                        pending.compose(&Affine::from_isometry(origin)),
                        *axis,
                        Affine::identity(),
                    ),
                };
                pending = next;
                (origin, axis)
            })
            .collect();
        (links, pending.compose(self.tool_affine()))
    }

    /// The base, each joint's modified-DH row and the tool transform after the last joint's
    /// frame. The first joint's origin goes into the base when it has no modified-DH form.
    fn modified_rows(&self, tolerance: f64) -> Result<(Affine, Vec<Mdh>, Affine)> {
        if self.convention() == Some(Convention::Modified) {
            let rows = self.joints.iter().filter_map(|j| match j.link() {
                Link::Modified(r) => Some(*r),
                _ => None,
            });
            return Ok((*self.base_affine(), rows.collect(), *self.tool_affine()));
        }
        let last = self.joints.len().saturating_sub(1);
        if let Some((j, d)) = self.joints[..last]
            .iter()
            .find_map(|j| j.dh().filter(|d| d.beta != 0.0).map(|d| (j, d)))
        {
            return Err(Error::geometry(format!(
                "leg '{}', joint '{}': Hayati's beta ({} deg) has no modified-DH form",
                self.name,
                j.name,
                to_deg(d.beta)
            )));
        }
        let (links, tool) = self.general_links();
        let scale = 1.0
            + links
                .iter()
                .map(|(o, _)| o.p.norm())
                .fold(tool.p.norm(), f64::max);
        let mut base = *self.base_affine();
        // The turn that brought the previous joint's axis onto z, undone in this origin.
        let mut pending = Affine::identity();
        let mut rows = Vec::with_capacity(links.len());
        for (i, (j, (origin, axis))) in self.joints.iter().zip(&links).enumerate() {
            let turn = onto_z(axis);
            let origin = pending.compose(origin).compose(&turn);
            pending = turn.inverse();
            let row = match modified_form(&origin, tolerance, scale) {
                Ok(row) => row,
                Err(_) if i == 0 => {
                    base = base.compose(&origin);
                    Mdh {
                        a: 0.0,
                        alpha: 0.0,
                        theta: 0.0,
                        d: 0.0,
                    }
                }
                Err(why) => {
                    return Err(Error::geometry(format!(
                        "leg '{}', joint '{}' has no exact modified-DH form: {why}",
                        self.name, j.name
                    )));
                }
            };
            rows.push(row);
        }
        Ok((base, rows, pending.compose(&tool)))
    }
}

impl Model {
    /// The same model with every leg in `convention` (joints, limits and constraints kept),
    /// or an error naming the first joint with no exact form.
    pub fn to_convention(&self, convention: Convention, tolerance: f64) -> Result<Model> {
        let mut m = self.clone();
        m.legs = self
            .legs
            .iter()
            .map(|l| l.to_convention(convention, tolerance))
            .collect::<Result<_>>()?;
        Ok(m)
    }
}

/// Why a leg built through its axes has no modified-DH form: the first joint before the last
/// with Hayati's beta, and the construction's note on its pair of axes.
fn no_modified_form(built: &Leg, reports: &[LinkReport]) -> Error {
    let last = built.joints.len().saturating_sub(1);
    let found = built.joints[..last]
        .iter()
        .zip(reports)
        .find_map(|(j, r)| j.dh().filter(|d| d.beta != 0.0).map(|d| (j, d, r)));
    match found {
        Some((j, d, r)) => Error::geometry(format!(
            "leg '{}', joint '{}' has no modified-DH form: {}; modified DH has no beta ({:.6e} deg here), standard DH takes it",
            built.name,
            j.name,
            r.note,
            to_deg(d.beta)
        )),
        None => Error::geometry(format!("leg '{}' has no modified-DH form", built.name)),
    }
}

/// A rotation that takes z onto `axis` (the identity when it is z, a half turn about x when
/// it is -z, else the shortest turn).
fn onto_z(axis: &Unit<Vector3<f64>>) -> Affine {
    let z = Vector3::z();
    if axis.into_inner() == z {
        return Affine::identity();
    }
    if (axis.into_inner() + z).norm() < 1e-12 {
        return Affine::rot_x(std::f64::consts::PI);
    }
    let r = Rotation3::rotation_between(&z, &axis.into_inner()).unwrap_or_else(Rotation3::identity);
    Affine {
        r: *r.matrix(),
        p: Vector3::zeros(),
    }
}

/// `Rot_x(alpha) Trans_x(a) Rot_z(theta) Trans_z(d)` equal to `origin` within the tolerance
/// (angles in rad, lengths relative to `scale` m), or why there is none.
fn modified_form(origin: &Affine, tolerance: f64, scale: f64) -> std::result::Result<Mdh, String> {
    let (r, p) = (&origin.r, &origin.p);
    // The joint axis must be perpendicular to the previous x axis.
    if r[(0, 2)].abs() > tolerance {
        return Err(format!(
            "its axis has a component {:.3e} along the previous frame's x axis (a DH axis is \
             perpendicular to it)",
            r[(0, 2)]
        ));
    }
    let alpha = f64::atan2(-r[(1, 2)], r[(2, 2)]);
    let about_z = Affine::rot_x(-alpha).r * r;
    let theta = f64::atan2(about_z[(1, 0)], about_z[(0, 0)]);
    let z = r.column(2).into_owned();
    let (a, d) = (p.x, p.dot(&z));
    let off = (p - Vector3::new(a, 0.0, 0.0) - z * d).norm();
    if off > tolerance * scale {
        return Err(format!(
            "its origin lies {off:.3e} m off the plane of the previous frame's x axis and its \
             own axis"
        ));
    }
    Ok(Mdh { a, alpha, theta, d })
}
