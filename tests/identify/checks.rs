//! The identification commands' self-checks: orientation columns a sweep table may give (and
//! the ones it may not), fully duplicated rows, and `--home` tables matched to the joints by
//! name.

use crate::support::{MODEL, bin, fails, runs};
use std::path::{Path, PathBuf};

const JOINTS: [&str; 4] = ["theta1", "b2", "theta3", "theta4"];

/// `synth` of leg 1 at 1 mm and `extra` options into `dir`.
fn synth(dir: &Path, extra: &[&str]) {
    runs(
        bin()
            .args([
                "synth",
                "--model",
                MODEL,
                "--sigma-m",
                "0.001",
                "--seed",
                "4",
            ])
            .args(extra)
            .arg("--out-dir")
            .arg(dir),
    );
}

/// `fit-joint` on `table` with `extra` options; the axis document.
fn fit(table: &Path, extra: &[&str]) -> serde_json::Value {
    serde_json::from_str(&runs(bin().arg("fit-joint").arg(table).args(extra))).unwrap()
}

/// The header and the rows (cells) of a CSV file without quotes or comments.
fn cells(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let split = |l: &str| l.split(',').map(str::to_string).collect::<Vec<_>>();
    let header = split(lines.next().unwrap());
    (header, lines.map(split).collect())
}

fn write_csv(path: &Path, header: &[String], rows: &[Vec<String>]) {
    let mut text = header.join(",") + "\n";
    for r in rows {
        text += &(r.join(",") + "\n");
    }
    std::fs::write(path, text).unwrap();
}

