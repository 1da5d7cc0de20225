//! `tarantula fk`: joint table -> pose table, streaming.

use anyhow::Result;
use clap::{Parser, ValueEnum};
use tarantula::Error;
use tarantula::cli::{ConstraintArgs, FrameArg, ModelArg, load_legs, usage};
use tarantula::fk::Frame;
use tarantula::fk::table::{Limits, PoseTable};
use tarantula::io::{ROWS_PER_BLOCK, RowKey, TableReader, TableWriter, par_tasks, stream_blocks};
use tarantula::log::write::{CdrWriter, McapOut, TfFrames};
use tarantula::log::{nanoseconds, nanoseconds_text};
use tarantula::model::Model;

/// Forward kinematics of the selected legs for every row of a joint table.
///
/// Input: CSV with columns `<leg>.<joint>_<unit>` (`leg1.theta1_deg`, `leg1.b2_m`, ...), an
/// optional `t_s` or `frame` column passed through, other columns ignored. Output: per leg the
/// wheel-contact position and orientation `<leg>.x_m,<leg>.y_m,<leg>.z_m,<leg>.qw,..,<leg>.qz`.
#[derive(Parser)]
pub struct Args {
    #[command(flatten)]
    model: ModelArg,
    /// Joint table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output pose table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Legs to compute, comma-separated (default: all).
    #[arg(long)]
    legs: Option<String>,
    /// Frame the poses are expressed in.
    #[arg(long, value_enum, default_value_t = FrameArg::Trunk)]
    frame: FrameArg,
    /// `tool`: the wheel contact only; `all`: also every DH frame (`<leg>.f0.x_m`, ...).
    #[arg(long, value_enum, default_value_t = Frames::Tool)]
    frames: Frames,
    #[command(flatten)]
    constraints: ConstraintArgs,
    /// What to do with a row whose joint values are outside the limits.
    #[arg(long, value_enum, default_value_t = LimitsArg::Error)]
    limits: LimitsArg,
    /// Also write an MCAP file: the model's URDF on /robot_description and every link's frame
    /// on /tf for each row (needs a t_s column), to open in Foxglove beside the original log.
    #[arg(long, value_name = "FILE")]
    mcap: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum Frames {
    Tool,
    All,
}

/// Handling of joint values outside the model's limits.
#[derive(Clone, Copy, PartialEq, ValueEnum)]
pub enum LimitsArg {
    /// Stop with an error naming the row and joint.
    Error,
    /// Compute anyway; report the first rows and a count on stderr.
    Warn,
    /// Compute anyway, silently.
    Ignore,
}

impl From<LimitsArg> for Limits {
    fn from(l: LimitsArg) -> Self {
        match l {
            LimitsArg::Error => Limits::Error,
            LimitsArg::Warn => Limits::Warn,
            LimitsArg::Ignore => Limits::Ignore,
        }
    }
}

pub fn run(args: Args) -> Result<()> {
    let (model, legs) = load_legs(&args.model, args.legs.as_deref())?;
    let constrained = args.constraints.checked(false)?;
    let psi = tarantula::units::deg(args.constraints.psi_deg);
    let frame = Frame::from(args.frame);
    let mut table = TableReader::open(args.input.as_deref())?;
    table.show_progress(args.quiet, "fk");
    let job = PoseTable::bind(
        &table,
        &model,
        &legs,
        constrained,
        psi,
        frame,
        args.frames == Frames::All,
        args.limits.into(),
    )?;
    let (mut mcap, tf) = match &args.mcap {
        Some(path) => {
            let (out, frames) = mcap_output(path, &model, &legs, job.key())?;
            (Some(out), Some(frames))
        }
        None => (None, None),
    };
    let mut out = TableWriter::create(args.output.as_deref())?;
    out.header(&job.header())?;
    let mut out_of_limits = 0u64;
    stream_blocks(&mut table, &mut out, ROWS_PER_BLOCK, |rows| {
        let parts = par_tasks(rows, |_, rows| {
            let (mut messages, mut frames, mut cdr) = (Vec::new(), Vec::new(), CdrWriter::new());
            let (buffer, warned) = job.rows(rows, |row, q| {
                if let (Some(f), Some(RowKey::Time(c))) = (tf.as_ref(), job.key()) {
                    // the time as written, to the nanosecond (no float holds epoch ns)
                    let seconds = c.unit.is_none_or(|u| u.to_si == 1.0);
                    let exact = seconds.then(|| row.text(c.index).ok().and_then(nanoseconds_text));
                    let t = match exact.flatten() {
                        Some(t) => Some(t),
                        None => nanoseconds(row.value(c)?),
                    };
                    let t = t.ok_or_else(|| {
                        Error::input(
                            row.location().at_field(c.header.clone()),
                            "is too far from the epoch for an MCAP time (about +-292 years)",
                        )
                    })?;
                    f.encode(&model, q, t, &mut frames, &mut cdr);
                    messages.push((t, cdr.data.clone()));
                }
                Ok(())
            })?;
            Ok::<_, tarantula::Error>((buffer, warned, messages))
        })?;
        let mut buffers = Vec::with_capacity(parts.len());
        for (buffer, warned, messages) in parts {
            out_of_limits += warned;
            buffers.push(buffer);
            if let Some(m) = mcap.as_mut() {
                for (t, data) in messages {
                    m.tf(t, &data)?;
                }
            }
        }
        Ok::<_, tarantula::Error>(buffers)
    })?;
    out.finish()?;
    if let Some(m) = mcap {
        m.finish()?;
    }
    if out_of_limits > 0 {
        eprintln!("tarantula: warning: {out_of_limits} rows in all were outside the joint limits");
    }
    Ok(())
}

/// The MCAP output of `--mcap` and the frames of the selected legs it gets.
fn mcap_output(
    path: &str,
    model: &Model,
    legs: &[usize],
    key: Option<&RowKey>,
) -> Result<(McapOut, TfFrames)> {
    if !matches!(key, Some(RowKey::Time(_))) {
        return Err(usage("--mcap needs a t_s column: the messages' times"));
    }
    let urdf = tarantula::urdf::write(model, 0.0)
        .map_err(|e| eprintln!("tarantula: warning: no /robot_description in the MCAP file: {e}"))
        .ok();
    Ok((McapOut::create(path, urdf)?, TfFrames::new(model, legs)))
}
