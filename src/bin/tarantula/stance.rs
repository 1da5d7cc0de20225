//! `tarantula stance`: the best stance of the robot on a drain or terrain cross-section.

use anyhow::Result;
use clap::{Parser, ValueEnum};
use serde_json::{Value, json};
use tarantula::cli::{ModelArg, parse_drain, positive, usage};
use tarantula::io::{TableReader, TableWriter, write_json};
use tarantula::joint_table::{JointColumns, joint_header, joint_to_default_unit};
use tarantula::model::Model;
use tarantula::stance::profile::Profile;
use tarantula::stance::{Objective, Options, Planner, REASONS, reconfigure};
use tarantula::units::{deg, to_deg};

/// Plan the stance on a cross-section: the trunk level, every wheel on a pavement with its
/// steering axis normal to it, the legs' coupling and every joint limit kept, best for the
/// objective. Writes `tarantula-stance/1` JSON: per leg the joint values, the contact point
/// and its pavement, the trunk's position, clearance and margins, and why other stances were
/// rejected.
#[derive(Parser)]
pub struct Args {
    #[command(flatten)]
    model: ModelArg,
    /// The paper's drain `W,w,h` in m (walls, channel, depth), with --psi-deg (no default: this
    /// or --profile).
    #[arg(long, value_name = "W,w,h", conflicts_with = "profile")]
    drain_m: Option<String>,
    /// Pavement inclination psi (deg) of the drain, positive sloping down to the channel.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    psi_deg: f64,
    /// A cross-section polyline (CSV: `x_<unit>` or `y_<unit>`, and `z_<unit>`, left to right;
    /// no default: this or --drain-m).
    #[arg(long)]
    profile: Option<String>,
    /// Height the trunk must stay below (m; default: the drain's depth, none for a profile).
    #[arg(long, allow_negative_numbers = true)]
    ceiling_m: Option<f64>,
    /// Segments steeper than this are walls, not pavements (deg).
    #[arg(long, default_value_t = 45.0)]
    max_slope_deg: f64,
    /// What the best stance maximises.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Clearance)]
    objective: ObjectiveArg,
    /// Least clearance between the trunk and the profile (m).
    #[arg(long, default_value_t = 0.0)]
    min_clearance_m: f64,
    /// Least distance of each wheel from the ends of its pavement (m).
    #[arg(long, default_value_t = 0.0)]
    min_margin_m: f64,
    /// Output JSON; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Also write the stance as a one-row joint table (CSV that `fk` reads; `--row`, its
    /// former name, still works).
    #[arg(long = "joint-table", alias = "row", value_name = "FILE")]
    row: Option<String>,
    /// A joint table whose first row is the current configuration (default: none): plan the quintic
    /// reconfiguration from it to the stance.
    #[arg(long)]
    from: Option<String>,
    /// Duration of the reconfiguration (s).
    #[arg(long, default_value_t = 5.0, requires = "from")]
    duration_s: f64,
    /// Sample rate of the reconfiguration (Hz).
    #[arg(long, default_value_t = 20.0, requires = "from")]
    rate_hz: f64,
    /// Also write the reconfiguration's joint table (with --from).
    #[arg(long, requires = "from")]
    trajectory: Option<String>,
}

#[derive(Clone, Copy, ValueEnum)]
enum ObjectiveArg {
    /// The most clearance between the trunk and the profile.
    Clearance,
    /// The wheels farthest from the ends of their pavements.
    Margin,
    /// The lowest trunk (with at least --min-clearance-m).
    Low,
}

