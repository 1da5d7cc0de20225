//! `tarantula fit-joint`: point table of a one-joint sweep -> joint axis JSON.

use anyhow::Result;
use clap::{Parser, ValueEnum};
use tarantula::error::{Error, Location};
use tarantula::fit::{self, FitOptions, KindChoice};
use tarantula::io::{progress, write_json};

/// Fit the axis of one joint to the points a marker traced while only that joint moved.
///
/// Input: CSV with `x_<unit>,y_<unit>,z_<unit>` (m, mm, cm), optionally `t_s` and a joint value
/// column (`q_deg`, `q_m`, ... or the one named by --joint-column) that orders the points for
/// the axis sign, and optionally the orientation `qw,qx,qy,qz` or a rotation matrix
/// `r11,r12,...,r33` (a `track poses` table as it is: rows whose `status` is `lost` are
/// skipped), fitted with the positions unless --points-only. Rows that repeat an earlier row in
/// every column are refused unless --allow-duplicates.
/// Output: a `tarantula-joint-axis/1` JSON document.
#[derive(Parser)]
pub struct Args {
    /// Point table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output JSON; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Joint kind: a circle (revolute), a line (prismatic), or auto: from the joint column's
    /// unit when there is one, else a circle-against-line F-test (level 1e-3).
    #[arg(long, value_enum, default_value_t = Kind::Auto)]
    kind: Kind,
    /// Reject outliers (least median of squares, then a 3.5-sigma cut) and list them.
    #[arg(long)]
    robust: bool,
    /// Base name of the joint value column (any angle or length unit), which must then exist;
    /// by default `q_<unit>` if present, else `t_s`.
    #[arg(long)]
    joint_column: Option<String>,
    /// Ignore the table's orientations (`qw,qx,qy,qz` or `r11..r33`) and fit the positions alone.
    #[arg(long)]
    points_only: bool,
    /// Fit a table in which rows repeat earlier rows in every column (by default an error
    /// naming the first such row: the same log given twice shrinks the sigmas by sqrt 2).
    #[arg(long)]
    allow_duplicates: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum Kind {
    Auto,
    Revolute,
    Prismatic,
}

pub fn run(args: Args) -> Result<()> {
    let bar = progress(0, args.quiet, "reading points");
    let mut sweep = fit::SweepTable::read(
        args.input.as_deref(),
        args.joint_column.as_deref(),
        &bar,
        args.allow_duplicates,
    )?;
    if args.points_only {
        sweep.rotations = None;
    }
    bar.finish_and_clear();
    let options = FitOptions {
        kind: match args.kind {
            Kind::Auto => KindChoice::Auto,
            Kind::Revolute => KindChoice::Revolute,
            Kind::Prismatic => KindChoice::Prismatic,
        },
        robust: args.robust,
    };
    let name = tarantula::io::display_name(args.input.as_deref(), "<stdin>");
    let fit = fit::fit_sweep(&sweep, options)
        .map_err(|e| Error::input(Location::file(&name), e.to_string()))?;
    let sign_from = match &sweep.values_header {
        Some(h) if fit.sign_from == "joint values" => format!("{} column '{h}'", fit.sign_from),
        Some(h) => format!("{} (column '{h}')", fit.sign_from),
        None => fit.sign_from.to_string(),
    };
    let rejected: Vec<u64> = fit.rejected.iter().map(|&i| sweep.lines[i]).collect();
    if !rejected.is_empty() && !args.quiet {
        eprintln!(
            "tarantula: rejected {} of {} points as outliers",
            rejected.len(),
            fit.n_points
        );
    }
    if sweep.lost > 0 && !args.quiet {
        eprintln!(
            "tarantula: skipped {} rows whose status is 'lost'",
            sweep.lost
        );
    }
    let mut doc = fit.to_json(&name, &sign_from, &rejected);
    doc["lost_rows"] = sweep.lost.into();
    write_json(args.output.as_deref(), &doc)?;
    Ok(())
}
