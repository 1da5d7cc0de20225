//! `tarantula plot <kind>`: pictures of the files the other subcommands write.

use anyhow::Result;
use clap::{Parser, Subcommand};
use tarantula::cli::{name_list, number_list, usage};
use tarantula::plot::axes::View;
use tarantula::plot::comparison::Comparison;
use tarantula::plot::fit_report::FitReport;
use tarantula::plot::joint_fit::{AxisDoc, FORMAT as AXIS_FORMAT, JointFit, JointFits};
use tarantula::plot::map::MapPlot;
use tarantula::plot::path::{PathPlot, Track, read_segments};
use tarantula::plot::pose::{Pose, read_configurations};
use tarantula::plot::scene::Projection;
use tarantula::plot::stance::StancePlot;
use tarantula::plot::trajectory::TimePanels;
use tarantula::plot::wheels::Wheels;
use tarantula::plot::workspace::{Drain, Workspace};
use tarantula::plot::{self, Figure, Size};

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

#[derive(clap::Args)]
struct WorkspaceArgs {
    /// Point table: `x_<unit>,y_<unit>,z_<unit>`, optional `leg` and other columns.
    input: String,
    #[command(flatten)]
    common: Common,
    /// Projection: xz is the frontal plane (the drain cross-section's), 3d a view.
    #[arg(long, value_enum, default_value_t = Plane::Xz)]
    plane: Plane,
    #[command(flatten)]
    view: ViewArgs,
    /// Colour by `leg` (default when present) or by a numeric column (e.g. theta1_deg).
    #[arg(long)]
    color: Option<String>,
    /// Draw only these legs, comma-separated (default: all).
    #[arg(long)]
    legs: Option<String>,
    /// Drain cross-section `W,w,h` in m (walls, channel, depth), as for `workspace` (default:
    /// none drawn).
    #[arg(long, value_name = "W,w,h")]
    drain_m: Option<String>,
    /// Pavement inclination psi (deg) of the drain.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    psi_deg: f64,
    /// z of the drain floor's lowest point (m, trunk frame); default: the cloud's lowest z.
    #[arg(long, allow_negative_numbers = true)]
    drain_floor_z_m: Option<f64>,
}

fn workspace(a: WorkspaceArgs) -> Result<()> {
    let drain = match a.drain_m.as_deref().map(numbers).transpose()? {
        Some([width, channel, depth]) => Some(Drain {
            width,
            channel,
            depth,
            psi: a.psi_deg.to_radians(),
            floor_z: a.drain_floor_z_m,
        }),
        None => None,
    };
    let projection = a.plane.projection(&a.view);
    let legs = a.legs.as_deref().map(name_list);
    let mut figure = Workspace::read(
        &a.input,
        a.color.as_deref(),
        legs.as_deref(),
        projection,
        drain,
    )?;
    figure.title = a.common.title(titled("Workspace", &a.input));
    a.common.render(&figure)
}

#[derive(clap::Args)]
struct PoseArgs {
    /// Pose tables written by `fk --frames all` (one configuration set each, e.g. U-side and V-side).
    #[arg(required = true)]
    inputs: Vec<String>,
    #[command(flatten)]
    common: Common,
    /// Legend label of each input, comma-separated (default: the file names).
    #[arg(long)]
    labels: Option<String>,
    /// Data rows to draw from each input (1 = the first data row, comma-separated; default: up
    /// to 5 evenly spaced).
    #[arg(long)]
    rows: Option<String>,
    /// View: xz front, yz side, xy top, or 3d.
    #[arg(long, value_enum, default_value_t = Plane::Xz)]
    plane: Plane,
    #[command(flatten)]
    view: ViewArgs,
}

