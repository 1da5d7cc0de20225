//! Marker detection: OpenCV's ArUco detector, its corners refined by `cornerSubPix` with a
//! window scaled to the marker (as OpenCV 4.7 and later do), or left for the edge-fitted
//! corners of [`crate::markers::corners`].

use crate::camera::Camera;
use crate::cv;
use crate::image::Gray;
use crate::markers::code;
use crate::markers::dictionary::Dictionary;
use nalgebra::Point2;
use opencv::core::{Point2f, Ptr, Vector};
use opencv::prelude::*;
use tarantula::error::Result;

/// A detected marker: its id and its four corners in image pixels (OpenCV order).
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// Marker id in the dictionary.
    pub id: u32,
    /// Corners in pixels of the (distorted) image.
    pub corners: [Point2<f64>; 4],
}

/// A quadrilateral's four corners, px.
pub type Quad = [Point2<f64>; 4];

/// The resolution [`Detector::search`] looks for quadrilaterals at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Resolution {
    /// The image as it is.
    #[default]
    Full,
    /// The image decimated to half its resolution.
    Half,
}

/// What a search of a whole image found.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// The markers, sorted by id.
    pub markers: Vec<Detection>,
    /// The resolution they were found at: [`Resolution::Half`]'s search gives way to the
    /// full one where its markers are small.
    pub at: Resolution,
    /// Quadrilaterals that look like markers but show none of the dictionary (or several),
    /// corners in pixels, away from the markers and each other: undecoded.
    pub undecoded: Vec<Quad>,
}

/// Whether two quadrilaterals lie on one another: their centres closer than the larger one's
/// mean side.
pub fn overlap(a: &Quad, b: &Quad) -> bool {
    let centre =
        |c: &Quad| Point2::from((c[0].coords + c[1].coords + c[2].coords + c[3].coords) / 4.0);
    (centre(a) - centre(b)).norm() < mean_side(a).max(mean_side(b))
}

/// How the detector places corners.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refinement {
    /// OpenCV's contour corners, no refinement.
    None,
    /// OpenCV's `cornerSubPix` refinement with a half-window of 0.3 of the marker's cell
    /// (its module: side / (bits + 2)), rounded, at least 1 and at most this many pixels:
    /// OpenCV 4.7+'s rule (`relativeCornerRefinmentWinSize` 0.3, `cornerRefinementWinSize`
    /// 5 by default); the plain loop.
    Subpix(i32),
}

/// OpenCV 4.7+'s default `relativeCornerRefinmentWinSize`: the cornerSubPix half-window as a
/// fraction of the marker's cell.
const RELATIVE_SUBPIX_WINDOW: f64 = 0.3;

/// Mean side of a marker's corner quadrilateral, px.
pub fn mean_side(corners: &[Point2<f64>; 4]) -> f64 {
    (0..4)
        .map(|k| (corners[(k + 1) % 4] - corners[k]).norm())
        .sum::<f64>()
        / 4.0
}

/// The cornerSubPix half-window for a marker of `cells` cells across (bits + 2) whose corners
/// are `corners`, at most `max` px (see [`Refinement::Subpix`]).
pub fn subpix_window(corners: &[Point2<f64>; 4], cells: usize, max: i32) -> i32 {
    let module = mean_side(corners) / cells.max(1) as f64;
    ((module * RELATIVE_SUBPIX_WINDOW).round() as i32).clamp(1, max.max(1))
}

/// Refines a marker's corners with `cornerSubPix` (half-window `win` px; 30 iterations or
/// 0.1 px, OpenCV's defaults) in a grey image.
pub fn subpix(
    image: &impl opencv::core::ToInputArray,
    corners: &[Point2<f64>; 4],
    win: i32,
) -> Result<[Point2<f64>; 4]> {
    let what = "refining corners";
    let mut pts: Vector<Point2f> = corners
        .iter()
        .map(|c| Point2f::new(c.x as f32, c.y as f32))
        .collect();
    let criteria = opencv::core::TermCriteria::new(
        opencv::core::TermCriteria_COUNT + opencv::core::TermCriteria_EPS,
        30,
        0.1,
    )
    .map_err(cv(what))?;
    opencv::imgproc::corner_sub_pix(
        image,
        &mut pts,
        opencv::core::Size::new(win, win),
        opencv::core::Size::new(-1, -1),
        criteria,
    )
    .map_err(cv(what))?;
    Ok([0, 1, 2, 3].map(|k| {
        let p = pts.get(k).unwrap_or_default();
        Point2::new(f64::from(p.x), f64::from(p.y))
    }))
}

