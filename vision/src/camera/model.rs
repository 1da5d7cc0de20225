//! The pinhole camera with OpenCV's distortion model (k1, k2, p1, p2 [, k3 [, k4, k5, k6]]),
//! its files in [`super::file_storage`] and [`super::camera_info`].

use crate::cv;
use nalgebra::{Point2, Point3, Vector2};
use opencv::core::Mat;
use tarantula::error::{Error, Location, Result};

/// Intrinsics and distortion of a camera, in pixels (origin: centre of the top-left pixel).
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    /// Image width and height in pixels, when known.
    pub size: Option<(u32, u32)>,
    /// Focal lengths in pixels.
    pub fx: f64,
    /// Focal length along y in pixels.
    pub fy: f64,
    /// Principal point x in pixels.
    pub cx: f64,
    /// Principal point y in pixels.
    pub cy: f64,
    /// Distortion coefficients k1, k2, p1, p2, k3, k4, k5, k6 (missing ones are zero).
    pub dist: [f64; 8],
    /// How many distortion coefficients the camera has (4, 5 or 8), as written back.
    pub n_dist: usize,
}

impl Camera {
    /// A camera without distortion.
    pub fn pinhole(width: u32, height: u32, fx: f64, fy: f64, cx: f64, cy: f64) -> Camera {
        Camera {
            size: Some((width, height)),
            fx,
            fy,
            cx,
            cy,
            dist: [0.0; 8],
            n_dist: 5,
        }
    }

    /// The same camera with distortion coefficients (4, 5 or 8 of them).
    pub fn with_distortion(mut self, coeffs: &[f64]) -> Result<Camera> {
        if ![4, 5, 8].contains(&coeffs.len()) || coeffs.iter().any(|c| !c.is_finite()) {
            return Err(Error::input(
                Location::default().at_field("distortion_coefficients"),
                format!(
                    "{} coefficients: expected 4, 5 or 8 finite numbers",
                    coeffs.len()
                ),
            ));
        }
        self.dist = [0.0; 8];
        self.dist[..coeffs.len()].copy_from_slice(coeffs);
        self.n_dist = coeffs.len();
        Ok(self)
    }

    /// Image size, or an error saying the camera file lacks it.
    pub fn require_size(&self) -> Result<(u32, u32)> {
        self.size.ok_or_else(|| {
            Error::input(
                Location::default().at_field("image_width"),
                "the camera has no image size (image_width, image_height)",
            )
        })
    }

    /// Checks an image's size against the camera's (when known); `name` names the image.
    pub fn check_image_size(&self, width: usize, height: usize, name: &str) -> Result<()> {
        match self.size {
            Some((w, h)) if (w as usize, h as usize) != (width, height) => Err(Error::input(
                Location::file(name),
                format!(
                    "the image is {width} x {height} px but the camera file is for {w} x {h} px"
                ),
            )),
            _ => Ok(()),
        }
    }

    /// Applies the distortion to a normalised image point (x/z, y/z).
    pub fn distort(&self, p: Vector2<f64>) -> Vector2<f64> {
        let [k1, k2, p1, p2, k3, k4, k5, k6] = self.dist;
        let (x, y) = (p.x, p.y);
        let r2 = x * x + y * y;
        let radial =
            (1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1.0 + r2 * (k4 + r2 * (k5 + r2 * k6)));
        Vector2::new(
            x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
        )
    }

    /// Pixel of a normalised image point (distortion applied).
    pub fn to_pixel(&self, normalised: Vector2<f64>) -> Point2<f64> {
        let d = self.distort(normalised);
        Point2::new(self.fx * d.x + self.cx, self.fy * d.y + self.cy)
    }

    /// Pixel of a point in camera coordinates; `None` behind or on the image plane.
    pub fn project(&self, p: &Point3<f64>) -> Option<Point2<f64>> {
        (p.z > 1e-9).then(|| self.to_pixel(Vector2::new(p.x / p.z, p.y / p.z)))
    }

    /// The normalised undistorted point (x/z, y/z) seen at a pixel (iterative inversion of
    /// the distortion, to 1e-12 or 30 iterations).
    pub fn normalise(&self, pixel: Point2<f64>) -> Vector2<f64> {
        let target = Vector2::new((pixel.x - self.cx) / self.fx, (pixel.y - self.cy) / self.fy);
        if self.dist.iter().all(|&c| c == 0.0) {
            return target;
        }
        // Newton on distort(p) = target with a numeric Jacobian; starts from the target.
        let mut p = target;
        for _ in 0..30 {
            let d = self.distort(p);
            let r = d - target;
            if r.norm() < 1e-14 {
                break;
            }
            let h = 1e-7;
            let jx = (self.distort(p + Vector2::new(h, 0.0)) - d) / h;
            let jy = (self.distort(p + Vector2::new(0.0, h)) - d) / h;
            let j = nalgebra::Matrix2::from_columns(&[jx, jy]);
            match j.try_inverse() {
                Some(inv) => p -= inv * r,
                None => break,
            }
        }
        p
    }

    /// The undistorted ("ideal") pixel seen at a pixel: where a distortion-free camera with
    /// the same matrix would see the same ray.
    pub fn ideal(&self, pixel: Point2<f64>) -> Point2<f64> {
        let n = self.normalise(pixel);
        Point2::new(self.fx * n.x + self.cx, self.fy * n.y + self.cy)
    }

