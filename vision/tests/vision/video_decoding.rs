//! Video frames decode to the grey images OpenCV's own colour path gives (decoded to BGR,
//! converted to grey), with the same time stamps, whether the codec's frames are full-range
//! (Motion JPEG), limited-range (MPEG-4, H.264) or grey (FFV1); image files read as OpenCV
//! reads them.

use opencv::prelude::*;
use opencv::{imgproc, videoio};
use tarantula_vision::image::Gray;
use tarantula_vision::video::sink::FrameSink;
use tarantula_vision::video::source::{Frame, FrameSource};

/// Frame `k`: a grey ramp with a dark square that moves 3 px a frame (sharp edges, every level).
fn frame(k: usize) -> Gray {
    let (w, h) = (320, 240);
    let mut g = Gray::filled(w, h, 0);
    for y in 0..h {
        for x in 0..w {
            let inside = (60 + 3 * k..140 + 3 * k).contains(&x) && (70..150).contains(&y);
            g.data[y * w + x] = if inside {
                20
            } else {
                (40 + (x + y) * 200 / (w + h)) as u8
            };
        }
    }
    g
}

fn write(path: &std::path::Path, fourcc: &str, n: usize) {
    let mut sink = FrameSink::create(path.to_str().unwrap(), (320, 240), 25.0, fourcc).unwrap();
    for k in 0..n {
        sink.write(k as u64, &frame(k)).unwrap();
    }
    sink.commit().unwrap();
}

fn read(path: &std::path::Path) -> Vec<Frame> {
    let mut source = FrameSource::open(&[path.to_str().unwrap().to_string()]).unwrap();
    let mut frames = Vec::new();
    while source
        .read_video(frames.len() as u64, 4, &mut frames)
        .unwrap()
        > 0
    {}
    frames
}

/// The frames as OpenCV decodes them (BGR), converted to grey, and their time stamps (s).
fn opencv_frames(path: &std::path::Path) -> Vec<(Gray, f64)> {
    let mut cap =
        videoio::VideoCapture::from_file(path.to_str().unwrap(), videoio::CAP_ANY).unwrap();
    let mut out = Vec::new();
    let mut m = opencv::core::Mat::default();
    while cap.read(&mut m).unwrap() && !m.empty() {
        let mut g = opencv::core::Mat::default();
        imgproc::cvt_color_def(&m, &mut g, imgproc::COLOR_BGR2GRAY).unwrap();
        let t = cap.get(videoio::CAP_PROP_POS_MSEC).unwrap() / 1000.0;
        out.push((Gray::from_mat(&g).unwrap(), t));
    }
    out
}

/// The video's frames, asserted to be OpenCV's colour path's grey within a level (mean under
/// 0.05) with its time stamps, `n` of them.
fn agrees_with_opencv(path: &std::path::Path, fourcc: &str, n: usize) -> Vec<Frame> {
    let frames = read(path);
    let reference = opencv_frames(path);
    assert_eq!(frames.len(), n);
    assert_eq!(reference.len(), n);
    for (f, (g, t)) in frames.iter().zip(&reference) {
        assert_eq!((f.image.width, f.image.height), (g.width, g.height));
        let diffs: Vec<i32> = f
            .image
            .data
            .iter()
            .zip(&g.data)
            .map(|(a, b)| (i32::from(*a) - i32::from(*b)).abs())
            .collect();
        let max = diffs.iter().max().copied().unwrap_or(0);
        let mean = diffs.iter().sum::<i32>() as f64 / diffs.len() as f64;
        // the colour round trip rounds a level here and there
        assert!(
            max <= 1 && mean < 0.05,
            "{fourcc} frame {}: max {max}, mean {mean}",
            f.index
        );
        assert!(
            (f.t_s.unwrap() - t).abs() < 1e-9,
            "{fourcc} frame {}",
            f.index
        );
    }
    frames
}

