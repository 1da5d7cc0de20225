//! `tarantula maneuverability`: the wheeled base of a leg configuration — constraint ranks and
//! ICR (`analyze`, `sweep`), body twist <-> wheel commands (`ik`, `fk`), dead reckoning
//! (`odometry`).

use crate::common::{ModelArg, constraints_apply, number_list, usage};
use anyhow::Result;
use clap::{Parser, Subcommand};
use rayon::prelude::*;
use tarantula::error::{Error, Location};
use tarantula::io::{
    Column, Row, RowBuffer, RowKey, TableReader, TableWriter, stream_blocks, write_json,
};
use tarantula::joint_table::{JointColumns, outside_limits};
use tarantula::model::Model;
use tarantula::units::{Quantity, deg, to_deg};
use tarantula::wheels::config::{self, Settings};
use tarantula::wheels::constraints::{self, Icr};
use tarantula::wheels::swerve::{self, Command, Twist};
use tarantula::wheels::{Base, Pose, base, report};

/// Wheel kinematics of the four-wheel-steer base of a leg configuration.
#[derive(Parser)]
pub struct Args {
    #[command(subcommand)]
    command: Sub,
}

#[derive(Subcommand)]
enum Sub {
    /// Contact points, constraint matrices, ranks, ICR and verdict for one steering (JSON).
    Analyze(AnalyzeArgs),
    /// Twist table (t_s, vx_m_s, vy_m_s, omega_deg_s) -> wheel-command table, streaming.
    Ik(IkArgs),
    /// Wheel-command table -> least-squares twist table with the slip residual, streaming.
    Fk(FkArgs),
    /// Twist or wheel-command table -> pose table (t_s, x_m, y_m, heading_deg), streaming.
    Odometry(OdometryArgs),
    /// Joint table -> per row: wheel polar positions, steering angles, ranks and ICR.
    Sweep(SweepArgs),
}

/// The leg configuration: flags (with the model's constraints), or one row of a joint table.
#[derive(clap::Args)]
struct ConfigArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Proximal joint angle theta1 (deg) of every leg it is independent for (Eq. 4 sets the
    /// rest; default 0).
    #[arg(long, allow_negative_numbers = true)]
    theta1_deg: Option<f64>,
    /// Prismatic stroke b2 (m) of every leg (default 0).
    #[arg(long, allow_negative_numbers = true)]
    b2_m: Option<f64>,
    /// Pavement inclination psi (deg) for the ground constraint (Eq. 5).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    psi_deg: f64,
    /// Any joint by name and unit, e.g. `leg2.b2_mm=300` (repeatable).
    #[arg(long = "joint", value_name = "LEG.JOINT_UNIT=VALUE")]
    joints: Vec<String>,
    /// Apply the model's constraints: they set the coupled joints (the default).
    #[arg(long, conflicts_with = "unconstrained")]
    constrained: bool,
    /// Do not apply the model's constraints: every joint as given (default 0).
    #[arg(long)]
    unconstrained: bool,
    /// Take the configuration from a joint table instead (every independent joint as a column;
    /// default: the flags above).
    #[arg(long, conflicts_with_all = ["theta1_deg", "b2_m", "joints"])]
    config: Option<String>,
    /// Data row of --config to use (1 = first row after the header).
    #[arg(long, default_value_t = 1, requires = "config", value_parser = clap::value_parser!(u64).range(1..))]
    row: u64,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(clap::Args)]
