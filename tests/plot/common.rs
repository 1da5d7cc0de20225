//! `tarantula plot`: every kind renders PNG and SVG of the requested size with its title and
//! axis labels; bad input exits 1 with one message and leaves no file.

use crate::support::{bin, runs, svg};
use std::path::{Path, PathBuf};

const FIX: &str = "tests/fixtures";

/// Runs `plot <args> --out <dir>/<name> --size WxH` and returns the output path.
fn plot(dir: &Path, name: &str, size: (u32, u32), args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut cmd = bin();
    cmd.arg("plot")
        .args(args)
        .arg("--out")
        .arg(&out)
        .arg("--size")
        .arg(format!("{}x{}", size.0, size.1));
    cmd.assert().success();
    out
}

/// The marks of an SVG picture that the PNG of the same plot at the same size must show in
/// their colour: the centre of every filled circle and rectangle and every vertex of every
/// polyline at least 2 px wide, in a colour that is not a grey (grids, axes and text are drawn apart in
/// each format, thin lines smoothed in the PNG), and not within 8 px of an element drawn
/// later in another colour (which may cover it).
fn marks(svg: &str) -> Vec<((f64, f64), [u8; 3])> {
    let colour = |tag: &str, key: &str| -> Option<[u8; 3]> {
        let c = svg::text_attr(tag, key)?.strip_prefix('#')?;
        let byte = |k: usize| u8::from_str_radix(c.get(k..k + 2)?, 16).ok();
        Some([byte(0)?, byte(2)?, byte(4)?])
    };
    // Every element in document order: its marks, the segments it covers, its colour.
    type Segment = ((f64, f64), (f64, f64));
    type Element = (Vec<(f64, f64)>, Vec<Segment>, Option<[u8; 3]>);
    let mut drawn: Vec<Element> = Vec::new();
    for (at, _) in svg.match_indices('<') {
        let tag = &svg[at + 1..];
        let tag = &tag[..tag.find('>').unwrap_or(tag.len())];
        let name = tag.split([' ', '/']).next().unwrap_or("");
        let opaque = svg::attr(tag, "opacity").is_none_or(|o| o == 1.0);
        match name {
            "circle" => {
                let (Some(x), Some(y)) = (svg::attr(tag, "cx"), svg::attr(tag, "cy")) else {
                    continue;
                };
                let mark = if opaque { vec![(x, y)] } else { vec![] };
                drawn.push((mark, vec![((x, y), (x, y))], colour(tag, "fill")));
            }
            "polyline" | "polygon" => {
                let p = svg::points(tag);
                let mut segments: Vec<Segment> = p.windows(2).map(|w| (w[0], w[1])).collect();
                if name == "polygon" && p.len() > 2 {
                    segments.push((p[p.len() - 1], p[0]));
                }
                let wide = svg::attr(tag, "stroke-width").is_some_and(|w| w >= 2.0);
                let (mark, key) = match name {
                    "polyline" if wide && opaque => (p, "stroke"),
                    "polyline" => (vec![], "stroke"),
                    _ => (vec![], "fill"),
                };
                drawn.push((mark, segments, colour(tag, key)));
            }
            "rect" => {
                let [x, y, w, h] = ["x", "y", "width", "height"].map(|k| svg::attr(tag, k));
                let (Some(x), Some(y), Some(w), Some(h)) = (x, y, w, h) else {
                    continue;
                };
                let mark = if opaque {
                    vec![(x + w / 2.0, y + h / 2.0)]
                } else {
                    vec![]
                };
                let c = [(x, y), (x + w, y), (x + w, y + h), (x, y + h)];
                let edges = (0..4).map(|k| (c[k], c[(k + 1) % 4])).collect();
                drawn.push((mark, edges, colour(tag, "fill")));
            }
            "line" => {
                let v = ["x1", "y1", "x2", "y2"].map(|k| svg::attr(tag, k).unwrap_or(f64::NAN));
                drawn.push((
                    vec![],
                    vec![((v[0], v[1]), (v[2], v[3]))],
                    colour(tag, "stroke"),
                ));
            }
            _ => {}
        }
    }
    let near = |p: (f64, f64), (a, b): Segment| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let l = dx * dx + dy * dy;
        let t = if l == 0.0 {
            0.0
        } else {
            (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l).clamp(0.0, 1.0)
        };
        (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy) < 8.0
    };
    let mut marks = Vec::new();
    for (k, (points, _, c)) in drawn.iter().enumerate() {
        let Some(c) = *c else { continue };
        if c[0] == c[1] && c[1] == c[2] {
            continue;
        }
        for &p in points {
            let covered = drawn[k + 1..]
                .iter()
                .any(|(_, s, other)| *other != Some(c) && s.iter().any(|&s| near(p, s)));
            if !covered {
                marks.push((p, c));
            }
        }
    }
    marks
}

