//! `extract-dh --refine`: the sweep tables and the options of the refinement of a leg.

use super::Args;
use anyhow::Result;
use tarantula::cli::usage;
use tarantula::identify::{self, Axis, assemble};
use tarantula::model::Leg;

/// Reads the sweep tables of --refine, the rows fit-joint rejected (from the axis files) and
/// the tool samples, and refines the geometric leg on them; prints the outliers and the
/// failed checks.
pub(super) fn refine_leg(
    args: &Args,
    axes: &[Axis],
    leg: &Leg,
    home: &[f64],
    options: &identify::RefineOptions,
) -> Result<identify::Refinement> {
    if args.refine.len() != axes.len() {
        return Err(usage(format!(
            "--refine takes one sweep table per axis file: {} for {} axes",
            args.refine.len(),
            axes.len()
        )));
    }
    let inputs = assemble::read_sweep_inputs(&args.refine, &args.inputs)?;
    let tool = match &args.tool {
        Some(path) => assemble::read_point_table(path)?,
        None => Default::default(),
    };
    let r = identify::refine_sweeps(leg, axes, home, &inputs, &tool, options)?;
    if let Some(line) = r.outlier_summary() {
        eprintln!("tarantula: {line}");
    }
    for w in r.warnings() {
        eprintln!("tarantula: warning: {w}");
    }
    Ok(r)
}

/// The refinement's options from --keep-outliers and the stated noise levels (which apply
/// with --refine only).
pub(super) fn refine_options(args: &Args) -> Result<identify::RefineOptions> {
    if args.refine.is_empty()
        && (args.keep_outliers
            || args.noise_sigma_m.is_some()
            || args.orientation_noise_sigma_deg.is_some())
    {
        return Err(usage(
            "--keep-outliers, --noise-sigma-m and --orientation-noise-sigma-deg apply with --refine",
        ));
    }
    let positive = |v: Option<f64>, flag: &str| match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(usage(format!(
            "--{flag} must be a positive number, found {x}"
        ))),
        _ => Ok(v),
    };
    Ok(identify::RefineOptions {
        reject: !args.keep_outliers,
        noise_m: positive(args.noise_sigma_m, "noise-sigma-m")?,
        rotation_noise_rad: positive(
            args.orientation_noise_sigma_deg,
            "orientation-noise-sigma-deg",
        )?
        .map(f64::to_radians),
    })
}
