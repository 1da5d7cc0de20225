//! Stance planning against the model's forward kinematics: on the paper's drain and on
//! polylines (symmetric, asymmetric, with steps) every wheel lies on the profile to 1e-9 m,
//! its steering axis normal to its pavement, the trunk level (the plan places it so), every
//! joint within its limits and Eq. 4 kept; an impossible profile gets the closest miss.

use nalgebra::Vector2;
use tarantula::error::Location;
use tarantula::model::Model;
use tarantula::stance::profile::Profile;
use tarantula::stance::{Objective, Options, Planner};
use tarantula::units::deg;
use tarantula::workspace::Drain;

fn nominal() -> Model {
    Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json")).unwrap()
}

fn options(objective: Objective) -> Options {
    Options {
        objective,
        min_clearance: 0.0,
        min_margin: 0.0,
    }
}

fn polyline(points: &[(f64, f64)]) -> Profile {
    let p: Vec<Vector2<f64>> = points.iter().map(|&(x, z)| Vector2::new(x, z)).collect();
    Profile::from_points(&Location::default(), &p, deg(45.0), None).unwrap()
}

/// Checks a stance by forward kinematics and the model's own rules.
fn check(
    model: &Model,
    planner: &Planner,
    profile: &Profile,
    objective: Objective,
) -> tarantula::stance::Stance {
    let (s, rejected) = planner
        .plan(profile, &options(objective))
        .unwrap_or_else(|(m, _)| panic!("no stance: {m:?}"));
    assert!(rejected.searched > 0);
    let (contact, axis) = planner.check(profile, &s);
    assert!(contact <= 1e-9, "wheel {contact} m off the profile");
    assert!(axis <= 1e-9, "steering axis {axis} rad off the normal");
    for (j, v) in s.q.iter().enumerate() {
        assert!(
            model.joint(j).within_limits(*v),
            "{} = {v}",
            model.joint_names()[j]
        );
    }
    // Eq. 4: the proximal joints follow the first one
    let mut coupled = s.q.clone();
    model.apply_constraints(&mut coupled, 0.0);
    for l in 0..model.legs.len() {
        let o = model.leg_offset(l);
        assert!((coupled[o] - s.q[o]).abs() < 1e-12);
    }
    for ls in &s.legs {
        assert!(profile.pavement[ls.segment]);
        assert!(ls.margin >= 0.0);
    }
    assert!(s.clearance > 0.0);
    s
}

#[test]
fn the_paper_drain_and_polylines_get_stances_on_their_pavements() {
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
    for objective in [Objective::Clearance, Objective::Margin, Objective::Low] {
        let s = check(&model, &planner, &drain, objective);
        // below the walls' top, the wheels on the two pavements either side of the channel
        assert!(s.height_margin.unwrap() >= 0.0);
        for ls in &s.legs {
            assert!(ls.contact.x.abs() >= 0.2 - 1e-9 && ls.contact.x.abs() <= 0.75 + 1e-9);
            assert!((ls.slope.abs() - deg(10.0)).abs() < 1e-12);
        }
    }
    let symmetric = polyline(&[(-1.0, 0.3), (-0.6, 0.0), (0.6, 0.0), (1.0, 0.3)]);
    let asymmetric = polyline(&[(-1.0, 0.2), (-0.2, 0.05), (0.3, -0.1), (1.2, -0.1)]);
    let steps = polyline(&[
        (-1.0, 0.0),
        (-0.3, 0.0),
        (-0.3, 0.12),
        (0.3, 0.12),
        (0.3, -0.05),
        (1.0, -0.05),
    ]);
    for p in [&symmetric, &asymmetric, &steps] {
        for objective in [Objective::Clearance, Objective::Margin] {
            check(&model, &planner, p, objective);
        }
    }
}

#[test]
fn an_impossible_profile_gets_the_closest_miss() {
    let model = nominal();
    let planner = Planner::new(&model).unwrap();
    // 0.1 m pavements either side of a 3 m channel: the gap wider than the legs span, the
    // pavements narrower than the trunk (0.1696 m between the hips, the legs swinging outward
    // only): the nearest miss puts the trunk over one pavement, each side 0.0348 m over its end
    let mut p = polyline(&[
        (-1.6, 0.0),
        (-1.5, 0.0),
        (-1.5, -1.0),
        (1.5, -1.0),
        (1.5, 0.0),
        (1.6, 0.0),
    ]);
    p.pavement[2] = false;
    let (miss, rejected) = planner
        .plan(&p, &options(Objective::Clearance))
        .unwrap_err();
    assert!((miss.distance - 0.0348).abs() < 1e-6, "{miss:?}");
    assert!(miss.what.contains("short of a pavement"), "{miss:?}");
    assert!(rejected.counts[0] > 0);
}
