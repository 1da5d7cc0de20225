//! Reading a marker's code back at known corners: whether the cells of the quadrilateral
//! they span show one given marker of a dictionary. Tracking uses it to accept corners fitted
//! where a marker was predicted without running the detector there.

use crate::camera::Camera;
use crate::image::Gray;
use crate::markers::dictionary::Dictionary;
use nalgebra::{Point2, Vector2};

/// Where in a cell its grey level is read, as fractions of the cell from its middle (each
/// way): four points around the middle, clear of the blur of the cell's edges.
const READ_AT: f64 = 0.2;

/// Whether the image shows marker `id` of `dict` with these corners (ideal px, OpenCV
/// order, fitted to its black square): every cell, the black border included, is read at
/// four points around its middle (through the camera's distortion), and the marker is shown
/// when the cells that should be white and those that should be black differ by at least
/// `min_contrast` grey levels on average and every cell lies on its own side of the level
/// halfway between them. A different marker differs in several cells (a dictionary's codes
/// differ in many bits in every rotation), and so do corners off by a cell.
pub fn shows_marker(
    image: &Gray,
    camera: &Camera,
    ideal: &[Point2<f64>; 4],
    dict: &Dictionary,
    id: u32,
    min_contrast: f64,
) -> bool {
    if dict.check_id(id).is_err() {
        return false;
    }
    cell_levels(image, camera, ideal, dict.bits() + 2)
        .is_some_and(|levels| shows(&levels, dict, id, min_contrast))
}

/// Whether the cell at `row`, `col` of an `n` x `n` marker lies on its black border.
pub fn on_border(row: usize, col: usize, n: usize) -> bool {
    row == 0 || col == 0 || row + 1 == n || col + 1 == n
}

/// The one marker of `dict` that the quadrilateral `ideal` (ideal px, any corner first, in
/// the order of a marker's corners) shows in one of its four rotations, by
/// [`shows_marker`]'s test, with its corners in OpenCV order; `None` when none or several do.
pub fn identify(
    image: &Gray,
    camera: &Camera,
    ideal: &[Point2<f64>; 4],
    dict: &Dictionary,
    min_contrast: f64,
) -> Option<(u32, [Point2<f64>; 4])> {
    let n = dict.bits() + 2;
    let mut hit = None;
    for turn in 0..4 {
        let corners = [0, 1, 2, 3].map(|k| ideal[(k + turn) % 4]);
        let levels = cell_levels(image, camera, &corners, n)?;
        // every cell of a marker's border is darker than its white cells: a quadrilateral
        // whose border has a cell as bright as any inside shows none (a chessboard square)
        let border = |k: usize| on_border(k / n, k % n, n);
        let (dark, bright) = (0..n * n).fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |acc, k| {
            if border(k) {
                (acc.0.max(levels[k]), acc.1)
            } else {
                (acc.0, acc.1.max(levels[k]))
            }
        });
        if dark >= bright {
            continue;
        }
        for id in 0..dict.len() as u32 {
            if shows(&levels, dict, id, min_contrast) {
                if hit.is_some() {
                    return None;
                }
                hit = Some((id, corners));
            }
        }
    }
    hit
}

/// The fewest pixels a cell must span for [`looks_like_marker`] to read it: below that its
/// four read points blur into their neighbours.
const LOOK_MIN_CELL_PX: f64 = 2.0;

/// Whether the quadrilateral `ideal` (ideal px, in the order of a marker's corners) looks
/// like an `n` x `n` marker, whatever its code: its cells (read as [`shows_marker`] reads
/// them) split into two clear classes, white and black, at least `min_contrast` grey levels
/// apart (every cell at least a quarter of that from the level halfway between), every cell
/// of the border black, and the inside holding cells of both classes; and its cells span
/// [`LOOK_MIN_CELL_PX`] or more. A chessboard square is uniform inside (or its border is
/// white), and a card's outline has a white border: neither looks like a marker.
pub fn looks_like_marker(
    image: &Gray,
    camera: &Camera,
    ideal: &[Point2<f64>; 4],
    n: usize,
    min_contrast: f64,
) -> bool {
    let side = (0..4)
        .map(|k| (ideal[(k + 1) % 4] - ideal[k]).norm())
        .sum::<f64>()
        / 4.0;
    if n < 3 || side < LOOK_MIN_CELL_PX * n as f64 {
        return false;
    }
    let Some(levels) = cell_levels(image, camera, ideal, n) else {
        return false;
    };
    let border = |k: usize| on_border(k / n, k % n, n);
    let mean = |f: &dyn Fn(usize, f64) -> bool| -> Option<f64> {
        let (sum, count) = levels
            .iter()
            .enumerate()
            .filter(|&(k, &v)| f(k, v))
            .fold((0.0, 0usize), |(s, c), (_, &v)| (s + v, c + 1));
        (count > 0).then(|| sum / count as f64)
    };
    let Some(mut black) = mean(&|k, _| border(k)) else {
        return false;
    };
    let brightest = levels.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut white = brightest;
    // two classes: the level halfway between them, moved until they hold still (k-means)
    for _ in 0..8 {
        let middle = 0.5 * (white + black);
        let (Some(w), Some(b)) = (mean(&|_, v| v > middle), mean(&|_, v| v <= middle)) else {
            return false;
        };
        if (w, b) == (white, black) {
            break;
        }
        (white, black) = (w, b);
    }
    let contrast = white - black;
    if contrast < min_contrast {
        return false;
    }
    let middle = 0.5 * (white + black);
    let clear = levels
        .iter()
        .all(|&v| (v - middle).abs() >= 0.25 * contrast);
    let border_black = (0..n * n)
        .filter(|&k| border(k))
        .all(|k| levels[k] < middle);
    let inside_white = (0..n * n).any(|k| !border(k) && levels[k] > middle);
    let inside_black = (0..n * n).any(|k| !border(k) && levels[k] < middle);
    clear && border_black && inside_white && inside_black
}

