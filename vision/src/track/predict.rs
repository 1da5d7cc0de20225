//! Where each mapped marker should appear in the next frame: the camera pose extrapolated at
//! constant velocity from the last located frames, every marker's corners projected through
//! it, and a search region around each marker that faces the camera and falls in the image.

use crate::camera::Camera;
use crate::map::marker_map::MarkerMap;
pub use crate::markers::detect::{Region, SEARCH_MARGIN_PX, SEARCH_MARGIN_SIDES};
use nalgebra::{Isometry3, Point2};

/// The pose of the next frame (camera -> world) at constant velocity: the motion from
/// `before` to `last` (consecutive frames) repeated; `last` itself without `before`.
pub fn extrapolate(last: &Isometry3<f64>, before: Option<&Isometry3<f64>>) -> Isometry3<f64> {
    match before {
        Some(b) => last * (b.inverse() * last),
        None => *last,
    }
}

/// The search regions of every mapped marker seen from `world_from_camera` in a `width` x
/// `height` image: markers in front of the camera and facing it, their corners' bounding
/// box grown by [`SEARCH_MARGIN_SIDES`] sides and [`SEARCH_MARGIN_PX`], clipped to the image;
/// markers whose region leaves no marker-sized part of the image are skipped.
pub fn regions(
    camera: &Camera,
    map: &MarkerMap,
    world_from_camera: &Isometry3<f64>,
    width: usize,
    height: usize,
) -> Vec<Region> {
    let eye = world_from_camera.translation.vector;
    map.markers
        .iter()
        .filter_map(|m| {
            let pose = m.pose();
            let facing =
                (eye - pose.translation.vector).dot(&(pose.rotation * nalgebra::Vector3::z()));
            if facing <= 0.0 {
                return None;
            }
            let world = m.corners();
            let mut corners = [Point2::origin(); 4];
            for (c, w) in corners.iter_mut().zip(&world) {
                *c = camera.project(&world_from_camera.inverse_transform_point(w))?;
            }
            Region::around(m.id, corners, width, height)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::marker_map;
    use crate::render;
    use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};

    #[test]
    fn constant_velocity_repeats_the_last_motion() {
        let a = Isometry3::from_parts(
            Translation3::new(0.1, 0.2, 3.0),
            UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
        );
        let step = Isometry3::from_parts(
            Translation3::new(0.02, -0.01, 0.005),
            UnitQuaternion::from_euler_angles(0.01, 0.02, -0.015),
        );
        let b = a * step;
        let c = extrapolate(&b, Some(&a));
        let want = b * step;
        assert!((c.translation.vector - want.translation.vector).norm() < 1e-12);
        assert!(c.rotation.angle_to(&want.rotation) < 1e-12);
        assert_eq!(extrapolate(&b, None), b);
    }

    #[test]
    fn regions_hold_the_markers_in_view_and_only_them() {
        let camera = render::paper_camera();
        let wall = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 1.0),
            marker_map::facing(-Vector3::y()),
        );
        let mut map = marker_map::MarkerMap::new("ARUCO_MIP_36H12", 0.0992);
        map.markers = marker_map::grid(0, 3, 2, 0.0992, 0.5, &wall);
        // looking at the wall's right column from 4.5 m: the left column is out of view
        let eye = render::look_at(
            Point3::new(1.2, -4.5, 1.0),
            Point3::new(1.2, 0.0, 1.0),
            Vector3::z(),
        )
        .unwrap();
        let found = regions(&camera, &map, &eye, 1280, 1024);
        let ids: Vec<u32> = found.iter().map(|r| r.id).collect();
        assert_eq!(ids, [1, 2, 4, 5]);
        for r in &found {
            // 99.2 mm at about 4.5 m with f = 2083 px
            assert!((r.side_px - 0.0992 * 2083.0 / 4.5).abs() < 3.0, "{r:?}");
            for c in &r.corners {
                let margin = SEARCH_MARGIN_SIDES * r.side_px;
                assert!(c.x - f64::from(r.x) >= margin - 1.0, "{r:?}");
                assert!(f64::from(r.x + r.width) - c.x >= margin - 1.0, "{r:?}");
                assert!(c.y - f64::from(r.y) >= margin - 1.0);
                assert!(f64::from(r.y + r.height) - c.y >= margin - 1.0);
            }
            assert!(r.x >= 0 && r.y >= 0 && r.x + r.width <= 1280 && r.y + r.height <= 1024);
        }
        // from behind the wall nothing faces the camera
        let behind = render::look_at(
            Point3::new(0.0, 4.5, 1.0),
            Point3::new(0.0, 0.0, 1.0),
            Vector3::z(),
        )
        .unwrap();
        assert!(regions(&camera, &map, &behind, 1280, 1024).is_empty());
    }
}
