//! What an identified leg is reported as: its `tarantula-leg/1` document and its parameter
//! differences from a nominal leg.

use super::*;

/// The DH parameters of a leg's standard-DH joints with a pure-z tool translation folded into
/// the last b, so that legs whose last frames differ only by where along the last axis they sit
/// compare equal.
pub fn effective_parameters(leg: &Leg) -> Vec<[f64; 4]> {
    let mut p: Vec<[f64; 4]> = leg
        .joints
        .iter()
        .filter_map(Joint::dh)
        .map(|d| [d.a, d.alpha, d.b, d.theta])
        .collect();
    let t = leg.tool().translation.vector;
    let pure_z = leg.tool().rotation.angle() < 1e-12 && t.x.hypot(t.y) < 1e-12;
    if let (true, Some(last)) = (pure_z, p.last_mut()) {
        last[2] += t.z;
    }
    p
}

/// Identified minus nominal (a m, alpha rad, b m, theta rad) per joint, angles wrapped, with
/// tool offsets along the last axis folded into the last b (see [`effective_parameters`]).
pub fn parameter_differences(identified: &Leg, nominal: &Leg) -> Result<Vec<[f64; 4]>> {
    if identified.joints.len() != nominal.joints.len() {
        return Err(Error::geometry(format!(
            "the identified leg has {} joints, the nominal leg '{}' has {}",
            identified.joints.len(),
            nominal.name,
            nominal.joints.len()
        )));
    }
    let nominal = &nominal.to_standard(crate::model::EXACT)?;
    let (pi, pn) = (
        effective_parameters(identified),
        effective_parameters(nominal),
    );
    Ok(pi
        .iter()
        .zip(&pn)
        .map(|(a, b)| {
            [
                a[0] - b[0],
                wrap_pi(a[1] - b[1]),
                a[2] - b[2],
                wrap_pi(a[3] - b[3]),
            ]
        })
        .collect())
}

/// A `tarantula-leg/1` document of an identified leg (loadable by `fk --model`), with the
/// per-link report, the propagated 1-sigma of every DH parameter and `extra` report entries.
pub fn leg_document(
    id: &Identified,
    wheel_radius: f64,
    tool: &ToolPoint,
    extra: serde_json::Map<String, Value>,
) -> Value {
    let links: Vec<Value> = id
        .leg
        .joints
        .iter()
        .zip(&id.links)
        .zip(&id.sigmas)
        .map(|((j, l), s)| {
            let mut v = serde_json::json!({
                "joint": j.name,
                "kind": j.kind.name(),
                "normal": l.case.name(),
                "angle_deg": to_deg(l.angle),
                "distance_m": l.distance,
                "placed": l.placed,
                "note": l.note,
                "a_sigma_m": s[0],
                "alpha_sigma_deg": to_deg(s[1]),
                "b_sigma_m": s[2],
                "theta_sigma_deg": to_deg(s[3]),
            });
            if is_hayati(l.case) {
                v["beta_sigma_deg"] = to_deg(s[4]).into();
            }
            v
        })
        .collect();
    let mut report = serde_json::Map::new();
    report.insert("dh_convention".into(), "standard".into());
    report.insert(
        "proximal_centre_m".into(),
        id.proximal_centre.as_slice().to_vec().into(),
    );
    report.insert("tool_point_m".into(), tool.point.as_slice().to_vec().into());
    report.insert("tool_sigma_m".into(), tool.sigma.into());
    report.insert("links".into(), links.into());
    report.extend(extra);
    let mut doc = serde_json::json!({
        "format": crate::model::LEG_FORMAT,
        "wheel_radius_m": wheel_radius,
        "notes": "identified from joint-axis fits by common normals (standard DH), with Hayati's beta (b = 0) where successive axes are nearly parallel and their common normal would lie beyond 2 x the extent of the measured geometry; conventions per link in report.links",
    });
    if let (Some(d), Value::Object(l)) = (doc.as_object_mut(), crate::model::leg_json(&id.leg)) {
        d.extend(l);
        d.insert("report".into(), Value::Object(report));
    }
    doc
}

/// The differences from a nominal leg as JSON: per joint da_m, dalpha_deg, db_m, dtheta_deg
/// (and, with `sigmas`, each difference in units of the identified 1-sigma; `dbeta_deg` where
/// either leg has Hayati's beta).
pub fn differences_json(
    identified: &Leg,
    nominal: &Leg,
    sigmas: Option<&[[f64; 5]]>,
) -> Result<Value> {
    let d = parameter_differences(identified, nominal)?;
    let rows: Vec<Value> = d
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut v = serde_json::json!({
                "joint": identified.joints[i].name,
                "da_m": r[0],
                "dalpha_deg": to_deg(r[1]),
                "db_m": r[2],
                "dtheta_deg": to_deg(r[3]),
            });
            let beta = |l: &Leg| l.joints[i].dh().map_or(0.0, |d| d.beta);
            let (bi, bn) = (beta(identified), beta(nominal));
            if bi != 0.0 || bn != 0.0 {
                v["dbeta_deg"] = to_deg(wrap_pi(bi - bn)).into();
            }
            if let Some(s) = sigmas {
                let z: Vec<Value> = (0..4)
                    .map(|k| {
                        if s[i][k] > 0.0 {
                            (r[k] / s[i][k]).into()
                        } else {
                            Value::Null
                        }
                    })
                    .collect();
                v["in_sigmas_a_alpha_b_theta"] = z.into();
            }
            v
        })
        .collect();
    Ok(serde_json::json!({
        "leg": nominal.name,
        "note": "identified minus nominal; a tool offset along the last axis is folded into the last b",
        "joints": rows,
    }))
}
