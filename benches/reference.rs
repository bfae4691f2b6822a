//! Criterion bench of the plain pipeline on imageproc and geo (`vision::reference`, feature
//! `reference`) beside the hand-written full-frame pipeline (`analyze_frame`) and the fast path
//! (`FrameAnalyzer`), on the same synthetic pool (radius 40 px, three sparks) as
//! `benches/vision.rs`, with the reference's stages split out.
//!
//! ```text
//! cargo bench -p oxycut --features reference --bench reference
//! ```

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use image::RgbImage;
use oxycut::synthetic::{Spark, SyntheticPool};
use oxycut::vision::{
    analyze_frame, reference, Calibration, Centroid, FrameAnalyzer, PoolFeatures, RgbView,
    VisionParams,
};

const SIZES: [(u32, u32); 2] = [(640, 480), (1920, 1080)];

/// A layered pool of radius 40 px at the frame centre, with three sparks around it.
fn frame(width: u32, height: u32) -> (RgbImage, Calibration) {
    let (radius, center) = (40.0, (f64::from(width) / 2.0, f64::from(height) / 2.0));
    let sparks = (0..3)
        .map(|k| Spark {
            x: center.0 + radius + 30.0 + 25.0 * f64::from(k),
            y: center.1 - 40.0 + 30.0 * f64::from(k),
            length: 9.0,
            angle: 0.6 * f64::from(k),
        })
        .collect();
    let pool = SyntheticPool {
        center,
        radius,
        sparks,
        ..SyntheticPool::default()
    };
    let cal = Calibration {
        centroid: Centroid::new(center.0 + 2.5, center.1 - 1.5),
        baseline: 50.0,
    };
    (pool.render(width, height), cal)
}

fn id(name: &str, (w, h): (u32, u32)) -> BenchmarkId {
    BenchmarkId::new(name, format!("{w}x{h}"))
}

fn reference_pipeline(c: &mut Criterion) {
    let mut g = c.benchmark_group("reference");
    let params = VisionParams::default();
    for size in SIZES {
        let (img, cal) = frame(size.0, size.1);
        let Ok(mut analyzer) = FrameAnalyzer::new(params, cal) else {
            panic!("valid parameters rejected");
        };
        let mut out = PoolFeatures::default();
        g.bench_function(id("reference::analyze", size), |b| {
            b.iter(|| reference::analyze(black_box(&img), &params, &cal))
        });
        g.bench_function(id("analyze_frame", size), |b| {
            b.iter(|| analyze_frame(black_box(&img), &params, &cal))
        });
        g.bench_function(id("analyzer", size), |b| {
            b.iter(|| analyzer.analyze_into(black_box(&img), &mut out))
        });
        // The reference's stages.
        let masks = reference::class_masks(RgbView::from(&img), &params.thresholds);
        g.bench_function(id("reference::class_masks", size), |b| {
            b.iter(|| reference::class_masks(RgbView::from(black_box(&img)), &params.thresholds))
        });
        g.bench_function(id("reference::find_pool", size), |b| {
            b.iter(|| reference::find_pool(black_box(&masks.blue), cal.centroid, 60.0))
        });
        g.bench_function(id("reference::raw_intensity", size), |b| {
            b.iter(|| {
                reference::raw_intensity(
                    black_box(&masks),
                    cal.centroid,
                    30.0,
                    30.0,
                    &params.weights,
                )
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1500));
    targets = reference_pipeline
}
criterion_main!(benches);
