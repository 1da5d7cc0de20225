//! Calibration parameters, not only the RMS: the real ChArUco photos against OpenCV's own
//! calibration of them, and the rendered chessboard views against the camera they were
//! rendered with, distortion included; `track calibrate`'s reasons for each view it leaves
//! out, and `--reject-px`.

use crate::support::{data, rows, run, s, track};
use std::path::Path;
use tarantula_vision::camera::Camera;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data");
const CAMERA: &str = data!("paper_camera.yml");

/// Pixel displacement (u, v) that the 5-coefficient Brown-Conrady model (k1, k2, p1, p2, k3)
/// of focal lengths `f` applies at the normalised image point (x, y).
fn displacement(f: (f64, f64), d: &[f64], x: f64, y: f64) -> (f64, f64) {
    let r2 = x * x + y * y;
    let radial = d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
    let dx = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
    let dy = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
    (f.0 * dx, f.1 * dy)
}

/// Largest difference (px) between two distortion models over a grid of normalised points
/// within the rectangle `x` by `y` and the radius `r`.
fn field_difference(
    a: (f64, f64),
    da: &[f64],
    b: (f64, f64),
    db: &[f64],
    x: (f64, f64),
    y: (f64, f64),
    r: f64,
) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..=20 {
        for j in 0..=20 {
            let px = x.0 + (x.1 - x.0) * f64::from(i) / 20.0;
            let py = y.0 + (y.1 - y.0) * f64::from(j) / 20.0;
            if px.hypot(py) > r {
                continue;
            }
            let (ua, va) = displacement(a, da, px, py);
            let (ub, vb) = displacement(b, db, px, py);
            worst = worst.max((ua - ub).abs()).max((va - vb).abs());
        }
    }
    worst
}

#[test]
fn real_charuco_photos_agree_with_opencvs_own_calibration() {
    // OpenCV 5.1.0 (opencv-contrib-python-headless), run once on the same four photos:
    //   board = cv2.aruco.CharucoBoard((5, 7), 0.040, 0.020, DICT_6X6_250)
    //   cv2.aruco.CharucoDetector(board).detectBoard(gray) -> board.matchImagePoints
    //   cv2.calibrateCameraExtended(obj, img, (640, 480), None, None, flags=0,
    //       criteria=(COUNT + EPS, 100, DBL_EPSILON))
    // gave 24 corners per view, RMS 0.18776 px, and these values with their standard
    // deviations (stdDeviationsIntrinsics):
    let fx = 457.294855891; // +- 15.8
    let fy = 461.3161185882; // +- 15.0
    let cx = 317.2166447085; // +- 1.24
    let cy = 275.60873587; // +- 11.4
    let dist = [
        1.2013955950e-01,  // k1 +- 0.041
        -1.1008681308e+00, // k2 +- 0.56
        3.3591850317e-04,  // p1 +- 0.0015
        -1.0053661950e-03, // p2 +- 0.0011
        3.1026278163e+00,  // k3 +- 2.08
    ];
    let sigma = [0.041, 0.56, 0.0015, 0.0011, 2.08];
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("real.yml");
    track(&[])
        .args([
            "calibrate",
            "--charuco",
            "5x7",
            "--square-mm",
            "40",
            "--marker-mm",
            "20",
        ])
        .args((0..4).map(|i| format!("{DATA}/real/img_0{i}.jpg")))
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let c = Camera::load(out.to_str().unwrap()).unwrap();
    assert_eq!(c.size, Some((640, 480)));
    // The same data and model, corners found by another OpenCV version: the focal lengths
    // agree to 0.5 % (they differ by 1 % from each other), the principal point to 2 px.
    assert!((c.fx / fx - 1.0).abs() < 0.005, "fx {} vs {fx}", c.fx);
    assert!((c.fy / fy - 1.0).abs() < 0.005, "fy {} vs {fy}", c.fy);
    assert!((c.cx - cx).abs() < 2.0 && (c.cy - cy).abs() < 2.0, "{c:?}");
    assert_eq!(c.n_dist, 5);
    for k in 0..5 {
        assert!(
            (c.dist[k] - dist[k]).abs() < sigma[k],
            "coefficient {k}: {} vs {} +- {}",
            c.dist[k],
            dist[k],
            sigma[k]
        );
    }
    // Where the board was seen (ChArUco corners at x 183..455 px, y 81..373 px: normalised
    // x -0.30..0.30, y -0.42..0.21, radius up to 0.44) the two distortions move a point alike
    // to 0.3 px (the distortion there reaches 0.7 px).
    let d = field_difference(
        (c.fx, c.fy),
        &c.dist[..5],
        (fx, fy),
        &dist,
        (-0.30, 0.30),
        (-0.42, 0.21),
        0.44,
    );
    assert!(d < 0.3, "distortion fields differ by {d} px");
}

