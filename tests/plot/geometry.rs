//! Plot geometry: known points are drawn where the axes say they are. The axis scale of each
//! picture is read from its own tick labels (value and pixel position in the SVG), the plot
//! area from its grid; then every point must sit at its mapped position, in the SVG and in
//! the PNG of the same size, in each plane and at more than one aspect ratio, with one unit
//! the same length on both axes and the cloud filling the plot area up to the padding.

use crate::support::bin;
use crate::support::svg;

use std::path::Path;
use svg::{Axes, attr, elements, shown, svg_of};

/// Colour of the first series.
const SERIES: [u8; 3] = [31, 119, 180];
/// Colour of the grid lines at the ticks.
const TICK_GRID: [u8; 3] = [215, 215, 215];

/// The corners of a box with unequal sides and an off-centre marker inside it, and which two
/// coordinates each plane shows.
const POINTS: [[f64; 3]; 9] = [
    [0.0, 2.0, -0.3],
    [1.0, 2.0, -0.3],
    [1.0, 2.5, -0.3],
    [0.0, 2.5, -0.3],
    [0.0, 2.0, 0.5],
    [1.0, 2.0, 0.5],
    [1.0, 2.5, 0.5],
    [0.0, 2.5, 0.5],
    [0.25, 2.1, 0.1],
];

fn plot(dir: &Path, input: &Path, plane: &str, size: (u32, u32), ext: &str) -> std::path::PathBuf {
    let out = dir.join(format!("{plane}-{}x{}.{ext}", size.0, size.1));
    bin()
        .args(["plot", "workspace"])
        .arg(input)
        .args([
            "--plane",
            plane,
            "--size",
            &format!("{}x{}", size.0, size.1),
        ])
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    out
}

/// Pixel rows or columns (`vertical`) of the PNG where more than a third of the plot area's
/// extent has the tick grid colour.
fn grid_lines(img: &image::RgbImage, vertical: bool) -> Vec<f64> {
    let (w, h) = img.dimensions();
    let (n, len) = if vertical { (w, h) } else { (h, w) };
    (0..n)
        .filter(|&i| {
            let count = (0..len)
                .filter(|&j| {
                    let (x, y) = if vertical { (i, j) } else { (j, i) };
                    img.get_pixel(x, y).0 == TICK_GRID
                })
                .count();
            count as u32 > len / 3
        })
        .map(f64::from)
        .collect()
}

#[test]
fn workspace_points_land_where_the_axes_say_in_every_plane_and_aspect() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("box.csv");
    let mut csv = String::from("x_m,y_m,z_m\n");
    for p in POINTS {
        csv.push_str(&format!("{},{},{}\n", p[0], p[1], p[2]));
    }
    std::fs::write(&input, csv).unwrap();
    for plane in ["xz", "xy", "yz"] {
        let (iu, iv) = shown(plane);
        for size in [(800, 500), (500, 800), (1200, 900)] {
            let what = format!("{plane} {}x{}", size.0, size.1);
            let svg =
                std::fs::read_to_string(plot(dir.path(), &input, plane, size, "svg")).unwrap();
            let axes = Axes::of(&svg);
            // One unit is as long on both axes (the vertical axis points up).
            let (sx, sy) = (axes.x.1, -axes.y.1);
            // (to a pixel or two of rounding over the plot)
            assert!(
                (sx - sy).abs() < 0.004 * sx,
                "{what}: {sx} vs {sy} px per m"
            );
            // The cloud lies inside the plot area and fills it along one axis up to the
            // padding (5 % of the data span on each side).
            let span = |i: usize| {
                let v: Vec<f64> = POINTS.iter().map(|p| p[i]).collect();
                v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                    - v.iter().cloned().fold(f64::INFINITY, f64::min)
            };
            let [left, top, right, bottom] = axes.area;
            let fill = (span(iu) * sx / (right - left)).max(span(iv) * sy / (bottom - top));
            assert!(
                (fill - 1.0 / 1.1).abs() < 0.02,
                "{what}: the cloud fills {fill} of the area"
            );
            // Every point at its place in the SVG, and nothing else drawn as a point.
            let circles: Vec<(f64, f64)> = elements(&svg, "circle")
                .iter()
                .map(|c| (attr(c, "cx").unwrap(), attr(c, "cy").unwrap()))
                .collect();
            assert_eq!(circles.len(), POINTS.len(), "{what}");
            let expected: Vec<(f64, f64)> =
                POINTS.iter().map(|p| axes.pixel(p[iu], p[iv])).collect();
            for (e, c) in expected.iter().zip(&circles) {
                assert!(
                    (e.0 - c.0).abs() <= 1.0 && (e.1 - c.1).abs() <= 1.0,
                    "{what}: point at {c:?}, expected {e:?}"
                );
                assert!(
                    c.0 > left && c.0 < right && c.1 > top && c.1 < bottom,
                    "{what}"
                );
            }
            // The PNG of the same size: its tick grid where the SVG's tick labels are, and
            // the series colour only at the expected points.
            let png = plot(dir.path(), &input, plane, size, "png");
            let img = image::open(&png).unwrap().to_rgb8();
            assert_eq!(img.dimensions(), size);
            for (ticks, vertical) in [(&axes.x_ticks, true), (&axes.y_ticks, false)] {
                let lines = grid_lines(&img, vertical);
                for t in ticks {
                    assert!(
                        lines.iter().any(|l| (l - t).abs() <= 1.0),
                        "{what}: no grid line at tick {t} ({lines:?})"
                    );
                }
            }
            let mut near = vec![0usize; expected.len()];
            for (x, y, p) in img.enumerate_pixels() {
                if p.0 != SERIES {
                    continue;
                }
                let (x, y) = (f64::from(x), f64::from(y));
                let mut any = false;
                for (k, e) in expected.iter().enumerate() {
                    if (e.0 - x).abs() <= 3.0 && (e.1 - y).abs() <= 3.0 {
                        near[k] += 1;
                        any = true;
                    }
                }
                assert!(any, "{what}: a data pixel at ({x}, {y}) is near no point");
            }
            assert!(
                near.iter().all(|&n| n >= 4),
                "{what}: pixels per point {near:?}"
            );
        }
    }
}

