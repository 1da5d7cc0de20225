//! Videos written by the FFmpeg writer decode, with OpenCV's own reader (an independent
//! decoder), to the frames written: as many, of the size and rate asked, at time stamps
//! frame / fps, bit-exact for FFV1 and within a stated error for the lossy codecs; and a codec
//! or container FFmpeg cannot write is an error naming the file.

use opencv::prelude::*;
use opencv::{imgproc, videoio};
use tarantula_vision::image::Gray;
use tarantula_vision::video::encode::VideoEncoder;
use tarantula_vision::video::sink::FrameSink;

/// Frame `k` of a `w`×`h` video: the top half a ramp through every level from 0 to 255, the
/// bottom half a bright square moving 2 px a frame over a dark ground.
fn frame(k: usize, w: usize, h: usize) -> Gray {
    let mut g = Gray::filled(w, h, 30);
    for y in 0..h {
        for x in 0..w {
            g.data[y * w + x] = if y < h / 2 {
                (x * 255 / (w - 1)) as u8
            } else if (20 + 2 * k..52 + 2 * k).contains(&x) && (h / 2 + 10..h / 2 + 42).contains(&y)
            {
                220
            } else {
                30
            };
        }
    }
    g
}

/// What OpenCV reads back: the frames (converted to grey) and the stated size and rate.
struct Decoded {
    frames: Vec<Gray>,
    size: (f64, f64),
    fps: f64,
}

fn decode(path: &std::path::Path) -> Decoded {
    let mut cap =
        videoio::VideoCapture::from_file(path.to_str().unwrap(), videoio::CAP_FFMPEG).unwrap();
    assert!(cap.is_opened().unwrap(), "{}", path.display());
    let size = (
        cap.get(videoio::CAP_PROP_FRAME_WIDTH).unwrap(),
        cap.get(videoio::CAP_PROP_FRAME_HEIGHT).unwrap(),
    );
    let fps = cap.get(videoio::CAP_PROP_FPS).unwrap();
    let mut frames = Vec::new();
    let mut m = opencv::core::Mat::default();
    while cap.read(&mut m).unwrap() && !m.empty() {
        let mut g = opencv::core::Mat::default();
        imgproc::cvt_color_def(&m, &mut g, imgproc::COLOR_BGR2GRAY).unwrap();
        frames.push(Gray::from_mat(&g).unwrap());
    }
    Decoded { frames, size, fps }
}

/// The time stamps (s) of the video's packets as FFmpeg's demuxer reads them, in order (the
/// frames' time stamps; OpenCV's reader does not give those of the frames a decoder holds back
/// to the end).
fn packet_times(path: &std::path::Path) -> Vec<f64> {
    let mut input = ffmpeg_next::format::input(path).unwrap();
    let base = f64::from(input.stream(0).unwrap().time_base());
    let mut t: Vec<f64> = input
        .packets()
        .map(|(_, p)| p.pts().or(p.dts()).unwrap() as f64 * base)
        .collect();
    t.sort_by(f64::total_cmp);
    t
}

/// Mean and largest absolute difference of two images' levels over the `w`×`h` top left.
fn error(a: &Gray, b: &Gray, w: usize, h: usize) -> (f64, u8) {
    let (mut sum, mut max) = (0u64, 0u8);
    for y in 0..h {
        for x in 0..w {
            let d = a.data[y * a.width + x].abs_diff(b.data[y * b.width + x]);
            sum += u64::from(d);
            max = max.max(d);
        }
    }
    (sum as f64 / (w * h) as f64, max)
}

const FRAMES: usize = 14;

