//! The `tarantula-joint-axis/1` document of a fitted axis.

use super::*;

/// The `tarantula-joint-axis/1` document of `fit`, the axis of the sweep `table` read from
/// `source`, with its `checks`: what fixed the sign names the joint column, the span of that
/// column is given in its unit, and the rows skipped as lost are counted.
pub fn sweep_document(
    table: &SweepTable,
    fit: &AxisFit,
    source: &str,
    checks: &verdict::Verdict,
) -> serde_json::Value {
    let sign_from = match &table.values_header {
        Some(h) if fit.sign_from == "joint values" => format!("{} column '{h}'", fit.sign_from),
        Some(h) => format!("{} (column '{h}')", fit.sign_from),
        None => fit.sign_from.to_string(),
    };
    let mut doc = fit.to_json(source, &sign_from, &table.lines, checks);
    if let Some(v) = &table.values {
        match table.values_quantity {
            Some(crate::units::Quantity::Angle) => {
                doc["joint_span_deg"] = to_deg(span_of(v)).into()
            }
            Some(crate::units::Quantity::Length) => doc["joint_span_m"] = span_of(v).into(),
            _ => {}
        }
    }
    doc["lost_rows"] = table.lost.into();
    doc
}

/// Format tag of a fitted joint axis document.
pub const AXIS_FORMAT: &str = "tarantula-joint-axis/1";

impl AxisFit {
    /// The fit as a `tarantula-joint-axis/1` document; `source` names the input, `sign_from`
    /// says what fixed the sign, `lines` gives each input sample's line (the rejected rows are
    /// listed by it), `checks` is the fit's [`verdict::check`].
    pub fn to_json(
        &self,
        source: &str,
        sign_from: &str,
        lines: &[u64],
        checks: &verdict::Verdict,
    ) -> serde_json::Value {
        let rejected: Vec<u64> = self
            .rejected
            .iter()
            .map(|&i| lines.get(i).copied().unwrap_or(i as u64 + 1))
            .collect();
        let v = |x: &Vector3<f64>| vec![x.x, x.y, x.z];
        let mut doc = serde_json::json!({
            "format": AXIS_FORMAT,
            "source": source,
            "kind": self.kind.name(),
            "kind_reason": self.kind_reason,
            "direction": v(&self.direction),
            "point_m": v(&self.point),
        });
        let o = doc.as_object_mut().expect("an object");
        let mut put = |k: &str, x: serde_json::Value| {
            o.insert(k.to_string(), x);
        };
        match self.kind {
            JointKind::Revolute => {
                put("radius_m", self.radius.unwrap_or(0.0).into());
                put("radius_sigma_m", self.radius_sigma.unwrap_or(0.0).into());
                put("arc_span_deg", to_deg(self.span).into());
                if let Some(m) = &self.motion {
                    put("rotation_span_deg", to_deg(span_of(m)).into());
                }
            }
            JointKind::Prismatic => put("stroke_m", self.span.into()),
        }
        put("n_points", self.n_points.into());
        put("n_used", self.n_used.into());
        put("rms_residual_m", self.rms.into());
        put("max_residual_m", self.max.into());
        put("noise_sigma_m", self.noise.into());
        put("singular_values_m", self.singular_values.to_vec().into());
        put(
            "plane",
            serde_json::json!({
                "normal": v(&self.plane.normal),
                "point_m": v(&self.plane.point),
                "rms_m": self.plane.rms,
            }),
        );
        put("direction_sigma_deg", to_deg(self.direction_sigma).into());
        put("position_sigma_m", self.position_sigma.into());
        put("along_sigma_m", self.along_sigma.into());
        if let Some(r) = self.orientation_noise {
            put("orientation_noise_sigma_deg", to_deg(r).into());
        }
        put("sign_from", sign_from.into());
        put("rejected_lines", rejected.into());
        put("checks", checks.to_json(lines));
        doc
    }
}