/// Adaptive-threshold window for a search region, in the marker's cells: wide enough that
/// the black border (one cell) falls below its surroundings' mean, narrow enough to stay local.
const REGION_WINDOW_CELLS: f64 = 2.5;

/// The threshold window (px, odd, at least 3) for a marker about `side_px` across of `cells`
/// cells (bits + 2): [`REGION_WINDOW_CELLS`] cells.
pub fn region_window(side_px: f64, cells: usize) -> i32 {
    let w = (REGION_WINDOW_CELLS * side_px / cells.max(1) as f64).round();
    let w = if w.is_finite() {
        w.clamp(3.0, 255.0) as i32
    } else {
        3
    };
    w | 1
}

/// The smallest cell (px of the full image) of the markers the half-resolution search takes
/// as all there are: markers of cells under about 3 px (1.5 px at half resolution) are not
/// outlined there, and markers near that size are missed on real photographs (the ChArUco
/// photos' of 2.5-3.8 px, `gboriginal.png`'s); where a marker's shortest side spans cells
/// under this, the image is searched at full resolution.
pub const HALF_MIN_CELL_PX: f64 = 4.5;

/// The contrast between a marker's white and black cells the second look asks for, grey
/// levels (the edge fit's own, [`crate::markers::corners::EdgeOptions::min_contrast`]).
const SECOND_LOOK_MIN_CONTRAST: f64 = 20.0;

/// OpenCV 4.6's default `minMarkerDistanceRate`.
const OPENCV_MIN_MARKER_DISTANCE_RATE: f64 = 0.05;

/// The `minMarkerDistanceRate` for markers of `cells` cells across (bits + 2). OpenCV 4.6
/// groups candidates whose corners lie (RMS) within this fraction of the perimeter of each
/// other and keeps only the biggest of each group. A marker's white card, one cell wide, has
/// its outline sqrt(2) cells from the marker's corners: 0.044 of the perimeter for 6 x 6 bits,
/// inside 4.6's default 0.05, so on sharp images (where the card outline is a clean
/// quadrilateral) 4.6 keeps the card's outline, which does not decode, and loses the marker
/// (OpenCV 4.7+ tries the other candidates of the group). Three quarters of the card
/// outline's distance keeps the two apart, while the outlines of one edge found with
/// different threshold windows (about a pixel apart) are still grouped.
pub fn min_marker_distance_rate(cells: usize) -> f64 {
    let card_outline = std::f64::consts::SQRT_2 / (4.0 * cells.max(1) as f64);
    (0.75 * card_outline).min(OPENCV_MIN_MARKER_DISTANCE_RATE)
}

/// Shortest side of a quadrilateral, px.
fn shortest_side(q: &Quad) -> f64 {
    (0..4)
        .map(|k| (q[(k + 1) % 4] - q[k]).norm())
        .fold(f64::INFINITY, f64::min)
}

/// Two detections of one id whose corners lie within a fifth of the marker's side of each
/// other are the same printed marker (found twice, e.g. on two threshold windows); farther
/// apart they are two markers sharing an id.
pub fn same_marker(a: &Detection, b: &Detection) -> bool {
    let side = mean_side(&a.corners);
    a.id == b.id
        && a.corners
            .iter()
            .zip(&b.corners)
            .all(|(p, q)| (p - q).norm() < 0.2 * side)
}

/// An ArUco detector for one dictionary. Not shareable between threads (OpenCV objects):
/// build one per thread (cheap).
pub struct Detector {
    dictionary: Ptr<opencv::aruco::Dictionary>,
    /// The dictionary, for the second look at the candidates OpenCV rejects.
    codes: Dictionary,
    params: Ptr<opencv::aruco::DetectorParameters>,
    /// The same parameters with one threshold window, set for each search region.
    region_params: std::cell::RefCell<Ptr<opencv::aruco::DetectorParameters>>,
    /// The same parameters with the threshold windows halved, for the half-resolution image
    /// ([`Detector::detect_decimated`]).
    half_params: Ptr<opencv::aruco::DetectorParameters>,
    n_markers: usize,
    cells: usize,
    refinement: Refinement,
}

