//! Marker corners on real photographs, scored against an independent truth: OpenCV's ChArUco
//! photos img_00..03 (5 x 7 squares of 40 mm, 20 mm DICT_6X6_250 markers). The camera is
//! calibrated from the board's chessboard saddle corners, each photo's board pose is solved
//! from them, and the board model (OpenCV's own layout) then predicts every marker corner.
//! The edge-fitted corners are compared with those predictions, beside cornerSubPix's. And
//! on OpenCV's tutorial photos every detected marker gets edge-fitted corners.

use opencv::core::{Mat, Point2d, Point3d, Vector};
use opencv::prelude::*;
use tarantula_vision::calibrate::{self, Board, BoardDetector};
use tarantula_vision::camera::Camera;
use tarantula_vision::image::Gray;
use tarantula_vision::markers::code;
use tarantula_vision::markers::detect::{self, Detection, Detector, Refinement};
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::markers::placement::{self, Placement};

#[test]
fn edge_corners_on_the_charuco_photos_against_the_board_model() {
    let dict = Dictionary::load("DICT_6X6_250").unwrap();
    let spec = Board::Charuco {
        squares_x: 5,
        squares_y: 7,
        square: 0.04,
        marker: 0.02,
        dictionary: dict.clone(),
    };
    let finder = BoardDetector::new(&spec).unwrap();
    let images: Vec<Gray> = (0..4)
        .map(|i| Gray::read(&format!("data/real/img_0{i}.jpg")).unwrap())
        .collect();
    let views: Vec<_> = images.iter().map(|g| finder.find(g).unwrap()).collect();
    let cam = calibrate::calibrate(views.clone(), (640, 480), &Default::default())
        .unwrap()
        .camera;
    let board =
        opencv::aruco::CharucoBoard::create(5, 7, 0.04, 0.02, &dict.to_opencv().unwrap()).unwrap();
    let (model, ids) = (board.obj_points(), board.ids());
    let detector = Detector::new(&dict, Refinement::None).unwrap();
    let cells = dict.bits() + 2;
    let (mut edge_sq, mut subpix_sq, mut n, mut edge_fitted) = (0.0, 0.0, 0, 0);
    for (img, view) in images.iter().zip(&views) {
        let view = view.as_ref().unwrap();
        let object: Vector<Point3d> = view
            .object
            .iter()
            .map(|p| Point3d::new(p.x, p.y, p.z))
            .collect();
        let pixels: Vector<Point2d> = view.image.iter().map(|p| Point2d::new(p.x, p.y)).collect();
        let (mut r, mut t) = (Mat::default(), Mat::default());
        assert!(
            opencv::calib3d::solve_pnp(
                &object,
                &pixels,
                &cam.matrix_mat().unwrap(),
                &cam.dist_mat().unwrap(),
                &mut r,
                &mut t,
                false,
                opencv::calib3d::SOLVEPNP_ITERATIVE,
            )
            .unwrap()
        );
        let rv: Vec<f64> = r.data_typed::<f64>().unwrap().to_vec();
        let tv: Vec<f64> = t.data_typed::<f64>().unwrap().to_vec();
        let pose = nalgebra::Isometry3::new(
            nalgebra::Vector3::new(tv[0], tv[1], tv[2]),
            nalgebra::Vector3::new(rv[0], rv[1], rv[2]),
        );
        let found = detector.detect(img).unwrap();
        // every marker of the board, on each of the four photographs
        assert_eq!(found.len(), ids.len(), "markers found");
        for d in &found {
            let k = ids
                .iter()
                .position(|i| i == d.id as i32)
                .expect("a board id");
            let truth: Vec<nalgebra::Point2<f64>> = model
                .get(k)
                .unwrap()
                .iter()
                .map(|p| {
                    let q = pose
                        * nalgebra::Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z));
                    cam.project(&q).unwrap()
                })
                .collect();
            let placed = placement::place(img, &cam, d, cells, Some(&Default::default())).unwrap();
            edge_fitted += usize::from(placed.placement == Placement::Edges);
            let edges = placed.pixels(&cam);
            let win = detect::subpix_window(&d.corners, cells, 5);
            let sub = detect::subpix(&img.as_mat().unwrap(), &d.corners, win).unwrap();
            for c in 0..4 {
                edge_sq += (edges[c] - truth[c]).norm_squared();
                subpix_sq += (sub[c] - truth[c]).norm_squared();
                n += 1;
            }
        }
    }
    let edge = (edge_sq / n as f64).sqrt();
    let subpix = (subpix_sq / n as f64).sqrt();
    eprintln!(
        "{} corners of {} markers ({edge_fitted} edge-fitted): edges {edge:.3} px RMS, cornerSubPix {subpix:.3} px RMS",
        n,
        n / 4
    );
    // Measured: every marker edge-fitted, edges 0.51 px RMS, cornerSubPix 0.87 px (OpenCV
    // 5.1's own SUBPIX corners were found 0.87 px from such predictions).
    assert_eq!(edge_fitted, n / 4, "markers edge-fitted");
    assert!(edge < 0.6, "edges {edge} px, cornerSubPix {subpix} px");
    assert!(
        edge < 0.7 * subpix,
        "edges {edge} px, cornerSubPix {subpix} px"
    );
}

