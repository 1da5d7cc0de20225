//! Plot geometry of every kind: known points drawn where the picture's own axes say, in the
//! SVG (element coordinates) and the PNG of the same size (pixel colours), in each plane
//! the kind offers and at more than one aspect ratio. Each picture's scale is read from its
//! tick labels, never from the code under test.

use crate::support::bin;
use crate::support::svg;

use svg::{Axes, attr, elements, hex, png_has, points, shown, svg_of, texts};

const SIZES: [&str; 2] = ["900x600", "600x900"];
/// Sizes for pictures of two charts side by side, each wide enough for three ticks an axis.
const WIDE_SIZES: [&str; 2] = ["1200x700", "900x1000"];
const SERIES: [u8; 3] = [31, 119, 180];
const BLACK: [u8; 3] = [0, 0, 0];

/// Writes `text` to a file in `dir` and returns its path.
fn file(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// Centres of the circles of `colour` (and radius `r`) in an SVG, in document order.
fn circles(svg: &str, colour: [u8; 3], r: f64) -> Vec<(f64, f64)> {
    let fill = format!("fill=\"{}\"", hex(colour));
    elements(svg, "circle")
        .into_iter()
        .filter(|c| c.contains(&fill) && attr(c, "r") == Some(r))
        .map(|c| (attr(c, "cx").unwrap(), attr(c, "cy").unwrap()))
        .collect()
}

/// The vertices of the polylines of stroke `colour` and `width`, in document order.
fn polylines(svg: &str, colour: [u8; 3], width: f64) -> Vec<Vec<(f64, f64)>> {
    let stroke = format!("stroke=\"{}\"", hex(colour));
    elements(svg, "polyline")
        .into_iter()
        .filter(|p| p.contains(&stroke) && attr(p, "stroke-width") == Some(width))
        .map(points)
        .collect()
}

/// Asserts that `found` are `expected`, each within `tol` px.
fn same(what: &str, found: &[(f64, f64)], expected: &[(f64, f64)], tol: f64) {
    assert_eq!(
        found.len(),
        expected.len(),
        "{what}: {found:?} vs {expected:?}"
    );
    for (f, e) in found.iter().zip(expected) {
        assert!(
            (f.0 - e.0).abs() <= tol && (f.1 - e.1).abs() <= tol,
            "{what}: at {f:?}, expected {e:?}"
        );
    }
}

/// Both panels' clip rectangles of a picture split at `fraction` of its width.
fn halves(size: &str, fraction: f64) -> ([f64; 4], [f64; 4]) {
    let (w, h) = size.split_once('x').unwrap();
    let (w, h): (f64, f64) = (w.parse().unwrap(), h.parse().unwrap());
    ([0.0, 0.0, w * fraction, h], [w * fraction, 0.0, w, h])
}

#[test]
fn path_vertices_start_and_end_in_every_plane() {
    let corners = [
        [0.0, 0.0, 0.1],
        [2.0, 0.0, 0.1],
        [2.0, 1.0, 0.4],
        [0.0, 1.0, 0.4],
        [0.5, 0.2, 0.9],
    ];
    let mut csv = String::from("frame,t_s,x_m,y_m,z_m\n");
    for (k, c) in corners.iter().enumerate() {
        csv.push_str(&format!("{k},{k},{},{},{}\n", c[0], c[1], c[2]));
    }
    for plane in ["xy", "xz", "yz"] {
        let (i, j) = shown(plane);
        for size in SIZES {
            let what = format!("path {plane} {size}");
            let args = ["path", "-", "--plane", plane, "--size", size];
            let svg = svg_of(&args, &csv);
            let axes = Axes::of(&svg);
            let expected: Vec<(f64, f64)> =
                corners.iter().map(|c| axes.pixel(c[i], c[j])).collect();
            same(&what, &polylines(&svg, SERIES, 2.0)[0], &expected, 1.0);
            same(
                &what,
                &circles(&svg, [44, 160, 44], 6.0)[..1],
                &expected[..1],
                1.0,
            );
            same(&what, &circles(&svg, BLACK, 6.0)[..1], &expected[4..], 1.0);
            // (edges long enough to show beside the start and end dots)
            let mids: Vec<(f64, f64)> = expected
                .windows(2)
                .filter(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) > 30.0)
                .map(|w| (0.5 * (w[0].0 + w[1].0), 0.5 * (w[0].1 + w[1].1)))
                .collect();
            png_has(
                &args,
                &csv,
                &[(&mids, SERIES), (&expected[..1], [44, 160, 44])],
                &what,
            );
        }
    }
}

