//! `plot workspace`, `pose`, `stance`, `trajectory`, `comparison`: pictures of the robot, its
//! reach and its motion from the kinematics' tables.

use super::{Common, Plane, ViewArgs, labels_for, parse_rows, titled};
use anyhow::Result;
use tarantula::cli::{name_list, number_list, usage};
use tarantula::plot::comparison::Comparison;
use tarantula::plot::pose::{Pose, read_configurations};
use tarantula::plot::stance::StancePlot;
use tarantula::plot::trajectory::TimePanels;
use tarantula::plot::workspace::{Drain, Workspace};

#[derive(clap::Args)]
pub(super) struct WorkspaceArgs {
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

pub(super) fn workspace(a: WorkspaceArgs) -> Result<()> {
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
pub(super) struct PoseArgs {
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

pub(super) fn pose(a: PoseArgs) -> Result<()> {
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
pub(super) struct TrajectoryArgs {
    /// Time table: `quintic` output (t_s, joints and rates) or an `fk` pose table with t_s.
    input: String,
    #[command(flatten)]
    common: Common,
    /// Keep only columns starting with these prefixes (comma-separated, e.g. `leg1.`; default:
    /// every column).
    #[arg(long)]
    only: Option<String>,
}

pub(super) fn trajectory(a: TrajectoryArgs) -> Result<()> {
    let only = a.only.as_deref().map(name_list);
    let mut figure = TimePanels::read(&a.input, only.as_deref())?;
    figure.title = a.common.title(titled("Trajectory", &a.input));
    a.common.render(&figure)
}

#[derive(clap::Args)]
pub(super) struct ComparisonArgs {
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

pub(super) fn comparison(a: ComparisonArgs) -> Result<()> {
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
pub(super) struct StanceArgs {
    /// A stance document written by `stance`.
    input: String,
    /// The robot model the stance was planned for.
    #[command(flatten)]
    model: tarantula::cli::ModelArg,
    #[command(flatten)]
    common: Common,
}

pub(super) fn stance(a: StanceArgs) -> Result<()> {
    let model = a.model.load()?;
    let title = a.common.title(titled("Stance", &a.input));
    a.common.render(&StancePlot::read(&a.input, &model, title)?)
}