/// A photograph, its dictionary, a camera whose ideal pixels are the image's (no camera file,
/// as `track detect` runs) and OpenCV's detections of its markers.
fn photo(file: &str, dict: &str) -> (Dictionary, Gray, Camera, Vec<Detection>) {
    let dict = Dictionary::load(dict).unwrap();
    let img = Gray::read(file).unwrap();
    let cam = Camera::pinhole(img.width as u32, img.height as u32, 1.0, 1.0, 0.0, 0.0);
    let found = Detector::new(&dict, Refinement::None)
        .unwrap()
        .detect(&img)
        .unwrap();
    (dict, img, cam, found)
}

/// Every marker OpenCV's detector finds on the tutorial photographs gets edge-fitted corners
/// (none falls back to cornerSubPix), without a camera file as `track detect` runs.
#[test]
fn every_marker_on_the_tutorial_photos_is_edge_fitted() {
    for (file, dict, markers) in [
        ("data/real/choriginal.jpg", "DICT_6X6_250", 17),
        ("data/real/chocclusion_original.jpg", "DICT_6X6_250", 13),
        (
            "data/real/gboriginal.png",
            "data/real/tutorial_dict.yml",
            35,
        ),
    ] {
        let (dict, img, cam, found) = photo(file, dict);
        assert_eq!(found.len(), markers, "{file}");
        let placements: Vec<Placement> = found
            .iter()
            .map(|d| {
                placement::place(&img, &cam, d, dict.bits() + 2, Some(&Default::default()))
                    .unwrap()
                    .placement
            })
            .collect();
        let fallback = placements
            .iter()
            .filter(|p| **p == Placement::Subpix)
            .count();
        assert_eq!(
            fallback, 0,
            "{file}: {fallback} of {markers} by cornerSubPix"
        );
    }
}

/// On every real photograph, each marker OpenCV's detector finds reads back its own code at
/// its edge-fitted corners (what following a predicted marker takes it by) and not the next
/// id's; and fitted from corners a pixel off, as a prediction may be, it has the same corners.
#[test]
fn every_marker_on_the_real_photos_reads_back_its_code() {
    let mut checked = 0;
    for (file, dict) in [
        ("data/real/choriginal.jpg", "DICT_6X6_250"),
        ("data/real/chocclusion_original.jpg", "DICT_6X6_250"),
        ("data/real/gboriginal.png", "data/real/tutorial_dict.yml"),
        ("data/real/img_00.jpg", "DICT_6X6_250"),
        ("data/real/img_01.jpg", "DICT_6X6_250"),
        ("data/real/img_02.jpg", "DICT_6X6_250"),
        ("data/real/img_03.jpg", "DICT_6X6_250"),
    ] {
        let (dict, img, cam, found) = photo(file, dict);
        let edges = tarantula_vision::markers::corners::EdgeOptions::default();
        let cells = dict.bits() + 2;
        for d in &found {
            let at = format!("{file}, marker {}", d.id);
            let placed = placement::place(&img, &cam, d, cells, Some(&edges)).unwrap();
            assert_eq!(placed.placement, Placement::Edges, "{at}");
            let reads = |corners: &[nalgebra::Point2<f64>; 4], id: u32| {
                code::shows_marker(&img, &cam, corners, &dict, id, edges.min_contrast)
            };
            assert!(reads(&placed.ideal, d.id), "{at}");
            let other = (d.id + 1) % dict.len() as u32;
            assert!(!reads(&placed.ideal, other), "{at}: read as {other}");
            let off = d.corners.map(|c| c + nalgebra::Vector2::new(0.8, -0.4));
            let again = tarantula_vision::markers::corners::refine(&img, &cam, &off, cells, &edges)
                .expect(&at);
            let moved = again
                .ideal
                .iter()
                .zip(&placed.ideal)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            // 0.05 px for all but img_02's id 0 (21 x 16 px, cells of 2.6 px): 0.068 px
            assert!(moved < 0.07, "{at}: {moved} px");
            assert!(reads(&again.ideal, d.id), "{at}");
            checked += 1;
        }
    }
    // 17 + 13 + 35 tutorial markers and 68 on the ChArUco photos, as OpenCV 5.1 finds them
    assert_eq!(checked, 133, "markers");
}

