//! `tarantula fk`: joint table -> pose table, streaming.

use crate::common::{FrameArg, ModelArg, constraints_apply, load_legs, usage};
use anyhow::Result;
use clap::{Parser, ValueEnum};
use rayon::prelude::*;
use tarantula::fk::{self, Frame};
use tarantula::io::{
    ROWS_PER_BLOCK, ROWS_PER_TASK, Row, RowBuffer, RowKey, TableReader, TableWriter, pose_headers,
    stream_blocks,
};
use tarantula::joint_table::JointColumns;
use tarantula::log::write::{CdrWriter, McapOut, TfFrames};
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
    /// Read only the independent joints; the model's constraints fill the coupled ones.
    #[arg(long, conflicts_with = "unconstrained")]
    constrained: bool,
    /// Read every joint as given, the model's constraints not applied (the default).
    #[arg(long)]
    unconstrained: bool,
    /// Pavement inclination psi (deg) for the ground constraint (with --constrained).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    psi_deg: f64,
    /// What to do with a row whose joint values are outside the limits.
    #[arg(long, value_enum, default_value_t = Limits::Error)]
    limits: Limits,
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
pub enum Limits {
    /// Stop with an error naming the row and joint.
    Error,
    /// Compute anyway; report the first rows and a count on stderr.
    Warn,
    /// Compute anyway, silently.
    Ignore,
}

pub fn run(args: Args) -> Result<()> {
    let constrained = constraints_apply(args.constrained, args.unconstrained, false);
    let (model, legs) = load_legs(&args.model, args.legs.as_deref(), constrained, args.psi_deg)?;
    let psi = tarantula::units::deg(args.psi_deg);
    let frame = Frame::from(args.frame);
    let mut table = TableReader::open(args.input.as_deref())?;
    table.show_progress(args.quiet, "fk");
    let columns = JointColumns::bind(&table, &model, &legs, constrained)?;
    let key = RowKey::find(&table)?;

    let mut header: Vec<String> = key.iter().map(|k| k.header().to_string()).collect();
    for &l in &legs {
        let leg = &model.legs[l];
        if args.frames == Frames::All {
            for f in 0..=leg.joints.len() {
                header.extend(pose_headers(&format!("{}.f{f}.", leg.name)));
            }
        }
        header.extend(pose_headers(&format!("{}.", leg.name)));
    }
    let (mut mcap, tf) = match &args.mcap {
        Some(path) => {
            let (out, frames) = mcap_output(path, &model, &legs, key.as_ref())?;
            (Some(out), Some(frames))
        }
        None => (None, None),
    };
    let mut out = TableWriter::create(args.output.as_deref())?;
    out.header(&header)?;

    let job = Job {
        model: &model,
        legs: &legs,
        columns: &columns,
        key: key.as_ref(),
        all: args.frames == Frames::All,
        frame,
        psi,
        limits: args.limits,
        fields: header.len(),
        tf: tf.as_ref(),
    };
    let mut out_of_limits = 0u64;
    stream_blocks(&mut table, &mut out, ROWS_PER_BLOCK, |rows| {
        let parts: Vec<_> = rows
            .par_chunks(ROWS_PER_TASK)
            .map(|rows| job.compute(rows))
            .collect();
        let mut buffers = Vec::with_capacity(parts.len());
        for part in parts {
            let (buffer, warned, tf) = part?;
            out_of_limits += warned;
            buffers.push(buffer);
            if let Some(m) = mcap.as_mut() {
                for (t, data) in tf {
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

/// What every row of the table goes through.
struct Job<'a> {
    model: &'a Model,
    legs: &'a [usize],
    columns: &'a JointColumns,
    key: Option<&'a RowKey>,
    all: bool,
    frame: Frame,
    psi: f64,
    limits: Limits,
    /// Fields per output row.
    fields: usize,
    /// The frames written to MCAP, if asked.
    tf: Option<&'a TfFrames>,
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

/// A row's `/tf` message: its time (ns) and its CDR.
type TfMessage = (i64, Vec<u8>);

impl Job<'_> {
    /// Formats the output rows of `rows`; returns them with the number of rows outside the
    /// limits (warned about on stderr, the first few of them).
    fn compute(
        &self,
        rows: &[Row<'_>],
    ) -> Result<(RowBuffer, u64, Vec<TfMessage>), tarantula::Error> {
        let model = self.model;
        let mut q = vec![0.0; model.joint_count()];
        let mut frames = Vec::new();
        let mut buffer = RowBuffer::for_numbers(rows.len(), self.fields);
        let mut warned = 0;
        let mut tf = Vec::new();
        let mut cdr = CdrWriter::new();
        for row in rows {
            self.columns.read_row(row, model, self.psi, &mut q)?;
            if self.limits != Limits::Ignore {
                if let Err(e) = self.columns.check_limits(row, model, &q) {
                    if self.limits == Limits::Error {
                        return Err(e);
                    }
                    if warned < 3 {
                        eprintln!("tarantula: warning: {e}");
                    }
                    warned += 1;
                }
            }
            if let Some(k) = self.key {
                k.write(row, &mut buffer)?;
            }
            for &l in self.legs {
                let leg = &model.legs[l];
                let ql = &q[model.leg_offset(l)..];
                if self.all {
                    fk::frames(leg, ql, self.frame, &mut frames);
                    for f in &frames {
                        buffer.pose(f);
                    }
                } else {
                    buffer.pose(&fk::tool_pose(leg, ql, self.frame));
                }
            }
            buffer.end_row();
            if let (Some(f), Some(RowKey::Time(c))) = (self.tf, self.key) {
                let t = (row.value(c)? * 1e9).round() as i64;
                f.encode(model, &q, t, &mut frames, &mut cdr);
                tf.push((t, cdr.data.clone()));
            }
        }
        Ok((buffer, warned, tf))
    }
}