/// The grey level of every cell of an `n` x `n` marker with these corners (ideal px, OpenCV
/// order): the mean of four points around its middle (through the camera's distortion), row
/// by row; `None` unless the corners span a strictly convex quadrilateral.
fn cell_levels(
    image: &Gray,
    camera: &Camera,
    ideal: &[Point2<f64>; 4],
    n: usize,
) -> Option<Vec<f64>> {
    let to_image = SquareToQuad::new(ideal)?;
    let cell = 1.0 / n as f64;
    let read = |row: usize, col: usize| -> f64 {
        let (u0, v0) = ((col as f64 + 0.5) * cell, (row as f64 + 0.5) * cell);
        let d = READ_AT * cell;
        let mut sum = 0.0;
        for (du, dv) in [(-d, -d), (d, -d), (-d, d), (d, d)] {
            let q = camera.from_ideal(to_image.map(u0 + du, v0 + dv));
            sum += image.sample(q.x, q.y);
        }
        sum / 4.0
    };
    Some((0..n * n).map(|k| read(k / n, k % n)).collect::<Vec<f64>>())
}

/// Whether cell levels (row by row) show marker `id`: the cells that should be white and
/// those that should be black differ by at least `min_contrast` on average, and every cell
/// lies on its own side of the level halfway between them.
fn shows(levels: &[f64], dict: &Dictionary, id: u32, min_contrast: f64) -> bool {
    let n = dict.bits() + 2;
    let (mut white, mut black) = ((0.0, 0usize), (0.0, 0usize));
    for (k, &v) in levels.iter().enumerate() {
        let class = if dict.white(id, k / n, k % n) {
            &mut white
        } else {
            &mut black
        };
        class.0 += v;
        class.1 += 1;
    }
    if white.1 == 0 || black.1 == 0 {
        return false;
    }
    let (white, black) = (white.0 / white.1 as f64, black.0 / black.1 as f64);
    if white - black < min_contrast {
        return false;
    }
    let middle = 0.5 * (white + black);
    levels
        .iter()
        .enumerate()
        .all(|(k, &v)| (v > middle) == dict.white(id, k / n, k % n))
}

/// The projective map of the unit square onto a quadrilateral: (0, 0), (1, 0), (1, 1),
/// (0, 1) to its corners in order.
pub(crate) struct SquareToQuad {
    /// x = (a u + b v + c) / w, y = (d u + e v + f) / w, w = g u + h v + 1.
    m: [f64; 8],
}

impl SquareToQuad {
    /// The map onto `q`; `None` unless `q` is strictly convex (as any view of a square is).
    pub(crate) fn new(q: &[Point2<f64>; 4]) -> Option<SquareToQuad> {
        let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
        let scale = (q[2] - q[0])
            .norm_squared()
            .max((q[3] - q[1]).norm_squared());
        let turns =
            [0, 1, 2, 3].map(|k| cross(q[(k + 1) % 4] - q[k], q[(k + 2) % 4] - q[(k + 1) % 4]));
        let convex =
            turns.iter().all(|&t| t > 1e-9 * scale) || turns.iter().all(|&t| t < -1e-9 * scale);
        if !convex {
            return None;
        }
        let (d1, d2) = (q[1] - q[2], q[3] - q[2]);
        let d3 = q[0] - q[1] + (q[2] - q[3]);
        let det = cross(d1, d2);
        let g = (d3.x * d2.y - d2.x * d3.y) / det;
        let h = (d1.x * d3.y - d3.x * d1.y) / det;
        Some(SquareToQuad {
            m: [
                q[1].x - q[0].x + g * q[1].x,
                q[3].x - q[0].x + h * q[3].x,
                q[0].x,
                q[1].y - q[0].y + g * q[1].y,
                q[3].y - q[0].y + h * q[3].y,
                q[0].y,
                g,
                h,
            ],
        })
    }