/// The PNG decodes, has `size`, and draws what the SVG of the same plot at that size draws:
/// each of the SVG's marks (at least 3, see [`marks`]) has its colour within 2 px in the PNG.
fn check_png(path: &Path, size: (u32, u32), svg: &str) {
    let img = image::open(path).expect("PNG decodes").to_rgb8();
    assert_eq!(img.dimensions(), size, "{}", path.display());
    let marks = marks(svg);
    assert!(
        marks.len() >= 3,
        "{}: {} marks",
        path.display(),
        marks.len()
    );
    let missing: Vec<_> = marks
        .iter()
        .filter(|(at, c)| !svg::inked(&img, *at, *c, 2))
        .collect();
    assert!(
        missing.is_empty(),
        "{}: {} of {} marks not drawn, as {:?}",
        path.display(),
        missing.len(),
        marks.len(),
        &missing[..missing.len().min(5)]
    );
}

/// The SVG has `size` and contains every text of `texts`.
fn check_svg(path: &Path, size: (u32, u32), texts: &[&str]) {
    let svg = std::fs::read_to_string(path).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(100)]);
    assert!(svg.contains(&format!("width=\"{}\"", size.0)));
    assert!(svg.contains(&format!("height=\"{}\"", size.1)));
    for t in texts {
        assert!(svg.contains(t), "{} lacks '{t}'", path.display());
    }
    assert!(svg.matches("<").count() > 50, "too few elements");
}

/// Both formats of one plot: the PNG drawing the SVG's marks, the SVG with the texts.
fn both(args: &[&str], texts: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let png = plot(dir.path(), "a.png", (640, 480), args);
    let same = plot(dir.path(), "same.svg", (640, 480), args);
    check_png(&png, (640, 480), &std::fs::read_to_string(same).unwrap());
    let svg = plot(dir.path(), "a.svg", (800, 500), args);
    check_svg(&svg, (800, 500), texts);
    std::fs::read_to_string(&svg).unwrap()
}

fn fixture(name: &str) -> String {
    format!("{FIX}/{name}")
}

#[test]
fn workspace_planes_and_3d() {
    let ws = fixture("plot_workspace.csv");
    // Each plane labels its own two axes and not the third (where the points land is
    // tests/plot/geometry.rs's).
    for (plane, shown, hidden) in [
        ("xz", ["x (m)", "z (m)"], "y (m)"),
        ("xy", ["x (m)", "y (m)"], "z (m)"),
        ("yz", ["y (m)", "z (m)"], "x (m)"),
    ] {
        let args = ["workspace", &ws, "--plane", plane, "--title", "Leg reach"];
        let svg = both(&args, &["Leg reach", shown[0], shown[1], "leg1", "leg4"]);
        assert!(!svg.contains(hidden), "{plane} labels {hidden}");
    }
    both(
        &[
            "workspace",
            &ws,
            "--plane",
            "3d",
            "--yaw-deg",
            "-40",
            "--title",
            "Reach 3D",
        ],
        &["Reach 3D", "x (m)", "y (m)", "z (m)"],
    );
}

