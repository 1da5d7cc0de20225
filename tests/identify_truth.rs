//! Identification scored against the truth: simulated sweeps of a known chain go through the
//! commands (`synth`, `fit-joint`, `extract-dh`), and the identified leg document is compared
//! with the true parameters of the simulated chain and, end to end, through a forward
//! kinematics written here from the DH definition (matrix products over the JSON), not the
//! library's.

use assert_cmd::Command;
use nalgebra::{Matrix4, Vector3, Vector4};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use std::path::Path;

const NOMINAL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");

fn tarantula() -> Command {
    Command::cargo_bin("tarantula").unwrap()
}

/// The value of `key_<unit>` of a JSON object in SI (m, rad), for the units these files use.
fn si(v: &Value, key: &str) -> f64 {
    for (unit, k) in [
        ("m", 1.0),
        ("mm", 1e-3),
        ("rad", 1.0),
        ("deg", 1f64.to_radians()),
    ] {
        if let Some(x) = v.get(format!("{key}_{unit}")).and_then(Value::as_f64) {
            return x * k;
        }
    }
    panic!("no {key}_<unit> in {v}");
}

/// A transform `{"translation_m", "rotation"}` (absent: identity) as a 4x4 matrix.
fn transform(v: Option<&Value>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    let Some(v) = v else { return m };
    if let Some(t) = v.get("translation_m").and_then(Value::as_array) {
        for i in 0..3 {
            m[(i, 3)] = t[i].as_f64().unwrap();
        }
    }
    if let Some(r) = v.get("rotation").and_then(Value::as_array) {
        for i in 0..3 {
            for j in 0..3 {
                m[(i, j)] = r[i][j].as_f64().unwrap();
            }
        }
    }
    m
}

/// Standard DH, Trans_z(b) Rot_z(theta) Trans_x(a) Rot_x(alpha), as one matrix.
fn dh(theta: f64, b: f64, a: f64, alpha: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    #[rustfmt::skip]
    let m = Matrix4::new(
        ct, -st * ca, st * sa, a * ct,
        st, ct * ca, -ct * sa, a * st,
        0.0, sa, ca, b,
        0.0, 0.0, 0.0, 1.0,
    );
    m
}

/// The tool point of a leg (a model's `legs[]` entry or a leg document) at joint values `q`.
fn tool_point(leg: &Value, q: &[f64]) -> Vector3<f64> {
    let mut t = transform(leg.get("base"));
    for (j, &qi) in leg["joints"].as_array().unwrap().iter().zip(q) {
        let (a, alpha, b, theta) = (si(j, "a"), si(j, "alpha"), si(j, "b"), si(j, "theta"));
        t *= if j["kind"] == "prismatic" {
            dh(theta, b + qi, a, alpha)
        } else {
            dh(theta + qi, b, a, alpha)
        };
    }
    t *= transform(leg.get("tool"));
    (t * Vector4::new(0.0, 0.0, 0.0, 1.0)).xyz()
}

/// synth -> fit-joint per joint -> extract-dh for leg `name` of `model`; the leg document.
fn identify(dir: &Path, model: &str, leg: &Value, sigma: f64, seed: u64) -> Value {
    let name = leg["name"].as_str().unwrap();
    let d = |f: String| dir.join(f).to_str().unwrap().to_string();
    tarantula()
        .args(["synth", "--model", model, "--leg", name, "--out-dir"])
        .arg(dir)
        .args(["--sigma-m", &sigma.to_string(), "--seed", &seed.to_string()])
        .assert()
        .success();
    let mut axes = Vec::new();
    for j in leg["joints"].as_array().unwrap() {
        let joint = j["name"].as_str().unwrap();
        let axis = d(format!("{name}.{joint}.json"));
        tarantula()
            .args(["fit-joint", &d(format!("{name}.{joint}.csv")), "-o", &axis])
            .assert()
            .success();
        axes.push(axis);
    }
    let out = d(format!("{name}.json"));
    tarantula()
        .arg("extract-dh")
        .args(&axes)
        .args(["--tool", &d(format!("{name}.tool.csv"))])
        .args([
            "--home",
            &d(format!("{name}.home.csv")),
            "--name",
            name,
            "-o",
            &out,
        ])
        .assert()
        .success();
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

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
