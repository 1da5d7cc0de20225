//! A leg: trunk -> frame 0 (`base`), the chain of joints, last frame -> tool point (`tool`).

use crate::dh::{Affine, Joint};
use nalgebra::Isometry3;

/// One leg: trunk -> DH frame 0 (`base`), the DH joints, last DH frame -> tool point (`tool`).
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// Leg name, unique in the model (e.g. `leg1`).
    pub name: String,
    /// The DH chain from the trunk outward.
    pub joints: Vec<Joint>,
    base: Isometry3<f64>,
    tool: Isometry3<f64>,
    /// `base` and `tool` as matrices, the form forward kinematics composes.
    base_affine: Affine,
    tool_affine: Affine,
}

impl Leg {
    /// A leg from its name, base and tool transforms and DH chain.
    pub fn new(
        name: impl Into<String>,
        base: Isometry3<f64>,
        tool: Isometry3<f64>,
        joints: Vec<Joint>,
    ) -> Self {
        Leg {
            name: name.into(),
            joints,
            base,
            tool,
            base_affine: Affine::from_isometry(&base),
            tool_affine: Affine::from_isometry(&tool),
        }
    }

    /// Pose of the leg's DH frame 0 in the trunk frame.
    pub fn base(&self) -> &Isometry3<f64> {
        &self.base
    }

    /// Pose of the tool point (wheel contact) in the last DH frame.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }

    /// Replaces the base transform (e.g. to express the leg in another trunk frame).
    pub fn set_base(&mut self, base: Isometry3<f64>) {
        self.base = base;
        self.base_affine = Affine::from_isometry(&base);
    }

    /// [`Leg::base`] as a matrix.
    pub fn base_affine(&self) -> &Affine {
        &self.base_affine
    }

    /// [`Leg::tool`] as a matrix.
    pub fn tool_affine(&self) -> &Affine {
        &self.tool_affine
    }
}