#[test]
fn workspace_drain_and_value_colours() {
    let ws = fixture("plot_workspace.csv");
    both(
        &[
            "workspace",
            &ws,
            "--drain-m",
            "1.4,0.4,0.8",
            "--psi-deg",
            "5",
            "--title",
            "Fit",
        ],
        &["Fit", "x (m)", "z (m)", "drain W 1.40 m"],
    );
    both(
        &[
            "workspace",
            &ws,
            "--color",
            "b2_m",
            "--legs",
            "leg1",
            "--title",
            "Stroke",
        ],
        &["Stroke", "b2 (m)", "x (m)"],
    );
}

#[test]
fn workspace_million_points_are_binned() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("big.csv");
    let mut text = String::from("leg,x_m,y_m,z_m\n");
    for i in 0..30_000 {
        let a = i as f64 * 0.001;
        text.push_str(&format!(
            "leg{},{},{},{}\n",
            i % 4 + 1,
            a.cos(),
            0.1,
            a.sin()
        ));
    }
    std::fs::write(&csv, text).unwrap();
    let csv = csv.to_str().unwrap();
    let png = plot(dir.path(), "big.png", (600, 600), &["workspace", csv]);
    let svg = plot(dir.path(), "big.svg", (600, 600), &["workspace", csv]);
    let body = std::fs::read_to_string(&svg).unwrap();
    check_png(&png, (600, 600), &body);
    // One element per occupied 4 px cell at most, far fewer than the points.
    let rects = body.matches("<rect").count();
    assert!(rects > 100 && rects < 600 * 600 / 16, "{rects} rects");
    assert!(body.matches("<circle").count() < 20);
}

#[test]
fn pose_views_and_overlays() {
    let p = fixture("plot_pose_frames.csv");
    both(
        &["pose", &p, "--title", "Stance"],
        &["Stance", "x (m)", "z (m)", "leg1"],
    );
    both(
        &[
            "pose",
            &p,
            &p,
            "--labels",
            "U-side,V-side",
            "--rows",
            "2",
            "--plane",
            "3d",
        ],
        &["Robot pose", "U-side", "V-side", "y (m)"],
    );
}

#[test]
fn trajectory_joints_and_wheels() {
    both(
        &["trajectory", &fixture("plot_quintic.csv")],
        &[
            "angular velocity",
            "linear position",
            "t (s)",
            "acceleration (deg/s²)",
            "leg2.theta4 (deg)",
        ],
    );
    both(
        &["trajectory", &fixture("plot_fk.csv"), "--title", "Wheels"],
        &["Wheels", "wheel x", "z (m)", "leg3"],
    );
}

/// Runs a failing plot: exit 1, one `tarantula:` line containing `needle`, no output file.
fn fails(args: &[&str], needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.png");
    let assert = bin()
        .arg("plot")
        .args(args)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(1);
    let err = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(err.starts_with("tarantula: "), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "'{needle}' not in: {err}");
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "left files"
    );
}

#[test]
fn bad_inputs_exit_1_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let no_z = dir.path().join("noz.csv");
    std::fs::write(&no_z, "leg,x_m,y_m\nleg1,1,2\n").unwrap();
    let empty = dir.path().join("empty.csv");
    std::fs::write(&empty, "leg,x_m,y_m,z_m\n").unwrap();
    let nan = dir.path().join("nan.csv");
    std::fs::write(&nan, "x_m,y_m,z_m\n1,2,nan\n").unwrap();
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    fails(&["workspace", &s(&no_z)], "'z_m'");
    fails(&["workspace", &s(&empty)], "no data rows");
    fails(&["workspace", &s(&nan)], "line 2");
    fails(&["workspace", "missing.csv"], "missing.csv");
    fails(
        &[
            "workspace",
            &fixture("plot_workspace.csv"),
            "--color",
            "nope_deg",
        ],
        "nope_deg",
    );
    fails(
        &[
            "workspace",
            &fixture("plot_workspace.csv"),
            "--legs",
            "leg9",
        ],
        "leg9",
    );
    fails(
        &[
            "workspace",
            &fixture("plot_workspace.csv"),
            "--drain-m",
            "0.2,0.4,0.8",
        ],
        "not a drain",
    );
    fails(&["pose", &fixture("plot_fk.csv")], "fk --frames all");
    fails(
        &["pose", &fixture("plot_pose_frames.csv"), "--rows", "8"],
        "row 8",
    );
    fails(
        &["trajectory", &fixture("plot_workspace.csv")],
        "time column",
    );
    fails(&["trajectory", &s(&empty)], "time column");
    fails(&["histogram", "a.csv"], "unknown plot kind 'histogram'");
}

