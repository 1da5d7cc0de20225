//! Nearly parallel successive axes: chains simulated here (their own DH matrices, sweeps and
//! noise), fitted, extracted, and scored against the simulated truth and against a
//! product-of-exponentials model built in the test from the same fitted axes.
//!
//! - every identified |a|, |b| stays within twice the extent of the measured points;
//! - the extracted chain's forward kinematics is as good as the POE model of its axes (within
//!   1.05x of its error), inside the swept range and over the whole joint range;
//! - noise-free, the round trip reproduces the truth to 1e-9 m for pairs down to 0.001 deg.

use crate::support::poe;
use crate::support::truth;
use poe::{diameter, poe};

use nalgebra::{Matrix4, Vector3, Vector4};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde_json::json;
use tarantula::dh::JointKind;
use tarantula::fit::{self, FitOptions, KindChoice};
use tarantula::identify::{self, Axis, Identified, SweepSamples, ToolPoint};

/// A simulated chain: standard DH rows (kind, a, alpha, b, theta), base, marker in the last
/// frame; the tool point is the last frame's origin, home is all zeros.
struct Chain {
    rows: Vec<(JointKind, f64, f64, f64, f64)>,
    base: Matrix4<f64>,
    marker: Vector3<f64>,
}

const SPAN_DEG: f64 = 90.0;
const SPAN_M: f64 = 0.2;
const POINTS: usize = 50;

impl Chain {
    fn pose(&self, q: &[f64]) -> Matrix4<f64> {
        let mut t = self.base;
        for (&(kind, a, alpha, b, theta), &qi) in self.rows.iter().zip(q) {
            t *= match kind {
                JointKind::Revolute => truth::dh(theta + qi, b, a, alpha),
                JointKind::Prismatic => truth::dh(theta, b + qi, a, alpha),
            };
        }
        t
    }

    fn point(&self, q: &[f64], local: &Vector3<f64>) -> Vector3<f64> {
        (self.pose(q) * local.push(1.0)).xyz()
    }

    fn half_span(&self, j: usize) -> f64 {
        match self.rows[j].0 {
            JointKind::Revolute => 0.5 * SPAN_DEG.to_radians(),
            JointKind::Prismatic => 0.5 * SPAN_M,
        }
    }

    /// Sweeps (one joint at a time about home 0) with noise `sigma`, fitted; the measured tool
    /// point; and every measured point.
    fn measure(&self, sigma: f64, seed: u64) -> (Vec<Axis>, ToolPoint, Vec<Vector3<f64>>) {
        let (axes, tool, sweeps, samples) = self.sweep(sigma, seed);
        let mut all: Vec<Vector3<f64>> = sweeps.into_iter().flat_map(|s| s.points).collect();
        all.extend(samples);
        (axes, tool, all)
    }

    /// [`Chain::measure`] with the sweeps and the tool samples themselves.
    fn sweep(
        &self,
        sigma: f64,
        seed: u64,
    ) -> (Vec<Axis>, ToolPoint, Vec<SweepSamples>, Vec<Vector3<f64>>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let normal = Normal::new(0.0, sigma.max(f64::MIN_POSITIVE)).unwrap();
        let mut noise = |p: Vector3<f64>| {
            if sigma > 0.0 {
                p + Vector3::from_fn(|_, _| normal.sample(&mut rng))
            } else {
                p
            }
        };
        let n = self.rows.len();
        let mut sweeps = Vec::new();
        let mut axes = Vec::new();
        for j in 0..n {
            let h = self.half_span(j);
            let mut q = vec![0.0; n];
            let (mut values, mut points) = (Vec::new(), Vec::new());
            for k in 0..POINTS {
                q[j] = -h + 2.0 * h * k as f64 / (POINTS - 1) as f64;
                values.push(q[j]);
                points.push(noise(self.point(&q, &self.marker)));
            }
            let kind = match self.rows[j].0 {
                JointKind::Revolute => KindChoice::Revolute,
                JointKind::Prismatic => KindChoice::Prismatic,
            };
            let options = FitOptions {
                kind,
                robust: false,
            };
            let f = fit::fit_axis(&points, Some(&values), options).unwrap();
            axes.push(Axis::from(&f));
            sweeps.push(SweepSamples {
                joint: j,
                values,
                points,
                rotations: None,
            });
        }
        let tool: Vec<Vector3<f64>> = (0..10)
            .map(|_| noise(self.point(&vec![0.0; n], &Vector3::zeros())))
            .collect();
        let point = ToolPoint::from_samples(&tool).unwrap();
        (axes, point, sweeps, tool)
    }
}