struct AnalyzeArgs {
    #[command(flatten)]
    config: ConfigArgs,
    /// Wheel headings (deg, base frame, counter-clockwise from x): one for all wheels or one
    /// each (default: the steering of the configuration, as --steer-deg).
    #[arg(long, allow_negative_numbers = true, group = "steer")]
    heading_deg: Option<String>,
    /// Steering angles beta (deg, Siegwart's convention): one for all wheels or one each
    /// (default: the steering of the configuration, as --steer-deg).
    #[arg(long, allow_negative_numbers = true, group = "steer")]
    beta_deg: Option<String>,
    /// Steering joint values (deg): one for all wheels or one each (default: the configuration's).
    #[arg(long, allow_negative_numbers = true, group = "steer")]
    steer_deg: Option<String>,
    /// Coordinated steering about this ICR `x,y` (m, base frame; default: the steering of the
    /// configuration, as --steer-deg).
    #[arg(long, allow_negative_numbers = true, group = "steer")]
    icr_m: Option<String>,
    /// Rank tolerance, relative to the largest singular value.
    #[arg(long, default_value_t = 1e-9)]
    rank_tol: f64,
    /// Output report (JSON); stdout by default.
    #[arg(long, short)]
    output: Option<String>,
}

#[derive(clap::Args)]
struct IkArgs {
    #[command(flatten)]
    config: ConfigArgs,
    /// Twist table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output wheel-command table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Centre of rotation `x,y` (m, base frame) the twist turns about (default: 0,0).
    #[arg(long, allow_negative_numbers = true)]
    centre_m: Option<String>,
    /// Desaturate: scale all wheel speeds so that none exceeds this (m/s; default: no limit).
    #[arg(long)]
    max_speed_m_s: Option<f64>,
}

#[derive(clap::Args)]
struct FkArgs {
    #[command(flatten)]
    config: ConfigArgs,
    /// Wheel-command table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output twist table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
}

#[derive(clap::Args)]
struct OdometryArgs {
    #[command(flatten)]
    config: ConfigArgs,
    /// Twist or wheel-command table with `t_s` (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output pose table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Start pose `x_m,y_m,heading_deg` in the inertial frame.
    #[arg(long, allow_negative_numbers = true, default_value = "0,0,0")]
    start: String,
}

#[derive(clap::Args)]
struct SweepArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Joint table (CSV), every independent joint (steering included) as a column.
    input: Option<String>,
    /// Output table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Read only the independent joints; the model's constraints set the rest (the default).
    #[arg(long, conflicts_with = "unconstrained")]
    constrained: bool,
    /// Read every joint; do not apply the model's constraints.
    #[arg(long)]
    unconstrained: bool,
    /// Pavement inclination psi (deg) for the ground constraint.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    psi_deg: f64,
    /// Rank tolerance, relative to the largest singular value.
    #[arg(long, default_value_t = 1e-9)]
    rank_tol: f64,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        Sub::Analyze(a) => analyze(a),
        Sub::Ik(a) => ik(a),
        Sub::Fk(a) => fk(a),
        Sub::Odometry(a) => odometry(a),
        Sub::Sweep(a) => sweep(a),
    }
}

/// A loaded model, its configuration and base.
struct Setup {
    model: Model,
    q: Vec<f64>,
    psi: f64,
    base: Base,
}

impl Setup {
    fn load(c: &ConfigArgs) -> Result<Setup> {
        let constrained = constraints_apply(c.constrained, c.unconstrained, true);
        check_psi(c.psi_deg, constrained)?;
        let model = c.model.load()?;
        let psi = deg(c.psi_deg);
        let q = match &c.config {
            Some(path) => table_row(&model, path, c.row, constrained, psi)?,
            None => config::resolve(
                &model,
                &Settings {
                    theta1: c.theta1_deg.map(deg),
                    b2: c.b2_m,
                    psi,
                    joints: c.joints.clone(),
                    constrained,
                },
            )?,
        };
        let base = Base::from_model(&model, &q).map_err(|e| name_model(e, &c.model.model))?;
        Ok(Setup {
            model,
            q,
            psi,
            base,
        })
    }

    /// Each wheel's steering joint value in the configuration (rad).
    fn steer_joints(&self) -> Vec<f64> {
        (0..self.model.legs.len())
            .map(|l| self.q[steer_index(&self.model, l)])
            .collect()
    }

