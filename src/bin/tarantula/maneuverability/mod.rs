//! `tarantula maneuverability`: the wheeled base of a leg configuration — constraint ranks and
//! ICR (`analyze`, `sweep`), body twist <-> wheel commands (`ik`, `fk`), dead reckoning
//! (`odometry`).

use anyhow::Result;
use clap::{Parser, Subcommand};
use tarantula::cli::{ConstraintArgs, ModelArg, numbers_exactly, usage};
use tarantula::io::{TableReader, TableWriter, write_json};
use tarantula::units::deg;
use tarantula::wheels::table::{self as tables, Steer, Steering};
use tarantula::wheels::{Pose, constraints, report};

mod config;
use config::{ConfigArgs, Setup, per_wheel};

/// Wheel kinematics of the four-wheel-steer base of a leg configuration.
#[derive(Parser)]
pub struct Args {
    #[command(subcommand)]
    command: Sub,
}

#[derive(Subcommand)]
enum Sub {
    /// Contact points, constraint matrices, ranks, ICR and verdict for one steering (JSON).
    Analyze(AnalyzeArgs),
    /// Twist table (t_s, vx_m_s, vy_m_s, omega_deg_s) -> wheel-command table, streaming.
    Ik(IkArgs),
    /// Wheel-command table -> least-squares twist table with the slip residual, streaming.
    Fk(FkArgs),
    /// Twist or wheel-command table -> pose table (t_s, x_m, y_m, heading_deg), streaming.
    Odometry(OdometryArgs),
    /// Joint table -> per row: wheel polar positions, steering angles, ranks and ICR.
    Sweep(SweepArgs),
}

#[derive(clap::Args)]
struct AnalyzeArgs {
    #[command(flatten)]
    config: ConfigArgs,
    /// Wheel headings (deg, base frame, counter-clockwise from x): one for all wheels or one
    /// each (default: the steering of the configuration, as --steer-deg).
    #[arg(long, allow_negative_numbers = true, group = "steer")]
    heading_deg: Option<String>,
    /// Steering angles beta (deg, Siegwart's convention): one for all wheels or one each
    /// (default: the steering of the configuration, as --steer-deg).
    #[arg(long, allow_negative_numbers = true, group = "steer")]
    beta_deg: Option<String>,
    /// Steering joint values (deg): one for all wheels or one each (default: the configuration's).
    #[arg(long, allow_negative_numbers = true, group = "steer")]
    steer_deg: Option<String>,
    /// Coordinated steering about this ICR `x,y` (m, base frame; default: the steering of the
    /// configuration, as --steer-deg).
    #[arg(long, allow_negative_numbers = true, group = "steer")]
    icr_m: Option<String>,
    /// Rank tolerance, relative to the largest singular value.
    #[arg(long, default_value_t = 1e-9)]
    rank_tol: f64,
    /// Output report (JSON); stdout by default.
    #[arg(long, short)]
    output: Option<String>,
}

#[derive(clap::Args)]
struct IkArgs {
    #[command(flatten)]
    config: ConfigArgs,
    /// Twist table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output wheel-command table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Centre of rotation `x,y` (m, base frame) the twist turns about (default: 0,0).
    #[arg(long, allow_negative_numbers = true)]
    centre_m: Option<String>,
    /// Desaturate: scale all wheel speeds so that none exceeds this (m/s; default: no limit).
    #[arg(long)]
    max_speed_m_s: Option<f64>,
}

#[derive(clap::Args)]
struct FkArgs {
    #[command(flatten)]
    config: ConfigArgs,
    /// Wheel-command table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output twist table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
}

#[derive(clap::Args)]
struct OdometryArgs {
    #[command(flatten)]
    config: ConfigArgs,
    /// Twist or wheel-command table with `t_s` (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output pose table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Start pose `x_m,y_m,heading_deg` in the inertial frame.
    #[arg(long, allow_negative_numbers = true, default_value = "0,0,0")]
    start: String,
}

#[derive(clap::Args)]
struct SweepArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Joint table (CSV), every independent joint (steering included) as a column.
    input: Option<String>,
    /// Output table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    #[command(flatten)]
    constraints: ConstraintArgs,
    /// Rank tolerance, relative to the largest singular value.
    #[arg(long, default_value_t = 1e-9)]
    rank_tol: f64,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        Sub::Analyze(a) => analyze(a),
        Sub::Ik(a) => ik(a),
        Sub::Fk(a) => fk(a),
        Sub::Odometry(a) => odometry(a),
        Sub::Sweep(a) => sweep(a),
    }
}

