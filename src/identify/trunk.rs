//! The trunk rectangle through the four proximal joint centres (Sec. 4.3).

use super::*;

/// The least-squares rectangle through four corner points.
#[derive(Debug, Clone, PartialEq)]
pub struct Rectangle {
    /// Centre (the centroid) (m).
    pub centre: Vector3<f64>,
    /// Columns: x (from the left corners 1, 4 to the right ones 2, 3), y (from the rear corners
    /// 3, 4 to the front ones 1, 2), z = x cross y.
    pub rotation: Rotation3<f64>,
    /// Side along y (m): the trunk length lt.
    pub length: f64,
    /// Side along x (m): the trunk breadth dt.
    pub breadth: f64,
    /// Distance of each corner from its fitted corner (m).
    pub residuals: [f64; 4],
    /// Signed distance of each corner from the rectangle's plane (m).
    pub out_of_plane: [f64; 4],
}

impl Rectangle {
    /// The rectangle's frame (centre, x right, y forward, z up) as a pose.
    pub fn frame(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.centre),
            UnitQuaternion::from_rotation_matrix(&self.rotation),
        )
    }

    /// RMS of the corner residuals (m).
    pub fn rms(&self) -> f64 {
        (self.residuals.iter().map(|r| r * r).sum::<f64>() / 4.0).sqrt()
    }
}

/// Corner signs (x, y) of legs 1 (front left), 2 (front right), 3 (rear right), 4 (rear left).
pub(super) const CORNERS: [(f64, f64); 4] = [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)];

/// Fits the rectangle (centre, rotation, sides) minimising the squared corner distances to the
/// four points, given in the order front left, front right, rear right, rear left.
pub fn fit_rectangle(p: &[Vector3<f64>; 4]) -> Result<Rectangle> {
    let centre = p.iter().sum::<Vector3<f64>>() / 4.0;
    let d: Vec<Vector3<f64>> = p.iter().map(|q| q - centre).collect();
    // Start: sides from the midpoints of opposite sides.
    let ys = 0.5 * ((d[0] + d[1]) - (d[2] + d[3]));
    let xs = 0.5 * ((d[1] + d[2]) - (d[0] + d[3]));
    let (mut length, mut breadth) = (ys.norm(), xs.norm());
    let scale = d.iter().map(|v| v.norm()).fold(0.0, f64::max);
    if length <= 1e-9 * (1.0 + scale) || breadth <= 1e-9 * (1.0 + scale) {
        return Err(Error::geometry(format!(
            "the four corners do not span a rectangle: sides {length:.3e} m and {breadth:.3e} m"
        )));
    }
    let mut rotation = Rotation3::identity();
    for _ in 0..100 {
        let m: Matrix3<f64> = (0..4)
            .map(|k| {
                let c = Vector3::new(
                    CORNERS[k].0 * 0.5 * breadth,
                    CORNERS[k].1 * 0.5 * length,
                    0.0,
                );
                d[k] * c.transpose()
            })
            .sum();
        // Planar corners: complete the rank-2 correlation with x cross y.
        let svd = m.svd(true, true);
        let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
            return Err(Error::geometry("the rectangle fit failed (SVD)"));
        };
        let mut r = u * vt;
        if r.determinant() < 0.0 {
            let mut u = u;
            let k = (0..3)
                .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
                .unwrap_or(2);
            u.column_mut(k).neg_mut();
            r = u * vt;
        }
        rotation = Rotation3::from_matrix_unchecked(r);
        let local: Vec<Vector3<f64>> = d.iter().map(|v| rotation.inverse() * v).collect();
        let b = 0.5 * (0..4).map(|k| CORNERS[k].0 * local[k].x).sum::<f64>();
        let l = 0.5 * (0..4).map(|k| CORNERS[k].1 * local[k].y).sum::<f64>();
        let done = (b - breadth).abs() < 1e-15 * scale && (l - length).abs() < 1e-15 * scale;
        (breadth, length) = (b, l);
        if done {
            break;
        }
    }
    if length <= 0.0 || breadth <= 0.0 {
        return Err(Error::geometry(
            "the corners are not in the order front left, front right, rear right, rear left (legs 1, 2, 3, 4)",
        ));
    }
    let mut residuals = [0.0; 4];
    let mut out_of_plane = [0.0; 4];
    for k in 0..4 {
        let c = Vector3::new(
            CORNERS[k].0 * 0.5 * breadth,
            CORNERS[k].1 * 0.5 * length,
            0.0,
        );
        residuals[k] = (d[k] - rotation * c).norm();
        out_of_plane[k] = (rotation.inverse() * d[k]).z;
    }
    Ok(Rectangle {
        centre,
        rotation,
        length,
        breadth,
        residuals,
        out_of_plane,
    })
}

impl Rectangle {
    /// The fit as a `tarantula-trunk/1` report.
    pub fn to_json(&self) -> Value {
        let m = self.rotation.matrix();
        serde_json::json!({
            "format": "tarantula-trunk/1",
            "length_m": self.length,
            "breadth_m": self.breadth,
            "centre_m": self.centre.as_slice(),
            "rotation": (0..3).map(|i| (0..3).map(|j| m[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "residuals_m": self.residuals,
            "rms_residual_m": self.rms(),
            "out_of_plane_m": self.out_of_plane,
            "corners": "legs 1, 2, 3, 4 = front left, front right, rear right, rear left; x right, y forward, z = x cross y",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_trunk_rectangle() {
        let j = [
            Vector3::new(-0.7038, -1.8386, 0.1208),
            Vector3::new(-0.8728, -1.8400, 0.1219),
            Vector3::new(-0.8693, -2.1265, 0.1205),
            Vector3::new(-0.6994, -2.1242, 0.1205),
        ];
        let r = fit_rectangle(&j).unwrap();
        assert!((r.length - 0.28608).abs() < 5e-6, "{}", r.length);
        assert!((r.breadth - 0.16946).abs() < 5e-6, "{}", r.breadth);
        assert!(r.rms() < 3e-3);
    }

    #[test]
    fn exact_rectangle_is_recovered() {
        let rot = Rotation3::from_euler_angles(0.3, -0.2, 1.1);
        let c = Vector3::new(1.0, 2.0, 3.0);
        let p = CORNERS.map(|(sx, sy)| c + rot * Vector3::new(sx * 0.1, sy * 0.25, 0.0));
        let r = fit_rectangle(&p).unwrap();
        assert!((r.length - 0.5).abs() < 1e-12 && (r.breadth - 0.2).abs() < 1e-12);
        assert!((r.rotation.matrix() - rot.matrix()).amax() < 1e-12);
        let swapped = [p[0], p[2], p[1], p[3]];
        assert!(fit_rectangle(&swapped).is_err());
    }
}
