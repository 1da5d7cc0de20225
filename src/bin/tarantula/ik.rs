//! `tarantula ik`: pose table -> joint table, streaming (the inverse of `fk`).

use anyhow::Result;
use clap::{Parser, ValueEnum};
use tarantula::cli::{FrameArg, ModelArg, select_legs, usage};
use tarantula::fk::Frame;
use tarantula::ik::stream::IkTable;
use tarantula::ik::{LegSolver, Method};
use tarantula::io::{TableReader, TableWriter};
use tarantula::joint_table::assignment;
use tarantula::units;

/// Inverse kinematics of the selected legs for every row of a pose table.
///
/// Input: per leg the wheel-contact position `<leg>.x_m,<leg>.y_m,<leg>.z_m` (any length
/// unit), optionally a heading `<leg>.heading_deg` (the wheel's rolling direction in the
/// trunk's x-y plane) or an orientation `<leg>.qw,..,<leg>.qz` (what `fk` writes); an optional
/// `t_s` or `frame` column is passed through. Output: per leg its joint columns, which `fk`
/// reads back, then `<leg>.status` (`ok`; `branch`, reached on another branch than the previous
/// row's, which no longer reaches it; `limit`, `unreachable`), `<leg>.error_m` (the distance
/// left) and, with a heading or orientation, `<leg>.error_deg`.
#[derive(Parser)]
pub struct Args {
    #[command(flatten)]
    model: ModelArg,
    /// Pose table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output joint table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Legs to solve, comma-separated (default: all).
    #[arg(long)]
    legs: Option<String>,
    /// Frame the positions and orientations are expressed in.
    #[arg(long, value_enum, default_value_t = FrameArg::Trunk)]
    frame: FrameArg,
    /// Pavement inclination psi (deg) in the legs' ground constraint (Eq. 5).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    psi_deg: f64,
    /// Joint values the first row starts from, e.g. `leg1.theta4_deg=90` (repeatable); each
    /// later row starts from the answer of the row before.
    #[arg(long, value_name = "JOINT_UNIT=VALUE")]
    seed: Vec<String>,
    /// `auto`: the closed form where a leg has one, else the numerical solver.
    #[arg(long, value_enum, default_value_t = SolverArg::Auto)]
    solver: SolverArg,
    /// Use the positions only, ignoring heading and orientation columns.
    #[arg(long)]
    position_only: bool,
    /// Every closed-form answer within the limits, one row each after a `solution` column
    /// (1, 2, ..., nearest the previous row's first; 0 for a row with none); one leg only.
    #[arg(long)]
    all_solutions: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum SolverArg {
    Auto,
    Closed,
    Numeric,
}

pub fn run(args: Args) -> Result<()> {
    let model = args.model.load()?;
    let legs = select_legs(&model, args.legs.as_deref())?;
    let method = match args.solver {
        SolverArg::Auto => Method::Auto,
        SolverArg::Closed => Method::ClosedForm,
        SolverArg::Numeric => Method::Numeric,
    };
    let psi = units::deg(args.psi_deg);
    let solvers = legs
        .iter()
        .map(|&l| LegSolver::new(&model, l, psi, method))
        .collect::<tarantula::Result<Vec<_>>>()?;
    if args.all_solutions && solvers.len() != 1 {
        return Err(usage("--all-solutions solves one leg: name it with --legs"));
    }
    let mut references: Vec<Vec<f64>> = solvers.iter().map(LegSolver::default_seed).collect();
    for s in &args.seed {
        let (j, v) = assignment(&model, "--seed", s).map_err(|e| usage(e.to_string()))?;
        let Some(k) = legs.iter().position(|&l| {
            (model.leg_offset(l)..model.leg_offset(l) + model.legs[l].joints.len()).contains(&j)
        }) else {
            return Err(usage(format!(
                "--seed {s}: that leg is not solved (see --legs)"
            )));
        };
        references[k][j - model.leg_offset(legs[k])] = v;
    }
    let mut table = TableReader::open(args.input.as_deref())?;
    let job = IkTable::bind(
        &table,
        &model,
        &legs,
        Frame::from(args.frame),
        args.position_only,
    )?;
    if args.all_solutions && !solvers[0].has_closed_form() {
        return Err(usage(format!(
            "--all-solutions lists the closed form's answers: leg '{}' has none",
            solvers[0].leg().name
        )));
    }
    let mut out = TableWriter::create(args.output.as_deref())?;
    if args.all_solutions {
        let solver = &solvers[0];
        job.list(&mut table, &mut out, solver, references.swap_remove(0))?;
        return Ok(out.finish()?);
    }
    let missed = job.solve(&mut table, &mut out, &solvers, &mut references)?;
    out.finish()?;
    if let Some(warning) = missed.warning() {
        eprintln!("tarantula: warning: {warning}");
    }
    Ok(())
}
