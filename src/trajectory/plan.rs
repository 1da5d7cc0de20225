//! Multi-joint quintic plans: one quintic segment per joint between consecutive knots, from
//! `--joint` specifications or a via-point table, and their sampling at a rate.
//!
//! Reading, validation and column binding cost the same per column for ten joints as for a
//! hundred thousand: joints are matched by name through hash maps, never by scanning.

use super::{Quintic, State, monotone_via_velocities, sample_count, via_velocities};
use crate::error::{Error, Location, Result};
use crate::io::{Column, TableReader, TableWriter};
use crate::units::{self, Quantity};
use std::collections::HashMap;

/// Velocity at interior via points that the table does not give.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViaVelocity {
    /// Stop at each via point.
    Zero,
    /// Mean of the adjacent slopes, zero where the motion reverses (may overshoot).
    Heuristic,
    /// Shape-preserving: no segment leaves its end values.
    Monotone,
}

/// A joint's trajectory: its column header and one segment per interval between knots.
#[derive(Debug, Clone)]
pub struct JointPath {
    /// Column header `NAME_UNIT`, in the unit the values were given in.
    pub header: String,
    /// One segment per interval between consecutive knots.
    pub segments: Vec<Quintic>,
}

/// Knot times (s, increasing) and every joint's path through them.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Knot times (s).
    pub knots: Vec<f64>,
    /// The joints, in the order given.
    pub joints: Vec<JointPath>,
}

/// Segments of a joint that leave the range of their via values.
#[derive(Debug, Clone, PartialEq)]
pub struct Overshoot {
    /// The joint's column header.
    pub header: String,
    /// How many segments overshoot, of how many.
    pub segments: (usize, usize),
    /// The largest overshoot, in the joint's unit.
    pub worst: f64,
    /// The worst segment's start and end times (s).
    pub between: (f64, f64),
}

impl std::fmt::Display for Overshoot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let unit = units::split(&self.header).map_or("", |(_, u)| u.suffix);
        write!(
            f,
            "{}: {} of {} segments leave the range of their via points, by up to {} {unit} (between t = {} s and {} s); --via-velocity monotone keeps every segment within it",
            self.header,
            self.segments.0,
            self.segments.1,
            self.worst,
            self.between.0,
            self.between.1
        )
    }
}

/// The segments of a joint that leave the range of its via values by more than 1e-6 of that
/// range, with the worst one.
fn overshoot(header: &str, times: &[f64], q: &[f64], segments: &[Quintic]) -> Option<Overshoot> {
    let span = q.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - q.iter().copied().fold(f64::INFINITY, f64::min);
    let over: Vec<(usize, f64)> = segments
        .iter()
        .map(Quintic::overshoot)
        .enumerate()
        .filter(|&(_, o)| o > 1e-6 * span)
        .collect();
    let &(i, worst) = over.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    Some(Overshoot {
        header: header.to_string(),
        segments: (over.len(), segments.len()),
        worst,
        between: (times[i], times[i + 1]),
    })
}

/// The joint a column `NAME_UNIT` names, whatever its unit.
fn joint_base(header: &str) -> &str {
    units::split(header).map_or(header, |(b, _)| b)
}

/// Checks that `header` is `NAME_UNIT` with a position unit that has rate units.
fn position_unit(header: &str) -> std::result::Result<(), String> {
    match units::split(header) {
        Some((_, u)) if matches!(u.suffix, "m" | "mm" | "deg" | "rad") => Ok(()),
        Some((_, u)) if matches!(u.quantity, Quantity::Length | Quantity::Angle) => Err(format!(
            "unit '{}' has no rate unit here: use m, mm, deg or rad",
            u.suffix
        )),
        _ => Err(
            "expected a joint column name with a position unit, e.g. leg1.theta1_deg or leg1.b2_m"
                .to_string(),
        ),
    }
}