#[test]
fn bad_output_paths_exit_1() {
    let ws = fixture("plot_workspace.csv");
    for out in ["/nonexistent-dir/x.png", "out.jpg"] {
        let assert = bin()
            .args(["plot", "workspace", &ws, "--out", out])
            .assert()
            .code(1);
        let err = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(err.contains(out), "{err}");
        assert!(!Path::new(out).exists());
    }
}

#[test]
fn bad_size_is_usage() {
    bin()
        .args([
            "plot",
            "workspace",
            &fixture("plot_workspace.csv"),
            "-o",
            "a.png",
            "--size",
            "10x10",
        ])
        .assert()
        .code(2);
}

#[test]
fn comparison_paths_and_differences() {
    both(
        &[
            "comparison",
            &fixture("plot_fk.csv"),
            &fixture("plot_fk_identified.csv"),
        ],
        &[
            "Identified vs nominal",
            "leg2 identified",
            "dz (mm)",
            "t (s)",
        ],
    );
    both(
        &[
            "comparison",
            &fixture("plot_fk.csv"),
            &fixture("plot_fk_identified.csv"),
            "--plane",
            "xz",
        ],
        &["x (m)", "z (m)", "dx (mm)"],
    );
}

#[test]
fn comparison_needs_matching_tables() {
    fails(
        &[
            "comparison",
            &fixture("plot_fk.csv"),
            &fixture("plot_quintic.csv"),
        ],
        "fk",
    );
    fails(
        &[
            "comparison",
            &fixture("plot_fk.csv"),
            &fixture("plot_pose_frames.csv"),
        ],
        "times differ",
    );
}

#[test]
fn path_with_reference() {
    both(
        &[
            "path",
            &fixture("plot_track.csv"),
            &fixture("plot_odometry.csv"),
            "--labels",
            "tracked,odometry",
        ],
        &["Path", "tracked (", "odometry (", "start", "x (m)", "y (m)"],
    );
    both(
        &["path", &fixture("plot_track.csv"), "--plane", "3d"],
        &["z (m)"],
    );
}

#[test]
fn wheels_report_and_speeds() {
    let report = fixture("plot_maneuverability.json");
    both(
        &["wheels", &report],
        &[
            "Wheel steering (mobility 1, steerability 2)",
            "ICR (1.500, 0.000) m",
            "x (m)",
            "y (m)",
            "leg3",
        ],
    );
    both(
        &[
            "wheels",
            &report,
            "--commands",
            &fixture("plot_commands.csv"),
            "--row",
            "2",
        ],
        &["m/s", "leg1"],
    );
    fails(
        &["wheels", &fixture("plot_pose_frames.csv")],
        "plot_pose_frames.csv",
    );
    fails(
        &["wheels", &report, "--commands", &fixture("plot_fk.csv")],
        "speed",
    );
    fails(
        &[
            "wheels",
            &report,
            "--commands",
            &fixture("plot_commands.csv"),
            "--row",
            "10",
        ],
        "row 10",
    );
}

