//! The simulated identification pipeline through the commands, and forward kinematics written
//! from the DH definition over the JSON documents (independent of the library's), shared by the
//! identification tests.

use super::bin;
use nalgebra::{Matrix4, Vector3, Vector4};
use serde_json::Value;
use std::path::Path;

/// The value of `key_<unit>` of a JSON object in SI (m, rad), for the units these files use.
pub fn si(v: &Value, key: &str) -> f64 {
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
pub fn transform(v: Option<&Value>) -> Matrix4<f64> {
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
pub fn dh(theta: f64, b: f64, a: f64, alpha: f64) -> Matrix4<f64> {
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

/// Hayati's Rot_y(beta) as a matrix.
pub fn rot_y(beta: f64) -> Matrix4<f64> {
    let (s, c) = beta.sin_cos();
    #[rustfmt::skip]
    let m = Matrix4::new(
        c, 0.0, s, 0.0,
        0.0, 1.0, 0.0, 0.0,
        -s, 0.0, c, 0.0,
        0.0, 0.0, 0.0, 1.0,
    );
    m
}

/// The tool point of a leg (a model's `legs[]` entry or a leg document) at joint values `q`;
/// a joint's `beta_<unit>`, when present, is Hayati's rotation about the new y axis.
pub fn tool_point(leg: &Value, q: &[f64]) -> Vector3<f64> {
    let mut t = transform(leg.get("base"));
    for (j, &qi) in leg["joints"].as_array().unwrap().iter().zip(q) {
        let (a, alpha, b, theta) = (si(j, "a"), si(j, "alpha"), si(j, "b"), si(j, "theta"));
        let has_beta = ["beta_deg", "beta_rad"].iter().any(|k| j.get(k).is_some());
        let beta = if has_beta { si(j, "beta") } else { 0.0 };
        t *= if j["kind"] == "prismatic" {
            dh(theta, b + qi, a, alpha)
        } else {
            dh(theta + qi, b, a, alpha)
        } * rot_y(beta);
    }
    t *= transform(leg.get("tool"));
    (t * Vector4::new(0.0, 0.0, 0.0, 1.0)).xyz()
}

/// synth -> fit-joint per joint -> extract-dh for leg `name` of `model`; the leg document.
pub fn identify(dir: &Path, model: &str, leg: &Value, sigma: f64, seed: u64) -> Value {
    let name = leg["name"].as_str().unwrap();
    let d = |f: String| dir.join(f).to_str().unwrap().to_string();
    bin()
        .args(["synth", "--model", model, "--leg", name, "--out-dir"])
        .arg(dir)
        .args(["--sigma-m", &sigma.to_string(), "--seed", &seed.to_string()])
        .assert()
        .success();
    let mut axes = Vec::new();
    for j in leg["joints"].as_array().unwrap() {
        let joint = j["name"].as_str().unwrap();
        let axis = d(format!("{name}.{joint}.json"));
        bin()
            .args(["fit-joint", &d(format!("{name}.{joint}.csv")), "-o", &axis])
            .assert()
            .success();
        axes.push(axis);
    }
    let out = d(format!("{name}.json"));
    bin()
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
