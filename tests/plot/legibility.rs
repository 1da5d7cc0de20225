//! Plots read right: every series its own colour, legends off the data, categories as
//! categories, labels apart, no seams in vector pictures, standard input named as such.

use crate::support::svg;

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

#[test]
fn an_integer_column_colours_by_category() {
    // Four segments of a path, numbered 1..4, as `track path` numbers them.
    let mut csv = String::from("x_m,y_m,z_m,segment\n");
    for k in 0..200 {
        let s = k / 50 + 1;
        csv.push_str(&format!(
            "{},{},0,{s}\n",
            f64::from(k) * 0.01,
            f64::from(s) * 0.1
        ));
    }
    let svg = svg_of(
        &["workspace", "-", "--plane", "xy", "--color", "segment"],
        &csv,
    );
    let labels: Vec<String> = texts(&svg).into_iter().map(|t| t.2).collect();
    for s in 1..=4 {
        assert!(labels.contains(&format!("segment {s}")), "{labels:?}");
    }
    // No colour bar: no fractional segment numbers anywhere.
    assert!(
        !labels.iter().any(|l| l.contains("1.25") || l == "segment"),
        "{labels:?}"
    );
    let fills: BTreeSet<&str> = elements(&svg, "circle")
        .into_iter()
        .filter_map(|c| text_attr(c, "fill"))
        .collect();
    assert_eq!(fills.len(), 4, "{fills:?}");
    // Each segment's dots in one colour, a different one for each segment.
    let dots: Vec<(&str, f64)> = elements(&svg, "circle")
        .into_iter()
        .filter(|c| attr(c, "r") == Some(2.0))
        .map(|c| (text_attr(c, "fill").unwrap(), attr(c, "cy").unwrap()))
        .collect();
    assert_eq!(dots.len(), 200);
    for s in 0..4 {
        let colours: BTreeSet<&str> = dots[s * 50..(s + 1) * 50].iter().map(|d| d.0).collect();
        assert_eq!(colours.len(), 1, "segment {}: {colours:?}", s + 1);
    }
    // A column of many whole numbers keeps its colour bar, with whole-number ticks.
    let mut csv = String::from("x_m,y_m,z_m,id\n");
    for k in 0..100 {
        csv.push_str(&format!("{},0,0,{k}\n", f64::from(k) * 0.01));
    }
    let svg = svg_of(&["workspace", "-", "--plane", "xy", "--color", "id"], &csv);
    let ticks: Vec<String> = texts(&svg)
        .into_iter()
        .map(|t| t.2)
        .filter(|t| ["0", "25", "49.5", "50", "74", "75", "99"].contains(&t.as_str()))
        .collect();
    assert!(
        ticks.contains(&"0".to_string()) && ticks.contains(&"99".to_string()),
        "{ticks:?}"
    );
    assert!(!ticks.contains(&"49.5".to_string()), "{ticks:?}");
}

/// The box of an SVG text at its font size, from the font's own advances: left, top, right,
/// bottom (the text is anchored at its left end, vertically centred).
fn text_box(x: f64, y: f64, text: &str, font_size: f64) -> [f64; 4] {
    use ab_glyph::{Font, FontRef, ScaleFont};
    let face = FontRef::try_from_slice(include_bytes!("../../data/fonts/DejaVuSans.ttf")).unwrap();
    let em = face.units_per_em().unwrap();
    let scaled = face.as_scaled((font_size as f32) * face.height_unscaled() / em);
    let width: f32 = text
        .chars()
        .map(|c| scaled.h_advance(face.glyph_id(c)))
        .sum();
    // Digits and capitals: 0.73 em above the baseline, which lies 0.27 em below y.
    [
        x,
        y - 0.46 * font_size,
        x + f64::from(width),
        y + 0.27 * font_size,
    ]
}

/// The texts of an SVG that match `keep`, with their boxes.
fn labels(svg: &str, keep: impl Fn(&str) -> bool) -> Vec<(String, [f64; 4])> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let (tag, rest) = t.split_once('>')?;
            let content = rest.split("</text>").next()?.trim().to_string();
            let size = attr(tag, "font-size")?;
            keep(&content).then(|| {
                let b = text_box(attr(tag, "x")?, attr(tag, "y")?, &content, size);
                Some((content, b))
            })?
        })
        .collect()
}

fn overlapping(labels: &[(String, [f64; 4])]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (i, (a, p)) in labels.iter().enumerate() {
        for (b, q) in &labels[i + 1..] {
            if p[0] < q[2] && q[0] < p[2] && p[1] < q[3] && q[1] < p[3] {
                out.push((a.clone(), b.clone()));
            }
        }
    }
    out
}

#[test]
fn turn_and_segment_labels_do_not_overlap() {
    let svg = svg_of(
        &[
            "path",
            &fixture("plot_track.csv"),
            "--segments",
            &fixture("plot_segments.csv"),
            "--size",
            "900x700",
        ],
        "",
    );
    let found = labels(&svg, |t| t.starts_with('S') || t.starts_with("turn"));
    assert_eq!(found.len(), 3, "{found:?}");
    assert!(overlapping(&found).is_empty(), "{found:?}");
}

#[test]
fn marker_ids_do_not_overlap() {
    // Five markers of 0.1 m side 0.15 m apart and one 10 m away: at the map's scale the ids
    // of the five would sit on one another.
    let mut markers = Vec::new();
    let square = |cx: f64, cy: f64| {
        format!(
            "[[{},{},0],[{},{},0],[{},{},0],[{},{},0]]",
            cx - 0.05,
            cy + 0.05,
            cx + 0.05,
            cy + 0.05,
            cx + 0.05,
            cy - 0.05,
            cx - 0.05,
            cy - 0.05
        )
    };
    for k in 0..5 {
        markers.push(format!(
            "{{\"id\": {}, \"corners_m\": {}}}",
            101 + k,
            square(0.15 * f64::from(k), 0.0)
        ));
    }
    markers.push(format!(
        "{{\"id\": 7, \"corners_m\": {}}}",
        square(10.0, 6.0)
    ));
    let map = format!(
        "{{\"format\": \"tarantula-marker-map/1\", \"marker_size_m\": 0.1, \"markers\": [{}]}}",
        markers.join(",")
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("map.json");
    std::fs::write(&path, map).unwrap();
    for plane in ["xy", "3d"] {
        let svg = svg_of(&["map", path.to_str().unwrap(), "--plane", plane], "");
        let found = labels(&svg, |t| {
            t == "7" || (101..=105).any(|id| t == id.to_string())
        });
        assert_eq!(found.len(), 6, "{plane}: {found:?}");
        assert!(overlapping(&found).is_empty(), "{plane}: {found:?}");
    }
}
