//! Tracking speed: 1280 x 1024 frames with 6 markers in view at 4-5 m, decoded from an MJPG
//! video (decoding included), every frame detected and located in parallel; one frame's
//! detection + pose alone; and the detector alone, at full and at half resolution.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Isometry3, Point3, Vector3};
use rand::SeedableRng;
use tarantula_vision::image::Gray;
use tarantula_vision::map::marker_map::{self, MarkerMap};
use tarantula_vision::markers::dictionary::Dictionary;
use tarantula_vision::render::{self, RayGrid, RenderOptions, Scene};
use tarantula_vision::track::{TrackOptions, Tracker, track_frames};
use tarantula_vision::video::sink::FrameSink;
use tarantula_vision::video::source::FrameSource;

const FRAMES: u64 = 40;

fn scene() -> (MarkerMap, Vec<Gray>) {
    let camera = render::paper_camera();
    let wall = Isometry3::from_parts(
        nalgebra::Translation3::new(0.0, 0.0, 1.0),
        marker_map::facing(-Vector3::y()),
    );
    let mut map = MarkerMap::new("ARUCO_MIP_36H12", 0.0992);
    map.markers = marker_map::grid(0, 3, 2, 0.0992, 0.5, &wall);
    let dict = Dictionary::load("ARUCO_MIP_36H12").unwrap();
    let scene = Scene::from_map(&map, dict, 1.0).unwrap();
    let rays = RayGrid::new(&camera).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let frames = (0..FRAMES)
        .map(|i| {
            let x = -0.5 + i as f64 / FRAMES as f64;
            let eye = Point3::new(x, -4.5, 1.1);
            let pose = render::look_at(eye, Point3::new(0.0, 0.0, 1.0), Vector3::z()).unwrap();
            render::render(
                &camera,
                &rays,
                &scene,
                &pose,
                &RenderOptions::default(),
                &mut rng,
            )
            .unwrap()
        })
        .collect();
    (map, frames)
}

fn bench(c: &mut Criterion) {
    let (map, frames) = scene();
    let dir = tempfile::tempdir().unwrap();
    let video = dir.path().join("walk.avi");
    let video = video.to_str().unwrap().to_string();
    let mut sink = FrameSink::create(&video, (1280, 1024), 40.0, "MJPG").unwrap();
    for (i, f) in frames.iter().enumerate() {
        sink.write(i as u64, f).unwrap();
    }
    sink.commit().unwrap();
    let camera = render::paper_camera();
    let dict = Dictionary::load(&map.dictionary).unwrap();
    let tracker = Tracker::new(&camera, &map, TrackOptions::default()).unwrap();

    let mut g = c.benchmark_group("track");
    g.sample_size(10);
    g.throughput(Throughput::Elements(FRAMES));
    g.bench_function("video_1280x1024_6_markers", |b| {
        b.iter(|| {
            let mut source = FrameSource::open(std::slice::from_ref(&video)).unwrap();
            let mut ok = 0;
            track_frames(&mut source, &dict, &tracker, None, &|| {}, &mut |f| {
                ok += usize::from(f.pose.world_from_camera.is_some());
                Ok(())
            })
            .unwrap();
            assert_eq!(ok, FRAMES as usize);
        })
    });
    g.throughput(Throughput::Elements(1));
    let detector = tracker.detector(&dict).unwrap();
    g.bench_function("one_frame_detect_and_pose", |b| {
        b.iter(|| tracker.locate(&detector, &frames[7]).unwrap())
    });
    // the detector alone: on the whole image, and at half resolution (the full-image
    // search's first pass, corners placed again at full resolution)
    g.bench_function("one_frame_detect_full_resolution", |b| {
        b.iter(|| assert_eq!(detector.detect(&frames[7]).unwrap().len(), 6))
    });
    g.bench_function("one_frame_detect_half_resolution", |b| {
        b.iter(|| assert_eq!(detector.detect_decimated(&frames[7]).unwrap().len(), 6))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
