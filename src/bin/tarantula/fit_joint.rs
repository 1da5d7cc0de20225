//! `tarantula fit-joint`: point table of a one-joint sweep -> joint axis JSON.

use anyhow::Result;
use clap::{Parser, ValueEnum};
use tarantula::cli::StatedNoiseArgs;
use tarantula::error::{Error, Location};
use tarantula::fit::verdict;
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
/// Outliers (rows whose position or orientation disagrees with the fit) are rejected unless
/// --no-robust. The fit checks itself: its residuals against the noise stated with --sigma-m
/// and --sigma-deg (chi-square), its largest residual against its own noise, the share of rows
/// rejected; each failed check is a warning on stderr, and `checks` in the document.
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
    /// Reject outliers (least median of squares, then a chi-square cut at level 0.002) and list
    /// them: the default.
    #[arg(long, overrides_with = "no_robust")]
    robust: bool,
    /// Fit every row, outliers included (a row beyond the fit's noise is then a warning).
    #[arg(long)]
    no_robust: bool,
    #[command(flatten)]
    noise: StatedNoiseArgs,
    /// Refuse (exit 1, no output) a fit that fails a check, instead of warning.
    #[arg(long)]
    strict: bool,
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
    let stated = args.noise.stated()?;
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
        robust: !args.no_robust,
    };
    let name = tarantula::io::display_name(args.input.as_deref(), "<stdin>");
    let fail = |e: String| Error::input(Location::file(&name), e);
    let fit = fit::fit_sweep(&sweep, options).map_err(|e| fail(e.to_string()))?;
    let checks = verdict::check(&fit, stated, &sweep.lines);
    if args.strict && !checks.ok() {
        return Err(fail(checks.warnings.join("; ")).into());
    }
    for w in &checks.warnings {
        eprintln!("tarantula: warning: {name}: {w}");
    }
    if !fit.rejected.is_empty() && !args.quiet {
        eprintln!(
            "tarantula: rejected {} of {} points as outliers",
            fit.rejected.len(),
            fit.n_points
        );
    }
    if sweep.lost > 0 && !args.quiet {
        eprintln!(
            "tarantula: skipped {} rows whose status is 'lost'",
            sweep.lost
        );
    }
    write_json(
        args.output.as_deref(),
        &fit::sweep_document(&sweep, &fit, &name, &checks),
    )?;
    Ok(())
}
