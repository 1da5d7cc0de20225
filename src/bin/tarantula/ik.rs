//! `tarantula ik`: pose table -> joint table, streaming (the inverse of `fk`).

use crate::common::{FrameArg, ModelArg, select_legs, usage};
use anyhow::Result;
use clap::{Parser, ValueEnum};
use rayon::prelude::*;
use tarantula::fk::Frame;
use tarantula::ik::table::TargetColumns;
use tarantula::ik::{Goal, LegSolver, Method, Solution, Status, Target};
use tarantula::io::{
    ROWS_PER_BLOCK, ROWS_PER_TASK, Row, RowBuffer, TableReader, TableWriter, stream_blocks,
};
use tarantula::joint_table::{assignment, joint_header, joint_to_default_unit};
use tarantula::model::Model;
use tarantula::units;

/// Inverse kinematics of the selected legs for every row of a pose table.
///
/// Input: per leg the wheel-contact position `<leg>.x_m,<leg>.y_m,<leg>.z_m` (any length
/// unit), optionally a heading `<leg>.heading_deg` (the wheel's rolling direction in the
/// trunk's x-y plane) or an orientation `<leg>.qw,..,<leg>.qz` (what `fk` writes); an optional
/// `t_s` or `frame` column is passed through. Output: per leg its joint columns, which `fk`
/// reads back, then `<leg>.status` (`ok`; `branch`, reached on another branch than the previous
/// row's, which no longer reaches it; `limit`, `unreachable`), `<leg>.error_m` (the distance
/// left) and, with a heading or orientation, `<leg>.error_deg`.
#[derive(Parser)]
pub struct Args {
    #[command(flatten)]
    model: ModelArg,
    /// Pose table (CSV); `-` or nothing for stdin.
    input: Option<String>,
    /// Output joint table; stdout by default.
    #[arg(long, short)]
    output: Option<String>,
    /// Legs to solve, comma-separated (default: all).
    #[arg(long)]
    legs: Option<String>,
    /// Frame the positions and orientations are expressed in.
    #[arg(long, value_enum, default_value_t = FrameArg::Trunk)]
    frame: FrameArg,
    /// Pavement inclination psi (deg) in the legs' ground constraint (Eq. 5).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    psi_deg: f64,
    /// Joint values the first row starts from, e.g. `leg1.theta4_deg=90` (repeatable); each
    /// later row starts from the answer of the row before.
    #[arg(long, value_name = "JOINT_UNIT=VALUE")]
    seed: Vec<String>,
    /// `auto`: the closed form where a leg has one, else the numerical solver.
    #[arg(long, value_enum, default_value_t = SolverArg::Auto)]
    solver: SolverArg,
    /// Use the positions only, ignoring heading and orientation columns.
    #[arg(long)]
    position_only: bool,
    /// Every closed-form answer within the limits, one row each after a `solution` column
    /// (1, 2, ..., nearest the previous row's first; 0 for a row with none); one leg only.
    #[arg(long)]
    all_solutions: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum SolverArg {
    Auto,
    Closed,
    Numeric,
}

pub fn run(args: Args) -> Result<()> {
    let model = args.model.load()?;
    let legs = select_legs(&model, args.legs.as_deref())?;
    let method = match args.solver {
        SolverArg::Auto => Method::Auto,
        SolverArg::Closed => Method::ClosedForm,
        SolverArg::Numeric => Method::Numeric,
    };
    let psi = units::deg(args.psi_deg);
    let solvers = legs
        .iter()
        .map(|&l| LegSolver::new(&model, l, psi, method))
        .collect::<tarantula::Result<Vec<_>>>()?;
    if args.all_solutions && solvers.len() != 1 {
        return Err(usage("--all-solutions solves one leg: name it with --legs"));
    }
    let mut references: Vec<Vec<f64>> = solvers.iter().map(LegSolver::default_seed).collect();
    for s in &args.seed {
        let (j, v) = assignment(&model, "--seed", s).map_err(|e| usage(e.to_string()))?;
        let Some(k) = legs.iter().position(|&l| {
            (model.leg_offset(l)..model.leg_offset(l) + model.legs[l].joints.len()).contains(&j)
        }) else {
            return Err(usage(format!(
                "--seed {s}: that leg is not solved (see --legs)"
            )));
        };
        references[k][j - model.leg_offset(legs[k])] = v;
    }
    let frame = Frame::from(args.frame);
    let mut table = TableReader::open(args.input.as_deref())?;
    let columns = TargetColumns::bind(&table, &model, &legs, frame, args.position_only)?;
    let key = ["t_s", "frame"]
        .iter()
        .find_map(|k| table.find(k).map(|i| (i, *k)));

    let mut header: Vec<String> = key.iter().map(|(_, k)| k.to_string()).collect();
    for (k, &l) in legs.iter().enumerate() {
        let name = &model.legs[l].name;
        let o = model.leg_offset(l);
        header.extend((0..model.legs[l].joints.len()).map(|i| joint_header(&model, o + i)));
        header.push(format!("{name}.status"));
        header.push(format!("{name}.error_m"));
        if columns.has_orientation(k) {
            header.push(format!("{name}.error_deg"));
        }
    }
    if args.all_solutions {
        let solver = &solvers[0];
        if !solver.has_closed_form() {
            return Err(usage(format!(
                "--all-solutions lists the closed form's answers: leg '{}' has none",
                solver.leg().name
            )));
        }
        header.insert(usize::from(key.is_some()), "solution".into());
        let mut out = TableWriter::create(args.output.as_deref())?;
        out.header(&header)?;
        let job = Listing {
            model: &model,
            leg: legs[0],
            solver,
            columns: &columns,
            key: key.map(|k| k.0),
        };
        let mut reference = references.swap_remove(0);
        stream_blocks(&mut table, &mut out, ROWS_PER_BLOCK, |rows| {
            Ok::<_, tarantula::Error>(vec![job.rows(rows, &mut reference)?])
        })?;
        return Ok(out.finish()?);
    }
    let mut out = TableWriter::create(args.output.as_deref())?;
    out.header(&header)?;

    let n_legs = legs.len();
    let mut targets: Vec<Target> = Vec::new();
    // per leg: the joint values and outcome of every row of the block
    let mut answers: Vec<(Vec<f64>, Vec<Solution>)> = vec![(Vec::new(), Vec::new()); n_legs];
    let mut missed = Missed::default();
    stream_blocks(&mut table, &mut out, ROWS_PER_BLOCK, |rows| {
        let blank = Target {
            position: nalgebra::Vector3::zeros(),
            goal: Goal::Position,
        };
        targets.resize(rows.len() * n_legs, blank);
        targets
            .par_chunks_mut(ROWS_PER_TASK * n_legs)
            .zip(rows.par_chunks(ROWS_PER_TASK))
            .try_for_each(|(t, rows)| {
                for (row, t) in rows.iter().zip(t.chunks_mut(n_legs)) {
                    columns.read_row(row, t)?;
                }
                Ok::<_, tarantula::Error>(())
            })?;
        // each leg in order along the rows (each answer starts from the one before), the legs
        // in parallel
        answers
            .par_iter_mut()
            .zip(&solvers)
            .zip(&mut references)
            .enumerate()
            .for_each(|(k, (((q, sol), solver), reference))| {
                let n = reference.len();
                q.resize(rows.len() * n, 0.0);
                sol.clear();
                for (i, q) in q.chunks_mut(n).enumerate() {
                    let s = solver.solve(&targets[i * n_legs + k], reference, q);
                    reference.copy_from_slice(q);
                    sol.push(s);
                }
            });
        for (k, (_, sol)) in answers.iter().enumerate() {
            missed.count(rows, sol, &model.legs[legs[k]].name);
        }
        let job = Format {
            model: &model,
            legs: &legs,
            columns: &columns,
            answers: &answers,
            key: key.map(|k| k.0),
            fields: header.len(),
        };
        rows.par_chunks(ROWS_PER_TASK)
            .enumerate()
            .map(|(c, rows)| job.rows(c * ROWS_PER_TASK, rows))
            .collect::<tarantula::Result<Vec<_>>>()
    })?;
    out.finish()?;
    missed.report();
    Ok(())
}

/// Formats the output rows of a block.
struct Format<'a> {
    model: &'a Model,
    legs: &'a [usize],
    columns: &'a TargetColumns,
    answers: &'a [(Vec<f64>, Vec<Solution>)],
    key: Option<usize>,
    fields: usize,
}

