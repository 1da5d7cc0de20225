//! Map building on projected corners with noise: accuracy, ambiguity, unlinked markers and
//! disagreeing views.

use crate::support::scene;
use scene::*;
use tarantula_vision::map::builder::{self, Issue, Settings};

fn settings() -> Settings {
    Settings {
        marker_size: SIZE,
        origin: None,
        focal_px: FOCAL,
        max_rms_px: 3.0,
    }
}

#[test]
fn twenty_markers_sixty_views_within_a_millimetre() {
    let truth = three_boards();
    assert_eq!(truth.len(), 20);
    let cams = views(&truth, 60, 1);
    let obs = observe(&truth, &cams, 0.3, 2);
    let m = builder::build(&obs, &settings()).unwrap();
    let (rms, missing) = corner_rms(&truth, &m);
    assert!(
        missing.is_empty(),
        "missing {missing:?}, issues {:?}",
        m.issues
    );
    assert!(rms < 1e-3, "corner RMS {rms} m");
    assert!(m.rms_px < 0.5, "{}", m.rms_px);
    assert_eq!(m.views.len(), 60);
    println!(
        "corner RMS {:.3} mm, reprojection {:.3} px, {} iterations",
        rms * 1e3,
        m.rms_px,
        m.iterations
    );
}

#[test]
fn unlinked_markers_and_bad_observations_are_reported() {
    let truth = three_boards();
    let cams = views(&truth, 60, 3);
    let mut obs = observe(&truth, &cams, 0.2, 4);
    // Two far markers seen together only in two extra views: a component of their own.
    let far = vec![
        (98, nalgebra::Isometry3::translation(5.0, 0.0, 0.0)),
        (99, nalgebra::Isometry3::translation(5.3, 0.0, 0.0)),
    ];
    let far_cams: Vec<_> = [0.0, 0.1]
        .iter()
        .map(|dx| {
            nalgebra::Isometry3::from_parts(
                nalgebra::Translation3::new(5.15 + dx, 0.0, 1.5),
                nalgebra::UnitQuaternion::from_axis_angle(
                    &nalgebra::Vector3::x_axis(),
                    std::f64::consts::PI,
                ),
            )
        })
        .collect();
    for mut o in observe(&far, &far_cams, 0.3, 5) {
        o.view += 60;
        obs.push(o);
    }
    // One observation moved 15 px sideways in view 7: it cannot fit the others.
    let bad = obs.iter().position(|o| o.view == 7).unwrap();
    let bad_id = obs[bad].id;
    for c in &mut obs[bad].corners {
        c.x += 15.0 / FOCAL;
    }
    let m = builder::build(&obs, &settings()).unwrap();
    let unlinked: Vec<u32> = m
        .issues
        .iter()
        .filter_map(|i| match i {
            Issue::Unlinked { id, views } => {
                assert_eq!(views, &[60, 61]);
                Some(*id)
            }
            _ => None,
        })
        .collect();
    assert_eq!(unlinked, [98, 99]);
    assert!(m.issues.contains(&Issue::Unplaced { view: 60 }));
    assert!(
        m.issues.iter().any(|i| matches!(i, Issue::Rejected { view: 7, id, rms_px } if *id == bad_id && *rms_px > 3.0)),
        "{:?}",
        m.issues
    );
    let rejected = m
        .issues
        .iter()
        .filter(|i| matches!(i, Issue::Rejected { .. }))
        .count();
    assert_eq!(rejected, 1, "{:?}", m.issues);
    let (rms, missing) = corner_rms(&truth, &m);
    assert!(missing.is_empty());
    assert!(rms < 1e-3, "{rms}");
}

#[test]
fn repeated_ids_and_empty_input_are_refused() {
    let truth = three_boards();
    let cams = views(&truth, 5, 6);
    let mut obs = observe(&truth, &cams, 0.0, 7);
    assert!(builder::build(&[], &settings()).is_err());
    let copy = obs[0].clone();
    obs.push(copy);
    let e = builder::build(&obs, &settings()).unwrap_err().to_string();
    assert!(e.contains("seen twice"), "{e}");
    let mut s = settings();
    s.origin = Some(1000);
    let e = builder::build(&obs[..obs.len() - 1], &s)
        .unwrap_err()
        .to_string();
    assert!(e.contains("origin marker 1000"), "{e}");
}

#[test]
fn ippe_gives_both_solutions_with_the_truth_first() {
    // A marker 1.5 m ahead, tilted 40 deg: two distinct solutions, the true one best.
    let pose = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(0.1, -0.05, 1.5),
        nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI + 0.7, 0.2, 0.1),
    );
    let marker = vec![(5, pose)];
    let obs = observe(&marker, &[nalgebra::Isometry3::identity()], 0.0, 0);
    let sols = builder::ippe(&obs[0].corners, SIZE).unwrap();
    assert_eq!(sols.len(), 2);
    assert!(sols[0].0.rotation.angle_to(&pose.rotation) < 1e-6);
    assert!((sols[0].0.translation.vector - pose.translation.vector).norm() < 1e-6);
    assert!(sols[1].0.rotation.angle_to(&pose.rotation) > 0.1);
}