impl Detector {
    /// A detector for `dict` with OpenCV's parameters except the corner refinement.
    pub fn new(dict: &Dictionary, refinement: Refinement) -> Result<Detector> {
        // OpenCV 4.6 refines with one fixed window: the scaled one is applied afterwards.
        let unrefined = || -> Result<Ptr<opencv::aruco::DetectorParameters>> {
            let mut p =
                opencv::aruco::DetectorParameters::create().map_err(cv("detector parameters"))?;
            p.set_corner_refinement_method(opencv::aruco::CORNER_REFINE_NONE);
            p.set_min_marker_distance_rate(min_marker_distance_rate(dict.bits() + 2));
            Ok(p)
        };
        Ok(Detector {
            dictionary: dict.to_opencv()?,
            codes: dict.clone(),
            params: unrefined()?,
            region_params: std::cell::RefCell::new(unrefined()?),
            half_params: unrefined()?,
            n_markers: dict.len(),
            cells: dict.bits() + 2,
            refinement,
        })
    }

    /// Sets the adaptive-threshold window sizes OpenCV tries (px, odd): from `min` to `max`
    /// in steps of `step`. OpenCV's default, 3 to 23 by 10, suits markers of any size; one
    /// window near the marker's cell size is three times faster.
    pub fn with_threshold_windows(mut self, min: i32, max: i32, step: i32) -> Detector {
        self.params.set_adaptive_thresh_win_size_min(min.max(3));
        self.params
            .set_adaptive_thresh_win_size_max(max.max(min.max(3)));
        self.params.set_adaptive_thresh_win_size_step(step.max(1));
        let (min, max) = (min.max(3), max.max(min.max(3)));
        self.half_params
            .set_adaptive_thresh_win_size_min((min / 2).max(3));
        self.half_params
            .set_adaptive_thresh_win_size_max((max / 2).max(3));
        self.half_params
            .set_adaptive_thresh_win_size_step((step / 2).max(1));
        self
    }

    /// Detects markers on the image decimated to half its resolution (the mean of each 2 x 2
    /// pixels, as AprilTag's `quad_decimate`: a quarter of the pixels to threshold and trace
    /// contours in), with the threshold windows halved: [`Detector::search`] at
    /// [`Resolution::Half`]'s markers.
    pub fn detect_decimated(&self, image: &Gray) -> Result<Vec<Detection>> {
        Ok(self.search(image, Resolution::Half)?.markers)
    }

    /// Detects markers in an image, sorted by id (a marker found twice is kept once, see
    /// [`same_marker`]; two markers sharing an id are both kept): [`Detector::search`] at
    /// [`Resolution::Full`]'s markers.
    pub fn detect(&self, image: &Gray) -> Result<Vec<Detection>> {
        Ok(self.search(image, Resolution::Full)?.markers)
    }

    /// [`Detector::search`] at the resolution that suits its corners: at half resolution for
    /// unrefined ones (the edge fit places them at full resolution, as from the full search's
    /// contour), in full for cornerSubPix's (whose result depends on where it starts).
    pub fn search_suited(&self, image: &Gray) -> Result<Found> {
        let resolution = match self.refinement {
            Refinement::None => Resolution::Half,
            Refinement::Subpix(_) => Resolution::Full,
        };
        self.search(image, resolution)
    }

