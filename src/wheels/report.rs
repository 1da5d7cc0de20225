//! The `maneuverability` report: one configuration and steering, as a JSON document.

use super::base::Base;
use super::constraints::{Analysis, DESIGN, Icr};
use crate::joint_table::{joint_header, joint_to_default_unit};
use crate::model::Model;
use crate::units::to_deg;
use serde_json::{Map, Value, json};

/// Format tag of the report.
pub const REPORT_FORMAT: &str = "tarantula-maneuverability/1";

/// The report of `analysis` for the base of `model` in configuration `q` (psi in rad); `joints`
/// holds each wheel's steering joint value for its heading (rad), `None` outside the limits.
pub fn report(
    model: &Model,
    q: &[f64],
    psi: f64,
    base: &Base,
    joints: &[Option<f64>],
    a: &Analysis,
) -> Value {
    let mut configuration = Map::new();
    configuration.insert("psi_deg".into(), json!(to_deg(psi)));
    for (j, &v) in q.iter().enumerate() {
        configuration.insert(
            joint_header(model, j),
            json!(joint_to_default_unit(model, j, v)),
        );
    }
    let wheels: Vec<Value> = base
        .wheels
        .iter()
        .zip(&a.beta)
        .zip(joints)
        .map(|((w, &b), &joint)| {
            json!({
                "name": w.name,
                "contact_trunk_m": [w.x + base.centre[0], w.y + base.centre[1], w.z],
                "x_m": w.x,
                "y_m": w.y,
                "l_m": w.l,
                "gamma_deg": to_deg(w.gamma),
                "beta_deg": to_deg(b),
                "heading_deg": to_deg(super::base::heading(w.gamma, b)),
                "steering_joint_deg": joint.map(to_deg),
            })
        })
        .collect();
    let icr = match a.icr {
        None => Value::Null,
        Some(Icr::Point { x, y }) => json!({"at_infinity": false, "x_m": x, "y_m": y}),
        Some(Icr::Infinity { direction }) => {
            json!({"at_infinity": true, "direction_deg": to_deg(direction)})
        }
    };
    let tilt = base.max_tilt_deg();
    let mut verdict = a.verdict();
    if tilt > 1e-6 {
        verdict.push_str(&format!(
            " Note: steering axes tilt up to {tilt:.3} deg from the trunk's vertical; the planar model uses the projections on the trunk plane."
        ));
    }
    json!({
        "format": REPORT_FORMAT,
        "model": model.name,
        "configuration": configuration,
        "wheel_radius_m": base.radius,
        "base_centre_trunk_m": base.centre,
        "max_steering_tilt_deg": tilt,
        "wheels": wheels,
        "j1": a.j1,
        "c_s": a.cs,
        "singular_values_j1": a.sv_j1,
        "singular_values_c_s": a.sv_cs,
        "rank_tolerance_relative": a.tolerance,
        "rank_j1": a.rank_j1,
        "rank_c_s": a.rank_cs,
        "mobility": a.mobility,
        "steerability": a.steerability,
        "maneuverability": a.maneuverability,
        "icr": icr,
        "verdict": verdict,
        "design": {
            "mobility": 1,
            "steerability": 2,
            "maneuverability": 3,
            "explanation": DESIGN,
        },
    })
}
