//! Identification: axis fits from sweeps of points and poses, the joint kind, outliers, the DH
//! extraction and the whole-leg refinement, scored against simulated ground truth, through the
//! library and through `synth`, `fit-joint` and `extract-dh`.

#[path = "../support/mod.rs"]
mod support;

mod accuracy;
mod checks;
mod cli;
mod kind;
mod model_stats;
mod parallel;
mod pose_sense;
mod poses;
mod refine;
mod refine_outliers;
mod robust;
mod roundtrip;
mod truth;
mod verdict;