    /// Searches the whole image for markers, sorted by id, and for quadrilaterals that look
    /// like markers but show none of the dictionary's.
    ///
    /// At [`Resolution::Full`] OpenCV's detector searches the image, then the quadrilaterals
    /// it rejected get a second look ([`Detector::second_look`]); the corners are refined as
    /// the detector's [`Refinement`] says. At [`Resolution::Half`] it searches the image
    /// decimated to half its resolution, with the threshold windows halved; every
    /// quadrilateral found there is placed again at full resolution by cornerSubPix from its
    /// corners scaled back (the window of [`Refinement::Subpix`], at least 2 px: the
    /// half-resolution contour's corners are a pixel or two off); those decoded keep their
    /// id, and those not decoded get the second look at full resolution, where their cells
    /// are twice as wide. Its corners are not refined further (for the edge fit).
    ///
    /// The half-resolution search gives way to the full one (whose result it returns) where
    /// it finds no marker, or a marker or undecoded quadrilateral whose cells span under
    /// [`HALF_MIN_CELL_PX`] along its shortest side (an oblique marker's short side counts:
    /// on oblique views at 1-2.5 m the mean side missed markers): smaller markers than those, missed at half resolution, may be
    /// in the image too.
    pub fn search(&self, image: &Gray, resolution: Resolution) -> Result<Found> {
        if resolution == Resolution::Half {
            let half = self.search_at(image, Resolution::Half)?;
            let small = |q: &Quad| shortest_side(q) < HALF_MIN_CELL_PX * self.cells as f64;
            let enough = !half.markers.is_empty()
                && !half.markers.iter().any(|d| small(&d.corners))
                && !half.undecoded.iter().any(small);
            if enough {
                return Ok(half);
            }
        }
        self.search_at(image, Resolution::Full)
    }

    /// [`Detector::search`] at one resolution.
    fn search_at(&self, image: &Gray, resolution: Resolution) -> Result<Found> {
        let m = image.as_mat()?;
        let (mut markers, rejected) = match resolution {
            Resolution::Full => self.detect_with_rejected(&m, &self.params)?,
            Resolution::Half => self.detect_half(&m, image)?.unwrap_or_default(),
        };
        let (more, undecoded) = self.second_look(image, &m, &markers, &rejected)?;
        markers.extend(more);
        markers.sort_by_key(|d| d.id);
        if let (Resolution::Full, Refinement::Subpix(max)) = (resolution, self.refinement) {
            for d in &mut markers {
                d.corners = subpix(&m, &d.corners, subpix_window(&d.corners, self.cells, max))?;
            }
        }
        Ok(Found {
            markers,
            at: resolution,
            undecoded,
        })
    }

    /// The markers found on the image at half resolution, their corners placed at full
    /// resolution, and the quadrilaterals rejected there, scaled back; `None` for an image
    /// too small to decimate.
    fn detect_half(
        &self,
        m: &(impl MatTraitConst + opencv::core::ToInputArray),
        image: &Gray,
    ) -> Result<Option<(Vec<Detection>, Vec<Quad>)>> {
        let what = "decimating the image";
        let (width, height) = ((image.width / 2) as i32, (image.height / 2) as i32);
        if width < 8 || height < 8 {
            return Ok(None);
        }
        // an even number of rows and columns, so that each half-resolution pixel is 2 x 2
        let even = m
            .roi(opencv::core::Rect::new(0, 0, 2 * width, 2 * height))
            .map_err(cv(what))?;
        let mut half = Mat::default();
        opencv::imgproc::resize(
            &even,
            &mut half,
            opencv::core::Size::new(width, height),
            0.0,
            0.0,
            opencv::imgproc::INTER_AREA,
        )
        .map_err(cv(what))?;
        let (found, rejected) = self.detect_with_rejected(&half, &self.half_params)?;
        // a half-resolution pixel's centre i is the full image's 2 i + 0.5
        let full = |q: &Quad| q.map(|p| Point2::new(2.0 * p.x + 0.5, 2.0 * p.y + 0.5));
        let mut out = Vec::with_capacity(found.len());
        for d in found {
            out.push(Detection {
                id: d.id,
                corners: self.place_contour(m, &full(&d.corners))?,
            });
        }
        Ok(Some((out, rejected.iter().map(full).collect())))
    }

