//! Identification scored against the truth: simulated sweeps of a known chain go through the
//! commands (`synth`, `fit-joint`, `extract-dh`), and the identified leg document is compared
//! with the true parameters of the simulated chain and, end to end, through a forward
//! kinematics written here from the DH definition (matrix products over the JSON), not the
//! library's.

use crate::support::truth::{identify, si, tool_point};
use crate::support::{MODEL as NOMINAL, bin};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

/// Largest tool-point distance (m) between the true and the identified leg over `n` random
/// joint vectors within `span` (rad or m) of the home values 0.
fn worst_tool_error(truth: &Value, id: &Value, n: usize, span: f64, seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let joints = truth["joints"].as_array().unwrap().len();
    (0..n)
        .map(|_| {
            let q: Vec<f64> = (0..joints).map(|_| rng.random_range(-span..span)).collect();
            (tool_point(truth, &q) - tool_point(id, &q)).norm()
        })
        .fold(0.0, f64::max)
}

/// A random chain: skew, intersecting, parallel and antiparallel axes, prismatic joints.
fn random_leg(rng: &mut ChaCha8Rng, k: usize) -> Value {
    use std::f64::consts::{FRAC_PI_2, PI};
    let n = rng.random_range(2..=5);
    let joints: Vec<Value> = (0..n)
        .map(|i| {
            let alpha = match rng.random_range(0..5) {
                0 => 0.0,
                1 => PI,
                2 => FRAC_PI_2,
                3 => -FRAC_PI_2,
                _ => rng.random_range(-3.0..3.0),
            };
            let a = if rng.random_bool(0.4) {
                0.0
            } else {
                rng.random_range(-0.4..0.4)
            };
            let kind = if i > 0 && rng.random_bool(0.3) {
                "prismatic"
            } else {
                "revolute"
            };
            json!({
                "name": format!("q{}", i + 1), "kind": kind, "a_m": a, "alpha_rad": alpha,
                "b_m": rng.random_range(-0.3..0.3), "theta_rad": rng.random_range(-3.0..3.0),
            })
        })
        .collect();
    let (s, c) = rng.random_range(-3.0f64..3.0).sin_cos();
    json!({
        "name": format!("chain{k}"),
        "base": {
            "translation_m": [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.3],
            "rotation": [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
        },
        "tool": {"translation_m": [0.1, rng.random_range(-0.1..0.1), 0.05]},
        "joints": joints,
    })
}

#[test]
fn noise_free_identification_of_the_tarantula_legs_reproduces_the_truth() {
    let model: Value = serde_json::from_str(&std::fs::read_to_string(NOMINAL).unwrap()).unwrap();
    for (l, leg) in model["legs"].as_array().unwrap().iter().enumerate() {
        let dir = tempfile::tempdir().unwrap();
        let id = identify(dir.path(), NOMINAL, leg, 0.0, l as u64);
        let err = worst_tool_error(leg, &id, 200, 1.0, l as u64);
        assert!(err < 1e-9, "{}: {err:e} m", leg["name"]);
        // The twists and link lengths are the true ones (the chain's invariants: angles and
        // distances between successive axes); the prismatic offset is the truth's b2.
        for (t, i) in leg["joints"]
            .as_array()
            .unwrap()
            .iter()
            .zip(id["joints"].as_array().unwrap())
        {
            assert!((si(t, "alpha") - si(i, "alpha")).abs() < 1e-9, "{t} vs {i}");
            assert!((si(t, "a") - si(i, "a")).abs() < 1e-12, "{t} vs {i}");
        }
        assert!(
            (si(&id["joints"][1], "b") - 0.47).abs() < 1e-12,
            "{}",
            id["joints"][1]
        );
    }
}

#[test]
fn noise_free_identification_of_random_chains_reproduces_their_kinematics() {
    let mut rng = ChaCha8Rng::seed_from_u64(2019);
    for k in 0..30 {
        let leg = random_leg(&mut rng, k);
        let dir = tempfile::tempdir().unwrap();
        let model = dir.path().join("model.json");
        let doc = json!({"format": "tarantula-model/1", "name": "random", "legs": [leg.clone()]});
        std::fs::write(&model, doc.to_string()).unwrap();
        let id = identify(dir.path(), model.to_str().unwrap(), &leg, 0.0, k as u64);
        let err = worst_tool_error(&leg, &id, 50, 0.5, k as u64);
        assert!(err < 1e-9, "chain {k}: {err:e} m\n{leg}\n{id}");
    }
}

#[test]
fn noisy_identification_lands_within_its_reported_uncertainty_of_the_truth() {
    // 1 mm of noise on every measured point of leg 1, 12 seeds: each identified twist, link
    // length and prismatic offset against the nominal (true) one, in units of the 1-sigma
    // extract-dh reports for it.
    let model: Value = serde_json::from_str(&std::fs::read_to_string(NOMINAL).unwrap()).unwrap();
    let leg = &model["legs"][0];
    let truth = leg["joints"].as_array().unwrap();
    let (mut sum, mut n, mut worst_tool) = (0.0, 0, 0.0f64);
    for seed in 0..12 {
        let dir = tempfile::tempdir().unwrap();
        let id = identify(dir.path(), NOMINAL, leg, 1e-3, 100 + seed);
        let links = id["report"]["links"].as_array().unwrap();
        for (k, (t, i)) in truth
            .iter()
            .zip(id["joints"].as_array().unwrap())
            .enumerate()
        {
            let mut z = vec![(
                si(i, "alpha") - si(t, "alpha"),
                links[k]["alpha_sigma_deg"].as_f64().unwrap().to_radians(),
            )];
            z.push((
                si(i, "a") - si(t, "a"),
                links[k]["a_sigma_m"].as_f64().unwrap(),
            ));
            if t["kind"] == "prismatic" {
                z.push((
                    si(i, "b") - si(t, "b"),
                    links[k]["b_sigma_m"].as_f64().unwrap(),
                ));
            }
            for (e, s) in z {
                if s == 0.0 {
                    // fixed by convention: exact
                    assert!(e.abs() < 1e-12, "seed {seed} joint {k}: {e} with sigma 0");
                    continue;
                }
                assert!(
                    (e / s).abs() < 4.5,
                    "seed {seed} joint {k}: {e} is {} sigma",
                    e / s
                );
                sum += (e / s).powi(2);
                n += 1;
            }
        }
        worst_tool = worst_tool.max(worst_tool_error(leg, &id, 100, 1.0, seed));
    }
    let rms = (sum / n as f64).sqrt();
    // (1.06 over the 72 parameters here: the reported 1-sigma describes the actual errors)
    assert!(
        rms > 0.7 && rms < 1.5,
        "error / sigma RMS {rms} over {n} parameters"
    );
    // and the wheel contact, from the independent kinematics, within 2 cm of the truth
    // over +-1 rad / +-1 m of the joints, far beyond the sweeps (8 mm at worst here).
    assert!(worst_tool < 0.02, "tool point {worst_tool} m off");
}

#[test]
fn assembled_model_its_wheel_differences_and_fk_follow_the_independent_kinematics() {
    // The README's session: 1 mm of noise, seeds 1..4, then extract-dh --model.
    let model: Value = serde_json::from_str(&std::fs::read_to_string(NOMINAL).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let d = |f: &str| dir.path().join(f).to_str().unwrap().to_string();
    let mut legs = Vec::new();
    let mut centre_sigma = 0.0f64;
    for (l, leg) in model["legs"].as_array().unwrap().iter().enumerate() {
        identify(dir.path(), NOMINAL, leg, 1e-3, l as u64 + 1);
        let name = leg["name"].as_str().unwrap();
        let axis: Value = serde_json::from_str(
            &std::fs::read_to_string(d(&format!("{name}.theta1.json"))).unwrap(),
        )
        .unwrap();
        let (across, along) = (si(&axis, "position_sigma"), si(&axis, "along_sigma"));
        centre_sigma = centre_sigma.max(across.hypot(along));
        legs.push(d(&format!("{name}.json")));
    }
    // Every joint of every leg, within the limits, in two rows.
    let names = ["theta1_deg", "b2_m", "theta3_deg", "theta4_deg"];
    let rows: [[f64; 4]; 2] = [[10.0, 0.1, -10.0, 0.0], [40.0, 0.3, -40.0, 90.0]];
    let mut csv = String::from("t_s");
    for l in 1..=4 {
        for n in names {
            csv.push_str(&format!(",leg{l}.{n}"));
        }
    }
    let mut q_rows = Vec::new();
    for (t, r) in rows.iter().enumerate() {
        csv.push_str(&format!("\n{t}"));
        let mut q = Vec::new();
        for l in 1..=4 {
            // legs 2 and 3 mirror theta1 and theta3 (their limits are -180..0 and 0..180 deg)
            let m: f64 = if l == 2 || l == 3 { -1.0 } else { 1.0 };
            let v = [m * r[0], r[1], m * r[2], r[3]];
            for x in v {
                csv.push_str(&format!(",{x}"));
            }
            q.push([
                v[0].to_radians(),
                v[1],
                v[2].to_radians(),
                v[3].to_radians(),
            ]);
        }
        q_rows.push(q);
    }
    csv.push('\n');
    std::fs::write(d("trajectory.csv"), csv).unwrap();
    bin()
        .args(["extract-dh", "--model"])
        .args(&legs)
        .args(["--nominal", NOMINAL, "--trajectory", &d("trajectory.csv")])
        .args([
            "--wheel-diff",
            &d("diff.csv"),
            "--report",
            &d("report.json"),
            "-o",
            &d("model.json"),
        ])
        .assert()
        .success();
    let assembled: Value =
        serde_json::from_str(&std::fs::read_to_string(d("model.json")).unwrap()).unwrap();
    // The trunk rectangle through the proximal centres: the nominal 0.2855 x 0.1696 m within
    // 4 sigma of a centre (each side is the mean of two centre-to-centre distances).
    let trunk = &assembled["trunk"];
    for (key, nominal) in [("length", 0.2855), ("breadth", 0.1696)] {
        let e = si(trunk, key) - nominal;
        assert!(
            e.abs() < 4.0 * centre_sigma,
            "{key}: {e} m off, sigma {centre_sigma} m"
        );
    }
    // --wheel-diff: the nominal and identified wheel positions and their differences, row by
    // row, from the independent kinematics of the two models.
    let mut r = csv::Reader::from_path(d("diff.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("no {n}"))
    };
    let records: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(records.len(), rows.len());
    for (rec, q) in records.iter().zip(&q_rows) {
        let v = |n: &str| rec[col(n)].parse::<f64>().unwrap();
        for l in 0..4 {
            let name = format!("leg{}", l + 1);
            let nominal = tool_point(&model["legs"][l], &q[l]);
            let identified = tool_point(&assembled["legs"][l], &q[l]);
            for (k, axis) in ["x_m", "y_m", "z_m"].iter().enumerate() {
                let n = v(&format!("{name}.nominal.{axis}"));
                let i = v(&format!("{name}.identified.{axis}"));
                let dd = v(&format!("{name}.d{axis}"));
                assert!(
                    (n - nominal[k]).abs() < 1e-9,
                    "{name}.nominal.{axis}: {n} vs {}",
                    nominal[k]
                );
                assert!((i - identified[k]).abs() < 1e-9, "{name}.identified.{axis}");
                assert!(
                    (dd - (identified[k] - nominal[k])).abs() < 1e-9,
                    "{name}.d{axis}"
                );
            }
            assert!((v(&format!("{name}.d_m")) - (identified - nominal).norm()).abs() < 1e-9);
        }
    }
    // fk on the assembled model gives the wheels of the independent kinematics.
    let out = bin()
        .args(["fk", "--model", &d("model.json"), &d("trajectory.csv")])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    let mut lines = text.lines();
    let h: Vec<&str> = lines.next().unwrap().split(',').collect();
    for (line, q) in lines.zip(&q_rows) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        for l in 0..4 {
            let x = h
                .iter()
                .position(|c| *c == format!("leg{}.x_m", l + 1))
                .unwrap();
            let e = tool_point(&assembled["legs"][l], &q[l]);
            let got = nalgebra::Vector3::new(v[x], v[x + 1], v[x + 2]);
            assert!((got - e).norm() < 1e-9, "leg {}: {got:?} vs {e:?}", l + 1);
        }
    }
}