pub fn run(args: Args) -> Result<()> {
    positive("--duration-s", args.duration_s)?;
    positive("--rate-hz", args.rate_hz)?;
    let model = args.model.load()?;
    let max_slope = deg(args.max_slope_deg);
    let (mut profile, source) = match (&args.drain_m, &args.profile) {
        (Some(d), None) => {
            let drain = parse_drain(d)?;
            let p = Profile::drain(&drain, deg(args.psi_deg))?;
            (p, json!({"drain": drain, "psi_deg": args.psi_deg}))
        }
        (None, Some(path)) => {
            if args.psi_deg != 0.0 {
                return Err(usage(
                    "--psi-deg is the drain's inclination: a profile carries its own slopes",
                ));
            }
            (
                Profile::read(path, max_slope, args.ceiling_m)?,
                json!({"file": path}),
            )
        }
        _ => return Err(usage("give --drain-m W,w,h or --profile FILE")),
    };
    if let Some(c) = args.ceiling_m {
        profile.ceiling = Some(c);
    }
    let options = Options {
        objective: match args.objective {
            ObjectiveArg::Clearance => Objective::Clearance,
            ObjectiveArg::Margin => Objective::Margin,
            ObjectiveArg::Low => Objective::Low,
        },
        min_clearance: args.min_clearance_m,
        min_margin: args.min_margin_m,
    };
    let from = args
        .from
        .as_deref()
        .map(|f| read_from(&model, f))
        .transpose()?;
    let planner = Planner::new(&model)?;
    let (stance, rejected) = match planner.plan(&profile, &options) {
        Ok(v) => v,
        Err((miss, _)) => anyhow::bail!(
            "no stance stands on this profile within the joint limits: the closest miss is {:.4} m ({})",
            miss.distance,
            miss.what
        ),
    };
    let (contact_error, axis_error) = planner.check(&profile, &stance);
    let names = model.joint_names();
    let mut doc = json!({
        "format": "tarantula-stance/1",
        "model": model.name,
        "profile": {
            "source": source,
            "points_m": profile.points.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
            "pavement": profile.pavement,
            "ceiling_m": profile.ceiling,
        },
        "objective": {
            "name": options.objective.name(),
            "maximises": options.objective.statement(),
            "subject_to": "the trunk level, every wheel on a pavement with its steering axis normal to it, the legs' coupling and every joint limit",
            "min_clearance_m": options.min_clearance,
            "min_margin_m": options.min_margin,
        },
        "trunk": {
            "x_m": stance.trunk.x,
            "z_m": stance.trunk.y,
            "half_breadth_m": planner.half_breadth(),
            "clearance_m": stance.clearance,
            "height_margin_m": stance.height_margin,
        },
        "width_margin_m": stance.width_margin,
        "legs": model.legs.iter().zip(&stance.legs).enumerate().map(|(l, (leg, ls))| {
            let o = model.leg_offset(l);
            json!({
                "name": leg.name,
                "joints": joints_json(&model, o..o + ls.q.len(), &stance.q),
                "contact_m": [ls.contact.x, ls.contact.y],
                "pavement_segment": ls.segment,
                "pavement_deg": to_deg(ls.slope),
                "width_margin_m": ls.margin,
            })
        }).collect::<Vec<_>>(),
        "joints": joints_json(&model, 0..names.len(), &stance.q),
        "check": {
            "contact_error_m": contact_error,
            "axis_error_deg": to_deg(axis_error),
        },
        "searched": rejected.searched,
        "rejected": REASONS.iter().zip(rejected.counts).filter(|(_, n)| *n > 0).map(|((reason, why), n)| {
            json!({"reason": reason, "candidates": n, "why": why})
        }).collect::<Vec<_>>(),
    });
    if let Some(from) = from {
        let r = reconfigure(&model, &from, &stance.q, args.duration_s, args.rate_hz)?;
        doc["reconfiguration"] = json!({
            "from": args.from,
            "duration_s": args.duration_s,
            "samples": r.samples.len(),
            "within_limits": r.violation.is_none(),
            "first_violation": r.violation.map(|(t, j)| json!({"t_s": t, "joint": names[j]})),
        });
        if let Some(path) = &args.trajectory {
            let rows = r.samples.iter().map(|(t, q)| (Some(*t), &q[..]));
            write_joint_rows(&model, path, rows)?;
        }
    }
    if let Some(path) = &args.row {
        write_joint_rows(&model, path, std::iter::once((None, &stance.q[..])))?;
    }
    write_json(args.output.as_deref(), &doc)?;
    Ok(())
}

/// Joint values by their column names (deg, m).
fn joints_json(model: &Model, joints: std::ops::Range<usize>, q: &[f64]) -> Value {
    Value::Object(
        joints
            .map(|j| {
                (
                    joint_header(model, j),
                    json!(joint_to_default_unit(model, j, q[j])),
                )
            })
            .collect(),
    )
}

/// A joint table of every joint of the model, with a `t_s` column first when the rows have
/// times.
fn write_joint_rows<'a>(
    model: &Model,
    path: &str,
    rows: impl Iterator<Item = (Option<f64>, &'a [f64])>,
) -> Result<()> {
    let mut rows = rows.peekable();
    let timed = rows.peek().is_some_and(|(t, _)| t.is_some());
    let mut out = TableWriter::create(Some(path))?;
    let mut header: Vec<String> = timed.then(|| "t_s".to_string()).into_iter().collect();
    header.extend((0..model.joint_count()).map(|j| joint_header(model, j)));
    out.header(&header)?;
    for (t, q) in rows {
        if let Some(t) = t {
            out.number(t)?;
        }
        for (j, &v) in q.iter().enumerate() {
            out.number(joint_to_default_unit(model, j, v))?;
        }
        out.end_row()?;
    }
    out.finish()?;
    Ok(())
}

/// The first row of a joint table giving every joint of the model.
fn read_from(model: &Model, path: &str) -> Result<Vec<f64>> {
    let mut table = TableReader::open(Some(path))?;
    let legs: Vec<usize> = (0..model.legs.len()).collect();
    let columns = JointColumns::bind(&table, model, &legs, false)?;
    if !table.next_record()? {
        anyhow::bail!("{path}: the table has no row (the current configuration)");
    }
    let mut q = vec![0.0; model.joint_count()];
    columns.read(&table, model, 0.0, &mut q)?;
    Ok(q)
}
