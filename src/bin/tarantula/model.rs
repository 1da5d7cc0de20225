//! `tarantula model`: check a model, export it to URDF, write its DH table.

use anyhow::Result;
use clap::{Parser, Subcommand, ValueEnum};
use std::io::Write;
use tarantula::cli::{load_model, usage};
use tarantula::dh::Convention;
use tarantula::io::{Output, TableWriter, write_json};
use tarantula::model::{self, Model};
use tarantula::units::deg;

/// Robot models: JSON (standard DH, modified DH or general joints per leg) or URDF.
#[derive(Parser)]
pub struct Args {
    #[command(subcommand)]
    command: Sub,
}

#[derive(Subcommand)]
enum Sub {
    /// Validate a model and print its legs, joints, limits and constraints as a table.
    Check(CheckArgs),
    /// Write the model as URDF: a link per joint frame, a wheel link per leg, the trunk box.
    Urdf(UrdfArgs),
    /// Write the model's DH table (CSV) in standard or modified DH: its own frames when they
    /// have that form, else frames through the joint axes at zero joint values (common
    /// normals, Hayati's beta for nearly parallel axes, base and tool transforms).
    Dh(DhArgs),
}

/// The model file and, for URDF, where its legs end.
#[derive(clap::Args)]
struct Source {
    /// Robot model: JSON (a leg document from `extract-dh` works too) or URDF.
    model: String,
    /// URDF only: the links that end the legs, comma-separated (default: every leaf link).
    #[arg(long, value_name = "LINKS")]
    tool_links: Option<String>,
}

impl Source {
    fn load(&self) -> Result<(Model, Vec<String>)> {
        load_model(&self.model, self.tool_links.as_deref())
    }
}

#[derive(clap::Args)]
struct CheckArgs {
    #[command(flatten)]
    source: Source,
}

#[derive(clap::Args)]
struct UrdfArgs {
    #[command(flatten)]
    source: Source,
    /// Output URDF file; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Pavement inclination psi (deg) at which the offsets of psi-dependent couplings (Eq. 5)
    /// are written into their mimic joints.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    psi_deg: f64,
}

#[derive(Clone, Copy, ValueEnum)]
enum DhForm {
    Standard,
    Modified,
}

#[derive(clap::Args)]
struct DhArgs {
    #[command(flatten)]
    source: Source,
    /// The DH convention of the table.
    #[arg(long, value_enum)]
    convention: DhForm,
    /// Output table (CSV); stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Also write the whole model in this convention (JSON, with the base and tool transforms
    /// the table leaves out).
    #[arg(long, value_name = "FILE")]
    model_out: Option<String>,
    /// How far from an exact DH form a joint's own frame may be to be kept (rad for angles,
    /// relative to the leg's size for lengths; else the frames go through the joint axes), and
    /// the largest Hayati beta (rad) taken as 0.
    #[arg(long, default_value_t = model::EXACT)]
    tolerance: f64,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        Sub::Check(a) => check(a),
        Sub::Urdf(a) => urdf(a),
        Sub::Dh(a) => dh(a),
    }
}

fn check(a: CheckArgs) -> Result<()> {
    let (model, notes) = a.source.load()?;
    let mut out = Output::create(None)?;
    let mut text = model::check_table(&model);
    for n in notes {
        text += &format!("note: {n}\n");
    }
    out.write_all(text.as_bytes())
        .map_err(|e| tarantula::Error::io(out.name().to_string(), e))?;
    Ok(out.commit()?)
}

fn urdf(a: UrdfArgs) -> Result<()> {
    let (model, _) = a.source.load()?;
    let text = tarantula::urdf::write(&model, deg(a.psi_deg))?;
    let mut out = Output::create(a.output.as_deref())?;
    out.write_all(text.as_bytes())
        .map_err(|e| tarantula::Error::io(out.name().to_string(), e))?;
    Ok(out.commit()?)
}

fn dh(a: DhArgs) -> Result<()> {
    if !(a.tolerance >= 0.0 && a.tolerance < 1e-3) {
        return Err(usage("--tolerance must be between 0 and 1e-3"));
    }
    let (model, _) = a.source.load()?;
    let convention = match a.convention {
        DhForm::Standard => Convention::Standard,
        DhForm::Modified => Convention::Modified,
    };
    let converted = model.to_convention(convention, a.tolerance)?;
    let mut out = TableWriter::create(a.output.as_deref())?;
    model::write_dh_table(&converted, convention, &mut out)?;
    out.finish()?;
    if let Some(path) = &a.model_out {
        write_json(Some(path), &converted.to_json())?;
    }
    Ok(())
}