impl Format<'_> {
    /// The rows `first..first + rows.len()` of the block.
    fn rows(&self, first: usize, rows: &[Row<'_>]) -> tarantula::Result<RowBuffer> {
        let mut buffer = RowBuffer::for_numbers(rows.len(), self.fields);
        for (i, row) in (first..).zip(rows) {
            if let Some(c) = self.key {
                buffer.text(row.text(c)?);
            }
            for (k, &l) in self.legs.iter().enumerate() {
                let (q, sol) = &self.answers[k];
                let o = self.model.leg_offset(l);
                let n = self.model.legs[l].joints.len();
                for (j, &v) in q[i * n..(i + 1) * n].iter().enumerate() {
                    buffer.number(joint_to_default_unit(self.model, o + j, v));
                }
                let s = &sol[i];
                buffer.text(s.status_name());
                buffer.number(s.miss.distance);
                if self.columns.has_orientation(k) {
                    buffer.number(units::to_deg(s.miss.angle));
                }
            }
            buffer.end_row();
        }
        Ok(buffer)
    }
}

/// Every answer of one leg, one row each (`--all-solutions`).
struct Listing<'a> {
    model: &'a Model,
    leg: usize,
    solver: &'a LegSolver<'a>,
    columns: &'a TargetColumns,
    key: Option<usize>,
}