/// Writes `FRAMES` frames of `size` at `fps` with `fourcc` into `file`, reads them back and
/// checks count, size, rate and time stamps; the error (mean, max) of each frame against the
/// frame written, over the size the video holds (`coded`).
fn round_trip(
    fourcc: &str,
    file: &str,
    size: (usize, usize),
    coded: (usize, usize),
    fps: f64,
) -> Vec<(f64, u8)> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(file);
    let (w, h) = size;
    let mut sink =
        FrameSink::create(path.to_str().unwrap(), (w as u32, h as u32), fps, fourcc).unwrap();
    for k in 0..FRAMES {
        sink.write(k as u64, &frame(k, w, h)).unwrap();
    }
    sink.commit().unwrap();
    let d = decode(&path);
    let what = format!("{fourcc} in {file}");
    assert_eq!(d.frames.len(), FRAMES, "{what}: frames");
    assert_eq!(d.size, (coded.0 as f64, coded.1 as f64), "{what}: size");
    assert!((d.fps - fps).abs() < 1e-3 * fps, "{what}: fps {}", d.fps);
    for (k, g) in d.frames.iter().enumerate() {
        assert_eq!((g.width, g.height), coded, "{what}: frame {k}");
    }
    let times = packet_times(&path);
    assert_eq!(times.len(), FRAMES, "{what}: packets");
    for (k, t) in times.iter().enumerate() {
        // the stream's time base may be a millisecond (Matroska)
        assert!(
            (t - k as f64 / fps).abs() < 0.6e-3,
            "{what}: frame {k} at {t} s"
        );
    }
    d.frames
        .iter()
        .enumerate()
        .map(|(k, g)| error(g, &frame(k, w, h), coded.0, coded.1))
        .collect()
}

/// Checks lossy codecs (code, file): every frame's mean error below `mean`, its largest at most
/// `max`.
fn lossy(codes: &[(&str, &str)], mean: f64, max: u8) {
    for &(fourcc, file) in codes {
        let errors = round_trip(fourcc, file, (320, 240), (320, 240), 25.0);
        let worst = errors
            .iter()
            .fold((0.0f64, 0u8), |w, e| (w.0.max(e.0), w.1.max(e.1)));
        eprintln!(
            "{fourcc} in {file}: worst frame mean error {:.3}, max {}",
            worst.0, worst.1
        );
        for (k, (m, x)) in errors.into_iter().enumerate() {
            assert!(
                m < mean && x <= max,
                "{fourcc} in {file}: frame {k}: mean error {m:.3}, max {x}"
            );
        }
    }
}

#[test]
fn ffv1_is_bit_exact_at_any_size_and_rate() {
    for (file, size, fps) in [
        ("v.mkv", (320, 240), 25.0),
        ("v.avi", (321, 241), 29.97),
        ("v.mov", (64, 48), 40.0),
    ] {
        let errors = round_trip("FFV1", file, size, size, fps);
        assert!(
            errors.iter().all(|&(_, max)| max == 0),
            "FFV1 in {file}: {errors:?}"
        );
    }
}

#[test]
fn motion_jpeg_keeps_the_grey_levels_within_a_few() {
    lossy(&[("MJPG", "v.avi"), ("MJPG", "v.mkv")], 0.5, 20);
}

#[test]
fn mpeg4_part_2_under_each_of_its_codes() {
    let codes = ["mp4v", "MP4V", "FMP4", "XVID", "DIVX"];
    lossy(&codes.map(|c| (c, "v.avi")), 1.0, 12);
    lossy(
        &[("mp4v", "v.mp4"), ("MP4V", "v.m4v"), ("DIVX", "v.mkv")],
        1.0,
        12,
    );
}

#[test]
fn h264_under_each_of_its_codes() {
    if ffmpeg_next::encoder::find(ffmpeg_next::codec::Id::H264).is_none() {
        eprintln!("note: this FFmpeg has no H.264 encoder; H.264 not tested");
        return;
    }
    let codes = ["avc1", "H264", "h264", "X264", "x264"];
    lossy(&codes.map(|c| (c, "v.avi")), 1.0, 12);
    lossy(
        &[("avc1", "v.mp4"), ("H264", "v.mkv"), ("x264", "v.mov")],
        1.0,
        12,
    );
}

#[test]
fn chroma_subsampled_videos_drop_an_odd_last_column_and_row() {
    for (m, x) in round_trip("mp4v", "v.avi", (321, 241), (320, 240), 30.0) {
        assert!(m < 1.0 && x <= 12, "mean error {m:.3}, max {x}");
    }
}

