//! Tables of the wheeled base, streamed row by row: twists -> wheel commands ([`commands`]),
//! wheel commands -> twists ([`twists`]), either -> poses ([`odometry`]), and a joint table ->
//! the base's geometry, ranks and ICR per row ([`sweep`]).

use super::base::Base;
use super::constraints::{self, Icr};
use super::odometry::Pose;
use super::swerve::{self, Command, Twist};
use crate::error::{Error, Location, Result};
use crate::io::{
    Column, ROWS_PER_BLOCK, Row, RowBuffer, RowKey, TableReader, TableWriter, par_tasks,
    stream_blocks,
};
use crate::joint_table::{JointColumns, outside_limits};
use crate::model::Model;
use crate::units::{Quantity, to_deg};

/// Global index of leg `l`'s steering joint: its last joint (as [`Base::from_model`] checks).
pub fn steer_index(model: &Model, l: usize) -> usize {
    model.leg_offset(l) + model.legs[l].joints.len() - 1
}

/// Each wheel's steering joint value in the configuration `q` (rad).
pub fn steer_joints(model: &Model, q: &[f64]) -> Vec<f64> {
    (0..model.legs.len())
        .map(|l| q[steer_index(model, l)])
        .collect()
}

/// Each wheel's steering joint name, `<leg>.<joint>`.
fn steer_names(model: &Model) -> Vec<String> {
    let names = model.joint_names();
    (0..model.legs.len())
        .map(|l| names[steer_index(model, l)].clone())
        .collect()
}

/// The wheel headings of coordinated steering about the ICR `icr` (m, base frame): each wheel
/// rolls at right angles to the line from the ICR; a wheel on the ICR keeps the heading of its
/// `current` steering joint value.
pub fn headings_from_icr(base: &Base, icr: [f64; 2], current: &[f64]) -> Vec<f64> {
    base.wheels
        .iter()
        .zip(current)
        .map(|(w, &q)| {
            let (dx, dy) = (w.x - icr[0], w.y - icr[1]);
            if dx.hypot(dy) <= 1e-12 * w.l.max(1.0) {
                w.steering.heading(q)
            } else {
                (-dx).atan2(dy)
            }
        })
        .collect()
}

/// The wheel headings of steering angles `beta` (Siegwart's convention, rad).
pub fn headings_from_betas(base: &Base, beta: &[f64]) -> Vec<f64> {
    base.wheels
        .iter()
        .zip(beta)
        .map(|(w, &b)| super::base::heading(w.gamma, b))
        .collect()
}

/// The wheel headings of steering joint values `q` (rad), one per wheel.
pub fn headings_from_joints(base: &Base, q: &[f64]) -> Vec<f64> {
    base.wheels
        .iter()
        .zip(q)
        .map(|(w, &q)| w.steering.heading(q))
        .collect()
}

/// How the wheels are steered, one value per wheel where there are values.
#[derive(Debug, Clone, PartialEq)]
pub enum Steering {
    /// Wheel headings (rad, base frame, counter-clockwise from x).
    Headings(Vec<f64>),
    /// Steering angles beta (rad, Siegwart's convention).
    Betas(Vec<f64>),
    /// Steering joint values (rad).
    Joints(Vec<f64>),
    /// Coordinated steering about this ICR (m, base frame).
    Icr([f64; 2]),
}

/// The wheel headings of a steering; `current` holds the steering joint values of the
/// configuration (for the wheels on an ICR).
pub fn headings(base: &Base, steering: &Steering, current: &[f64]) -> Vec<f64> {
    match steering {
        Steering::Headings(h) => h.clone(),
        Steering::Betas(beta) => headings_from_betas(base, beta),
        Steering::Joints(q) => headings_from_joints(base, q),
        Steering::Icr(icr) => headings_from_icr(base, *icr, current),
    }
}

/// Each wheel's steering joint value for its heading, nearest its `current` one (`None` where
/// the limits reach neither the heading nor its reverse).
pub fn joints_for_headings(base: &Base, headings: &[f64], current: &[f64]) -> Vec<Option<f64>> {
    base.wheels
        .iter()
        .zip(headings)
        .zip(current)
        .map(|((w, &h), &q)| w.steering.joint(h, q))
        .collect()
}

/// Columns of a twist table.
pub struct TwistColumns {
    vx: Column,
    vy: Column,
    omega: Column,
}

impl TwistColumns {
    /// Binds `vx`, `vy` and `omega` (any velocity units).
    pub fn bind(t: &TableReader) -> Result<Self> {
        Ok(TwistColumns {
            vx: t.require_quantity("vx", Quantity::LinearVelocity)?,
            vy: t.require_quantity("vy", Quantity::LinearVelocity)?,
            omega: t.require_quantity("omega", Quantity::AngularVelocity)?,
        })
    }