/// Every number of two JSON documents within `tol` (relative to 1 + |a|), every other value
/// equal, except `source`.
fn assert_same(a: &serde_json::Value, b: &serde_json::Value, tol: f64, at: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() <= tol * (1.0 + x.abs()), "{at}: {x} vs {y}");
        }
        (Value::Object(x), Value::Object(y)) => {
            let keys = |o: &serde_json::Map<String, Value>| o.keys().cloned().collect::<Vec<_>>();
            assert_eq!(keys(x), keys(y), "{at}");
            for (k, v) in x {
                if k != "source" {
                    assert_same(v, &y[k], tol, &format!("{at}.{k}"));
                }
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                assert_same(u, v, tol, &format!("{at}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// The rotation matrix of the unit quaternion (w, x, y, z), row-major, written out here
/// rather than taken from the library.
fn matrix(w: f64, x: f64, y: f64, z: f64) -> [f64; 9] {
    [
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

const R: [&str; 9] = [
    "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33",
];

/// The quaternion table `quat` rewritten with `r11..r33` in place of `qw,qx,qy,qz`.
fn matrix_table(quat: &Path, out: &Path) -> PathBuf {
    let (header, rows) = cells(quat);
    let qw = header.iter().position(|h| h == "qw").unwrap();
    let mut h2: Vec<String> = header[..qw].to_vec();
    h2.extend(R.map(String::from));
    h2.extend_from_slice(&header[qw + 4..]);
    let rows2: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let q: Vec<f64> = r[qw..qw + 4].iter().map(|c| c.parse().unwrap()).collect();
            let mut r2 = r[..qw].to_vec();
            r2.extend(matrix(q[0], q[1], q[2], q[3]).map(|v| format!("{v:e}")));
            r2.extend_from_slice(&r[qw + 4..]);
            r2
        })
        .collect();
    write_csv(out, &h2, &rows2);
    out.to_path_buf()
}

#[test]
fn rotation_matrix_columns_fit_as_the_same_rotations_as_quaternions() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    synth(d, &["--sigma-deg", "0.5"]);
    for j in ["theta3", "b2"] {
        let quat = d.join(format!("leg1.{j}.csv"));
        let mat = matrix_table(&quat, &d.join(format!("{j}.matrix.csv")));
        let from_quat = fit(&quat, &[]);
        let from_mat = fit(&mat, &[]);
        // (to 1e-9: the iterative pose fit converges to that from starts a rounding apart)
        assert_same(&from_quat, &from_mat, 1e-9, j);
        // The orientations were used: the points alone fit another axis.
        assert!(from_mat["orientation_noise_sigma_deg"].as_f64().unwrap() > 0.1);
        if j == "theta3" {
            let points = fit(&mat, &["--points-only"]);
            assert_ne!(points["direction"], from_mat["direction"]);
        }
        // The same through the streaming reader (a comment line sends the table there).
        let text = std::fs::read_to_string(&mat).unwrap();
        let (head, body) = text.split_once('\n').unwrap();
        let streamed = d.join(format!("{j}.streamed.csv"));
        std::fs::write(&streamed, format!("{head}\n# streamed\n{body}")).unwrap();
        // (its lines are one further down: the checks name them so)
        let mut streamed = fit(&streamed, &[]);
        let line = |d: &serde_json::Value| d["checks"]["largest_residual"]["line"].as_u64();
        assert_eq!(line(&streamed), line(&from_quat).map(|l| l + 1), "{j}");
        let mut expected = from_quat.clone();
        expected["checks"]["largest_residual"]["line"] =
            streamed["checks"]["largest_residual"]["line"].clone();
        let shifted: Vec<u64> = from_quat["rejected_lines"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l.as_u64().unwrap() + 1)
            .collect();
        assert_eq!(
            streamed["rejected_lines"],
            serde_json::json!(shifted),
            "{j}"
        );
        streamed["rejected_lines"] = expected["rejected_lines"].clone();
        assert_same(&expected, &streamed, 1e-9, j);
    }
}

#[test]
fn rotation_matrix_columns_must_be_whole_and_rotations() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    synth(d, &["--sigma-deg", "0.5"]);
    let quat = d.join("leg1.theta3.csv");
    let mat = matrix_table(&quat, &d.join("matrix.csv"));
    let (header, rows) = cells(&mat);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let refused = |name: &str, header: &[String], rows: &[Vec<String>], parts: &[&str]| {
        let p = d.join(name);
        write_csv(&p, header, rows);
        for stream in [false, true] {
            let input = if stream {
                let text = std::fs::read_to_string(&p).unwrap();
                let (h, b) = text.split_once('\n').unwrap();
                let s = d.join(format!("s.{name}"));
                std::fs::write(&s, format!("{h}\n# streamed\n{b}")).unwrap();
                s
            } else {
                p.clone()
            };
            let err = fails(bin().arg("fit-joint").arg(&input), 1);
            assert_eq!(err.lines().count(), 1, "{err}");
            for part in parts {
                // the comment line moves every data row down one line
                let part = match (stream, part.strip_prefix("line ")) {
                    (true, Some(n)) => format!("line {}", n.parse::<u64>().unwrap() + 1),
                    _ => part.to_string(),
                };
                assert!(err.contains(&part), "{name}: '{part}' not in {err}");
            }
        }
    };
    // A scaled row (line 5) and a mirrored one (line 7: a column negated, det -1).
    let mut scaled = rows.clone();
    for r in &R[..3] {
        let c = col(r);
        let v: f64 = scaled[3][c].parse().unwrap();
        scaled[3][c] = format!("{:e}", v * 1.01);
    }
    refused(
        "scaled.csv",
        &header,
        &scaled,
        &["line 5", "not a rotation"],
    );
    let mut mirrored = rows.clone();
    for k in [0, 3, 6] {
        let c = col(R[k]);
        let v: f64 = mirrored[5][c].parse().unwrap();
        mirrored[5][c] = format!("{:e}", -v);
    }
    refused(
        "mirrored.csv",
        &header,
        &mirrored,
        &["line 7", "determinant -1"],
    );
    // Some of r11..r33 only.
    let r33 = col("r33");
    let drop = |r: &Vec<String>| {
        let mut r = r.clone();
        r.remove(r33);
        r
    };
    refused(
        "partial.csv",
        &drop(&header),
        &rows.iter().map(drop).collect::<Vec<_>>(),
        &["missing r33"],
    );
    // Both a quaternion and a matrix.
    let (qh, qrows) = cells(&quat);
    let both_h: Vec<String> = qh.iter().chain(&header[4..13]).cloned().collect();
    let both_rows: Vec<Vec<String>> = qrows
        .iter()
        .zip(&rows)
        .map(|(q, m)| q.iter().chain(&m[4..13]).cloned().collect())
        .collect();
    refused(
        "both.csv",
        &both_h,
        &both_rows,
        &["both", "qw,qx,qy,qz", "r11"],
    );
}

#[test]
fn orientation_columns_the_reader_does_not_take_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    synth(d, &[]);
    let (header, rows) = cells(&d.join("leg1.theta3.csv"));
    for (cols, named) in [
        (&["roll_deg", "pitch_deg", "yaw_deg"][..], "roll_deg"),
        (&["rx", "ry", "rz"][..], "rx"),
        (&["rx_rad", "ry_rad", "rz_rad"][..], "rx_rad"),
        (&["qx", "qy", "qz"][..], "qx"),
    ] {
        let h: Vec<String> = header
            .iter()
            .cloned()
            .chain(cols.iter().map(|c| c.to_string()))
            .collect();
        let r: Vec<Vec<String>> = rows
            .iter()
            .map(|r| {
                r.iter()
                    .cloned()
                    .chain(cols.iter().map(|_| "0".into()))
                    .collect()
            })
            .collect();
        let p = d.join("odd.csv");
        write_csv(&p, &h, &r);
        let err = fails(bin().arg("fit-joint").arg(&p), 1);
        assert_eq!(err.lines().count(), 1, "{err}");
        for part in [named, "line 1", "qw,qx,qy,qz", "r11"] {
            assert!(err.contains(part), "{cols:?}: '{part}' not in {err}");
        }
    }
}

#[test]
fn fully_duplicated_rows_are_refused_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    synth(d, &[]);
    let table = d.join("leg1.theta3.csv");
    let text = std::fs::read_to_string(&table).unwrap();
    let (head, body) = text.split_once('\n').unwrap();
    let n = body.lines().count();
    assert_eq!(n, 50);
    let once = fit(&table, &[]);
    // The log appended to itself: row 1 (line 2) comes back on line n + 2.
    let twice = d.join("twice.csv");
    std::fs::write(&twice, format!("{head}\n{body}{body}")).unwrap();
    let err = fails(bin().arg("fit-joint").arg(&twice), 1);
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in [
        "line 52",
        "repeats line 2 ",
        "50 rows",
        "--allow-duplicates",
    ] {
        assert!(err.contains(part), "'{part}' not in {err}");
    }
    // The same through the streaming reader (a comment line moves every row down one).
    let streamed = d.join("streamed.csv");
    std::fs::write(&streamed, format!("{head}\n# twice\n{body}{body}")).unwrap();
    let err = fails(bin().arg("fit-joint").arg(&streamed), 1);
    assert!(
        err.contains("line 53") && err.contains("repeats line 3 "),
        "{err}"
    );
    // Allowed, the doubled table fits the same axis with sigmas sqrt 2 smaller.
    let allowed = fit(&twice, &["--allow-duplicates"]);
    assert_same(&once["direction"], &allowed["direction"], 1e-9, "direction");
    let ratio = allowed["direction_sigma_deg"].as_f64().unwrap()
        / once["direction_sigma_deg"].as_f64().unwrap();
    assert!((ratio - 0.5f64.sqrt()).abs() < 0.04, "{ratio}");
    // One row given again at the end: named with its first appearance.
    let rows: Vec<&str> = body.lines().collect();
    let again = d.join("again.csv");
    std::fs::write(&again, format!("{head}\n{body}{}\n", rows[9])).unwrap();
    let err = fails(bin().arg("fit-joint").arg(&again), 1);
    assert!(
        err.contains("line 52") && err.contains("repeats line 11 ") && err.contains("1 row"),
        "{err}"
    );
    // A row equal to another in every column but one is no duplicate.
    let mut changed: Vec<String> = rows[9].split(',').map(String::from).collect();
    let last = changed.len() - 1;
    changed[last] = "1".into(); // the outlier flag
    let near = d.join("near.csv");
    std::fs::write(&near, format!("{head}\n{body}{}\n", changed.join(","))).unwrap();
    fit(&near, &[]);
}