#[test]
fn pose_frames_and_wheels_in_every_plane() {
    // Two legs: frames f0, f1, then the wheel contact.
    let legs = [
        [[0.2, 0.1, 0.0], [0.3, 0.15, -0.2], [0.35, 0.15, -0.5]],
        [[-0.2, 0.1, 0.0], [-0.3, 0.05, -0.25], [-0.3, 0.0, -0.55]],
    ];
    let mut header = vec!["t_s".to_string()];
    let mut row = vec!["0".to_string()];
    for (l, leg) in legs.iter().enumerate() {
        for (k, p) in leg.iter().enumerate() {
            let prefix = if k < 2 {
                format!("leg{}.f{k}.", l + 1)
            } else {
                format!("leg{}.", l + 1)
            };
            for (a, v) in ["x", "y", "z"].iter().zip(p) {
                header.push(format!("{prefix}{a}_m"));
                row.push(v.to_string());
            }
        }
    }
    let csv = format!("{}\n{}\n", header.join(","), row.join(","));
    for plane in ["xz", "yz", "xy"] {
        let (i, j) = shown(plane);
        for size in SIZES {
            let what = format!("pose {plane} {size}");
            let args = ["pose", "-", "--plane", plane, "--size", size];
            let svg = svg_of(&args, &csv);
            let axes = Axes::of(&svg);
            let px = |p: &[f64; 3]| axes.pixel(p[i], p[j]);
            let wheels: Vec<(f64, f64)> = legs.iter().map(|l| px(&l[2])).collect();
            same(&what, &circles(&svg, BLACK, 5.0), &wheels, 1.0);
            let joints: Vec<(f64, f64)> =
                legs.iter().flat_map(|l| [px(&l[0]), px(&l[1])]).collect();
            same(&what, &circles(&svg, SERIES, 3.0), &joints, 1.0);
            // The trunk through the legs' frame-0 origins, closed.
            let trunk = vec![px(&legs[0][0]), px(&legs[1][0]), px(&legs[0][0])];
            same(&what, &polylines(&svg, SERIES, 3.0)[0], &trunk, 1.0);
            png_has(&args, &csv, &[(&wheels, BLACK), (&joints, SERIES)], &what);
        }
    }
}

#[test]
fn wheels_contacts_headings_and_icr() {
    let wheels = [
        ("leg1", 0.4, 0.3, 30.0),
        ("leg2", 0.4, -0.3, -45.0),
        ("leg3", -0.4, -0.3, 100.0),
        ("leg4", -0.4, 0.3, 170.0),
    ];
    let body: Vec<String> = wheels
        .iter()
        .map(|w| {
            format!(
                "{{\"name\": \"{}\", \"x_m\": {}, \"y_m\": {}, \"heading_deg\": {}}}",
                w.0, w.1, w.2, w.3
            )
        })
        .collect();
    let report = format!(
        "{{\"format\": \"tarantula-maneuverability/1\", \"wheels\": [{}], \"icr\": {{\"at_infinity\": false, \"x_m\": 1.2, \"y_m\": -0.5}}}}",
        body.join(",")
    );
    let dir = tempfile::tempdir().unwrap();
    let path = file(&dir, "report.json", &report);
    for size in SIZES {
        let what = format!("wheels {size}");
        let args = ["wheels", path.as_str(), "--size", size];
        let svg = svg_of(&args, "");
        let axes = Axes::of(&svg);
        let icr = axes.pixel(1.2, -0.5);
        same(&what, &circles(&svg, BLACK, 6.0)[..1], &[icr], 1.0);
        // The base polygon through the contacts, closed.
        let mut base: Vec<(f64, f64)> = wheels.iter().map(|w| axes.pixel(w.1, w.2)).collect();
        base.push(base[0]);
        same(&what, &polylines(&svg, [90, 90, 90], 2.0)[0], &base, 1.0);
        // Each wheel's arrow from its contact along its heading (y up: the screen's is down).
        let palette = [[31, 119, 180], [214, 39, 40], [44, 160, 44], [255, 127, 14]];
        for (k, w) in wheels.iter().enumerate() {
            let arrow = &polylines(&svg, palette[k], 2.0)[0];
            same(&what, &arrow[..1], &[axes.pixel(w.1, w.2)], 1.0);
            let (dx, dy) = (arrow[1].0 - arrow[0].0, arrow[0].1 - arrow[1].1);
            let heading = dy.atan2(dx).to_degrees();
            let off = (heading - w.3 + 540.0).rem_euclid(360.0) - 180.0;
            let len = dx.hypot(dy);
            assert!(
                off.abs() < 180.0 / std::f64::consts::PI / len * 1.5,
                "{what} {}: heading {heading}",
                w.0
            );
        }
        png_has(&args, "", &[(&[icr], BLACK)], &what);
    }
}

