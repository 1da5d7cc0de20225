//! The whole-leg refinement on sweeps made here, by a product of exponentials of its own
//! (revolute, prismatic, revolute, revolute; the last two axes nearly parallel, their common
//! normal inside the measured geometry): rotation noise as rotation vectors, gross outliers
//! in position and in rotation; the wrong sweeps given to `--refine` refused.

use crate::support::truth;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tarantula::dh::JointKind;
use tarantula::fit::{self, FitOptions, KindChoice};
use tarantula::fk::{self, Frame};
use tarantula::identify::{self, RefineOptions, SweepSamples, ToolPoint};

/// One joint of the truth: kind, a point on its axis and its direction at home (all zero).
struct Screw {
    kind: JointKind,
    point: Vector3<f64>,
    dir: Vector3<f64>,
}

struct Truth {
    joints: Vec<Screw>,
    /// The marker's pose and the tool point at home.
    marker: Isometry3<f64>,
    tool: Vector3<f64>,
    ranges: Vec<(f64, f64)>,
}

/// Axis 4 turned `tilt_deg` away from axis 3 about the line joining them, so that their
/// common normal is that line, inside the leg.
fn truth(tilt_deg: f64) -> Truth {
    let p3 = Vector3::new(0.05, 0.0, -0.5);
    let sep = Vector3::new(0.0, 0.15, -0.1);
    let d4 = UnitQuaternion::from_axis_angle(&Unit::new_normalize(sep), tilt_deg.to_radians())
        * Vector3::x();
    let r = |kind, point, dir: Vector3<f64>| Screw {
        kind,
        point,
        dir: dir.normalize(),
    };
    Truth {
        joints: vec![
            r(JointKind::Revolute, Vector3::zeros(), Vector3::y()),
            r(JointKind::Prismatic, Vector3::zeros(), -Vector3::z()),
            r(JointKind::Revolute, p3, Vector3::x()),
            r(JointKind::Revolute, p3 + sep, d4),
        ],
        marker: Isometry3::from_parts(
            Translation3::new(0.12, 0.25, -0.68),
            UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0),
        ),
        tool: Vector3::new(0.08, 0.22, -0.75),
        ranges: vec![(-0.5, 1.0), (0.0, 0.3), (-1.0, 1.0), (0.0, 5.0)],
    }
}

impl Truth {
    /// The product of exponentials at `q`: the motion of the last link.
    fn motion(&self, q: &[f64]) -> Isometry3<f64> {
        let mut m = Isometry3::identity();
        for (s, &v) in self.joints.iter().zip(q) {
            let step = match s.kind {
                JointKind::Revolute => {
                    let r = UnitQuaternion::from_axis_angle(&Unit::new_normalize(s.dir), v);
                    Isometry3::from_parts(Translation3::from(s.point - r * s.point), r)
                }
                JointKind::Prismatic => {
                    Isometry3::translation(s.dir.x * v, s.dir.y * v, s.dir.z * v)
                }
            };
            m *= step;
        }
        m
    }

    fn tool_at(&self, q: &[f64]) -> Vector3<f64> {
        self.motion(q).transform_point(&self.tool.into()).coords
    }
}

fn gauss(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    Vector3::from_fn(|_, _| StandardNormal.sample(rng))
}

/// Noise and outliers of a simulation.
#[derive(Clone, Copy)]
struct Noise {
    sigma_m: f64,
    sigma_deg: f64,
    /// Share of the sweep samples made gross outliers: 50-200 mm in position, 5-30 deg in
    /// rotation, or both.
    outliers: f64,
}

/// One sweep per joint (the others at home) of `n` samples: (values, points, rotations,
/// which are outliers), and 5 tool samples.
type Sweep = (
    Vec<f64>,
    Vec<Vector3<f64>>,
    Vec<UnitQuaternion<f64>>,
    Vec<bool>,
);

