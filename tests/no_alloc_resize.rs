//! `FrameAnalyzer::analyze_into` allocates nothing on smaller frames after a larger one: the
//! visited-pixel bitmap keeps the capacity of the largest frame seen and the Gaussian tables for the ±6σ window. (Its own
//! test binary: the allocation counter is global, so it must not share a process with other
//! allocating tests.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use oxycut::synthetic::{Spark, SyntheticPool};
use oxycut::vision::{Calibration, Centroid, FrameAnalyzer, PoolFeatures, VisionParams};

/// Counts allocations made through the global allocator (this test binary only).
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call unchanged to `System`, which upholds the `GlobalAlloc` contract;
// the counter is a relaxed atomic with no effect on the allocation itself.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn pool(w: u32, h: u32, radius: f64) -> image::RgbImage {
    SyntheticPool {
        center: (320.0, 240.0),
        radius,
        sparks: vec![Spark {
            x: 410.0,
            y: 240.0,
            length: 9.0,
            angle: 0.3,
        }],
        ..SyntheticPool::default()
    }
    .render(w, h)
}

#[test]
fn smaller_frames_after_a_larger_one_allocate_nothing() {
    let cal = Calibration {
        centroid: Centroid::new(320.0, 240.0),
        baseline: 20.0,
    };
    let mut analyzer =
        FrameAnalyzer::new(VisionParams::default(), cal).unwrap_or_else(|e| panic!("{e}"));
    let mut out = PoolFeatures::default();
    analyzer.analyze_into(&pool(1280, 960, 90.0), &mut out);
    let frames = [
        pool(640, 480, 40.0),
        pool(800, 600, 60.0),
        pool(640, 480, 20.0),
    ];
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for frame in &frames {
        analyzer.analyze_into(frame, &mut out);
    }
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed) - before, 0);
    assert!(out.pool_found());
}
