//! One detected marker's corners as tracking uses them: edge-fitted ([`crate::markers::corners`]), or
//! where the edges cannot be fitted, OpenCV's cornerSubPix with the marker-scaled window.

use super::corners::{self, EdgeOptions};
use super::detect::{self, Detection, Detector, Found, Refinement, Resolution};
use crate::camera::Camera;
use crate::image::Gray;
use nalgebra::Point2;
use tarantula::error::Result;

/// How corners are placed before the PnP.
#[derive(Debug, Clone, PartialEq)]
pub enum CornerMethod {
    /// The detector's `cornerSubPix` corners with this half-window, px (the plain loop).
    Subpix(i32),
    /// Sides fitted as sub-pixel edges, corners at their intersections ([`corners`]).
    Edges(EdgeOptions),
}

impl CornerMethod {
    /// The refinement the detector applies for this corner placement: cornerSubPix for the
    /// plain loop, none when the sides are fitted afterwards.
    pub fn refinement(&self) -> Refinement {
        match self {
            CornerMethod::Subpix(w) => Refinement::Subpix(*w),
            CornerMethod::Edges(_) => Refinement::None,
        }
    }
}

/// How a marker's corners were placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// Sides fitted as sub-pixel edges, corners at their intersections.
    Edges,
    /// cornerSubPix (asked for, or the edges could not be fitted).
    Subpix,
}

impl Placement {
    /// The word written in corner tables.
    pub fn name(self) -> &'static str {
        match self {
            Placement::Edges => "edges",
            Placement::Subpix => "subpix",
        }
    }
}

/// A marker's placed corners.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// Corners in ideal (undistorted) pixels, OpenCV order.
    pub ideal: [Point2<f64>; 4],
    /// How they were placed.
    pub placement: Placement,
    /// RMS distance of the edge points from the fitted sides, px (edge-fitted only).
    pub residual_px: Option<f64>,
    /// Corner standard deviation from the edge noise, px (edge-fitted only).
    pub sigma_px: Option<f64>,
}

impl Placed {
    /// Edge-fitted corners.
    pub fn edges(r: &corners::Refined) -> Placed {
        Placed {
            ideal: r.ideal,
            placement: Placement::Edges,
            residual_px: Some(r.residual_px),
            sigma_px: Some(r.corner_sigma_px()),
        }
    }

    /// The corners in pixels of the (distorted) image.
    pub fn pixels(&self, camera: &Camera) -> [Point2<f64>; 4] {
        self.ideal.map(|p| camera.from_ideal(p))
    }
}

/// Places a detection's corners: with `edges`, edge-fitted when the sides can be fitted and
/// cornerSubPix otherwise; without, the detection's corners as they are (already refined by
/// the detector). `cells`: cells across the marker (bits + 2).
pub fn place(
    image: &Gray,
    camera: &Camera,
    d: &Detection,
    cells: usize,
    edges: Option<&EdgeOptions>,
) -> Result<Placed> {
    let ideal = |c: [Point2<f64>; 4]| c.map(|p| camera.ideal(p));
    let subpix = |corners| Placed {
        ideal: ideal(corners),
        placement: Placement::Subpix,
        residual_px: None,
        sigma_px: None,
    };
    let Some(opts) = edges else {
        return Ok(subpix(d.corners));
    };
    let refined = corners::refine(image, camera, &d.corners, cells, opts);
    Ok(match refined {
        Some(r) => Placed::edges(&r),
        None => {
            let win = detect::subpix_window(&d.corners, cells, 5);
            subpix(detect::subpix(&image.as_mat()?, &d.corners, win)?)
        }
    })
}

/// The markers of a whole image and their placed corners ([`place`]), searched as
/// [`Detector::search_suited`] searches; where a marker found at half resolution cannot be
/// edge-fitted (its start, placed from the half-resolution contour, may be a few pixels
/// off), the image is searched and its markers placed again at full resolution, as
/// `track poses` searches a frame again where a marker falls back to cornerSubPix.
pub fn search_and_place(
    image: &Gray,
    camera: &Camera,
    detector: &Detector,
    cells: usize,
    edges: Option<&EdgeOptions>,
) -> Result<(Found, Vec<Placed>)> {
    let place_all = |found: &Found| -> Result<Vec<Placed>> {
        found
            .markers
            .iter()
            .map(|d| place(image, camera, d, cells, edges))
            .collect()
    };
    let found = detector.search_suited(image)?;
    let placed = place_all(&found)?;
    let fell_back = placed.iter().any(|p| p.placement == Placement::Subpix);
    if found.at == Resolution::Half && edges.is_some() && fell_back {
        let found = detector.search(image, Resolution::Full)?;
        let placed = place_all(&found)?;
        return Ok((found, placed));
    }
    Ok((found, placed))
}
