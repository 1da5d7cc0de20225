//! `tarantula quintic`: quintic (3-4-5) joint trajectories, sampled at a rate.

use crate::common::{positive, usage};
use anyhow::{Context, Result};
use clap::Parser;
use tarantula::error::{Error, Location};
use tarantula::io::{Column, TableReader, TableWriter, progress};
use tarantula::trajectory::{
    Quintic, State, monotone_via_velocities, sample_count, via_velocities,
};
use tarantula::units::{self, Quantity};

/// Quintic joint trajectories (the paper's Eq. 17), exact for any duration.
///
/// Output: `t_s`, then per joint its position, velocity and acceleration in the unit it was
/// given in: `leg1.theta1_deg, leg1.theta1_deg_s, leg1.theta1_deg_s2` (or `_m`, `_m_s`, `_m_s2`).
/// `tarantula fk` reads the position columns and ignores the rate columns.
#[derive(Parser)]
#[command(group = clap::ArgGroup::new("source").required(true).args(["joint", "via"]))]
pub struct Args {
    /// A joint move `NAME_UNIT=Q0:QF[:V0:VF[:A0:AF]]` (rates per s and per s^2 in the same
    /// unit), or `NAME_UNIT=Q` to hold it; repeat for several joints. Units: m, mm, deg, rad.
    #[arg(long, short = 'j', value_name = "SPEC", requires = "duration_s")]
    joint: Vec<String>,
    /// Duration of the move (s), with --joint (no default: required with --joint).
    #[arg(long)]
    duration_s: Option<f64>,
    /// Via-point table: `t_s` (increasing) and one position column per joint, optionally
    /// velocity columns `<joint column>_s` and acceleration columns `<joint column>_s2` at the
    /// via points (accelerations 0 without).
    #[arg(long, conflicts_with = "joint")]
    via: Option<String>,
    /// Velocity at interior via points without a velocity column: `zero` (stop at each),
    /// `heuristic` (mean of adjacent slopes, zero where the motion reverses; may overshoot,
    /// with a warning) or `monotone` (shape-preserving: no segment leaves its end values).
    #[arg(long, visible_alias = "via-velocities", value_enum, default_value_t = ViaVelocity::Heuristic)]
    via_velocity: ViaVelocity,
    /// Sampling rate (Hz); the end of the trajectory is always sampled.
    #[arg(long, default_value_t = 100.0)]
    rate_hz: f64,
    /// Output table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum ViaVelocity {
    Zero,
    Heuristic,
    Monotone,
}

/// A joint's trajectory: its column header and one segment per interval between knots.
struct JointPath {
    header: String,
    segments: Vec<Quintic>,
}

pub fn run(args: Args) -> Result<()> {
    positive("--rate-hz", args.rate_hz)?;
    let (knots, paths) = match &args.via {
        Some(path) => from_via_table(path, args.via_velocity, args.quiet)?,
        None => from_joint_specs(&args.joint, args.duration_s.unwrap_or(f64::NAN))?,
    };
    let mut header = vec!["t_s".to_string()];
    for p in &paths {
        header.extend([
            p.header.clone(),
            format!("{}_s", p.header),
            format!("{}_s2", p.header),
        ]);
    }
    let mut out = TableWriter::create(args.output.as_deref())?;
    out.header(&header)?;
    let counts: Vec<u64> = knots
        .windows(2)
        .map(|k| sample_count(k[0], k[1], args.rate_hz))
        .collect();
    let bar = progress(counts.iter().sum::<u64>() + 1, args.quiet, "quintic");
    let mut done = 0u64;
    for s in 0..knots.len() - 1 {
        let n = counts[s];
        let last = s + 2 == knots.len();
        for k in 0..n + u64::from(last) {
            done += 1;
            if done % 4096 == 0 {
                bar.set_position(done);
            }
            // Times on the segment's own grid; the final row is exactly the last knot.
            let local = if k == n {
                knots[s + 1] - knots[s]
            } else {
                k as f64 / args.rate_hz
            };
            out.number(knots[s] + local)?;
            for p in &paths {
                let st = p.segments[s].eval(local);
                out.number(st.q)?;
                out.number(st.v)?;
                out.number(st.a)?;
            }
            out.end_row()?;
        }
    }
    bar.finish_and_clear();
    out.finish()?;
    Ok(())
}

