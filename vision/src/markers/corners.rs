//! Edge-fitted marker corners: each side of a marker's black square is located as a
//! sub-pixel edge all along its length, the edge points are undistorted (where the side is a
//! straight line), a line is fitted to each side, and the corners are the intersections of
//! adjacent lines. Far more accurate than corner-window refinement on small markers, whose
//! corners blur and shift outward under perspective.

use crate::camera::Camera;
use crate::image::Gray;
use crate::markers::code;
use crate::markers::edge_profile::{self, Free};
use nalgebra::{Point2, Vector2};

/// Settings of the edge fit.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeOptions {
    /// Fraction of each side left out at both ends (near the corners the edge bends); at
    /// least three edge widths are always left out.
    pub end_gap: f64,
    /// Half-length of the intensity profile across the edge on the first passes (steepest
    /// rise, then area), px.
    pub reach_px: f64,
    /// Half-width of the blurred-step fit, in edge widths (the sigma of the Gaussian blur
    /// that gives the edges' spread); the profile reaches one pixel further.
    pub fit_window: f64,
    /// Longest profile half-length as a fraction of the marker's side (it must stay within
    /// the black border inside and the white margin outside).
    pub max_reach_side: f64,
    /// Minimum grey-level contrast between the two sides of an edge sample.
    pub min_contrast: f64,
    /// Largest accepted corner displacement from the detector's corner, px.
    pub max_shift_px: f64,
    /// Most passes of edge fitting before giving up on convergence.
    pub max_passes: usize,
    /// The corners have converged when none moves more than this between passes, px.
    pub tolerance_px: f64,
}

impl Default for EdgeOptions {
    fn default() -> Self {
        EdgeOptions {
            end_gap: 0.12,
            reach_px: 2.5,
            fit_window: 2.5,
            max_reach_side: 0.1,
            min_contrast: 20.0,
            max_shift_px: 3.0,
            max_passes: 12,
            tolerance_px: 1e-3,
        }
    }
}

/// Edge-fitted corners of one marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refined {
    /// The corners in ideal (undistorted) pixels, OpenCV order.
    pub ideal: [Point2<f64>; 4],
    /// RMS distance of the edge points from their fitted lines (ideal px): the frame's noise
    /// seen by this marker.
    pub residual_px: f64,
    /// Edge points used, over the four sides.
    pub points: usize,
    /// Measured edge width (Gaussian sigma equivalent of the blur and pixel area), px.
    pub edge_width_px: f64,
    /// Passes made.
    pub passes: usize,
    /// Whether the corners stopped moving within the pass limit.
    pub converged: bool,
}

impl Refined {
    /// Standard deviation of a corner from the edge noise alone, px: two lines each fitted
    /// to a quarter of the points meet at it.
    pub fn corner_sigma_px(&self) -> f64 {
        self.residual_px * (8.0 / self.points.max(1) as f64).sqrt()
    }
}

/// Narrowest edge (px, as the area under the profiles measures it) fitted as a blurred
/// step. Sharper edges are located by their area alone: exact for any blur shape and pixel
/// phase while the neighbouring edges stay out of the profile, and closer than a Gaussian
/// model where the pixels' box and the interpolation shape the edge.
const FIT_MIN_WIDTH_PX: f64 = 1.0;
/// Profile step along the normal for the area, px.
const AREA_STEP: f64 = 0.25;
/// Profile step along the normal for the steepest rise and the step fits, px (the bilinear
/// interpolation between pixels adds nothing a finer step would see to the fit).
const STEP: f64 = 0.5;
/// Most profile samples (reach up to 8 px).
const MAX_PROFILE: usize = 65;
/// Half-length of the first pass's profiles, in cells of the marker (at most `reach_px`).
const RISE_REACH_CELLS: f64 = 1.2;
/// Most samples of a side's mean profile (40 px).
const MAX_SURVEY: usize = 161;
/// A side blurred more than this many times its marker's sharpest side is fitted with that
/// side's levels.
const HELD_BLUR_RATIO: f64 = 1.3;
/// How far past the card's outer edge a side's survey reaches, in blur sigmas.
const CARD_BEYOND_SIGMAS: f64 = 2.0;
/// ... and at least this far, px: the level beyond a sharp card edge needs a few samples.
const CARD_BEYOND_PX: f64 = 4.5;
/// Samples added at each end of an area profile, for recentring (see [`recentred`]).
const RECENTRE_SAMPLES: usize = 2;

