//! `tarantula track path`: pose table -> straight segments, turn angles, Table 3 evaluation.
//! Both programs run it: `tarantula` itself (it needs no OpenCV), and `tarantula-track`, whose
//! command tree holds it with the other `track` subcommands.

use super::usage;
use crate::io::{self, TableReader, TableWriter};
use crate::path::{self, Reference, Split};
use crate::units::deg;
use anyhow::Result;
use clap::{Parser, Subcommand};

/// Split a tracked path into straight segments and measure it.
///
/// Input: a pose table (`t_s` or `frame`, `x_m`, `y_m`, optional `z_m`, optional
/// `qw,qx,qy,qz`, optional `status`: rows whose status is not `ok` are skipped), such as
/// `track poses` writes, or an odometry table (`t_s,x_m,y_m`). Output: a JSON report
/// (`tarantula-path-report/1`) with per-segment length, straightness and the angles between
/// segments, and with a reference, the measured-vs-reference errors.
#[derive(Parser)]
pub struct Args {
    /// Pose table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// JSON report; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Also write one row per segment (CSV): segment, start_t_s, end_t_s, points,
    /// start_{x,y,z}_m, end_{x,y,z}_m, dir_{x,y,z}, length_m, cumulative_m, rms_m, max_m.
    #[arg(long)]
    segments: Option<String>,
    /// Also write one row per sample (CSV): t_s, x_m, y_m, z_m, segment, along_m, offset_m.
    #[arg(long)]
    samples: Option<String>,
    /// Automatic split: largest distance (m) of a sample from its segment's line.
    #[arg(long, default_value_t = 0.02)]
    tolerance_m: f64,
    /// Automatic split: shortest segment (m) kept; shorter pieces are left unassigned.
    #[arg(long, default_value_t = 0.05)]
    min_length_m: f64,
    /// Split at these times (s, comma-separated) instead of automatically (default: the
    /// automatic split).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    split_at_s: Vec<f64>,
    /// Reference segment lengths (m, comma-separated), one per segment (default: none, no
    /// errors reported).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    reference_m: Vec<f64>,
    /// Reference angles (deg, comma-separated) between successive segments; one more
    /// compares the last-to-first angle too (Table 3's angle(EF, AB); default: none).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    reference_angles_deg: Vec<f64>,
    /// Reference document (`tarantula-path-reference/1`: lengths_m, angles_deg) instead
    /// (default: none).
    #[arg(long, conflicts_with_all = ["reference_m", "reference_angles_deg"])]
    reference: Option<String>,
    /// No summary line on stderr.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: Args) -> Result<()> {
    let split = if args.split_at_s.is_empty() {
        Split::Auto {
            tolerance: args.tolerance_m,
            min_length: args.min_length_m,
        }
    } else {
        Split::At(args.split_at_s.clone())
    };
    if !(args.tolerance_m > 0.0 && args.min_length_m >= 0.0) {
        return Err(usage(
            "--tolerance-m must be positive and --min-length-m not negative",
        ));
    }
    let reference = match &args.reference {
        Some(file) => {
            let text =
                std::fs::read_to_string(file).map_err(|e| crate::Error::io(file.clone(), e))?;
            Some(Reference::parse(file, &text)?)
        }
        None if args.reference_m.is_empty() && args.reference_angles_deg.is_empty() => None,
        None => Some(Reference {
            lengths: args.reference_m.clone(),
            angles: args.reference_angles_deg.iter().map(|a| deg(*a)).collect(),
        }),
    };
    let table = path::read_table(TableReader::open(args.input.as_deref())?)?;
    let analysis = path::analyse(&table, &split)?;
    let evaluation = reference
        .as_ref()
        .map(|r| path::evaluate(&analysis, r))
        .transpose()?;
    let mut outputs = Vec::new();
    if let Some(file) = &args.segments {
        let mut out = TableWriter::create(Some(file))?;
        path::write_segments(&mut out, &table, &analysis)?;
        outputs.push(out);
    }
    if let Some(file) = &args.samples {
        let mut out = TableWriter::create(Some(file))?;
        path::write_samples(&mut out, &table, &analysis)?;
        outputs.push(out);
    }
    for out in outputs {
        out.finish()?;
    }
    let report = path::report(&table, &analysis, evaluation.as_ref());
    io::write_json(args.output.as_deref(), &report)?;
    if !args.quiet {
        eprintln!(
            "tarantula: {}",
            path::summary(&analysis, evaluation.as_ref())
        );
    }
    Ok(())
}

/// `tarantula track` with `path` alone: the command line of `tarantula track path` when
/// `tarantula` runs it itself, named and parsed as `tarantula-track` parses it.
#[derive(Parser)]
#[command(name = "tarantula track", bin_name = "tarantula track", version)]
pub struct Track {
    #[command(subcommand)]
    command: Only,
}

#[derive(Subcommand)]
enum Only {
    /// Split a tracked path into straight segments: lengths, turn angles, straightness.
    Path(Args),
}

/// Runs `tarantula track path ...`: `args` from `track` on.
pub fn run_track(args: Vec<std::ffi::OsString>) -> std::process::ExitCode {
    let cmd = super::examples::add_track(super::command::<Track>());
    match super::parse_args::<Track>(cmd, args) {
        Ok(Track {
            command: Only::Path(a),
        }) => super::exit_code(run(a)),
        Err(code) => code,
    }
}
