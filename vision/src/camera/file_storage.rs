//! OpenCV FileStorage camera files (YAML, XML or JSON): `camera_matrix`,
//! `distortion_coefficients`, `image_width`, `image_height`, as OpenCV and ROS write them.

use super::model::Camera;
use crate::cv;
use opencv::core::{FileStorage, Mat};
use opencv::prelude::*;
use tarantula::error::{Error, Location, Result};

/// Reads an OpenCV FileStorage camera file.
pub fn read(path: &str) -> Result<Camera> {
    let loc = || Location::file(path);
    let bad = |key: &str, msg: String| Error::input(loc().at_field(key), msg);
    let fs = FileStorage::new(path, opencv::core::FileStorage_READ, "")
        .ok()
        .filter(|f| f.is_opened().unwrap_or(false))
        .ok_or_else(|| Error::input(loc(), "not an OpenCV FileStorage file (YAML, XML or JSON)"))?;
    let matrix = |key: &str| -> Result<Mat> {
        let node = fs.get(key).map_err(cv(key))?;
        if node.is_none().unwrap_or(true) {
            return Err(bad(key, "missing".into()));
        }
        let m = node
            .mat()
            .map_err(|_| bad(key, "expected an !!opencv-matrix".into()))?;
        let mut d = Mat::default();
        m.convert_to(&mut d, opencv::core::CV_64F, 1.0, 0.0)
            .map_err(|_| bad(key, "expected a numeric matrix".into()))?;
        Ok(d)
    };
    let k = matrix("camera_matrix")?;
    if k.rows() != 3 || k.cols() != 3 {
        return Err(bad(
            "camera_matrix",
            format!("{} x {} matrix: expected 3 x 3", k.rows(), k.cols()),
        ));
    }
    let kv: Vec<f64> = (0..9)
        .map(|i| k.at_2d::<f64>(i / 3, i % 3).copied().unwrap_or(f64::NAN))
        .collect();
    let d = matrix("distortion_coefficients")?;
    if d.rows().min(d.cols()) != 1 {
        return Err(bad(
            "distortion_coefficients",
            format!(
                "{} x {} matrix: expected one row or column",
                d.rows(),
                d.cols()
            ),
        ));
    }
    let coeffs: Vec<f64> = d
        .data_typed::<f64>()
        .map_err(cv("distortion_coefficients"))?
        .to_vec();
    let size_key = |key: &str| -> Result<Option<u32>> {
        let node = fs.get(key).map_err(cv(key))?;
        if node.is_none().unwrap_or(true) {
            return Ok(None);
        }
        let v = node.real().unwrap_or(f64::NAN);
        if v >= 1.0 && v.fract() == 0.0 && v < 1e6 {
            Ok(Some(v as u32))
        } else {
            Err(bad(key, format!("expected a positive integer, found {v}")))
        }
    };
    let size = match (size_key("image_width")?, size_key("image_height")?) {
        (Some(w), Some(h)) => Some((w, h)),
        (None, None) => None,
        _ => {
            return Err(bad(
                "image_height",
                "give both image_width and image_height or neither".into(),
            ));
        }
    };
    let mut cam = Camera::from_matrix(path, &kv, &coeffs)?;
    cam.size = size;
    Ok(cam)
}

impl Camera {
    /// The camera as OpenCV FileStorage YAML text, with `extra` lines (already formatted
    /// `key: value`) appended, e.g. the calibration's RMS.
    pub fn to_yaml(&self, extra: &[String]) -> String {
        let mut s = String::from("%YAML:1.0\n---\n");
        if let Some((w, h)) = self.size {
            s += &format!("image_width: {w}\nimage_height: {h}\n");
        }
        s += &format!(
            "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ {}, 0., {},\n       0., {}, {},\n       0., 0., 1. ]\n",
            num(self.fx),
            num(self.cx),
            num(self.fy),
            num(self.cy)
        );
        let d: Vec<String> = self.dist[..self.n_dist].iter().map(|&v| num(v)).collect();
        s += &format!(
            "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: {}\n   dt: d\n   data: [ {} ]\n",
            self.n_dist,
            d.join(", ")
        );
        for line in extra {
            s += line;
            s.push('\n');
        }
        s
    }

    /// Writes the camera file atomically (see [`Camera::to_yaml`]).
    pub fn save(&self, path: &str, extra: &[String]) -> Result<()> {
        use std::io::Write;
        let mut out = tarantula::io::Output::create(Some(path))?;
        out.write_all(self.to_yaml(extra).as_bytes())
            .map_err(|e| Error::io(path, e))?;
        out.commit()
    }
}

/// A number as FileStorage writes reals: always with a decimal point, round-trip precision.
pub fn num(v: f64) -> String {
    let s = zmij::Buffer::new().format(v).to_string();
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.")
    }
}