#[test]
fn marker_squares_in_every_plane() {
    // One marker flat on the floor, one upright facing -y.
    let squares = [
        [
            [0.0, 0.0, 0.0],
            [0.2, 0.0, 0.0],
            [0.2, 0.2, 0.0],
            [0.0, 0.2, 0.0],
        ],
        [
            [0.5, 0.5, 0.0],
            [0.7, 0.5, 0.0],
            [0.7, 0.5, 0.2],
            [0.5, 0.5, 0.2],
        ],
    ];
    let markers: Vec<String> = squares
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let c: Vec<String> = s
                .iter()
                .map(|p| format!("[{},{},{}]", p[0], p[1], p[2]))
                .collect();
            format!("{{\"id\": {}, \"corners_m\": [{}]}}", k + 3, c.join(","))
        })
        .collect();
    let map = format!(
        "{{\"format\": \"tarantula-marker-map/1\", \"marker_size_m\": 0.2, \"markers\": [{}]}}",
        markers.join(",")
    );
    let dir = tempfile::tempdir().unwrap();
    let path = file(&dir, "map.json", &map);
    for plane in ["xy", "xz", "yz"] {
        let (i, j) = shown(plane);
        for size in SIZES {
            let what = format!("map {plane} {size}");
            let args = ["map", path.as_str(), "--plane", plane, "--size", size];
            let svg = svg_of(&args, "");
            let axes = Axes::of(&svg);
            let lines = polylines(&svg, SERIES, 2.0);
            for (k, s) in squares.iter().enumerate() {
                let mut expected: Vec<(f64, f64)> =
                    s.iter().map(|p| axes.pixel(p[i], p[j])).collect();
                expected.push(expected[0]);
                same(&what, &lines[k], &expected, 1.0);
            }
            let first: Vec<(f64, f64)> = squares
                .iter()
                .map(|s| axes.pixel(s[0][i], s[0][j]))
                .collect();
            same(&what, &circles(&svg, SERIES, 3.0), &first, 1.0);
            png_has(&args, "", &[(&first, SERIES)], &what);
            // The ids written near their markers' centres.
            for (k, s) in squares.iter().enumerate() {
                let c = [0, 1, 2].map(|a| s.iter().map(|p| p[a]).sum::<f64>() / 4.0);
                let at = axes.pixel(c[i], c[j]);
                let id = texts(&svg)
                    .into_iter()
                    .find(|t| t.2 == (k + 3).to_string())
                    .unwrap();
                assert!(
                    (id.0 - at.0).abs() < 80.0 && (id.1 - at.1).abs() < 40.0,
                    "{what}: id {id:?} far from {at:?}"
                );
            }
        }
    }
}

#[test]
fn joint_fit_circle_points_and_residuals() {
    // A revolute joint about y through (0.1, 0.2, -0.3), radius 0.25: 12 points on its circle
    // pushed out by 1 mm and in by 2 mm in turn.
    let (c, r) = ([0.1, 0.2, -0.3], 0.25);
    let offsets: Vec<f64> = (0..12)
        .map(|k| if k % 2 == 0 { 0.001 } else { -0.002 })
        .collect();
    let pts: Vec<[f64; 3]> = offsets
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let a = k as f64 * 0.4;
            [c[0] + (r + o) * a.cos(), c[1], c[2] + (r + o) * a.sin()]
        })
        .collect();
    let mut csv = String::from("q_deg,x_m,y_m,z_m\n");
    for (k, p) in pts.iter().enumerate() {
        csv.push_str(&format!("{k},{},{},{}\n", p[0], p[1], p[2]));
    }
    let axis = format!(
        "{{\"format\": \"tarantula-joint-axis/1\", \"kind\": \"revolute\", \"direction\": [0, 1, 0], \"point_m\": [{}, {}, {}], \"radius_m\": {r}}}",
        c[0], c[1], c[2]
    );
    let dir = tempfile::tempdir().unwrap();
    let fit = format!(
        "{},{}",
        file(&dir, "sweep.csv", &csv),
        file(&dir, "axis.json", &axis)
    );
    for size in WIDE_SIZES {
        let what = format!("joint-fit {size}");
        let args = [
            "joint-fit",
            "--fit",
            fit.as_str(),
            "--plane",
            "xz",
            "--size",
            size,
        ];
        let svg = svg_of(&args, "");
        let (left, right) = halves(size, 0.6);
        let axes = Axes::within(&svg, left);
        let centre = axes.pixel(c[0], c[2]);
        let circle = &polylines(&svg, SERIES, 2.0)[0];
        assert!(circle.len() > 90, "{what}");
        for v in circle {
            let d = (v.0 - centre.0).hypot(v.1 - centre.1);
            assert!(
                (d - r * axes.x.1).abs() <= 1.0,
                "{what}: circle vertex {d} px from the centre"
            );
        }
        let dots: Vec<(f64, f64)> = circles(&svg, SERIES, 3.0);
        let expected: Vec<(f64, f64)> = pts.iter().map(|p| axes.pixel(p[0], p[2])).collect();
        same(&what, &dots[..12], &expected, 1.0);
        // The residual panel: point k at (k, |offset| in mm).
        let res = Axes::within(&svg, right);
        let expected: Vec<(f64, f64)> = offsets
            .iter()
            .enumerate()
            .map(|(k, o)| res.pixel(k as f64, 1e3 * o.abs()))
            .collect();
        same(&what, &dots[12..24], &expected, 1.0);
        png_has(&args, "", &[(&expected, SERIES)], &what);
    }
}

