//! The streams of `ik`: a pose table -> a joint table, each leg's rows solved in order (every
//! answer starts from the row before's), the legs and the parsing and formatting of a block in
//! parallel; or every closed-form answer of one leg, a row each.

use super::table::TargetColumns;
use super::{Goal, LegSolver, Miss, Solution, Status, Target};
use crate::error::Result;
use crate::fk::Frame;
use crate::io::{
    ROWS_PER_BLOCK, Row, RowBuffer, TableReader, TableWriter, par_tasks, stream_blocks,
};
use crate::joint_table::{joint_header, joint_to_default_unit};
use crate::model::Model;
use crate::units;
use rayon::prelude::*;

/// A pose table bound to the legs it gives targets for.
pub struct IkTable<'a> {
    model: &'a Model,
    legs: &'a [usize],
    columns: TargetColumns,
    /// The `t_s` or `frame` column passed through: its index and name.
    key: Option<(usize, &'static str)>,
}

impl<'a> IkTable<'a> {
    /// Binds the targets of `legs` in `frame` (positions only with `position_only`).
    pub fn bind(
        table: &TableReader,
        model: &'a Model,
        legs: &'a [usize],
        frame: Frame,
        position_only: bool,
    ) -> Result<Self> {
        let columns = TargetColumns::bind(table, model, legs, frame, position_only)?;
        let key = ["t_s", "frame"]
            .iter()
            .find_map(|k| table.find(k).map(|i| (i, *k)));
        Ok(IkTable {
            model,
            legs,
            columns,
            key,
        })
    }

    /// The output header: the key, (with `all_solutions`) `solution`, then per leg its joint
    /// columns, `<leg>.status`, `<leg>.error_m` and, with an orientation, `<leg>.error_deg`.
    pub fn header(&self, all_solutions: bool) -> Vec<String> {
        let model = self.model;
        let mut header: Vec<String> = self.key.iter().map(|(_, k)| k.to_string()).collect();
        if all_solutions {
            header.push("solution".into());
        }
        for (k, &l) in self.legs.iter().enumerate() {
            let name = &model.legs[l].name;
            let o = model.leg_offset(l);
            header.extend((0..model.legs[l].joints.len()).map(|i| joint_header(model, o + i)));
            header.push(format!("{name}.status"));
            header.push(format!("{name}.error_m"));
            if self.columns.has_orientation(k) {
                header.push(format!("{name}.error_deg"));
            }
        }
        header
    }

    /// Solves every row into `out` (its header written), leg `k` by `solvers[k]` starting from
    /// `references[k]`; returns the targets not reached.
    pub fn solve(
        &self,
        table: &mut TableReader,
        out: &mut TableWriter,
        solvers: &[LegSolver<'_>],
        references: &mut [Vec<f64>],
    ) -> Result<Missed> {
        let header = self.header(false);
        out.header(&header)?;
        let n_legs = self.legs.len();
        let mut targets: Vec<Target> = Vec::new();
        // per leg: the joint values and outcome of every row of the block
        let mut answers: Vec<(Vec<f64>, Vec<Solution>)> = vec![(Vec::new(), Vec::new()); n_legs];
        let mut missed = Missed::default();
        stream_blocks(table, out, ROWS_PER_BLOCK, |rows| {
            targets.resize(rows.len() * n_legs, BLANK);
            // every task's outcome, so that the first bad row in file order is the one
            // reported (rayon's try_for_each stops at whichever error a thread meets first)
            let read: Vec<Result<()>> = targets
                .par_chunks_mut(crate::io::ROWS_PER_TASK * n_legs)
                .zip(rows.par_chunks(crate::io::ROWS_PER_TASK))
                .map(|(t, rows)| {
                    for (row, t) in rows.iter().zip(t.chunks_mut(n_legs)) {
                        self.columns.read_row(row, t)?;
                    }
                    Ok(())
                })
                .collect();
            read.into_iter().collect::<Result<()>>()?;
            // each leg in order along the rows (each answer starts from the one before), the
            // legs in parallel
            answers
                .par_iter_mut()
                .zip(solvers)
                .zip(references.par_iter_mut())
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
                missed.count(rows, sol, &self.model.legs[self.legs[k]].name);
            }
            let job = Format {
                model: self.model,
                legs: self.legs,
                columns: &self.columns,
                answers: &answers,
                key: self.key.map(|k| k.0),
                fields: header.len(),
            };
            par_tasks(rows, |first, rows| job.rows(first, rows))
        })?;
        Ok(missed)
    }

    /// Every closed-form answer of the one leg, solved by `solver`, into `out` (its header
    /// written); `reference` starts as the first row's seed.
    pub fn list(
        &self,
        table: &mut TableReader,
        out: &mut TableWriter,
        solver: &LegSolver<'_>,
        mut reference: Vec<f64>,
    ) -> Result<()> {
        out.header(&self.header(true))?;
        let job = Listing {
            model: self.model,
            leg: self.legs[0],
            solver,
            columns: &self.columns,
            key: self.key.map(|k| k.0),
        };
        stream_blocks(table, out, ROWS_PER_BLOCK, |rows| {
            Ok::<_, crate::Error>(vec![job.rows(rows, &mut reference)?])
        })
    }
}

/// A target before its row is read.
const BLANK: Target = Target {
    position: nalgebra::Vector3::new(0.0, 0.0, 0.0),
    goal: Goal::Position,
};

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
    fn rows(&self, first: usize, rows: &[Row<'_>]) -> Result<RowBuffer> {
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
    fn rows(&self, rows: &[Row<'_>], reference: &mut [f64]) -> Result<RowBuffer> {
        let o = self.model.leg_offset(self.leg);
        let mut buffer = RowBuffer::new();
        let mut target = [BLANK];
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
                    miss: Miss {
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
pub struct Missed {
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

    /// The closing warning, when a target was not reached.
    pub fn warning(&self) -> Option<String> {
        self.first.as_ref().map(|first| format!(
            "{} of {} leg targets were not reached (first: {first}); their rows carry the status and the nearest joint values within the limits",
            self.count, self.total
        ))
    }
}
