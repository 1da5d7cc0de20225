//! Pose fits of short sweeps with the marker near the axis, from a generator written here:
//! random axes, markers 20-60 mm off the axis, sweeps of 10-90 deg, 1-3 mm position noise and
//! 0.05-0.3 deg rotation noise drawn as rotation vectors, joint values in degrees. The fitted
//! direction must keep the sense of the measured rotation, with an error no larger than what
//! the rotations alone give; joint columns that contradict the motion must be refused.

use nalgebra::{Matrix3, Unit, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use tarantula::fit::{self, FitOptions, KindChoice, SweepTable};
use tarantula::units::Quantity;

fn gauss(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    Vector3::from_fn(|_, _| {
        let z: f64 = StandardNormal.sample(rng);
        z
    })
}

struct Case {
    axis: Vector3<f64>,
    table: SweepTable,
    true_angles: Vec<f64>,
}

/// A sweep of `n` poses over `span_deg`, marker `offset_m` off the axis, with noise.
fn case(
    rng: &mut ChaCha8Rng,
    n: usize,
    span_deg: f64,
    offset_m: f64,
    sigma_m: f64,
    sigma_deg: f64,
) -> Case {
    let axis = gauss(rng).normalize();
    let centre = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(0.0..2.0),
    );
    let radial = axis.cross(&gauss(rng)).normalize();
    let marker = centre + offset_m * radial + rng.random_range(-0.05..0.05) * axis;
    let r0 = UnitQuaternion::from_scaled_axis(gauss(rng) * 2.0);
    let q0: f64 = rng.random_range(-60.0..60.0);
    let mut t = SweepTable {
        values_header: Some("q_deg".into()),
        values_quantity: Some(Quantity::Angle),
        ..Default::default()
    };
    let (mut values, mut rotations, mut angles) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..n {
        let q = q0 + span_deg * k as f64 / (n - 1) as f64;
        let a = (q - q0).to_radians();
        let turn = UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), a);
        t.points
            .push(centre + turn * (marker - centre) + sigma_m * gauss(rng));
        let noise = UnitQuaternion::from_scaled_axis(sigma_deg.to_radians() * gauss(rng));
        rotations.push(turn * r0 * noise);
        values.push(q.to_radians());
        angles.push(a);
        t.lines.push(k as u64 + 2);
    }
    t.values = Some(values);
    t.rotations = Some(rotations);
    Case {
        axis,
        table: t,
        true_angles: angles,
    }
}

/// The axis the rotations alone give at their maximum likelihood: the left singular vector of
/// the largest singular value of the summed rotation matrices, signed by the joint values.
fn rotations_only_axis(c: &Case) -> Vector3<f64> {
    let rots = c.table.rotations.as_ref().unwrap();
    let sum: Matrix3<f64> = rots
        .iter()
        .map(|q| q.to_rotation_matrix().into_inner())
        .sum();
    let svd = sum.svd(true, false);
    let u = svd
        .u
        .unwrap()
        .column(svd.singular_values.imax())
        .into_owned();
    // Sense: the turn from the first to the last pose about u is positive.
    let rel = rots[rots.len() - 1] * rots[0].inverse();
    if rel.scaled_axis().dot(&u) >= 0.0 {
        u
    } else {
        -u
    }
}

const AUTO: FitOptions = FitOptions {
    kind: KindChoice::Auto,
    robust: true,
};

#[test]
fn short_sweeps_near_the_axis_keep_the_sense_of_the_rotation() {
    let mut rng = ChaCha8Rng::seed_from_u64(2023);
    let (mut reversed, mut refused, mut trials) = (0, 0, 0);
    let (mut err2, mut floor2, mut z2, mut zd2) = (0.0, 0.0, 0.0, 0.0);
    for _ in 0..1000 {
        let offset = rng.random_range(0.02..0.06);
        let span = rng.random_range(10.0..90.0);
        let sigma_m = rng.random_range(0.001..0.003);
        let sigma_deg = rng.random_range(0.05..0.3);
        let n = rng.random_range(10..=30);
        let c = case(&mut rng, n, span, offset, sigma_m, sigma_deg);
        trials += 1;
        match fit::fit_sweep(&c.table, AUTO) {
            Ok(f) => {
                assert_eq!(f.kind.name(), "revolute");
                if f.direction.dot(&c.axis) < 0.0 {
                    reversed += 1;
                }
                err2 += f.direction.angle(&c.axis).powi(2);
                floor2 += rotations_only_axis(&c).angle(&c.axis).powi(2);
                // The arc is the sweep's, not a circle's worth.
                let span_fit = f.span.to_degrees();
                assert!(
                    (span_fit - span).abs() < 0.2 * span + 3.0,
                    "arc {span_fit} for {span}"
                );
                // The radius within 5 of its stated sigmas.
                let (r, rs) = (f.radius.unwrap(), f.radius_sigma.unwrap());
                assert!(
                    (r - offset).abs() < 5.0 * rs,
                    "radius {r} +- {rs} for {offset}"
                );
                z2 += ((r - offset) / rs).powi(2);
                zd2 += (f.direction.angle(&c.axis) / f.direction_sigma).powi(2);
            }
            Err(_) => refused += 1,
        }
    }
    assert_eq!(reversed, 0, "{reversed} of {trials} reversed");
    assert!(refused <= trials / 100, "{refused} of {trials} refused");
    let (err, floor) = (err2.sqrt(), floor2.sqrt());
    // The stated sigmas are calibrated: radius error / sigma has RMS near 1, and so has the
    // direction error / sigma (two components: RMS sqrt 2 / sqrt 2 with the RMS-angle sigma).
    let ok = (trials - refused) as f64;
    let (zr, zd) = ((z2 / ok).sqrt(), (zd2 / ok).sqrt());
    eprintln!(
        "{trials} fits, {reversed} reversed, {refused} refused; direction {err} floor {floor} radius z {zr} direction z {zd}"
    );
    assert!((0.8..1.25).contains(&zr), "radius error / sigma RMS {zr}");
    assert!(
        (0.8..1.25).contains(&zd),
        "direction error / sigma RMS {zd}"
    );
    assert!(
        err <= 1.2 * floor,
        "direction error {err} against the rotations' {floor}"
    );
}

