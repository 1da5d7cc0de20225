//! The joint-axis documents that `fit-joint` writes, read as the axes of a leg, with their
//! checks and the rows they rejected.

use super::*;

/// What `fit-joint` found about the axis of `joint` in the document `value` read from `file`:
/// its verdict (`ok`, `warn`, or `unchecked` for a document without `checks`), its warnings and
/// the rows it rejected, as an entry of a leg report's `axes`.
pub fn axis_checks(file: &str, joint: &str, value: &Value) -> Value {
    let checks = value.get("checks");
    let verdict = checks
        .and_then(|c| c.get("verdict"))
        .and_then(Value::as_str)
        .unwrap_or("unchecked");
    let warnings = checks
        .and_then(|c| c.get("warnings"))
        .cloned()
        .unwrap_or_else(|| Value::Array(Vec::new()));
    serde_json::json!({
        "file": file,
        "joint": joint,
        "verdict": verdict,
        "warnings": warnings,
        "rejected_lines": axis_rejected_lines(value),
    })
}

/// The input lines a `tarantula-joint-axis/1` document lists as rejected by `fit-joint`
/// (`rejected_lines`; none when absent).
pub fn axis_rejected_lines(value: &Value) -> Vec<u64> {
    value
        .get("rejected_lines")
        .and_then(Value::as_array)
        .map(|a| a.iter().filter_map(Value::as_u64).collect())
        .unwrap_or_default()
}

impl From<&AxisFit> for Axis {
    fn from(f: &AxisFit) -> Self {
        Axis {
            kind: f.kind,
            direction: f.direction,
            point: f.point,
            direction_sigma: f.direction_sigma,
            position_sigma: f.position_sigma,
            along_sigma: f.along_sigma,
        }
    }
}

/// Diagnostic keys of a joint-axis document that `extract-dh` does not need.
pub(super) const AXIS_DIAGNOSTICS: &[&str] = &[
    "source",
    "kind_reason",
    "radius_m",
    "radius_sigma_m",
    "arc_span_deg",
    "stroke_m",
    "n_points",
    "n_used",
    "rms_residual_m",
    "max_residual_m",
    "noise_sigma_m",
    "singular_values_m",
    "plane",
    "sign_from",
    "rejected_lines",
    "orientation_noise_sigma_deg",
    "rotation_span_deg",
    "joint_span_deg",
    "joint_span_m",
    "checks",
    "lost_rows",
];

impl Axis {
    /// Reads a `tarantula-joint-axis/1` document (what `fit-joint` writes); `file` names it.
    pub fn from_json(file: &str, value: Value) -> Result<Axis> {
        let mut f = Fields::new(file, "", value)?;
        let format = f.string("format")?;
        if format != fit::AXIS_FORMAT {
            return Err(f.error(
                "format",
                format!("expected \"{}\", found \"{format}\"", fit::AXIS_FORMAT),
            ));
        }
        let kind = match f.string("kind")?.as_str() {
            "revolute" => JointKind::Revolute,
            "prismatic" => JointKind::Prismatic,
            other => {
                return Err(f.error(
                    "kind",
                    format!("expected \"revolute\" or \"prismatic\", found \"{other}\""),
                ));
            }
        };
        let direction = match f.take("direction") {
            Some(v) => vector3(&f, "direction", &v)?,
            None => return Err(f.error("direction", "missing key (a unit vector [x, y, z])")),
        };
        let norm = direction.norm();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(f.error(
                "direction",
                format!("expected a unit vector, its length is {norm}"),
            ));
        }
        let point = f
            .opt_quantity_array("point", Quantity::Length)?
            .ok_or_else(|| f.error("point_m", "missing key (a point [x, y, z] on the axis)"))?;
        if point.len() != 3 {
            return Err(f.error(
                "point_m",
                format!("expected 3 numbers, found {}", point.len()),
            ));
        }
        let direction_sigma = f.quantity("direction_sigma", Quantity::Angle)?;
        let position_sigma = f.quantity("position_sigma", Quantity::Length)?;
        let along_sigma = f
            .opt_quantity("along_sigma", Quantity::Length)?
            .unwrap_or(0.0);
        for (key, v) in [
            ("direction_sigma_deg", direction_sigma),
            ("position_sigma_m", position_sigma),
            ("along_sigma_m", along_sigma),
        ] {
            if v < 0.0 {
                return Err(f.error(key, "an uncertainty must not be negative"));
            }
        }
        for k in AXIS_DIAGNOSTICS {
            f.take(k);
        }
        f.finish()?;
        Ok(Axis {
            kind,
            direction: direction / norm,
            point: Vector3::new(point[0], point[1], point[2]),
            direction_sigma,
            position_sigma,
            along_sigma,
        })
    }
}

pub(super) fn vector3(f: &Fields<'_>, key: &str, v: &Value) -> Result<Vector3<f64>> {
    let items = v
        .as_array()
        .filter(|a| a.len() == 3)
        .ok_or_else(|| f.error(key, "expected an array of 3 numbers"))?;
    let mut out = Vector3::zeros();
    for (o, x) in out.iter_mut().zip(items) {
        *o = x
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| f.error(key, "expected an array of 3 finite numbers"))?;
    }
    Ok(out)
}
