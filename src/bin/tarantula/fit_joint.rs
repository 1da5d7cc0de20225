//! `tarantula fit-joint`: point table of a one-joint sweep -> joint axis JSON.

use anyhow::Result;
use clap::{Parser, ValueEnum};
use nalgebra::Vector3;
use tarantula::error::{Error, Location};
use tarantula::fit::{self, FitOptions, KindChoice};
use tarantula::io::{Column, TableReader, progress, write_json};
use tarantula::units::{self, Quantity};

/// Fit the axis of one joint to the points a marker traced while only that joint moved.
///
/// Input: CSV with `x_<unit>,y_<unit>,z_<unit>` (m, mm, cm), optionally `t_s` and a joint value
/// column (`q_deg`, `q_m`, ... or the one named by --joint-column) that orders the points for
/// the axis sign. Output: a `tarantula-joint-axis/1` JSON document.
#[derive(Parser)]
pub struct Args {
    /// Point table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output JSON; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Joint kind: a circle (revolute), a line (prismatic), or decided from the singular values.
    #[arg(long, value_enum, default_value_t = Kind::Auto)]
    kind: Kind,
    /// Reject outliers (least median of squares, then a 3.5-sigma cut) and list them.
    #[arg(long)]
    robust: bool,
    /// Base name of the joint value column (any angle or length unit); default `q`.
    #[arg(long, default_value = "q")]
    joint_column: String,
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
    let mut table = TableReader::open(args.input.as_deref())?;
    let x = table.require_quantity("x", Quantity::Length)?;
    let y = table.require_quantity("y", Quantity::Length)?;
    let z = table.require_quantity("z", Quantity::Length)?;
    let joint = joint_column(&table, &args.joint_column)?;
    let time = table.quantity("t", Quantity::Time)?;
    let key = joint.as_ref().or(time.as_ref()).cloned();
    let bar = progress(0, args.quiet, "reading points");
    let mut points = Vec::new();
    let mut values = Vec::new();
    let mut lines = Vec::new();
    while table.next_record()? {
        points.push(Vector3::new(
            table.value(&x)?,
            table.value(&y)?,
            table.value(&z)?,
        ));
        if let Some(k) = &key {
            values.push(table.value(k)?);
        }
        lines.push(table.line());
        if points.len() % 65536 == 0 {
            bar.set_position(points.len() as u64);
        }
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
    let name = table.name().to_string();
    let fit = fit::fit_axis(&points, key.as_ref().map(|_| values.as_slice()), options)
        .map_err(|e| Error::input(Location::file(&name), e.to_string()))?;
    let sign_from = match &key {
        Some(c) => format!("{} column '{}'", fit.sign_from, c.header),
        None => fit.sign_from.to_string(),
    };
    let rejected: Vec<u64> = fit.rejected.iter().map(|&i| lines[i]).collect();
    if !rejected.is_empty() && !args.quiet {
        eprintln!(
            "tarantula: rejected {} of {} points as outliers",
            rejected.len(),
            fit.n_points
        );
    }
    let doc = fit.to_json(&name, &sign_from, &rejected);
    write_json(args.output.as_deref(), &doc)?;
    Ok(())
}

/// The joint value column `<base>_<unit>` in an angle or a length unit, if present.
fn joint_column(table: &TableReader, base: &str) -> Result<Option<Column>> {
    let quantity = table.headers().iter().find_map(|h| {
        units::split(h)
            .filter(|(b, u)| *b == base && matches!(u.quantity, Quantity::Angle | Quantity::Length))
            .map(|(_, u)| u.quantity)
    });
    match quantity {
        Some(q) => Ok(table.quantity(base, q)?),
        None => Ok(None),
    }
}