/// A Gaussian edge fitted to the mean profile of an edge blurred by a box (a motion across
/// it) overshoots both levels, the box's shoulders being sharper than a Gaussian's: a marker
/// whose sides' fitted contrasts exceed its own plateaus' by more than this fraction on
/// average, and every one of them by more than [`BOX_OVERSHOOT_LEAST`], is blurred by a
/// motion. Under 6 px of diagonal motion 112 of 116 markers (12 views, both image
/// formations) are; under a Gaussian blur of 1.2 / 1.6 / 2.0 px 0 of 124, 5 of 120 and 6 of
/// 111, whose poses the marker's levels leave as close or closer.
const BOX_OVERSHOOT_MEAN: f64 = 0.05;
/// The least side's overshoot for [`BOX_OVERSHOOT_MEAN`].
const BOX_OVERSHOOT_LEAST: f64 = 0.01;
/// How the edges of a side are located on a pass.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Locate {
    /// By the steepest rise (the first pass, from the detector's corners).
    Rise,
    /// By the area under the profile (then, and for sharp edges throughout).
    Area,
    /// By a fit of a blurred step and its neighbours, as the side's survey found them.
    Step(Survey),
}

/// A side's blur and neighbouring edges, from its mean profile.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Survey {
    /// Edge width: the sigma of the Gaussian blur, px.
    sigma_px: f64,
    /// Width of the marker's black border (one cell) across the side, px.
    cell_px: f64,
    /// Distance of the card's outer edge, px (none near).
    outer_px: Option<f64>,
    /// The border's dark level and the contrast to the card, as the survey fitted them.
    dark: f64,
    contrast: f64,
    /// The levels each profile's fit holds, when it holds them: the marker's sharpest
    /// side's, for a side blurred far more (a motion across it, which leaves no plateau of
    /// black for its own levels); the marker's own plateaus', when a motion blurs every
    /// side alike.
    held: Option<(f64, f64)>,
}