fn simulate(t: &Truth, n: usize, noise: Noise, seed: u64) -> (Vec<Sweep>, Vec<Vector3<f64>>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sweeps = Vec::new();
    for (j, &(lo, hi)) in t.ranges.iter().enumerate() {
        let mut s: Sweep = Default::default();
        for k in 0..n {
            let mut q = vec![0.0; t.joints.len()];
            q[j] = lo + (hi - lo) * k as f64 / (n - 1) as f64;
            let pose = t.motion(&q) * t.marker;
            let mut p = pose.translation.vector + noise.sigma_m * gauss(&mut rng);
            let turn = gauss(&mut rng) * noise.sigma_deg.to_radians();
            let mut r = pose.rotation * UnitQuaternion::from_scaled_axis(turn);
            let bad = rng.random_range(0.0..1.0) < noise.outliers;
            if bad {
                let what = rng.random_range(0..3);
                if what != 1 {
                    p += rng.random_range(0.05..0.2) * gauss(&mut rng).normalize();
                }
                if what != 0 {
                    let angle = rng.random_range(5.0f64..30.0).to_radians();
                    r *= UnitQuaternion::from_scaled_axis(gauss(&mut rng).normalize() * angle);
                }
            }
            s.0.push(q[j]);
            s.1.push(p);
            s.2.push(r);
            s.3.push(bad);
        }
        sweeps.push(s);
    }
    let tool = (0..5)
        .map(|_| t.tool + noise.sigma_m * gauss(&mut rng))
        .collect();
    (sweeps, tool)
}

/// Random joint values within the ranges.
fn configurations(t: &Truth, count: usize) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    (0..count)
        .map(|_| {
            t.ranges
                .iter()
                .map(|&(lo, hi)| rng.random_range(lo..hi))
                .collect()
        })
        .collect()
}

const COLUMNS: [&str; 4] = ["q1", "q2", "q3", "q4"];

/// Writes the sweep tables, the tool table and the home table into `dir`: the sweep files.
fn write(dir: &Path, t: &Truth, sweeps: &[Sweep], tool: &[Vector3<f64>]) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for (j, s) in sweeps.iter().enumerate() {
        let unit = match t.joints[j].kind {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        };
        let mut text = format!("q_{unit},x_m,y_m,z_m,qw,qx,qy,qz\n");
        for k in 0..s.0.len() {
            let (p, r) = (s.1[k], s.2[k]);
            writeln!(
                text,
                "{},{},{},{},{},{},{},{}",
                s.0[k], p.x, p.y, p.z, r.w, r.i, r.j, r.k
            )
            .unwrap();
        }
        let f = dir.join(format!("{}.csv", COLUMNS[j]));
        std::fs::write(&f, text).unwrap();
        files.push(f);
    }
    let mut text = String::from("x_m,y_m,z_m\n");
    for p in tool {
        writeln!(text, "{},{},{}", p.x, p.y, p.z).unwrap();
    }
    std::fs::write(dir.join("tool.csv"), text).unwrap();
    std::fs::write(dir.join("home.csv"), "q1_rad,q2_m,q3_rad,q4_rad\n0,0,0,0\n").unwrap();
    files
}

/// fit-joint on each table (with `--robust` when asked): the axis files.
fn fit_joints(dir: &Path, tables: &[PathBuf], robust: bool) -> Vec<PathBuf> {
    tables
        .iter()
        .map(|f| {
            let out = f.with_extension("json");
            let mut cmd = crate::support::bin();
            cmd.arg("fit-joint").arg(f).arg("-o").arg(&out);
            if robust {
                cmd.arg("--robust");
            }
            cmd.current_dir(dir).assert().success();
            out
        })
        .collect()
}

/// extract-dh with --refine on `sweeps` given in that order: (exit code, leg document, stderr).
fn extract(dir: &Path, axes: &[PathBuf], sweeps: &[PathBuf]) -> (i32, Option<Value>, String) {
    extract_with(dir, axes, sweeps, &[])
}

