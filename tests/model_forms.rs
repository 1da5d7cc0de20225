//! The model file's link forms (standard DH with Hayati's beta, modified DH, general joints):
//! read, written back, and honoured by forward kinematics.

use approx::assert_relative_eq;
use nalgebra::{Isometry3, Matrix4, Rotation3, Unit, Vector3};
use serde_json::json;
use tarantula::fk::{self, Frame};
use tarantula::model::Model;

fn rot(axis: Vector3<f64>, angle: f64) -> Matrix4<f64> {
    Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle).to_homogeneous()
}

fn trans(v: Vector3<f64>) -> Matrix4<f64> {
    Matrix4::new_translation(&v)
}

fn pose(t: &Isometry3<f64>) -> Matrix4<f64> {
    t.to_homogeneous()
}

/// A two-joint standard-DH leg with Hayati's beta on the first link (nearly parallel axes).
fn beta_model() -> serde_json::Value {
    json!({
        "format": "tarantula-model/1",
        "legs": [{
            "name": "arm",
            "base": {"translation_m": [0.1, 0.0, 0.2], "rpy_deg": [0.0, 0.0, 30.0]},
            "tool": {"translation_mm": [0.0, 0.0, 50.0]},
            "joints": [
                {"name": "q1", "kind": "revolute", "a_m": 0.4, "alpha_deg": 0.5, "b_m": 0.05,
                 "theta_deg": 10.0, "beta_deg": 1.5},
                {"name": "q2", "kind": "prismatic", "a_m": 0.0, "alpha_deg": 0.0, "b_m": 0.1,
                 "theta_deg": 0.0, "min_m": 0.0, "max_m": 0.3}
            ]
        }]
    })
}

#[test]
fn hayati_beta_is_read_honoured_by_fk_and_written_back() {
    let m = Model::from_json("beta.json", beta_model()).unwrap();
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    let d = |v: f64| v.to_radians();
    for &(q1, q2) in &[(0.0, 0.0), (0.7, 0.12), (-2.1, 0.3)] {
        let got = fk::tool_pose(&m.legs[0], &[q1, q2], Frame::Trunk);
        // trunk -> base, link 1 with beta about its new y, link 2 (prismatic), tool
        let expected = trans(Vector3::new(0.1, 0.0, 0.2))
            * rot(z, d(30.0))
            * trans(z * 0.05)
            * rot(z, d(10.0) + q1)
            * trans(x * 0.4)
            * rot(x, d(0.5))
            * rot(y, d(1.5))
            * trans(z * (0.1 + q2))
            * trans(z * 0.05);
        assert_relative_eq!(pose(&got), expected, epsilon = 1e-14);
    }
    let doc = m.to_json();
    let joints = &doc["legs"][0]["joints"];
    assert_relative_eq!(
        joints[0]["beta_deg"].as_f64().unwrap(),
        1.5,
        epsilon = 1e-12
    );
    assert!(joints[1].get("beta_deg").is_none(), "beta 0 is not written");
    let again = Model::from_json("again.json", doc).unwrap();
    for (a, b) in m.legs[0].joints.iter().zip(&again.legs[0].joints) {
        let (a, b) = (a.dh().unwrap(), b.dh().unwrap());
        assert_relative_eq!(a.beta, b.beta, epsilon = 1e-15);
        assert_relative_eq!(a.alpha, b.alpha, epsilon = 1e-15);
    }
}

#[test]
fn beta_in_other_units_and_without_a_unit() {
    let mut v = beta_model();
    v["legs"][0]["joints"][0]
        .as_object_mut()
        .unwrap()
        .remove("beta_deg");
    v["legs"][0]["joints"][0]["beta_rad"] = json!(0.02);
    let m = Model::from_json("rad.json", v.clone()).unwrap();
    assert_eq!(m.legs[0].joints[0].dh().unwrap().beta, 0.02);
    v["legs"][0]["joints"][0]
        .as_object_mut()
        .unwrap()
        .remove("beta_rad");
    v["legs"][0]["joints"][0]["beta"] = json!(0.02);
    let e = Model::from_json("bare.json", v).unwrap_err().to_string();
    assert!(
        e.contains("legs[0].joints[0].beta") && e.contains("unit"),
        "{e}"
    );
}