    /// Header prefix `<leg>.` and steering joint name of each wheel.
    fn steer_names(&self) -> Vec<String> {
        let names = self.model.joint_names();
        (0..self.model.legs.len())
            .map(|l| names[steer_index(&self.model, l)].clone())
            .collect()
    }
}

/// Refuses a pavement inclination: at psi != 0 the legs tilt the steering axes away from the
/// trunk's vertical, and the planar wheel model (steering about vertical axes, wheels rolling
/// in the trunk plane) would give headings and cross-slope speeds off by up to a degree or so
/// and a factor cos psi, without a word.
fn check_psi(psi_deg: f64, constrained: bool) -> Result<()> {
    if !constrained && psi_deg != 0.0 {
        return Err(usage(
            "--psi-deg applies to the ground constraint: drop --unconstrained",
        ));
    }
    if psi_deg != 0.0 {
        return Err(usage(format!(
            "--psi-deg {psi_deg}: the wheel model is planar (vertical steering axes), which they are only at psi 0; on sloped pavements it would misstate headings and speeds"
        )));
    }
    Ok(())
}

/// Global index of leg `l`'s steering joint: its last joint (as `Base::from_model` checks).
fn steer_index(model: &Model, l: usize) -> usize {
    model.leg_offset(l) + model.legs[l].joints.len() - 1
}

/// Puts the model file's name on an error about the model's data (the wheel radius).
fn name_model(e: Error, file: &str) -> Error {
    match e {
        Error::Input { location, message } if location.file.is_none() => Error::input(
            Location {
                file: Some(file.to_string()),
                ..location
            },
            message,
        ),
        other => other,
    }
}

/// The joint vector of data row `row` of a joint table.
fn table_row(model: &Model, path: &str, row: u64, constrained: bool, psi: f64) -> Result<Vec<f64>> {
    let mut table = TableReader::open(Some(path))?;
    let legs: Vec<usize> = (0..model.legs.len()).collect();
    let columns = JointColumns::bind(&table, model, &legs, constrained)?;
    let mut q = vec![0.0; model.joint_count()];
    for _ in 0..row {
        if !table.next_record()? {
            return Err(Error::input(
                Location::file(table.name()),
                format!("--row {row}: the table has fewer data rows"),
            )
            .into());
        }
    }
    columns.read(&table, model, psi, &mut q)?;
    columns.check_limits(&table.row(), model, &q)?;
    Ok(q)
}

/// Comma-separated finite numbers given to `flag`: a usage error otherwise.
fn numbers(text: &str, flag: &str) -> Result<Vec<f64>> {
    number_list(text).map_err(|s| {
        usage(format!(
            "{flag}: expected a finite number, found '{}'",
            s.trim()
        ))
    })
}

/// A value per wheel: one value for all `n` wheels, or `n` comma-separated ones.
fn list(text: &str, n: usize, flag: &str) -> Result<Vec<f64>> {
    let v = numbers(text, flag)?;
    match v.len() {
        1 => Ok(vec![v[0]; n]),
        k if k == n => Ok(v),
        k => Err(usage(format!(
            "{flag}: {k} values for {n} wheels: give one value for all or one per wheel"
        ))),
    }
}

/// Exactly `n` comma-separated numbers (a point, a pose).
fn tuple(text: &str, n: usize, flag: &str, what: &str) -> Result<Vec<f64>> {
    let v = numbers(text, flag)?;
    if v.len() != n {
        return Err(usage(format!(
            "{flag}: expected {what}, found {} numbers",
            v.len()
        )));
    }
    Ok(v)
}