/// [`extract`] with more options.
fn extract_with(
    dir: &Path,
    axes: &[PathBuf],
    sweeps: &[PathBuf],
    more: &[&str],
) -> (i32, Option<Value>, String) {
    let out = dir.join("leg.json");
    let _ = std::fs::remove_file(&out);
    let o = crate::support::bin()
        .arg("extract-dh")
        .args(axes)
        .arg("--tool")
        .arg(dir.join("tool.csv"))
        .arg("--home")
        .arg(dir.join("home.csv"))
        .arg("-o")
        .arg(&out)
        .args(more)
        .arg("--refine")
        .args(sweeps)
        .output()
        .unwrap();
    let doc = std::fs::read_to_string(&out)
        .ok()
        .map(|s| serde_json::from_str(&s).unwrap());
    (
        o.status.code().unwrap(),
        doc,
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// RMS tool error of a leg document against the truth over random configurations.
fn tool_error(t: &Truth, doc: &Value) -> f64 {
    let qs = configurations(t, 200);
    let ss: f64 = qs
        .iter()
        .map(|q| (truth::tool_point(doc, q) - t.tool_at(q)).norm_squared())
        .sum();
    (ss / qs.len() as f64).sqrt()
}

#[test]
fn refinement_rejects_outliers_the_axis_fits_cannot_see() {
    // 3 mm, 0.2 deg; 5 % gross outliers in position and rotation. The refinement with them
    // (after fit-joint --robust) is within 1.2x of the refinement of the clean sweeps.
    let t = truth(20.0);
    let (mut clean, mut dirty) = (0.0, 0.0);
    let (mut clean_rejected, mut clean_samples) = (0, 0);
    for seed in 1..=3 {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let noise = Noise {
            sigma_m: 3e-3,
            sigma_deg: 0.2,
            outliers: 0.0,
        };
        let (sweeps, tool) = simulate(&t, 60, noise, seed);
        let files = write(d, &t, &sweeps, &tool);
        let axes = fit_joints(d, &files, false);
        let (code, doc, err) = extract(d, &axes, &files);
        assert_eq!(code, 0, "{err}");
        let doc = doc.unwrap();
        let e = tool_error(&t, &doc);
        clean += e * e;
        let o = &doc["report"]["refinement"]["outliers"];
        clean_rejected += o["rejected"].as_u64().unwrap();
        clean_samples += o["samples"].as_u64().unwrap();

        let noise = Noise {
            outliers: 0.05,
            ..noise
        };
        let (sweeps, tool) = simulate(&t, 60, noise, seed);
        let files = write(d, &t, &sweeps, &tool);
        let axes = fit_joints(d, &files, true);
        let (code, doc, err) = extract(d, &axes, &files);
        assert_eq!(code, 0, "{err}");
        let doc = doc.unwrap();
        let e = tool_error(&t, &doc);
        dirty += e * e;
        // Every injected outlier is left out, by fit-joint or by the refinement, and the
        // refinement names its own in the report and on stderr.
        let report = &doc["report"]["refinement"]["outliers"]["sweeps"];
        for (j, s) in sweeps.iter().enumerate() {
            let axis: Value =
                serde_json::from_str(&std::fs::read_to_string(&axes[j]).unwrap()).unwrap();
            let mut out: Vec<u64> = axis["rejected_lines"]
                .as_array()
                .map_or(vec![], |a| a.iter().map(|l| l.as_u64().unwrap()).collect());
            for l in report[j]["rejected_lines"].as_array().into_iter().flatten() {
                out.push(l.as_u64().unwrap());
            }
            for (k, &bad) in s.3.iter().enumerate() {
                let line = k as u64 + 2;
                if bad {
                    assert!(
                        out.contains(&line),
                        "seed {seed} sweep {j} line {line} kept"
                    );
                }
            }
        }
        if doc["report"]["refinement"]["outliers"]["rejected"]
            .as_u64()
            .unwrap()
            > 0
        {
            assert!(err.contains("refinement rejected"), "{err}");
        }
    }
    let ratio = (dirty / clean).sqrt();
    assert!(ratio <= 1.2, "with outliers / clean = {ratio}");
    assert!(
        clean_rejected as f64 <= 0.01 * clean_samples as f64,
        "{clean_rejected} of {clean_samples} clean samples rejected"
    );
}

/// The library's pipeline on the simulated sweeps: (axes, tool point, sweeps, tool samples).
fn fitted(
    t: &Truth,
    noise: Noise,
    seed: u64,
) -> (
    Vec<identify::Axis>,
    ToolPoint,
    Vec<SweepSamples>,
    Vec<Vector3<f64>>,
) {
    let (sweeps, tool) = simulate(t, 30, noise, seed);
    let axes = sweeps
        .iter()
        .zip(&t.joints)
        .map(|(s, j)| {
            let kind = match j.kind {
                JointKind::Revolute => KindChoice::Revolute,
                JointKind::Prismatic => KindChoice::Prismatic,
            };
            let options = FitOptions {
                kind,
                robust: false,
            };
            identify::Axis::from(&fit::fit_poses(&s.1, Some(&s.2), Some(&s.0), options).unwrap())
        })
        .collect();
    let samples = sweeps
        .iter()
        .enumerate()
        .map(|(j, s)| SweepSamples {
            joint: j,
            values: s.0.clone(),
            points: s.1.clone(),
            rotations: Some(s.2.clone()),
        })
        .collect();
    (axes, ToolPoint::from_samples(&tool).unwrap(), samples, tool)
}

#[test]
fn nearly_parallel_axes_refine_to_bounded_offsets() {
    // 50 seeds at 0.1, 0.3 and 1 deg between axes 3 and 4: every refined |a|, |b| within
    // 2x the extent of the measured geometry, and the refined tool no worse than the
    // geometric extraction's.
    let names: Vec<String> = COLUMNS.iter().map(|s| s.to_string()).collect();
    let (mut geometric, mut refined) = (0.0, 0.0);
    let mut worst: f64 = 0.0;
    let noise = Noise {
        sigma_m: 1e-3,
        sigma_deg: 0.1,
        outliers: 0.0,
    };
    for seed in 0..50u64 {
        let tilt = [0.1, 0.3, 1.0][seed as usize % 3];
        let t = truth(tilt);
        let (axes, tool, sweeps, samples) = fitted(&t, noise, 1000 + seed);
        let e = identify::extent(&axes, &tool.point);
        let home = vec![0.0; 4];
        let geo = identify::identify_leg("leg", &names, &axes, &tool, &home).unwrap();
        let r = identify::refine(&geo.leg, &home, &sweeps, &samples).unwrap();
        for p in &r.parameters {
            if p.name.ends_with(".a_m") || p.name.ends_with(".b_m") {
                worst = worst.max(p.value.abs() / e);
                assert!(
                    p.value.abs() <= 2.0 * e,
                    "seed {seed} at {tilt} deg: {} = {} m, extent {e} m",
                    p.name,
                    p.value
                );
            }
        }
        for q in configurations(&t, 50) {
            let at =
                |l: &tarantula::model::Leg| fk::tool_pose(l, &q, Frame::Trunk).translation.vector;
            geometric += (at(&geo.leg) - t.tool_at(&q)).norm_squared();
            refined += (at(&r.leg) - t.tool_at(&q)).norm_squared();
        }
    }
    eprintln!(
        "nearly parallel: largest |a|, |b| {worst:.3} extents; tool RMS refined {:.3} mm, geometric {:.3} mm",
        1e3 * (refined / 2500.0).sqrt(),
        1e3 * (geometric / 2500.0).sqrt()
    );
    assert!(
        refined <= geometric,
        "refined {} vs geometric {} (largest |a|, |b| {worst} extents)",
        refined.sqrt(),
        geometric.sqrt()
    );
}

#[test]
fn swapped_sweeps_and_degrees_labelled_radians_are_refused() {
    let t = truth(20.0);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let noise = Noise {
        sigma_m: 3e-3,
        sigma_deg: 0.2,
        outliers: 0.0,
    };
    let (sweeps, tool) = simulate(&t, 40, noise, 7);
    let files = write(d, &t, &sweeps, &tool);
    let axes = fit_joints(d, &files, false);
    // Sweeps 3 and 4 swapped.
    let swapped = [
        files[0].clone(),
        files[1].clone(),
        files[3].clone(),
        files[2].clone(),
    ];
    let (code, _, err) = extract(d, &axes, &swapped);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("sweep 3") && err.contains("sweep 4"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    // Sweep 1's degrees under a q_rad header (and fit-joint run on that very table).
    let text = std::fs::read_to_string(&files[0]).unwrap();
    let mut out = String::new();
    for (k, line) in text.lines().enumerate() {
        if k == 0 {
            out += line;
        } else {
            let (q, rest) = line.split_once(',').unwrap();
            write!(out, "{},{rest}", q.parse::<f64>().unwrap().to_degrees()).unwrap();
        }
        out += "\n";
    }
    std::fs::write(&files[0], out).unwrap();
    // fit-joint refuses that table itself: its joint column spans 57 times the turn
    let refused = crate::support::bin()
        .arg("fit-joint")
        .arg(&files[0])
        .current_dir(d)
        .assert()
        .code(1);
    let message = String::from_utf8_lossy(&refused.get_output().stderr).into_owned();
    assert!(message.contains("the joint column spans"), "{message}");
    // and so does the refinement, given the axes of the good tables
    let (code, _, err) = extract(d, &axes, &files);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("sweep 1") && err.contains("q_rad"), "{err}");
}

/// The robust whole-chain reference: the samples that are not outliers (known here) fitted
/// axis by axis, the leg extracted and refined by plain least squares on them alone.
fn inliers_reference(t: &Truth, sweeps: &[Sweep], tool: &[Vector3<f64>]) -> f64 {
    let names: Vec<String> = COLUMNS.iter().map(|s| s.to_string()).collect();
    let keep = |s: &Sweep| -> Vec<usize> { (0..s.0.len()).filter(|&k| !s.3[k]).collect() };
    let mut axes = Vec::new();
    let mut samples = Vec::new();
    for (j, s) in sweeps.iter().enumerate() {
        let k = keep(s);
        let values: Vec<f64> = k.iter().map(|&i| s.0[i]).collect();
        let points: Vec<Vector3<f64>> = k.iter().map(|&i| s.1[i]).collect();
        let rots: Vec<UnitQuaternion<f64>> = k.iter().map(|&i| s.2[i]).collect();
        let kind = match t.joints[j].kind {
            JointKind::Revolute => KindChoice::Revolute,
            JointKind::Prismatic => KindChoice::Prismatic,
        };
        let options = FitOptions {
            kind,
            robust: false,
        };
        axes.push(identify::Axis::from(
            &fit::fit_poses(&points, Some(&rots), Some(&values), options).unwrap(),
        ));
        samples.push(SweepSamples {
            joint: j,
            values,
            points,
            rotations: Some(rots),
        });
    }
    let home = vec![0.0; 4];
    let point = ToolPoint::from_samples(tool).unwrap();
    let geo = identify::identify_leg("leg", &names, &axes, &point, &home).unwrap();
    let plain = RefineOptions {
        reject: false,
        ..RefineOptions::default()
    };
    let r = identify::refine_with(&geo.leg, &home, &samples, tool, &plain).unwrap();
    let qs = configurations(t, 200);
    let ss: f64 = qs
        .iter()
        .map(|q| {
            (fk::tool_pose(&r.leg, q, Frame::Trunk).translation.vector - t.tool_at(q))
                .norm_squared()
        })
        .sum();
    (ss / qs.len() as f64).sqrt()
}

/// The refinement's rejected lines of sweep `j` in a leg document.
fn refinement_rejected(doc: &Value, j: usize) -> Vec<u64> {
    doc["report"]["refinement"]["sweeps"][j]["rejected_lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_u64().unwrap())
        .collect()
}

#[test]
fn default_options_reject_outliers_through_the_chain() {
    // 3 mm, 0.2 deg, 5 % gross outliers (50-200 mm, 5-30 deg, in position, rotation or
    // both); fit-joint and extract-dh --refine with their default options. The refined tool
    // is within 1.2x of the whole-chain least squares of the true inliers, every outlier is
    // named in the document, and the sweeps' verdicts are ok.
    let t = truth(20.0);
    let (mut got, mut reference) = (0.0, 0.0);
    let noise = Noise {
        sigma_m: 3e-3,
        sigma_deg: 0.2,
        outliers: 0.05,
    };
    let mut injected = 0;
    for seed in 11..=14 {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let (sweeps, tool) = simulate(&t, 60, noise, seed);
        let files = write(d, &t, &sweeps, &tool);
        let axes = fit_joints(d, &files, false);
        let (code, doc, err) = extract(d, &axes, &files);
        assert_eq!(code, 0, "{err}");
        let doc = doc.unwrap();
        let e = tool_error(&t, &doc);
        let r = inliers_reference(&t, &sweeps, &tool);
        got += e * e;
        reference += r * r;
        let refinement = &doc["report"]["refinement"];
        assert_eq!(refinement["reject_outliers"], true);
        for (j, s) in sweeps.iter().enumerate() {
            let entry = &refinement["sweeps"][j];
            let mut out: Vec<u64> = entry["fit_joint_rejected_lines"]
                .as_array()
                .unwrap()
                .iter()
                .map(|l| l.as_u64().unwrap())
                .collect();
            out.extend(refinement_rejected(&doc, j));
            for (k, &bad) in s.3.iter().enumerate() {
                if bad {
                    injected += 1;
                    assert!(
                        out.contains(&(k as u64 + 2)),
                        "seed {seed} sweep {} line {} kept: {entry}",
                        j + 1,
                        k + 2
                    );
                }
            }
            assert_eq!(entry["verdict"], "ok", "seed {seed}: {entry}");
        }
        // (fit-joint rejects most of them by default; the refinement those it cannot see)
        assert!(!err.contains("warning"), "seed {seed}: {err}");
    }
    assert!(injected > 20, "{injected} outliers");
    let ratio = (got / reference).sqrt();
    eprintln!(
        "5 % outliers ({injected}): refined {:.3} mm, inliers' reference {:.3} mm, ratio {ratio:.4}",
        1e3 * (got / 4.0).sqrt(),
        1e3 * (reference / 4.0).sqrt()
    );
    assert!(
        ratio <= 1.2,
        "refined {:.2} mm / reference {:.2} mm = {ratio}",
        1e3 * (got / 4.0).sqrt(),
        1e3 * (reference / 4.0).sqrt()
    );
}

#[test]
fn clean_sweeps_lose_almost_nothing_to_the_rejection() {
    // Clean 3 mm / 0.2 deg sweeps: at most 1 % of the samples rejected, the refined tool
    // within 1.02x of the plain least squares (--keep-outliers), and every check ok.
    let t = truth(20.0);
    let (mut robust, mut plain) = (0.0, 0.0);
    let (mut rejected, mut samples) = (0, 0);
    let noise = Noise {
        sigma_m: 3e-3,
        sigma_deg: 0.2,
        outliers: 0.0,
    };
    for seed in 21..=24 {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let (sweeps, tool) = simulate(&t, 60, noise, seed);
        let files = write(d, &t, &sweeps, &tool);
        let axes = fit_joints(d, &files, false);
        let (code, doc, err) = extract(d, &axes, &files);
        assert_eq!(code, 0, "{err}");
        let doc = doc.unwrap();
        let refinement = &doc["report"]["refinement"];
        assert_eq!(refinement["verdict"], "ok", "seed {seed}: {err}");
        rejected += refinement["outliers"]["rejected"].as_u64().unwrap();
        samples += refinement["outliers"]["samples"].as_u64().unwrap();
        let e = tool_error(&t, &doc);
        robust += e * e;
        let (code, doc, err) = extract_with(d, &axes, &files, &["--keep-outliers"]);
        assert_eq!(code, 0, "{err}");
        let doc = doc.unwrap();
        assert_eq!(doc["report"]["refinement"]["outliers"]["rejected"], 0);
        let e = tool_error(&t, &doc);
        plain += e * e;
    }
    assert!(
        rejected as f64 <= 0.01 * samples as f64,
        "{rejected} of {samples} clean samples rejected"
    );
    let ratio = (robust / plain).sqrt();
    eprintln!(
        "clean: {rejected} of {samples} samples rejected, refined {:.3} mm, --keep-outliers {:.3} mm, ratio {ratio:.4}",
        1e3 * (robust / 4.0).sqrt(),
        1e3 * (plain / 4.0).sqrt()
    );
    assert!(ratio <= 1.02, "default / --keep-outliers = {ratio}");
}

#[test]
fn chi_square_checks_name_the_bad_sweep_and_a_misstated_noise() {
    let t = truth(20.0);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let noise = Noise {
        sigma_m: 3e-3,
        sigma_deg: 0.2,
        outliers: 0.0,
    };
    let (mut sweeps, tool) = simulate(&t, 50, noise, 31);
    // Sweep 2 (the prismatic joint) measured with 4x the noise of the others.
    let (noisy, _) = simulate(
        &t,
        50,
        Noise {
            sigma_m: 12e-3,
            sigma_deg: 0.8,
            outliers: 0.0,
        },
        32,
    );
    sweeps[1] = noisy[1].clone();
    let files = write(d, &t, &sweeps, &tool);
    let axes = fit_joints(d, &files, false);
    let (code, doc, err) = extract(d, &axes, &files);
    assert_eq!(code, 0, "{err}");
    let doc = doc.unwrap();
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning")).collect();
    assert!(
        warnings.iter().any(|l| l.contains("sweep 2 (joint q2)")),
        "{err}"
    );
    assert!(
        warnings
            .iter()
            .all(|l| !l.contains("sweep 1") && !l.contains("sweep 3")),
        "{err}"
    );
    let refinement = &doc["report"]["refinement"];
    assert_ne!(refinement["sweeps"][1]["verdict"], "ok");
    assert_eq!(refinement["sweeps"][0]["verdict"], "ok");
    assert_ne!(refinement["verdict"], "ok");

    // The clean sweeps: ok with the estimated noise and with the true noise stated; a stated
    // noise 3x too small (or 3x too large) is named for the whole refinement.
    let (sweeps, tool) = simulate(&t, 50, noise, 33);
    let files = write(d, &t, &sweeps, &tool);
    let axes = fit_joints(d, &files, false);
    for (stated, ok) in [
        (None, true),
        (Some("0.003"), true),
        (Some("0.001"), false),
        (Some("0.009"), false),
    ] {
        let mut more = vec!["--orientation-noise-sigma-deg", "0.2"];
        if let Some(s) = stated {
            more.extend(["--noise-sigma-m", s]);
        }
        let (code, doc, err) = extract_with(d, &axes, &files, &more);
        assert_eq!(code, 0, "{err}");
        let doc = doc.unwrap();
        let whole = &doc["report"]["refinement"]["whole"];
        assert_eq!(whole["verdict"] == "ok", ok, "stated {stated:?}: {whole}");
        assert_eq!(
            err.contains("warning: refinement positions"),
            !ok,
            "stated {stated:?}: {err}"
        );
    }

    // Sweep 4 taken with joint 3 at 0.2 rad while the home table says 0: every sweep fits
    // its own axis, but not one chain.
    let (mut sweeps, tool) = simulate(&t, 50, noise, 34);
    let mut rng = ChaCha8Rng::seed_from_u64(35);
    let (lo, hi) = t.ranges[3];
    for k in 0..50 {
        let q = [0.0, 0.0, 0.2, lo + (hi - lo) * k as f64 / 49.0];
        let pose = t.motion(&q) * t.marker;
        sweeps[3].1[k] = pose.translation.vector + 3e-3 * gauss(&mut rng);
        sweeps[3].2[k] =
            pose.rotation * UnitQuaternion::from_scaled_axis(gauss(&mut rng) * 0.2f64.to_radians());
    }
    let files = write(d, &t, &sweeps, &tool);
    let axes = fit_joints(d, &files, false);
    let (code, doc, err) = extract(d, &axes, &files);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: refinement"), "{err}");
    assert_ne!(
        doc.unwrap()["report"]["refinement"]["whole"]["verdict"],
        "ok"
    );
}

#[test]
fn bad_refinement_options_and_tables_are_one_line_errors() {
    let t = truth(20.0);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let noise = Noise {
        sigma_m: 3e-3,
        sigma_deg: 0.2,
        outliers: 0.0,
    };
    let (sweeps, tool) = simulate(&t, 20, noise, 41);
    let files = write(d, &t, &sweeps, &tool);
    let axes = fit_joints(d, &files, false);
    for bad in [
        ["--noise-sigma-m", "-1"],
        ["--orientation-noise-sigma-deg", "0"],
    ] {
        let (code, _, err) = extract_with(d, &axes, &files, &bad);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(bad[0]), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    // --keep-outliers without --refine.
    let o = crate::support::bin()
        .arg("extract-dh")
        .args(&axes)
        .arg("--keep-outliers")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    // A sweep table cut to its header and two rows: an error naming the sweep, not a panic.
    let text = std::fs::read_to_string(&files[2]).unwrap();
    let short: Vec<&str> = text.lines().take(3).collect();
    std::fs::write(&files[2], short.join("\n") + "\n").unwrap();
    let (code, _, err) = extract(d, &axes, &files);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
