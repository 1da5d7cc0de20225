//! `tarantula extract-dh`: fitted joint axes -> DH leg document; identified legs + trunk ->
//! model; proximal joint centres -> trunk rectangle.

use anyhow::Result;
use clap::Parser;
use serde_json::Value;
use tarantula::cli::{constraints_apply, name_list, usage};
use tarantula::fk::Frame;
use tarantula::identify::{self, assemble};
use tarantula::io::{Outputs, json_output, write_json};
use tarantula::joint_table::home::HomeJoints;
use tarantula::model::Model;

mod refine;
use refine::{refine_leg, refine_options};

/// DH parameters from the fitted axes of one leg (files from `fit-joint`, in joint order),
/// written as a `tarantula-leg/1` document that `fk --model` loads.
///
/// With --model, the inputs are instead the leg documents of the four legs (front left, front
/// right, rear right, rear left): the trunk rectangle through their proximal joint centres
/// defines the trunk frame and size, and the output is a `tarantula-model/1` file. With only
/// --trunk, the rectangle through four points (axis files or a 4-row `x_m,y_m,z_m` table).
#[derive(Parser)]
pub struct Args {
    /// Axis files (one per joint, in order), or leg documents with --model.
    inputs: Vec<String>,
    /// Output JSON; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Assemble identified legs and the trunk into a model.
    #[arg(long)]
    model: bool,
    /// Proximal joint centres for the trunk: four axis files or one 4-row point table (default:
    /// no trunk).
    #[arg(long, num_args = 1..)]
    trunk: Vec<String>,
    /// Measured tool point table (`x_m,y_m,z_m`, one or more rows at the home configuration);
    /// default: the fitted point of the last axis.
    #[arg(long)]
    tool: Option<String>,
    /// The home values the other joints were locked at during each sweep: a one-row joint
    /// table (`theta1_deg,b2_m,...`: its columns are matched to the joints by name, in any
    /// order, when --names or --nominal name the joints; else taken in joint order, naming
    /// them) or a list in joint order (deg for revolute, m for prismatic joints). Default: all
    /// zero.
    #[arg(long, allow_hyphen_values = true)]
    home: Option<String>,
    /// Joint names, comma-separated (default: the --nominal leg's, else from a --home table,
    /// else q1, q2, ...).
    #[arg(long)]
    names: Option<String>,
    /// Leg name.
    #[arg(long, default_value = "leg1")]
    name: String,
    /// Refine the whole leg on these sweep tables (what fit-joint read, one per joint, in
    /// joint order, with their joint value columns): every parameter adjusted to every sample
    /// and the tool samples at once; the report gets the covariance, the unidentifiable
    /// combinations and the residual per sweep (default: the geometric identification alone).
    #[arg(long, num_args = 1..)]
    refine: Vec<String>,
    /// With --refine: keep every sample (plain least squares) instead of rejecting the
    /// samples whose position or rotation residual is beyond the chi-square cut (4.5 noise sigmas for
    /// 250 samples with orientations) (the default;
    /// the rows fit-joint rejected are left out either way).
    #[arg(long)]
    keep_outliers: bool,
    /// With --refine: the position noise per coordinate (m) of the sweeps, for the weights,
    /// the outlier cut and the chi-square tests (default: estimated from the residuals);
    /// `--sigma-m` as in `fit-joint` and `synth`.
    #[arg(long, visible_alias = "sigma-m")]
    noise_sigma_m: Option<f64>,
    /// With --refine: the orientation noise per axis (deg) likewise (default: estimated);
    /// `--sigma-deg` as in `fit-joint` and `synth`.
    #[arg(long, visible_alias = "sigma-deg")]
    orientation_noise_sigma_deg: Option<f64>,
    /// The trunk (reference) frame in the measurement frame, as a transform JSON
    /// (`translation_m` and `rotation`/`rpy_deg`/`quaternion`): the leg's base is expressed in it
    /// (default: the measurement frame).
    #[arg(long)]
    base: Option<String>,
    /// Nominal model to compare with (and to take joint limits, constraints and wheel radius
    /// from; default: none, no comparison).
    #[arg(long)]
    nominal: Option<String>,
    /// Leg of the nominal model to compare a single leg with (default: --name).
    #[arg(long)]
    nominal_leg: Option<String>,
    /// Also write the wheel-position difference identified - nominal along a trajectory (CSV).
    #[arg(long)]
    wheel_diff: Option<String>,
    /// Joint trajectory for --wheel-diff (a joint table, e.g. from `quintic`); default: every
    /// joint from its lower to its upper limit in 101 steps over 10 s.
    #[arg(long)]
    trajectory: Option<String>,
    /// The trajectory gives only the independent joints; the nominal constraints fill the rest.
    #[arg(long, conflicts_with = "unconstrained")]
    constrained: bool,
    /// The trajectory gives every joint, the nominal constraints not applied (the default).
    #[arg(long)]
    unconstrained: bool,
    /// Wheel radius of the output (m); default: the nominal model's, else 0.
    #[arg(long)]
    wheel_radius_m: Option<f64>,
    /// Also write, with --model, the trunk fit and the differences from nominal (JSON).
    #[arg(long)]
    report: Option<String>,
}