    /// The image of (u, v).
    pub(crate) fn map(&self, u: f64, v: f64) -> Point2<f64> {
        let [a, b, c, d, e, f, g, h] = self.m;
        let w = g * u + h * v + 1.0;
        Point2::new((a * u + b * v + c) / w, (d * u + e * v + f) / w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::marker_map::{MapMarker, MarkerMap};
    use crate::render;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};
    use rand::SeedableRng;

    #[test]
    fn square_to_quad_maps_the_corners_and_keeps_lines_straight() {
        let q = [
            Point2::new(10.0, 12.0),
            Point2::new(61.0, 8.0),
            Point2::new(66.0, 55.0),
            Point2::new(7.0, 49.0),
        ];
        let h = SquareToQuad::new(&q).unwrap();
        for (p, (u, v)) in q
            .iter()
            .zip([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
        {
            assert!((h.map(u, v) - p).norm() < 1e-9);
        }
        // the square's diagonals meet at the quadrilateral's diagonals' intersection
        let centre = h.map(0.5, 0.5);
        let cross = |a: Point2<f64>, b: Point2<f64>, p: Point2<f64>| {
            let (d, e) = (b - a, p - a);
            d.x * e.y - d.y * e.x
        };
        assert!(cross(q[0], q[2], centre).abs() < 1e-9);
        assert!(cross(q[1], q[3], centre).abs() < 1e-9);
        // three corners on a line, or a corner inside the others' triangle: no marker's
        let line = [q[0], q[1], Point2::new(112.0, 4.0), q[3]];
        let dent = [q[0], q[1], Point2::new(30.0, 30.0), q[3]];
        assert!(SquareToQuad::new(&line).is_none());
        assert!(SquareToQuad::new(&dent).is_none());
    }

    /// A rendered marker about 4.5 m away and turned, its corners' exact ideal pixels, the
    /// camera.
    fn scene(id: u32, blur_px: f64) -> (Gray, [Point2<f64>; 4], crate::camera::Camera) {
        let camera = render::paper_camera();
        let dict = Dictionary::load(crate::markers::dictionary::DEFAULT).unwrap();
        let size = 0.0992;
        let pose = Isometry3::from_parts(
            Translation3::new(0.1, -0.05, 4.5),
            UnitQuaternion::from_euler_angles(std::f64::consts::PI + 0.3, 0.2, 0.4),
        );
        let mut map = MarkerMap::new(crate::markers::dictionary::DEFAULT, size);
        map.markers.push(MapMarker::at_pose(id, size, &pose));
        let scene = render::Scene::from_map(&map, dict, 1.0).unwrap();
        let opts = render::RenderOptions {
            blur_px,
            ..Default::default()
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let rays = render::RayGrid::new(&camera).unwrap();
        let image = render::render(
            &camera,
            &rays,
            &scene,
            &Isometry3::identity(),
            &opts,
            &mut rng,
        )
        .unwrap();
        let pinhole = crate::camera::pnp::Pinhole::of(&camera);
        let ideal = map.markers[0].corners().map(|p| pinhole.project(&p));
        (image, ideal, camera)
    }

    #[test]
    fn reads_the_marker_at_its_corners_and_nothing_else() {
        let dict = Dictionary::load(crate::markers::dictionary::DEFAULT).unwrap();
        for blur in [0.0, 1.2, 2.0] {
            let (image, ideal, camera) = scene(3, blur);
            assert!(
                shows_marker(&image, &camera, &ideal, &dict, 3, 20.0),
                "blur {blur}"
            );
            // another id, the same corners turned a quarter, or corners a cell off: no
            for other in [4, 17, 250] {
                assert!(!shows_marker(&image, &camera, &ideal, &dict, other, 20.0));
            }
            let turned = [ideal[1], ideal[2], ideal[3], ideal[0]];
            assert!(!shows_marker(&image, &camera, &turned, &dict, 3, 20.0));
            let cell = (ideal[1] - ideal[0]) / 8.0;
            let off = ideal.map(|p| p + cell);
            assert!(!shows_marker(&image, &camera, &off, &dict, 3, 20.0));
            // too little contrast to tell
            assert!(!shows_marker(&image, &camera, &ideal, &dict, 3, 1000.0));
        }
        // a blank image shows nothing
        let (_, ideal, camera) = scene(3, 0.8);
        let blank = Gray::filled(1280, 1024, 128);
        assert!(!shows_marker(&blank, &camera, &ideal, &dict, 3, 20.0));
    }
}