/// The identified leg's tool point by its DH parameters (with beta) as 4x4 matrix products
/// written here.
fn dh_tool(id: &Identified, q: &[f64]) -> Vector3<f64> {
    let leg = &id.leg;
    let mut t = leg.base().to_homogeneous();
    for (j, &qi) in leg.joints.iter().zip(q) {
        let d = j.dh().expect("standard DH");
        t *= match j.kind {
            JointKind::Revolute => truth::dh(d.theta + qi, d.b, d.a, d.alpha),
            JointKind::Prismatic => truth::dh(d.theta, d.b + qi, d.a, d.alpha),
        } * truth::rot_y(d.beta);
    }
    t *= leg.tool().to_homogeneous();
    (t * Vector4::new(0.0, 0.0, 0.0, 1.0)).xyz()
}

fn identify(chain: &Chain, axes: &[Axis], tool: &ToolPoint) -> Identified {
    let names: Vec<String> = (1..=chain.rows.len()).map(|i| format!("q{i}")).collect();
    let home = vec![0.0; chain.rows.len()];
    identify::identify_leg("chain", &names, axes, tool, &home).unwrap()
}

/// The PRPR chain: the second prismatic axis `delta` from the revolute axis after it
/// (its line placed through the previous origin by extract-dh).
fn prpr(delta: f64, rng: &mut ChaCha8Rng) -> Chain {
    use std::f64::consts::FRAC_PI_2;
    let (p, r) = (JointKind::Prismatic, JointKind::Revolute);
    let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
    Chain {
        rows: vec![
            (p, u(0.02, 0.1), FRAC_PI_2, u(0.05, 0.15), u(-1.0, 1.0)),
            (
                r,
                u(0.05, 0.15),
                -FRAC_PI_2 + u(-0.2, 0.2),
                u(-0.05, 0.05),
                u(-1.0, 1.0),
            ),
            (p, u(0.03, 0.1), delta, -0.089, u(-1.0, 1.0)),
            (r, u(0.03, 0.08), u(-1.0, 1.0), -0.103, u(-1.0, 1.0)),
        ],
        base: truth::dh(u(-3.0, 3.0), u(-0.5, 0.5), u(-0.5, 0.5), u(-1.5, 1.5)),
        marker: Vector3::new(0.05, 0.03, 0.02),
    }
}

/// Four revolute joints, the pairs (2, 3) and (3, 4) `delta` from parallel.
fn rrrr(delta: f64, rng: &mut ChaCha8Rng) -> Chain {
    use std::f64::consts::FRAC_PI_2;
    let r = JointKind::Revolute;
    let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
    let sign = if u(0.0, 1.0) < 0.5 { -1.0 } else { 1.0 };
    Chain {
        rows: vec![
            (r, u(0.05, 0.15), FRAC_PI_2, u(0.0, 0.1), u(-1.0, 1.0)),
            (r, u(0.15, 0.3), sign * delta, u(-0.05, 0.05), u(-1.0, 1.0)),
            (r, u(0.1, 0.25), -0.7 * delta, u(-0.05, 0.05), u(-1.0, 1.0)),
            (r, u(0.03, 0.08), u(-1.0, 1.0), u(-0.05, 0.05), u(-1.0, 1.0)),
        ],
        base: truth::dh(u(-3.0, 3.0), u(-0.5, 0.5), u(-0.5, 0.5), u(-1.5, 1.5)),
        marker: Vector3::new(0.05, 0.03, 0.02),
    }
}

/// Every chain of the tests: (name, chain), PRPR at 0.25-8 deg, RRRR at 0.05-2 deg.
fn chains(prpr_deg: &[f64], rrrr_deg: &[f64], per: u64) -> Vec<(String, Chain)> {
    let mut rng = ChaCha8Rng::seed_from_u64(2019);
    let mut out = Vec::new();
    for k in 0..per {
        for &d in prpr_deg {
            out.push((format!("PRPR {d} deg #{k}"), prpr(d.to_radians(), &mut rng)));
        }
        for &d in rrrr_deg {
            out.push((format!("RRRR {d} deg #{k}"), rrrr(d.to_radians(), &mut rng)));
        }
    }
    out
}