/// Refines the corners of one marker (pixel corners from the detector, OpenCV order;
/// `cells` across it, bits + 2): the sides are fitted again around the current corners until
/// the corners stop moving. The first pass places the edges at their profiles' steepest
/// rise (the detector's corners may be a pixel off); the next by the area under the profiles,
/// which also measures the edge width; where it is wider than the pixels make it, each
/// side's mean profile is surveyed once for the blur and the card's outer edge, and later
/// passes fit each profile with a blurred step plus the inner edge of the border and the
/// card's edge, so that their blur does not pull it (a side blurred far more than the
/// marker's sharpest, which a motion across it leaves without a plateau of black, with that
/// side's levels held; where a motion blurs every side alike, with the levels of the
/// marker's own cells where the blur leaves plateaus of black and white). A side both of whose corners stood still
/// since its last fit (located the same way) is not fitted again. The passes fit lines to the edge points in the
/// image's pixels; the last pass's points are then undistorted and fitted again, and the
/// corners are those lines' intersections. `None` when the edges cannot be fitted (too little
/// contrast, too small, or a corner moved implausibly far).
pub fn refine(
    image: &Gray,
    camera: &Camera,
    corners: &[Point2<f64>; 4],
    cells: usize,
    opts: &EdgeOptions,
) -> Option<Refined> {
    let mut current = *corners;
    let shortest = (0..4)
        .map(|k| (corners[(k + 1) % 4] - corners[k]).norm())
        .fold(f64::INFINITY, f64::min);
    let longest_reach = opts.max_reach_side * shortest;
    let mut sides: [Side; 4] = Default::default();
    let mut scratch = LineScratch::default();
    // The corners each side was last fitted between, and how its edges were located.
    let mut fitted_at: [Option<([Point2<f64>; 2], Locate)>; 4] = [None; 4];
    let mut locate = [Locate::Rise; 4];
    let (mut passes, mut converged) = (0, false);
    for pass in 1..=opts.max_passes.max(1) {
        passes = pass;
        let mut refitted = false;
        for k in 0..4 {
            let ends = [current[k], current[(k + 1) % 4]];
            // The same profiles would give the same edge points again.
            let still = fitted_at[k].is_some_and(|([a, b], how)| {
                how == locate[k]
                    && (a - ends[0]).norm().max((b - ends[1]).norm()) < opts.tolerance_px
            });
            if still {
                continue;
            }
            let reach = match locate[k] {
                // Up to past the detector's error, short of the bits beyond the border.
                Locate::Rise => opts
                    .reach_px
                    .min(RISE_REACH_CELLS * shortest / cells as f64),
                Locate::Area => opts.reach_px.min(longest_reach),
                Locate::Step(s) => (opts.fit_window * s.sigma_px + 1.0).min(longest_reach),
            }
            .max(1.0);
            fit_side(
                image,
                ends,
                reach,
                locate[k],
                opts,
                &mut sides[k],
                &mut scratch,
            )?;
            sides[k].line = robust_line(&sides[k].points, &mut scratch)?.0;
            fitted_at[k] = Some((ends, locate[k]));
            refitted = true;
        }
        let mut moved = 0.0f64;
        for k in 0..4 {
            // Corner k lies between side k-1 (from corner k-1 to k) and side k.
            let next = sides[(k + 3) % 4].line.intersect(&sides[k].line)?;
            let shift = (next - corners[k]).norm();
            if shift.is_nan() || shift > opts.max_shift_px {
                return None;
            }
            moved = moved.max((next - current[k]).norm());
            current[k] = next;
        }
        if locate[0] == Locate::Rise {
            locate = [Locate::Area; 4];
            continue;
        }
        let width = median4(sides.each_ref().map(|s| s.width_px));
        if locate[0] == Locate::Area && width >= FIT_MIN_WIDTH_PX {
            locate = surveys(image, &current, cells, width, opts)?.map(Locate::Step);
            continue;
        }
        if pass > 1 && (moved < opts.tolerance_px || !refitted) {
            converged = true;
            break;
        }
    }
    // The last pass's edge points, undistorted, give the straight sides.
    let mut lines = [Line::default(); 4];
    let (mut points, mut sum_sq) = (0, 0.0);
    for (line, side) in lines.iter_mut().zip(&mut sides) {
        for p in side.points.iter_mut() {
            p.0 = camera.ideal(p.0);
        }
        let (l, n, sq) = robust_line(&side.points, &mut scratch)?;
        *line = l;
        points += n;
        sum_sq += sq;
    }
    let mut ideal = [Point2::origin(); 4];
    for k in 0..4 {
        ideal[k] = lines[(k + 3) % 4].intersect(&lines[k])?;
    }
    Some(Refined {
        ideal,
        residual_px: (sum_sq / points.max(1) as f64).sqrt(),
        points,
        edge_width_px: median4(sides.each_ref().map(|s| s.width_px)),
        passes,
        converged,
    })
}

/// The middle of four values (the mean of the two middle ones).
fn median4(mut v: [f64; 4]) -> f64 {
    v.sort_by(f64::total_cmp);
    0.5 * (v[1] + v[2])
}

/// The width of the marker's black border across side `k` (one cell), px: the distance of
/// the opposite side's middle from side k, over the cells across.
fn border_width(corners: &[Point2<f64>; 4], k: usize, cells: usize) -> Option<f64> {
    let (_, outward, _) = frame(corners[k], corners[(k + 1) % 4])?;
    let opposite = nalgebra::center(&corners[(k + 2) % 4], &corners[(k + 3) % 4]);
    let cell = outward.dot(&(corners[k] - opposite)) / cells.max(1) as f64;
    (cell > 0.0).then_some(cell)
}