#[test]
fn odometry_path_without_z() {
    both(
        &[
            "path",
            &fixture("plot_odometry_xy.csv"),
            "--title",
            "Odometry",
        ],
        &["Odometry", "plot_odometry_xy (", "x (m)", "y (m)"],
    );
}

#[test]
fn marker_map_with_cameras_and_path() {
    let map = fixture("plot_marker_map.json");
    both(
        &["map", &map, "--poses", &fixture("plot_track.csv")],
        &[
            "Marker map",
            "markers (99.2 mm)",
            "cameras (5 views)",
            "camera path",
            "z (m)",
            "\n17\n",
        ],
    );
    both(
        &["map", &map, "--plane", "xy"],
        &["x (m)", "y (m)", "\n10\n"],
    );
    fails(&["map", &fixture("plot_maneuverability.json")], "format");
    fails(
        &["map", &fixture("plot_workspace.csv")],
        "plot_workspace.csv",
    );
}

#[test]
fn path_segments_annotated() {
    both(
        &[
            "path",
            &fixture("plot_track.csv"),
            "--segments",
            &fixture("plot_segments.csv"),
        ],
        &[
            "fitted segments",
            "S1 3.990 m",
            "S2 1.000 m",
            "turn 87.8 deg",
        ],
    );
    fails(
        &[
            "path",
            &fixture("plot_track.csv"),
            "--segments",
            &fixture("plot_track.csv"),
        ],
        "start_x",
    );
}

#[test]
fn joint_fits_with_trunk() {
    let f = |n: &str| fixture(n);
    let rev = format!(
        "{},{}",
        f("plot_sweep_revolute.csv"),
        f("plot_axis_revolute.json")
    );
    let pri = format!(
        "{},{}",
        f("plot_sweep_prismatic.csv"),
        f("plot_axis_prismatic.json")
    );
    let trunk = ["j1", "j2", "j3", "j4"]
        .map(|j| f(&format!("plot_axis_{j}.json")))
        .join(",");
    both(
        &[
            "joint-fit",
            "--fit",
            &rev,
            "--fit",
            &pri,
            "--labels",
            "theta1,b2",
            "--trunk-axes",
            &trunk,
        ],
        &[
            "Joint axis fits",
            "theta1 points",
            "b2 rms",
            "distance from fit (mm)",
            "trunk",
            "z (m)",
        ],
    );
    both(
        &["joint-fit", "--fit", &rev, "--plane", "xz"],
        &["x (m)", "z (m)", "plot_axis_revolute rms"],
    );
    fails(
        &[
            "joint-fit",
            "--fit",
            &format!(
                "{},{}",
                f("plot_sweep_revolute.csv"),
                f("plot_maneuverability.json")
            ),
        ],
        "tarantula-joint-axis/1",
    );
    fails(
        &[
            "joint-fit",
            "--fit",
            &format!("{},{}", f("plot_quintic.csv"), f("plot_axis_revolute.json")),
        ],
        "'x_m'",
    );
}

#[test]
fn comparison_from_wheel_difference_table() {
    both(
        &["comparison", &fixture("plot_wheel_diff.csv")],
        &["leg4 nominal", "leg4 identified", "dy (mm)"],
    );
    fails(&["comparison", &fixture("plot_fk.csv")], "nominal.x_m");
}