fn analyze(a: AnalyzeArgs) -> Result<()> {
    if !(a.rank_tol > 0.0 && a.rank_tol < 1.0) {
        return Err(usage("--rank-tol must be between 0 and 1"));
    }
    let s = Setup::load(&a.config)?;
    let n = s.base.len();
    let current = s.steer_joints();
    let headings: Vec<f64> = if let Some(t) = &a.heading_deg {
        list(t, n, "--heading-deg")?.into_iter().map(deg).collect()
    } else if let Some(t) = &a.beta_deg {
        let b = list(t, n, "--beta-deg")?;
        s.base
            .wheels
            .iter()
            .zip(b)
            .map(|(w, b)| base::heading(w.gamma, deg(b)))
            .collect()
    } else if let Some(t) = &a.icr_m {
        let c = tuple(t, 2, "--icr-m", "x,y")?;
        s.base
            .wheels
            .iter()
            .zip(&current)
            .map(|(w, &q)| {
                let (dx, dy) = (w.x - c[0], w.y - c[1]);
                if dx.hypot(dy) <= 1e-12 * w.l.max(1.0) {
                    w.steering.heading(q)
                } else {
                    (-dx).atan2(dy)
                }
            })
            .collect()
    } else {
        let q = match &a.steer_deg {
            Some(t) => list(t, n, "--steer-deg")?.into_iter().map(deg).collect(),
            None => current.clone(),
        };
        s.base
            .wheels
            .iter()
            .zip(q)
            .map(|(w, q)| w.steering.heading(q))
            .collect()
    };
    let beta = constraints::betas_from_headings(&s.base, &headings);
    let analysis = constraints::analyze(&s.base, &beta, a.rank_tol);
    let joints: Vec<Option<f64>> = s
        .base
        .wheels
        .iter()
        .zip(&headings)
        .zip(&current)
        .map(|((w, &h), &q)| w.steering.joint(h, q))
        .collect();
    let doc = report::report(&s.model, &s.q, s.psi, &s.base, &joints, &analysis);
    write_json(a.output.as_deref(), &doc)?;
    Ok(())
}

/// Columns of a twist table.
struct TwistColumns {
    vx: Column,
    vy: Column,
    omega: Column,
}

impl TwistColumns {
    fn bind(t: &TableReader) -> Result<Self> {
        Ok(TwistColumns {
            vx: t.require_quantity("vx", Quantity::LinearVelocity)?,
            vy: t.require_quantity("vy", Quantity::LinearVelocity)?,
            omega: t.require_quantity("omega", Quantity::AngularVelocity)?,
        })
    }

    fn read(&self, row: &Row) -> Result<Twist, Error> {
        Ok(Twist {
            vx: row.value(&self.vx)?,
            vy: row.value(&self.vy)?,
            omega: row.value(&self.omega)?,
        })
    }
}

/// Columns of a wheel-command table: per wheel the steering joint and the wheel rate or speed.
struct CommandColumns {
    steer: Vec<Column>,
    rate: Vec<(Column, f64)>,
}

impl CommandColumns {
    fn bind(t: &TableReader, s: &Setup) -> Result<Self> {
        let names = s.steer_names();
        check_wheel_names(t, &s.model)?;
        let mut steer = Vec::new();
        let mut rate = Vec::new();
        for (leg, name) in s.model.legs.iter().zip(&names) {
            steer.push(t.require_quantity(name, Quantity::Angle)?);
            let phi = format!("{}.phi_dot", leg.name);
            let r = match t.quantity(&phi, Quantity::AngularVelocity)? {
                Some(c) => (c, s.base.radius),
                None => (
                    t.quantity(&format!("{}.speed", leg.name), Quantity::LinearVelocity)?
                        .ok_or_else(|| {
                            Error::input(
                                Location::file(t.name())
                                    .at_line(1)
                                    .at_field(format!("{phi}_deg_s")),
                                format!(
                                    "missing wheel rate: give {phi}_<deg_s|rad_s> or {}.speed_m_s",
                                    leg.name
                                ),
                            )
                        })?,
                    1.0,
                ),
            };
            rate.push(r);
        }
        Ok(CommandColumns { steer, rate })
    }

