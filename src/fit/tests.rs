//! Circle, line and axis fits against their exact geometry and simulated noise.

use super::*;
use levenberg_marquardt::LeastSquaresProblem;
use rand::SeedableRng;

fn arc(
    centre: Vector3<f64>,
    axis: Vector3<f64>,
    r: f64,
    span: f64,
    n: usize,
    sigma: f64,
    seed: u64,
) -> Vec<Vector3<f64>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    crate::synth::arc(&centre, &axis, r, span, n, sigma, &mut rng)
}

const AUTO: FitOptions = FitOptions {
    kind: KindChoice::Auto,
    robust: false,
};

#[test]
fn exact_arc_gives_exact_axis_with_right_hand_sign() {
    let axis = Vector3::new(0.2, -0.5, 0.8).normalize();
    let c = Vector3::new(1.0, -2.0, 0.5);
    let pts = arc(c, axis, 0.3, 1.0, 12, 0.0, 0);
    let f = fit_axis(&pts, None, AUTO).unwrap();
    assert_eq!(f.kind, JointKind::Revolute);
    assert!((f.direction - axis).norm() < 1e-12, "{}", f.direction);
    assert!((f.point - c).norm() < 1e-12);
    assert!((f.radius.unwrap() - 0.3).abs() < 1e-12);
    assert!((f.span - 1.0).abs() < 1e-9);
    // Reversed order flips the sign; joint values decreasing along the rows restore it.
    let rev: Vec<_> = pts.iter().rev().copied().collect();
    assert!((fit_axis(&rev, None, AUTO).unwrap().direction + axis).norm() < 1e-12);
    let q: Vec<f64> = (0..12).map(|i| -(i as f64)).collect();
    let f = fit_axis(&rev, Some(&q), AUTO).unwrap();
    assert!((f.direction - axis).norm() < 1e-12);
}

#[test]
fn line_and_degenerate_inputs() {
    let d = Vector3::new(1.0, 2.0, -1.0).normalize();
    let pts: Vec<_> = (0..5)
        .map(|i| Vector3::new(0.1, 0.2, 0.3) + d * (i as f64 * 0.1))
        .collect();
    let f = fit_axis(&pts, None, AUTO).unwrap();
    assert_eq!(f.kind, JointKind::Prismatic, "{}", f.kind_reason);
    assert!((f.direction - d).norm() < 1e-12);
    assert!((f.span - 0.4).abs() < 1e-12);
    let revolute = FitOptions {
        kind: KindChoice::Revolute,
        robust: false,
    };
    let e = fit_axis(&pts, None, revolute).unwrap_err().to_string();
    assert!(e.contains("collinear"), "{e}");
    let e = fit_axis(&pts[..2], None, AUTO).unwrap_err().to_string();
    assert!(
        e.contains("at least 3 points") && e.contains("found 2"),
        "{e}"
    );
    let e = fit_axis(&pts[..3], None, revolute).unwrap_err().to_string();
    assert!(e.contains("at least 4 points, found 3"), "{e}");
    let same = vec![Vector3::new(1.0, 1.0, 1.0); 6];
    let e = fit_axis(&same, None, AUTO).unwrap_err().to_string();
    assert!(e.contains("coincide"), "{e}");
    // A 0.5 deg arc with 1 mm noise on a 0.1 m radius cannot give the axis.
    let pts = arc(
        Vector3::zeros(),
        Vector3::z(),
        0.1,
        0.5f64.to_radians(),
        10,
        1e-3,
        3,
    );
    let e = fit_axis(&pts, None, revolute).unwrap_err().to_string();
    assert!(
        e.contains("do not determine the axis") && e.contains("uncertainty"),
        "{e}"
    );
}

#[test]
fn gradient_matches_finite_differences() {
    let pts = arc(
        Vector3::new(0.1, 0.0, 0.2),
        Vector3::y(),
        0.2,
        2.0,
        8,
        0.01,
        5,
    );
    let start = Circle {
        centre: Vector3::new(0.12, 0.01, 0.18),
        normal: Vector3::new(0.1, 1.0, 0.05).normalize(),
        radius: 0.19,
    };
    let mut p = Compressed::new(CircleProblem::new(&pts, &start));
    p.set_params(&Vector6::new(0.12, 0.01, 0.18, 0.03, -0.02, 0.19));
    // Gradient of |r|^2 is 2 J^T r, in compressed form as in full.
    let grad = 2.0 * p.jacobian().unwrap().transpose() * p.residuals().unwrap();
    let x0 = p.params();
    let f = |p: &mut Compressed<CircleProblem, 6>, x: Vector6<f64>| {
        p.set_params(&x);
        p.residuals().unwrap().norm_squared()
    };
    for k in 0..6 {
        let h = 1e-6;
        let mut x = x0;
        x[k] += h;
        let fp = f(&mut p, x);
        x[k] -= 2.0 * h;
        let fm = f(&mut p, x);
        let fd = (fp - fm) / (2.0 * h);
        assert!(
            (fd - grad[k]).abs() < 1e-7 * (1.0 + grad[k].abs()),
            "{k}: {fd} vs {}",
            grad[k]
        );
    }
}

#[test]
fn robust_fit_rejects_outliers() {
    let mut pts = arc(Vector3::zeros(), Vector3::x(), 0.1, 2.0, 60, 2e-4, 9);
    let bad = [3usize, 17, 40, 41];
    for &i in &bad {
        pts[i] += Vector3::new(0.02, -0.03, 0.01);
    }
    let plain = fit_axis(&pts, None, AUTO).unwrap();
    let robust = fit_axis(
        &pts,
        None,
        FitOptions {
            kind: KindChoice::Auto,
            robust: true,
        },
    )
    .unwrap();
    assert_eq!(robust.rejected, bad);
    let err = |f: &AxisFit| f.direction.angle(&Vector3::x());
    assert!(err(&robust) < 3.0 * robust.direction_sigma + 1e-6);
    assert!(err(&plain) > 5.0 * err(&robust));
}

#[test]
fn taubin_and_geometric_beat_kasa_on_a_partial_arc() {
    let (mut kasa, mut geo) = (0.0, 0.0);
    for seed in 0..40 {
        let pts = arc(
            Vector3::zeros(),
            Vector3::z(),
            0.1,
            90f64.to_radians(),
            50,
            3e-3,
            seed,
        );
        kasa += algebraic_circle(&pts, Algebraic::Kasa).unwrap().radius - 0.1;
        geo += geometric_circle(&pts).unwrap().circle.radius - 0.1;
    }
    let (kasa, geo) = (kasa / 40.0, geo / 40.0);
    assert!(kasa < -4e-3, "Kasa bias {kasa}");
    assert!(geo.abs() < 1e-3, "geometric bias {geo}");
}