fn pose(a: PoseArgs) -> Result<()> {
    let labels = labels_for(&a.inputs, a.labels.as_deref())?;
    let rows = a.rows.as_deref().map(parse_rows).transpose()?;
    let mut configurations = Vec::new();
    for (path, label) in a.inputs.iter().zip(&labels) {
        configurations.extend(read_configurations(path, label, rows.as_deref())?);
    }
    let figure = Pose {
        title: a.common.title("Robot pose".to_string()),
        configurations,
        projection: a.plane.projection(&a.view),
    };
    a.common.render(&figure)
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

/// Parses `N` comma-separated numbers.
fn numbers<const N: usize>(text: &str) -> Result<[f64; N]> {
    number_list(text)
        .ok()
        .and_then(|v| v.try_into().ok())
        .ok_or_else(|| {
            usage(format!(
                "expected {N} comma-separated numbers, found '{text}'"
            ))
        })
}

#[derive(clap::Args)]
struct TrajectoryArgs {
    /// Time table: `quintic` output (t_s, joints and rates) or an `fk` pose table with t_s.
    input: String,
    #[command(flatten)]
    common: Common,
    /// Keep only columns starting with these prefixes (comma-separated, e.g. `leg1.`; default:
    /// every column).
    #[arg(long)]
    only: Option<String>,
}

fn trajectory(a: TrajectoryArgs) -> Result<()> {
    let only = a.only.as_deref().map(name_list);
    let mut figure = TimePanels::read(&a.input, only.as_deref())?;
    figure.title = a.common.title(titled("Trajectory", &a.input));
    a.common.render(&figure)
}

#[derive(clap::Args)]
struct ComparisonArgs {
    /// `fk` pose table of the trajectory with the nominal model, or one wheel-difference
    /// table from `extract-dh --wheel-diff` (nominal and identified columns per leg).
    nominal: String,
    /// `fk` pose table of the same trajectory with the identified model.
    identified: Option<String>,
    #[command(flatten)]
    common: Common,
    /// View of the paths: xz, yz, xy or 3d.
    #[arg(long, value_enum, default_value_t = Plane::ThreeD)]
    plane: Plane,
    #[command(flatten)]
    view: ViewArgs,
}

fn comparison(a: ComparisonArgs) -> Result<()> {
    let projection = a.plane.projection(&a.view);
    let mut figure = match &a.identified {
        Some(identified) => Comparison::read(&a.nominal, identified, projection)?,
        None => Comparison::read_difference(&a.nominal, projection)?,
    };
    figure.title = a
        .common
        .title("Identified vs nominal wheel positions".to_string());
    a.common.render(&figure)
}

#[derive(clap::Args)]
struct PathArgs {
    /// Pose table(s) with x_m, y_m, z_m (the first is the measured path, the others
    /// references such as odometry or ground truth).
    #[arg(required = true)]
    inputs: Vec<String>,
    #[command(flatten)]
    common: Common,
    /// Legend label of each input, comma-separated (default: the file names).
    #[arg(long)]
    labels: Option<String>,
    /// Fitted segments of the first path (`track path --segments` CSV): drawn with their
    /// lengths and the turn angles between them (default: none drawn).
    #[arg(long)]
    segments: Option<String>,
    /// View: xy (default, the floor), xz, yz or 3d.
    #[arg(long, value_enum, default_value_t = Plane::Xy)]
    plane: Plane,
    #[command(flatten)]
    view: ViewArgs,
}

fn path(a: PathArgs) -> Result<()> {
    let labels = labels_for(&a.inputs, a.labels.as_deref())?;
    let tracks = a
        .inputs
        .iter()
        .zip(&labels)
        .map(|(p, l)| Track::read(p, l))
        .collect::<tarantula::Result<Vec<_>>>()?;
    let segments = match &a.segments {
        Some(s) => read_segments(s)?,
        None => Vec::new(),
    };
    let figure = PathPlot {
        title: a.common.title("Path".to_string()),
        tracks,
        segments,
        projection: a.plane.projection(&a.view),
    };
    a.common.render(&figure)
}

#[derive(clap::Args)]
struct WheelsArgs {
    /// Report of `maneuverability analyze` (JSON).
    input: String,
    #[command(flatten)]
    common: Common,
    /// Wheel-command table (`maneuverability ik` output) whose speeds scale the arrows
    /// (default: arrows of one length).
    #[arg(long)]
    commands: Option<String>,
    /// Data row of --commands (1 = the first row after the header).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    row: u64,
}

fn wheels(a: WheelsArgs) -> Result<()> {
    let row = (a.row - 1) as usize;
    let mut figure = Wheels::read(&a.input, a.commands.as_deref().map(|c| (c, row)))?;
    figure.title = a.common.title("Wheel steering".to_string());
    a.common.render(&figure)
}

#[derive(clap::Args)]
struct MapArgs {
    /// Marker map (JSON, `tarantula-marker-map/1`).
    input: String,
    #[command(flatten)]
    common: Common,
    /// Camera pose table (`track` output) drawn as a path (default: the map alone).
    #[arg(long)]
    poses: Option<String>,
    /// View: 3d (default), xy, xz or yz.
    #[arg(long, value_enum, default_value_t = Plane::ThreeD)]
    plane: Plane,
    #[command(flatten)]
    view: ViewArgs,
}

fn map(a: MapArgs) -> Result<()> {
    let mut figure = MapPlot::read(&a.input, a.plane.projection(&a.view))?;
    if let Some(p) = &a.poses {
        figure.path = Some(Track::read(p, "camera path")?.points);
    }
    figure.title = a.common.title(titled("Marker map", &a.input));
    a.common.render(&figure)
}

#[derive(clap::Args)]
struct JointFitArgs {
    /// A fitted joint as `POINTS.csv,AXIS.json` (the sweep's point table and the `fit-joint`
    /// output); repeat for several joints.
    #[arg(long = "fit", required = true, value_name = "POINTS,AXIS")]
    fits: Vec<String>,
    #[command(flatten)]
    common: Common,
    /// Legend label of each --fit, comma-separated (default: the axis file names).
    #[arg(long)]
    labels: Option<String>,
    /// Axis documents of the proximal joints J1..J4 whose centres draw the trunk rectangle
    /// (default: no rectangle).
    #[arg(long, value_name = "AXIS,AXIS,...")]
    trunk_axes: Option<String>,
    /// View: 3d (default), xy, xz or yz.
    #[arg(long, value_enum, default_value_t = Plane::ThreeD)]
    plane: Plane,
    #[command(flatten)]
    view: ViewArgs,
}

fn joint_fit(a: JointFitArgs) -> Result<()> {
    let pairs = a
        .fits
        .iter()
        .map(|f| {
            f.split_once(',')
                .ok_or_else(|| usage(format!("--fit '{f}': expected POINTS.csv,AXIS.json")))
        })
        .collect::<Result<Vec<_>>>()?;
    let axes: Vec<String> = pairs.iter().map(|p| p.1.to_string()).collect();
    let labels = labels_for(&axes, a.labels.as_deref())?;
    let fits = pairs
        .iter()
        .zip(&labels)
        .map(|((points, axis), label)| JointFit::read(points, axis, label))
        .collect::<tarantula::Result<Vec<_>>>()?;
    let trunk = match a.trunk_axes.as_deref().map(name_list) {
        Some(files) => files
            .iter()
            .map(|f| {
                tarantula::plot::data::read_document::<AxisDoc>(f, AXIS_FORMAT).map(|d| d.point_m)
            })
            .collect::<tarantula::Result<Vec<_>>>()?,
        None => Vec::new(),
    };
    let figure = JointFits {
        title: a.common.title("Joint axis fits".to_string()),
        fits,
        trunk,
        projection: a.plane.projection(&a.view),
    };
    a.common.render(&figure)
}

#[derive(clap::Args)]
struct FitReportArgs {
    /// Sweep tables (as `fit-joint` reads them), one panel each.
    #[arg(required = true)]
    sweeps: Vec<String>,
    #[command(flatten)]
    common: Common,
    /// Fit every row, outliers included (as `fit-joint --no-robust`).
    #[arg(long)]
    no_robust: bool,
    #[command(flatten)]
    noise: tarantula::cli::StatedNoiseArgs,
}

fn fit_report(a: FitReportArgs) -> Result<()> {
    let mut report = FitReport::read(&a.sweeps, a.noise.stated()?, !a.no_robust)?;
    report.title = a
        .common
        .title("Identification: residuals of every sweep".to_string());
    a.common.render(&report)
}

#[derive(clap::Args)]
struct StanceArgs {
    /// A stance document written by `stance`.
    input: String,
    /// The robot model the stance was planned for.
    #[command(flatten)]
    model: tarantula::cli::ModelArg,
    #[command(flatten)]
    common: Common,
}

fn stance(a: StanceArgs) -> Result<()> {
    let model = a.model.load()?;
    let title = a.common.title(titled("Stance", &a.input));
    a.common.render(&StancePlot::read(&a.input, &model, title)?)
}
