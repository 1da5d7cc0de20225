//! `tarantula quintic`: quintic (3-4-5) joint trajectories, sampled at a rate.

use anyhow::Result;
use clap::Parser;
use tarantula::cli::{MaxRowsArg, positive};
use tarantula::io::{TableReader, TableWriter, progress};
use tarantula::trajectory::{from_joint_specs, from_via_table, plan};

/// Quintic joint trajectories (the paper's Eq. 17), exact for any duration.
///
/// Output: `t_s`, then per joint its position, velocity and acceleration in the unit it was
/// given in: `leg1.theta1_deg, leg1.theta1_deg_s, leg1.theta1_deg_s2` (or `_m`, `_m_s`, `_m_s2`).
/// `tarantula fk` reads the position columns and ignores the rate columns.
#[derive(Parser)]
#[command(group = clap::ArgGroup::new("source").required(true).args(["joint", "via"]))]
pub struct Args {
    /// A joint move `NAME_UNIT=Q0:QF[:V0:VF[:A0:AF]]` (rates per s and per s^2 in the same
    /// unit), or `NAME_UNIT=Q` to hold it; repeat for several joints. Units: m, mm, deg, rad.
    #[arg(long, short = 'j', value_name = "SPEC", requires = "duration_s")]
    joint: Vec<String>,
    /// Duration of the move (s), with --joint (no default: required with --joint).
    #[arg(long)]
    duration_s: Option<f64>,
    /// Via-point table: `t_s` (increasing) and one position column per joint, optionally
    /// velocity columns `<joint column>_s` and acceleration columns `<joint column>_s2` at the
    /// via points (accelerations 0 without).
    #[arg(long, conflicts_with = "joint")]
    via: Option<String>,
    /// Velocity at interior via points without a velocity column: `zero` (stop at each),
    /// `heuristic` (mean of adjacent slopes, zero where the motion reverses; may overshoot,
    /// with a warning) or `monotone` (shape-preserving: no segment leaves its end values).
    #[arg(long, visible_alias = "via-velocities", value_enum, default_value_t = ViaVelocity::Heuristic)]
    via_velocity: ViaVelocity,
    /// Sampling rate (Hz); the end of the trajectory is always sampled.
    #[arg(long, default_value_t = 100.0)]
    rate_hz: f64,
    /// Output table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    #[command(flatten)]
    max_rows: MaxRowsArg,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum ViaVelocity {
    Zero,
    Heuristic,
    Monotone,
}

pub fn run(args: Args) -> Result<()> {
    positive("--rate-hz", args.rate_hz)?;
    let plan = match &args.via {
        Some(path) => {
            let mode = match args.via_velocity {
                ViaVelocity::Zero => plan::ViaVelocity::Zero,
                ViaVelocity::Heuristic => plan::ViaVelocity::Heuristic,
                ViaVelocity::Monotone => plan::ViaVelocity::Monotone,
            };
            let (plan, overshoots) = from_via_table(TableReader::open(Some(path))?, mode)?;
            if !args.quiet {
                for o in overshoots {
                    eprintln!("tarantula: warning: {o}");
                }
            }
            plan
        }
        None => {
            let duration = positive("--duration-s", args.duration_s.unwrap_or(f64::NAN))?;
            from_joint_specs(&args.joint, duration)?
        }
    };
    let rows = plan.row_count(args.rate_hz);
    args.max_rows.check(rows, "quintic")?;
    let mut out = TableWriter::create(args.output.as_deref())?;
    let bar = progress(rows, args.quiet, "quintic");
    plan.write(args.rate_hz, &mut out, |n| bar.set_position(n))?;
    bar.finish_and_clear();
    out.finish()?;
    Ok(())
}
