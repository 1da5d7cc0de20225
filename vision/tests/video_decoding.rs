//! Video frames decode to the grey images OpenCV's own colour path gives: a Motion JPEG
//! video's images straight to grey (luminance only), other codecs through BGR, with the same
//! time stamps either way.

use opencv::prelude::*;
use opencv::{imgproc, videoio};
use tarantula_vision::frame_sink::FrameSink;
use tarantula_vision::frame_source::{Frame, FrameSource};
use tarantula_vision::image::Gray;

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

fn read(path: &std::path::Path) -> (bool, Vec<Frame>) {
    let mut source = FrameSource::open(&[path.to_str().unwrap().to_string()]).unwrap();
    let mut frames = Vec::new();
    while source
        .read_video(frames.len() as u64, 4, &mut frames)
        .unwrap()
        > 0
    {}
    (source.decodes_jpeg_to_grey(), frames)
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

fn check(fourcc: &str, file: &str, jpeg: bool) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(file);
    write(&path, fourcc, 7);
    let (straight, frames) = read(&path);
    assert_eq!(straight, jpeg, "{fourcc}");
    let reference = opencv_frames(&path);
    assert_eq!(frames.len(), 7);
    assert_eq!(reference.len(), 7);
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
fn motion_jpeg_decodes_straight_to_the_grey_of_the_colour_path() {
    check("MJPG", "v.avi", true);
}

#[test]
fn other_codecs_decode_through_colour() {
    check("FFV1", "v.mkv", false);
}

#[test]
fn grey_png_files_read_as_opencv_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let g = frame(2);
    let grey = dir.path().join("grey.png");
    tarantula_vision::image::write_encoded(grey.to_str().unwrap(), &g.to_mat().unwrap()).unwrap();
    let read = Gray::read(grey.to_str().unwrap()).unwrap();
    assert_eq!(read, g);
    // a colour PNG (OpenCV's own reading) gives the same grey
    let mut bgr = opencv::core::Mat::default();
    imgproc::cvt_color_def(&g.to_mat().unwrap(), &mut bgr, imgproc::COLOR_GRAY2BGR).unwrap();
    let colour = dir.path().join("colour.png");
    tarantula_vision::image::write_encoded(colour.to_str().unwrap(), &bgr).unwrap();
    assert_eq!(Gray::read(colour.to_str().unwrap()).unwrap(), g);
    // a file named .png that is no PNG is refused by OpenCV's reading, in one line
    let fake = dir.path().join("fake.png");
    std::fs::write(&fake, b"not an image").unwrap();
    assert!(Gray::read(fake.to_str().unwrap()).is_err());
}