/// Joint vectors inside the swept ranges and over the whole joint range (+-180 deg, +-0.3 m).
fn samples_of(chain: &Chain, seed: u64) -> [Vec<Vec<f64>>; 2] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = chain.rows.len();
    let mut draw = |wide: bool| -> Vec<Vec<f64>> {
        (0..200)
            .map(|_| {
                (0..n)
                    .map(|j| {
                        let h = match (wide, chain.rows[j].0) {
                            (false, _) => chain.half_span(j),
                            (true, JointKind::Revolute) => std::f64::consts::PI,
                            (true, JointKind::Prismatic) => 0.3,
                        };
                        rng.random_range(-h..h)
                    })
                    .collect()
            })
            .collect()
    };
    [draw(false), draw(true)]
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (s / n.max(1) as f64).sqrt()
}

#[test]
fn nearly_parallel_axes_give_bounded_offsets() {
    let cases = chains(
        &[0.25, 0.5, 1.0, 2.0, 4.0, 8.0],
        &[0.05, 0.2, 0.5, 1.0, 2.0],
        3,
    );
    for sigma in [0.0, 1e-3] {
        for (k, (name, chain)) in cases.iter().enumerate() {
            let (axes, tool, points) = chain.measure(sigma, k as u64);
            let id = identify(chain, &axes, &tool);
            let bound = 2.0 * diameter(&points);
            for j in &id.leg.joints {
                let d = j.dh().unwrap();
                assert!(
                    d.a.abs() <= bound && d.b.abs() <= bound,
                    "{name}, sigma {sigma}: {} a = {} b = {} beyond {bound} m\n{:#?}",
                    j.name,
                    d.a,
                    d.b,
                    id.links
                );
            }
        }
    }
}

#[test]
fn extracted_chain_is_as_good_as_the_poe_model_of_its_axes() {
    let cases = chains(&[0.25, 1.0, 8.0], &[0.05, 0.5, 2.0], 4);
    for (k, (name, chain)) in cases.iter().enumerate() {
        let (axes, tool, _) = chain.measure(1e-3, 100 + k as u64);
        let id = identify(chain, &axes, &tool);
        for (range, qs) in ["swept", "full"].iter().zip(samples_of(chain, k as u64)) {
            let truth = |q: &Vec<f64>| chain.point(q, &Vector3::zeros());
            let e_dh = rms(qs.iter().map(|q| (dh_tool(&id, q) - truth(q)).norm()));
            let e_poe = rms(qs
                .iter()
                .map(|q| (poe(&axes, &tool.point, q) - truth(q)).norm()));
            assert!(
                e_dh <= 1.05 * e_poe,
                "{name}, {range} range: DH {e_dh:.3e} m, POE {e_poe:.3e} m"
            );
        }
    }
}

#[test]
fn noise_free_round_trips_of_nearly_parallel_pairs_hold_to_1e_9_m() {
    let cases = chains(
        &[0.001, 0.01, 0.25, 1.0, 8.0],
        &[0.001, 0.01, 0.05, 0.5, 2.0],
        2,
    );
    for (k, (name, chain)) in cases.iter().enumerate() {
        let (axes, tool, _) = chain.measure(0.0, k as u64);
        let id = identify(chain, &axes, &tool);
        for qs in samples_of(chain, k as u64) {
            for q in &qs {
                let err = (dh_tool(&id, q) - chain.point(q, &Vector3::zeros())).norm();
                assert!(err < 1e-9, "{name}: {err:.3e} m at {q:?}\n{:#?}", id.links);
            }
        }
    }
}