/// The chart under the panel title `title`: for panels side by side, the third of the width
/// the title is in; for panels stacked right of `left` (a fraction of the width), from the
/// title down to the next one.
fn panel(svg: &str, title: &str, left: Option<f64>) -> Axes {
    let all = texts(svg);
    let at = all
        .iter()
        .find(|t| t.2 == title)
        .unwrap_or_else(|| panic!("no panel '{title}'"));
    let size = |name: &str| attr(elements(svg, "svg")[0], name).unwrap();
    let (w, h) = (size("width"), size("height"));
    let clip = match left {
        None => {
            let k = (at.0 / (w / 3.0)).floor();
            [k * w / 3.0, 0.0, (k + 1.0) * w / 3.0, h]
        }
        Some(left) => {
            let next = all
                .iter()
                .filter(|t| t.0 == at.0 && t.1 > at.1 && t.2.ends_with("difference"))
                .map(|t| t.1)
                .fold(h, f64::min);
            [left * w, at.1, w, next]
        }
    };
    Axes::within(svg, clip)
}

#[test]
fn trajectory_curves_at_their_values_in_their_panels() {
    // One kind of quantity: one panel, two curves.
    let mut csv = String::from("t_s,a_deg,b_deg\n");
    let ts: Vec<f64> = (0..=40).map(|k| f64::from(k) * 0.05).collect();
    for t in &ts {
        csv.push_str(&format!("{t},{},{}\n", 10.0 * t, 20.0 * t.sin()));
    }
    for size in SIZES {
        let what = format!("trajectory joints {size}");
        let args = ["trajectory", "-", "--size", size];
        let svg = svg_of(&args, &csv);
        let axes = Axes::of(&svg);
        let a: Vec<(f64, f64)> = ts.iter().map(|t| axes.pixel(*t, 10.0 * t)).collect();
        let b: Vec<(f64, f64)> = ts.iter().map(|t| axes.pixel(*t, 20.0 * t.sin())).collect();
        same(&what, &polylines(&svg, SERIES, 2.0)[0], &a, 1.0);
        same(&what, &polylines(&svg, [214, 39, 40], 2.0)[0], &b, 1.0);
        png_has(&args, &csv, &[(&a[1..40], SERIES)], &what);
    }
    // A wheel-position table: x, y and z each in its own panel.
    let mut csv = String::from("t_s,leg1.x_m,leg1.y_m,leg1.z_m\n");
    let f = [
        |t: f64| 0.3 + 0.1 * t,
        |t: f64| 0.2 - 0.05 * t * t,
        |t: f64| -0.5 + 0.02 * t.cos(),
    ];
    for t in &ts {
        csv.push_str(&format!("{t},{},{},{}\n", f[0](*t), f[1](*t), f[2](*t)));
    }
    for size in SIZES {
        let svg = svg_of(&["trajectory", "-", "--size", size], &csv);
        let lines = polylines(&svg, SERIES, 2.0);
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let what = format!("trajectory wheel {axis} {size}");
            let axes = panel(&svg, &format!("wheel {axis}"), None);
            let expected: Vec<(f64, f64)> = ts.iter().map(|t| axes.pixel(*t, f[k](*t))).collect();
            same(&what, &lines[k], &expected, 1.0);
        }
    }
}

