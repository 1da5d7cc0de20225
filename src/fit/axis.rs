//! A joint axis from the samples of a sweep: kinds decided, outliers rejected, revolute axes of
//! poses fitted rotations first, and the spans of the arc, the orientations and the joint values
//! checked against each other.

use super::*;

/// [`fit_poses`] with the unit of the joint values known: `Some(Angle)` makes their span
/// comparable with the fitted arc (in rad).
pub(super) fn fit_poses_with(
    points: &[Vector3<f64>],
    rotations: Option<&[UnitQuaternion<f64>]>,
    values: Option<&[f64]>,
    quantity: Option<crate::units::Quantity>,
    options: FitOptions,
) -> Result<AxisFit> {
    if let Some(r) = rotations {
        if r.len() != points.len() {
            return Err(Error::geometry(format!(
                "{} orientations for {} points",
                r.len(),
                points.len()
            )));
        }
    }
    if let Some(v) = values {
        if v.len() != points.len() {
            return Err(Error::geometry(format!(
                "{} joint values for {} points",
                v.len(),
                points.len()
            )));
        }
    }
    let given_values = values.is_some();
    let n = points.len();
    let all = spread(points);
    if n < 3 {
        return Err(Error::geometry(format!(
            "a joint axis needs at least 3 points for a line (4 for a circle), found {n}"
        )));
    }
    // Joint values that do not vary cannot order the points.
    let values = values.filter(|v| v.iter().any(|x| *x != v[0]));
    let angles_given = values.filter(|_| quantity == Some(crate::units::Quantity::Angle));
    let order = order_of(n, values);
    let mut inliers: Vec<usize> = (0..n).collect();
    let (mut fit, kind_reason) = match rotations {
        Some(r) => {
            // Whether the marker turns, judged without the orientations far from the rest (a
            // still marker's outliers would make it turn).
            let turning = if options.robust {
                let keep = robust::still_inliers(r);
                let kept: Vec<_> = keep.iter().map(|&i| r[i]).collect();
                let kept_values: Option<Vec<f64>> =
                    values.map(|v| keep.iter().map(|&i| v[i]).collect());
                pose::turning(&kept, &order_of(keep.len(), kept_values.as_deref()))
            } else {
                pose::turning(r, &order)
            };
            let kind = kind_from_rotations(&turning, options.kind, points, values, quantity)?;
            match kind {
                JointKind::Revolute => {
                    let (f, used) = fit_revolute_poses(points, r, options.robust)?;
                    inliers = used;
                    let reason = match options.kind {
                        KindChoice::Auto => format!(
                            "the orientations turn {:.3} deg about one axis (noise {:.3} deg, p = {:.2e} that still ones spread as far): revolute",
                            to_deg(turning.span),
                            to_deg(turning.noise),
                            turning.p_still
                        ),
                        _ => "asked for (--kind revolute)".to_string(),
                    };
                    (f, reason)
                }
                JointKind::Prismatic => {
                    check_not_coincident(n, &all)?;
                    if options.robust {
                        let by_points = robust::inliers(points, JointKind::Prismatic)?;
                        let by_rotations = robust::still_inliers(r);
                        inliers.retain(|i| {
                            by_points.binary_search(i).is_ok()
                                && by_rotations.binary_search(i).is_ok()
                        });
                    }
                    let used: Vec<Vector3<f64>> = inliers.iter().map(|&i| points[i]).collect();
                    let mut f = fit_line_axis(&used, &spread(&used))?;
                    let used_rotations: Vec<_> = inliers.iter().map(|&i| r[i]).collect();
                    let (noise, mean) = pose::constant_rotation(&used_rotations);
                    f.orientation_noise = Some(noise);
                    f.orientation_noise_dof = (3 * used_rotations.len().saturating_sub(1)) as f64;
                    f.residuals = points
                        .iter()
                        .zip(r)
                        .map(|(p, q)| {
                            [
                                line_distance(&f.point, &f.direction, p) / f.noise.max(1e-300),
                                (q * mean.inverse()).scaled_axis().norm() / noise.max(1e-300),
                            ]
                        })
                        .collect();
                    f.sample_dof = 5.0;
                    let reason = match options.kind {
                        KindChoice::Auto => format!(
                            "the orientations do not turn ({:.3} deg, noise {:.3} deg): prismatic",
                            to_deg(turning.span),
                            to_deg(turning.noise)
                        ),
                        _ => "asked for (--kind prismatic)".to_string(),
                    };
                    (f, reason)
                }
            }
        }
        None => {
            match options.kind {
                KindChoice::Revolute => check_circle_points(n, &all)?,
                _ => check_not_coincident(n, &all)?,
            }
            // Outlier rejection first (with a circle model for auto: a line is a large circle too).
            let model_kind = match options.kind {
                KindChoice::Prismatic => JointKind::Prismatic,
                _ => JointKind::Revolute,
            };
            if options.robust {
                inliers = match robust::inliers(points, model_kind) {
                    Err(_) if options.kind == KindChoice::Auto => {
                        robust::inliers(points, JointKind::Prismatic)?
                    }
                    r => r?,
                };
            }
            let used: Vec<Vector3<f64>> = inliers.iter().map(|&i| points[i]).collect();
            let s = spread(&used);
            match options.kind {
                KindChoice::Revolute => (
                    fit_circle_axis(&used, &s)?,
                    "asked for (--kind revolute)".to_string(),
                ),
                KindChoice::Prismatic => (
                    fit_line_axis(&used, &s)?,
                    "asked for (--kind prismatic)".to_string(),
                ),
                KindChoice::Auto => decide_kind(&used, &s)?,
            }
        }
    };
    if rotations.is_none() {
        fit.residuals = points.iter().map(|p| [fit.distance(p), 0.0]).collect();
    }
    let used: Vec<Vector3<f64>> = inliers.iter().map(|&i| points[i]).collect();
    let s = spread(&used);
    let used_values: Option<Vec<f64>> = values.map(|v| inliers.iter().map(|&i| v[i]).collect());
    // The orientations' angles unwrapped in joint order, so that a sweep of more than half a
    // turn keeps its span.
    if let Some(m) = fit.motion.take() {
        let order = order_of(m.len(), used_values.as_deref());
        fit.motion = Some(unwrap_in_order(&m, &order));
    }
    orient(&mut fit, &used, used_values.as_deref());
    if fit.kind == JointKind::Revolute {
        let ext = extent(&used, &s);
        let r = fit.radius.unwrap_or(0.0);
        if to_deg(fit.direction_sigma) > MAX_DIRECTION_SIGMA_DEG {
            return Err(Error::geometry(format!(
                "the {} points do not determine the axis: they extend {:.4e} m, the fitted arc spans {:.3} deg of a {:.4e} m radius, direction uncertainty {:.2} deg, position uncertainty {:.4e} m (noise {:.3e} m); sweep the joint over a larger arc",
                used.len(),
                ext,
                to_deg(fit.span),
                r,
                to_deg(fit.direction_sigma),
                fit.position_sigma,
                fit.noise
            )));
        }
        if r > MAX_RADIUS_PER_EXTENT * ext {
            return Err(Error::geometry(format!(
                "the fitted circle has radius {r:.4e} m for points extending {ext:.4e} m (more than {MAX_RADIUS_PER_EXTENT} times): too flat to place the axis; sweep the joint over a larger arc"
            )));
        }
        check_spans(&fit, &used, used_values.as_deref(), angles_given.is_some())?;
    }
    let mut in_set = vec![false; n];
    for &i in &inliers {
        in_set[i] = true;
    }
    fit.kind_reason = kind_reason;
    fit.n_points = n;
    fit.rejected = (0..n).filter(|&i| !in_set[i]).collect();
    fit.sign_from = match (values, given_values) {
        (Some(_), _) => "joint values",
        (None, true) => "point order (the joint values are all equal)",
        (None, false) => "point order",
    };
    Ok(fit)
}

