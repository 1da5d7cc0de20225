//! Revolute or prismatic: from the joint column's unit, the orientations' turn, or the
//! significance of the circle's curvature over the line (an F test on the residuals).

use super::*;

/// Level of the circle-against-line F-test of the automatic kind decision: the probability
/// that points on a line (with Gaussian noise) are taken for an arc.
pub const KIND_TEST_LEVEL: f64 = 1e-3;

/// An automatically chosen circle whose radius exceeds this many times the extent of the
/// points is too flat to tell from a line: refused.
pub(super) const MAX_RADIUS_PER_EXTENT: f64 = 20.0;

/// The kind the orientations decide or must agree with: a revolute joint turns its marker, a
/// prismatic one does not.
pub(super) fn kind_from_rotations(
    turning: &pose::Turning,
    choice: KindChoice,
    points: &[Vector3<f64>],
    values: Option<&[f64]>,
    quantity: Option<crate::units::Quantity>,
) -> Result<JointKind> {
    let turn = format!(
        "the orientations turn {:.3} deg about one axis (noise {:.3} deg per axis)",
        to_deg(turning.span),
        to_deg(turning.noise)
    );
    let joint = match (values, quantity) {
        (Some(v), Some(q)) => {
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                    (l.min(x), h.max(x))
                });
            match q {
                crate::units::Quantity::Angle => {
                    format!(" while the joint column spans {:.3} deg", to_deg(hi - lo))
                }
                crate::units::Quantity::Length => {
                    format!(" while the joint column spans {:.4e} m", hi - lo)
                }
                _ => String::new(),
            }
        }
        _ => String::new(),
    };
    match choice {
        KindChoice::Auto => Ok(if turning.turns() {
            JointKind::Revolute
        } else {
            JointKind::Prismatic
        }),
        KindChoice::Revolute if !turning.turns() => {
            let s = spread(points);
            Err(Error::geometry(format!(
                "{turn}{joint}, and the marker moves {:.4e} m: the joint did not turn the marker (a stuck joint, or the wrong sweep)",
                extent(points, &s)
            )))
        }
        KindChoice::Prismatic if turning.turns() => Err(Error::geometry(format!(
            "{turn}{joint}: a revolute joint's motion, not a prismatic one's (is the joint column's unit right?)"
        ))),
        KindChoice::Revolute => Ok(JointKind::Revolute),
        KindChoice::Prismatic => Ok(JointKind::Prismatic),
    }
}

/// The kind a sweep table's joint column decides: its unit (an angle: revolute, a length:
/// prismatic) overrides `choice` when they agree or `choice` is `Auto`, and conflicts with it
/// otherwise; with no joint column (times or nothing), `choice` stands. Returns the kind to fit
/// and, when the column decided, the reason.
pub fn kind_from_table(
    table: &SweepTable,
    choice: KindChoice,
) -> Result<(KindChoice, Option<String>)> {
    let (kind, word) = match table.values_quantity {
        Some(crate::units::Quantity::Angle) => (KindChoice::Revolute, "an angle"),
        Some(crate::units::Quantity::Length) => (KindChoice::Prismatic, "a length"),
        _ => return Ok((choice, None)),
    };
    let header = table.values_header.as_deref().unwrap_or("?");
    if choice != KindChoice::Auto && choice != kind {
        return Err(Error::geometry(format!(
            "--kind {} conflicts with the joint column '{header}', whose unit is {word}",
            match choice {
                KindChoice::Revolute => "revolute",
                _ => "prismatic",
            }
        )));
    }
    let name = match kind {
        KindChoice::Revolute => "revolute",
        _ => "prismatic",
    };
    Ok((
        kind,
        Some(format!("the joint column '{header}' is {word}: {name}")),
    ))
}

/// Length of the points along their principal direction (m).
pub(super) fn extent(points: &[Vector3<f64>], s: &Spread) -> f64 {
    let e1 = s.axis(0);
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            let t = (p - s.centroid).dot(&e1);
            (l.min(t), h.max(t))
        });
    hi - lo
}

/// The probability that an F(2, m) variable exceeds `f` (closed form for 2 numerator degrees
/// of freedom).
pub(super) fn f2_tail(f: f64, m: f64) -> f64 {
    (1.0 + 2.0 * f.max(0.0) / m).powf(-0.5 * m)
}

/// Circle or line, decided by an F-test of the circle's two extra parameters (curvature and
/// its direction) against the residuals of both orthogonal-distance fits, at
/// [`KIND_TEST_LEVEL`]; the fit chosen, with the evidence.
pub(super) fn decide_kind(points: &[Vector3<f64>], s: &Spread) -> Result<(AxisFit, String)> {
    let n = points.len();
    let line = fit_line_axis(points, s)?;
    let [s1, s2, s3] = s.singular_values;
    let rss_line = s2 * s2 + s3 * s3;
    let scale2 = s1 * s1;
    let as_line = |why: String| {
        let reason = format!("{why}: a line, prismatic");
        Ok((line.clone(), reason))
    };
    if n < 4 || rss_line <= 1e-24 * scale2 {
        return as_line(format!(
            "the {n} points lie on a line (residual sum of squares {rss_line:.3e} m^2)"
        ));
    }
    let circle = match fit_circle_axis(points, s) {
        Ok(c) => c,
        Err(e) => return as_line(format!("no circle fits the {n} points ({e})")),
    };
    let dof = (2 * n - 6) as f64;
    let rss_circle = circle.noise * circle.noise * dof;
    let f = if rss_circle > 0.0 {
        0.5 * (rss_line - rss_circle) / (rss_circle / dof)
    } else {
        f64::INFINITY
    };
    let p = f2_tail(f, dof);
    let evidence = format!(
        "residual sums of squares: line {rss_line:.4e} m^2, circle {rss_circle:.4e} m^2; F(2, {dof}) = {f:.4e}, p = {p:.3e} against level {KIND_TEST_LEVEL}"
    );
    if p >= KIND_TEST_LEVEL {
        return as_line(format!(
            "the circle's curvature is not significant ({evidence})"
        ));
    }
    let r = circle.radius.unwrap_or(0.0);
    let ext = extent(points, s);
    if r > MAX_RADIUS_PER_EXTENT * ext {
        return Err(Error::geometry(format!(
            "the {n} points lie on a line or on an arc too flat to tell: the best circle has radius {r:.4e} m for points extending {ext:.4e} m ({evidence}); name the joint column's unit (q_deg or q_m) or give --kind"
        )));
    }
    Ok((
        circle,
        format!("the circle's curvature is significant ({evidence}): an arc, revolute"),
    ))
}