    /// The twist of `row`.
    pub fn read(&self, row: &Row) -> Result<Twist> {
        Ok(Twist {
            vx: row.value(&self.vx)?,
            vy: row.value(&self.vy)?,
            omega: row.value(&self.omega)?,
        })
    }
}

/// Columns of a wheel-command table: per wheel the steering joint and the wheel rate or speed.
pub struct CommandColumns {
    steer: Vec<Column>,
    rate: Vec<(Column, f64)>,
}

impl CommandColumns {
    /// Binds each wheel's steering joint and its `<leg>.phi_dot` rate or `<leg>.speed`.
    pub fn bind(t: &TableReader, model: &Model, base: &Base) -> Result<Self> {
        check_wheel_names(t, model)?;
        let mut steer = Vec::new();
        let mut rate = Vec::new();
        for (leg, name) in model.legs.iter().zip(steer_names(model)) {
            steer.push(t.require_quantity(&name, Quantity::Angle)?);
            let phi = format!("{}.phi_dot", leg.name);
            let r = match t.quantity(&phi, Quantity::AngularVelocity)? {
                Some(c) => (c, base.radius),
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
    pub fn read(
        &self,
        t: &TableReader,
        model: &Model,
        base: &Base,
        out: &mut [Command],
    ) -> Result<()> {
        for (l, (((c, w), s), (r, k))) in out
            .iter_mut()
            .zip(&base.wheels)
            .zip(&self.steer)
            .zip(&self.rate)
            .enumerate()
        {
            let q = t.value(s)?;
            let j = steer_index(model, l);
            if !model.joint(j).within_limits(q) {
                return Err(Error::input(
                    t.location().at_field(s.header.clone()),
                    outside_limits(model, j, q),
                ));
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
            ));
        }
    }
    Ok(())
}

/// How [`commands`] turns twists into wheel commands.
pub struct Steer {
    /// Centre of rotation `x, y` (m, base frame) the twists turn about.
    pub centre: [f64; 2],
    /// Scale all wheel speeds so that none exceeds this (m/s).
    pub max_speed: Option<f64>,
}

/// Twist table -> wheel-command table (per wheel its steering joint, wheel rate and speed),
/// the optional `t_s` column passed through; the steering starts from configuration `q`'s.
/// Per block the twists are parsed and the commands formatted in parallel, the steering
/// followed in row order.
pub fn commands(
    table: &mut TableReader,
    out: &mut TableWriter,
    model: &Model,
    q: &[f64],
    base: &Base,
    steer: &Steer,
) -> Result<()> {
    let cols = TwistColumns::bind(table)?;
    let time = table.quantity("t", Quantity::Time)?;
    let mut header: Vec<String> = time.iter().map(|_| "t_s".to_string()).collect();
    for (leg, name) in model.legs.iter().zip(steer_names(model)) {
        header.push(format!("{name}_deg"));
        header.push(format!("{}.phi_dot_deg_s", leg.name));
        header.push(format!("{}.speed_m_s", leg.name));
    }
    out.header(&header)?;
    let n = base.len();
    let fields = header.len();
    let mut joints = steer_joints(model, q);
    let rate = to_deg(1.0) / base.radius;
    let (mut twists, mut times, mut commands) = (Vec::new(), Vec::new(), Vec::new());
    stream_blocks(
        table,
        out,
        ROWS_PER_BLOCK,
        |rows| -> Result<Vec<RowBuffer>> {
            let parsed = par_tasks(rows, |_, rows| {
                rows.iter()
                    .map(|row| {
                        let t = match &time {
                            Some(c) => row.value(c)?,
                            None => 0.0,
                        };
                        Ok((cols.read(row)?, t))
                    })
                    .collect::<Result<Vec<_>>>()
            })?;
            (twists, times) = parsed.into_iter().flatten().unzip();
            commands.resize(rows.len() * n, Command::default());
            swerve::commands(
                base,
                &twists,
                steer.centre,
                steer.max_speed,
                &mut joints,
                &mut commands,
            )
            .map_err(|(row, k)| {
                Error::input(
                    rows[row].location(),
                    format!(
                        "{}: the steering limits reach neither the wheel's heading nor its reverse",
                        base.wheels[k].name
                    ),
                )
            })?;
            par_tasks(rows, |first, rows| {
                let mut buf = RowBuffer::for_numbers(rows.len(), fields);
                for (i, t) in (first..first + rows.len()).zip(&times[first..]) {
                    if time.is_some() {
                        buf.number(*t);
                    }
                    for c in &commands[i * n..(i + 1) * n] {
                        buf.number(to_deg(c.heading));
                        buf.number(c.speed * rate);
                        buf.number(c.speed);
                    }
                    buf.end_row();
                }
                Ok(buf)
            })
        },
    )?;
    Ok(())
}

/// Wheel-command table -> least-squares twist table with the slip residual, the optional
/// `t_s` column passed through.
pub fn twists(
    table: &mut TableReader,
    out: &mut TableWriter,
    model: &Model,
    base: &Base,
) -> Result<()> {
    let cols = CommandColumns::bind(table, model, base)?;
    let time = table.quantity("t", Quantity::Time)?;
    let mut header: Vec<&str> = time.iter().map(|_| "t_s").collect();
    header.extend(["vx_m_s", "vy_m_s", "omega_deg_s", "residual_m_s"]);
    out.header(&header)?;
    let mut commands = vec![Command::default(); base.len()];
    while table.next_record()? {
        cols.read(table, model, base, &mut commands)?;
        let (t, residual) = swerve::forward(base, &commands);
        if let Some(c) = &time {
            out.number(table.value(c)?)?;
        }
        for v in [t.vx, t.vy, to_deg(t.omega), residual] {
            out.number(v)?;
        }
        out.end_row()?;
    }
    Ok(())
}

/// What an odometry table gives: body twists, or wheel commands to turn into twists.
enum Source {
    Twists(TwistColumns),
    Commands(CommandColumns),
}

/// Twist or wheel-command table with `t_s` -> pose table (`t_s, x_m, y_m, heading_deg`) from
/// `start`, each row's twist held until the next row's time.
pub fn odometry(
    table: &mut TableReader,
    out: &mut TableWriter,
    model: &Model,
    base: &Base,
    start: Pose,
) -> Result<()> {
    let time = table.require_quantity("t", Quantity::Time)?;
    let source = match table.quantity("vx", Quantity::LinearVelocity)? {
        Some(_) => Source::Twists(TwistColumns::bind(table)?),
        None => Source::Commands(CommandColumns::bind(table, model, base)?),
    };
    out.header(&["t_s", "x_m", "y_m", "heading_deg"])?;
    let mut pose = start;
    let mut commands = vec![Command::default(); base.len()];
    let mut last: Option<(f64, Twist)> = None;
    while table.next_record()? {
        let t = table.value(&time)?;
        let twist = match &source {
            Source::Twists(c) => c.read(&table.row())?,
            Source::Commands(c) => {
                c.read(table, model, base, &mut commands)?;
                swerve::forward(base, &commands).0
            }
        };
        if let Some((t0, held)) = last {
            if t < t0 {
                return Err(Error::input(
                    table.location().at_field(time.header.clone()),
                    format!("time goes backwards: {t} s after {t0} s"),
                ));
            }
            pose = pose.step(held, t - t0);
        }
        for v in [t, pose.x, pose.y, to_deg(pose.heading)] {
            out.number(v)?;
        }
        out.end_row()?;
        last = Some((t, twist));
    }
    Ok(())
}

/// Puts the model file's name on an error about the model's data (the wheel radius).
pub fn name_model(e: Error, file: &str) -> Error {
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

/// Joint table -> per row: the base centre, each wheel's polar position and steering angle,
/// the constraint ranks, the singular values of `C_s` and the ICR (blank when there is no
/// single point); the row key passed through. `model_file` names the model in errors about
/// its data; `rank_tol` is relative to the largest singular value.
pub fn sweep(
    table: &mut TableReader,
    out: &mut TableWriter,
    model: &Model,
    model_file: &str,
    constrained: bool,
    psi: f64,
    rank_tol: f64,
) -> Result<()> {
    let legs: Vec<usize> = (0..model.legs.len()).collect();
    let columns = JointColumns::bind(table, model, &legs, constrained)?;
    let key = RowKey::find(table)?;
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
    out.header(&header)?;
    let mut q = vec![0.0; model.joint_count()];
    while table.next_record()? {
        columns.read(table, model, psi, &mut q)?;
        columns.check_limits(&table.row(), model, &q)?;
        let b = Base::from_model(model, &q).map_err(|e| name_model(e, model_file))?;
        let headings = headings_from_joints(&b, &steer_joints(model, &q));
        let beta = constraints::betas_from_headings(&b, &headings);
        let an = constraints::analyze(&b, &beta, rank_tol);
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
    Ok(())
}
