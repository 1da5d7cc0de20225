//! Axis fits from poses (positions and orientations) on seeded sweeps of a rigid body turning
//! about a known axis, made here: the orientations fix the direction far better than the
//! points alone when the marker is close to the axis, with calibrated uncertainties.

use crate::support::bin;
use nalgebra::{Unit, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use tarantula::fit::{self, FitOptions, KindChoice};

fn gauss(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    Vector3::from_fn(|_, _| {
        let z: f64 = StandardNormal.sample(rng);
        z
    })
}

struct Truth {
    axis: Vector3<f64>,
    centre: Vector3<f64>,
}

/// A body turning 90 deg about `axis` through `centre` in `n` steps; its marker `offset` m from
/// the axis. Positions with `sigma_m`, orientations with `sigma_deg` per axis.
fn sweep(
    offset: f64,
    n: usize,
    sigma_m: f64,
    sigma_deg: f64,
    rng: &mut ChaCha8Rng,
) -> (Truth, Vec<Vector3<f64>>, Vec<UnitQuaternion<f64>>) {
    let axis = Vector3::new(0.3, -0.5, 0.81).normalize();
    let centre = Vector3::new(0.2, 0.7, -0.4);
    let r0 = UnitQuaternion::from_euler_angles(0.4, -1.1, 2.0);
    let radial = axis.cross(&Vector3::x()).normalize();
    let marker = centre + offset * radial + 0.03 * axis;
    let (mut pts, mut rots) = (Vec::new(), Vec::new());
    for k in 0..n {
        let q = std::f64::consts::FRAC_PI_2 * k as f64 / (n - 1) as f64;
        let turn = UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), q);
        pts.push(centre + turn * (marker - centre) + sigma_m * gauss(rng));
        let noise = UnitQuaternion::from_scaled_axis(sigma_deg.to_radians() * gauss(rng));
        rots.push(noise * turn * r0);
    }
    (Truth { axis, centre }, pts, rots)
}

const REVOLUTE: FitOptions = FitOptions {
    kind: KindChoice::Revolute,
    robust: false,
};

#[test]
fn orientations_fix_the_axis_of_a_marker_near_it() {
    for offset in [0.02, 0.035, 0.05] {
        let trials = 150;
        let mut acc = [0.0; 6];
        for seed in 0..trials {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (t, pts, rots) = sweep(offset, 50, 1e-3, 0.05, &mut rng);
            let poses = fit::fit_poses(&pts, Some(&rots), None, REVOLUTE).unwrap();
            let points = fit::fit_axis(&pts, None, REVOLUTE).unwrap();
            let d = t.centre - poses.point;
            acc[0] += poses.direction.angle(&t.axis).powi(2);
            acc[1] += poses.direction_sigma.powi(2);
            acc[2] += (d - d.dot(&poses.direction) * poses.direction).norm_squared();
            acc[3] += poses.position_sigma.powi(2);
            acc[4] += points.direction.angle(&t.axis).powi(2);
            // Both noise levels are estimated from the residuals.
            let r = poses.orientation_noise.unwrap().to_degrees();
            assert!((r - 0.05).abs() < 0.015, "orientation noise {r} deg");
            acc[5] += poses.noise;
        }
        let [e_dir, s_dir, e_pos, s_pos, e_points, _] = acc.map(|x| (x / trials as f64).sqrt());
        let noise = acc[5] / trials as f64;
        assert!((noise - 1e-3).abs() < 1.5e-4, "position noise {noise}");
        assert!(
            e_points >= 3.0 * e_dir,
            "offset {offset}: points {e_points} rad, poses {e_dir} rad"
        );
        for (e, s) in [(e_dir, s_dir), (e_pos, s_pos)] {
            assert!(
                e / s <= 1.5 && s / e <= 1.5,
                "offset {offset}: actual {e}, reported {s}"
            );
        }
    }
}

#[test]
fn fit_joint_reads_a_pose_table_and_skips_lost_rows() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (t, pts, rots) = sweep(0.03, 40, 1e-3, 0.05, &mut rng);
    let mut csv = String::from("frame,t_s,status,markers,x_m,y_m,z_m,qw,qx,qy,qz\n");
    for (k, (p, r)) in pts.iter().zip(&rots).enumerate() {
        if k % 10 == 3 {
            csv += &format!("{k},{},lost,0,,,,,,,\n", k as f64 * 0.1);
        }
        let q = r.quaternion();
        csv += &format!(
            "{k},{},ok,4,{},{},{},{},{},{},{}\n",
            k as f64 * 0.1,
            p.x,
            p.y,
            p.z,
            q.w,
            q.i,
            q.j,
            q.k
        );
    }
    let run = |extra: &[&str]| {
        let out = bin()
            .args(["fit-joint", "--kind", "revolute", "-q"])
            .args(extra)
            .write_stdin(csv.clone())
            .assert()
            .success();
        let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
        v
    };
    let v = run(&[]);
    assert_eq!(v["lost_rows"], 4);
    assert_eq!(v["n_points"], 40);
    let d: Vec<f64> = serde_json::from_value(v["direction"].clone()).unwrap();
    let err = Vector3::new(d[0], d[1], d[2]).angle(&t.axis).to_degrees();
    let sigma = v["direction_sigma_deg"].as_f64().unwrap();
    assert!(err < 4.0 * sigma && sigma < 0.1, "{err} deg, sigma {sigma}");
    assert!(v["orientation_noise_sigma_deg"].as_f64().is_some());
    let points_only = run(&["--points-only"]);
    assert!(points_only.get("orientation_noise_sigma_deg").is_none());
    assert!(points_only["direction_sigma_deg"].as_f64().unwrap() > 3.0 * sigma);
    // The sign follows t_s (the right-hand rule for increasing time).
    assert!(Vector3::new(d[0], d[1], d[2]).dot(&t.axis) > 0.0);
}
