//! Camera calibration from views of a chessboard or a ChArUco board: board points in each
//! view, then OpenCV's `calibrateCamera`; views whose error stands out are rejected (with the
//! reason) and the calibration repeated.

use crate::camera::Camera;
use crate::cv;
use crate::image::Gray;
use crate::markers::dictionary::Dictionary;
use nalgebra::{Point2, Point3};
use opencv::core::{Mat, Point2f, Point3f, Size, TermCriteria, Vector};
use opencv::prelude::*;
use tarantula::error::{Error, Result};

/// A calibration target.
#[derive(Debug, Clone)]
pub enum Board {
    /// A chessboard with `cols x rows` inner corners, squares of side `square` m.
    Chessboard {
        /// Inner corners across.
        cols: u32,
        /// Inner corners down.
        rows: u32,
        /// Square side, m.
        square: f64,
    },
    /// A ChArUco board of `squares_x x squares_y` squares (OpenCV 4.6 layout).
    Charuco {
        /// Squares across.
        squares_x: u32,
        /// Squares down.
        squares_y: u32,
        /// Square side, m.
        square: f64,
        /// Marker side, m.
        marker: f64,
        /// Marker dictionary.
        dictionary: Dictionary,
    },
}

/// Board points found in one view: board coordinates (m) and pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewPoints {
    /// Points on the board, m.
    pub object: Vec<Point3<f64>>,
    /// Where they are in the image, px.
    pub image: Vec<Point2<f64>>,
}

/// Finds board points in images of one board. Not shareable between threads.
pub struct BoardDetector {
    board: Board,
    charuco: Option<(
        opencv::core::Ptr<opencv::aruco::CharucoBoard>,
        opencv::core::Ptr<opencv::aruco::Dictionary>,
    )>,
}

impl BoardDetector {
    /// A detector for `board`.
    pub fn new(board: &Board) -> Result<BoardDetector> {
        let charuco = match board {
            Board::Chessboard { .. } => None,
            Board::Charuco {
                squares_x,
                squares_y,
                square,
                marker,
                dictionary,
            } => {
                let d = dictionary.to_opencv()?;
                let b = opencv::aruco::CharucoBoard::create(
                    *squares_x as i32,
                    *squares_y as i32,
                    *square as f32,
                    *marker as f32,
                    &d,
                )
                .map_err(cv("ChArUco board"))?;
                Some((b, d))
            }
        };
        Ok(BoardDetector {
            board: board.clone(),
            charuco,
        })
    }

    /// The board points of a view, or why the view cannot be used.
    pub fn find(&self, image: &Gray) -> Result<std::result::Result<ViewPoints, String>> {
        let m = image.to_mat()?;
        match (&self.board, &self.charuco) {
            (Board::Chessboard { cols, rows, square }, _) => chessboard(&m, *cols, *rows, *square),
            (Board::Charuco { .. }, Some((board, dict))) => charuco(&m, board, dict),
            (Board::Charuco { .. }, None) => Err(Error::geometry("ChArUco board not built")),
        }
    }
}