/// One side's edge points of the latest pass (pixels, weighted by their contrast), its line
/// through them and the median edge width.
#[derive(Debug, Clone, Default)]
struct Side {
    points: Vec<(Point2<f64>, f64)>,
    line: Line,
    width_px: f64,
    /// Profiles along the side.
    samples: usize,
    /// Each profile's step fit on the latest pass (the next one starts from it).
    fits: Vec<Option<edge_profile::Step>>,
}

/// Buffers of the side fits, reused from side to side and pass to pass.
#[derive(Default)]
struct LineScratch {
    kept: Vec<(Point2<f64>, f64)>,
    values: Vec<f64>,
}

/// The line through `points` after one pass of outlier rejection (points beyond 3 robust
/// sigmas, at least 0.1 px, dropped), the points kept and their squared residual sum.
fn robust_line(
    points: &[(Point2<f64>, f64)],
    scratch: &mut LineScratch,
) -> Option<(Line, usize, f64)> {
    let LineScratch { kept, values } = scratch;
    let mut line = fit_line(points)?;
    let off = |l: &Line, p: &Point2<f64>| (l.n.dot(&p.coords) - l.d).abs();
    values.clear();
    values.extend(points.iter().map(|(p, _)| off(&line, p)));
    let limit = (3.0 * 1.4826 * median(values)?).max(0.1);
    kept.clear();
    kept.extend(points.iter().filter(|(p, _)| off(&line, p) <= limit));
    if kept.len() < 4 {
        return None;
    }
    if kept.len() < points.len() {
        line = fit_line(kept)?;
    }
    let sum_sq = kept.iter().map(|(p, _)| off(&line, p).powi(2)).sum();
    Some((line, kept.len(), sum_sq))
}

