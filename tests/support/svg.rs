//! Reading the plots' SVG and PNG back: elements, texts, colours, the axes a chart's tick
//! labels describe, and runs of `tarantula plot` on files or standard input.
use super::bin;

/// Runs `tarantula plot ARGS -o - --format FORMAT` with `stdin`, and returns its output.
pub fn plot_bytes(args: &[&str], format: &str, stdin: &str) -> Vec<u8> {
    let out = bin()
        .arg("plot")
        .args(args)
        .args(["-o", "-", "--format", format])
        .write_stdin(stdin.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "plot {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// The SVG of `tarantula plot ARGS` (standard input `stdin`).
pub fn svg_of(args: &[&str], stdin: &str) -> String {
    String::from_utf8(plot_bytes(args, "svg", stdin)).unwrap()
}

/// The PNG of `tarantula plot ARGS`, decoded.
pub fn png_of(args: &[&str], stdin: &str) -> image::RgbImage {
    image::load_from_memory(&plot_bytes(args, "png", stdin))
        .unwrap()
        .to_rgb8()
}

/// The value of attribute `name` in the element text `tag`.
pub fn attr(tag: &str, name: &str) -> Option<f64> {
    text_attr(tag, name)?.parse().ok()
}

/// The text of attribute `name` in the element text `tag`.
pub fn text_attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = start + tag[start..].find('"')?;
    Some(&tag[start..end])
}

/// Every `<text>` of an SVG: its anchor position and its content.
pub fn texts(svg: &str) -> Vec<(f64, f64, String)> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let (tag, rest) = t.split_once('>')?;
            let content = rest.split("</text>").next()?.trim().to_string();
            Some((attr(tag, "x")?, attr(tag, "y")?, content))
        })
        .collect()
}

/// Every element `name` (e.g. `circle`) of an SVG, as its tag text (with a leading space, so
/// that [`attr`] finds its first attribute too).
pub fn elements<'a>(svg: &'a str, name: &str) -> Vec<&'a str> {
    let open = format!("<{name} ");
    svg.match_indices(&open)
        .filter_map(|(at, _)| {
            let tag = &svg[at + open.len() - 1..];
            tag.split_once('>').map(|(tag, _)| tag)
        })
        .collect()
}

/// The vertices of a `points="x,y x,y ..."` attribute.
pub fn points(tag: &str) -> Vec<(f64, f64)> {
    text_attr(tag, "points")
        .unwrap_or_default()
        .split_whitespace()
        .filter_map(|p| {
            let (x, y) = p.split_once(',')?;
            Some((x.parse().ok()?, y.parse().ok()?))
        })
        .collect()
}

/// Which two coordinates (0 x, 1 y, 2 z) a plane `xy`, `xz` or `yz` shows.
pub fn shown(plane: &str) -> (usize, usize) {
    match plane {
        "xy" => (0, 1),
        "xz" => (0, 2),
        "yz" => (1, 2),
        _ => panic!("no plane '{plane}'"),
    }
}

/// `#RRGGBB` of an RGB colour, as the SVG writes it.
pub fn hex(c: [u8; 3]) -> String {
    format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2])
}