fn check_rank_tol(rank_tol: f64) -> Result<()> {
    if rank_tol > 0.0 && rank_tol < 1.0 {
        Ok(())
    } else {
        Err(usage("--rank-tol must be between 0 and 1"))
    }
}

fn analyze(a: AnalyzeArgs) -> Result<()> {
    check_rank_tol(a.rank_tol)?;
    let s = Setup::load(&a.config)?;
    let n = s.base.len();
    let current = tables::steer_joints(&s.model, &s.q);
    let per_wheel_deg = |t: &str, flag: &str| -> Result<Vec<f64>> {
        Ok(per_wheel(t, n, flag)?.into_iter().map(deg).collect())
    };
    let steering = if let Some(t) = &a.heading_deg {
        Steering::Headings(per_wheel_deg(t, "--heading-deg")?)
    } else if let Some(t) = &a.beta_deg {
        Steering::Betas(per_wheel_deg(t, "--beta-deg")?)
    } else if let Some(t) = &a.icr_m {
        Steering::Icr(numbers_exactly::<2>(t, "--icr-m", "x,y")?)
    } else {
        match &a.steer_deg {
            Some(t) => Steering::Joints(per_wheel_deg(t, "--steer-deg")?),
            None => Steering::Joints(current.clone()),
        }
    };
    let headings = tables::headings(&s.base, &steering, &current);
    let beta = constraints::betas_from_headings(&s.base, &headings);
    let analysis = constraints::analyze(&s.base, &beta, a.rank_tol);
    let joints = tables::joints_for_headings(&s.base, &headings, &current);
    let doc = report::report(&s.model, &s.q, s.psi, &s.base, &joints, &analysis);
    write_json(a.output.as_deref(), &doc)?;
    Ok(())
}

fn ik(a: IkArgs) -> Result<()> {
    let s = Setup::load(&a.config)?;
    let centre = match &a.centre_m {
        Some(t) => numbers_exactly::<2>(t, "--centre-m", "x,y")?,
        None => [0.0, 0.0],
    };
    if let Some(m) = a.max_speed_m_s {
        if !(m > 0.0 && m.is_finite()) {
            return Err(usage("--max-speed-m-s must be a positive number"));
        }
    }
    let mut table = TableReader::open(a.input.as_deref())?;
    table.show_progress(a.config.quiet, "maneuverability ik");
    let mut out = TableWriter::create(a.output.as_deref())?;
    let steer = Steer {
        centre,
        max_speed: a.max_speed_m_s,
    };
    tables::commands(&mut table, &mut out, &s.model, &s.q, &s.base, &steer)?;
    out.finish()?;
    Ok(())
}

fn fk(a: FkArgs) -> Result<()> {
    let s = Setup::load(&a.config)?;
    let mut table = TableReader::open(a.input.as_deref())?;
    table.show_progress(a.config.quiet, "maneuverability fk");
    let mut out = TableWriter::create(a.output.as_deref())?;
    tables::twists(&mut table, &mut out, &s.model, &s.base)?;
    out.finish()?;
    Ok(())
}

fn odometry(a: OdometryArgs) -> Result<()> {
    let s = Setup::load(&a.config)?;
    let [x, y, heading] = numbers_exactly::<3>(&a.start, "--start", "x_m,y_m,heading_deg")?;
    let start = Pose {
        x,
        y,
        heading: tarantula::units::wrap_pi(deg(heading)),
    };
    let mut table = TableReader::open(a.input.as_deref())?;
    table.show_progress(a.config.quiet, "odometry");
    let mut out = TableWriter::create(a.output.as_deref())?;
    tables::odometry(&mut table, &mut out, &s.model, &s.base, start)?;
    out.finish()?;
    Ok(())
}

fn sweep(a: SweepArgs) -> Result<()> {
    check_rank_tol(a.rank_tol)?;
    let constrained = a.constraints.planar(true)?;
    let model = a.model.load()?;
    let mut table = TableReader::open(a.input.as_deref())?;
    table.show_progress(a.quiet, "sweep");
    let mut out = TableWriter::create(a.output.as_deref())?;
    let (file, psi) = (&a.model.model, deg(a.constraints.psi_deg));
    tables::sweep(
        &mut table,
        &mut out,
        &model,
        file,
        constrained,
        psi,
        a.rank_tol,
    )?;
    out.finish()?;
    Ok(())
}