/// Every marker OpenCV 5.1's detector finds on the real photographs is found, and nothing
/// else: the ids it gives (`scripts/vision_opencv_ids.py`, OpenCV 5.1.0, default parameters).
/// `img_02.jpg`'s id 0, 21 x 16 px, whose contour OpenCV 4.6 finds but whose bits it misreads,
/// is found by the second look at the candidates OpenCV 4.6 rejects.
/// The real photographs, their dictionaries and the ids OpenCV 5.1 finds on them
/// (`scripts/vision_opencv_ids.py`).
fn opencv_5_ids() -> [(&'static str, &'static str, Vec<u32>); 7] {
    let all = |n: u32| (0..n).collect::<Vec<u32>>();
    [
        ("data/real/choriginal.jpg", "DICT_6X6_250", all(17)),
        (
            "data/real/chocclusion_original.jpg",
            "DICT_6X6_250",
            vec![0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 15],
        ),
        (
            "data/real/gboriginal.png",
            "data/real/tutorial_dict.yml",
            all(35),
        ),
        ("data/real/img_00.jpg", "DICT_6X6_250", all(17)),
        ("data/real/img_01.jpg", "DICT_6X6_250", all(17)),
        ("data/real/img_02.jpg", "DICT_6X6_250", all(17)),
        ("data/real/img_03.jpg", "DICT_6X6_250", all(17)),
    ]
}

/// The half-resolution search on the real photographs: exactly the markers of the full
/// image's search and OpenCV 5.1's ids, corners within 2.5 px of the full search's (the edge
/// fit starts from either). Markers of cells under 4.5 px (all the photos' markers but
/// `singlemarkersoriginal.jpg`'s) send it to the full image: at half resolution it missed one
/// of each ChArUco photo's 17, two of `chocclusion_original.jpg`'s 13 and five of
/// `gboriginal.png`'s 35.
#[test]
fn the_half_resolution_search_finds_every_marker_on_the_real_photos() {
    let mut all = opencv_5_ids().to_vec();
    all.push((
        "data/real/singlemarkersoriginal.jpg",
        "DICT_6X6_250",
        vec![23, 40, 62, 98, 124, 203],
    ));
    for (file, dict, ids) in all {
        let (dict, img, _, full) = photo(file, dict);
        let half = Detector::new(&dict, Refinement::None)
            .unwrap()
            .detect_decimated(&img)
            .unwrap();
        let got = |d: &[Detection]| d.iter().map(|d| d.id).collect::<Vec<u32>>();
        assert_eq!(got(&half), ids, "{file}");
        assert_eq!(got(&full), ids, "{file}");
        for (a, b) in half.iter().zip(&full) {
            for (p, q) in a.corners.iter().zip(&b.corners) {
                assert!((p - q).norm() < 2.5, "{file}: {a:?} {b:?}");
            }
        }
    }
}

#[test]
fn every_marker_opencv_5_finds_on_the_real_photos_is_found() {
    for (file, dict, ids) in opencv_5_ids() {
        let (_, _, _, found) = photo(file, dict);
        let got: Vec<u32> = found.iter().map(|d| d.id).collect();
        assert_eq!(got, ids, "{file}");
    }
    // img_02's id 0 where OpenCV 5.1 puts it: (260, 83), (281, 84), (280, 100), (259, 99)
    let (_, _, _, found) = photo("data/real/img_02.jpg", "DICT_6X6_250");
    let expected = [(260.0, 83.0), (281.0, 84.0), (280.0, 100.0), (259.0, 99.0)];
    for (c, e) in found[0].corners.iter().zip(expected) {
        assert!(
            (c.x - e.0).abs() < 1.5 && (c.y - e.1).abs() < 1.5,
            "{c} vs {e:?}"
        );
    }
}