#[test]
fn geometry_has_equal_scale_on_both_axes() {
    // The outline of a 2 m x 1 m rectangle drawn on a wide and on a tall image must keep its
    // 2:1 shape (one series: no legend in the way).
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("rect.csv");
    let mut text = String::from("x_m,y_m,z_m\n");
    for k in 0..=200 {
        let t = k as f64 / 200.0;
        for (x, y) in [(2.0 * t, 0.0), (2.0 * t, 1.0), (0.0, t), (2.0, t)] {
            text.push_str(&format!("{x},{y},0\n"));
        }
    }
    std::fs::write(&csv, text).unwrap();
    for size in [(900, 400), (400, 900)] {
        let args = ["workspace", csv.to_str().unwrap(), "--plane", "xy"];
        let png = plot(dir.path(), "rect.png", size, &args);
        let img = image::open(&png).unwrap().to_rgb8();
        let (mut x0, mut x1, mut y0, mut y1) = (u32::MAX, 0, u32::MAX, 0);
        for (x, y, p) in img.enumerate_pixels() {
            if p.0 == [31, 119, 180] {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
        }
        // Dots of radius 2 px widen both sides alike.
        let (w, h) = ((x1 - x0) as f64 - 4.0, (y1 - y0) as f64 - 4.0);
        assert!((w / h - 2.0).abs() < 0.04, "{size:?}: {w} x {h} px");
    }
}

#[test]
fn drain_floor_z_m_places_the_drain_floor() {
    let dir = tempfile::tempdir().unwrap();
    let points = dir.path().join("points.csv");
    // three points; the lowest at z = -0.3 m
    let xz = [(-0.5, -0.3), (0.5, 0.2), (0.0, -0.1)];
    let mut text = String::from("x_m,y_m,z_m\n");
    for (x, z) in xz {
        text += &format!("{x},0,{z}\n");
    }
    std::fs::write(&points, text).unwrap();
    let floor = |extra: &[&str]| -> (f64, f64) {
        let svg = dir.path().join("drain.svg");
        runs(
            bin()
                .args(["plot", "workspace"])
                .arg(&points)
                .args(["--drain-m", "1.5,0.4,0.8", "--psi-deg", "10", "-o"])
                .arg(&svg)
                .args(extra),
        );
        let svg = std::fs::read_to_string(&svg).unwrap();
        // the pixel positions of the points give the picture's (x, z) -> pixel map
        let c: Vec<(f64, f64)> = svg::elements(&svg, "circle")
            .iter()
            .filter(|e| e.contains("r="))
            .filter_map(|e| Some((svg::attr(e, "cx")?, svg::attr(e, "cy")?)))
            .collect();
        assert_eq!(c.len(), 3, "{svg}");
        let to_x = |px: f64| xz[0].0 + (px - c[0].0) / (c[1].0 - c[0].0) * (xz[1].0 - xz[0].0);
        let to_z = |py: f64| xz[0].1 + (py - c[0].1) / (c[1].1 - c[0].1) * (xz[1].1 - xz[0].1);
        // the drain: one black line of 8 points, walls, pavements and the channel's notch
        let drain: Vec<Vec<(f64, f64)>> = svg::elements(&svg, "polyline")
            .into_iter()
            .filter(|e| e.contains("stroke-width=\"2\""))
            .map(svg::points)
            .collect();
        assert_eq!(drain.len(), 1, "{svg}");
        let p = &drain[0];
        assert_eq!(p.len(), 8);
        // the inner end of the left pavement, (-w/2, floor)
        (to_x(p[2].0), to_z(p[2].1))
    };
    // 2 px at the picture's scale (about 640 px/m)
    let tol = 3e-3;
    let (x, z) = floor(&[]);
    assert!(
        (x + 0.2).abs() < tol && (z + 0.3).abs() < tol,
        "{x} {z}: at the lowest point"
    );
    let (x, z) = floor(&["--drain-floor-z-m", "-0.5"]);
    assert!((x + 0.2).abs() < tol && (z + 0.5).abs() < tol, "{x} {z}");
}

#[test]
fn an_unknown_plot_kind_lists_the_kinds() {
    let out = bin()
        .args(["plot", "histogram", "x.csv", "-o", "x.png"])
        .assert()
        .failure()
        .get_output()
        .stderr
        .clone();
    let err = String::from_utf8(out).unwrap();
    for kind in [
        "workspace",
        "pose",
        "trajectory",
        "comparison",
        "path",
        "wheels",
        "map",
        "joint-fit",
    ] {
        assert!(err.contains(kind), "'{kind}' not listed: {err}");
    }
}