#[test]
fn the_fitted_angles_follow_the_rotations() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let c = case(&mut rng, 20, 30.0, 0.03, 0.003, 0.2);
    let f = fit::fit_sweep(&c.table, AUTO).unwrap();
    let m = f.motion.as_ref().unwrap();
    // Angles relative to the first: within a few rotation sigmas of the truth.
    for (a, t) in m.iter().zip(&c.true_angles) {
        let d = (a - m[0]) - (t - c.true_angles[0]);
        assert!(d.abs() < 5.0 * 0.2f64.to_radians(), "{d}");
    }
}

#[test]
fn joint_columns_that_contradict_the_rotations_are_refused() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    // Degrees written as radians: the joint column spans 57 times the turn.
    let mut c = case(&mut rng, 20, 60.0, 0.04, 0.002, 0.1);
    let good = fit::fit_sweep(&c.table, AUTO);
    assert!(good.is_ok(), "{good:?}");
    if let Some(v) = c.table.values.as_mut() {
        v.iter_mut().for_each(|x| *x = x.to_degrees());
    }
    let e = fit::fit_sweep(&c.table, AUTO).unwrap_err().to_string();
    assert!(
        e.contains("joint column") && e.contains("orientations turn"),
        "{e}"
    );
    // A stuck joint: the column moves 60 deg, the marker and its orientation do not.
    let mut c = case(&mut rng, 20, 60.0, 0.04, 0.002, 0.1);
    let p0 = c.table.points[0];
    let r0 = c.table.rotations.as_ref().unwrap()[0];
    for (k, p) in c.table.points.iter_mut().enumerate() {
        *p = p0 + 0.001 * gauss(&mut rng);
        c.table.rotations.as_mut().unwrap()[k] =
            r0 * UnitQuaternion::from_scaled_axis(0.1f64.to_radians() * gauss(&mut rng));
    }
    let e = fit::fit_sweep(&c.table, AUTO).unwrap_err().to_string();
    assert!(e.contains("did not turn"), "{e}");
    // A revolute sweep labelled as a length.
    let mut c = case(&mut rng, 20, 60.0, 0.04, 0.002, 0.1);
    c.table.values_header = Some("q_m".into());
    c.table.values_quantity = Some(Quantity::Length);
    let e = fit::fit_sweep(&c.table, AUTO).unwrap_err().to_string();
    assert!(e.contains("revolute joint's motion"), "{e}");
}

#[test]
fn rotation_outliers_are_rejected() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut with, mut clean) = (0.0, 0.0);
    for _ in 0..20 {
        let c = case(&mut rng, 20, 60.0, 0.04, 0.002, 0.1);
        let f0 = fit::fit_sweep(&c.table, AUTO).unwrap();
        clean += f0.direction.angle(&c.axis).powi(2);
        let mut bad = c.table.clone();
        let rots = bad.rotations.as_mut().unwrap();
        for k in [3, 12] {
            rots[k] *=
                UnitQuaternion::from_scaled_axis(gauss(&mut rng).normalize() * 10f64.to_radians());
        }
        bad.points[7] += Vector3::new(0.1, 0.0, 0.0);
        let f = fit::fit_sweep(&bad, AUTO).unwrap();
        for k in [3, 7, 12] {
            assert!(f.rejected.contains(&k), "{:?}", f.rejected);
        }
        assert!(f.rejected.len() <= 4, "{:?}", f.rejected);
        with += f.direction.angle(&c.axis).powi(2);
    }
    assert!(
        with.sqrt() < 1.3 * clean.sqrt(),
        "{} vs {}",
        with.sqrt(),
        clean.sqrt()
    );
}