fn chessboard(
    m: &Mat,
    cols: u32,
    rows: u32,
    square: f64,
) -> Result<std::result::Result<ViewPoints, String>> {
    let what = "finding the chessboard";
    let size = Size::new(cols as i32, rows as i32);
    let mut corners = Vector::<Point2f>::new();
    // OpenCV's fast check first, at full size and, for images 640 px across or more, at half
    // size too: a board passes both, while a frame of markers, whose cells look like squares
    // at full size only, is given up in a fraction of a second (the searches below take
    // minutes and hundreds of MB on it).
    let missing = || Ok(Err(format!("no {cols}x{rows} chessboard found")));
    if !opencv::calib3d::check_chessboard(m, size).map_err(cv(what))? {
        return missing();
    }
    if m.cols() >= 640 {
        let mut half = Mat::default();
        opencv::imgproc::resize(
            m,
            &mut half,
            Size::new(m.cols() / 2, m.rows() / 2),
            0.0,
            0.0,
            opencv::imgproc::INTER_AREA,
        )
        .map_err(cv(what))?;
        if !opencv::calib3d::check_chessboard(&half, size).map_err(cv(what))? {
            return missing();
        }
    }
    // The classic detector refined by cornerSubPix is the more accurate on sharp boards;
    // the sector-based detector is the fallback for hard views.
    let flags = opencv::calib3d::CALIB_CB_ADAPTIVE_THRESH
        | opencv::calib3d::CALIB_CB_NORMALIZE_IMAGE
        | opencv::calib3d::CALIB_CB_FAST_CHECK;
    let found =
        opencv::calib3d::find_chessboard_corners(m, size, &mut corners, flags).map_err(cv(what))?;
    if found {
        // Window: a third of the smallest corner spacing, 2..11 px.
        let spacing = corners
            .iter()
            .zip(corners.iter().skip(1))
            .map(|(a, b)| ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt())
            .fold(f32::INFINITY, f32::min);
        let w = ((spacing / 3.0) as i32).clamp(2, 11);
        let criteria = TermCriteria::new(
            opencv::core::TermCriteria_COUNT + opencv::core::TermCriteria_EPS,
            50,
            0.001,
        )
        .map_err(cv(what))?;
        opencv::imgproc::corner_sub_pix(
            m,
            &mut corners,
            Size::new(w, w),
            Size::new(-1, -1),
            criteria,
        )
        .map_err(cv(what))?;
    } else {
        let flags = opencv::calib3d::CALIB_CB_NORMALIZE_IMAGE
            | opencv::calib3d::CALIB_CB_EXHAUSTIVE
            | opencv::calib3d::CALIB_CB_ACCURACY;
        let found = opencv::calib3d::find_chessboard_corners_sb(m, size, &mut corners, flags)
            .map_err(cv(what))?;
        if !found {
            return Ok(Err(format!("no {cols}x{rows} chessboard found")));
        }
    }
    let mut object = Vec::with_capacity(corners.len());
    for r in 0..rows {
        for c in 0..cols {
            object.push(Point3::new(
                f64::from(c) * square,
                f64::from(r) * square,
                0.0,
            ));
        }
    }
    let image = corners
        .iter()
        .map(|p| Point2::new(f64::from(p.x), f64::from(p.y)))
        .collect();
    Ok(Ok(ViewPoints { object, image }))
}

fn charuco(
    m: &Mat,
    board: &opencv::core::Ptr<opencv::aruco::CharucoBoard>,
    dict: &opencv::core::Ptr<opencv::aruco::Dictionary>,
) -> Result<std::result::Result<ViewPoints, String>> {
    let what = "finding the ChArUco board";
    let mut corners = Vector::<Vector<Point2f>>::new();
    let mut ids = Vector::<i32>::new();
    opencv::aruco::detect_markers_def(m, dict, &mut corners, &mut ids).map_err(cv(what))?;
    if ids.is_empty() {
        return Ok(Err("no board marker found".into()));
    }
    let mut ch_corners = Vector::<Point2f>::new();
    let mut ch_ids = Vector::<i32>::new();
    opencv::aruco::interpolate_corners_charuco_def(
        &corners,
        &ids,
        m,
        board,
        &mut ch_corners,
        &mut ch_ids,
    )
    .map_err(cv(what))?;
    if ch_ids.len() < 6 {
        return Ok(Err(format!(
            "{} markers but only {} chessboard corners (need 6)",
            ids.len(),
            ch_ids.len()
        )));
    }
    let all = board.chessboard_corners();
    let mut object = Vec::with_capacity(ch_ids.len());
    for id in ch_ids.iter() {
        let p = all.get(id as usize).map_err(cv(what))?;
        object.push(Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z)));
    }
    // OpenCV 4.6 to 4.12 refine the ChArUco corners with cornerSubPix and then add half a
    // pixel to them (opencv/opencv#25539): taken off, the corners are in the pixel-centre
    // convention of every other corner.
    let shift = if (
        opencv::core::CV_VERSION_MAJOR,
        opencv::core::CV_VERSION_MINOR,
    ) < (4, 13)
    {
        0.5
    } else {
        0.0
    };
    let image = ch_corners
        .iter()
        .map(|p| Point2::new(f64::from(p.x) - shift, f64::from(p.y) - shift))
        .collect();
    Ok(Ok(ViewPoints { object, image }))
}

/// What happened to one view.
#[derive(Debug, Clone, PartialEq)]
pub enum ViewStatus {
    /// Used, with its RMS reprojection error, px.
    Used(f64),
    /// Not used, and why.
    Rejected(String),
}

/// The result of a calibration.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The calibrated camera.
    pub camera: Camera,
    /// Overall RMS reprojection error of the used views, px.
    pub rms_px: f64,
    /// Per view, in the order given: used (error) or rejected (reason).
    pub views: Vec<ViewStatus>,
}

