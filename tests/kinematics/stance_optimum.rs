//! The stance planner against a dense brute-force search over the joint space: on flat ground,
//! the paper's drain, the stepped street of `data/profile-steps.csv`, a slope and a profile
//! with a ceiling, no stance of the search scores better than the plan (the stated objective:
//! clearance plus a thousandth of the smallest width margin). The search is written here from
//! the model's forward kinematics alone: the driver joint, the first leg's slide and pavement
//! and the trunk's lateral position on grids, the trunk's height from the first wheel on its
//! pavement, every other leg's slide solved on the line the forward kinematics traces.

use nalgebra::Vector2;
use tarantula::error::Location;
use tarantula::fk::{self, Frame};
use tarantula::model::Model;
use tarantula::stance::profile::Profile;
use tarantula::stance::{Objective, Options, Planner};
use tarantula::units::deg;
use tarantula::workspace::Drain;

fn nominal() -> Model {
    Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap()
}

fn polyline(points: &[(f64, f64)], ceiling: Option<f64>) -> Profile {
    let p: Vec<Vector2<f64>> = points.iter().map(|&(x, z)| Vector2::new(x, z)).collect();
    Profile::from_points(&Location::default(), &p, deg(45.0), ceiling).unwrap()
}

type V = Vector2<f64>;

fn cross(a: V, b: V) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Whether segments p-q and a-b meet.
fn meet(p: V, q: V, a: V, b: V) -> bool {
    let (d1, d2) = (q - p, b - a);
    let den = cross(d1, d2);
    if den.abs() < 1e-300 {
        // parallel: collinear overlap counts as meeting
        if cross(a - p, d1).abs() > 1e-12 * (1.0 + d1.norm()) {
            return false;
        }
        let l2 = d1.norm_squared().max(1e-300);
        let (s0, s1) = ((a - p).dot(&d1) / l2, (b - p).dot(&d1) / l2);
        return s0.min(s1) <= 1.0 && s0.max(s1) >= 0.0;
    }
    let t = cross(a - p, d2) / den;
    let s = cross(a - p, d1) / den;
    (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s)
}

fn point_segment(x: V, a: V, b: V) -> f64 {
    let d = b - a;
    let t = ((x - a).dot(&d) / d.norm_squared().max(1e-300)).clamp(0.0, 1.0);
    (a + d * t - x).norm()
}

fn segment_segment(p: V, q: V, a: V, b: V) -> f64 {
    if meet(p, q, a, b) {
        return 0.0;
    }
    point_segment(p, a, b)
        .min(point_segment(q, a, b))
        .min(point_segment(a, p, q))
        .min(point_segment(b, p, q))
}

/// What a leg does on one pavement for one driver value: the contact and knee as lines in its
/// slide (trunk frame, x-z), the distal joint that sets its steering axis normal to the pavement.
struct Line {
    segment: usize,
    contact0: V,
    contact1: V,
    knee0: V,
    knee1: V,
    hip: V,
}

fn xz(v: nalgebra::Vector3<f64>) -> V {
    V::new(v.x, v.z)
}