/// A plan from `--joint` specifications `NAME_UNIT=Q0:QF[:V0:VF[:A0:AF]]` (or `NAME_UNIT=Q`
/// to hold) over one move of `duration` s. Mistakes are usage errors naming the spec.
pub fn from_joint_specs(specs: &[String], duration: f64) -> Result<Plan> {
    let mut joints: Vec<JointPath> = Vec::with_capacity(specs.len());
    let mut seen: HashMap<&str, usize> = HashMap::with_capacity(specs.len());
    for spec in specs {
        let bad = |m: &str| {
            Error::usage(
                Location::default().at_field(format!("--joint {spec}")),
                m.to_string(),
            )
        };
        let (name, values) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected NAME_UNIT=Q0:QF[:V0:VF[:A0:AF]]"))?;
        position_unit(name).map_err(|m| bad(&format!("'{name}': {m}")))?;
        if let Some(&k) = seen.get(joint_base(name)) {
            return Err(bad(&format!(
                "joint given twice (also as {})",
                joints[k].header
            )));
        }
        seen.insert(joint_base(name), joints.len());
        let v: Vec<f64> = values
            .split(':')
            .map(|x| {
                crate::io::parse_number(x.trim())
                    .ok_or_else(|| bad(&format!("'{x}' is not a finite number")))
            })
            .collect::<Result<_>>()?;
        let state = |q: f64, v: f64, a: f64| State { q, v, a };
        let (a, b) = match v.as_slice() {
            [q] => (State::rest(*q), State::rest(*q)),
            [q0, qf] => (State::rest(*q0), State::rest(*qf)),
            [q0, qf, v0, vf] => (state(*q0, *v0, 0.0), state(*qf, *vf, 0.0)),
            [q0, qf, v0, vf, a0, af] => (state(*q0, *v0, *a0), state(*qf, *vf, *af)),
            _ => return Err(bad("expected 1, 2, 4 or 6 numbers separated by ':'")),
        };
        joints.push(JointPath {
            header: name.to_string(),
            segments: vec![Quintic::new(a, b, duration)?],
        });
    }
    Ok(Plan {
        knots: vec![0.0, duration],
        joints,
    })
}

/// The columns of one joint in a via table: position, and velocity and acceleration if given.
struct ViaColumns {
    q: Column,
    v: Option<Column>,
    a: Option<Column>,
}