    /// Reads the current record's commands; a steering joint outside its limits is an error.
    fn read(&self, t: &TableReader, setup: &Setup, out: &mut [Command]) -> Result<()> {
        for (l, (((c, w), s), (r, k))) in out
            .iter_mut()
            .zip(&setup.base.wheels)
            .zip(&self.steer)
            .zip(&self.rate)
            .enumerate()
        {
            let q = t.value(s)?;
            let j = steer_index(&setup.model, l);
            if !setup.model.joint(j).within_limits(q) {
                return Err(Error::input(
                    t.location().at_field(s.header.clone()),
                    outside_limits(&setup.model, j, q),
                )
                .into());
            }
            c.heading = w.steering.heading(q);
            c.speed = t.value(r)? * k;
        }
        Ok(())
    }
}

/// Rejects wheel columns of wheels the model does not have (a table for another wheel count).
fn check_wheel_names(t: &TableReader, model: &Model) -> Result<()> {
    for h in t.headers() {
        let Some((wheel, rest)) = h.split_once('.') else {
            continue;
        };
        let known = model.legs.iter().any(|l| l.name == wheel);
        let wheel_column = rest.starts_with("phi_dot_")
            || rest.starts_with("speed_")
            || model
                .legs
                .iter()
                .any(|l| rest.starts_with(&format!("{}_", l.joints[l.joints.len() - 1].name)));
        if !known && wheel_column {
            let legs: Vec<&str> = model.legs.iter().map(|l| l.name.as_str()).collect();
            return Err(Error::input(
                Location::file(t.name()).at_line(1).at_field(h.clone()),
                format!(
                    "wheel '{wheel}' is not in the model, which has {} wheels ({})",
                    legs.len(),
                    legs.join(", ")
                ),
            )
            .into());
        }
    }
    Ok(())
}

/// The optional time column.
fn time_column(t: &TableReader) -> Result<Option<Column>> {
    Ok(t.quantity("t", Quantity::Time)?)
}

fn ik(a: IkArgs) -> Result<()> {
    let s = Setup::load(&a.config)?;
    let centre = match &a.centre_m {
        Some(t) => {
            let c = tuple(t, 2, "--centre-m", "x,y")?;
            [c[0], c[1]]
        }
        None => [0.0, 0.0],
    };
    if let Some(m) = a.max_speed_m_s {
        if !(m > 0.0 && m.is_finite()) {
            return Err(usage("--max-speed-m-s must be a positive number"));
        }
    }
    let mut table = TableReader::open(a.input.as_deref())?;
    table.show_progress(a.config.quiet, "maneuverability ik");
    let cols = TwistColumns::bind(&table)?;
    let time = time_column(&table)?;
    let mut header: Vec<String> = time.iter().map(|_| "t_s".to_string()).collect();
    for (leg, steer) in s.model.legs.iter().zip(s.steer_names()) {
        header.push(format!("{steer}_deg"));
        header.push(format!("{}.phi_dot_deg_s", leg.name));
        header.push(format!("{}.speed_m_s", leg.name));
    }
    let mut out = TableWriter::create(a.output.as_deref())?;
    out.header(&header)?;
    let n = s.base.len();
    let fields = header.len();
    let mut joints = s.steer_joints();
    let rate = to_deg(1.0) / s.base.radius;
    // Per block: parse the twists and format the commands in parallel, steer in row order.
    let (mut twists, mut times, mut commands) = (Vec::new(), Vec::new(), Vec::new());
    stream_blocks(
        &mut table,
        &mut out,
        CHUNK,
        |rows| -> Result<Vec<RowBuffer>> {
            twists.resize(rows.len(), Twist::default());
            times.resize(rows.len(), 0.0);
            let parsed: Vec<Result<(), Error>> = rows
                .par_chunks(ROWS_PER_TASK)
                .zip(twists.par_chunks_mut(ROWS_PER_TASK))
                .zip(times.par_chunks_mut(ROWS_PER_TASK))
                .map(|((rows, twists), times)| {
                    for ((row, tw), t) in rows.iter().zip(twists).zip(times) {
                        *tw = cols.read(row)?;
                        if let Some(c) = &time {
                            *t = row.value(c)?;
                        }
                    }
                    Ok(())
                })
                .collect();
            parsed.into_iter().collect::<Result<(), Error>>()?;
            commands.resize(rows.len() * n, Command::default());
            swerve::commands(
                &s.base,
                &twists,
                centre,
                a.max_speed_m_s,
                &mut joints,
                &mut commands,
            )
            .map_err(|(row, k)| {
                Error::input(
                    rows[row].location(),
                    format!(
                        "{}: the steering limits reach neither the wheel's heading nor its reverse",
                        s.base.wheels[k].name
                    ),
                )
            })?;
            Ok(commands
                .par_chunks(ROWS_PER_TASK * n)
                .zip(times.par_chunks(ROWS_PER_TASK))
                .map(|(commands, times)| {
                    let mut buf = RowBuffer::for_numbers(times.len(), fields);
                    for (row, t) in commands.chunks(n).zip(times) {
                        if time.is_some() {
                            buf.number(*t);
                        }
                        for c in row {
                            buf.number(to_deg(c.heading));
                            buf.number(c.speed * rate);
                            buf.number(c.speed);
                        }
                        buf.end_row();
                    }
                    buf
                })
                .collect())
        },
    )?;
    out.finish()?;
    Ok(())
}

