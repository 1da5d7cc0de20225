//! Segmentation of exact polylines: lengths, turns, reversals and degenerate inputs.

use super::*;
use crate::units::deg;

fn path(points: &[Vector3<f64>]) -> Path {
    Path {
        key: Key::Time,
        samples: points
            .iter()
            .enumerate()
            .map(|(i, p)| Sample {
                key: i as f64 * 0.1,
                position: *p,
                orientation: None,
            })
            .collect(),
        skipped: 0,
    }
}

fn polyline(corners: &[Vector3<f64>], step: f64) -> Vec<Vector3<f64>> {
    let mut out = vec![corners[0]];
    for w in corners.windows(2) {
        let n = ((w[1] - w[0]).norm() / step).ceil() as usize;
        out.extend((1..=n).map(|i| w[0] + (w[1] - w[0]) * (i as f64 / n as f64)));
    }
    out
}

#[test]
fn exact_l_path_has_exact_lengths_and_turn() {
    let pts = polyline(
        &[
            Vector3::zeros(),
            Vector3::new(0.0, 4.0, 0.0),
            Vector3::new(1.0, 4.0, 0.0),
        ],
        0.1,
    );
    let split = Split::Auto {
        tolerance: 0.01,
        min_length: 0.05,
    };
    let a = analyse(&path(&pts), &split).unwrap();
    assert_eq!(a.segments.len(), 2);
    assert!((a.segments[0].length() - 4.0).abs() < 1e-9);
    assert!((a.segments[1].length() - 1.0).abs() < 1e-9);
    assert!((a.turns[0].angle - deg(90.0)).abs() < 1e-9);
    assert_eq!(a.segments[0].end_kind, EndKind::Corner);
    assert_eq!(a.unassigned, 0);
}

#[test]
fn reversal_is_split() {
    let pts = polyline(
        &[
            Vector3::zeros(),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.2, 0.0, 0.0),
        ],
        0.05,
    );
    let split = Split::Auto {
        tolerance: 0.01,
        min_length: 0.05,
    };
    let a = analyse(&path(&pts), &split).unwrap();
    assert_eq!(a.segments.len(), 2);
    assert!((a.turns[0].angle - deg(180.0)).abs() < 1e-6, "{:?}", a);
    assert!(
        (a.total_distance() - 1.8).abs() < 0.06,
        "{}",
        a.total_distance()
    );
}

#[test]
fn degenerate_inputs_are_reported() {
    let same = vec![Vector3::new(1.0, 2.0, 3.0); 5];
    let split = Split::Auto {
        tolerance: 0.01,
        min_length: 0.0,
    };
    let e = analyse(&path(&same), &split).unwrap_err().to_string();
    assert!(e.contains("same place") || e.contains("no straight"), "{e}");
    let e = analyse(&path(&same[..1]), &split).unwrap_err().to_string();
    assert!(e.contains("1 usable samples"), "{e}");
    let line = polyline(&[Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0)], 0.1);
    let e = analyse(&path(&line), &Split::At(vec![0.05]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("at least 2"), "{e}");
}
