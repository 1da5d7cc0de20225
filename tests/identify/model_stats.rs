//! The README's figures for the identified model (`extract-dh --model` after the pipeline at
//! 1 mm noise with seeds 1..4: trunk size, RMS and largest wheel difference along the limit
//! sweep), and `fk` on the assembled model against the simulated truth, each bounded by the
//! spread the noise gives: a seeded Monte Carlo of the same pipeline with other seeds gives
//! the mean and standard deviation of every figure, and a figure must lie within K = 3
//! standard deviations of that mean.

use crate::support::truth;

use std::path::Path;
use std::process::Command;

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
const STANCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/stance.csv");
const README: &str = include_str!("../../README.md");
const BIN: &str = env!("CARGO_BIN_EXE_tarantula");
/// Standard deviations of the Monte Carlo spread a figure may lie from its mean.
const K: f64 = 3.0;
/// Trials of the Monte Carlo (other seeds, same noise).
const TRIALS: u64 = 16;
const LEGS: [&str; 4] = ["leg1", "leg2", "leg3", "leg4"];

fn run(args: &[&str]) -> Vec<u8> {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// One of the [`Figures`].
type Figure = fn(&Figures) -> f64;

/// What one run of the README pipeline gives.
#[derive(Debug, Clone, Copy)]
struct Figures {
    length_m: f64,
    breadth_m: f64,
    rms_m: f64,
    max_m: f64,
    /// Largest distance between a wheel by `fk` on the assembled model and by `fk` on the
    /// simulated robot (the nominal model), over the rows of `data/stance.csv`.
    stance_m: f64,
}

/// The README pipeline (synth, fit-joint, extract-dh per leg, then `extract-dh --model` with
/// `--nominal`) with `synth --sigma-m sigma --seed seed(leg)`, in `dir`.
fn pipeline(dir: &Path, sigma: f64, seed: impl Fn(usize) -> u64, truth: &[Vec<f64>]) -> Figures {
    let p = |f: &str| dir.join(f).to_string_lossy().to_string();
    let model: serde_json::Value =
        serde_json::from_str(include_str!("../../data/tarantula.json")).unwrap();
    for (l, leg) in model["legs"].as_array().unwrap().iter().enumerate() {
        truth::identify(dir, MODEL, leg, sigma, seed(l));
    }
    let legs: Vec<String> = LEGS.iter().map(|l| p(&format!("{l}.json"))).collect();
    let mut args: Vec<&str> = vec!["extract-dh", "--model"];
    args.extend(legs.iter().map(String::as_str));
    let (diff, report, model) = (p("diff.csv"), p("report.json"), p("model.json"));
    args.extend([
        "--nominal",
        MODEL,
        "--wheel-diff",
        &diff,
        "--report",
        &report,
        "-o",
        &model,
    ]);
    run(&args);
    let m = json(Path::new(&model));
    let r = json(Path::new(&report));
    let stance = wheels(&run(&["fk", "--model", &model, "--constrained", STANCE]));
    let stance_m = stance
        .iter()
        .zip(truth)
        .flat_map(|(a, b)| wheel_distances(a, b))
        .fold(0.0, f64::max);
    Figures {
        length_m: m["trunk"]["length_m"].as_f64().unwrap(),
        breadth_m: m["trunk"]["breadth_m"].as_f64().unwrap(),
        rms_m: r["wheel_difference"]["rms_m"].as_f64().unwrap(),
        max_m: r["wheel_difference"]["max_m"].as_f64().unwrap(),
        stance_m,
    }
}

/// The `<leg>.x_m, y_m, z_m` of every leg, per row of an `fk` table.
fn wheels(fk: &[u8]) -> Vec<Vec<f64>> {
    let text = String::from_utf8(fk.to_vec()).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let cols: Vec<usize> = LEGS
        .iter()
        .flat_map(|l| ["x_m", "y_m", "z_m"].map(|c| format!("{l}.{c}")))
        .map(|c| header.iter().position(|h| *h == c).unwrap())
        .collect();
    lines
        .map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect();
            cols.iter().map(|&i| v[i]).collect()
        })
        .collect()
}

/// Distances between the wheels of two rows of [`wheels`].
fn wheel_distances<'a>(a: &'a [f64], b: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
    (0..LEGS.len()).map(move |l| {
        (0..3)
            .map(|k| (a[3 * l + k] - b[3 * l + k]).powi(2))
            .sum::<f64>()
            .sqrt()
    })
}