#[test]
fn comparison_paths_and_differences() {
    // The identified wheel 1, 2 and 3 mm off the nominal one along x, -y and z.
    let ts: Vec<f64> = (0..=20).map(|k| f64::from(k) * 0.1).collect();
    let nominal = |t: f64| [0.3 * t, 0.1 + 0.05 * t, -0.5 + 0.1 * t * t];
    let shift = [0.001, -0.002, 0.003];
    let table = |d: [f64; 3]| {
        let mut csv = String::from("t_s,leg1.x_m,leg1.y_m,leg1.z_m\n");
        for t in &ts {
            let p = nominal(*t);
            csv.push_str(&format!(
                "{t},{},{},{}\n",
                p[0] + d[0],
                p[1] + d[1],
                p[2] + d[2]
            ));
        }
        csv
    };
    let dir = tempfile::tempdir().unwrap();
    let nom = file(&dir, "nominal.csv", &table([0.0; 3]));
    let ide = file(&dir, "identified.csv", &table(shift));
    for size in WIDE_SIZES {
        let what = format!("comparison {size}");
        let args = [
            "comparison",
            nom.as_str(),
            ide.as_str(),
            "--plane",
            "xz",
            "--size",
            size,
        ];
        let svg = svg_of(&args, "");
        let (left, _) = halves(size, 0.55);
        let axes = Axes::within(&svg, left);
        let identified: Vec<(f64, f64)> = ts
            .iter()
            .map(|t| {
                let p = nominal(*t);
                axes.pixel(p[0] + shift[0], p[2] + shift[2])
            })
            .collect();
        let lines = polylines(&svg, SERIES, 2.0);
        // The nominal path is dashed (many short polylines), the identified one whole.
        let whole = lines
            .iter()
            .find(|l| l.len() == ts.len())
            .expect("identified path");
        same(&what, whole, &identified, 1.0);
        for (k, a) in ["x", "y", "z"].iter().enumerate() {
            let p = panel(&svg, &format!("{a} difference"), Some(0.55));
            let line = lines
                .iter()
                .filter(|l| l.len() == ts.len())
                .nth(1 + k)
                .unwrap();
            let expected: Vec<(f64, f64)> =
                ts.iter().map(|t| p.pixel(*t, 1e3 * shift[k])).collect();
            same(&format!("{what} d{a}"), line, &expected, 1.0);
        }
    }
}

#[test]
fn stance_contacts_profile_and_trunk() {
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/data/tarantula.json");
    let dir = tempfile::tempdir().unwrap();
    let doc = dir.path().join("stance.json");
    bin()
        .args([
            "stance",
            "-m",
            model,
            "--drain-m",
            "1.5,0.4,0.8",
            "--psi-deg",
            "10",
            "-o",
        ])
        .arg(&doc)
        .assert()
        .success();
    let stance: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&doc).unwrap()).unwrap();
    let doc = doc.to_str().unwrap();
    for size in SIZES {
        let what = format!("stance {size}");
        let args = ["stance", doc, "-m", model, "--size", size];
        let svg = svg_of(&args, "");
        let axes = Axes::of(&svg);
        let xz = |v: &serde_json::Value| axes.pixel(v[0].as_f64().unwrap(), v[1].as_f64().unwrap());
        // Wheel contacts where the plan put them (the plot places the legs by forward
        // kinematics of the planned joints).
        let contacts: Vec<(f64, f64)> = stance["legs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| xz(&l["contact_m"]))
            .collect();
        let mut found = circles(&svg, [200, 30, 30], 6.0);
        found.truncate(contacts.len());
        same(&what, &found, &contacts, 1.5);
        // Every segment of the profile, pavements dark and thick.
        let profile: Vec<(f64, f64)> = stance["profile"]["points_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(xz)
            .collect();
        let pavement = stance["profile"]["pavement"].as_array().unwrap();
        let (mut dark, mut light) = (
            polylines(&svg, [70, 70, 70], 4.0).into_iter(),
            polylines(&svg, [170, 170, 170], 2.0).into_iter(),
        );
        for (k, on) in pavement.iter().enumerate() {
            let seg = if on.as_bool().unwrap() {
                dark.next()
            } else {
                light.next()
            }
            .unwrap();
            same(
                &format!("{what} segment {k}"),
                &seg,
                &profile[k..k + 2],
                1.0,
            );
        }
        // The trunk: its breadth about its origin, level.
        let t = &stance["trunk"];
        let (x, z, half) = (
            t["x_m"].as_f64().unwrap(),
            t["z_m"].as_f64().unwrap(),
            t["half_breadth_m"].as_f64().unwrap(),
        );
        let trunk = &polylines(&svg, BLACK, 6.0)[0];
        same(
            &what,
            trunk,
            &[axes.pixel(x - half, z), axes.pixel(x + half, z)],
            1.0,
        );
        png_has(&args, "", &[(&contacts, [200, 30, 30])], &what);
    }
}