/// Rows per parallel task.
const ROWS_PER_TASK: usize = 1 << 11;

/// Rows per chunk of a streamed table.
const CHUNK: usize = 1 << 15;

fn fk(a: FkArgs) -> Result<()> {
    let s = Setup::load(&a.config)?;
    let mut table = TableReader::open(a.input.as_deref())?;
    table.show_progress(a.config.quiet, "maneuverability fk");
    let cols = CommandColumns::bind(&table, &s)?;
    let time = time_column(&table)?;
    let mut header: Vec<&str> = time.iter().map(|_| "t_s").collect();
    header.extend(["vx_m_s", "vy_m_s", "omega_deg_s", "residual_m_s"]);
    let mut out = TableWriter::create(a.output.as_deref())?;
    out.header(&header)?;
    let mut commands = vec![Command::default(); s.base.len()];
    while table.next_record()? {
        cols.read(&table, &s, &mut commands)?;
        let (t, residual) = swerve::forward(&s.base, &commands);
        if let Some(c) = &time {
            out.number(table.value(c)?)?;
        }
        for v in [t.vx, t.vy, to_deg(t.omega), residual] {
            out.number(v)?;
        }
        out.end_row()?;
    }
    out.finish()?;
    Ok(())
}

/// What an odometry table gives: body twists, or wheel commands to turn into twists.
enum Source {
    Twists(TwistColumns),
    Commands(CommandColumns),
}

fn odometry(a: OdometryArgs) -> Result<()> {
    let s = Setup::load(&a.config)?;
    let start = tuple(&a.start, 3, "--start", "x_m,y_m,heading_deg")?;
    let mut pose = Pose {
        x: start[0],
        y: start[1],
        heading: tarantula::units::wrap_pi(deg(start[2])),
    };
    let mut table = TableReader::open(a.input.as_deref())?;
    table.show_progress(a.config.quiet, "odometry");
    let time = table.require_quantity("t", Quantity::Time)?;
    let source = match table.quantity("vx", Quantity::LinearVelocity)? {
        Some(_) => Source::Twists(TwistColumns::bind(&table)?),
        None => Source::Commands(CommandColumns::bind(&table, &s)?),
    };
    let mut out = TableWriter::create(a.output.as_deref())?;
    out.header(&["t_s", "x_m", "y_m", "heading_deg"])?;
    let mut commands = vec![Command::default(); s.base.len()];
    let mut last: Option<(f64, Twist)> = None;
    while table.next_record()? {
        let t = table.value(&time)?;
        let twist = match &source {
            Source::Twists(c) => c.read(&table.row())?,
            Source::Commands(c) => {
                c.read(&table, &s, &mut commands)?;
                swerve::forward(&s.base, &commands).0
            }
        };
        if let Some((t0, held)) = last {
            if t < t0 {
                return Err(Error::input(
                    table.location().at_field(time.header.clone()),
                    format!("time goes backwards: {t} s after {t0} s"),
                )
                .into());
            }
            pose = pose.step(held, t - t0);
        }
        for v in [t, pose.x, pose.y, to_deg(pose.heading)] {
            out.number(v)?;
        }
        out.end_row()?;
        last = Some((t, twist));
    }
    out.finish()?;
    Ok(())
}

