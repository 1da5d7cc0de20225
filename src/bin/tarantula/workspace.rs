//! `tarantula workspace`: sample the joint space, write the reached contact points and a summary.

use anyhow::Result;
use rayon::prelude::*;
use tarantula::cli::{
    ConstraintArgs, MaxRowsArg, ModelArg, load_legs, non_negative, parse_drain, usage,
};
use tarantula::io::{Outputs, RowBuffer, TableWriter, json_output, progress};
use tarantula::joint_table::{assignment, joint_default_unit, joint_header, outside_limits};
use tarantula::model::Model;
use tarantula::units;
use tarantula::workspace::report::summary_json;
use tarantula::workspace::{DrainCheck, Plan, Sampling, Summary, sweep};

/// Sample joint values within the limits (grid or seeded random) and write the wheel-contact
/// point cloud: one row per sample and leg, `leg,x_m,y_m,z_m` then that leg's joint values.
#[derive(clap::Parser)]
pub struct Args {
    #[command(flatten)]
    model: ModelArg,
    /// Legs to sample, comma-separated (default: all).
    #[arg(long)]
    legs: Option<String>,
    /// Grid sampling: values per sampled joint, limits included (no default: give this or
    /// --samples).
    #[arg(long, conflicts_with = "samples")]
    steps: Option<u64>,
    /// Random sampling: number of samples (no default: give this or --steps).
    #[arg(long)]
    samples: Option<u64>,
    /// Seed of the random sampling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Hold a joint at a value instead of sampling it, e.g. `leg1.theta4_deg=0` (repeatable).
    #[arg(long, value_name = "JOINT_UNIT=VALUE")]
    fix: Vec<String>,
    #[command(flatten)]
    constraints: ConstraintArgs,
    /// Drain cross-section `W,w,h` in m (walls, channel, depth): the summary says how many
    /// samples stand on it (default: no drain).
    #[arg(long, value_name = "W,w,h")]
    drain_m: Option<String>,
    /// With --drain-m: the largest distance (m) of a wheel contact from its pavement line for
    /// a sample to stand on the drain.
    #[arg(long, default_value_t = 0.001, requires = "drain_m")]
    drain_tolerance_m: f64,
    /// Output point table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Also write the summary JSON (extents, trunk heights, wheel track, drain fit).
    #[arg(long)]
    summary: Option<String>,
    /// Write no point table, only the summary.
    #[arg(long, requires = "summary")]
    summary_only: bool,
    #[command(flatten)]
    max_rows: MaxRowsArg,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Samples per parallel chunk.
const CHUNK: u64 = 1 << 14;

pub fn run(args: Args) -> Result<()> {
    let (model, legs) = load_legs(&args.model, args.legs.as_deref())?;
    let constrained = args.constraints.checked(false)?;
    let sampling = match (args.steps, args.samples) {
        (Some(steps), None) => Sampling::Grid { steps },
        (None, Some(samples)) => Sampling::Random {
            samples,
            seed: args.seed,
        },
        _ => return Err(usage("give --steps N (grid) or --samples N (random)")),
    };
    let fixed = args
        .fix
        .iter()
        .map(|f| parse_fix(&model, f, constrained))
        .collect::<Result<Vec<_>>>()?;
    let drain = match args.drain_m.as_deref() {
        Some(d) => Some(DrainCheck {
            drain: parse_drain(d)?,
            tolerance: non_negative("--drain-tolerance-m", args.drain_tolerance_m)?,
        }),
        None => None,
    };
    let plan = Plan::new(
        &model,
        legs,
        fixed,
        constrained,
        units::deg(args.constraints.psi_deg),
        sampling,
    )?;
    let total = plan.count().filter(|&n| n <= 1_000_000_000).ok_or_else(|| {
        usage(format!(
            "a grid of {} steps over {} joints exceeds 1e9 samples: lower --steps, --fix joints or use --samples",
            args.steps.unwrap_or(0),
            plan.sampled.len()
        ))
    })?;

    let mut out = if args.summary_only {
        None
    } else {
        args.max_rows
            .check(total.saturating_mul(plan.legs.len() as u64), "workspace")?;
        Some(TableWriter::create(args.output.as_deref())?)
    };
    if let Some(out) = out.as_mut() {
        let widest = plan
            .legs
            .iter()
            .map(|&l| model.legs[l].joints.len())
            .max()
            .unwrap_or(0);
        let leg = plan
            .legs
            .iter()
            .map(|&l| &model.legs[l])
            .find(|l| l.joints.len() == widest);
        let mut header = vec!["leg".to_string(), "x_m".into(), "y_m".into(), "z_m".into()];
        if let Some(leg) = leg {
            let o = model.leg_offset(model.leg_index(&leg.name).unwrap_or(0));
            header.extend((0..leg.joints.len()).map(|i| {
                let h = joint_header(&model, o + i);
                h.split_once('.').map_or(h.clone(), |(_, j)| j.to_string())
            }));
        }
        out.header(&header)?;
    }

    let bar = progress(total, args.quiet, "workspace");
    let chunks = total.div_ceil(CHUNK);
    let batch = 4 * rayon::current_num_threads() as u64;
    let mut summary = Summary::default();
    let write_points = out.is_some();
    // per joint, what a value in SI is divided by to be written in its default unit
    let to_si: Vec<f64> = (0..model.joint_count())
        .map(|j| joint_default_unit(&model, j).to_si)
        .collect();
    for first in (0..chunks).step_by(batch as usize) {
        let results: Vec<(RowBuffer, Summary)> = (first..(first + batch).min(chunks))
            .into_par_iter()
            .map(|c| {
                let start = c * CHUNK;
                let n = CHUNK.min(total - start);
                let mut rows = RowBuffer::new();
                let s = sweep(&model, &plan, drain.as_ref(), start, n, |l, p, q| {
                    if write_points {
                        rows.text(&model.legs[l].name);
                        rows.number(p.x);
                        rows.number(p.y);
                        rows.number(p.z);
                        let o = model.leg_offset(l);
                        for (&v, &s) in q.iter().zip(&to_si[o..]) {
                            rows.number(v / s);
                        }
                        rows.end_row();
                    }
                });
                (rows, s)
            })
            .collect();
        for (rows, s) in &results {
            if let Some(out) = out.as_mut() {
                out.rows(rows)?;
            }
            summary.merge(s);
            bar.inc(s.samples);
        }
    }
    bar.finish_and_clear();
    if summary.rejected > 0 && !args.quiet {
        eprintln!(
            "tarantula: {} of {} draws left out: a joint set by the constraints fell outside its limits",
            summary.rejected,
            summary.rejected + summary.samples
        );
    }
    // the points and the summary together, or neither
    let mut outputs = Outputs::new();
    if let Some(out) = out {
        outputs.add(out.close()?);
    }
    if let Some(path) = &args.summary {
        outputs.add(json_output(
            Some(path),
            &summary_json(
                &model,
                &plan,
                &summary,
                drain.as_ref(),
                args.constraints.psi_deg,
            ),
        )?);
    }
    outputs.commit()?;
    Ok(())
}

/// A `--fix` joint assignment: a malformed one, or one on a joint the constraints set, is a
/// usage error; a value outside the joint's limits is refused as in `fk`.
fn parse_fix(model: &Model, spec: &str, constrained: bool) -> Result<(usize, f64)> {
    let (j, v) = assignment(model, "--fix", spec).map_err(|e| usage(e.to_string()))?;
    if constrained && model.is_dependent(j) {
        return Err(usage(format!(
            "--fix {spec}: this joint is set by a constraint of the model: fix an independent joint, or run without --constrained"
        )));
    }
    if !model.joint(j).within_limits(v) {
        anyhow::bail!("--fix {spec}: {}", outside_limits(model, j, v));
    }
    Ok((j, v))
}
