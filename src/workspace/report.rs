//! The `workspace` summary as a JSON document (`tarantula-workspace-summary/1`).

use super::{DrainCheck, Plan, Range, Summary};
use crate::model::Model;
use serde_json::json;

fn range_json(r: &Range) -> serde_json::Value {
    if r.is_empty() {
        serde_json::Value::Null
    } else {
        json!([r.min, r.max])
    }
}

/// The summary document of a sweep of `plan` (`psi_deg` its pavement inclination): extents,
/// trunk heights, wheel track and base, and with `drain` whether and how the robot stands on it.
pub fn summary_json(
    model: &Model,
    plan: &Plan,
    s: &Summary,
    drain: Option<&DrainCheck>,
    psi_deg: f64,
) -> serde_json::Value {
    let names = model.joint_names();
    let extent = |e: &super::Extent| json!({"x_m": range_json(&e.x), "y_m": range_json(&e.y), "z_m": range_json(&e.z)});
    let mut doc = json!({
        "format": "tarantula-workspace-summary/1",
        "model": model.name,
        "samples": s.samples,
        "rejected_samples": s.rejected,
        "constrained": plan.constrained,
        "psi_deg": psi_deg,
        "sampled_joints": plan.sampled.iter().map(|&(j, _, _)| names[j].clone()).collect::<Vec<_>>(),
        "extent": extent(&s.all),
        "legs": plan.legs.iter().zip(&s.per_leg).map(|(&l, e)| (model.legs[l].name.clone(), extent(e))).collect::<serde_json::Map<_, _>>(),
        "trunk_height_m": range_json(&s.height),
        "track_m": range_json(&s.track),
        "wheelbase_m": range_json(&s.wheelbase),
    });
    if let Some(check) = drain {
        let d = &check.drain;
        let fits = s.fitting > 0;
        let rule = format!(
            "every wheel contact within {} m of its pavement line (the lines from the channel lips at |x| = {} m to the walls at |x| = {} m, rising at psi = {} deg, under a level trunk centred over the channel) and the trunk origin above the lips, at most the {} m depth",
            check.tolerance,
            0.5 * d.channel,
            0.5 * d.width,
            psi_deg,
            d.depth
        );
        let verdict = if s.height.is_empty() {
            "no stance: sample legs on both sides and both ends of the trunk to judge a drain"
                .to_string()
        } else if fits {
            format!(
                "fits: {} of {} samples stand on the drain, {rule}: track {:.3}..{:.3} m, trunk {:.3}..{:.3} m above the lips",
                s.fitting,
                s.samples,
                s.fitting_track.min,
                s.fitting_track.max,
                s.fitting_height.min,
                s.fitting_height.max,
            )
        } else if s.pavement_distance.is_empty() {
            format!(
                "does not fit: no sample has every wheel contact between the channel lips and the walls; checked: {rule} (track reached {:.3}..{:.3} m)",
                s.track.min, s.track.max
            )
        } else {
            format!(
                "does not fit: no sample stands on the drain; checked: {rule}; of the samples with every wheel laterally on a pavement, the closest has a contact {:.4} m from its line (independent legs rarely put four wheels on two lines: `stance` plans one that does)",
                s.pavement_distance.min
            )
        };
        doc["drain"] = json!({
            "width_m": d.width, "channel_m": d.channel, "depth_m": d.depth, "psi_deg": psi_deg,
            "tolerance_m": check.tolerance,
            "fits": fits, "fitting_samples": s.fitting,
            "closest_m": if s.pavement_distance.is_empty() { serde_json::Value::Null } else { json!(s.pavement_distance.min) },
            "trunk_height_m": range_json(&s.fitting_height), "track_m": range_json(&s.fitting_track),
            "verdict": verdict,
        });
    }
    doc
}