    /// Searches one region of an image for its marker. Corners left unrefined (for the edge
    /// fit, which starts from them but does not depend on them) are searched for first with
    /// one threshold window sized to the predicted marker ([`region_window`]; a third of the
    /// work of the full image's windows), then, when that does not find it, with the full
    /// image's windows. `cornerSubPix` ends within its 0.1 px tolerance of where it starts, so
    /// its corners are searched for with the full image's windows only: inside the region the
    /// candidates are those of the full image, so the corners are too. Of several detections
    /// of the id, the one nearest the predicted corners.
    pub fn detect_in(&self, image: &Gray, region: &Region) -> Result<Option<Detection>> {
        let m = image.as_mat()?;
        let rect = opencv::core::Rect::new(region.x, region.y, region.width, region.height);
        let roi = m.roi(rect).map_err(cv("search region"))?;
        let offset = nalgebra::Vector2::new(f64::from(region.x), f64::from(region.y));
        let distance = |d: &Detection| -> f64 {
            d.corners
                .iter()
                .zip(&region.corners)
                .map(|(p, q)| (p + offset - q).norm_squared())
                .sum()
        };
        let nearest = |found: Vec<Detection>| {
            found
                .into_iter()
                .filter(|d| d.id == region.id)
                .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        };
        let one = if self.refinement == Refinement::None {
            let mut params = self.region_params.borrow_mut();
            let win = region_window(region.side_px, self.cells);
            params.set_adaptive_thresh_win_size_min(win);
            params.set_adaptive_thresh_win_size_max(win);
            nearest(self.detect_raw(&roi, &params)?)
        } else {
            None
        };
        let best = match one {
            Some(d) => Some(d),
            None => nearest(self.detect_raw(&roi, &self.params)?),
        };
        let Some(mut d) = best else {
            return Ok(None);
        };
        for c in &mut d.corners {
            *c += offset;
        }
        if let Refinement::Subpix(max) = self.refinement {
            d.corners = subpix(&m, &d.corners, subpix_window(&d.corners, self.cells, max))?;
        }
        Ok(Some(d))
    }

    /// The detector's unrefined corners with these parameters.
    fn detect_raw(
        &self,
        image: &impl opencv::core::ToInputArray,
        params: &Ptr<opencv::aruco::DetectorParameters>,
    ) -> Result<Vec<Detection>> {
        Ok(self.detect_with_rejected(image, params)?.0)
    }

    /// A second look at the quadrilaterals OpenCV 4.6 found but could not decode, away from
    /// the markers it found: each is placed by cornerSubPix (the window of
    /// [`Refinement::Subpix`], at least 2 px) and taken as the one marker whose code its
    /// cells show in every cell ([`code::identify`]). OpenCV 4.6 reads a marker's bits from a
    /// warped copy of its contour, which on cells of 2-3 px (`img_02`'s id 0: 21 x 16 px)
    /// misreads a few; OpenCV 5.1 finds it. Those that show no marker (or several) but look
    /// like one ([`code::looks_like_marker`]) are returned too, as placed, away from the
    /// markers and each other: a marker of another dictionary, or one whose code is misread.
    fn second_look(
        &self,
        image: &Gray,
        m: &impl opencv::core::ToInputArray,
        found: &[Detection],
        rejected: &[Quad],
    ) -> Result<(Vec<Detection>, Vec<Quad>)> {
        let pixels = Camera::pinhole(image.width as u32, image.height as u32, 1.0, 1.0, 0.0, 0.0);
        let mut more: Vec<Detection> = Vec::new();
        let mut undecoded: Vec<Quad> = Vec::new();
        for quad in rejected {
            if found.iter().chain(&more).any(|d| overlap(&d.corners, quad)) {
                continue;
            }
            let placed = self.place_contour(m, quad)?;
            match code::identify(
                image,
                &pixels,
                &placed,
                &self.codes,
                SECOND_LOOK_MIN_CONTRAST,
            ) {
                Some((id, corners)) => more.push(Detection { id, corners }),
                None => {
                    if !undecoded.iter().any(|u| overlap(u, &placed))
                        && code::looks_like_marker(
                            image,
                            &pixels,
                            &placed,
                            self.cells,
                            SECOND_LOOK_MIN_CONTRAST,
                        )
                    {
                        undecoded.push(placed);
                    }
                }
            }
        }
        // (a card's outline may come before its marker)
        undecoded.retain(|u| !more.iter().any(|d| overlap(&d.corners, u)));
        Ok((more, undecoded))
    }

    /// A contour's corners placed by cornerSubPix (the window of [`Refinement::Subpix`], at
    /// least 2 px each way: the contour's corners may be a pixel or two off).
    fn place_contour(&self, m: &impl opencv::core::ToInputArray, quad: &Quad) -> Result<Quad> {
        subpix(m, quad, subpix_window(quad, self.cells, 5).max(2))
    }

