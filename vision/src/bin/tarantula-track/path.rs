//! `tarantula track path`: pose table -> straight segments, turn angles, Table 3 evaluation.

use anyhow::Result;
use clap::Parser;
use tarantula::cli::usage;
use tarantula::io::{self, TableReader, TableWriter};
use tarantula::path::{self, Reference, Split};
use tarantula::units::{deg, to_deg};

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
                std::fs::read_to_string(file).map_err(|e| tarantula::Error::io(file.clone(), e))?;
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
        eprintln!("tarantula: {}", summary(&analysis, evaluation.as_ref()));
    }
    Ok(())
}

/// The report's figures on one line: `2 segments, 4.0000 and 0.9996 m (errors +0.02 and
/// -0.38 mm), turn 90.014 deg (error +0.014 deg), RMS from the lines 2.6 and 2.4 mm`.
fn summary(analysis: &path::Analysis, evaluation: Option<&path::Evaluation>) -> String {
    let segments = &analysis.segments;
    let mut s = format!(
        "{} segment{}, {} m",
        segments.len(),
        plural(segments.len()),
        and_list(segments.iter().map(|g| format!("{:.4}", g.length())))
    );
    if let Some(e) = evaluation.filter(|e| !e.lengths.is_empty()) {
        let errors = and_list(e.lengths.iter().map(|c| signed(1e3 * c.error(), 2)));
        s += &format!(" (error{} {errors} mm)", plural(e.lengths.len()));
    }
    let turns: Vec<_> = analysis.turns.iter().chain(&analysis.closing).collect();
    if !turns.is_empty() {
        let angles = and_list(turns.iter().map(|t| format!("{:.3}", to_deg(t.angle))));
        s += &format!(", turn{} {angles} deg", plural(turns.len()));
        if let Some(e) = evaluation.filter(|e| !e.angles.is_empty()) {
            let errors = and_list(e.angles.iter().map(|(_, c)| signed(to_deg(c.error()), 3)));
            s += &format!(" (error{} {errors} deg)", plural(e.angles.len()));
        }
    }
    let rms = and_list(segments.iter().map(|g| format!("{:.1}", 1e3 * g.rms)));
    s += &format!(", RMS from the line{} {rms} mm", plural(segments.len()));
    if analysis.unassigned > 0 {
        s += &format!(", {} samples in no segment", analysis.unassigned);
    }
    s
}

/// `v` with its sign and `decimals` digits; one that rounds to zero is `+0.00`, never `-0.00`.
fn signed(v: f64, decimals: usize) -> String {
    let scale = 10f64.powi(decimals as i32);
    format!("{:+.decimals$}", (v * scale).round() / scale + 0.0)
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// `a`, `a and b`, `a, b and c`.
fn and_list(items: impl Iterator<Item = String>) -> String {
    let items: Vec<String> = items.collect();
    match items.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => items.concat(),
    }
}
