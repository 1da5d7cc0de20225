//! A leg configuration from named settings: the shared theta1 and b2 of the legs, the pavement
//! inclination psi, and any joint by name (`leg2.b2_mm=300`), completed by the model's
//! constraints and checked against the joint limits.

use crate::error::{Error, Location, Result};
use crate::model::Model;

/// What sets the configuration; every value in SI.
#[derive(Debug, Clone, Default)]
pub struct Settings {
    /// Value of every independent joint named `theta1` (rad).
    pub theta1: Option<f64>,
    /// Value (stroke) of every independent joint named `b2` (m).
    pub b2: Option<f64>,
    /// Pavement inclination (rad).
    pub psi: f64,
    /// `leg.joint_unit=value` assignments, applied after `theta1` and `b2`.
    pub joints: Vec<String>,
    /// Fill the dependent joints from the model's constraints.
    pub constrained: bool,
}

/// The full joint vector (global order) the settings describe, within the joint limits.
pub fn resolve(model: &Model, s: &Settings) -> Result<Vec<f64>> {
    let n = model.joint_count();
    let mut q = vec![0.0; n];
    let mut source: Vec<String> = vec!["its default 0".into(); n];
    let mut shared = |name: &str, flag: &str, value: Option<f64>| -> Result<()> {
        let Some(v) = value else { return Ok(()) };
        let mut any = false;
        for j in 0..n {
            if model.joint(j).name == name && !(s.constrained && model.is_dependent(j)) {
                q[j] = v;
                source[j] = flag.into();
                any = true;
            }
        }
        if any {
            Ok(())
        } else {
            Err(Error::input(
                Location::default().at_field(flag),
                format!("the model has no independent joint named '{name}'"),
            ))
        }
    };
    shared("theta1", "--theta1-deg", s.theta1)?;
    shared("b2", "--b2-m", s.b2)?;
    for a in &s.joints {
        let (j, v) = assignment(model, a, s.constrained)?;
        q[j] = v;
        source[j] = format!("--joint {a}");
    }
    if s.constrained {
        model.apply_constraints(&mut q, s.psi);
        for (j, src) in source.iter_mut().enumerate() {
            if model.is_dependent(j) {
                *src = "the model's constraints".into();
            }
        }
    }
    if let Some(j) = model.limit_violation(&q, 0..n) {
        return Err(Error::input(
            Location::default().at_field(model.joint_names()[j].clone()),
            format!(
                "{} (from {})",
                crate::joint_table::outside_limits(model, j, q[j]),
                source[j]
            ),
        ));
    }
    Ok(q)
}

/// Parses `leg.joint_unit=value` ([`crate::joint_table::assignment`]); with `constrained`
/// a joint the constraints set is refused.
fn assignment(model: &Model, text: &str, constrained: bool) -> Result<(usize, f64)> {
    let (j, v) = crate::joint_table::assignment(model, "--joint", text)?;
    if constrained && model.is_dependent(j) {
        return Err(Error::input(
            Location::default().at_field(format!("--joint {text}")),
            "this joint is set by a constraint of the model: set the joints it depends on, or use --unconstrained",
        ));
    }
    Ok((j, v))
}

/// The joint vector of data row `row` (1 = the first after the header) of the joint table at
/// `path` (every independent joint as a column), within the joint limits.
pub fn from_table(
    model: &Model,
    path: &str,
    row: u64,
    constrained: bool,
    psi: f64,
) -> Result<Vec<f64>> {
    let mut table = crate::io::TableReader::open(Some(path))?;
    let legs: Vec<usize> = (0..model.legs.len()).collect();
    let columns = crate::joint_table::JointColumns::bind(&table, model, &legs, constrained)?;
    let mut q = vec![0.0; model.joint_count()];
    for _ in 0..row {
        if !table.next_record()? {
            return Err(Error::input(
                Location::file(table.name()),
                format!("--row {row}: the table has fewer data rows"),
            ));
        }
    }
    columns.read(&table, model, psi, &mut q)?;
    columns.check_limits(&table.row(), model, &q)?;
    Ok(q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::deg;

    fn nominal() -> Model {
        Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap()
    }

    #[test]
    fn flags_and_assignments_fill_the_coupled_legs() {
        let m = nominal();
        let s = Settings {
            theta1: Some(deg(20.0)),
            b2: Some(0.1),
            psi: deg(5.0),
            joints: vec!["leg3.b2_mm=300".into(), "leg2.theta4_deg=45".into()],
            constrained: true,
        };
        let q = resolve(&m, &s).unwrap();
        let at = |n: &str| q[m.joint_index(n).unwrap()];
        assert!((at("leg2.theta1") + deg(20.0)).abs() < 1e-15);
        assert!((at("leg1.theta3") - deg(-15.0)).abs() < 1e-12);
        assert!((at("leg2.theta3") - deg(15.0)).abs() < 1e-12);
        assert!((at("leg3.b2") - 0.3).abs() < 1e-15 && (at("leg4.b2") - 0.1).abs() < 1e-15);
        assert!((at("leg2.theta4") - deg(45.0)).abs() < 1e-15);
    }

    #[test]
    fn rejects_what_the_model_forbids() {
        let m = nominal();
        let bad = |s: Settings| resolve(&m, &s).unwrap_err().to_string();
        let e = bad(Settings {
            b2: Some(0.6),
            constrained: true,
            ..Default::default()
        });
        assert!(
            e.contains("outside the joint limits") && e.contains("--b2-m"),
            "{e}"
        );
        let e = bad(Settings {
            joints: vec!["leg2.theta1_deg=-10".into()],
            constrained: true,
            ..Default::default()
        });
        assert!(e.contains("set by a constraint"), "{e}");
        let e = bad(Settings {
            joints: vec!["leg1.b2_deg=1".into()],
            ..Default::default()
        });
        assert!(e.contains("needs a length unit"), "{e}");
        let e = bad(Settings {
            joints: vec!["leg1.b2_m=NaN".into()],
            ..Default::default()
        });
        assert!(e.contains("finite number"), "{e}");
    }
}