#[test]
fn rendered_chessboard_views_give_back_the_distortion() {
    let truth_file = format!("{DATA}/paper_camera.yml");
    let dir = tempfile::tempdir().unwrap();
    let views = dir.path().join("views");
    track(&[])
        .args([
            "render",
            "-c",
            &truth_file,
            "--chessboard",
            "9x6",
            "--square-mm",
            "7.8",
        ])
        .args([
            "-p",
            &format!("{DATA}/synthetic/chessboard_views.csv"),
            "-q",
            "-o",
        ])
        .arg(&views)
        .assert()
        .success();
    let out = dir.path().join("cam.yml");
    track(&[])
        .arg("calibrate")
        .arg(&views)
        .args(["--chessboard", "9x6", "--square-mm", "7.8", "-q", "-o"])
        .arg(&out)
        .assert()
        .success();
    let got = Camera::load(out.to_str().unwrap()).unwrap();
    let truth = Camera::load(&truth_file).unwrap();
    // k1 = -0.08, p1 = 4e-4, p2 = -3e-4 in the file come back to 0.005, 5e-5, 5e-5; k2 = 0.12
    // and k3 = 0 trade against each other over a field this narrow (0.17 and -0.44 here) and
    // are checked through the displacement they give together.
    for (k, tol) in [(0, 0.005), (2, 5e-5), (3, 5e-5)] {
        assert!(
            (got.dist[k] - truth.dist[k]).abs() < tol,
            "coefficient {k}: {} vs {}",
            got.dist[k],
            truth.dist[k]
        );
    }
    // Within 625 px of the centre (normalised radius 0.3: all of the 1280 x 1024 image but its
    // corners, where the views put few board points) the recovered distortion moves points as
    // the true one does, to 0.1 px (the distortion there reaches 4 px).
    let d = field_difference(
        (got.fx, got.fy),
        &got.dist[..5],
        (truth.fx, truth.fy),
        &truth.dist[..5],
        (-0.31, 0.31),
        (-0.25, 0.25),
        0.3,
    );
    assert!(d < 0.1, "distortion fields differ by {d} px");
}

/// A camera file like the paper's with another focal length.
fn camera_with_focal(dir: &Path, f: f64) -> String {
    let text = std::fs::read_to_string(CAMERA).unwrap();
    let changed = text
        .replace("[ 2083., 0.,", &format!("[ {f}, 0.,"))
        .replace("0., 2083.,", &format!("0., {f},"));
    assert_ne!(changed, text);
    let path = dir.join(format!("camera-{f}.yml"));
    std::fs::write(&path, changed).unwrap();
    s(&path).to_string()
}

#[test]
fn calibrate_names_why_each_view_was_left_out() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let render = |camera: &str, poses: &Path, out: &Path, extra: &[&str]| {
        run(track(&[
            "render",
            "-c",
            camera,
            "--chessboard",
            "9x6",
            "--square-mm",
            "7.8",
            "-p",
            s(poses),
            "-o",
            s(out),
            "-q",
        ])
        .args(extra))
    };
    let views = d.join("views");
    render(
        CAMERA,
        Path::new(data!("synthetic/chessboard_views.csv")),
        &views,
        &[],
    );
    // one view by a camera whose focal length is 20 % longer: it cannot fit the others' camera
    let first: Vec<&str> = include_str!("../../../data/synthetic/chessboard_views.csv")
        .lines()
        .take(2)
        .collect();
    let one = d.join("one.csv");
    std::fs::write(&one, first.join("\n") + "\n").unwrap();
    render(&camera_with_focal(d, 2500.0), &one, &d.join("odd"), &[]);
    std::fs::copy(d.join("odd/frame_000000.png"), views.join("odd.png")).unwrap();
    // one with the board behind the camera, and a photograph of another size
    let away = d.join("away.csv");
    std::fs::write(&away, "frame,x_m,y_m,z_m,qw,qx,qy,qz\n0,0,0,1,1,0,0,0\n").unwrap();
    // (without noise: OpenCV's chessboard search takes minutes on a noisy empty image)
    render(CAMERA, &away, &d.join("away"), &["--noise", "0"]);
    std::fs::copy(d.join("away/frame_000000.png"), views.join("empty.png")).unwrap();
    std::fs::copy(data!("real/img_00.jpg"), views.join("small.jpg")).unwrap();
    let calibrate = |extra: &[&str]| {
        let report = d.join("views.csv");
        let said = run(track(&[
            "calibrate",
            s(&views),
            "--chessboard",
            "9x6",
            "--square-mm",
            "7.8",
            "-o",
            s(&d.join("cam.yml")),
            "--report",
            s(&report),
        ])
        .args(extra));
        let by_name = rows(&report)
            .into_iter()
            .map(|r| {
                let name = Path::new(&r["view"])
                    .file_name()
                    .unwrap()
                    .to_string_lossy()
                    .to_string();
                (name, r)
            })
            .collect::<std::collections::HashMap<_, _>>();
        (said, by_name)
    };
    let (said, report) = calibrate(&[]);
    assert_eq!(report.len(), 18);
    assert!(said.contains("15 of 18 views used"), "{said}");
    let reason = |name: &str| {
        (
            report[name]["status"].as_str(),
            report[name]["reason"].clone(),
        )
    };
    assert_eq!(reason("empty.png").0, "rejected");
    assert!(
        reason("empty.png").1.contains("no 9x6 chessboard found"),
        "{:?}",
        reason("empty.png")
    );
    assert_eq!(reason("small.jpg").0, "rejected");
    assert!(
        reason("small.jpg")
            .1
            .contains("640x480 differs from 1280x1024"),
        "{:?}",
        reason("small.jpg")
    );
    // a 20 % focal error moves the corners of a view by pixels where the others fit to hundredths
    let (status, why) = reason("odd.png");
    assert_eq!(status, "rejected");
    assert!(
        why.contains("reprojection error") && why.contains("3x the median"),
        "{why}"
    );
    for (name, r) in &report {
        if name.starts_with("frame_") {
            assert_eq!(r["status"], "used", "{name}");
            let e: f64 = r["error_px"].parse().unwrap();
            assert!(e < 0.1, "{name}: {e} px");
        }
    }
    // --reject-px above that view's error keeps it, and the fit then misses by more
    let (said, report) = calibrate(&["--reject-px", "200"]);
    assert!(said.contains("16 of 18 views used"), "{said}");
    assert_eq!(report["odd.png"]["status"], "used");
    let e: f64 = report["odd.png"]["error_px"].parse().unwrap();
    assert!(e > 1.0, "{e} px");
}