/// Least-squares line `pixel = a + b value` through the pairs; panics when a tick is more than
/// a pixel off it (the labels would not describe a linear axis).
pub fn fit(pairs: &[(f64, f64)]) -> (f64, f64) {
    assert!(pairs.len() >= 3, "too few tick labels: {pairs:?}");
    let n = pairs.len() as f64;
    let (mv, mp) = (
        pairs.iter().map(|p| p.0).sum::<f64>() / n,
        pairs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let b = pairs.iter().map(|p| (p.0 - mv) * (p.1 - mp)).sum::<f64>()
        / pairs.iter().map(|p| (p.0 - mv).powi(2)).sum::<f64>();
    let a = mp - b * mv;
    for &(v, p) in pairs {
        assert!(
            (a + b * v - p).abs() <= 1.0,
            "tick {v} at {p} off the axis line"
        );
    }
    (a, b)
}

/// What an SVG chart says about its axes: pixel = a + b value, horizontally and vertically;
/// the pixel positions of the ticks; and the plot area (the extent of its grid lines).
pub struct Axes {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub x_ticks: Vec<f64>,
    pub y_ticks: Vec<f64>,
    pub area: [f64; 4],
}

impl Axes {
    /// The axes of the only chart of `svg`.
    pub fn of(svg: &str) -> Axes {
        Axes::within(
            svg,
            [
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::INFINITY,
            ],
        )
    }

    /// The axes of the chart whose tick labels and grid lie in `clip` (left, top, right,
    /// bottom px), for pictures of several charts.
    pub fn within(svg: &str, clip: [f64; 4]) -> Axes {
        let inside = |x: f64, y: f64| x >= clip[0] && x <= clip[2] && y >= clip[1] && y <= clip[3];
        // Tick labels are the numeric texts: the x axis's share one y below the plot, the y
        // axis's one x left of it.
        let numeric: Vec<(f64, f64, f64)> = texts(svg)
            .into_iter()
            .filter(|t| inside(t.0, t.1))
            .filter_map(|(x, y, t)| t.parse::<f64>().ok().map(|v| (x, y, v)))
            .collect();
        let common = |key: fn(&(f64, f64, f64)) -> f64| {
            let mut counts: Vec<(f64, usize)> = Vec::new();
            for t in &numeric {
                match counts.iter_mut().find(|c| c.0 == key(t)) {
                    Some(c) => c.1 += 1,
                    None => counts.push((key(t), 1)),
                }
            }
            counts.into_iter().max_by_key(|c| c.1).unwrap().0
        };
        let (row, col) = (common(|t| t.1), common(|t| t.0));
        let xs: Vec<(f64, f64)> = numeric
            .iter()
            .filter(|t| t.1 == row)
            .map(|t| (t.2, t.0))
            .collect();
        let ys: Vec<(f64, f64)> = numeric
            .iter()
            .filter(|t| t.0 == col)
            .map(|t| (t.2, t.1))
            .collect();
        let mut area = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for l in elements(svg, "line") {
            let [x1, y1, x2, y2] = ["x1", "y1", "x2", "y2"].map(|a| attr(l, a).unwrap());
            if !inside(x1, y1) || !inside(x2, y2) {
                continue;
            }
            area = [
                area[0].min(x1.min(x2)),
                area[1].min(y1.min(y2)),
                area[2].max(x1.max(x2)),
                area[3].max(y1.max(y2)),
            ];
        }
        Axes {
            x: fit(&xs),
            y: fit(&ys),
            x_ticks: xs.iter().map(|p| p.1).collect(),
            y_ticks: ys.iter().map(|p| p.1).collect(),
            area,
        }
    }

    /// The pixel of data point (u, v).
    pub fn pixel(&self, u: f64, v: f64) -> (f64, f64) {
        (self.x.0 + self.x.1 * u, self.y.0 + self.y.1 * v)
    }
}

/// The legend boxes of an SVG (the translucent white boxes): where each starts in the text,
/// and its left, top, right, bottom.
pub fn legend_boxes(svg: &str) -> Vec<(usize, [f64; 4])> {
    svg.match_indices("<rect ")
        .filter_map(|(at, _)| {
            let t = elements(&svg[at..], "rect")[0];
            t.contains("opacity=\"0.85\"").then(|| {
                let [x, y, w, h] = ["x", "y", "width", "height"].map(|a| attr(t, a).unwrap());
                (at, [x, y, x + w, y + h])
            })
        })
        .collect()
}

/// The data drawn in an SVG's text, as points: circle centres, filled cells' corners and
/// centres, every pixel along polylines and polygon outlines (not the 3D back panel).
pub fn data_points(svg: &str) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = elements(svg, "circle")
        .iter()
        .map(|c| (attr(c, "cx").unwrap(), attr(c, "cy").unwrap()))
        .collect();
    for r in elements(svg, "rect") {
        if r.contains("fill=\"#FFFFFF\"") || r.contains("fill=\"none\"") {
            continue;
        }
        let [x, y, w, h] = ["x", "y", "width", "height"].map(|a| attr(r, a).unwrap());
        out.extend([
            (x, y),
            (x + w, y),
            (x, y + h),
            (x + w, y + h),
            (x + w / 2.0, y + h / 2.0),
        ]);
    }
    for name in ["polyline", "polygon"] {
        for e in elements(svg, name) {
            if e.contains("fill=\"#E6E6E6\"") {
                continue;
            }
            for w in points(e).windows(2) {
                let steps = ((w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).ceil().max(1.0) as usize;
                out.extend((0..=steps).map(|k| {
                    let t = k as f64 / steps as f64;
                    (
                        w[0].0 + t * (w[1].0 - w[0].0),
                        w[0].1 + t * (w[1].1 - w[0].1),
                    )
                }));
            }
        }
    }
    out
}

/// The data points under a legend box of an SVG (expected: none): for each box, what was
/// drawn before it inside it (its own symbols come after it).
pub fn covered(svg: &str) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for (at, b) in legend_boxes(svg) {
        out.extend(
            data_points(&svg[..at])
                .into_iter()
                .filter(|&(x, y)| x > b[0] && x < b[2] && y > b[1] && y < b[3]),
        );
    }
    out
}

/// Whether the PNG has a pixel of `colour` within `r` px of `at`.
pub fn inked(img: &image::RgbImage, at: (f64, f64), colour: [u8; 3], r: i64) -> bool {
    let (x0, y0) = (at.0.round() as i64, at.1.round() as i64);
    (-r..=r).any(|dx| {
        (-r..=r).any(|dy| {
            let (x, y) = (x0 + dx, y0 + dy);
            x >= 0
                && y >= 0
                && (x as u32) < img.width()
                && (y as u32) < img.height()
                && img.get_pixel(x as u32, y as u32).0 == colour
        })
    })
}

/// Points of a picture (px) that must be inked in a colour.
pub type InkCheck<'a> = (&'a [(f64, f64)], [u8; 3]);

/// Asserts the PNG of `args` (rendered once) has each check's colour near every one of the
/// check's points.
pub fn png_has(args: &[&str], stdin: &str, checks: &[InkCheck], what: &str) {
    let img = png_of(args, stdin);
    for (at, colour) in checks {
        for p in *at {
            assert!(
                inked(&img, *p, *colour, 2),
                "{what}: PNG has no {colour:?} near {p:?}"
            );
        }
    }
}
