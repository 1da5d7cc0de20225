//! `plot path`, `wheels`, `map`, `joint-fit`, `fit-report`: pictures of what was measured and
//! driven — paths, wheel steering, marker maps — and of the joint fits.

use super::{Common, Plane, ViewArgs, labels_for, titled};
use anyhow::Result;
use tarantula::cli::{name_list, usage};
use tarantula::plot::fit_report::FitReport;
use tarantula::plot::joint_fit::{JointFit, JointFits, read_trunk};
use tarantula::plot::map::MapPlot;
use tarantula::plot::path::{PathPlot, Track, read_segments};
use tarantula::plot::wheels::Wheels;

#[derive(clap::Args)]
pub(super) struct PathArgs {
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

pub(super) fn path(a: PathArgs) -> Result<()> {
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
pub(super) struct WheelsArgs {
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

pub(super) fn wheels(a: WheelsArgs) -> Result<()> {
    let row = (a.row - 1) as usize;
    let mut figure = Wheels::read(&a.input, a.commands.as_deref().map(|c| (c, row)))?;
    figure.title = a.common.title("Wheel steering".to_string());
    a.common.render(&figure)
}

#[derive(clap::Args)]
pub(super) struct MapArgs {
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

pub(super) fn map(a: MapArgs) -> Result<()> {
    let mut figure = MapPlot::read(&a.input, a.plane.projection(&a.view))?;
    if let Some(p) = &a.poses {
        figure.path = Some(Track::read(p, "camera path")?.points);
    }
    figure.title = a.common.title(titled("Marker map", &a.input));
    a.common.render(&figure)
}

#[derive(clap::Args)]
pub(super) struct JointFitArgs {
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

pub(super) fn joint_fit(a: JointFitArgs) -> Result<()> {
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
        Some(files) => read_trunk(&files)?,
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
pub(super) struct FitReportArgs {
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

pub(super) fn fit_report(a: FitReportArgs) -> Result<()> {
    let mut report = FitReport::read(&a.sweeps, a.noise.stated()?, !a.no_robust)?;
    report.title = a
        .common
        .title("Identification: residuals of every sweep".to_string());
    a.common.render(&report)
}
