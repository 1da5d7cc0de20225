//! Plots read right: every series its own colour, legends off the data, categories as
//! categories, labels apart, no seams in vector pictures, standard input named as such.

#[path = "plot_support/svg.rs"]
mod svg;

use std::collections::BTreeSet;
use svg::{attr, elements, svg_of, text_attr, texts};

const FIX: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

fn fixture(name: &str) -> String {
    format!("{FIX}/{name}")
}

#[test]
fn sixteen_joint_fits_get_sixteen_colours() {
    // Fig. 14: four legs of four joints each.
    let fit = format!(
        "{},{}",
        fixture("plot_sweep_revolute.csv"),
        fixture("plot_axis_revolute.json")
    );
    let mut args = vec!["joint-fit".to_string()];
    let labels: Vec<String> = (1..=16)
        .map(|k| format!("leg{}.j{}", (k - 1) / 4 + 1, (k - 1) % 4 + 1))
        .collect();
    for _ in 0..16 {
        args.extend(["--fit".to_string(), fit.clone()]);
    }
    args.extend([
        "--labels".to_string(),
        labels.join(","),
        "--plane".into(),
        "xz".into(),
    ]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let svg = svg_of(&args, "");
    let fills: BTreeSet<&str> = elements(&svg, "circle")
        .into_iter()
        .filter_map(|c| text_attr(c, "fill"))
        .collect();
    assert_eq!(fills.len(), 16, "{fills:?}");
}

#[test]
fn standard_input_is_named_stdin_not_dash() {
    let track = std::fs::read_to_string(fixture("plot_track.csv")).unwrap();
    let svg = svg_of(&["path", "-", &fixture("plot_odometry.csv")], &track);
    let labels: Vec<String> = texts(&svg).into_iter().map(|t| t.2).collect();
    assert!(
        labels.iter().any(|l| l.starts_with("stdin (")),
        "{labels:?}"
    );
    assert!(
        !labels.iter().any(|l| l.starts_with("- (") || l == "-"),
        "{labels:?}"
    );
}

#[test]
fn a_3d_view_has_one_opaque_backdrop_and_no_translucent_seams() {
    let svg = svg_of(
        &["workspace", &fixture("plot_workspace.csv"), "--plane", "3d"],
        "",
    );
    let polygons = elements(&svg, "polygon");
    // The three back panels used to be three translucent polygons sharing edges.
    let backdrop: Vec<&&str> = polygons.iter().filter(|p| p.contains("#E6E6E6")).collect();
    assert_eq!(backdrop.len(), 1, "{polygons:?}");
    assert!(
        polygons.iter().all(|p| attr(p, "opacity") == Some(1.0)),
        "{polygons:?}"
    );
    // Its outline is the box's: six corners.
    assert_eq!(svg::points(backdrop[0]).len(), 6, "{}", backdrop[0]);
}

#[test]
fn dense_cells_overlap_their_neighbours_in_svg() {
    // A filled square of 40,000 points (beyond the dot limit: binned into 4 px cells).
    let mut csv = String::from("x_m,y_m,z_m\n");
    for i in 0..200 {
        for k in 0..200 {
            csv.push_str(&format!(
                "{},0,{}\n",
                f64::from(i) / 199.0,
                f64::from(k) / 199.0
            ));
        }
    }
    let svg = svg_of(&["workspace", "-", "--size", "600x600"], &csv);
    let cells: Vec<[f64; 3]> = elements(&svg, "rect")
        .into_iter()
        .filter(|r| r.contains("#1F77B4"))
        .map(|r| {
            [
                attr(r, "x").unwrap(),
                attr(r, "y").unwrap(),
                attr(r, "width").unwrap(),
            ]
        })
        .collect();
    assert!(cells.len() > 1000, "{} cells", cells.len());
    let pitch = cells
        .iter()
        .filter_map(|c| {
            cells
                .iter()
                .filter(|d| d[1] == c[1] && d[0] > c[0])
                .map(|d| d[0] - c[0])
                .reduce(f64::min)
        })
        .fold(f64::INFINITY, f64::min);
    for c in &cells {
        assert!(
            c[2] > pitch,
            "cell {c:?} narrower than the {pitch} px pitch: a seam"
        );
    }
}

/// A Fig. 9b-like cloud: four legs' wheel contacts filling an annulus in the frontal plane
/// (outer radius 1.05 m, inner 0.35 m, a gap of 0.2 m at x = 0), which reaches every corner
/// of its bounding box but the lower ones.
fn annulus() -> String {
    let mut csv = String::from("leg,x_m,y_m,z_m\n");
    for i in 0..120 {
        for k in 0..40 {
            let a = f64::from(i) / 120.0 * std::f64::consts::TAU;
            let r = 0.35 + 0.7 * f64::from(k) / 39.0;
            let (x, z) = (r * a.cos(), r * a.sin() - 0.2);
            if x.abs() < 0.1 {
                continue;
            }
            let leg = if x > 0.0 {
                1 + (i + k) % 2
            } else {
                3 + (i + k) % 2
            };
            csv.push_str(&format!("leg{leg},{x},0,{z}\n"));
        }
    }
    csv
}

#[test]
fn legends_cover_no_data_in_any_kind() {
    let f = fixture;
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
    let cloud = annulus();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["trajectory".into(), f("plot_fk.csv")], ""),
        (vec!["trajectory".into(), f("plot_quintic.csv")], ""),
        (
            vec![
                "comparison".into(),
                f("plot_fk.csv"),
                f("plot_fk_identified.csv"),
                "--plane".into(),
                "xz".into(),
            ],
            "",
        ),
        (vec!["comparison".into(), f("plot_wheel_diff.csv")], ""),
        (
            vec![
                "joint-fit".into(),
                "--fit".into(),
                rev.clone(),
                "--fit".into(),
                pri.clone(),
                "--plane".into(),
                "xz".into(),
            ],
            "",
        ),
        (vec!["wheels".into(), f("plot_maneuverability.json")], ""),
        (
            vec![
                "workspace".into(),
                "-".into(),
                "--drain-m".into(),
                "1.5,0.4,0.8".into(),
                "--psi-deg".into(),
                "10".into(),
            ],
            &cloud,
        ),
        (
            vec![
                "workspace".into(),
                "-".into(),
                "--plane".into(),
                "3d".into(),
            ],
            &cloud,
        ),
        (
            vec![
                "path".into(),
                f("plot_track.csv"),
                f("plot_odometry.csv"),
                "--segments".into(),
                f("plot_segments.csv"),
            ],
            "",
        ),
        (
            vec![
                "map".into(),
                f("plot_marker_map.json"),
                "--plane".into(),
                "xy".into(),
            ],
            "",
        ),
    ];
    for (args, stdin) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        for size in ["1200x900", "700x900"] {
            let mut sized = args.clone();
            sized.extend(["--size", size]);
            let svg = svg_of(&sized, stdin);
            assert!(!svg::legend_boxes(&svg).is_empty(), "{sized:?}: no legend");
            let under = svg::covered(&svg);
            assert!(
                under.is_empty(),
                "{sized:?}: {} data points under a legend, e.g. {:?}",
                under.len(),
                &under[..under.len().min(5)]
            );
        }
    }
}