/// A plan through a via table's rows: `t_<unit>` (increasing), one position column per joint,
/// optionally `<column>_s` velocities and `<column>_s2` accelerations. Returns the plan and the
/// joints whose segments overshoot their via values.
pub fn from_via_table(mut table: TableReader, mode: ViaVelocity) -> Result<(Plan, Vec<Overshoot>)> {
    let time = table.require_quantity("t", Quantity::Time)?;
    let header_at = |h: &str| Location::file(table.name()).at_line(1).at_field(h);
    let mut columns: Vec<ViaColumns> = Vec::new();
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (i, h) in table.headers().iter().enumerate() {
        if i == time.index {
            continue;
        }
        let Some((base, u)) = units::split(h) else {
            continue;
        };
        if !matches!(u.quantity, Quantity::Length | Quantity::Angle) {
            continue;
        }
        position_unit(h).map_err(|m| Error::input(header_at(h), m))?;
        if let Some(&k) = seen.get(base) {
            return Err(Error::input(
                header_at(h),
                format!("the joint is given twice (also as {})", columns[k].q.header),
            ));
        }
        seen.insert(base, columns.len());
        // values as written (the unit is the column's); rates are optional
        columns.push(ViaColumns {
            q: table.require(h)?,
            v: table.column(&format!("{h}_s")),
            a: table.column(&format!("{h}_s2")),
        });
    }
    drop(seen);
    if columns.is_empty() {
        return Err(Error::input(
            Location::file(table.name()).at_line(1),
            "no joint position columns (e.g. leg1.theta1_deg, leg1.b2_m)",
        ));
    }
    let n = columns.len();
    let mut times = Vec::new();
    let mut q: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut v: Vec<Vec<Option<f64>>> = vec![Vec::new(); n];
    let mut acc: Vec<Vec<f64>> = vec![Vec::new(); n];
    while table.next_record()? {
        let t = table.value(&time)?;
        if let Some(&prev) = times.last() {
            if t <= prev {
                return Err(Error::input(
                    table.location().at_field(time.header.clone()),
                    format!("times must increase: {t} s after {prev} s"),
                ));
            }
        }
        times.push(t);
        for (k, c) in columns.iter().enumerate() {
            q[k].push(table.value(&c.q)?);
            v[k].push(c.v.as_ref().map(|c| table.value(c)).transpose()?);
            acc[k].push(c.a.as_ref().map_or(Ok(0.0), |c| table.value(c))?);
        }
    }
    if times.len() < 2 {
        return Err(Error::input(
            Location::file(table.name()),
            format!("a via table needs at least 2 rows, found {}", times.len()),
        ));
    }
    let mut overshoots = Vec::new();
    let mut joints = Vec::with_capacity(n);
    for (k, c) in columns.into_iter().enumerate() {
        let header = c.q.header;
        let fallback = match mode {
            ViaVelocity::Monotone => monotone_via_velocities(&times, &q[k]),
            _ => via_velocities(&times, &q[k], 0.0, 0.0),
        };
        let last = times.len() - 1;
        let vel: Vec<f64> = (0..times.len())
            .map(|i| match v[k][i] {
                Some(x) => x,
                None if mode == ViaVelocity::Zero || i == 0 || i == last => 0.0,
                None => fallback[i],
            })
            .collect();
        let segments = (0..last)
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
                .map_err(|e| {
                    Error::input(
                        Location::file(table.name()).at_field(&header),
                        e.to_string(),
                    )
                })
            })
            .collect::<Result<Vec<_>>>()?;
        overshoots.extend(overshoot(&header, &times, &q[k], &segments));
        joints.push(JointPath { header, segments });
    }
    Ok((
        Plan {
            knots: times,
            joints,
        },
        overshoots,
    ))
}

impl Plan {
    /// The output's header: `t_s`, then each joint's position, velocity and acceleration.
    pub fn header(&self) -> Vec<String> {
        let mut header = Vec::with_capacity(1 + 3 * self.joints.len());
        header.push("t_s".to_string());
        for p in &self.joints {
            header.extend([
                p.header.clone(),
                format!("{}_s", p.header),
                format!("{}_s2", p.header),
            ]);
        }
        header
    }

    /// Rows sampled per segment at `rate` Hz, before the final row at the last knot.
    fn counts(&self, rate: f64) -> Vec<u64> {
        self.knots
            .windows(2)
            .map(|k| sample_count(k[0], k[1], rate))
            .collect()
    }

    /// Number of rows [`Plan::write`] writes at `rate` Hz (saturating: a count past
    /// `u64::MAX` is `u64::MAX`).
    pub fn row_count(&self, rate: f64) -> u64 {
        self.counts(rate)
            .iter()
            .fold(1u64, |n, &c| n.saturating_add(c))
    }

    /// Writes the samples at `rate` Hz on each segment's own grid, the last knot exactly,
    /// calling `progress` with the rows written every 4096 rows.
    pub fn write(
        &self,
        rate: f64,
        out: &mut TableWriter,
        mut progress: impl FnMut(u64),
    ) -> Result<()> {
        out.header(&self.header())?;
        let counts = self.counts(rate);
        let mut done = 0u64;
        for (s, &n) in counts.iter().enumerate() {
            let last = s + 2 == self.knots.len();
            for k in 0..n + u64::from(last) {
                done += 1;
                if done % 4096 == 0 {
                    progress(done);
                }
                // times on the segment's own grid; the final row is exactly the last knot
                let local = if k == n {
                    self.knots[s + 1] - self.knots[s]
                } else {
                    k as f64 / rate
                };
                out.number(self.knots[s] + local)?;
                for p in &self.joints {
                    let st = p.segments[s].eval(local);
                    out.number(st.q)?;
                    out.number(st.v)?;
                    out.number(st.a)?;
                }
                out.end_row()?;
            }
        }
        Ok(())
    }
}