/// Warns on stderr when segments of a joint leave the range of their via values by more than
/// 1e-6 of the joint's whole range of via values, naming the worst.
fn warn_overshoot(header: &str, times: &[f64], q: &[f64], segments: &[Quintic]) {
    let span = q.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - q.iter().copied().fold(f64::INFINITY, f64::min);
    let over: Vec<(usize, f64)> = segments
        .iter()
        .map(Quintic::overshoot)
        .enumerate()
        .filter(|&(_, o)| o > 1e-6 * span)
        .collect();
    if let Some(&(i, o)) = over.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
        let unit = units::split(header).map_or("", |(_, u)| u.suffix);
        eprintln!(
            "tarantula: warning: {header}: {} of {} segments leave the range of their via points, by up to {o} {unit} (between t = {} s and {} s); --via-velocity monotone keeps every segment within it",
            over.len(),
            segments.len(),
            times[i],
            times[i + 1]
        );
    }
}

/// Whether two column names `NAME_UNIT` name the same joint (in any units).
fn same_joint(a: &str, b: &str) -> bool {
    let base = |h| units::split(h).map_or(h, |(b, _)| b);
    base(a) == base(b)
}

/// Splits `NAME_UNIT` checking the unit is a position unit with rate units.
fn position_unit(header: &str, loc: impl Fn() -> Location) -> Result<(), Error> {
    match units::split(header) {
        Some((_, u)) if matches!(u.suffix, "m" | "mm" | "deg" | "rad") => Ok(()),
        Some((_, u)) if matches!(u.quantity, Quantity::Length | Quantity::Angle) => {
            Err(Error::input(
                loc(),
                format!(
                    "unit '{}' has no rate unit here: use m, mm, deg or rad",
                    u.suffix
                ),
            ))
        }
        _ => Err(Error::input(
            loc(),
            "expected a joint column name with a position unit, e.g. leg1.theta1_deg or leg1.b2_m",
        )),
    }
}

fn from_joint_specs(specs: &[String], duration: f64) -> Result<(Vec<f64>, Vec<JointPath>)> {
    positive("--duration-s", duration)?;
    let mut paths: Vec<JointPath> = Vec::new();
    for spec in specs {
        let bad = |m: &str| usage(format!("--joint '{spec}': {m}"));
        let (name, values) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected NAME_UNIT=Q0:QF[:V0:VF[:A0:AF]]"))?;
        position_unit(name, Location::default).map_err(|e| match e {
            Error::Input { message, .. } => bad(&format!("'{name}': {message}")),
            other => other.into(),
        })?;
        if let Some(p) = paths.iter().find(|p| same_joint(&p.header, name)) {
            return Err(bad(&format!("joint given twice (also as {})", p.header)));
        }
        let v: Vec<f64> = values
            .split(':')
            .map(|x| {
                tarantula::io::parse_number(x.trim())
                    .ok_or_else(|| bad(&format!("'{x}' is not a finite number")))
            })
            .collect::<Result<_>>()?;
        let (a, b) = match v.as_slice() {
            [q] => (State::rest(*q), State::rest(*q)),
            [q0, qf] => (State::rest(*q0), State::rest(*qf)),
            [q0, qf, v0, vf] => (
                State {
                    q: *q0,
                    v: *v0,
                    a: 0.0,
                },
                State {
                    q: *qf,
                    v: *vf,
                    a: 0.0,
                },
            ),
            [q0, qf, v0, vf, a0, af] => (
                State {
                    q: *q0,
                    v: *v0,
                    a: *a0,
                },
                State {
                    q: *qf,
                    v: *vf,
                    a: *af,
                },
            ),
            _ => return Err(bad("expected 1, 2, 4 or 6 numbers separated by ':'")),
        };
        paths.push(JointPath {
            header: name.to_string(),
            segments: vec![Quintic::new(a, b, duration)?],
        });
    }
    Ok((vec![0.0, duration], paths))
}

