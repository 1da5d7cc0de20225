//! The stream of `fk`: a joint table -> a pose table, block by block, the rows of a block in
//! parallel.

use super::Frame;
use crate::error::Result;
use crate::io::{Row, RowBuffer, RowKey, TableReader, pose_headers};
use crate::joint_table::JointColumns;
use crate::model::Model;

/// Handling of joint values outside the model's limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limits {
    /// Stop with an error naming the row and joint.
    Error,
    /// Compute anyway; report the first rows on stderr and count them.
    Warn,
    /// Compute anyway, silently.
    Ignore,
}

/// What every row of a joint table goes through: its joints read, checked, and the poses of
/// the selected legs formatted.
pub struct PoseTable<'a> {
    model: &'a Model,
    legs: &'a [usize],
    columns: JointColumns,
    key: Option<RowKey>,
    /// Every DH frame too, not only the tool's.
    all: bool,
    frame: Frame,
    psi: f64,
    limits: Limits,
    /// Fields per output row.
    fields: usize,
}

impl<'a> PoseTable<'a> {
    /// Binds the joints of `legs` (only the independent ones when `constrained`, psi in rad)
    /// and the optional `t_s` or `frame` key of `table`.
    #[allow(clippy::too_many_arguments)]
    pub fn bind(
        table: &TableReader,
        model: &'a Model,
        legs: &'a [usize],
        constrained: bool,
        psi: f64,
        frame: Frame,
        all: bool,
        limits: Limits,
    ) -> Result<Self> {
        let columns = JointColumns::bind(table, model, legs, constrained)?;
        let key = RowKey::find(table)?;
        let mut job = PoseTable {
            model,
            legs,
            columns,
            key,
            all,
            frame,
            psi,
            limits,
            fields: 0,
        };
        job.fields = job.header().len();
        Ok(job)
    }

    /// The row key passed through.
    pub fn key(&self) -> Option<&RowKey> {
        self.key.as_ref()
    }

    /// The output header: the key, then per leg (with every frame, `<leg>.f<k>.` first) the
    /// pose columns `<leg>.x_m, .., <leg>.qz`.
    pub fn header(&self) -> Vec<String> {
        let mut header: Vec<String> = self.key.iter().map(|k| k.header().to_string()).collect();
        for &l in self.legs {
            let leg = &self.model.legs[l];
            if self.all {
                for f in 0..=leg.joints.len() {
                    header.extend(pose_headers(&format!("{}.f{f}.", leg.name)));
                }
            }
            header.extend(pose_headers(&format!("{}.", leg.name)));
        }
        header
    }

    /// Formats the output rows of `rows`, calling `each` with every row and its joint vector;
    /// returns them with the number of rows outside the limits (the first few of them warned
    /// about on stderr).
    pub fn rows(
        &self,
        rows: &[Row<'_>],
        mut each: impl FnMut(&Row<'_>, &[f64]) -> Result<()>,
    ) -> Result<(RowBuffer, u64)> {
        let model = self.model;
        let mut q = vec![0.0; model.joint_count()];
        let mut frames = Vec::new();
        let mut buffer = RowBuffer::for_numbers(rows.len(), self.fields);
        let mut warned = 0;
        for row in rows {
            self.columns.read_row(row, model, self.psi, &mut q)?;
            if self.limits != Limits::Ignore {
                if let Err(e) = self.columns.check_limits(row, model, &q) {
                    if self.limits == Limits::Error {
                        return Err(e);
                    }
                    if warned < 3 {
                        eprintln!("tarantula: warning: {e}");
                    }
                    warned += 1;
                }
            }
            if let Some(k) = &self.key {
                k.write(row, &mut buffer)?;
            }
            for &l in self.legs {
                let leg = &model.legs[l];
                let ql = &q[model.leg_offset(l)..];
                if self.all {
                    super::frames(leg, ql, self.frame, &mut frames);
                    for f in &frames {
                        buffer.pose(f);
                    }
                } else {
                    buffer.pose(&super::tool_pose(leg, ql, self.frame));
                }
            }
            buffer.end_row();
            each(row, &q)?;
        }
        Ok((buffer, warned))
    }
}