#[test]
fn extract_dh_writes_hayatis_beta_that_fk_runs() {
    // synth -> fit-joint -> extract-dh on a model with a pair of revolute axes 0.2 deg from
    // parallel, then `fk --model` on the identified leg against the truth's matrices.
    let leg = json!({
        "name": "arm",
        "base": {"translation_m": [0.1, -0.2, 0.3]},
        "tool": {"translation_m": [0.04, 0.0, 0.02]},
        "joints": [
            {"name": "q1", "kind": "revolute", "a_m": 0.1, "alpha_deg": 90.0, "b_m": 0.05,
             "theta_deg": 10.0, "min_deg": -180.0, "max_deg": 180.0},
            {"name": "q2", "kind": "revolute", "a_m": 0.25, "alpha_deg": 0.2, "b_m": 0.02,
             "theta_deg": -20.0, "min_deg": -180.0, "max_deg": 180.0},
            {"name": "q3", "kind": "revolute", "a_m": 0.15, "alpha_deg": 60.0, "b_m": -0.03,
             "theta_deg": 30.0, "min_deg": -180.0, "max_deg": 180.0}
        ]
    });
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("model.json");
    let doc = json!({"format": "tarantula-model/1", "name": "arm", "legs": [leg.clone()]});
    std::fs::write(&model, doc.to_string()).unwrap();
    // 0.1 mm of noise: the fitted axes 2 and 3 are 0.2 deg apart to a few thousandths of a
    // degree, their common normal metres away.
    let id = truth::identify(dir.path(), model.to_str().unwrap(), &leg, 1e-4, 3);
    let joints = id["joints"].as_array().unwrap();
    let beta = joints[1]["beta_deg"]
        .as_f64()
        .expect("beta on the nearly parallel pair");
    // The 0.2 deg between the axes is split between alpha (about x) and beta (about y).
    let alpha = truth::si(&joints[1], "alpha");
    let tilt = (alpha.cos() * beta.to_radians().cos()).acos().to_degrees();
    assert!(beta != 0.0 && (tilt - 0.2).abs() < 0.05, "{alpha} {beta}");
    assert!(joints[0].get("beta_deg").is_none() && joints[2].get("beta_deg").is_none());
    assert_eq!(id["report"]["links"][1]["normal"], "parallel");
    for j in joints {
        assert!(
            truth::si(j, "a").abs() < 0.5 && truth::si(j, "b").abs() < 0.5,
            "{j}"
        );
    }
    let out_path = dir.path().join("arm.json");
    let qs: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [20.0, -35.0, 40.0], [-60.0, 50.0, -10.0]];
    let mut table = String::from("q1_deg,q2_deg,q3_deg\n");
    for q in &qs {
        table += &format!("{},{},{}\n", q[0], q[1], q[2]);
    }
    let out = crate::support::bin()
        .args(["fk", "--model"])
        .arg(&out_path)
        .write_stdin(table)
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| h.ends_with(name)).unwrap();
    let (cx, cy, cz) = (col("x_m"), col("y_m"), col("z_m"));
    for (q, line) in qs.iter().zip(lines) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let got = Vector3::new(v[cx], v[cy], v[cz]);
        let q: Vec<f64> = q.iter().map(|d| d.to_radians()).collect();
        let want = truth::tool_point(&leg, &q);
        // fk of the identified leg = the identified document's own matrices, and both within
        // the 0.1 mm noise of the truth.
        assert!(
            (got - truth::tool_point(&id, &q)).norm() < 1e-9,
            "{got} vs {id}"
        );
        assert!((got - want).norm() < 1e-3, "{got} vs {want}");
    }
}

#[test]
fn refinement_turns_hayatis_beta() {
    // With b fixed and beta free in the links written in Hayati's form, the whole-leg
    // refinement brings the tool closer to the truth than the geometric extraction.
    let cases = chains(&[0.5, 2.0], &[0.2, 1.0], 3);
    let (mut geometric, mut refined, mut hayati) = (0.0, 0.0, 0);
    for (k, (_, chain)) in cases.iter().enumerate() {
        let (axes, tool, sweeps, samples) = chain.sweep(1e-3, 300 + k as u64);
        let id = identify(chain, &axes, &tool);
        if id.leg.joints.iter().all(|j| j.dh().unwrap().beta == 0.0) {
            continue; // the common normals were within the measured geometry
        }
        hayati += 1;
        let home = vec![0.0; chain.rows.len()];
        let r = identify::refine(&id.leg, &home, &sweeps, &samples).unwrap();
        assert!(r.parameters.iter().any(|p| p.name.ends_with(".beta_rad")));
        let r = Identified {
            leg: r.leg,
            ..id.clone()
        };
        let [inside, _] = samples_of(chain, k as u64);
        let truth = |q: &Vec<f64>| chain.point(q, &Vector3::zeros());
        let g = rms(inside.iter().map(|q| (dh_tool(&id, q) - truth(q)).norm()));
        let f = rms(inside.iter().map(|q| (dh_tool(&r, q) - truth(q)).norm()));
        geometric += g * g;
        refined += f * f;
    }
    assert!(
        hayati >= 8,
        "{hayati} of {} chains in Hayati's form",
        cases.len()
    );
    assert!(
        refined <= 0.7 * 0.7 * geometric,
        "refined {:.3e} m, geometric {:.3e} m",
        refined.sqrt(),
        geometric.sqrt()
    );
}