fn from_via_table(
    path: &str,
    mode: ViaVelocity,
    quiet: bool,
) -> Result<(Vec<f64>, Vec<JointPath>)> {
    let mut table = TableReader::open(Some(path))?;
    let time = table.require_quantity("t", Quantity::Time)?;
    let headers = table.headers();
    let mut joints = Vec::new();
    for (i, h) in headers.iter().enumerate() {
        if i == time.index {
            continue;
        }
        match units::split(h) {
            Some((_, u)) if matches!(u.quantity, Quantity::Length | Quantity::Angle) => {
                position_unit(h, || {
                    Location::file(table.name()).at_line(1).at_field(h.clone())
                })?;
                if let Some((other, ..)) = joints
                    .iter()
                    .find(|(c, ..): &&(Column, _, _)| same_joint(&c.header, h))
                {
                    return Err(Error::input(
                        Location::file(table.name()).at_line(1).at_field(h.clone()),
                        format!("the joint is given twice (also as {})", other.header),
                    )
                    .into());
                }
                // values as written (the unit is converted later); the velocity and
                // acceleration columns are optional
                let vel = table.require(&format!("{h}_s")).ok();
                let acc = table.require(&format!("{h}_s2")).ok();
                joints.push((table.require(h)?, vel, acc));
            }
            _ => {}
        }
    }
    if joints.is_empty() {
        return Err(Error::input(
            Location::file(table.name()).at_line(1),
            "no joint position columns (e.g. leg1.theta1_deg, leg1.b2_m)",
        )
        .into());
    }
    let mut times = Vec::new();
    let mut q: Vec<Vec<f64>> = vec![Vec::new(); joints.len()];
    let mut v: Vec<Vec<Option<f64>>> = vec![Vec::new(); joints.len()];
    let mut acc: Vec<Vec<f64>> = vec![Vec::new(); joints.len()];
    while table.next_record()? {
        let t = table.value(&time)?;
        if let Some(&prev) = times.last() {
            if t <= prev {
                return Err(Error::input(
                    table.location().at_field(time.header.clone()),
                    format!("times must increase: {t} s after {prev} s"),
                )
                .into());
            }
        }
        times.push(t);
        for (k, (col, vel, a)) in joints.iter().enumerate() {
            q[k].push(table.value(col)?);
            v[k].push(vel.as_ref().map(|c| table.value(c)).transpose()?);
            acc[k].push(a.as_ref().map_or(Ok(0.0), |c| table.value(c))?);
        }
    }
    if times.len() < 2 {
        return Err(Error::input(
            Location::file(table.name()),
            format!("a via table needs at least 2 rows, found {}", times.len()),
        )
        .into());
    }
    let paths = joints
        .iter()
        .enumerate()
        .map(|(k, (col, ..))| {
            let h = &col.header;
            let heuristic = match mode {
                ViaVelocity::Monotone => monotone_via_velocities(&times, &q[k]),
                _ => via_velocities(&times, &q[k], 0.0, 0.0),
            };
            let vel: Vec<f64> = (0..times.len())
                .map(|i| match v[k][i] {
                    Some(x) => x,
                    None if mode == ViaVelocity::Zero || i == 0 || i + 1 == times.len() => 0.0,
                    None => heuristic[i],
                })
                .collect();
            let segments = (0..times.len() - 1)
                .map(|i| {
                    Quintic::new(
                        State {
                            q: q[k][i],
                            v: vel[i],
                            a: acc[k][i],
                        },
                        State {
                            q: q[k][i + 1],
                            v: vel[i + 1],
                            a: acc[k][i + 1],
                        },
                        times[i + 1] - times[i],
                    )
                })
                .collect::<Result<Vec<_>, _>>()
                .with_context(|| format!("joint {h}"))?;
            if !quiet {
                warn_overshoot(h, &times, &q[k], &segments);
            }
            Ok(JointPath {
                header: h.clone(),
                segments,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((times, paths))
}
