//! The leg configuration the wheels are in: flags (with the model's constraints) or one row of
//! a joint table, loaded with its model and wheeled base.

use anyhow::Result;
use tarantula::cli::{ConstraintArgs, ModelArg, numbers, usage};
use tarantula::model::Model;
use tarantula::units::deg;
use tarantula::wheels::Base;
use tarantula::wheels::config::{self, Settings};
use tarantula::wheels::table as tables;

/// The leg configuration: flags (with the model's constraints), or one row of a joint table.
#[derive(clap::Args)]
pub(super) struct ConfigArgs {
    #[command(flatten)]
    pub(super) model: ModelArg,
    /// Proximal joint angle theta1 (deg) of every leg it is independent for (Eq. 4 sets the
    /// rest; default 0).
    #[arg(long, allow_negative_numbers = true)]
    pub(super) theta1_deg: Option<f64>,
    /// Prismatic stroke b2 (m) of every leg (default 0).
    #[arg(long, allow_negative_numbers = true)]
    pub(super) b2_m: Option<f64>,
    /// Any joint by name and unit, e.g. `leg2.b2_mm=300` (repeatable).
    #[arg(long = "joint", value_name = "LEG.JOINT_UNIT=VALUE")]
    pub(super) joints: Vec<String>,
    #[command(flatten)]
    pub(super) constraints: ConstraintArgs,
    /// Take the configuration from a joint table instead (every independent joint as a column;
    /// default: the flags above).
    #[arg(long, conflicts_with_all = ["theta1_deg", "b2_m", "joints"])]
    pub(super) config: Option<String>,
    /// Data row of --config to use (1 = first row after the header).
    #[arg(long, default_value_t = 1, requires = "config", value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) row: u64,
    /// No progress bar.
    #[arg(long, short)]
    pub(super) quiet: bool,
}

/// A loaded model, its configuration and base.
pub(super) struct Setup {
    pub(super) model: Model,
    pub(super) q: Vec<f64>,
    pub(super) psi: f64,
    pub(super) base: Base,
}

impl Setup {
    pub(super) fn load(c: &ConfigArgs) -> Result<Setup> {
        let constrained = c.constraints.planar(true)?;
        let model = c.model.load()?;
        let psi = deg(c.constraints.psi_deg);
        let q = match &c.config {
            Some(path) => config::from_table(&model, path, c.row, constrained, psi)?,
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
        let base =
            Base::from_model(&model, &q).map_err(|e| tables::name_model(e, &c.model.model))?;
        Ok(Setup {
            model,
            q,
            psi,
            base,
        })
    }
}

/// A value per wheel: one value for all `n` wheels, or `n` comma-separated ones.
pub(super) fn per_wheel(text: &str, n: usize, flag: &str) -> Result<Vec<f64>> {
    let v = numbers(text, flag)?;
    match v.len() {
        1 => Ok(vec![v[0]; n]),
        k if k == n => Ok(v),
        k => Err(usage(format!(
            "{flag}: {k} values for {n} wheels: give one value for all or one per wheel"
        ))),
    }
}