/// The best score by brute force (clearance + 1e-3 of the smallest width margin), and its
/// clearance.
fn brute_force(model: &Model, half_breadth: f64, profile: &Profile) -> (f64, f64) {
    let legs = model.legs.len();
    let offsets: Vec<usize> = (0..legs).map(|l| model.leg_offset(l)).collect();
    let driver = (0..model.joint_count())
        .find(|&j| offsets.contains(&j) && !model.is_dependent(j))
        .unwrap();
    let dj = model.joint(driver);
    let segs: Vec<(usize, V, V)> = profile
        .segments()
        .filter(|(i, _, _)| profile.pavement[*i])
        .collect();
    let all: Vec<(V, V)> = profile.segments().map(|(_, a, b)| (a, b)).collect();
    // which way a steering axis points: as the one of the first leg, straight, on flat ground
    let up = {
        let q = vec![0.0; model.legs[0].joints.len()];
        fk::joint_axis(&model.legs[0], &q, 3, Frame::Trunk).1.z >= 0.0
    };
    let (xmin, xmax, _, _) = profile.bounds();
    let mut best = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    const DRIVER: usize = 61;
    const SLIDE: usize = 49;
    const LATERAL: usize = 121;
    for di in 0..DRIVER {
        let mut q = vec![0.0; model.joint_count()];
        q[driver] = dj.min + (dj.max - dj.min) * di as f64 / (DRIVER - 1) as f64;
        model.apply_constraints(&mut q, 0.0);
        // per leg, its lines on each pavement
        let lines: Vec<Vec<Line>> = (0..legs)
            .map(|l| {
                let leg = &model.legs[l];
                let mut lq = q[offsets[l]..offsets[l] + leg.joints.len()].to_vec();
                if !leg.joints[0].within_limits(lq[0]) {
                    return Vec::new();
                }
                let mut out = Vec::new();
                for &(i, a, b) in &segs {
                    let d = (b - a).normalize();
                    let normal = V::new(-d.y, d.x) * if up { 1.0 } else { -1.0 };
                    // the distal joint turning the steering axis onto the normal: the axis
                    // angle in the x-z plane is linear in theta3 (axes along the trunk's y)
                    let angle = |lq: &mut Vec<f64>, t3: f64| {
                        lq[2] = t3;
                        let s = xz(fk::joint_axis(leg, lq, 3, Frame::Trunk).1);
                        s.y.atan2(s.x)
                    };
                    let a0 = angle(&mut lq, 0.0);
                    let rate = tarantula::units::wrap_pi(angle(&mut lq, 1.0) - a0);
                    let need = tarantula::units::wrap_pi(normal.y.atan2(normal.x) - a0) / rate;
                    let j3 = &leg.joints[2];
                    let Some(t3) = [-2.0, -1.0, 0.0, 1.0, 2.0]
                        .map(|k| need + k * std::f64::consts::TAU)
                        .into_iter()
                        .find(|t| j3.within_limits(*t))
                    else {
                        continue;
                    };
                    lq[2] = t3;
                    let mut frames = Vec::new();
                    let mut at = |b2: f64| {
                        lq[1] = b2;
                        fk::frames(leg, &lq, Frame::Trunk, &mut frames);
                        (
                            xz(frames[frames.len() - 1].translation.vector),
                            xz(frames[2].translation.vector),
                        )
                    };
                    let (c0, k0) = at(0.0);
                    let (c1, k1) = at(1.0);
                    out.push(Line {
                        segment: i,
                        contact0: c0,
                        contact1: c1,
                        knee0: k0,
                        knee1: k1,
                        hip: xz(leg.base().translation.vector),
                    });
                }
                out
            })
            .collect();
        if lines.iter().any(Vec::is_empty) {
            continue;
        }
        // whether a leg landing with slide b2 at trunk t is valid: its margin, or None
        let valid = |l: usize, line: &Line, b2: f64, t: V| -> Option<f64> {
            let slide = &model.legs[l].joints[1];
            if !slide.within_limits(b2) {
                return None;
            }
            let (_, a, b) = segs.iter().find(|s| s.0 == line.segment).unwrap();
            let c = line.contact0 + (line.contact1 - line.contact0) * b2 + t;
            let along = (c - a).dot(&(b - a)) / (b - a).norm_squared();
            let len = (b - a).norm();
            if point_segment(c, *a, *b) > 1e-9 || !(-1e-12..=1.0 + 1e-12).contains(&along) {
                return None;
            }
            let knee = line.knee0 + (line.knee1 - line.knee0) * b2 + t;
            let hip = line.hip + t;
            // the leg through the profile: hip-knee anywhere, knee-contact short of the contact
            let cut = c - (c - knee) * (1e-9 / (c - knee).norm().max(1e-300));
            for &(pa, pb) in &all {
                if meet(hip, knee, pa, pb) || meet(knee, cut, pa, pb) {
                    return None;
                }
            }
            Some(len * along.min(1.0 - along).max(0.0))
        };
        for line0 in &lines[0] {
            let (_, a, b) = segs.iter().find(|s| s.0 == line0.segment).unwrap();
            if b.x <= a.x {
                continue;
            }
            for si in 0..SLIDE {
                let slide = &model.legs[0].joints[1];
                let b2 = slide.min + (slide.max - slide.min) * si as f64 / (SLIDE - 1) as f64;
                let c = line0.contact0 + (line0.contact1 - line0.contact0) * b2;
                for xi in 0..LATERAL {
                    let x = xmin + (xmax - xmin) * xi as f64 / (LATERAL - 1) as f64;
                    let cx = x + c.x;
                    if cx < a.x || cx > b.x {
                        continue;
                    }
                    let z = a.y + (b.y - a.y) * (cx - a.x) / (b.x - a.x) - c.y;
                    let t = V::new(x, z);
                    let Some(mut margin) = valid(0, line0, b2, t) else {
                        continue;
                    };
                    let mut ok = true;
                    for (l, ls) in lines.iter().enumerate().skip(1) {
                        // the slide that puts the contact on each pavement's line
                        let found = ls
                            .iter()
                            .filter_map(|line| {
                                let (_, a, b) = segs.iter().find(|s| s.0 == line.segment).unwrap();
                                let v = line.contact1 - line.contact0;
                                let d = b - a;
                                let den = cross(v, d);
                                if den.abs() < 1e-12 {
                                    return None;
                                }
                                let b2 = cross(a - (line.contact0 + t), d) / den;
                                valid(l, line, b2, t)
                            })
                            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
                        match found {
                            Some(m) => margin = margin.min(m),
                            None => {
                                ok = false;
                                break;
                            }
                        }
                    }
                    if !ok || profile.ceiling.is_some_and(|c| z > c) {
                        continue;
                    }
                    let (left, right) =
                        (t - V::new(half_breadth, 0.0), t + V::new(half_breadth, 0.0));
                    let above = profile
                        .points
                        .iter()
                        .filter(|p| p.x >= left.x && p.x <= right.x)
                        .all(|p| p.y < z)
                        && profile.distance_to_point(&left) > 0.0;
                    if !above {
                        continue;
                    }
                    let clearance = all
                        .iter()
                        .map(|&(pa, pb)| segment_segment(left, right, pa, pb))
                        .fold(f64::INFINITY, f64::min);
                    let score = clearance + 1e-3 * margin;
                    if clearance > 0.0 && score > best.0 {
                        best = (score, clearance);
                    }
                }
            }
        }
    }
    best
}

