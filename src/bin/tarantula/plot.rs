//! `tarantula plot <kind>`: pictures of the files the other subcommands write.

use crate::common::{name_list, usage};
use anyhow::Result;
use clap::{Parser, Subcommand};
use tarantula::plot::axes::View;
use tarantula::plot::workspace::{Drain, Projection, Workspace};
use tarantula::plot::{self, Figure, Size};

/// Draw a file as PNG or SVG (picked by the --out extension); needs no display.
#[derive(Parser)]
pub struct Args {
    #[command(subcommand)]
    kind: Kind,
}

/// Options every plot takes.
#[derive(clap::Args)]
struct Common {
    /// Output image, `.png` or `.svg`.
    #[arg(long, short)]
    out: String,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_parser = Size::parse, default_value = "1200x900")]
    size: Size,
    /// Title (a default naming the input is used otherwise).
    #[arg(long)]
    title: Option<String>,
}

impl Common {
    fn title(&self, default: String) -> String {
        self.title.clone().unwrap_or(default)
    }

    fn render<F: Figure>(&self, figure: &F) -> Result<()> {
        plot::render(figure, &self.out, self.size)?;
        Ok(())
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
    #[command(external_subcommand)]
    Unknown(Vec<String>),
}

const KINDS: &str = "workspace";

pub fn run(args: Args) -> Result<()> {
    match args.kind {
        Kind::Workspace(a) => workspace(a),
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
    /// Draw only these legs (comma-separated).
    #[arg(long)]
    legs: Option<String>,
    /// Drain cross-section top width W (m); with --drain-bottom-m and --drain-height-m.
    #[arg(long)]
    drain_top_m: Option<f64>,
    /// Drain bottom width w (m).
    #[arg(long)]
    drain_bottom_m: Option<f64>,
    /// Drain height h (m) above the floor's lowest point.
    #[arg(long)]
    drain_height_m: Option<f64>,
    /// Drain floor inclination psi (deg).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    psi_deg: f64,
    /// z of the drain floor's lowest point (m, trunk frame); default: the cloud's lowest z.
    #[arg(long, allow_negative_numbers = true)]
    drain_floor_z_m: Option<f64>,
}

fn workspace(a: WorkspaceArgs) -> Result<()> {
    let drain = match (a.drain_top_m, a.drain_bottom_m, a.drain_height_m) {
        (Some(top), Some(bottom), Some(height)) => Some(Drain {
            top,
            bottom,
            height,
            psi: a.psi_deg.to_radians(),
            floor_z: a.drain_floor_z_m,
        }),
        (None, None, None) => None,
        _ => {
            return Err(usage(
                "a drain needs all of --drain-top-m, --drain-bottom-m and --drain-height-m",
            ));
        }
    };
    let projection = match a.plane {
        Plane::Xy => Projection::Xy,
        Plane::Xz => Projection::Xz,
        Plane::Yz => Projection::Yz,
        Plane::ThreeD => Projection::Iso(a.view.view()),
    };
    let legs = a.legs.as_deref().map(name_list);
    let mut figure = Workspace::read(
        &a.input,
        a.color.as_deref(),
        legs.as_deref(),
        projection,
        drain,
    )?;
    figure.title = a.common.title(format!("Workspace: {}", a.input));
    a.common.render(&figure)
}