#[test]
fn a_dense_circle_is_drawn_round_at_its_radius() {
    // 30,000 points: beyond 20,000 the cloud is drawn as filled cells (4 px in SVG, 2 px in
    // PNG). A circle of radius 0.5 m about (0.3, -0.2) in the frontal plane.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("circle.csv");
    let (cx, cz, r) = (0.3, -0.2, 0.5);
    let mut csv = String::from("x_m,y_m,z_m\n");
    for k in 0..30_000 {
        let a = k as f64 * std::f64::consts::TAU / 30_000.0;
        csv.push_str(&format!("{},0,{}\n", cx + r * a.cos(), cz + r * a.sin()));
    }
    std::fs::write(&input, csv).unwrap();
    for size in [(900, 600), (600, 900)] {
        let what = format!("{}x{}", size.0, size.1);
        let svg = std::fs::read_to_string(plot(dir.path(), &input, "xz", size, "svg")).unwrap();
        let axes = Axes::of(&svg);
        let (ox, oy) = axes.pixel(cx, cz);
        let radius = r * axes.x.1;
        // The angular sector (of 36) of an inked spot, which must lie on the circle.
        let sector = |x: f64, y: f64, cell: f64| {
            let d = (x - ox).hypot(y - oy);
            assert!(
                (d - radius).abs() <= cell + 1.0,
                "{what}: ink at {d} px from the centre, radius {radius} px"
            );
            let a = (oy - y).atan2(x - ox).rem_euclid(std::f64::consts::TAU);
            (a / std::f64::consts::TAU * 36.0) as usize % 36
        };
        let mut sectors = [0usize; 36];
        let fill = format!(
            "fill=\"#{:02X}{:02X}{:02X}\"",
            SERIES[0], SERIES[1], SERIES[2]
        );
        let cells: Vec<&str> = elements(&svg, "rect")
            .into_iter()
            .filter(|t| t.contains(&fill))
            .collect();
        assert!(cells.len() > 100, "{what}: {} cells", cells.len());
        for c in cells {
            let (x, y, w) = (
                attr(c, "x").unwrap(),
                attr(c, "y").unwrap(),
                attr(c, "width").unwrap(),
            );
            sectors[sector(x + 0.5 * w, y + 0.5 * w, 4.0)] += 1;
        }
        assert!(
            sectors.iter().all(|&n| n > 0),
            "{what}: SVG sectors {sectors:?}"
        );
        sectors = [0; 36];
        let img = image::open(plot(dir.path(), &input, "xz", size, "png"))
            .unwrap()
            .to_rgb8();
        for (x, y, p) in img.enumerate_pixels() {
            if p.0 == SERIES {
                sectors[sector(f64::from(x) + 0.5, f64::from(y) + 0.5, 2.0)] += 1;
            }
        }
        assert!(
            sectors.iter().all(|&n| n > 0),
            "{what}: PNG sectors {sectors:?}"
        );
    }
}

/// Screen directions (right, up) of the images of the x, y and z unit vectors in a 3D
/// workspace view.
fn axis_images(yaw: f64, pitch: f64) -> [(f64, f64); 3] {
    let csv = "x_m,y_m,z_m\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n";
    let svg = svg_of(
        &[
            "workspace",
            "-",
            "--plane",
            "3d",
            &format!("--yaw-deg={yaw}"),
            &format!("--pitch-deg={pitch}"),
        ],
        csv,
    );
    let c: Vec<(f64, f64)> = elements(&svg, "circle")
        .iter()
        .map(|c| (attr(c, "cx").unwrap(), attr(c, "cy").unwrap()))
        .collect();
    assert_eq!(c.len(), 4);
    [1, 2, 3].map(|k| (c[k].0 - c[0].0, c[0].1 - c[k].1))
}

#[test]
fn a_3d_view_shows_a_right_handed_frame_from_above() {
    // From the front (yaw 0) and a little above: x to the right, z up, y away from the eye,
    // so up the screen, shortened by sin(pitch) against z's cos(pitch).
    let [x, y, z] = axis_images(0.0, 20.0);
    assert!(x.0 > 0.0 && x.1.abs() <= 1.0, "x {x:?}");
    assert!(z.1 > 0.0 && z.0.abs() <= 1.0, "z {z:?}");
    assert!(y.1 > 0.0 && y.0.abs() <= 1.0, "y {y:?}");
    let ratio = y.1 / z.1;
    let expected = 20f64.to_radians().tan();
    assert!(
        (ratio - expected).abs() < 0.02,
        "{ratio} vs tan 20 deg {expected}"
    );
    // From any side above the floor, x then y turn counter-clockwise (as on a map), and z
    // points up the screen.
    for (yaw, pitch) in [(35.0, 20.0), (-40.0, 30.0), (120.0, 10.0), (-150.0, 60.0)] {
        let [x, y, z] = axis_images(yaw, pitch);
        let turn = x.0 * y.1 - x.1 * y.0;
        assert!(
            turn > 0.0,
            "yaw {yaw} pitch {pitch}: x {x:?} y {y:?} mirrored"
        );
        assert!(z.1 > 0.0, "yaw {yaw} pitch {pitch}: z {z:?}");
    }
}