    /// The detector's unrefined corners with these parameters, and the quadrilaterals it
    /// rejected.
    fn detect_with_rejected(
        &self,
        image: &impl opencv::core::ToInputArray,
        params: &Ptr<opencv::aruco::DetectorParameters>,
    ) -> Result<(Vec<Detection>, Vec<Quad>)> {
        let what = "detecting markers";
        let mut corners = Vector::<Vector<Point2f>>::new();
        let mut ids = Vector::<i32>::new();
        let mut rejected = Vector::<Vector<Point2f>>::new();
        opencv::aruco::detect_markers(
            image,
            &self.dictionary,
            &mut corners,
            &mut ids,
            params,
            &mut rejected,
        )
        .map_err(cv(what))?;
        let mut out: Vec<Detection> = ids
            .iter()
            .zip(corners.iter())
            .filter(|(id, c)| *id >= 0 && (*id as usize) < self.n_markers && c.len() == 4)
            .map(|(id, c)| Detection {
                id: id as u32,
                corners: [0, 1, 2, 3].map(|k| {
                    let p = c.get(k).unwrap_or_default();
                    Point2::new(f64::from(p.x), f64::from(p.y))
                }),
            })
            .collect();
        out.sort_by_key(|d| d.id);
        let mut kept: Vec<Detection> = Vec::with_capacity(out.len());
        for d in out {
            if !kept.iter().any(|k| same_marker(k, &d)) {
                kept.push(d);
            }
        }
        let rejected = rejected
            .iter()
            .filter(|c| c.len() == 4)
            .map(|c| {
                [0, 1, 2, 3].map(|k| {
                    let p = c.get(k).unwrap_or_default();
                    Point2::new(f64::from(p.x), f64::from(p.y))
                })
            })
            .collect();
        Ok((kept, rejected))
    }
}

/// Margin of a search region around the predicted marker, in marker sides (each way): room
/// for the prediction's error (the motion's change between frames) and for the detector's
/// threshold window.
pub const SEARCH_MARGIN_SIDES: f64 = 0.5;
/// ... plus this many pixels.
pub const SEARCH_MARGIN_PX: f64 = 6.0;

/// A rectangle of the image to search for one marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// The marker's id.
    pub id: u32,
    /// Left column and top row, px.
    pub x: i32,
    /// Top row, px.
    pub y: i32,
    /// Width, px.
    pub width: i32,
    /// Height, px.
    pub height: i32,
    /// The predicted marker's mean side, px.
    pub side_px: f64,
    /// Its predicted corners (image pixels, OpenCV order).
    pub corners: [Point2<f64>; 4],
}

impl Region {
    /// The search region of marker `id` predicted at `corners` in a `width` x `height`
    /// image: their bounding box grown by [`SEARCH_MARGIN_SIDES`] sides and
    /// [`SEARCH_MARGIN_PX`], clipped to the image; `None` when that leaves no marker-sized
    /// part of the image.
    pub fn around(
        id: u32,
        corners: [Point2<f64>; 4],
        width: usize,
        height: usize,
    ) -> Option<Region> {
        let side = mean_side(&corners);
        let grow = SEARCH_MARGIN_SIDES * side + SEARCH_MARGIN_PX;
        let (lo, hi) = corners.iter().fold(
            (
                Point2::new(f64::INFINITY, f64::INFINITY),
                Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
            ),
            |(lo, hi), c| (lo.inf(c), hi.sup(c)),
        );
        let x0 = (lo.x - grow).floor().max(0.0);
        let y0 = (lo.y - grow).floor().max(0.0);
        let x1 = (hi.x + grow).ceil().min(width as f64);
        let y1 = (hi.y + grow).ceil().min(height as f64);
        if !(x1 - x0 >= side && y1 - y0 >= side && side.is_finite()) {
            return None;
        }
        Some(Region {
            id,
            x: x0 as i32,
            y: y0 as i32,
            width: (x1 - x0) as i32,
            height: (y1 - y0) as i32,
            side_px: side,
            corners,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_tutorial_markers() {
        let img = Gray::read("data/real/singlemarkersoriginal.jpg").unwrap();
        let d = Detector::new(
            &Dictionary::load("DICT_6X6_250").unwrap(),
            Refinement::Subpix(5),
        )
        .unwrap();
        let ids: Vec<u32> = d.detect(&img).unwrap().iter().map(|d| d.id).collect();
        assert_eq!(ids, [23, 40, 62, 98, 124, 203]);
    }
}