/// The median (upper middle) of values, reordering them.
fn median(values: &mut [f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mid = values.len() / 2;
    Some(*values.select_nth_unstable_by(mid, f64::total_cmp).1)
}

/// A line n . p = d with unit normal n.
#[derive(Debug, Clone, Copy, Default)]
struct Line {
    n: Vector2<f64>,
    d: f64,
}

impl Line {
    fn intersect(&self, other: &Line) -> Option<Point2<f64>> {
        let det = self.n.x * other.n.y - self.n.y * other.n.x;
        if det.abs() < 1e-6 {
            return None;
        }
        Some(Point2::new(
            (self.d * other.n.y - other.d * self.n.y) / det,
            (self.n.x * other.d - other.n.x * self.d) / det,
        ))
    }
}

/// The unit direction from a to b and the outward normal (the marker's inside lies to the
/// right of a->b in image coordinates, OpenCV's clockwise order), and the side's length.
fn frame(a: Point2<f64>, b: Point2<f64>) -> Option<(Vector2<f64>, Vector2<f64>, f64)> {
    let len = (b - a).norm();
    if len.is_nan() || len < 8.0 {
        return None;
    }
    let dir = (b - a) / len;
    Some((dir, Vector2::new(dir.y, -dir.x), len))
}

/// The four sides' surveys. A side whose survey fails, or finds a blur or a card edge no
/// marker can have (the profile took clutter for an edge), is surveyed again with the blur
/// known: its opposite side's (a motion blurs opposite sides alike), else the middle of the
/// other sides'.
fn surveys(
    image: &Gray,
    corners: &[Point2<f64>; 4],
    cells: usize,
    width: f64,
    opts: &EdgeOptions,
) -> Option<[Survey; 4]> {
    let ends = |k: usize| [corners[k], corners[(k + 1) % 4]];
    let mut cell = [0.0; 4];
    for (k, c) in cell.iter_mut().enumerate() {
        *c = border_width(corners, k, cells)?;
    }
    let found: [Option<Survey>; 4] =
        std::array::from_fn(|k| survey(image, ends(k), width, cell[k], None, opts));
    let mut blurs: Vec<f64> = found.iter().flatten().map(|s| s.sigma_px).collect();
    let middle = median(&mut blurs);
    let mut out = found;
    for k in 0..4 {
        if found[k].is_none() {
            let known = found[(k + 2) % 4].map(|s| s.sigma_px).or(middle)?;
            out[k] = survey(image, ends(k), width, cell[k], Some(known), opts);
        }
    }
    let [a, b, c, d] = out;
    let mut all = [a?, b?, c?, d?];
    let sharpest = *all
        .iter()
        .min_by(|x, y| x.sigma_px.total_cmp(&y.sigma_px))?;
    for s in &mut all {
        if s.sigma_px > HELD_BLUR_RATIO * sharpest.sigma_px {
            s.held = Some((sharpest.dark, sharpest.contrast));
        }
    }
    // No side sharper to take the levels from: the marker's own, where the sides' fits
    // overshoot them as a Gaussian edge fitted to a motion's box does.
    if all.iter().all(|s| s.held.is_none()) {
        let reach = |k: usize| PLATEAU_REACH_SIGMAS * all[k].sigma_px.max(all[k + 2].sigma_px);
        if let Some((dark, contrast)) = plateau_levels(image, corners, cells, [reach(0), reach(1)])
        {
            let excess = all.map(|s| s.contrast / contrast - 1.0);
            let mean = excess.iter().sum::<f64>() / 4.0;
            let least = excess.iter().copied().fold(f64::INFINITY, f64::min);
            if mean > BOX_OVERSHOOT_MEAN && least > BOX_OVERSHOOT_LEAST {
                for s in &mut all {
                    s.held = Some((dark, contrast));
                }
            }
        }
    }
    Some(all)
}

/// Points read in every cell each way for the marker's own levels.
const PLATEAU_SAMPLES: usize = 8;
/// How far the blur reaches from a point, in its sides' blur sigmas.
const PLATEAU_REACH_SIGMAS: f64 = 2.0;
/// Fewest points of each colour for the marker's own levels.
const PLATEAU_POINTS: usize = 8;

/// The marker's own dark level and contrast, where its blur leaves them: the mean grey level
/// of its points (8 x 8 in every cell) whose every cell within the blur's reach (`reach` px
/// across sides 0 and 2, and across sides 1 and 3) is of one colour, black or white, the
/// cells' colours as the image shows them at their middles (the border black). `None`
/// without enough points of both colours.
fn plateau_levels(
    image: &Gray,
    corners: &[Point2<f64>; 4],
    cells: usize,
    reach: [f64; 2],
) -> Option<(f64, f64)> {
    let to_image = code::SquareToQuad::new(corners)?;
    let n = cells as f64;
    let at = |u: f64, v: f64| {
        let p = to_image.map(u / n, v / n);
        image.sample(p.x, p.y)
    };
    // the cells' colours: the border black, the others by their middles' level against the
    // level halfway between the border's and the brightest cell's
    let middle: Vec<f64> = (0..cells * cells)
        .map(|k| at((k % cells) as f64 + 0.5, (k / cells) as f64 + 0.5))
        .collect();
    let border = |row: usize, col: usize| code::on_border(row, col, cells);
    let (sum, count) = middle
        .iter()
        .enumerate()
        .filter(|(k, _)| border(k / cells, k % cells))
        .fold((0.0, 0usize), |(sum, count), (_, v)| (sum + v, count + 1));
    let threshold = 0.5 * (sum / count as f64 + middle.iter().copied().fold(f64::MIN, f64::max));
    let white = |row: usize, col: usize| !border(row, col) && middle[row * cells + col] > threshold;
    // the reach in cells along the marker's rows (across sides 1 and 3) and columns
    let cell_px = |a: usize, b: usize| {
        0.5 * ((corners[(a + 1) % 4] - corners[a]).norm()
            + (corners[(b + 1) % 4] - corners[b]).norm())
            / n
    };
    let (reach_u, reach_v) = (reach[1] / cell_px(0, 2), reach[0] / cell_px(1, 3));
    let mut levels = [(0.0, 0usize); 2];
    for i in 0..cells * PLATEAU_SAMPLES {
        for j in 0..cells * PLATEAU_SAMPLES {
            let u = (j as f64 + 0.5) / PLATEAU_SAMPLES as f64;
            let v = (i as f64 + 0.5) / PLATEAU_SAMPLES as f64;
            let (c0, c1) = ((u - reach_u).floor(), (u + reach_u).floor());
            let (r0, r1) = ((v - reach_v).floor(), (v + reach_v).floor());
            if c0 < 0.0 || r0 < 0.0 || c1 >= n || r1 >= n {
                continue;
            }
            let colour = white(r0 as usize, c0 as usize);
            let one = (r0 as usize..=r1 as usize)
                .all(|r| (c0 as usize..=c1 as usize).all(|c| white(r, c) == colour));
            if one {
                let l = &mut levels[usize::from(colour)];
                l.0 += at(u, v);
                l.1 += 1;
            }
        }
    }
    let [(dark, blacks), (bright, whites)] = levels;
    (blacks >= PLATEAU_POINTS && whites >= PLATEAU_POINTS).then(|| {
        let dark = dark / blacks as f64;
        (dark, bright / whites as f64 - dark)
    })
}

/// Surveys the side between `ends`: its mean profile across the edge, from just past the
/// border's inner edge (`cell` px in) to two cells and a half out, fitted with the blur
/// (free, or `known`, px) and the card's outer edge where the profile falls again, the
/// profile cut just past that edge. `width`: the area's first measure of the edge width,
/// px. `None` when the fit fails or finds what no marker has: a blur over half a cell, or a
/// card edge within the blur or a quarter cell of the marker.
fn survey(
    image: &Gray,
    [a, b]: [Point2<f64>; 2],
    width: f64,
    cell: f64,
    known: Option<f64>,
    opts: &EdgeOptions,
) -> Option<Survey> {
    let (_, outward, len) = frame(a, b)?;
    let width = known.unwrap_or(width);
    let inside = cell + 1.5 * width;
    let n = (((inside + 2.5 * cell) / STEP) as usize + 1).min(MAX_SURVEY);
    let mut mean = [0.0f64; MAX_SURVEY];
    let gap = ((opts.end_gap * len).max(3.0 * width + 0.5)).min(0.3 * len) / len;
    let samples = ((len * (1.0 - 2.0 * gap)) / 2.0).max(4.0) as usize;
    let mut profile = [0.0f64; MAX_SURVEY];
    for i in 0..samples {
        let t = gap + (1.0 - 2.0 * gap) * (i as f64 + 0.5) / samples as f64;
        let c = a + (b - a) * t;
        image.sample_line(c - outward * inside, outward * STEP, &mut profile[..n]);
        for (m, v) in mean[..n].iter_mut().zip(&profile[..n]) {
            *m += v;
        }
    }
    let mean = &mut mean[..n];
    mean.iter_mut().for_each(|v| *v /= samples as f64);
    let (edge, sigma) = (inside / STEP, width / STEP);
    let at = |s: f64| mean[((edge + s / STEP).round() as usize).min(n - 1)];
    let dark = at(-0.5 * cell);
    let outer = edge_profile::outer_edge(mean, edge, sigma, opts.min_contrast);
    let mut fit = edge_profile::Step {
        dark,
        contrast: at(0.5 * cell.min(3.0 * width)) - dark,
        position: edge,
        sigma,
        inner: Some(cell / STEP),
        inner_level: 0.0,
        outer: outer.map(|o| o.0),
        outer_level: outer.map_or(0.0, |o| -o.1),
    };
    // The profile up to just past the card's edge: what lies beyond it (a textured wall,
    // clutter) is no step of the model and would be taken for one.
    for _ in 0..2 {
        let end = match fit.outer {
            Some(o) => {
                let beyond = (CARD_BEYOND_SIGMAS * fit.sigma).max(CARD_BEYOND_PX / STEP);
                ((fit.position + o + beyond).ceil() as usize + 1).min(n)
            }
            None => n,
        };
        let free = Free {
            sigma: known.is_none(),
            outer: true,
            levels: true,
        };
        fit = edge_profile::fit_step(&mean[..end], fit, free)?;
    }
    let sigma_px = fit.sigma * STEP;
    let outer_px = fit.outer.map(|o| o * STEP);
    let plausible = sigma_px <= 0.5 * cell
        && outer_px.is_none_or(|o| o >= sigma_px.max(0.25 * cell) && o <= 2.5 * cell);
    plausible.then_some(Survey {
        sigma_px,
        cell_px: cell,
        outer_px,
        dark: fit.dark,
        contrast: fit.contrast,
        held: None,
    })
}

/// Locates the edge of the side between `ends` (pixels, from a to b) with profiles of
/// half-length `reach` px: its edge points (pixels) and median edge width into `side`.
fn fit_side(
    image: &Gray,
    [a, b]: [Point2<f64>; 2],
    reach: f64,
    locate: Locate,
    opts: &EdgeOptions,
    side: &mut Side,
    scratch: &mut LineScratch,
) -> Option<()> {
    let (_, outward, len) = frame(a, b)?;
    let width = match locate {
        Locate::Rise | Locate::Area => 0.0,
        Locate::Step(s) => s.sigma_px,
    };
    let gap_px = (opts.end_gap * len).max(3.0 * width + 0.5).min(0.3 * len);
    let gap = gap_px / len;
    // As many samples as pixels along the side, counted once per way of locating them (a
    // count that changed with the corners could keep them from settling).
    if side.samples == 0 || locate == Locate::Area {
        side.samples = ((len * (1.0 - 2.0 * gap)) as usize).max(4);
    }
    let samples = side.samples;
    let step = match locate {
        // the steepest rise only seeds the area passes, which take in half a pixel of error
        Locate::Rise | Locate::Step(_) => STEP,
        Locate::Area => AREA_STEP,
    };
    let n_profile = ((2.0 * reach / step) as usize + 1).min(MAX_PROFILE);
    let half = (n_profile / 2) as f64 * step;
    // area profiles reach further by the shifts of their recentred windows
    let extra = if locate == Locate::Area {
        RECENTRE_SAMPLES
    } else {
        0
    };
    let mut sampled = [0.0f64; MAX_PROFILE + 2 * RECENTRE_SAMPLES];
    side.points.clear();
    if matches!(locate, Locate::Step(_)) && side.fits.len() != samples {
        side.fits.clear();
        side.fits.resize(samples, None);
    }
    let widths = &mut scratch.values;
    widths.clear();
    for i in 0..samples {
        let t = gap + (1.0 - 2.0 * gap) * (i as f64 + 0.5) / samples as f64;
        let c = a + (b - a) * t;
        let sampled = &mut sampled[..n_profile + 2 * extra];
        image.sample_line(
            c - outward * (half + extra as f64 * step),
            outward * step,
            sampled,
        );
        let profile = &sampled[extra..extra + n_profile];
        let found = match locate {
            Locate::Rise => edge_profile::steepest_rise(profile, opts.min_contrast),
            _ => edge_profile::area_edge(profile, opts.min_contrast),
        };
        let Some(e) = found else {
            continue;
        };
        let position = match locate {
            Locate::Rise => e.position,
            Locate::Area => {
                widths.push(e.width * step);
                recentred(sampled, n_profile, &e, opts.min_contrast)
            }
            Locate::Step(s) => {
                // The samples within the window of the profile's middle, where the edge
                // is once the corners settle: the same samples from pass to pass.
                let reach = (opts.fit_window * s.sigma_px / STEP).round() as usize;
                let lo = (n_profile / 2).saturating_sub(reach);
                let hi = (n_profile / 2 + reach).min(n_profile - 1);
                // From this profile's fit on the previous pass, else from its area.
                let start = side.fits[i].unwrap_or_else(|| {
                    let mut start = edge_profile::Step::from_edge(&e, s.sigma_px / STEP);
                    let near = (opts.fit_window + 3.0) * s.sigma_px;
                    start.inner = (s.cell_px < near).then_some(s.cell_px / STEP);
                    start.outer = s.outer_px.filter(|&o| o < near).map(|o| o / STEP);
                    start.position -= lo as f64;
                    if let Some((dark, contrast)) = s.held {
                        start.dark = dark;
                        start.contrast = contrast;
                    }
                    start
                });
                let free = Free {
                    sigma: false,
                    outer: false,
                    levels: s.held.is_none(),
                };
                side.fits[i] = edge_profile::fit_step(&profile[lo..=hi], start, free);
                match side.fits[i] {
                    Some(f) => f.position + lo as f64,
                    None => continue,
                }
            }
        };
        side.points
            .push((c + outward * (position * step - half), e.contrast));
    }
    if side.points.len() < samples / 2 || side.points.len() < 4 {
        return None;
    }
    side.width_px = match locate {
        Locate::Rise => f64::NAN,
        Locate::Area => median(widths)?,
        Locate::Step(s) => s.sigma_px,
    };
    Some(())
}

/// The area position of a profile of `n` samples centred on the edge `e` that the middle
/// window of `sampled` (the profile, with as many samples more on each side) found: between
/// the positions of the two windows whole samples apart on either side of it, interpolated;
/// in samples from the middle window's start. A window off the edge's centre misplaces it by
/// about a seventh of the offset (the blur reaches one end's level more than the other's);
/// centred, each pass leaves a fiftieth, and the corners settle in fewer passes (4.1
/// instead of 5.9 on the 18-marker bench walk).
fn recentred(sampled: &[f64], n: usize, e: &edge_profile::Edge, min_contrast: f64) -> f64 {
    let extra = (sampled.len() - n) / 2;
    if extra == 0 {
        return e.position;
    }
    let reach = extra as f64;
    let shift = (e.position - (n - 1) as f64 / 2.0).clamp(-reach, reach);
    let k = shift.floor().min(reach - 1.0);
    let t = shift - k;
    let at = |k: f64| {
        let from = (reach + k) as usize;
        edge_profile::area_position(&sampled[from..from + n], min_contrast).map(|p| p + k)
    };
    match (at(k), at(k + 1.0)) {
        (Some(a), Some(b)) => (1.0 - t) * a + t * b,
        _ => e.position,
    }
}

/// Weighted total-least-squares line through points.
fn fit_line(points: &[(Point2<f64>, f64)]) -> Option<Line> {
    let wsum: f64 = points.iter().map(|(_, w)| w).sum();
    if wsum <= 0.0 {
        return None;
    }
    let c = points
        .iter()
        .fold(Vector2::zeros(), |s, (p, w)| s + p.coords * *w)
        / wsum;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (p, w) in points {
        let d = p.coords - c;
        sxx += w * d.x * d.x;
        sxy += w * d.x * d.y;
        syy += w * d.y * d.y;
    }
    // Normal = eigenvector of the smallest eigenvalue of [[sxx sxy][sxy syy]].
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let n = Vector2::new(-theta.sin(), theta.cos());
    Some(Line { n, d: n.dot(&c) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_blurred_step_to_a_fraction_of_a_pixel() {
        // A vertical edge at x = 10.3: dark on the left, bright on the right, area-sampled.
        let (w, h) = (24, 24);
        let edge = 10.3;
        let mut img = Gray::filled(w, h, 0);
        for y in 0..h {
            for x in 0..w {
                let cover = (x as f64 + 0.5 - edge).clamp(0.0, 1.0);
                img.data[y * w + x] = (20.0 + 200.0 * cover).round() as u8;
            }
        }
        // Side from bottom to top (inside = right of a->b in image coordinates is -x here,
        // so walk top to bottom for dark-left: outward = (dir.y, -dir.x) = (+1, 0)).
        let mut side = Side::default();
        let mut scratch = LineScratch::default();
        fit_side(
            &img,
            [Point2::new(edge, 2.0), Point2::new(edge, 22.0)],
            2.5,
            Locate::Area,
            &EdgeOptions::default(),
            &mut side,
            &mut scratch,
        )
        .unwrap();
        let line = robust_line(&side.points, &mut scratch).unwrap().0;
        let x_at = line.d / line.n.x;
        assert!((x_at - edge).abs() < 0.02, "edge at {x_at}");
    }
}
