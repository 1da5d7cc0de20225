//! `tarantula synth`: simulated one-joint-at-a-time sweeps of a model's leg (Algorithm 1).

use anyhow::{Context, Result};
use clap::Parser;
use nalgebra::Vector3;
use tarantula::cli::{MaxRowsArg, ModelArg, numbers, usage};
use tarantula::dh::JointKind;
use tarantula::fk::Frame;
use tarantula::io::progress;
use tarantula::synth::{self, Noise, Plan};
use tarantula::units;

/// Simulate the identification sweeps of one leg: each joint moves alone over a span, the
/// others locked at their home values, and a marker on the last link is measured with
/// Gaussian noise (and optional outliers), seeded.
///
/// Writes into the -o/--output folder: `<leg>.<joint>.csv` per joint (`q_deg` or `q_m`, `x_m,y_m,z_m`,
/// with --sigma-deg `qw,qx,qy,qz`, then `outlier` 0/1), `<leg>.tool.csv` (repeated measurements of the tool point at home,
/// `x_m,y_m,z_m`) and `<leg>.home.csv` (the locked values as a one-row joint table).
#[derive(Parser)]
pub struct Args {
    #[command(flatten)]
    model: ModelArg,
    /// Leg to sweep (default: the first).
    #[arg(long)]
    leg: Option<String>,
    /// Folder for the output files (created if missing).
    #[arg(long = "output", short, visible_alias = "out-dir", value_name = "DIR")]
    out_dir: String,
    /// Span of each revolute joint's sweep (deg), centred on home and kept within limits.
    #[arg(long, default_value_t = 90.0)]
    span_deg: f64,
    /// Span of each prismatic joint's sweep (m).
    #[arg(long, default_value_t = 0.2)]
    span_m: f64,
    /// Points per sweep.
    #[arg(long, default_value_t = 50)]
    points: usize,
    /// Home values: comma-separated in joint order (deg for revolute, m for prismatic joints),
    /// or a one-row joint table whose columns name the joints, in any order (`synth` writes one,
    /// `<leg>.home.csv`).
    /// Default: 0 clamped into the limits.
    #[arg(long, allow_hyphen_values = true)]
    home: Option<String>,
    /// Marker position in the tool frame (m), `x,y,z`; it must lie off the last joint's axis.
    #[arg(long, default_value = "0.05,0,0", allow_hyphen_values = true)]
    marker_m: String,
    /// Gaussian noise per coordinate (m).
    #[arg(long, default_value_t = 0.0)]
    sigma_m: f64,
    /// Also write the marker's orientation (`qw,qx,qy,qz`, the tool frame's) with this
    /// Gaussian rotation noise per axis (deg); without it the sweeps hold positions only.
    #[arg(long)]
    sigma_deg: Option<f64>,
    /// Fraction of points made outliers (0..1).
    #[arg(long, default_value_t = 0.0)]
    outliers: f64,
    /// Outlier displacement sigma per coordinate (m).
    #[arg(long, default_value_t = 0.05)]
    outlier_sigma_m: f64,
    /// Outlier extra rotation sigma per axis (deg), with --sigma-deg.
    #[arg(long, default_value_t = 0.0)]
    outlier_sigma_deg: f64,
    /// Measurements of the tool point at home.
    #[arg(long, default_value_t = 10)]
    tool_samples: usize,
    /// Express the points in the leg's DH frame 0 instead of the trunk frame.
    #[arg(long)]
    leg_frame: bool,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    max_rows: MaxRowsArg,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// The most points a sweep (or the tool table) may have: 10 million rows of a 4-joint leg
/// already take about 1.3 GB in memory.
const MAX_POINTS: usize = 10_000_000;

pub fn run(args: Args) -> Result<()> {
    let model = args.model.load()?;
    let li = match &args.leg {
        None => 0,
        Some(n) => model
            .leg_index(n)
            .ok_or_else(|| usage(format!("unknown leg '{n}'")))?,
    };
    let leg = &model.legs[li];
    for (flag, v) in [
        ("--sigma-m", args.sigma_m),
        ("--outlier-sigma-m", args.outlier_sigma_m),
        ("--outlier-sigma-deg", args.outlier_sigma_deg),
        ("--sigma-deg", args.sigma_deg.unwrap_or(0.0)),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(usage(format!(
                "{flag} takes a finite number >= 0, found {v}"
            )));
        }
    }
    if !(0.0..=1.0).contains(&args.outliers) {
        return Err(usage("--outliers is a fraction between 0 and 1"));
    }
    if !(4..=MAX_POINTS).contains(&args.points) {
        return Err(usage(format!(
            "--points takes 4 to {MAX_POINTS} points per sweep, found {}",
            args.points
        )));
    }
    if !(args.span_deg.is_finite()
        && args.span_deg > 0.0
        && args.span_m.is_finite()
        && args.span_m > 0.0)
    {
        return Err(usage(
            "--span-deg and --span-m take finite positive numbers",
        ));
    }
    if !(1..=MAX_POINTS).contains(&args.tool_samples) {
        return Err(usage(format!(
            "--tool-samples takes 1 to {MAX_POINTS} measurements of the tool point, found {}",
            args.tool_samples
        )));
    }
    args.max_rows.check(
        (leg.joints.len() as u64)
            .saturating_mul(args.points as u64)
            .saturating_add(args.tool_samples as u64),
        "synth",
    )?;
    let marker = numbers(&args.marker_m, "--marker-m")?;
    if marker.len() != 3 {
        return Err(usage("--marker-m takes three numbers x,y,z"));
    }
    let home: Vec<f64> = match &args.home {
        None => leg
            .joints
            .iter()
            .map(|j| 0.0f64.clamp(j.min, j.max))
            .collect(),
        Some(text) => {
            let kinds: Vec<_> = leg.joints.iter().map(|j| j.kind).collect();
            let joints: Vec<String> = leg.joints.iter().map(|j| j.name.clone()).collect();
            let joints = tarantula::joint_table::home::HomeJoints {
                leg: &leg.name,
                kinds: &kinds,
                names: Some(&joints),
            };
            crate::home::parse(text, joints)?.values
        }
    };
    let plan = Plan {
        home,
        spans: leg
            .joints
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => units::deg(args.span_deg),
                JointKind::Prismatic => args.span_m,
            })
            .collect(),
        points: args.points,
        marker: Vector3::new(marker[0], marker[1], marker[2]),
        frame: if args.leg_frame {
            Frame::Leg
        } else {
            Frame::Trunk
        },
        tool_samples: args.tool_samples,
        seed: args.seed,
    };
    let noise = Noise {
        sigma: args.sigma_m,
        outlier_fraction: args.outliers,
        outlier_sigma: args.outlier_sigma_m,
        rotation_sigma: units::deg(args.sigma_deg.unwrap_or(0.0)),
        outlier_rotation_sigma: units::deg(args.outlier_sigma_deg),
    };
    let m = synth::measure(leg, &plan, &noise)?;
    std::fs::create_dir_all(&args.out_dir)
        .with_context(|| format!("cannot create the folder '{}'", args.out_dir))?;
    let rows = m.sweeps.iter().map(|s| s.values.len()).sum::<usize>() + m.tool.len();
    let bar = progress(rows as u64, args.quiet, "synth");
    let poses = args.sigma_deg.is_some();
    synth::write(&args.out_dir, leg, &plan.home, &m, poses, &bar)?;
    bar.finish_and_clear();
    Ok(())
}
