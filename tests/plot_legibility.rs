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
