//! `tarantula plot <kind>`: pictures of the files the other subcommands write.

use anyhow::Result;
use clap::{Parser, Subcommand};
use tarantula::cli::{name_list, usage};
use tarantula::plot::axes::View;
use tarantula::plot::scene::Projection;
use tarantula::plot::{self, Figure, Size};

mod measured;
mod robot;
use measured::{
    FitReportArgs, JointFitArgs, MapArgs, PathArgs, WheelsArgs, fit_report, joint_fit, map, path,
    wheels,
};
use robot::{
    ComparisonArgs, PoseArgs, StanceArgs, TrajectoryArgs, WorkspaceArgs, comparison, pose, stance,
    trajectory, workspace,
};

/// Draw a file as PNG or SVG (picked by the --output extension); needs no display.
#[derive(Parser)]
pub struct Args {
    #[command(subcommand)]
    kind: Kind,
    /// No progress bar.
    #[arg(long, short, global = true)]
    quiet: bool,
}

/// Options every plot takes.
#[derive(clap::Args)]
struct Common {
    /// Output image, `.png` or `.svg`; `-` for stdout (`--out` is an alias).
    #[arg(long = "output", short, visible_alias = "out")]
    out: String,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_parser = Size::parse, default_value = "1200x900")]
    size: Size,
    /// Title (a default naming the input is used otherwise).
    #[arg(long)]
    title: Option<String>,
    /// Image format (default: the output's extension; PNG for `-o -`, stdout).
    #[arg(long, value_enum)]
    format: Option<FormatArg>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum FormatArg {
    Png,
    Svg,
}

impl Common {
    fn title(&self, default: String) -> String {
        self.title.clone().unwrap_or(default)
    }

    fn render<F: Figure>(&self, figure: &F) -> Result<()> {
        let format = match (self.format, self.out.as_str()) {
            (Some(FormatArg::Png), _) | (None, "-") => plot::Format::Png,
            (Some(FormatArg::Svg), _) => plot::Format::Svg,
            (None, path) => plot::Format::from_path(path)?,
        };
        plot::render_as(figure, &self.out, format, self.size)?;
        Ok(())
    }
}

/// A default title naming the input file, or only the kind of plot for standard input.
fn titled(kind: &str, input: &str) -> String {
    if input == "-" {
        kind.to_string()
    } else {
        format!("{kind}: {input}")
    }
}

/// A 3D view direction.
#[derive(clap::Args)]
struct ViewArgs {
    /// 3D view: rotation about the vertical axis (deg).
    #[arg(long, default_value_t = 35.0, allow_negative_numbers = true)]
    yaw_deg: f64,
    /// 3D view: elevation of the eye (deg).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pitch_deg: f64,
}

impl ViewArgs {
    fn view(&self) -> View {
        View {
            yaw_deg: self.yaw_deg,
            pitch_deg: self.pitch_deg,
        }
    }
}

#[derive(Subcommand)]
#[command(allow_external_subcommands = true)]
enum Kind {
    /// Workspace cloud (Fig. 9) from `workspace` or any table with x, y, z columns.
    Workspace(WorkspaceArgs),
    /// Robot legs and trunk from `fk --frames all`, one or more configurations overlaid.
    Pose(PoseArgs),
    /// Joint position/velocity/acceleration (`quintic`) or wheel positions (`fk`) against time.
    Trajectory(TrajectoryArgs),
    /// Identified vs nominal wheel positions (Fig. 15) from two `fk` tables of one trajectory.
    Comparison(ComparisonArgs),
    /// A driven path (Fig. 16) from a pose table (`track` output), optionally with references.
    Path(PathArgs),
    /// Wheel steering, speeds and the ICR from a `maneuverability analyze` report.
    Wheels(WheelsArgs),
    /// A marker map (`track map`): markers with ids, camera poses, optionally a camera path.
    Map(MapArgs),
    /// Joint-axis fits (Fig. 13/14) from `fit-joint`: points, circle or line, axis, residuals.
    JointFit(JointFitArgs),
    /// A planned stance (Fig. 2) from `stance`: the cross-section, the robot, its clearance.
    Stance(StanceArgs),
    /// The identification report: each sweep's residuals against its noise, rejected rows,
    /// verdicts.
    FitReport(FitReportArgs),
    #[command(external_subcommand)]
    Unknown(Vec<String>),
}

const KINDS: &str =
    "workspace, pose, trajectory, comparison, path, wheels, map, joint-fit, stance, fit-report";

pub fn run(args: Args) -> Result<()> {
    tarantula::io::progress_on_tables("plot: reading", args.quiet);
    match args.kind {
        Kind::Workspace(a) => workspace(a),
        Kind::Pose(a) => pose(a),
        Kind::Trajectory(a) => trajectory(a),
        Kind::Comparison(a) => comparison(a),
        Kind::Path(a) => path(a),
        Kind::Wheels(a) => wheels(a),
        Kind::Map(a) => map(a),
        Kind::JointFit(a) => joint_fit(a),
        Kind::Stance(a) => stance(a),
        Kind::FitReport(a) => fit_report(a),
        Kind::Unknown(words) => {
            let kind = words.first().map_or("", String::as_str);
            anyhow::bail!("unknown plot kind '{kind}' (kinds are: {KINDS})")
        }
    }
}

/// Projection plane or 3D.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Plane {
    Xy,
    Xz,
    Yz,
    #[value(name = "3d")]
    ThreeD,
}

impl Plane {
    fn projection(self, view: &ViewArgs) -> Projection {
        match self {
            Plane::Xy => Projection::Xy,
            Plane::Xz => Projection::Xz,
            Plane::Yz => Projection::Yz,
            Plane::ThreeD => Projection::Iso(view.view()),
        }
    }
}

/// One legend label per input: `--labels` (as many as inputs) or the file stems (`stdin`
/// for `-`).
fn labels_for(inputs: &[String], labels: Option<&str>) -> Result<Vec<String>> {
    match labels {
        Some(l) => {
            let names = name_list(l);
            if names.len() != inputs.len() {
                return Err(usage(format!(
                    "--labels has {} names for {} inputs",
                    names.len(),
                    inputs.len()
                )));
            }
            Ok(names)
        }
        None => Ok(inputs
            .iter()
            .map(|p| match p.as_str() {
                "-" => "stdin".to_string(),
                _ => std::path::Path::new(p)
                    .file_stem()
                    .map_or(p.clone(), |s| s.to_string_lossy().to_string()),
            })
            .collect()),
    }
}

/// `--rows`: 1-based row numbers, as indices from 0.
fn parse_rows(text: &str) -> Result<Vec<usize>> {
    name_list(text)
        .iter()
        .map(|r| match r.parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n - 1),
            _ => Err(usage(format!(
                "--rows: '{r}' is not a row number (1 = the first data row)"
            ))),
        })
        .collect()
}