#[test]
fn a_codec_or_container_ffmpeg_cannot_write_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for (file, fourcc, expected) in [
        (
            "v.avi",
            "XXXX",
            "cannot write a 'avi' video with codec 'XXXX'",
        ),
        (
            "v.webm",
            "MJPG",
            "cannot write a 'webm' video with codec 'MJPG'",
        ),
        ("v.mp4", "MJP", "'MJP': expected 4 characters"),
    ] {
        let path = dir.path().join(file);
        let name = path.to_str().unwrap();
        let e = FrameSink::create(name, (64, 48), 25.0, fourcc)
            .err()
            .unwrap()
            .to_string();
        assert!(e.starts_with(name) && e.contains(expected), "{e}");
    }
    // nothing is left behind
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    let path = dir.path().join("v.xyz");
    let e = VideoEncoder::create(&path, "v.xyz", (64, 48), 25.0, "FFV1")
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.starts_with("v.xyz") && e.contains("'xyz' is not a video container"),
        "{e}"
    );
    let e = VideoEncoder::create(&dir.path().join("v.mkv"), "v.mkv", (64, 48), 0.0, "FFV1")
        .err()
        .unwrap()
        .to_string();
    assert!(e.starts_with("v.mkv") && e.contains("fps"), "{e}");
}

#[test]
fn a_frame_of_another_size_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v.mkv");
    let mut sink = FrameSink::create(path.to_str().unwrap(), (64, 48), 25.0, "FFV1").unwrap();
    sink.write(0, &frame(0, 64, 48)).unwrap();
    let e = sink.write(1, &frame(1, 48, 64)).err().unwrap().to_string();
    assert!(
        e.contains("frame 1 is 48x64, the video's frames 64x48"),
        "{e}"
    );
}

/// Writes the frames with OpenCV's own writer and with ours; the decoded frames (and, for
/// AVI and MP4, the files: Matroska stores random identifiers) must be the same.
fn same_as_opencv(fourcc: &str, file: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (theirs, ours) = (
        dir.path().join(file),
        dir.path().join(format!("ours.{file}")),
    );
    let c: Vec<char> = fourcc.chars().collect();
    let code = videoio::VideoWriter::fourcc(c[0], c[1], c[2], c[3]).unwrap();
    let size = opencv::core::Size::new(320, 240);
    let mut w =
        videoio::VideoWriter::new(theirs.to_str().unwrap(), code, 25.0, size, false).unwrap();
    let mut sink = FrameSink::create(ours.to_str().unwrap(), (320, 240), 25.0, fourcc).unwrap();
    for k in 0..FRAMES {
        let f = frame(k, 320, 240);
        w.write(&f.to_mat().unwrap()).unwrap();
        sink.write(k as u64, &f).unwrap();
    }
    w.release().unwrap();
    sink.commit().unwrap();
    let (a, b) = (decode(&theirs), decode(&ours));
    assert_eq!(a.frames.len(), FRAMES, "{fourcc} in {file}");
    assert!(
        a.frames == b.frames,
        "{fourcc} in {file}: decoded frames differ"
    );
    if !file.ends_with(".mkv") {
        let same = std::fs::read(&theirs).unwrap() == std::fs::read(&ours).unwrap();
        assert!(same, "{fourcc} in {file}: files differ");
    }
}

#[test]
fn videos_are_the_ones_opencvs_writer_makes() {
    for (fourcc, file) in [
        ("FFV1", "v.mkv"),
        ("FFV1", "v.avi"),
        ("MJPG", "v.avi"),
        ("mp4v", "v.mp4"),
        ("XVID", "v.avi"),
        ("DIVX", "v.mkv"),
    ] {
        same_as_opencv(fourcc, file);
    }
    if ffmpeg_next::encoder::find(ffmpeg_next::codec::Id::H264).is_some() {
        same_as_opencv("avc1", "v.mp4");
        same_as_opencv("H264", "v.mkv");
    }
}