/// The home table `theta1_deg,b2_m,theta3_deg,theta4_deg` = 30,0.25,-20,90 with its columns
/// in the order `order` (indices into it).
fn home_table(path: &Path, order: [usize; 4]) -> PathBuf {
    let h = ["theta1_deg", "b2_m", "theta3_deg", "theta4_deg"];
    let v = ["30", "0.25", "-20", "90"];
    let text = format!(
        "{}\n{}\n",
        order.map(|i| h[i]).join(","),
        order.map(|i| v[i]).join(",")
    );
    std::fs::write(path, text).unwrap();
    path.to_path_buf()
}

#[test]
fn home_tables_are_matched_to_the_joints_by_name() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let ordered = home_table(&r.join("ordered.csv"), [0, 1, 2, 3]);
    let reordered = home_table(&r.join("reordered.csv"), [3, 2, 0, 1]);
    let swapped = home_table(&r.join("swapped.csv"), [0, 1, 3, 2]);
    // synth writes the same sweeps from a reordered home table.
    let a = r.join("a");
    synth(&a, &["--home", ordered.to_str().unwrap()]);
    for (name, home) in [("b", &reordered), ("c", &swapped)] {
        let d = r.join(name);
        synth(&d, &["--home", home.to_str().unwrap()]);
        for f in JOINTS
            .map(|j| format!("leg1.{j}.csv"))
            .iter()
            .chain([&"leg1.home.csv".to_string()])
        {
            assert_eq!(
                std::fs::read(a.join(f)).unwrap(),
                std::fs::read(d.join(f)).unwrap(),
                "{name}: {f}"
            );
        }
    }
    // extract-dh identifies the same leg with the names from --names or --nominal.
    let axes: Vec<PathBuf> = JOINTS
        .iter()
        .map(|j| {
            let out = a.join(format!("leg1.{j}.json"));
            runs(
                bin()
                    .arg("fit-joint")
                    .arg(a.join(format!("leg1.{j}.csv")))
                    .arg("-o")
                    .arg(&out),
            );
            out
        })
        .collect();
    let extract = |home: &Path, extra: &[&str]| -> serde_json::Value {
        let out = runs(
            bin()
                .arg("extract-dh")
                .args(&axes)
                .arg("--tool")
                .arg(a.join("leg1.tool.csv"))
                .arg("--home")
                .arg(home)
                .args(extra),
        );
        serde_json::from_str(&out).unwrap()
    };
    let want = extract(&ordered, &[]);
    assert_eq!(want["joints"][2]["name"], "theta3");
    let names = ["--names", "theta1,b2,theta3,theta4"];
    let nominal = ["--nominal", MODEL];
    for home in [&ordered, &reordered, &swapped] {
        assert_eq!(extract(home, &names)["joints"], want["joints"], "{home:?}");
        let with_nominal = extract(home, &nominal);
        let without_nominal = extract(&ordered, &nominal);
        assert_eq!(
            with_nominal["joints"], without_nominal["joints"],
            "{home:?}"
        );
        assert_eq!(
            with_nominal["report"], without_nominal["report"],
            "{home:?}"
        );
    }
    // A joint the names do not have, and one the table leaves out, are named.
    let odd = r.join("odd.csv");
    std::fs::write(
        &odd,
        "theta1_deg,b2_m,theta3_deg,theta5_deg\n30,0.25,-20,90\n",
    )
    .unwrap();
    let run = |home: &Path, extra: &[&str]| {
        let err = fails(
            bin()
                .arg("extract-dh")
                .args(&axes)
                .arg("--home")
                .arg(home)
                .args(extra),
            1,
        );
        assert_eq!(err.lines().count(), 1, "{err}");
        err
    };
    let err = run(&odd, &names);
    assert!(
        err.contains("'theta5_deg'") && err.contains("theta4"),
        "{err}"
    );
    let short = r.join("short.csv");
    std::fs::write(&short, "theta4_deg,theta1_deg,b2_m\n90,30,0.25\n").unwrap();
    let err = run(&short, &nominal);
    assert!(err.contains("no column for joint 'theta3'"), "{err}");
    let err = fails(
        bin()
            .args(["synth", "--model", MODEL, "--home"])
            .arg(&odd)
            .arg("--out-dir")
            .arg(r.join("bad")),
        1,
    );
    assert!(
        err.contains("'theta5_deg'") && err.contains("leg 'leg1'"),
        "{err}"
    );
}

#[test]
fn duplicated_rows_are_found_across_the_parallel_readers_chunks_and_blanks() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    synth(d, &["--points", "8000", "--leg", "leg1"]);
    let text = std::fs::read_to_string(d.join("leg1.theta3.csv")).unwrap();
    // large enough for the parallel reader to split it into chunks
    assert!(text.len() > 600_000, "{}", text.len());
    let (head, body) = text.split_once('\n').unwrap();
    let rows: Vec<&str> = body.lines().collect();
    // Row 7000 (line 7002), far into a later chunk, given again with blanks around its cells
    // before the last row (line 8002).
    let spaced = rows[7000].replace(',', " , ");
    let mut lines: Vec<String> = rows.iter().map(|r| r.to_string()).collect();
    lines.insert(rows.len() - 1, format!(" {spaced}\t"));
    let p = d.join("spaced.csv");
    std::fs::write(&p, format!("{head}\n{}\n", lines.join("\n"))).unwrap();
    let err = fails(bin().arg("fit-joint").arg(&p), 1);
    assert!(
        err.contains("line 8001") && err.contains("repeats line 7002 ") && err.contains("1 row"),
        "{err}"
    );
    fit(&p, &["--allow-duplicates"]);
}