fn options() -> Options {
    Options {
        objective: Objective::Clearance,
        min_clearance: 0.0,
        min_margin: 0.0,
    }
}

#[test]
fn no_stance_of_a_dense_search_has_more_clearance_than_the_plan() {
    let model = nominal();
    let planner = Planner::new(&model).unwrap();
    let drain = Profile::drain(
        &Drain {
            width: 1.5,
            channel: 0.4,
            depth: 0.8,
        },
        deg(10.0),
    )
    .unwrap();
    let steps = Profile::read(
        concat!(env!("CARGO_MANIFEST_DIR"), "/data/profile-steps.csv"),
        deg(45.0),
        None,
    )
    .unwrap();
    let profiles = [
        ("flat", polyline(&[(-1.0, 0.0), (1.0, 0.0)], None)),
        ("drain", drain),
        ("steps", steps),
        ("slope", polyline(&[(-1.2, -0.15), (1.2, 0.15)], None)),
        (
            "ceiling",
            polyline(
                &[(-1.0, 0.1), (-0.3, 0.1), (-0.3, 0.0), (1.0, 0.0)],
                Some(0.9),
            ),
        ),
    ];
    for (name, profile) in &profiles {
        let (s, _) = planner
            .plan(profile, &options())
            .unwrap_or_else(|(m, _)| panic!("{name}: no stance: {m:?}"));
        let (contact, axis) = planner.check(profile, &s);
        assert!(
            contact <= 1e-9 && axis <= 1e-9,
            "{name}: {contact} m, {axis} rad"
        );
        let (score, clearance) = brute_force(&model, planner.half_breadth(), profile);
        assert!(score.is_finite(), "{name}: the search found no stance");
        assert!(
            s.score >= score - 1e-9 * s.score.abs().max(1.0),
            "{name}: the plan scores {} (clearance {} m), the search {score} (clearance {clearance} m)",
            s.score,
            s.clearance
        );
        if *name == "flat" {
            // every slide at its stroke's end, the legs straight down: 0.47 + 0.48 + 0.1 + 0.035 m
            assert!((s.clearance - 1.085).abs() < 1e-6, "{}", s.clearance);
        }
        if *name == "ceiling" {
            assert!(s.height_margin.unwrap() >= 0.0);
        }
    }
}
