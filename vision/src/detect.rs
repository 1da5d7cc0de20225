//! Marker detection: OpenCV's ArUco detector (with its sub-pixel corner refinement), then
//! optionally the edge-fitted corners of [`super::corners`].

use super::cv;
use super::dictionary::Dictionary;
use super::image::Gray;
use nalgebra::Point2;
use opencv::core::{Mat, Point2f, Ptr, Vector};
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

/// How the detector places corners.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refinement {
    /// OpenCV's contour corners, no refinement.
    None,
    /// OpenCV's `cornerSubPix` refinement with this half-window in pixels (OpenCV's
    /// default: 5); the plain loop.
    Subpix(i32),
}

/// An ArUco detector for one dictionary. Not shareable between threads (OpenCV objects):
/// build one per thread (cheap).
pub struct Detector {
    dictionary: Ptr<opencv::aruco::Dictionary>,
    params: Ptr<opencv::aruco::DetectorParameters>,
    n_markers: usize,
}

impl Detector {
    /// A detector for `dict` with OpenCV's parameters except the corner refinement.
    pub fn new(dict: &Dictionary, refinement: Refinement) -> Result<Detector> {
        let what = "detector parameters";
        let mut params = opencv::aruco::DetectorParameters::create().map_err(cv(what))?;
        params.set_corner_refinement_method(match refinement {
            Refinement::None => opencv::aruco::CORNER_REFINE_NONE,
            Refinement::Subpix(_) => opencv::aruco::CORNER_REFINE_SUBPIX,
        });
        if let Refinement::Subpix(w) = refinement {
            params.set_corner_refinement_win_size(w.max(1));
        }
        Ok(Detector {
            dictionary: dict.to_opencv()?,
            params,
            n_markers: dict.len(),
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
        self
    }

    /// Detects markers in an image, sorted by id (an id seen twice is kept twice).
    pub fn detect(&self, image: &Gray) -> Result<Vec<Detection>> {
        let m = Mat::new_rows_cols_with_data(image.height as i32, image.width as i32, &image.data)
            .map_err(cv("image"))?;
        self.detect_mat(&m)
    }

    /// Detects markers in an OpenCV image (grey or colour).
    pub fn detect_mat(&self, image: &impl opencv::core::ToInputArray) -> Result<Vec<Detection>> {
        let what = "detecting markers";
        let mut corners = Vector::<Vector<Point2f>>::new();
        let mut ids = Vector::<i32>::new();
        let mut rejected = Vector::<Vector<Point2f>>::new();
        opencv::aruco::detect_markers(
            image,
            &self.dictionary,
            &mut corners,
            &mut ids,
            &self.params,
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
        Ok(out)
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