/// Settings of the calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrateOptions {
    /// A view whose RMS error exceeds this (px) and 3x the median view's is rejected.
    pub reject_px: f64,
    /// Fewest usable views.
    pub min_views: usize,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        CalibrateOptions {
            reject_px: 1.0,
            min_views: 3,
        }
    }
}

/// Calibrates from the points of each view (`Err(reason)` for views without a board) of
/// images of `size` px.
pub fn calibrate(
    views: Vec<std::result::Result<ViewPoints, String>>,
    size: (u32, u32),
    opts: &CalibrateOptions,
) -> Result<Calibration> {
    let mut status: Vec<ViewStatus> = views
        .iter()
        .map(|v| match v {
            Ok(_) => ViewStatus::Used(f64::NAN),
            Err(r) => ViewStatus::Rejected(r.clone()),
        })
        .collect();
    loop {
        let used: Vec<usize> = (0..views.len())
            .filter(|&i| matches!(status[i], ViewStatus::Used(_)))
            .collect();
        if used.len() < opts.min_views {
            let reasons: Vec<String> = status
                .iter()
                .enumerate()
                .filter_map(|(i, s)| match s {
                    ViewStatus::Rejected(r) => Some(format!("view {}: {r}", i + 1)),
                    ViewStatus::Used(_) => None,
                })
                .take(5)
                .collect();
            return Err(Error::geometry(format!(
                "{} usable views, need at least {} ({})",
                used.len(),
                opts.min_views,
                reasons.join("; ")
            )));
        }
        let (camera, rms, errors) =
            solve(used.iter().filter_map(|&i| views[i].as_ref().ok()), size)?;
        let mut sorted = errors.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        let (worst_k, &worst) = errors
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &0.0));
        if worst > opts.reject_px && worst > 3.0 * median && used.len() > opts.min_views {
            status[used[worst_k]] = ViewStatus::Rejected(format!(
                "reprojection error {worst:.3} px, more than 3x the median {median:.3} px"
            ));
            continue;
        }
        for (k, &i) in used.iter().enumerate() {
            status[i] = ViewStatus::Used(errors[k]);
        }
        return Ok(Calibration {
            camera,
            rms_px: rms,
            views: status,
        });
    }
}

fn solve<'a>(
    views: impl Iterator<Item = &'a ViewPoints>,
    size: (u32, u32),
) -> Result<(Camera, f64, Vec<f64>)> {
    let what = "calibrating the camera";
    let mut object = Vector::<Vector<Point3f>>::new();
    let mut image = Vector::<Vector<Point2f>>::new();
    for v in views {
        object.push(
            v.object
                .iter()
                .map(|p| Point3f::new(p.x as f32, p.y as f32, p.z as f32))
                .collect(),
        );
        image.push(
            v.image
                .iter()
                .map(|p| Point2f::new(p.x as f32, p.y as f32))
                .collect(),
        );
    }
    let mut k = Mat::default();
    let mut d = Mat::default();
    let (mut rv, mut tv) = (Vector::<Mat>::new(), Vector::<Mat>::new());
    let (mut sdi, mut sde, mut per_view) = (Mat::default(), Mat::default(), Mat::default());
    let criteria = TermCriteria::new(
        opencv::core::TermCriteria_COUNT + opencv::core::TermCriteria_EPS,
        100,
        f64::EPSILON,
    )
    .map_err(cv(what))?;
    let rms = opencv::calib3d::calibrate_camera_extended(
        &object,
        &image,
        Size::new(size.0 as i32, size.1 as i32),
        &mut k,
        &mut d,
        &mut rv,
        &mut tv,
        &mut sdi,
        &mut sde,
        &mut per_view,
        0,
        criteria,
    )
    .map_err(cv(what))?;
    let kv = |r, c| k.at_2d::<f64>(r, c).copied().unwrap_or(f64::NAN);
    let coeffs: Vec<f64> = d.data_typed::<f64>().map_err(cv(what))?.to_vec();
    let camera = Camera::pinhole(size.0, size.1, kv(0, 0), kv(1, 1), kv(0, 2), kv(1, 2))
        .with_distortion(&coeffs)?;
    let errors = per_view.data_typed::<f64>().map_err(cv(what))?.to_vec();
    if !(rms.is_finite() && camera.fx > 0.0 && camera.fy > 0.0) {
        return Err(Error::geometry(format!(
            "calibration diverged (RMS {rms}, fx {}, fy {}): views too few or too similar",
            camera.fx, camera.fy
        )));
    }
    Ok((camera, rms, errors))
}
