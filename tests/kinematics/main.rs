//! Kinematics: the model file and its forms (DH, URDF), forward kinematics against closed forms
//! and published vectors, inverse kinematics, stance planning and the wheels, through the
//! library and through their commands.

#[path = "../support/mod.rs"]
mod support;

mod fk;
mod fk_cli;
mod ik_arms;
mod ik_roundtrip;
mod ik_stance_cli;
mod model_forms;
mod published_vectors;
mod quintic_cli;
mod stance_optimum;
mod stance_plan;
mod urdf;
mod urdf_published;
mod wheels;
mod wheels_cli;
mod workspace_cli;