/// Mean and sample standard deviation.
fn spread(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// The number after `before` in the README (its lines joined), up to the next blank.
fn readme_number(before: &str) -> f64 {
    let text = README.split_whitespace().collect::<Vec<_>>().join(" ");
    let at = text
        .find(before)
        .unwrap_or_else(|| panic!("README has no '{before}'"));
    text[at + before.len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .trim_end_matches(',')
        .parse()
        .unwrap()
}

#[test]
fn readme_identified_model_figures_lie_within_the_noise_spread() {
    let truth = wheels(&run(&["fk", "--model", MODEL, "--constrained", STANCE]));
    let dir = tempfile::tempdir().unwrap();
    // the README's run: synth --seed 1..4
    let readme_run = {
        let d = dir.path().join("readme");
        std::fs::create_dir(&d).unwrap();
        pipeline(&d, 1e-3, |l| l as u64 + 1, &truth)
    };
    // the Monte Carlo: the same pipeline with seeds 1000 t + leg, on two threads
    let trials: Vec<Figures> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2u64)
            .map(|w| {
                let (dir, truth) = (dir.path(), &truth);
                s.spawn(move || {
                    (0..TRIALS)
                        .filter(|t| t % 2 == w)
                        .map(|t| {
                            let d = dir.join(format!("trial{t}"));
                            std::fs::create_dir(&d).unwrap();
                            pipeline(&d, 1e-3, |l| 1000 * (t + 1) + l as u64, truth)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap())
            .collect()
    });
    // The README prints the figures of its run, rounded.
    let trunk = readme_number("the identified trunk is");
    let rms = readme_number("differ from the nominal model by");
    let printed = [
        (
            "the identified trunk is".to_string(),
            readme_run.length_m,
            0.5e-5,
            "length_m",
        ),
        (
            format!("{trunk} x"),
            readme_run.breadth_m,
            0.5e-5,
            "breadth_m",
        ),
        (
            "differ from the nominal model by".to_string(),
            readme_run.rms_m * 1e3,
            0.05,
            "rms_mm",
        ),
        (
            format!("{rms} mm RMS,"),
            readme_run.max_m * 1e3,
            0.05,
            "max_mm",
        ),
    ];
    for (before, got, half_digit, what) in &printed {
        let shown = readme_number(before);
        assert!(
            (shown - got).abs() <= *half_digit + 1e-12,
            "{what}: the README prints {shown}, the run gives {got}"
        );
    }
    // Each figure within K standard deviations of the Monte Carlo mean; the trunk's mean
    // within K standard errors of the nominal size (no bias).
    let figures: [(&str, Figure, Option<f64>); 5] = [
        ("trunk length", |f| f.length_m, Some(0.2855)),
        ("trunk breadth", |f| f.breadth_m, Some(0.1696)),
        ("wheel RMS", |f| f.rms_m, None),
        ("largest wheel difference", |f| f.max_m, None),
        (
            "fk on the assembled model vs the truth",
            |f| f.stance_m,
            None,
        ),
    ];
    for (what, get, nominal) in figures {
        let v: Vec<f64> = trials.iter().map(get).collect();
        let (mean, sd) = spread(&v);
        let x = get(&readme_run);
        assert!(
            (x - mean).abs() <= K * sd,
            "{what}: {x} is {:.2} sd from the mean {mean} (sd {sd}) of {TRIALS} trials",
            (x - mean) / sd
        );
        if let Some(n) = nominal {
            let se = sd / (v.len() as f64).sqrt();
            assert!(
                (mean - n).abs() <= K * se,
                "{what}: mean {mean} vs nominal {n}, standard error {se}"
            );
        }
    }
    // Without noise the assembled model is the simulated robot: fk gives its wheels exactly.
    let d = dir.path().join("exact");
    std::fs::create_dir(&d).unwrap();
    let exact = pipeline(&d, 0.0, |l| l as u64 + 1, &truth);
    assert!(exact.stance_m < 1e-9, "{exact:?}");
    assert!(exact.rms_m < 1e-9, "{exact:?}");
    assert!((exact.length_m - 0.2855).abs() < 1e-9 && (exact.breadth_m - 0.1696).abs() < 1e-9);
}