    /// The pixel of the image where an ideal pixel lies: the inverse of [`Camera::ideal`]
    /// (distortion applied).
    pub fn from_ideal(&self, ideal: Point2<f64>) -> Point2<f64> {
        self.to_pixel(Vector2::new(
            (ideal.x - self.cx) / self.fx,
            (ideal.y - self.cy) / self.fy,
        ))
    }

    /// The camera matrix as a 3x3 OpenCV matrix.
    pub fn matrix_mat(&self) -> Result<Mat> {
        Mat::from_slice_2d(&[
            [self.fx, 0.0, self.cx],
            [0.0, self.fy, self.cy],
            [0.0, 0.0, 1.0],
        ])
        .map_err(cv("camera matrix"))
    }

    /// The distortion coefficients as an OpenCV row.
    pub fn dist_mat(&self) -> Result<Mat> {
        Mat::from_slice_2d(&[&self.dist[..self.n_dist]]).map_err(cv("distortion coefficients"))
    }

    /// A camera from its matrix (9 numbers, row-major: `[fx 0 cx; 0 fy cy; 0 0 1]`) and
    /// distortion coefficients; `path` names the file in messages. Focal lengths must be
    /// finite and positive.
    pub fn from_matrix(path: &str, k: &[f64], dist: &[f64]) -> Result<Camera> {
        let bad = |key: &str, msg: String| Error::input(Location::file(path).at_field(key), msg);
        let &[fx, skew, cx, r10, fy, cy, r20, r21, r22] = k else {
            return Err(bad(
                "camera_matrix",
                format!("{} numbers: expected 9", k.len()),
            ));
        };
        if !(fx > 0.0 && fy > 0.0 && fx.is_finite() && fy.is_finite())
            || !(cx.is_finite() && cy.is_finite() && skew.is_finite())
            || [r10, r20, r21, r22] != [0.0, 0.0, 0.0, 1.0]
        {
            return Err(bad(
                "camera_matrix",
                format!(
                    "expected [fx 0 cx; 0 fy cy; 0 0 1] with finite fx, fy > 0, found fx {fx}, fy {fy}"
                ),
            ));
        }
        Camera::pinhole(0, 0, fx, fy, cx, cy)
            .with_distortion(dist)
            .map_err(|e| match e {
                Error::Input { message, .. } => bad("distortion_coefficients", message),
                e => e,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Camera {
        Camera::pinhole(1280, 1024, 2083.0, 2083.0, 640.0, 512.0)
            .with_distortion(&[-0.08, 0.05, 0.0005, -0.0003, 0.0])
            .unwrap()
    }

    #[test]
    fn normalise_inverts_to_pixel() {
        let c = paper();
        for &(u, v) in &[(0.0, 0.0), (1279.0, 1023.0), (640.0, 100.0), (3.5, 900.25)] {
            let p = Point2::new(u, v);
            let back = c.to_pixel(c.normalise(p));
            assert!((back - p).norm() < 1e-9, "{p} -> {back}");
        }
    }

    #[test]
    fn matches_opencv_projection() {
        let c = paper();
        let pts = opencv::core::Vector::<opencv::core::Point3d>::from_iter([
            opencv::core::Point3d::new(0.7, -0.4, 2.0),
            opencv::core::Point3d::new(-1.1, 0.9, 4.5),
        ]);
        let zero = Mat::from_slice(&[0.0f64, 0.0, 0.0]).unwrap();
        let mut out = opencv::core::Vector::<opencv::core::Point2d>::new();
        opencv::calib3d::project_points_def(
            &pts,
            &zero,
            &zero,
            &c.matrix_mat().unwrap(),
            &c.dist_mat().unwrap(),
            &mut out,
        )
        .unwrap();
        for (p, o) in pts.iter().zip(out.iter()) {
            let ours = c.project(&Point3::new(p.x, p.y, p.z)).unwrap();
            assert!((ours.x - o.x).abs() < 1e-9 && (ours.y - o.y).abs() < 1e-9);
        }
    }

    #[test]
    fn reads_opencv_camera_files() {
        let c = Camera::load("data/real/tutorial_camera_params.yml").unwrap();
        assert_eq!((c.fx, c.cy, c.n_dist, c.size), (628.158, 260.908, 5, None));
        assert_eq!(
            c.dist[..5],
            [0.0995485, -0.206384, 0.00754589, 0.00336531, 0.0]
        );
        let e = c.require_size().unwrap_err().to_string();
        assert!(e.contains("no image size"), "{e}");
    }

    #[test]
    fn yaml_round_trips() {
        let c = paper();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("cam.yml");
        let p = p.to_str().unwrap();
        c.save(p, &["rms_px: 0.1".into()]).unwrap();
        assert_eq!(Camera::load(p).unwrap(), c);
        std::fs::write(p, "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [1., 0., 0., 1.]\n").unwrap();
        let e = Camera::load(p).unwrap_err().to_string();
        assert!(
            e.contains("'camera_matrix': 2 x 2 matrix: expected 3 x 3"),
            "{e}"
        );
        let k = "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [9., 0., 5., 0., 9., 4., 0., 0., 1.]\n";
        std::fs::write(p, format!("%YAML:1.0\n{k}distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n   data: [0., 0., 0.]\n")).unwrap();
        let e = Camera::load(p).unwrap_err().to_string();
        assert!(
            e.contains("'distortion_coefficients': 3 coefficients: expected 4, 5 or 8"),
            "{e}"
        );
        std::fs::write(p, format!("%YAML:1.0\n{k}")).unwrap();
        let e = Camera::load(p).unwrap_err().to_string();
        assert!(e.contains("'distortion_coefficients': missing"), "{e}");
    }
}
