//! Cost of the edge-fitted corner refinement per marker: the six markers of the tracking
//! wall at 4-5 m, 1280 x 1024 frames of the paper-like camera (the library's renderer, with
//! its distortion), blur 0.8 and 1.6 px, noise 2; the detector's corners refined, cornerSubPix
//! (the plain loop's refinement) beside them.

#[path = "../tests/vision/support/tracking.rs"]
mod tracking;
#[path = "../tests/vision/support/warp.rs"]
mod warp;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tarantula_vision::markers::corners::{self, EdgeOptions};
use tarantula_vision::markers::detect::{self, Detector, Refinement};
use tarantula_vision::markers::dictionary::Dictionary;
use tracking::Renderer;

fn bench(c: &mut Criterion) {
    let dict = Dictionary::load("ARUCO_MIP_36H12").unwrap();
    let cells = dict.bits() + 2;
    let detector = Detector::new(&dict, Refinement::None).unwrap();
    let camera = tracking::camera(Renderer::Library);
    let poses = tracking::views(4, 5);
    let opts = EdgeOptions::default();
    let mut g = c.benchmark_group("corners");
    g.sample_size(20);
    for blur in [0.8, 1.6] {
        let frames = tracking::frames(Renderer::Library, &poses, blur, 2.0, 11);
        let found: Vec<_> = frames
            .iter()
            .map(|f| (f, detector.detect(f).unwrap()))
            .collect();
        let markers: usize = found.iter().map(|(_, d)| d.len()).sum();
        g.throughput(Throughput::Elements(markers as u64));
        g.bench_function(format!("edges_blur_{blur}"), |b| {
            b.iter(|| {
                for (image, detections) in &found {
                    for d in detections {
                        assert!(
                            corners::refine(image, &camera, &d.corners, cells, &opts).is_some()
                        );
                    }
                }
            })
        });
        g.bench_function(format!("subpix_blur_{blur}"), |b| {
            b.iter(|| {
                for (image, detections) in &found {
                    let m = image.as_mat().unwrap();
                    for d in detections {
                        let win = detect::subpix_window(&d.corners, cells, 5);
                        detect::subpix(&m, &d.corners, win).unwrap();
                    }
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
