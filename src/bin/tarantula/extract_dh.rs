//! `tarantula extract-dh`: fitted joint axes -> DH leg document; identified legs + trunk ->
//! model; proximal joint centres -> trunk rectangle.

use crate::common::{constraints_apply, name_list, usage};
use anyhow::{Context, Result, anyhow};
use clap::Parser;
use nalgebra::Vector3;
use serde_json::{Map, Value, json};
use tarantula::error::{Error, Location};
use tarantula::fk::{self, Frame};
use tarantula::identify::{self, Axis, ToolPoint};
use tarantula::io::{Outputs, TableReader, TableWriter, json_output, read_json, write_json};
use tarantula::joint_table::JointColumns;
use tarantula::joint_table::home::HomeJoints;
use tarantula::model::{self, Leg, Model};
use tarantula::units::{self, Quantity};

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
        let r = fit_trunk(&args.trunk)?;
        write_json(args.output.as_deref(), &r.to_json())?;
        return Ok(());
    }
    run_leg(&args, nominal.as_ref())
}

fn run_leg(args: &Args, nominal: Option<&Model>) -> Result<()> {
    if args.report.is_some() || !args.trunk.is_empty() {
        return Err(usage("--report and --trunk apply with --model"));
    }
    let documents = args
        .inputs
        .iter()
        .map(|f| read_json::<serde_json::Value>(Some(f)).map_err(anyhow::Error::from))
        .collect::<Result<Vec<_>>>()?;
    let axes = args
        .inputs
        .iter()
        .zip(&documents)
        .map(|(f, d)| axis_of(f, d.clone()))
        .collect::<Result<Vec<_>>>()?;
    let n = axes.len();
    let kinds: Vec<_> = axes.iter().map(|a| a.kind).collect();
    // The joint names: --names, else the nominal leg's, else a home table's columns in order.
    let nominal_leg = nominal.map(|nom| nominal_leg(args, nom)).transpose()?;
    let (leg_name, known) = match (&args.names, nominal_leg) {
        (Some(s), _) => (args.name.as_str(), Some(name_list(s))),
        (None, Some(l)) if l.joints.len() == n => (
            l.name.as_str(),
            Some(l.joints.iter().map(|j| j.name.clone()).collect()),
        ),
        _ => (args.name.as_str(), None),
    };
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
    let tool = match &args.tool {
        Some(path) => ToolPoint::from_samples(&read_points(path)?)
            .map_err(|e| Error::input(Location::file(path), e.to_string()))?,
        None => ToolPoint {
            point: axes[n - 1].point,
            sigma: axes[n - 1].position_sigma,
        },
    };
    if args.refine.is_empty()
        && (args.keep_outliers
            || args.noise_sigma_m.is_some()
            || args.orientation_noise_sigma_deg.is_some())
    {
        return Err(usage(
            "--keep-outliers, --noise-sigma-m and --orientation-noise-sigma-deg apply with --refine",
        ));
    }
    let mut id = identify::identify_leg(&args.name, &names, &axes, &tool, &home)?;
    let refinement = if args.refine.is_empty() {
        None
    } else {
        let r = refine_leg(args, &axes, &id.leg, &home)?;
        // The refined leg in the conventions of the geometric one (frame 0, x axes, offsets).
        let (refined, point) = identify::axes_of(&r.leg, &home, &axes);
        let tool = ToolPoint { point, ..tool };
        id = identify::identify_leg(&args.name, &names, &refined, &tool, &home)?;
        Some(r)
    };
    let mut frame = Frame::Leg;
    if let Some(path) = &args.base {
        let name = tarantula::io::display_name(Some(path), "<stdin>");
        let t = model::parse_pose(&name, "", read_json(Some(path))?)?;
        id.leg.set_base(t.inverse() * id.leg.base());
        frame = Frame::Trunk;
    }
    let mut extra = Map::new();
    extra.insert(
        "base_frame".into(),
        if args.base.is_some() {
            "trunk frame given by --base".into()
        } else {
            "measurement frame".into()
        },
    );
    let checks: Vec<serde_json::Value> = args
        .inputs
        .iter()
        .zip(&names)
        .zip(&documents)
        .map(|((f, j), d)| identify::axis_checks(f, j, d))
        .collect();
    for c in &checks {
        if let Some(first) = c["warnings"].get(0).and_then(|w| w.as_str()) {
            eprintln!(
                "tarantula: warning: {} (joint {}): fit-joint warned: {first}",
                c["file"].as_str().unwrap_or("?"),
                c["joint"].as_str().unwrap_or("?")
            );
        }
    }
    extra.insert("axes".into(), checks.into());
    if let Some(r) = &refinement {
        extra.insert("refinement".into(), r.to_json());
    }
    let mut wheel_radius = args.wheel_radius_m.unwrap_or(0.0);
    // the leg document and its wheel table together, or neither
    let mut outputs = Outputs::new();
    if let (Some(nom), Some(nleg)) = (nominal, nominal_leg) {
        copy_limits(&mut id.leg, nleg)?;
        wheel_radius = args.wheel_radius_m.unwrap_or(nom.wheel_radius);
        extra.insert(
            "nominal".into(),
            identify::differences_json(&id.leg, nleg, Some(&id.sigmas))?,
        );
        if let Some(out) = &args.wheel_diff {
            let nominal_one = Model::new(nleg.name.clone(), vec![nleg.clone()], vec![], 0.0, None)?;
            let identified_one =
                Model::new(nleg.name.clone(), vec![id.leg.clone()], vec![], 0.0, None)?;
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

/// The leg of the nominal model a single leg is compared with: --nominal-leg, else the
/// model's only leg, else the leg named --name.
fn nominal_leg<'a>(args: &Args, nom: &'a Model) -> Result<&'a Leg> {
    let nl = match &args.nominal_leg {
        Some(l) => l.as_str(),
        None if nom.legs.len() == 1 => nom.legs[0].name.as_str(),
        None => args.name.as_str(),
    };
    let li = nom.leg_index(nl).ok_or_else(|| {
        anyhow!(
            "the nominal model has no leg '{nl}' (its legs: {}); choose one with --nominal-leg",
            nom.legs
                .iter()
                .map(|l| l.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })?;
    Ok(&nom.legs[li])
}

fn run_model(args: &Args, nominal: Option<&Model>) -> Result<()> {
    if args.inputs.len() != 4 {
        return Err(usage(format!(
            "--model takes the four leg documents (front left, front right, rear right, rear left), found {}",
            args.inputs.len()
        )));
    }
    let mut legs = Vec::new();
    let mut centres = Vec::new();
    for path in &args.inputs {
        let name = tarantula::io::display_name(Some(path), "<stdin>");
        let value: Value = read_json(Some(path))?;
        let centre = value
            .pointer("/report/proximal_centre_m")
            .and_then(Value::as_array)
            .and_then(|a| a.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>())
            .filter(|a| a.len() == 3)
            .map(|a| Vector3::new(a[0], a[1], a[2]));
        let m = Model::from_json(&name, value)?;
        if m.legs.len() != 1 {
            return Err(Error::input(
                Location::file(&name),
                "expected a leg document (tarantula-leg/1) from extract-dh",
            )
            .into());
        }
        centres.push(centre.ok_or_else(|| {
            Error::input(
                Location::file(&name).at_field("report.proximal_centre_m"),
                "missing: give the proximal joint centres with --trunk",
            )
        }));
        legs.push(m.legs.into_iter().next().expect("one leg"));
    }
    let rect = if args.trunk.is_empty() {
        let c = centres.into_iter().collect::<Result<Vec<_>, _>>()?;
        identify::fit_rectangle(&[c[0], c[1], c[2], c[3]])?
    } else {
        fit_trunk(&args.trunk)?
    };
    let trunk_frame = rect.frame().inverse();
    for leg in &mut legs {
        leg.set_base(trunk_frame * leg.base());
    }
    let mut report = Map::new();
    report.insert("trunk".into(), rect.to_json());
    let mut constraints = Vec::new();
    let mut wheel_radius = args.wheel_radius_m.unwrap_or(0.0);
    if let Some(nom) = nominal {
        let mut diffs = Vec::new();
        for leg in &mut legs {
            let li = nom
                .leg_index(&leg.name)
                .ok_or_else(|| anyhow!("the nominal model has no leg '{}'", leg.name))?;
            copy_limits(leg, &nom.legs[li])?;
            let mut d = identify::differences_json(leg, &nom.legs[li], None)?;
            let (bi, bn) = (leg.base(), nom.legs[li].base());
            d["base_translation_difference_m"] =
                json!((bi.translation.vector - bn.translation.vector).as_slice());
            d["base_rotation_difference_deg"] =
                json!(units::to_deg(bi.rotation.angle_to(&bn.rotation)));
            diffs.push(d);
        }
        report.insert("nominal".into(), diffs.into());
        if nom
            .legs
            .iter()
            .map(|l| &l.name)
            .eq(legs.iter().map(|l| &l.name))
        {
            constraints = nom.constraints.clone();
        }
        wheel_radius = args.wheel_radius_m.unwrap_or(nom.wheel_radius);
    }
    let trunk = model::Trunk {
        length: rect.length,
        breadth: rect.breadth,
    };
    let mut identified = Model::new("identified", legs, constraints, wheel_radius, Some(trunk))?;
    identified.notes = format!(
        "Identified from joint-axis fits; trunk frame = least-squares rectangle through the proximal joint centres (lt = {:.5} m, dt = {:.5} m); {}",
        rect.length,
        rect.breadth,
        if nominal.is_some() {
            "joint limits, coupling constraints and wheel radius from the nominal model"
        } else {
            "no joint limits or constraints (no nominal model given)"
        }
    );
    // the model, its report and the wheel table together, or none of them
    let mut outputs = Outputs::new();
    if let (Some(nom), Some(out)) = (nominal, &args.wheel_diff) {
        let (stats, table) = wheel_diff(args, nom, &identified, Frame::Trunk, out)?;
        report.insert("wheel_difference".into(), stats);
        outputs.add(table);
    }
    outputs.add(json_output(args.output.as_deref(), &identified.to_json())?);
    if let Some(r) = &args.report {
        outputs.add(json_output(Some(r), &Value::Object(report))?);
    }
    outputs.commit()?;
    Ok(())
}

/// Copies the joint limits of the nominal leg onto the identified one.
fn copy_limits(leg: &mut Leg, nominal: &Leg) -> Result<()> {
    if leg.joints.len() != nominal.joints.len() {
        return Err(anyhow!(
            "leg '{}' has {} joints, the nominal leg '{}' has {}",
            leg.name,
            leg.joints.len(),
            nominal.name,
            nominal.joints.len()
        ));
    }
    for (j, n) in leg.joints.iter_mut().zip(&nominal.joints) {
        if j.kind != n.kind {
            return Err(anyhow!(
                "joint '{}' is {}, the nominal '{}' is {}",
                j.name,
                j.kind.name(),
                n.name,
                n.kind.name()
            ));
        }
        j.min = n.min;
        j.max = n.max;
    }
    Ok(())
}

/// Writes the Fig. 15 table: per leg the nominal and identified wheel positions and their
/// difference along a trajectory; returns the RMS and largest difference, and the table's
/// output, not yet in place.
fn wheel_diff(
    args: &Args,
    nominal: &Model,
    identified: &Model,
    frame: Frame,
    out: &str,
) -> Result<(Value, tarantula::io::Output)> {
    let legs: Vec<usize> = (0..nominal.legs.len()).collect();
    let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
    match &args.trajectory {
        None => {
            for (k, q) in identify::limit_sweep(nominal, 100).into_iter().enumerate() {
                rows.push((0.1 * k as f64, q));
            }
        }
        Some(path) => {
            let mut t = TableReader::open(Some(path))?;
            let cols = JointColumns::bind(
                &t,
                nominal,
                &legs,
                constraints_apply(args.constrained, args.unconstrained, false),
            )?;
            let time = t.quantity("t", Quantity::Time)?;
            let mut k = 0.0;
            while t.next_record()? {
                let mut q = vec![0.0; nominal.joint_count()];
                cols.read(&t, nominal, 0.0, &mut q)?;
                let ts = match &time {
                    Some(c) => t.value(c)?,
                    None => k,
                };
                rows.push((ts, q));
                k += 1.0;
            }
        }
    }
    let mut w = TableWriter::create(Some(out))?;
    let mut header = vec!["t_s".to_string()];
    for l in &nominal.legs {
        for part in ["nominal.", "identified.", ""] {
            let d = if part.is_empty() { "d" } else { "" };
            for c in ["x_m", "y_m", "z_m"] {
                header.push(format!("{}.{part}{d}{c}", l.name));
            }
        }
        header.push(format!("{}.d_m", l.name));
    }
    w.header(&header)?;
    let (mut sum2, mut max, mut count) = (0.0, 0.0f64, 0usize);
    for (ts, q) in &rows {
        w.number(*ts)?;
        for &l in &legs {
            let off = nominal.leg_offset(l);
            let ql = &q[off..off + nominal.legs[l].joints.len()];
            let a = fk::tool_pose(&nominal.legs[l], ql, frame)
                .translation
                .vector;
            let b = fk::tool_pose(&identified.legs[l], ql, frame)
                .translation
                .vector;
            let d = b - a;
            for v in a.iter().chain(b.iter()).chain(d.iter()) {
                w.number(*v)?;
            }
            w.number(d.norm())?;
            sum2 += d.norm_squared();
            max = max.max(d.norm());
            count += 1;
        }
        w.end_row()?;
    }
    let stats = json!({
        "file": out,
        "frame": match frame { Frame::Trunk => "trunk", Frame::Leg => "leg DH frame 0" },
        "rows": rows.len(),
        "rms_m": (sum2 / count.max(1) as f64).sqrt(),
        "max_m": max,
    });
    Ok((stats, w.close()?))
}

/// Reads the sweep tables of --refine, the rows fit-joint rejected (from the axis files) and
/// the tool samples, and refines the geometric leg on them; prints the outliers and the
/// failed checks.
fn refine_leg(args: &Args, axes: &[Axis], leg: &Leg, home: &[f64]) -> Result<identify::Refinement> {
    if args.refine.len() != axes.len() {
        return Err(usage(format!(
            "--refine takes one sweep table per axis file: {} for {} axes",
            args.refine.len(),
            axes.len()
        )));
    }
    let hidden = indicatif::ProgressBar::hidden();
    let mut inputs = Vec::new();
    for (path, axis_file) in args.refine.iter().zip(&args.inputs) {
        inputs.push(identify::SweepInput {
            name: path.clone(),
            axis_name: axis_file.clone(),
            table: tarantula::fit::read_sweep(Some(path), None, &hidden)?,
            rejected_lines: identify::axis_rejected_lines(&read_json(Some(axis_file))?),
        });
    }
    let tool = match &args.tool {
        Some(path) => tarantula::fit::read_sweep(Some(path), None, &hidden)?,
        None => Default::default(),
    };
    let r = identify::refine_sweeps(leg, axes, home, &inputs, &tool, &refine_options(args)?)?;
    if let Some(line) = r.outlier_summary() {
        eprintln!("tarantula: {line}");
    }
    for w in r.warnings() {
        eprintln!("tarantula: warning: {w}");
    }
    Ok(r)
}

/// The refinement's options from --keep-outliers and the stated noise levels.
fn refine_options(args: &Args) -> Result<identify::RefineOptions> {
    let positive = |v: Option<f64>, flag: &str| match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(usage(format!(
            "--{flag} must be a positive number, found {x}"
        ))),
        _ => Ok(v),
    };
    Ok(identify::RefineOptions {
        reject: !args.keep_outliers,
        noise_m: positive(args.noise_sigma_m, "noise-sigma-m")?,
        rotation_noise_rad: positive(
            args.orientation_noise_sigma_deg,
            "orientation-noise-sigma-deg",
        )?
        .map(f64::to_radians),
    })
}

fn read_axis(path: &str) -> Result<Axis> {
    axis_of(path, read_json(Some(path))?)
}

/// The axis of the document `value` read from `path`.
fn axis_of(path: &str, value: serde_json::Value) -> Result<Axis> {
    let name = tarantula::io::display_name(Some(path), "<stdin>");
    Ok(Axis::from_json(&name, value)?)
}

/// Reads a point table (`x_<unit>,y_<unit>,z_<unit>`).
fn read_points(path: &str) -> Result<Vec<Vector3<f64>>> {
    let hidden = indicatif::ProgressBar::hidden();
    Ok(tarantula::fit::read_sweep(Some(path), None, &hidden)?.points)
}

/// The trunk rectangle through four points: axis files (their fitted points) or one table.
fn fit_trunk(files: &[String]) -> Result<identify::Rectangle> {
    let points: Vec<Vector3<f64>> = if files.len() == 1 {
        read_points(&files[0])?
    } else {
        files
            .iter()
            .map(|f| read_axis(f).map(|a| a.point))
            .collect::<Result<_>>()?
    };
    if points.len() != 4 {
        return Err(Error::input(
            Location::file(files.join(", ")),
            format!(
                "the trunk needs the 4 proximal joint centres (legs 1..4), found {}",
                points.len()
            ),
        )
        .into());
    }
    identify::fit_rectangle(&[points[0], points[1], points[2], points[3]])
        .context("trunk rectangle")
}