/// The revolute pose fit of every sample, or with `robust` of the samples whose position and
/// orientation both agree with the fit (see [`robust::pose_inliers`]); the used indices.
pub(super) fn fit_revolute_poses(
    points: &[Vector3<f64>],
    rotations: &[UnitQuaternion<f64>],
    robust: bool,
) -> Result<(AxisFit, Vec<usize>)> {
    let n = points.len();
    let (f, used) = if robust {
        robust::pose_inliers(points, rotations)?
    } else {
        ((pose::fit(points, rotations))?, (0..n).collect())
    };
    let pts: Vec<Vector3<f64>> = used.iter().map(|&i| points[i]).collect();
    let mut axis = axis_of_circle(&pts, &spread(&pts), &f.circle);
    axis.orientation_noise = Some(f.rotation_noise);
    axis.motion = Some(f.angles.clone());
    [axis.noise_dof, axis.orientation_noise_dof] = f.dof;
    axis.residuals = f.normalised_residuals(points, rotations);
    axis.sample_dof = 6.0;
    Ok((axis, used))
}

/// Refuses a revolute fit whose spans disagree: the positions' arc about the fitted axis, the
/// orientations' angles (when fitted) and the joint values (when an angle), each pair by the
/// slope of one on the other, which must be 1 within 20 % and 5 sigma of its noise.
pub(super) fn check_spans(
    fit: &AxisFit,
    points: &[Vector3<f64>],
    values: Option<&[f64]>,
    values_are_angles: bool,
) -> Result<()> {
    let n = points.len();
    let order = order_of(n, values);
    let arc = unwrap_in_order(&position_angles(fit, points), &order);
    let r = fit.radius.unwrap_or(0.0).max(1e-300);
    let arc_noise = fit.noise / r;
    let spans = |name: &str, x: &[f64]| format!("{name} {:.3} deg", to_deg(span_of(x)));
    let joint = values.filter(|_| values_are_angles);
    let mut text = vec![spans("the positions' arc spans", &arc)];
    if let Some(m) = &fit.motion {
        text.push(spans("the orientations turn", m));
    }
    if let Some(v) = joint {
        text.push(spans("the joint column spans", v));
    }
    let refuse = |what: &str, slope: f64, sigma: f64| {
        Error::geometry(format!(
            "{what} disagree ({}; slope {slope:.4} where 1 +- {:.4} is expected): the joint column's unit, the sweep or the marker is not what it should be",
            text.join(", "),
            5.0 * sigma
        ))
    };
    // (a NaN slope or sigma is bad too)
    let bad = |slope: f64, sigma: f64| {
        !matches!(
            (slope - 1.0).abs().partial_cmp(&(0.2 + 5.0 * sigma)),
            Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
        )
    };
    match (&fit.motion, joint) {
        (Some(m), Some(v)) => {
            let (slope, sx) = slope_of(v, m);
            let sigma = fit.orientation_noise.unwrap_or(0.0) / sx;
            if bad(slope, sigma) {
                return Err(refuse(
                    "the orientations and the joint column",
                    slope,
                    sigma,
                ));
            }
        }
        (None, Some(v)) => {
            let (slope, sx) = slope_of(v, &arc);
            if bad(slope, arc_noise / sx) {
                return Err(refuse(
                    "the positions' arc and the joint column",
                    slope,
                    arc_noise / sx,
                ));
            }
        }
        _ => {}
    }
    if let Some(m) = &fit.motion {
        let (slope, sx) = slope_of(m, &arc);
        if bad(slope, arc_noise / sx) {
            return Err(refuse(
                "the positions' arc and the orientations",
                slope,
                arc_noise / sx,
            ));
        }
    }
    Ok(())
}

/// The least-squares slope of `y` on `x` and sqrt(sum (x - mean)^2).
pub(super) fn slope_of(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    (sxy / sxx.max(1e-300), sxx.sqrt().max(1e-300))
}

pub(super) fn span_of(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &a| {
            (l.min(a), h.max(a))
        });
    (hi - lo).max(0.0)
}