fn sweep(a: SweepArgs) -> Result<()> {
    if !(a.rank_tol > 0.0 && a.rank_tol < 1.0) {
        return Err(usage("--rank-tol must be between 0 and 1"));
    }
    let constrained = constraints_apply(a.constrained, a.unconstrained, true);
    check_psi(a.psi_deg, constrained)?;
    let model = a.model.load()?;
    let psi = deg(a.psi_deg);
    let mut table = TableReader::open(a.input.as_deref())?;
    table.show_progress(a.quiet, "sweep");
    let legs: Vec<usize> = (0..model.legs.len()).collect();
    let columns = JointColumns::bind(&table, &model, &legs, constrained)?;
    let key = RowKey::find(&table)?;
    let mut header: Vec<String> = key.iter().map(|k| k.header().to_string()).collect();
    header.extend(["centre_x_m".into(), "centre_y_m".into()]);
    for leg in &model.legs {
        for c in ["x_m", "y_m", "l_m", "gamma_deg", "beta_deg"] {
            header.push(format!("{}.{c}", leg.name));
        }
    }
    for c in [
        "rank_j1",
        "rank_c_s",
        "mobility",
        "steerability",
        "maneuverability",
        "c_s_sv1",
        "c_s_sv2",
        "c_s_sv3",
        "icr_x_m",
        "icr_y_m",
    ] {
        header.push(c.into());
    }
    let mut out = TableWriter::create(a.output.as_deref())?;
    out.header(&header)?;
    let mut q = vec![0.0; model.joint_count()];
    while table.next_record()? {
        columns.read(&table, &model, psi, &mut q)?;
        columns.check_limits(&table.row(), &model, &q)?;
        let b = Base::from_model(&model, &q).map_err(|e| name_model(e, &a.model.model))?;
        let headings: Vec<f64> = b
            .wheels
            .iter()
            .enumerate()
            .map(|(l, w)| w.steering.heading(q[steer_index(&model, l)]))
            .collect();
        let beta = constraints::betas_from_headings(&b, &headings);
        let an = constraints::analyze(&b, &beta, a.rank_tol);
        if let Some(k) = &key {
            out.key(k, &table.row())?;
        }
        out.number(b.centre[0])?;
        out.number(b.centre[1])?;
        for (w, &be) in b.wheels.iter().zip(&beta) {
            for v in [w.x, w.y, w.l, to_deg(w.gamma), to_deg(be)] {
                out.number(v)?;
            }
        }
        for v in [
            an.rank_j1,
            an.rank_cs,
            an.mobility,
            an.steerability,
            an.maneuverability,
        ] {
            out.integer(v as i64)?;
        }
        for v in an.sv_cs {
            out.number(v)?;
        }
        match an.icr {
            Some(Icr::Point { x, y }) => {
                out.number(x)?;
                out.number(y)?;
            }
            _ => {
                out.text("")?;
                out.text("")?;
            }
        }
        out.end_row()?;
    }
    out.finish()?;
    Ok(())
}