impl Listing<'_> {
    /// The rows of a block; `reference` is the previous row's first answer.
    fn rows(&self, rows: &[Row<'_>], reference: &mut [f64]) -> tarantula::Result<RowBuffer> {
        let o = self.model.leg_offset(self.leg);
        let mut buffer = RowBuffer::new();
        let mut target = [Target {
            position: nalgebra::Vector3::zeros(),
            goal: Goal::Position,
        }];
        let mut all = Vec::new();
        let mut q = reference.to_vec();
        for row in rows {
            self.columns.read_row(row, &mut target)?;
            self.solver.solutions(&target[0], reference, &mut all);
            let none = all.is_empty();
            let outcome = if none {
                self.solver.solve(&target[0], reference, &mut q)
            } else {
                q.copy_from_slice(&all[0]);
                Solution {
                    status: Status::Ok,
                    miss: tarantula::ik::Miss {
                        distance: 0.0,
                        angle: 0.0,
                    },
                    branch: false,
                }
            };
            reference.copy_from_slice(&q);
            let answers: Vec<&[f64]> = if none {
                vec![&q]
            } else {
                all.iter().map(|a| &a[..]).collect()
            };
            for (k, a) in answers.into_iter().enumerate() {
                if let Some(c) = self.key {
                    buffer.text(row.text(c)?);
                }
                buffer.integer(if none { 0 } else { k as i64 + 1 });
                for (j, &v) in a.iter().enumerate() {
                    buffer.number(joint_to_default_unit(self.model, o + j, v));
                }
                buffer.text(outcome.status_name());
                buffer.number(outcome.miss.distance);
                if self.columns.has_orientation(0) {
                    buffer.number(units::to_deg(outcome.miss.angle));
                }
                buffer.end_row();
            }
        }
        Ok(buffer)
    }
}

/// Leg targets not reached, for the closing warning.
#[derive(Default)]
struct Missed {
    total: u64,
    count: u64,
    first: Option<String>,
}

impl Missed {
    fn count(&mut self, rows: &[Row<'_>], sol: &[Solution], leg: &str) {
        for (row, s) in rows.iter().zip(sol) {
            self.total += 1;
            if s.status != Status::Ok {
                self.count += 1;
                if self.first.is_none() {
                    self.first = Some(format!(
                        "line {}, {leg}: {}, {:.6} m left",
                        row.line(),
                        s.status.name(),
                        s.miss.distance
                    ));
                }
            }
        }
    }

    fn report(&self) {
        if let Some(first) = &self.first {
            eprintln!(
                "tarantula: warning: {} of {} leg targets were not reached (first: {first}); their rows carry the status and the nearest joint values within the limits",
                self.count, self.total
            );
        }
    }
}