pub fn run(args: Args) -> Result<()> {
    let nominal = args.nominal.as_deref().map(Model::load).transpose()?;
    if args.wheel_diff.is_some() && nominal.is_none() {
        return Err(usage("--wheel-diff needs --nominal"));
    }
    if args.model {
        return run_model(&args, nominal.as_ref());
    }
    if args.inputs.is_empty() {
        if args.trunk.is_empty() {
            return Err(usage(
                "give the axis files of a leg, leg documents with --model, or --trunk",
            ));
        }
        let r = assemble::trunk_from_files(&args.trunk)?;
        write_json(args.output.as_deref(), &r.to_json())?;
        return Ok(());
    }
    run_leg(&args, nominal.as_ref())
}

fn run_leg(args: &Args, nominal: Option<&Model>) -> Result<()> {
    if args.report.is_some() || !args.trunk.is_empty() {
        return Err(usage("--report and --trunk apply with --model"));
    }
    let (documents, axes) = assemble::read_axes(&args.inputs)?;
    let n = axes.len();
    let kinds: Vec<_> = axes.iter().map(|a| a.kind).collect();
    // The joint names: --names, else the nominal leg's, else a home table's columns in order.
    let nominal_leg = nominal
        .map(|nom| assemble::nominal_leg(nom, args.nominal_leg.as_deref(), &args.name))
        .transpose()?;
    let names = args.names.as_deref().map(name_list);
    let (leg_name, known) = assemble::known_names(&args.name, names, nominal_leg, n);
    if let Some(names) = known.as_ref().filter(|k| k.len() != n) {
        return Err(usage(format!(
            "{} joint names for {n} axis files",
            names.len()
        )));
    }
    let (home_names, home) = match &args.home {
        Some(text) => {
            let joints = HomeJoints {
                leg: leg_name,
                kinds: &kinds,
                names: known.as_deref(),
            };
            let h = crate::home::parse(text, joints)?;
            (Some(h.names).filter(|n| !n.is_empty()), h.values)
        }
        None => (None, vec![0.0; n]),
    };
    let names = known
        .or(home_names)
        .unwrap_or_else(|| (1..=n).map(|i| format!("q{i}")).collect());
    let tool = assemble::tool_point(args.tool.as_deref(), &axes)?;
    let options = refine_options(args)?;
    let mut id = identify::identify_leg(&args.name, &names, &axes, &tool, &home)?;
    let refinement = if args.refine.is_empty() {
        None
    } else {
        let r = refine_leg(args, &axes, &id.leg, &home, &options)?;
        id = identify::identify_refined(&args.name, &names, &axes, &tool, &home, &r.leg)?;
        Some(r)
    };
    let frame = assemble::rebase(&mut id.leg, args.base.as_deref())?;
    let checks: Vec<Value> = (args.inputs.iter().zip(&names).zip(&documents))
        .map(|((f, j), d)| identify::axis_checks(f, j, d))
        .collect();
    for w in checks.iter().filter_map(assemble::axis_warning) {
        eprintln!("tarantula: warning: {w}");
    }
    let mut extra = assemble::leg_extras(frame, checks, refinement.as_ref());
    let mut wheel_radius = args.wheel_radius_m.unwrap_or(0.0);
    // the leg document and its wheel table together, or neither
    let mut outputs = Outputs::new();
    if let (Some(nom), Some(nleg)) = (nominal, nominal_leg) {
        wheel_radius = args.wheel_radius_m.unwrap_or(nom.wheel_radius);
        extra.insert("nominal".into(), assemble::compare_leg(&mut id, nleg)?);
        if let Some(out) = &args.wheel_diff {
            let (nominal_one, identified_one) = assemble::single_leg_models(nleg, &id.leg)?;
            let (stats, table) = wheel_diff(args, &nominal_one, &identified_one, frame, out)?;
            extra.insert("wheel_difference".into(), stats);
            outputs.add(table);
        }
    }
    let doc = identify::leg_document(&id, wheel_radius, &tool, extra);
    outputs.add(json_output(args.output.as_deref(), &doc)?);
    outputs.commit()?;
    Ok(())
}

fn run_model(args: &Args, nominal: Option<&Model>) -> Result<()> {
    if args.inputs.len() != 4 {
        return Err(usage(format!(
            "--model takes the four leg documents (front left, front right, rear right, rear left), found {}",
            args.inputs.len()
        )));
    }
    let documents = assemble::read_documents(&args.inputs)?;
    let trunk = (!args.trunk.is_empty())
        .then(|| assemble::trunk_from_files(&args.trunk))
        .transpose()?;
    let mut a = assemble::assemble_model(documents, trunk, nominal, args.wheel_radius_m)?;
    // the model, its report and the wheel table together, or none of them
    let mut outputs = Outputs::new();
    if let (Some(nom), Some(out)) = (nominal, &args.wheel_diff) {
        let (stats, table) = wheel_diff(args, nom, &a.model, Frame::Trunk, out)?;
        a.report.insert("wheel_difference".into(), stats);
        outputs.add(table);
    }
    outputs.add(json_output(args.output.as_deref(), &a.model.to_json())?);
    if let Some(r) = &args.report {
        outputs.add(json_output(Some(r), &Value::Object(a.report))?);
    }
    outputs.commit()?;
    Ok(())
}

/// The Fig. 15 table of --wheel-diff along --trajectory (or the limit sweep).
fn wheel_diff(
    args: &Args,
    nominal: &Model,
    identified: &Model,
    frame: Frame,
    out: &str,
) -> Result<(Value, tarantula::io::Output)> {
    let constrained = constraints_apply(args.constrained, args.unconstrained, false);
    let rows = assemble::trajectory_rows(args.trajectory.as_deref(), nominal, constrained)?;
    Ok(assemble::wheel_diff(
        nominal, identified, frame, &rows, out,
    )?)
}