fn check(fourcc: &str, file: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(file);
    write(&path, fourcc, 7);
    let frames = agrees_with_opencv(&path, fourcc, 7);
    // and the frames are the ones written, up to the codec's loss
    let written = frame(3);
    let err = frames[3]
        .image
        .data
        .iter()
        .zip(&written.data)
        .map(|(a, b)| (f64::from(*a) - f64::from(*b)).abs())
        .sum::<f64>()
        / written.data.len() as f64;
    assert!(
        err < 2.0,
        "{fourcc}: mean error {err} against the written frame"
    );
}

#[test]
fn full_range_motion_jpeg_gives_the_grey_of_the_colour_path() {
    check("MJPG", "v.avi");
}

#[test]
fn limited_range_mpeg4_gives_the_grey_of_the_colour_path() {
    check("mp4v", "v.mp4");
}

#[test]
fn grey_ffv1_gives_the_grey_of_the_colour_path() {
    check("FFV1", "v.mkv");
}

#[test]
fn colour_ffv1_goes_through_the_scaler_to_the_grey_of_the_colour_path() {
    // FFV1 keeps colour frames as BGR0: no luminance plane to take
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("colour.mkv");
    let fourcc = videoio::VideoWriter::fourcc('F', 'F', 'V', '1').unwrap();
    let size = opencv::core::Size::new(320, 240);
    let mut writer =
        videoio::VideoWriter::new(path.to_str().unwrap(), fourcc, 25.0, size, true).unwrap();
    for k in 0..5 {
        let grey = frame(k).to_mat().unwrap();
        let mut bgr = opencv::core::Mat::default();
        imgproc::cvt_color_def(&grey, &mut bgr, imgproc::COLOR_GRAY2BGR).unwrap();
        // a different hue in every pixel, the grey ramp as the value
        for (i, p) in bgr
            .data_bytes_mut()
            .unwrap()
            .chunks_exact_mut(3)
            .enumerate()
        {
            p[0] = p[0].wrapping_add((i * 7 % 97) as u8);
            p[2] = p[2].saturating_sub((i * 3 % 61) as u8);
        }
        writer.write(&bgr).unwrap();
    }
    writer.release().unwrap();
    agrees_with_opencv(&path, "colour FFV1", 5);
}

#[test]
fn image_files_read_as_opencv_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let g = frame(2);
    let mut bgr = opencv::core::Mat::default();
    imgproc::cvt_color_def(&g.to_mat().unwrap(), &mut bgr, imgproc::COLOR_GRAY2BGR).unwrap();
    // a colour image of every hue: OpenCV's own reading is the truth
    let mut hues = opencv::core::Mat::default();
    let mut hsv = bgr.clone();
    for (i, p) in hsv
        .data_bytes_mut()
        .unwrap()
        .chunks_exact_mut(3)
        .enumerate()
    {
        p.copy_from_slice(&[(i % 180) as u8, (i / 7 % 256) as u8, p[2]]);
    }
    imgproc::cvt_color_def(&hsv, &mut hues, imgproc::COLOR_HSV2BGR).unwrap();
    for ext in ["png", "jpg", "bmp", "tif"] {
        for (what, m) in [
            ("grey", g.to_mat().unwrap()),
            ("colour", bgr.clone()),
            ("hues", hues.clone()),
        ] {
            let path = dir.path().join(format!("{what}.{ext}"));
            let path = path.to_str().unwrap();
            let params = opencv::core::Vector::<i32>::new();
            assert!(opencv::imgcodecs::imwrite(path, &m, &params).unwrap());
            let ours = Gray::read(path).unwrap();
            let theirs = Gray::from_mat(
                &opencv::imgcodecs::imread(path, opencv::imgcodecs::IMREAD_GRAYSCALE).unwrap(),
            )
            .unwrap();
            assert_eq!((ours.width, ours.height), (theirs.width, theirs.height));
            let max = ours
                .data
                .iter()
                .zip(&theirs.data)
                .map(|(a, b)| a.abs_diff(*b))
                .max()
                .unwrap();
            // decoders round a level their own way here and there (JPEG's IDCT, libpng's
            // colour weighting)
            assert!(max <= 1, "{what}.{ext}: max difference {max}");
            if ext != "jpg" && what == "grey" {
                assert_eq!(ours, g, "{what}.{ext}");
            }
        }
    }
}
